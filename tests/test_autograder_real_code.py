"""What real submissions of the homework break, graded: each finding has a submission that makes
it (:mod:`submissions.mutants`, ``REAL`` and ``FAILING``), losing exactly the points it should
and showing the message it should, in the terminal report and in results.json.

The named mistakes among them are also checked, with every other named mistake, by
``test_autograder_misconceptions.py`` (exactly their message, in the report, in results.json and
in the self-check) and ``test_autograder_grade.py`` (points lost only in their question).
"""

import html
import json
import math

import matplotlib.image
import numpy as np
import pytest
from submissions import cache
from submissions.mutants import REAL, WRONG
from submissions.sections import detail_sections

from autograder.check.compare import literal
from autograder.check.known_errors import REMOVED, explain
from autograder.exercises import CATALOGUE, EXERCISES
from autograder.reporting import feedback_plot
from autograder.reporting.report import gradescope, terminal
from autograder.running.grade import hidden_cases
from autograder.sandbox import Limits


def graded(name):
    return cache.graded(f"mutant:{name}")[1]


def scores(result):
    return {q.qid: q.score for q in result.questions}


def question(result, qid):
    return next(q for q in result.questions if q.qid == qid)


def failing_public(result, qid):
    public = next(g for g in question(result, qid).groups if g.kind == "public")
    return {label.split(":")[0] for label, o in public.cases if not o.passed}


def results_output(result, qid) -> str:
    """All results.json text of question ``qid`` (html unescaped)."""
    tests = gradescope(result)["tests"]
    return "\n".join(html.unescape(t["output"]) for t in tests if t["number"].startswith(qid))


# --- The edges real code trips on ---------------------------------------------------------------

ON_AXES = {(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)}


def _directions(case):
    xd, yd = np.atleast_1d(case.args[0]), np.atleast_1d(case.args[1])
    return {(float(np.sign(a)), float(np.sign(b))) for a, b in zip(xd, yd)}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_flat_cases_move_exactly_along_every_axis_and_hold_omega_zero(seed):
    q = EXERCISES["ex2"].question("2.1")
    for cases in (q.public, hidden_cases(EXERCISES["ex2"], seed)["2.1"]):
        seen = set().union(*(_directions(c) for c in cases))
        assert ON_AXES <= seen  # xd = 0 or yd = 0 exactly, both signs
    headings = {float(t) for c in q.public for t in np.atleast_1d(q.expected(c)[0])}
    assert {0.0, math.pi / 2, math.pi, -math.pi / 2} <= headings  # exactly, not nearly
    assert any(np.any(np.atleast_1d(q.expected(c)[2]) == 0) for c in q.public)  # omega = 0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_pipeline_cases_have_exact_headings_straight_runs_and_durations_other_than_15(seed):
    q = EXERCISES["ex2"].question("2.3")
    for cases in (q.public, hidden_cases(EXERCISES["ex2"], seed)["2.3"]):
        headings = {c.args[k][2] for c in cases for k in (0, 1)}
        assert len(headings & {0.0, math.pi / 2, math.pi, -math.pi / 2}) >= 2
        assert any(c.args[2] != 15.0 for c in cases)
        straight = [c for c in cases if c.args[0][2] == c.args[1][2] and c.why]
        assert any(c.args[0][0] == c.args[1][0] or c.args[0][1] == c.args[1][1] for c in straight)


def test_every_public_case_says_why_it_is_there():
    for ex in EXERCISES.values():
        for q in ex.questions:
            for c in getattr(q, "public", ()):
                assert c.why, (q.qid, c.label)


def test_public_cases_json_keeps_exact_headings():
    data = json.loads(cache.ROOT.joinpath("autograder/data/public_cases.json").read_text())
    (straight_up,) = [c for c in data["questions"]["2.3"]["cases"] if c["label"] == "straight up"]
    assert straight_up["args"][0][2] == math.pi / 2  # the float of pi/2, not a rounded one
    assert straight_up["call"].startswith("unicycle_trajectory([0.0, 0.0, np.pi / 2, 0.5]")


# --- Too lenient on 2.1 -------------------------------------------------------------------------

