"""Feedback that names the mistake: each typical mistake, made alone in a submission, gets its
one message in the terminal report, in results.json and in the self-check; and a picture."""

import base64
import html
import json

import matplotlib.image
import numpy as np
import pytest
from submissions import cache
from submissions.inprocess import exec_notebook
from submissions.mutants import MISTAKES_DIVIDE_BY_ZERO, WRONG, write

import trajgen as tg
from autograder.check import evaluate
from autograder.check.compare import Tol
from autograder.check.misconceptions import close, diagnose
from autograder.cli import main
from autograder.exercises import CATALOGUE, EXERCISES
from autograder.reporting.report import gradescope, terminal
from autograder.running.grade import hidden_cases

NAMED = [m for m in WRONG if m.mistakes]
LIKELY = "Likely mistake: "


def _question(result, qid):
    return next(q for q in result.questions if q.qid == qid)


def test_every_named_mistake_has_a_submission_that_makes_it():
    made = {key for m in NAMED for key in m.mistakes.values()}
    assert made == set(CATALOGUE)
    # ... and every mistake that the specs compute is in the catalogue.
    keys = {m.key for ex in EXERCISES.values() for m in ex.mistakes()}
    assert keys == set(CATALOGUE)


@pytest.mark.parametrize("mutant", NAMED, ids=lambda m: m.name)
def test_a_submission_with_one_mistake_gets_exactly_its_message(mutant):
    _, result = cache.graded(f"mutant:{mutant.name}")
    ((qid, key),) = mutant.mistakes.items()
    assert {q.qid: q.mistakes for q in result.questions if q.mistakes} == {qid: [key]}
    text = CATALOGUE[key].text
    report = terminal(result)
    assert [ln for ln in report.splitlines() if LIKELY in ln] == [f"  {LIKELY}{text}"]
    assert report.index(f"{qid} {_question(result, qid).title}: ") < report.index(LIKELY)
    out = gradescope(result)
    shown = {t["number"]: html.unescape(t["output"]) for t in out["tests"]}  # html: escaped
    named = [n for n, text_ in shown.items() if LIKELY in text_]
    assert named and all(n.startswith(qid + ".") for n in named)
    assert all(shown[n].count(LIKELY) == 1 and text in shown[n] for n in named)
    assert out["extra_data"]["mistakes"] == {qid: [key]}


# The quintic's velocity rows without their factors make a singular system: what a solver
# returns is recognised by solving the mistaken system again, which needs the reference, so
# only the grader names it.
GRADER_ONLY = {"quintic-velocity-row-without-factors"}


@MISTAKES_DIVIDE_BY_ZERO
@pytest.mark.parametrize("mutant", NAMED, ids=lambda m: m.name)
def test_the_self_check_names_the_same_mistake(mutant, tmp_path):
    ns = exec_notebook(write(mutant, tmp_path))
    ((qid, key),) = mutant.mistakes.items()
    q = EXERCISES[mutant.exercise].question(qid)
    mine = evaluate(qid, *[ns[n] for n in q.names], student_id=ns["STUDENT_ID"])
    assert mine.status == "fail"
    assert mine.mistakes == ([] if mutant.name in GRADER_ONLY else [key])


def test_the_self_check_prints_the_message_and_the_case_line(capsys):
    from autograder.check import check

    def flat_to_state_input(xd, yd, xdd, ydd):
        V2 = xd * xd + yd * yd
        return np.arctan2(yd, xd), np.sqrt(V2), (xd * ydd - yd * xdd) / np.sqrt(V2)

    check("2.1", flat_to_state_input)
    out = capsys.readouterr().out.splitlines()
    assert out[1] == LIKELY + CATALOGUE["omega-over-V"].text
    assert "looks like omega divided by V, not V^2" in [ln.strip() for ln in out]


def _flat_question():
    return EXERCISES["ex2"].question("2.1")


