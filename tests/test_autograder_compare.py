"""What crosses the kernel boundary (JSON) and how it is compared with the expected value."""

import json
import time

import numpy as np
import pytest

from autograder.authoring.spec import rounded
from autograder.check import kernel_side as ks
from autograder.check.compare import Foreign, Tol, compare_array, compare_outputs, decode, fmt
from autograder.check.misconceptions import close


def roundtrip(value):
    return decode(json.loads(ks.dumps(ks.encode(value))))


def test_numbers_arrays_and_tuples_survive_the_trip_as_plain_data():
    got = roundtrip((np.float64(1.5), np.arange(3), [np.int64(2), 3.0], np.array([[1.0, np.nan]])))
    assert got[0] == 1.5 and isinstance(got[0], float)
    np.testing.assert_array_equal(got[1], [0.0, 1.0, 2.0])
    assert got[2] == [2, 3.0]
    assert got[3].shape == (1, 2) and np.isnan(got[3][0, 1])


def test_other_objects_arrive_as_a_type_name_and_a_short_repr():
    class Hostile:
        def __repr__(self):
            raise RuntimeError("no")

        def __eq__(self, other):
            return True

    assert roundtrip(Hostile()).text == "<repr raised RuntimeError>"
    poly = roundtrip(np.polynomial.Polynomial([1, 2]))
    assert isinstance(poly, Foreign) and poly.kind.endswith("Polynomial")
    assert isinstance(roundtrip(1 + 2j), Foreign)
    assert isinstance(roundtrip(np.array(["a"])), Foreign)
    assert roundtrip(np.zeros(ks.MAX_ELEMENTS + 1)).text == f"shape ({ks.MAX_ELEMENTS + 1},)"


def test_a_result_that_only_pretends_to_be_equal_does_not_pass():
    class AlwaysEqual(float):
        def __eq__(self, other):
            return True

    # Encoded as its float value: the comparison sees the number, not the object.
    assert not compare_array(roundtrip(AlwaysEqual(3.0)), 2.0, Tol()).passed


def test_shape_type_and_nan_problems_are_named():
    tol = Tol()
    assert compare_array([1.0, 2.0], np.zeros(3), tol).problem == (
        "wrong shape: expected shape (3,), got shape (2,)"
    )
    assert compare_array("1.0", 1.0, tol).problem == "expected numbers; got a string '1.0'"
    assert compare_array(None, 1.0, tol).problem.startswith("expected numbers; got None (did the")
    assert compare_array([1.0, float("nan")], np.zeros(2), tol).problem == (
        "got nan at index [1]: expected a finite number"
    )
    assert compare_array([[1.0], [2.0, 3.0]], np.zeros(2), tol).problem.endswith(
        "ragged nested list"
    )
    assert compare_array(True, 1.0, tol).problem == "expected numbers; got a bool (True)"
    assert compare_array(np.array([2.0]), 2.0, tol).passed  # one-element array for a number


def test_tolerances_are_absolute_plus_relative_and_angles_wrap():
    tol = Tol(rtol=1e-3, atol=1e-6)
    assert compare_array(1000.9, 1000.0, tol).passed
    assert not compare_array(1001.1, 1000.0, tol).passed
    angle = Tol(rtol=0, atol=1e-9, angle=True)
    assert compare_array(np.pi - 1e-12, -np.pi + 1e-12, angle).passed
    assert compare_array(0.5 + 2 * np.pi, 0.5, angle).passed
    assert not compare_array(0.5 + np.pi, 0.5, angle).passed


def test_tuples_are_compared_component_by_component():
    names, tols = ["theta", "V", "omega"], [Tol(0, 1e-9, True), Tol(), Tol()]
    o = compare_outputs([0.1, 1.0, 0.2], [0.1, 1.0, 0.3], names, tols)
    assert not o.passed and o.problem.startswith("omega: largest error 0.1")
    assert compare_outputs([0.1, 1.0], [0.1, 1.0, 0.3], names, tols).problem == (
        "expected 3 values (theta, V, omega); got 2 values"
    )
    assert o.tolerance.startswith("theta: |got - expected| <= 1e-09 (modulo 2 pi); V, omega:")


def test_a_call_reports_results_errors_prints_and_time_outs_as_data():
    def chatty(x):
        print("hello")
        return x * 2

    r = ks.call_case(chatty, [np.array([1.0])])
    assert r["status"] == "ok" and r["printed"] == "hello\n"
    assert ks.call_case(lambda: 1 / 0, [])["error"] == "ZeroDivisionError: division by zero"
    assert ks.call_case(lambda: exit(3), [])["error"].startswith("SystemExit")

    def stub():
        raise NotImplementedError("Question 9.9: hint")

    assert ks.call_case(stub, []) == {"status": "not_implemented", "error": "Question 9.9: hint"}
    r = ks.call_case(lambda: time.sleep(5), [], timeout=0.2)
    assert (r["status"], r["error"]) == ("timeout", "did not return within 0.2 s")
    assert "time.sleep(5)" in r["traceback"]  # the line that was running


def test_the_traceback_starts_at_the_students_code():
    def student():
        return [][1]

    tb = ks.call_case(student, [])["traceback"]
    assert "call_case" not in tb and "return [][1]" in tb and tb.startswith("Traceback")


def test_formatting_is_short_and_readable():
    assert fmt(np.array([0.0, -0.0, 1 / 3])) == "[0, 0, 0.333333]"
    assert fmt(np.arange(10.0)).endswith("... (10 values)]")
    assert fmt((1.0, [2.0, 3.0])) == "(1, [2, 3])"


@pytest.mark.parametrize("n", [0, 3])
def test_decode_arguments_makes_only_the_listed_positions_arrays(n):
    args = ks.decode_args([[1, 2], [3] * n, 2.0], [0])
    assert isinstance(args[0], np.ndarray) and args[1] == [3] * n and args[2] == 2.0


def test_a_yes_no_answer_is_compared_exactly():
    assert compare_array(True, True, Tol(0.0, 0.0)).passed
    assert compare_array(np.bool_(False), False, Tol(0.0, 0.0)).passed
    wrong = compare_array(False, True, Tol(0.0, 0.0))
    assert not wrong.passed and wrong.problem == "the verdict is the other one"
    assert (wrong.got, wrong.expected, wrong.tolerance) == ("False", "True", "exactly")
    assert compare_array(1.0, True, Tol()).problem == "expected True or False; got float"
    assert close(True, True, Tol()) and not close(1.0, True, Tol()) and not close(True, 1.0, Tol())


def test_stored_values_drop_rounding_residue_but_keep_small_answers():
    assert rounded([1.0, 1.3877787807814457e-17, -0.00296296296296296], zero=1e-12).tolist() == [
        1.0,
        0.0,
        -0.00296296296296,
    ]
    assert rounded(True) is True and rounded(2.5e-17) == 2.5e-17  # a number is its own scale


def test_the_place_of_the_largest_error_in_a_matrix_reads_as_plain_numbers():
    o = compare_array(np.zeros((3, 4)), np.eye(3, 4), Tol(1e-9, 1e-9))
    assert "at index [0, 0]" in o.problem and "int64" not in o.problem