ONE_COMPONENT = {
    # mutant: the public cases it fails (the motion along an axis), and what it got there
    "speed-from-sin": ({"along +x, speeding up", "arrays along the four axes"}, "got nan"),
    "speed-from-cos": ({"homework, t = 0", "arrays along the four axes"}, "largest error 1"),
    "omega-over-xd": ({"homework, t = 0", "arrays along the four axes"}, "got nan"),
}


@pytest.mark.parametrize("name", sorted(ONE_COMPONENT))
def test_a_speed_or_turn_rate_from_one_component_loses_points_on_the_axes(name):
    result = graded(name)
    got = scores(result)
    assert got["2.1"] < 3 and (got["2.2"], got["2.3"]) == (3, 4)
    failing, problem = ONE_COMPONENT[name]
    assert failing_public(result, "2.1") == failing
    hidden = next(g for g in question(result, "2.1").groups if g.kind == "hidden")
    assert not all(o.passed for _, o in hidden.cases)  # hidden cases on the axes too
    section = detail_sections(terminal(result))["2.1"]
    assert problem in section and "why        headings exactly 0, pi/2, pi and -pi/2" in section


# --- 0 / 0 in the speed rescaling where omega = 0 -------------------------------------------------


def test_a_speed_rescaled_by_zero_over_zero_loses_points_where_omega_is_zero():
    result = graded("rescale-zero-over-zero")
    assert scores(result)["4.3"] < 2 and result.score == 8 + scores(result)["4.3"]
    assert failing_public(result, "4.3") == {
        "the three points of the lesson",
        "straight, then turning both ways",
    }
    hidden = next(g for g in question(result, "4.3").groups if g.kind == "hidden")
    assert not any(o.passed for label, o in hidden.cases if "straight" in label)
    section = detail_sections(terminal(result))["4.3"]
    assert "got nan" in section and "why        omega = 0 at A (straight, too fast)" in section
    labels = [
        label for p in question(result, "4.3").figure.panels for label in feedback_plot._labels(p)
    ]
    assert "your V~: not a number (NaN)" in labels


def test_an_unguarded_division_by_omega_that_gives_infinity_keeps_full_marks():
    """omega_max V / |omega| is +inf where omega = 0: a warning, but the minimum ignores it, so
    the speed is right and so is the score."""
    result = graded("rescale-unguarded-infinity")
    assert result.score == pytest.approx(10) and not result.cells
    assert not any(q.mistakes for q in result.questions)


# --- The real cause, first ----------------------------------------------------------------------


def _first_lines(section: str, n: int = 2) -> list[str]:
    return [ln.strip() for ln in section.splitlines()[:n]]


def test_a_crashed_answer_cell_is_named_with_its_exception_line_and_cell():
    result = graded("crashed-answer-cell")
    assert scores(result) == {"2.1": 3, "2.2": 0, "2.3": 4}
    cause = "Cause: cell 10 raised KeyError: 'tf' at line 8: `T, t_mid = numbers[\"tf\"], 7.5`"
    section = detail_sections(terminal(result))["2.2"]
    assert _first_lines(section, 1) == [cause]
    assert "not done yet" not in section and "not answered" not in section
    assert "not assigned: cell 10 raised KeyError: 'tf' before it was" in section
    assert results_output(result, "2.2").startswith(cause)


def test_a_failed_import_is_named_with_the_module_the_name_and_the_replacement():
    result = graded("cumtrapz-import")
    assert scores(result) == {"2.1": 0, "2.2": pytest.approx(1.2), "2.3": 4}
    report = terminal(result)
    sections = detail_sections(report)
    assert _first_lines(sections["2.1"]) == [
        "Cause: `flat_to_state_input` was never defined: cell 7 raised ImportError: cannot "
        "import name 'cumtrapz' from 'scipy.integrate' at line 1: "
        "`from scipy.integrate import cumtrapz`",
        next(r.text for r in REMOVED if r.name == "cumtrapz"),
    ]
    assert "cumulative_trapezoid" in sections["2.1"]
    assert "is not defined after running the notebook" not in report  # not "a missing function"
    # The cell that then calls the function says why it is not defined.
    assert _first_lines(sections["2.2"])[1].startswith(
        "`flat_to_state_input` is not defined because cell 7 raised ImportError: cannot import "
        "name 'cumtrapz' from 'scipy.integrate' before defining it."
    )
    assert "cumulative_trapezoid" in results_output(result, "2.1")
    assert gradescope(result)["extra_data"]["causes"]["2.1"][0].startswith("`flat_to_state_input`")