def test_mistakes_on_different_outputs_are_named_together():
    q = _flat_question()
    case = q.public[2]  # moving left and down
    theta, V, omega = tg.flat_to_state_input(*case.args)
    got = [float(np.arctan(case.args[1] / case.args[0])), V, omega * V]
    keys = diagnose(got, q.expected(case), q.wrongs(case), [o.tol for o in q.outputs])
    assert keys == ["atan", "omega-over-V"]


def test_a_mistake_that_explains_the_whole_result_explains_its_side_effects_away():
    q = _flat_question()
    case = q.public[2]  # moving left and down: arctan's heading is off by pi
    theta, V, omega = tg.flat_to_state_input(*case.args)
    tols = [o.tol for o in q.outputs]
    # A turn rate worked out from that heading flips sign: a side effect, not a second mistake.
    got = [float(np.arctan(case.args[1] / case.args[0])), V, -omega]
    assert diagnose(got, q.expected(case), q.wrongs(case), tols) == ["atan"]
    # The sign flip alone, with the right heading, is the omega-sign mistake.
    assert diagnose([theta, V, -omega], q.expected(case), q.wrongs(case), tols) == ["omega-sign"]


def test_a_mistake_that_divides_zero_by_zero_is_recognised_by_its_nan():
    """Generic support for 0 / 0 (a speed rescaled where omega = 0, V = yd / sin(theta) on the
    x axis): a NaN fits a mistake's NaN at the same place, never the reference."""
    tol = Tol(1e-6, 1e-9)
    expected = [np.array([1.0, 2.0, 3.0])]
    wrongs = {"zero-over-zero": [[np.array([1.0, np.nan, 3.0])]], "other": [[np.array([9.0] * 3)]]}
    assert diagnose([np.array([1.0, np.nan, 3.0])], expected, wrongs, [tol]) == ["zero-over-zero"]
    assert diagnose([np.array([np.nan, 2.0, 3.0])], expected, wrongs, [tol]) == []
    assert not close(np.array([1.0, np.nan]), np.array([1.0, np.nan]), tol)  # never "right"
    assert close(np.array([1.0, np.nan]), np.array([1.0, np.nan]), tol, same_nan=True)
    assert not close(np.array([np.inf]), np.array([-np.inf]), tol, same_nan=True)


def test_a_value_two_mistakes_would_explain_is_not_named():
    tol = Tol(1e-6, 1e-9)
    wrongs = {"a": [[2.0]], "b": [[2.0]], "c": [[3.0]]}
    assert diagnose([2.0], [1.0], wrongs, [tol]) == []
    assert diagnose([3.0], [1.0], wrongs, [tol]) == ["c"]
    assert diagnose([1.0], [1.0], wrongs, [tol]) == []  # right: nothing to explain
    assert diagnose([2.5], [1.0], wrongs, [tol]) == []  # wrong in an unnamed way


def _distinguishes(q, case, key):
    expected = q.expected(case)
    tols = [o.tol for o in q.outputs]
    return any(
        any(not close(w, e, t) for w, e, t in zip(version, expected, tols))
        for version in q.wrongs(case).get(key, [])
    )


FUNCTION_MISTAKES = sorted(
    {
        (q.qid, m.key)
        for ex in EXERCISES.values()
        for q in ex.questions
        if q.kind == "function"
        for m in q.mistakes
    }
)


@pytest.mark.parametrize(("qid", "key"), FUNCTION_MISTAKES)
def test_public_and_hidden_cases_tell_each_mistake_apart(qid, key):
    ex = EXERCISES["ex" + qid[0]]
    q = ex.question(qid)
    assert any(_distinguishes(q, c, key) for c in q.public), "no public case shows it"
    for seed in range(5):  # and the hidden cases of any submission
        assert any(_distinguishes(q, c, key) for c in hidden_cases(ex, seed)[qid]), seed


