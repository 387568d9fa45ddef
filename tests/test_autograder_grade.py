"""The grader on real notebooks: solutions, untouched exercises, wrong and broken submissions.

Every grading starts a kernel, so each notebook is graded once per test session and shared by
the tests that look at it (``graded``, from :mod:`submissions.cache`).
"""

import json
from pathlib import Path

import jsonschema
import nbformat
import numpy as np
import pytest
from submissions import cache
from submissions.inprocess import exec_notebook
from submissions.mutants import FILES, MISTAKES_DIVIDE_BY_ZERO, WRONG
from submissions.sections import detail_sections

from autograder.check import evaluate
from autograder.exercises import EXERCISES
from autograder.reporting.report import gradescope, limit_sentence, not_graded, terminal
from autograder.running.grade import CannotGrade, grade_file, hidden_cases

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = json.loads((ROOT / "autograder" / "data" / "gradescope_results.schema.json").read_text())


class Gradings:
    """``get(name)`` returns (path, GradeResult), each submission graded once per session."""

    @staticmethod
    def get(name: str):
        return cache.graded(name)


@pytest.fixture(scope="module")
def graded():
    return Gradings()


def scores(result):
    return {q.qid: q.score for q in result.questions}


@pytest.mark.parametrize("key", sorted(FILES))
def test_solutions_score_full_marks_with_no_cell_problems(graded, key):
    _, result = graded.get(f"solution:{key}")
    assert result.max_score == EXERCISES[key].max_score == 10
    assert result.score == pytest.approx(10)
    assert not result.cells and not result.unfinished
    assert all(g.passed == len(g.cases) for q in result.questions for g in q.groups)


@pytest.mark.parametrize("key", sorted(FILES))
def test_untouched_exercises_score_zero_and_run_to_the_end(graded, key):
    path, result = graded.get(f"exercise:{key}")
    assert result.score == 0
    assert all(q.summary.startswith("not done yet") for q in result.questions), [
        q.summary for q in result.questions
    ]
    # Nothing but the stubs raised, and every stub that raised is tagged for nbval.
    assert not result.cells
    nb = nbformat.read(path, as_version=4)
    tagged = {
        i for i, c in enumerate(nb.cells, 1) if "raises-exception" in c.metadata.get("tags", [])
    }
    assert set(result.unfinished) <= tagged
    top_level = [q for q in EXERCISES[key].questions if q.kind == "value"]
    assert len(result.unfinished) == len(top_level)
    assert "still raises NotImplementedError" in terminal(result) or not top_level


@pytest.mark.parametrize("mutant", WRONG, ids=lambda m: m.name)
def test_wrong_submission_loses_exactly_the_question_it_gets_wrong(graded, mutant):
    _, result = graded.get(f"mutant:{mutant.name}")
    ex = EXERCISES[mutant.exercise]
    got = scores(result)
    for q in ex.questions:
        if q.qid in mutant.wrong:
            assert got[q.qid] < q.points, f"{q.qid} should lose points ({mutant.description})"
        else:
            assert got[q.qid] == q.points, f"{q.qid} should keep full marks ({mutant.description})"
    sections = detail_sections(terminal(result))
    assert set(sections) == set(mutant.wrong)
    for qid in mutant.wrong:
        assert "FAIL" in sections[qid] and "got" in sections[qid]


def test_a_failure_shows_case_got_expected_and_tolerance_before_any_traceback(graded):
    _, result = graded.get("mutant:atan-instead-of-atan2")
    text = detail_sections(terminal(result))["2.1"]
    # Moving left: arctan puts the heading in the wrong half-plane.
    block = text[text.index("FAIL moving left and down") :]
    lines = [ln.strip() for ln in block.splitlines()[:6]]
    assert lines[1] == "why        xd < 0: arctan(yd / xd) is off by pi here"
    assert lines[2].startswith("got") and "0.463648" in lines[2]
    assert lines[3].startswith("expected") and "-2.67795" in lines[3]
    assert lines[4].startswith("tolerance") and "modulo 2 pi" in lines[4]
    # The case at t = 0 divides by xd = 0: the exception comes after the case and what it got.
    block = text[text.index("FAIL homework, t = 0") :]
    order = [block.index(w) for w in ("got", "raised ZeroDivisionError", "traceback:")]
    assert order == sorted(order)


def test_grading_the_same_file_twice_gives_the_same_result(graded):
    path, first = graded.get("mutant:atan-instead-of-atan2")
    again = grade_file(path, pictures=cache.pictures("mutant:atan-instead-of-atan2"))
    a, b = gradescope(first), gradescope(again)
    a.pop("execution_time"), b.pop("execution_time")
    assert a == b
    # Which hidden cases fail depends on the quadrants drawn for this file: it is seeded by it.
    assert first.seed == again.seed


