"""The Gradescope autograder zip, unpacked into an /autograder-style tree and run as Gradescope
runs it: ``run_autograder`` on a submission, then ``results/results.json`` validated."""

import json
import os
import stat
import subprocess
import sys
import zipfile
from importlib import metadata
from pathlib import Path

import jsonschema
import nbformat
import pytest
from submissions.mutants import FILES, WRONG, write

from autograder.cli import main
from autograder.exercises import EXERCISES
from autograder.reporting.gradescope import REQUIREMENTS

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = json.loads((ROOT / "autograder" / "data" / "gradescope_results.schema.json").read_text())
EX3 = "ex3_timescaling.ipynb"


@pytest.fixture(scope="module")
def zip_path(tmp_path_factory):
    out = tmp_path_factory.mktemp("build") / "gradescope.zip"
    roster = out.with_name("roster.txt")
    roster.write_text("s1234567\ns7654321  # two students\n")
    args = ["gradescope", "--out", str(out), "--exercise", "ex3", "--timeout", "10"]
    assert main([*args, "--roster", str(roster)]) == 0
    return out


def unpack(zip_path: Path, where: Path) -> Path:
    root = where / "autograder"
    for name in ("source", "submission", "results"):
        (root / name).mkdir(parents=True)
    with zipfile.ZipFile(zip_path) as z:
        z.extractall(root / "source")
        for info in z.infolist():  # zipfile does not restore modes
            mode = (info.external_attr >> 16) & 0o777
            if mode:
                os.chmod(root / "source" / info.filename, mode)
    return root


