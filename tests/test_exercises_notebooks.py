"""The exercise and solution notebooks agree with the grader's idea of each exercise."""

import re
from pathlib import Path

import nbformat
import pytest

from autograder.authoring.generate import imports_trajgen
from autograder.exercises import EXERCISES
from autograder.exercises.ex1 import HAND

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "solutions").glob("ex*.ipynb")) + sorted(
    (ROOT / "exercises").glob("ex*.ipynb")
)


def ids(p):
    return f"{p.parent.name}/{p.name}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=ids)
def test_notebook_names_its_exercise_and_the_python3_kernel(path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    key = nb.metadata["trajgen"]["exercise"]
    assert EXERCISES[key].filename == path.name
    assert nb.metadata["kernelspec"]["name"] == "python3"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=ids)
def test_no_cell_imports_the_reference_implementation(path):
    nb = nbformat.read(path, as_version=4)
    assert not [
        i for i, c in enumerate(nb.cells) if c.cell_type == "code" and imports_trajgen(c.source)
    ]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=ids)
def test_each_answer_is_followed_by_its_self_check_and_headed_by_its_points(path):
    nb = nbformat.read(path, as_version=4)
    ex = EXERCISES[nb.metadata["trajgen"]["exercise"]]
    code = [c for c in nb.cells if c.cell_type == "code"]
    for q in ex.questions:
        i = next(
            k for k, c in enumerate(code) if c.metadata.get("trajgen", {}).get("question") == q.qid
        )
        after = code[i + 1]
        assert after.metadata["trajgen"]["self_check"] == q.qid
        assert after.source.splitlines()[0] == "from autograder.check import check"
        assert after.source.splitlines()[-1] == f'check("{q.qid}", {", ".join(q.names)})'
        heading = [
            c.source.splitlines()[0]
            for c in nb.cells
            if c.cell_type == "markdown" and c.source.startswith(f"## Question {q.qid}:")
        ]
        assert len(heading) == 1
        points = re.search(r"\((\d+) points?\)$", heading[0])
        assert points and float(points.group(1)) == q.points, heading[0]
    total = re.search(r"\*\*(\d+) points\.\*\*", nb.cells[0].source)
    assert total and float(total.group(1)) == ex.max_score


def test_the_by_hand_cubic_differs_from_the_chapters_worked_example_and_is_stated():
    chapter = {"x0": 0.0, "xdot0": 1.0, "xf": 4.0, "xdotf": 0.0, "T": 2.0}
    assert all(HAND[k] != chapter[k] for k in ("x0", "xdot0", "xf", "xdotf"))
    nb = nbformat.read(ROOT / "exercises" / "ex1_cubic.ipynb", as_version=4)
    text = next(c.source for c in nb.cells if c.source.startswith("## Question 1.1"))
    stated = r"x(0) = 1, \qquad \dot x(0) = -1, \qquad x(2) = 5, \qquad \dot x(2) = 3"
    assert stated in text
    assert (HAND["x0"], HAND["xdot0"], HAND["xf"], HAND["xdotf"], HAND["T"]) == (1, -1, 5, 3, 2)