def test_np_math_is_named_with_what_replaces_it():
    result = graded("np-math")
    assert scores(result) == {"2.1": 0, "2.2": pytest.approx(1.2), "2.3": 4}
    sections = detail_sections(terminal(result))
    first = _first_lines(sections["2.1"])
    assert first[0] == (
        "Cause: every call raised AttributeError: module 'numpy' has no attribute 'math' at "
        "cell 7, line 21 in flat_to_state_input: `theta = np.math.atan2(yd, xd)  # "
        "quadrant-correct heading`"
    )
    assert first[1] == next(r.text for r in REMOVED if r.name == "math")
    assert "NumPy 2.0 removed it" in sections["2.2"]  # 2.2's cell called it too
    assert "NumPy 2.0 removed it" in results_output(result, "2.1")


def test_a_one_element_array_stored_into_an_element_is_explained():
    result = graded("array-into-element")
    assert scores(result) == {"2.1": 3, "2.2": 3, "2.3": 0}
    first = _first_lines(detail_sections(terminal(result))["2.3"])
    assert first[0].startswith(
        "Cause: every call raised ValueError: setting an array element with a sequence. at "
        "cell 13, line 19 in unicycle_trajectory: `x[i] = poly_eval(ax, t[i : i + 1])"
    )
    assert first[1] == explain("ValueError", "setting an array element with a sequence.")
    assert "one-element array" in first[1]


def test_removed_apis_are_explained_from_their_messages():
    assert "cumulative_trapezoid" in explain(
        "ImportError", "cannot import name 'cumtrapz' from 'scipy.integrate' (/x/__init__.py)"
    )
    assert "use float" in explain(
        "AttributeError", "module 'numpy' has no attribute 'float'.\n`np.float` was a ..."
    )
    assert "np.nan" in explain("AttributeError", "`np.NaN` was removed in the NumPy 2.0 release.")
    assert "numpy's own functions" in explain(
        "TypeError", "only 0-dimensional arrays can be converted to Python scalars"
    )
    assert explain("ZeroDivisionError", "division by zero") == ""
    assert explain("AttributeError", "module 'numpy' has no attribute 'arctan3'") == ""


# --- Failing calls that reproduce ---------------------------------------------------------------


def test_every_call_prints_as_text_that_gives_back_its_exact_arguments():
    for ex in EXERCISES.values():
        for q in ex.questions:
            if q.kind != "function":
                continue
            for case in (*q.public, *hidden_cases(ex, 7)[q.qid]):
                text = case.call_text(q.name)
                assert text.startswith(f"{q.name}(") and text.endswith(")")
                args = eval(f"({text[len(q.name) + 1 : -1]},)", {"np": np})
                for mine, theirs in zip(args, case.call_args(), strict=True):
                    assert type(mine) is type(theirs), text
                    assert np.array_equal(np.asarray(mine), np.asarray(theirs)), text


def test_exact_values_print_symbolically_and_the_rest_in_full():
    assert literal(-math.pi / 2) == "-np.pi / 2"
    assert literal(3 * math.pi / 4) == "3 * np.pi / 4"
    assert literal(2 / 15) == "2 / 15"
    assert literal(-1.5708) == "-1.5708"  # a rounded pi/2 stays what it is
    assert literal(0.1 + 0.2) == "0.30000000000000004"
    assert literal(np.linspace(0.0, 8.0, 25)) == "np.linspace(0.0, 8.0, 25)"
    assert literal(np.array([0.0, 0.7])) == "np.array([0.0, 0.7])"


def test_a_failing_call_in_the_report_and_in_results_json_is_the_exact_call():
    result = graded("duration-hard-coded")
    call = (
        "quarter turn: unicycle_trajectory([1.0, 2.0, 0.0, 1.0], [4.0, -1.0, -np.pi / 2, 0.5], "
        "8.0, np.linspace(0.0, 8.0, 25))"
    )
    assert f"FAIL {call}" in terminal(result)
    assert f"FAIL {call}" in results_output(result, "2.3")
    calls = [ln for ln in terminal(result).splitlines() if "FAIL" in ln and "np.pi" in ln]
    assert calls and not [ln for ln in calls if "1.5708" in ln]