def run_autograder(root: Path, python: str = sys.executable):
    env = dict(os.environ, AUTOGRADER_ROOT=str(root), AUTOGRADER_PYTHON=python)
    proc = subprocess.run(
        ["bash", str(root / "source" / "run_autograder")],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    data = json.loads((root / "results" / "results.json").read_text())
    jsonschema.validate(data, SCHEMA)
    return data, proc


def test_the_zip_holds_setup_run_autograder_and_the_grader_with_its_hidden_material(zip_path):
    with zipfile.ZipFile(zip_path) as z:
        infos = {i.filename: i for i in z.infolist()}
        config = json.loads(z.read("config.json"))
        requirements = z.read("requirements.txt").decode().split()
        setup = z.read("setup.sh")
    names = set(infos)
    for name in ("setup.sh", "run_autograder"):
        assert name in names and (infos[name].external_attr >> 16) & 0o111
    assert {
        "autograder/exercises/ex3.py",
        "autograder/running/grade.py",
        "autograder/sandbox/__init__.py",
    } <= names
    assert {"trajgen/polynomial.py", "trajgen/timescaling.py"} <= names
    assert not [n for n in names if n.startswith(("solutions/", "tests/", "trajgen/widgets"))]
    assert requirements == [f"{n}=={metadata.version(n)}" for n in REQUIREMENTS]
    assert config["exercise"] == "ex3" and config["limits"]["cell"] == 10
    assert config["roster"] == ["s1234567", "s7654321"]
    assert stat.S_IMODE(zip_path.stat().st_mode) == 0o600  # it holds the hidden cases
    check = subprocess.run(["bash", "-n"], input=setup, capture_output=True)
    assert check.returncode == 0, check.stderr


def test_the_same_tree_builds_the_same_zip(zip_path, tmp_path):
    again = tmp_path / "again.zip"
    roster = zip_path.with_name("roster.txt")
    args = ["gradescope", "--out", str(again), "--exercise", "ex3", "--timeout", "10"]
    assert main([*args, "--roster", str(roster)]) == 0
    assert again.read_bytes() == zip_path.read_bytes()


def test_run_autograder_grades_the_submission_into_results_json(zip_path, tmp_path):
    root = unpack(zip_path, tmp_path)
    mutant = next(m for m in WRONG if m.name == "stretch-from-turn-rate-alone")
    write(mutant, tmp_path / "m").rename(root / "submission" / EX3)
    data, proc = run_autograder(root)
    assert data["score"] == 7.0
    assert [t["number"] for t in data["tests"] if t["status"] == "failed"] == ["3.3.1"]
    assert data["extra_data"]["exercise"] == "ex3"
    assert "3.3  stretching the homework trajectory" in proc.stdout  # the instructor's log
    if os.geteuid() == 0:  # the kernel was isolated by its own view, not by changed modes
        assert "not isolated" not in data["output"]
        assert stat.S_IMODE((root / "source").stat().st_mode) == 0o755


def test_a_crashing_submission_still_gets_a_results_json(zip_path, tmp_path):
    root = unpack(zip_path, tmp_path)
    nb = nbformat.read(ROOT / "solutions" / EX3, as_version=4)
    nb.cells.insert(1, nbformat.v4.new_code_cell("import os\nos._exit(1)"))
    nb.cells.insert(2, nbformat.v4.new_code_cell("import ctypes\nctypes.string_at(0)"))  # segfault
    for c in nb.cells:
        if c.metadata.get("trajgen", {}).get("question") == "3.4":
            c.source = "import os\n\ndef retime_coeffs(coeffs, k):\n    os._exit(1)"
    nbformat.write(nb, root / "submission" / EX3)
    data, _ = run_autograder(root)
    assert data["score"] == 7.0  # 3.1-3.3 as in the solution; 3.4 lost with its kernel
    assert "the kernel died while retime_coeffs was being graded" in json.dumps(data["tests"])
    assert "cell 2 (`import os`) ended the kernel" in data["output"]


def test_a_submission_without_a_notebook_gets_a_results_json_that_says_so(zip_path, tmp_path):
    root = unpack(zip_path, tmp_path)
    (root / "submission" / "answers.py").write_text("k_hw = 1.8\n")
    data, _ = run_autograder(root)
    assert data["score"] == 0
    assert (
        data["output"]
        == "NOT GRADED: no Jupyter notebook (.ipynb) was submitted; found: answers.py"
    )


def test_of_several_notebooks_the_assignments_is_graded(zip_path, tmp_path):
    root = unpack(zip_path, tmp_path)
    (root / "submission" / "notes.ipynb").write_text("{}")
    (root / "submission" / EX3).write_bytes((ROOT / "solutions" / EX3).read_bytes())
    data, _ = run_autograder(root)
    assert data["score"] == 10.0
    assert f"2 notebooks were submitted ({EX3}, notes.ipynb); graded {EX3}" in data["output"]


def test_when_the_grader_cannot_even_start_results_json_says_so(zip_path, tmp_path):
    root = unpack(zip_path, tmp_path)
    (root / "submission" / EX3).write_bytes((ROOT / "solutions" / EX3).read_bytes())
    data, _ = run_autograder(root, python="/bin/false")
    assert data["score"] == 0
    assert data["output"].startswith("NOT GRADED: the autograder stopped before it could write")


@pytest.mark.parametrize("key", sorted(EXERCISES))
def test_every_exercise_has_a_zip_that_grades_its_solution_in_full(key, tmp_path):
    out = tmp_path / "gradescope.zip"
    assert main(["gradescope", "--out", str(out), "--exercise", key, "--timeout", "10"]) == 0
    with zipfile.ZipFile(out) as z:
        assert f"autograder/exercises/{key}.py" in z.namelist()
        assert json.loads(z.read("config.json"))["exercise"] == key
    root = unpack(out, tmp_path)
    (root / "submission" / FILES[key]).write_bytes((ROOT / "solutions" / FILES[key]).read_bytes())
    data, proc = run_autograder(root)
    assert data["score"] == 10.0 and data["extra_data"]["exercise"] == key
    assert all(t["status"] == "passed" for t in data["tests"]), proc.stdout[-2000:]
