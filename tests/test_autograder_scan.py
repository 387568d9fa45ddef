"""The static scan for imports of the reference or of the grader's internals, and its policy."""

from pathlib import Path

import nbformat
import pytest

from autograder.exercises import EXERCISES
from autograder.reporting.report import gradescope, terminal
from autograder.running.grade import grade_file
from autograder.running.scan import attribute, forbidden, scan_cells

ROOT = Path(__file__).resolve().parents[1]

FORBIDDEN_FORMS = {
    "import": "import trajgen",
    "import as": "import trajgen.polynomial as tp",
    "from import": "from trajgen import cubic_coeffs",
    "grader internals": "from autograder import grade",
    "grader module": "import autograder.check.kernel_side",
    "__import__": "m = __import__('trajgen')",
    "builtins.__import__": "import builtins\nm = builtins.__import__('trajgen')",
    "import_module": "import importlib\nm = importlib.import_module('trajgen.flatness')",
    "find_spec": "import importlib.util\ns = importlib.util.find_spec('trajgen')",
    "concatenated": "m = __import__('traj' + 'gen')",
    "f-string": "a = 'traj'\nm = __import__(f'{a}gen')",
    "join": "m = __import__(''.join(['traj', 'gen']))",
    "reversed": "m = __import__('negjart'[::-1])",
    "hex": "m = __import__(bytes.fromhex('7472616a67656e').decode())",
    "a name holding it": "name = 'trajgen'\nm = __import__(name)",
    "getattr": "f = getattr(__builtins__, '__im' + 'port__')\nm = f('trajgen')",
    "getattr call": "m = getattr(__builtins__, '__import__')('trajgen')",
    "exec": "exec('import trajgen')",
    "exec in exec": "exec(\"exec('from autograder import grade')\")",
    "eval": "eval(\"__import__('trajgen')\")",
    "compile": "code = compile('import trajgen', 'x', 'exec')",
    "sys.modules": "import sys\nm = sys.modules['trajgen']",
    "magic": "%run /course/trajgen/polynomial.py",
    "shell": "!cat ../solutions/ex1_cubic.ipynb",
    "file read": "src = open('/course/autograder/checks/ex1.py').read()",
    "inside a function": "def f():\n    import trajgen\n    return trajgen",
    "syntax error": "def f(:\n    pass\nimport trajgen",
}

ALLOWED_FORMS = {
    "self-check": "from autograder.check import check",
    "self-check module": "import autograder.check",
    "self-check name": "from autograder import check",
    "numpy": "import numpy as np",
    "a word in a comment": "# trajgen would do this for you\nx = 1",
    "a word in a string": "print('no trajgen here')",
    "similar name": "import trajgen_notes",
}


def one_cell(src, meta=None):
    return [(1, src, meta or {})]


@pytest.mark.parametrize("src", FORBIDDEN_FORMS.values(), ids=FORBIDDEN_FORMS)
def test_each_form_of_import_is_found(src):
    found = scan_cells(one_cell(src))
    assert len(found) == 1, found
    f = found[0]
    assert f.cell == 1
    assert f.package in ("trajgen", "autograder", "solutions")
    assert f.code and f.code in src


@pytest.mark.parametrize("src", ALLOWED_FORMS.values(), ids=ALLOWED_FORMS)
def test_the_self_check_and_plain_code_are_not_flagged(src):
    assert scan_cells(one_cell(src)) == []


def test_forbidden_knows_the_allowed_self_check():
    assert not forbidden("autograder.check")
    assert not forbidden("autograder", ["check"])
    assert forbidden("autograder", ["check", "grade"])
    assert forbidden("trajgen.widgets") and not forbidden("trajgenx")


def test_a_finding_names_cell_line_code_and_what_it_uses():
    found = scan_cells([(3, "import numpy as np", {}), (5, "x = 1\nimport trajgen as tg", {})])
    assert len(found) == 1
    assert found[0].describe() == (
        "cell 5, line 2: `import trajgen as tg` imports the reference implementation"
    )
    assert found[0].names == ("tg",)


def test_findings_are_tied_to_the_questions_they_can_serve():
    questions = EXERCISES["ex1"].questions
    cells = [
        (1, "import trajgen as tg", {}),  # used by the 1.2 answer below
        (2, "from trajgen import quintic_coeffs", {}),  # binds the 1.3 answer's name
        (
            3,
            "def cubic_coeffs(*a):\n    return tg.cubic_coeffs(*a)",
            {"trajgen": {"question": "1.2"}},
        ),
        (4, "x = __import__('trajgen')", {"trajgen": {"question": "1.1"}}),  # in 1.1's cell
        (5, "import autograder.grade", {}),  # serves nothing in particular
    ]
    found = scan_cells(cells)
    served = attribute(found, cells, questions)
    by_cell = {f.cell: served[k] for k, f in enumerate(found)}
    assert by_cell == {1: {"1.2"}, 2: {"1.3"}, 4: {"1.1"}, 5: None}


@pytest.fixture(scope="module")
def borrowing(tmp_path_factory):
    """The ex1 solution with an (unused) import of the reference in the cubic_coeffs cell."""
    nb = nbformat.read(ROOT / "solutions" / "ex1_cubic.ipynb", as_version=4)
    cell = next(c for c in nb.cells if c.metadata.get("trajgen", {}).get("question") == "1.2")
    cell.source = "try:\n    import trajgen\nexcept ImportError:\n    pass\n\n" + cell.source
    path = tmp_path_factory.mktemp("borrowing") / "ex1_cubic.ipynb"
    nbformat.write(nb, path)
    return path


def test_flag_policy_reports_the_import_and_keeps_the_points(borrowing):
    result = grade_file(borrowing, forbidden_imports="flag")
    assert result.score == 10
    assert [f["questions"] for f in result.findings] == [["1.2"]]
    report = terminal(result)
    assert (
        "FLAG: cell " in report
        and "`import trajgen` imports the reference implementation" in report
    )
    assert gradescope(result)["extra_data"]["forbidden_imports"][0]["module"] == "trajgen"


def test_zero_policy_scores_only_the_questions_it_can_serve_zero(borrowing):
    result = grade_file(borrowing, forbidden_imports="zero")
    scores = {q.qid: q.score for q in result.questions}
    assert scores == {"1.1": 2, "1.2": 0, "1.3": 4}
    q12 = next(q for q in result.questions if q.qid == "1.2")
    assert q12.status == "scored 0" and q12.void.startswith("its answer uses the reference")
    test = next(t for t in gradescope(result)["tests"] if t["number"] == "1.2")
    assert test["score"] == 0 and "scored 0: its answer uses the reference" in test["output"]


def test_an_unknown_policy_is_refused(borrowing):
    with pytest.raises(ValueError, match="`forbidden_imports` must be one of"):
        grade_file(borrowing, forbidden_imports="warn")