def test_hidden_cases_depend_on_the_seed():
    ex = EXERCISES["ex2"]
    one, two = hidden_cases(ex, 1), hidden_cases(ex, 2)
    assert one == hidden_cases(ex, 1)
    assert one["2.1"] != two["2.1"] and one["2.3"] != two["2.3"]


def test_wrong_types_shapes_and_nan_get_their_own_messages(graded):
    _, result = graded.get("mutant:wrong-types")
    assert result.score == 0
    problems = {q.qid: {o.problem for g in q.groups for _, o in g.cases} for q in result.questions}
    assert any("expected numbers; got a string" in p for p in problems["1.1"])
    assert "wrong shape: expected shape (4,), got shape (3,)" in problems["1.2"]
    assert any(
        p.startswith("got nan at index [0]: expected a finite number") for p in problems["1.3"]
    )


def test_renamed_and_deleted_functions_are_named_in_the_report(graded):
    _, result = graded.get("mutant:renamed-and-deleted")
    assert scores(result) == {"1.1": 2, "1.2": 0, "1.3": 0}
    by_qid = {q.qid: q.summary for q in result.questions}
    assert "`cubic_coeffs` is not defined" in by_qid["1.2"]
    assert "found `cubic_coeff`: was it renamed?" in by_qid["1.2"]
    assert "`quintic_coeffs` is not defined" in by_qid["1.3"]
    assert "was its cell deleted" in by_qid["1.3"]
    # The self-checks of the missing functions fail with a NameError: reported, not fatal.
    assert {c.error.split(":")[0] for c in result.cells} == {"raised NameError"}


def test_reordered_cells_and_a_raising_cell_still_grade_fully(graded):
    _, result = graded.get("mutant:reordered-and-raising")
    assert result.score == pytest.approx(10)
    errors = sorted(c.error for c in result.cells)
    assert errors[0].startswith("raised NameError: name 'flat_to_state_input'")
    assert errors[1] == "raised ZeroDivisionError: division by zero"


def test_a_kernel_that_dies_is_a_graded_outcome(graded):
    _, result = graded.get("mutant:kernel-killers")
    # The cell calling os._exit is skipped on a re-run; the function that calls it scores 0.
    assert scores(result) == {"3.1": 2, "3.2": 2, "3.3": 3, "3.4": 0}
    q34 = next(q for q in result.questions if q.qid == "3.4")
    assert "the kernel died while retime_coeffs was being graded" in q34.summary
    died = [c for c in result.cells if c.status == "died"]
    assert [c.first_line for c in died] == ["import os", "from autograder.check import check"]
    assert all("run again from the top without this cell" in c.note for c in died)


def test_endless_loops_are_cut_off_and_the_rest_is_graded(graded):
    _, result = graded.get("mutant:infinite-loops")
    assert scores(result) == {"3.1": 0, "3.2": 2, "3.3": 3, "3.4": 3}
    q31 = next(q for q in result.questions if q.qid == "3.1")
    assert {o.problem for g in q31.groups for _, o in g.cases} == {"did not return within 0.3 s"}
    status = {c.first_line: c.status for c in result.cells}
    assert status["while True:"] == "timeout"
    assert status["import time"] == "unresponsive"  # swallows KeyboardInterrupt: kernel replaced


AGREEMENT = (
    [f"solution:{k}" for k in sorted(FILES)]
    + [f"exercise:{k}" for k in sorted(FILES)]
    + [pytest.param(f"mutant:{m.name}", marks=MISTAKES_DIVIDE_BY_ZERO) for m in WRONG]
)


@pytest.mark.parametrize("name", AGREEMENT)
def test_self_check_and_grader_agree_on_the_public_cases(graded, name):
    path, result = graded.get(name)
    ns = exec_notebook(path)
    for q in result.questions:
        answers = [ns.get(n) for n in q.names]
        mine = evaluate(q.qid, *answers, student_id=ns.get("STUDENT_ID", ""))
        group = next(g for g in q.groups if g.kind in ("public", "answers"))
        grader = [o.passed for _, o in group.cases]
        if mine.status == "not_done":
            assert not any(grader)
        else:
            assert [o.passed for _, o in mine.outcomes] == grader, q.qid