def test_the_quintic_singular_system_is_recognised_only_in_what_a_solver_returns():
    ex = EXERCISES["ex1"]
    q = ex.question("1.3")
    (holds,) = q.holds.values()
    solved = 0
    for case in hidden_cases(ex, 0)["1.3"] + hidden_cases(ex, 1)["1.3"]:
        T = case.args[-1]
        rows = []
        for t in (0.0, T):  # the student's rows: velocity without the factors 2, 3, 4, 5
            rows += [[t**p for p in range(6)], [0.0, *(t**p for p in range(5))]]
            rows.append([0.0, 0.0, 2.0, 6 * t, 12 * t**2, 20 * t**3])
        try:
            got = np.linalg.solve(np.array(rows), np.array(case.args[:-1], float))
        except np.linalg.LinAlgError:  # exactly singular in floating point: nothing to name
            continue
        solved += 1
        assert holds(case, got)
        assert not holds(case, q.expected(case)[0])
    assert solved >= 3


# --- Pictures -------------------------------------------------------------------------------


def test_a_picture_is_written_beside_results_json_named_in_the_report_and_embedded(
    tmp_path, capsys
):
    mutant = next(m for m in WRONG if m.name == "atan-instead-of-atan2")
    results = tmp_path / "out" / "results.json"
    (results.parent).mkdir()
    (results.parent / "feedback-2.3.png").write_bytes(b"stale")  # from an earlier grading
    assert main(["grade", str(write(mutant, tmp_path)), "--json", str(results)]) == 0
    png = results.parent / "feedback-2.1.png"
    assert f"  Picture: {png}" in capsys.readouterr().out.splitlines()
    assert not (results.parent / "feedback-2.3.png").exists()  # 2.3 is right: no picture now
    image = matplotlib.image.imread(png)
    assert image.ndim == 3 and image.shape[0] > 300 and image.shape[1] > 500
    data = json.loads(results.read_text())
    (test,) = [t for t in data["tests"] if t.get("output_format") == "html"]
    assert test["number"] == "2.1.1" and test["visibility"] == "visible"  # the public cases
    src = test["output"].split('src="data:image/png;base64,')[1].split('"')[0]
    assert base64.b64decode(src) == png.read_bytes()
    assert "<pre>" in test["output"] and "FAIL moving left and down" in test["output"]
    assert data["extra_data"]["pictures"] == {"2.1": str(png)}


def test_a_function_picture_shows_the_students_curve_against_the_reference():
    q = EXERCISES["ex1"].question("1.2")
    case = q.public[0]
    got = np.asarray(tg.cubic_coeffs(*case.args))[[0, 1, 3, 2]]
    picture = q.picture(case, got, q.expected(case))
    position = picture.panels[0]
    yours, reference = position.series
    assert (yours.role, reference.role) == ("student", "reference")
    np.testing.assert_allclose(yours.y, tg.poly_eval(got, yours.x))
    np.testing.assert_allclose(reference.y, tg.poly_eval(q.expected(case)[0], reference.x))
    assert yours.x[-1] == case.args[-1]  # over [0, T]
    np.testing.assert_allclose(position.points[0].y, [case.args[0], case.args[2]])


def test_a_picture_of_entered_answers_does_not_show_the_reference():
    ex = EXERCISES["ex2"]
    q = ex.question("2.2")
    from autograder.check.variants import numbers

    n = numbers("ex2", "")
    picture = q.picture(
        n, {"ax_hw": [0.0, 0.0, 0.1, -0.004], "ay_hw": [0.0, -0.5, 0.2, -0.01], "theta_mid": 0.5}
    )
    roles = {s.role for p in picture.panels for s in p.series}
    roles |= {a.role for p in picture.panels for a in p.arrows}
    assert "reference" not in roles and {"student", "given"} <= roles
    assert q.picture(n, {"ax_hw": "not numbers", "ay_hw": None}) is None


def test_solutions_get_no_pictures():
    for key in EXERCISES:
        _, result = cache.graded(f"solution:{key}")
        assert not [q.qid for q in result.questions if q.picture or q.figure]
        assert not list(cache.pictures(f"solution:{key}").glob("*.png"))
