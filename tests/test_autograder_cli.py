"""``python -m autograder grade``: exit status, terminal report and results.json."""

import json
import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest
from submissions.mutants import WRONG, write

from autograder.cli import main
from autograder.exercises import EXERCISES

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = json.loads((ROOT / "autograder" / "data" / "gradescope_results.schema.json").read_text())


def test_grading_a_wrong_submission_exits_zero_and_writes_results_json(tmp_path):
    mutant = next(m for m in WRONG if m.name == "stretch-from-turn-rate-alone")
    nb = write(mutant, tmp_path)
    results = tmp_path / "out" / "results.json"
    proc = subprocess.run(
        [sys.executable, "-m", "autograder", "grade", str(nb), "--json", str(results)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert "3.3  stretching the homework trajectory ...." in out
    assert "Total" in out and "7.00 / 10" in out
    section = out[out.index("\n3.3 stretching the homework trajectory: 0.00 / 3") :]
    assert "FAIL k_hw" in section and "expected   1.80278" in section
    data = json.loads(results.read_text())
    jsonschema.validate(data, SCHEMA)
    assert data["score"] == 7.0
    failed = [t["number"] for t in data["tests"] if t["status"] == "failed"]
    assert failed == ["3.3.1"]


def test_a_file_that_is_not_a_notebook_is_still_a_graded_result(tmp_path, capsys):
    bad = tmp_path / "ex2_flatness.ipynb"
    bad.write_text('{"cells": [}')
    results = tmp_path / "results.json"
    assert main(["grade", str(bad), "--json", str(results)]) == 0
    out = capsys.readouterr().out
    assert "Graded as ex2 (from the file name ex2_flatness.ipynb" in out
    assert "NOT GRADED: the file is not valid JSON (line 1, column 12" in out
    data = json.loads(results.read_text())
    jsonschema.validate(data, SCHEMA)
    assert data["score"] == 0 and len(data["tests"]) == 3


def test_when_the_grader_cannot_grade_it_exits_two_with_the_reason(tmp_path, capsys):
    results = tmp_path / "results.json"
    assert main(["grade", str(tmp_path / "nope.ipynb"), "--json", str(results)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"grade: could not grade {tmp_path / 'nope.ipynb'}: cannot read")
    data = json.loads(results.read_text())
    jsonschema.validate(data, SCHEMA)
    assert data["score"] == 0 and data["output"].startswith("NOT GRADED: cannot read")

    anon = tmp_path / "homework.ipynb"
    anon.write_text(json.dumps({"cells": [], "metadata": {}, "nbformat": 4, "nbformat_minor": 5}))
    assert main(["grade", str(anon)]) == 2
    assert "cannot tell which exercise this is" in capsys.readouterr().err
    assert main(["grade", str(anon), "--exercise", "ex99"]) == 2
    assert "unknown exercise 'ex99' requested" in capsys.readouterr().err


def test_generate_check_passes_on_the_committed_tree(capsys):
    assert main(["generate", "--check"]) == 0
    out = capsys.readouterr().out
    # One exercise notebook per exercise, and the public cases.
    assert out.count("unchanged") == len(EXERCISES) + 1 and "differs" not in out


def test_help_names_the_commands_and_the_exit_statuses_in_plain_text():
    proc = subprocess.run(
        [sys.executable, "-m", "autograder", "--help"], capture_output=True, text=True, cwd=ROOT
    )
    assert proc.returncode == 0, proc.stderr
    text = " ".join(proc.stdout.split())  # argparse wraps to the terminal's width
    for command in ("generate", "grade", "grade-all", "report", "gradescope"):
        assert f" {command} " in text
    assert "130 when interrupted" in text and "generate --check exits 1" in text
    assert "``" not in text and "Command line:" not in text  # no docstring markup


def test_each_command_says_what_it_does_atop_its_own_help(capsys):
    for command, first in [("grade", "Grade one notebook"), ("grade-all", "Grade every notebook")]:
        with pytest.raises(SystemExit) as exit_:
            main([command, "--help"])
        assert exit_.value.code == 0
        out = capsys.readouterr().out
        assert out.split("\n\n")[1].startswith(first), out
