"""The authoring guide's example exercise (``tests/example_exercise/``), in a scratch course: it
joins the grader through ``AUTOGRADER_EXERCISES`` alone, and is generated, graded, self-checked
and has its named mistake recognised like the course's own, so the guide cannot go stale."""

import io
import json
import shutil
from contextlib import redirect_stdout
from pathlib import Path

import nbformat
import pytest

import autograder.check as selfcheck
from autograder import exercises
from autograder.authoring import generate as gen
from autograder.check import evaluate, variants, your_numbers
from autograder.exercises import CATALOGUE, EXERCISES
from autograder.reporting.report import gradescope, terminal
from autograder.running.grade import grade_file

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "tests" / "example_exercise"
NOTEBOOK = "ex9_speed_limit.ipynb"
GUIDE = ROOT / "autograder" / "README.md"


@pytest.fixture
def course(tmp_path, monkeypatch):
    """A scratch course holding only the example: its solution, and what generate writes."""
    monkeypatch.setenv(exercises.ENV, str(EXAMPLE))
    (tmp_path / "solutions").mkdir()
    shutil.copy(EXAMPLE / NOTEBOOK, tmp_path / "solutions" / NOTEBOOK)
    gen.generate(tmp_path / "solutions", tmp_path / "exercises", tmp_path / "public_cases.json")
    monkeypatch.setattr(selfcheck, "DATA", tmp_path / "public_cases.json")
    selfcheck.public_cases.cache_clear()
    yield tmp_path
    selfcheck.public_cases.cache_clear()


def test_the_example_joins_the_grader_only_when_its_folder_is_named(monkeypatch):
    assert "ex9" not in EXERCISES and "average-speed" not in CATALOGUE  # not in the course
    monkeypatch.setenv(exercises.ENV, str(EXAMPLE))
    assert EXERCISES["ex9"].filename == NOTEBOOK
    assert CATALOGUE["average-speed"].short == "average speed for the peak"


def test_generate_writes_the_student_notebook_and_the_public_cases(course):
    nb = nbformat.read(course / "exercises" / NOTEBOOK, as_version=4)
    stubs = [c.source for c in nb.cells if "question" in c.metadata.get("trajgen", {})]
    assert len(stubs) == 2 and all("raise NotImplementedError(" in s for s in stubs)
    assert "v_peak = None  # your answer" in stubs[0]
    data = json.loads((course / "public_cases.json").read_text())["questions"]
    assert {"9.1", "9.2"} <= set(data)
    (first, _) = data["9.2"]["cases"]
    assert first["expected"] == [6.0] and first["mistakes"] == {"average-speed": [[4.0]]}
    assert set(data["9.1"]["items"][0]) == {"name", "description", "tol", "elementwise", "labels"}


def test_the_solution_scores_full_marks_and_the_untouched_exercise_nothing(course):
    solved = grade_file(course / "solutions" / NOTEBOOK)
    assert (solved.score, solved.max_score) == (5.0, 5.0)
    untouched = grade_file(course / "exercises" / NOTEBOOK)
    assert untouched.score == 0 and untouched.cells == []
    assert [q.summary for q in untouched.questions] == [
        "not done yet: v_peak not answered",
        "not done yet: `travel_time` still raises NotImplementedError",
    ]


def test_the_named_mistake_loses_its_points_with_its_message_and_a_picture(course):
    nb = nbformat.read(course / "solutions" / NOTEBOOK, as_version=4)
    for cell in nb.cells:  # the average speed taken for the peak, in both answers
        cell.source = cell.source.replace("1.5 * d / ", "d / ")
    path = course / "mistaken" / NOTEBOOK
    path.parent.mkdir()
    nbformat.write(nb, path)
    result = grade_file(path, pictures=course / "pictures")
    assert result.score == 0
    assert {q.qid: q.mistakes for q in result.questions} == {
        "9.1": ["average-speed"],
        "9.2": ["average-speed"],
    }
    report = terminal(result)
    assert report.count(f"Likely mistake: {CATALOGUE['average-speed'].text}") == 2
    assert "looks like average speed for the peak" in report
    assert (course / "pictures" / "feedback-9.2.png").is_file()
    assert gradescope(result)["extra_data"]["mistakes"] == {
        "9.1": ["average-speed"],
        "9.2": ["average-speed"],
    }


def test_the_self_check_runs_the_example_with_the_students_numbers(course):
    assert evaluate("9.2", lambda d, v_max: 1.5 * d / v_max).status == "pass"
    wrong = evaluate("9.2", lambda d, v_max: d / v_max)
    assert (wrong.status, wrong.mistakes) == ("fail", ["average-speed"])
    n = variants.numbers("ex9", "alice")
    assert n != variants.numbers("ex9", "")
    assert evaluate("9.1", 1.5 * n["d"] / n["T"], student_id="alice").status == "pass"
    wrong = evaluate("9.1", n["d"] / n["T"], student_id="alice")
    assert (wrong.status, wrong.mistakes) == ("fail", ["average-speed"])
    out = io.StringIO()
    with redirect_stdout(out):
        your_numbers("ex9", "alice")
    assert out.getvalue().splitlines() == [
        "Your numbers for exercise 9 (STUDENT_ID 'alice'):",
        f"  question 9.1: a move of d = {n['d']:g} m in T = {n['T']:g} s",
    ]


def test_the_guide_shows_the_example_module_as_it_is():
    guide = GUIDE.read_text(encoding="utf-8")
    module = (EXAMPLE / "ex9.py").read_text(encoding="utf-8")
    assert f"```python\n{module}```\n" in guide
    for name in ("tests/example_exercise/", "AUTOGRADER_EXERCISES", "test_autograder_example.py"):
        assert name in guide
