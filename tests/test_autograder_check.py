"""The students' self-check, ``check("1.2", cubic_coeffs)``, run in this process."""

import subprocess
import sys

import numpy as np
import pytest
from submissions.mutants import MISTAKES_DIVIDE_BY_ZERO

import trajgen as tg
from autograder.check import check, evaluate
from autograder.exercises import CATALOGUE, EXERCISES, ex2


def test_a_correct_function_passes_every_public_case(capsys):
    check("1.2", tg.cubic_coeffs)
    out = capsys.readouterr().out
    assert out.startswith("Question 1.2 (cubic_coeffs): all 3 public cases pass.")
    assert "Hidden cases and property checks run when the notebook is graded." in out


def test_an_unfinished_function_says_not_done_yet_without_a_traceback(capsys):
    def cubic_coeffs(x0, xdot0, xf, xdotf, T):
        raise NotImplementedError("Question 1.2: build M")

    check("1.2", cubic_coeffs)
    out = capsys.readouterr().out
    assert "not done yet - it still raises NotImplementedError" in out
    assert "Traceback" not in out and out.count("\n") == 1


def test_unanswered_values_say_not_done_yet(capsys):
    check("2.2", None, None, None, None, None)
    assert "not done yet - ax_hw, ay_hw, V_mid, theta_mid, omega_mid still None" in (
        capsys.readouterr().out
    )


def test_a_wrong_function_shows_case_got_expected_and_tolerance(capsys):
    check("1.2", lambda *a: tg.cubic_coeffs(*a)[::-1])  # decreasing powers, np.polyval's order
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "Question 1.2 (cubic_coeffs): 0 of 3 public cases pass."
    assert lines[1] == "Likely mistake: " + CATALOGUE["decreasing-powers"].text
    # The call as typed back in, and why the case is there.
    assert lines[2] == "  FAIL chapter example: cubic_coeffs(0.0, 1.0, 4.0, 0.0, 2.0)"
    assert lines[3].strip() == "why        the chapter's worked example"
    assert lines[4].split() == ["got", "[-0.75,", "2,", "1,", "0]"]
    assert lines[5].split() == ["expected", "[0,", "1,", "2,", "-0.75]"]
    assert lines[6].strip() == "tolerance  |got - expected| <= 1e-09 + 1e-06*|expected|"
    assert lines[7].strip() == "problem    largest error 1 at index 1 (allowed 1e-06)"
    assert lines[8].strip() == "looks like decreasing powers"


@MISTAKES_DIVIDE_BY_ZERO
def test_an_exception_is_reported_after_the_case_with_its_traceback(capsys):
    def flat_to_state_input(xd, yd, xdd, ydd):
        return np.arctan(yd / xd), np.hypot(xd, yd), 0.0

    check("2.1", flat_to_state_input)
    out = capsys.readouterr().out
    block = out[out.index("FAIL homework, t = 0") :]
    assert block.index("raised ZeroDivisionError") < block.index("traceback:")
    assert "return np.arctan(yd / xd)" in block


def test_entered_numbers_are_judged_without_revealing_the_answer(capsys):
    check("1.1", [1.0, -1.0, -0.5, 2.5])
    out = capsys.readouterr().out
    assert out.startswith("Question 1.1 (a_hand): 2 of 4 answers are right.")
    assert "FAIL a_hand[2] (a2)" in out and "FAIL a_hand[3] (a3)" in out
    assert not [ln for ln in out.splitlines() if ln.strip().startswith("expected")]
    assert "2.5" not in out.split("FAIL a_hand[3]")[0].split("FAIL a_hand[2]")[1]
    check("1.1", [1, -1, 2.5, -0.5])
    assert capsys.readouterr().out.startswith("Question 1.1 (a_hand): all 4 answers are right.")


def test_misuse_gets_a_message_not_an_exception(capsys):
    check("7.7", tg.cubic_coeffs)
    check("1.2", [0, 1, 2, 3])
    check("2.2", 1.0)
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("check: there is no question '7.7'; known: 1.1, 1.2")
    assert (
        out[1]
        == "Question 1.2 (cubic_coeffs): pass the function itself, e.g. check('1.2', cubic_coeffs)"
    )
    assert out[2].startswith(
        "Question 2.2 (ax_hw, ay_hw, V_mid, theta_mid, omega_mid): pass 5 values"
    )


@MISTAKES_DIVIDE_BY_ZERO
def test_the_pipeline_is_checked_with_correct_earlier_answers_and_the_students_are_put_back():
    ns = {"np": np}
    exec(ex2.REF_CUBIC_SRC, ns)

    def poly_eval(a, t, derivative=0):
        return tg.poly_eval(a, t, derivative)

    def wrong_flat(xd, yd, xdd, ydd):
        return np.arctan(yd / xd), np.hypot(xd, yd), -(xd * ydd - yd * xdd) / (xd**2 + yd**2)

    ns.update(poly_eval=poly_eval, flat_to_state_input=wrong_flat)
    exec(
        "def unicycle_trajectory(start, goal, T, t):\n"
        "    x0, y0, th0, V0 = start\n"
        "    xf, yf, thf, Vf = goal\n"
        "    ax = cubic_coeffs(x0, V0 * np.cos(th0), xf, Vf * np.cos(thf), T)\n"
        "    ay = cubic_coeffs(y0, V0 * np.sin(th0), yf, Vf * np.sin(thf), T)\n"
        "    th, V, w = flat_to_state_input(poly_eval(ax, t, 1), poly_eval(ay, t, 1),\n"
        "                                   poly_eval(ax, t, 2), poly_eval(ay, t, 2))\n"
        "    return poly_eval(ax, t), poly_eval(ay, t), th, V, w\n",
        ns,
    )
    assert evaluate("2.3", ns["unicycle_trajectory"]).status == "pass"
    assert ns["flat_to_state_input"] is wrong_flat
    assert evaluate("2.1", wrong_flat).status == "fail"


def test_the_self_check_does_not_load_the_reference_implementation():
    code = (
        "import sys\nfrom autograder.check import check\n"
        "check('3.4', lambda c, k: c / k ** __import__('numpy').arange(len(c)))\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('trajgen', 'scipy')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.splitlines() == [
        "Question 3.4 (retime_coeffs): all 3 public cases pass. Hidden cases and property checks "
        "run when the notebook is graded.",
        "[]",
    ]


@pytest.mark.parametrize(
    "q", [q for ex in EXERCISES.values() for q in ex.questions], ids=lambda q: q.qid
)
def test_every_question_has_public_cases_for_the_self_check(q):
    result = evaluate(q.qid, *([None] * len(q.names)))
    assert result.status in ("not_done", "misuse")