# --- Hints that explain each other away ---------------------------------------------------------


def test_the_arctan_heading_does_not_also_get_the_turn_rate_sign_hint():
    result = graded("atan-heading-turn-rate")
    assert question(result, "2.1").mistakes == ["atan"]
    sign = CATALOGUE["omega-sign"]
    for text in (terminal(result), results_output(result, "2.1")):
        assert sign.message not in text and sign.short not in text
        assert CATALOGUE["atan"].message in text
    # Its turn rate is wrong (flipped where xd < 0): the heading's side effect, named as such.
    flipped = [
        o for g in question(result, "2.1").groups for _, o in g.cases if "omega:" in o.problem
    ]
    assert flipped and all(o.mistakes == ("atan",) for o in flipped)


# --- Time limits that fit the question ----------------------------------------------------------


def test_a_correct_solution_that_loops_over_30001_points_gets_full_marks():
    result = graded("stretch-sampled-in-a-loop")
    assert result.score == pytest.approx(10) and not result.limits and not result.cells
    # The question allows its cell four times the usual 30 s, and its text says so.
    q = EXERCISES["ex3"].question("3.3")
    assert Limits().for_question(q.time_factor)[0] == 120
    text = cache.ROOT.joinpath("solutions", "ex3_timescaling.ipynb").read_text()
    assert "30,001 times" in text and "up to 2 minutes" in text


def test_a_time_limit_names_the_cell_and_the_running_line_and_suggests_vectorising():
    result = graded("stretch-sampled-in-a-loop-short-limits")  # 1 s per cell, 4 s for 3.3's
    assert scores(result) == {"3.1": 2, "3.2": 2, "3.3": 0, "3.4": 3}
    report = terminal(result)
    cause = _first_lines(detail_sections(report)["3.3"])
    assert cause[0].startswith("Cause: cell 13 hit the time limit of this cell (4 s) while running")
    assert "acceleration" in cause[0] or "speed_and_turn_rate" in cause[0]
    assert "vectorise" in cause[1]
    limit = [ln for ln in report.splitlines() if ln.startswith("LIMIT:")]
    assert limit == ["LIMIT: cell 13 hit the time limit of this cell (4 s)"]
    after = report.splitlines()[report.splitlines().index(limit[0]) + 1]
    assert after.strip().startswith("while running") and "vectorise" in after


# --- New named mistakes: each with its picture --------------------------------------------------


ZERO_OVER_ZERO = next(m for m in WRONG if m.name == "rescale-zero-over-zero")


@pytest.mark.parametrize("mutant", [*REAL, ZERO_OVER_ZERO], ids=lambda m: m.name)
def test_each_real_mistake_comes_with_a_picture_of_the_students_result(mutant):
    result = graded(mutant.name)
    ((qid, _),) = mutant.mistakes.items()
    q = question(result, qid)
    assert q.picture and q.figure is not None
    roles = {s.role for p in q.figure.panels for s in p.series}
    roles |= {a.role for p in q.figure.panels for a in p.arrows}
    assert "student" in roles
    image = matplotlib.image.imread(q.picture)
    assert image.shape[0] > 300 and image.shape[1] > 500


def test_a_value_that_is_not_a_number_is_marked_in_the_picture():
    result = graded("speed-from-sin")
    figure = question(result, "2.1").figure
    labels = [label for p in figure.panels for label in feedback_plot._labels(p)]
    assert "yours: not a number (NaN)" in labels


@pytest.mark.parametrize("name", ["speed-from-sin", "duration-hard-coded", "stretch-with-T-15"])
def test_pictures_are_filled_by_their_content(name):
    """No more than a fifth of a picture's rows, or of its columns, is blank."""
    result = graded(name)
    for q in result.questions:
        if q.picture:
            white = np.all(matplotlib.image.imread(q.picture)[..., :3] > 0.97, axis=2)
            assert white.all(axis=1).mean() < 0.2 and white.all(axis=0).mean() < 0.2, q.qid