@pytest.mark.parametrize(
    "name", ["solution:ex1", "exercise:ex2", "mutant:hand-a2-a3-swapped", "mutant:kernel-killers"]
)
def test_results_json_follows_gradescope_schema(graded, name):
    _, result = graded.get(name)
    out = gradescope(result)
    jsonschema.validate(out, SCHEMA)
    assert out["score"] == pytest.approx(sum(t["score"] for t in out["tests"]))
    assert out["score"] == pytest.approx(result.score, abs=1e-3)
    assert sum(t["max_score"] for t in out["tests"]) == pytest.approx(10)
    for t in out["tests"]:
        hidden = "hidden cases" in t["name"] or "property checks" in t["name"]
        assert t["visibility"] == ("after_published" if hidden else "visible")


def test_results_json_does_not_reveal_expected_by_hand_answers(graded):
    _, result = graded.get("mutant:hand-a2-a3-swapped")
    answers = next(t for t in gradescope(result)["tests"] if t["name"].startswith("1.1"))
    assert answers["score"] == pytest.approx(1.0)  # a0 and a1 right, a2 and a3 swapped
    lines = [ln.strip() for ln in answers["output"].splitlines()]
    assert "FAIL a_hand[2] (a2)" in lines
    assert not [ln for ln in lines if ln.startswith("expected")]
    assert "expected   2.5" in terminal(result)  # the instructor's report shows it


def test_unreadable_submissions_are_graded_zero_with_the_reason(tmp_path):
    cases = {
        "ex1_empty.ipynb": (b"", "the file is empty"),
        "ex1_cut.ipynb": (b'{"cells": [', "not valid JSON"),
        "ex1_list.ipynb": (b"[1, 2, 3]", "JSON but not a Jupyter notebook"),
        "ex1_script.py": (b"import numpy as np\n", "It looks like Python source"),
        "ex1_binary.ipynb": (bytes([0xFF, 0xFE, 0x00, 0x81]), "not text"),
    }
    for name, (data, reason) in cases.items():
        path = tmp_path / name
        path.write_bytes(data)
        result = grade_file(path, exercise="ex1")
        assert result.score == 0 and result.max_score == 10
        assert reason in result.problems[0], name
        assert f"NOT GRADED: {result.problems[0]}" in terminal(result)
        jsonschema.validate(gradescope(result), SCHEMA)


def test_a_notebook_of_another_exercise_scores_nothing_and_says_which(tmp_path):
    result = grade_file(ROOT / "solutions" / FILES["ex2"], exercise="ex1")
    assert result.score == 0
    assert "this notebook is exercise ex2" in result.problems[0]
    assert "submit ex1_cubic.ipynb instead" in result.problems[0]


def test_when_the_exercise_cannot_be_told_the_grader_refuses_with_the_reason(tmp_path):
    nb = nbformat.read(ROOT / "solutions" / FILES["ex1"], as_version=4)
    nb.metadata["trajgen"]["exercise"] = "ex9"
    path = tmp_path / "homework.ipynb"
    nbformat.write(nb, path)
    with pytest.raises(CannotGrade, match="unknown exercise 'ex9'"):
        grade_file(path)
    del nb.metadata["trajgen"]
    nbformat.write(nb, path)
    with pytest.raises(CannotGrade, match="pass --exercise ex1|ex2|ex3"):
        grade_file(path)
    with pytest.raises(CannotGrade, match="cannot read"):
        grade_file(tmp_path / "missing.ipynb")
    jsonschema.validate(not_graded("no kernel"), SCHEMA)


def test_hidden_cases_are_not_the_public_ones():
    for ex in EXERCISES.values():
        hidden = hidden_cases(ex, 12345)
        for q in ex.questions:
            if q.kind == "function":
                public = {json.dumps(c.args) for c in q.public}
                assert public.isdisjoint(json.dumps(c.args) for c in hidden[q.qid])
                assert len(hidden[q.qid]) >= 4
                for c in hidden[q.qid]:  # the reference answers each, finitely
                    assert all(np.all(np.isfinite(v)) for v in q.expected(c))


def test_a_limit_is_reported_with_where_it_was_hit_and_what_was_measured():
    lim = {"limit": "disk", "cell": 6, "text": "the disk limit (50 MB written)"}
    assert limit_sentence(lim) == "cell 6 hit the disk limit (50 MB written)"
    measured = {**lim, "detail": "80 MB written"}
    assert limit_sentence(measured) == "cell 6 hit the disk limit (50 MB written): 80 MB written"
    grading = limit_sentence({**measured, "cell": 0}, "the grading cells")
    assert grading == "the grading cells hit the disk limit (50 MB written): 80 MB written"
