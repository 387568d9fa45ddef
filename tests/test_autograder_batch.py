"""``python -m autograder grade-all``: a class graded in parallel, the CSV gradebook, a
results.json beside each notebook, progress, and resuming an interrupted batch."""

import csv
import hashlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import jsonschema
import nbformat
import pytest
from submissions.mutants import FILES, WRONG, write

from autograder.exercises import EXERCISES
from autograder.reporting import batch as batch_mod

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = json.loads((ROOT / "autograder" / "data" / "gradescope_results.schema.json").read_text())
SOLUTION1 = ROOT / "solutions" / "ex1_cubic.ipynb"
EXERCISE1 = ROOT / "exercises" / "ex1_cubic.ipynb"
ARGS = ["--timeout", "10", "--notebook-timeout", "120"]


def grade_all(folder: Path, csv_path: Path, *extra, timeout=600):
    cmd = [sys.executable, "-m", "autograder", "grade-all", str(folder), "--csv", str(csv_path)]
    return subprocess.run(
        [*cmd, *ARGS, *extra], capture_output=True, text=True, timeout=timeout, cwd=folder.parent
    )


def read_csv(path: Path) -> list[dict]:
    with path.open() as f:
        return list(csv.DictReader(f))


def _copy(src: Path, dest: Path) -> Path:
    dest.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(src, dest)
    return dest


@pytest.fixture(scope="module")
def klass(tmp_path_factory):
    folder = tmp_path_factory.mktemp("batch") / "class"
    _copy(SOLUTION1, folder / "alice" / "ex1_cubic.ipynb")
    mutant = next(m for m in WRONG if m.name == "retime-multiplies")
    _copy(write(mutant, tmp_path_factory.mktemp("m")), folder / "bob" / "ex3_timescaling.ipynb")
    (folder / "carol").mkdir()
    (folder / "carol" / "ex2_flatness.ipynb").write_text('{"cells": [')
    (folder / "dave").mkdir()
    (folder / "dave" / "answers.py").write_text("a_hand = [1, -1, 2.5, -0.5]\n")
    _copy(SOLUTION1, folder / "erin" / "ex1_cubic.ipynb")
    _copy(EXERCISE1, folder / "erin" / "ex1_cubic-copy.ipynb")
    _copy(EXERCISE1, folder / "frank" / "ex1_cubic.ipynb")
    _copy(SOLUTION1, folder / "frank" / ".ipynb_checkpoints" / "ex1_cubic-checkpoint.ipynb")
    # One of each of the later exercises: a solution, a mistake, an untouched notebook.
    _copy(ROOT / "solutions" / FILES["ex5"], folder / "gina" / FILES["ex5"])
    open_loop = next(m for m in WRONG if m.name == "loop-left-open")
    _copy(write(open_loop, tmp_path_factory.mktemp("m")), folder / "hank" / FILES["ex6"])
    _copy(ROOT / "exercises" / FILES["ex4"], folder / "ivy" / FILES["ex4"])
    csv_path = folder.parent / "grades.csv"
    proc = grade_all(folder, csv_path, "--jobs", "2")
    assert proc.returncode == 0, proc.stderr
    return folder, csv_path, proc


EXPECTED = {
    "alice/ex1_cubic.ipynb": ("graded", 10.0),
    "bob/ex3_timescaling.ipynb": ("graded", None),  # loses only part of 3.4
    "carol/ex2_flatness.ipynb": ("unreadable", 0.0),
    "dave": ("no_notebook", 0.0),
    "erin/ex1_cubic-copy.ipynb": ("graded", 0.0),
    "erin/ex1_cubic.ipynb": ("graded", 10.0),
    "frank/ex1_cubic.ipynb": ("graded", 0.0),
    "gina/ex5_min_snap_qp.ipynb": ("graded", 10.0),
    "hank/ex6_closed_loop.ipynb": ("graded", 7.0),  # loses 6.4, the loop left open
    "ivy/ex4_drivable.ipynb": ("graded", 0.0),
}


def test_one_row_per_submission_with_question_scores_status_and_flags(klass):
    folder, csv_path, _ = klass
    rows = read_csv(csv_path)
    assert [r["submission"] for r in rows] == list(EXPECTED)
    for r in rows:
        status, total = EXPECTED[r["submission"]]
        assert r["status"] == status
        assert total is None or float(r["total"]) == total
    head = list(rows[0])
    qids = [q.qid for ex in EXERCISES.values() for q in ex.questions]  # every exercise's
    assert qids[:4] == ["1.1", "1.2", "1.3", "2.1"] and qids[-1] == "6.4"
    assert head == ["submission", "exercise", "status", "total", "max_score", *qids] + [
        "limits",
        "flags",
        "seconds",
        "message",
    ]
    by = {r["submission"]: r for r in rows}
    alice, bob = by["alice/ex1_cubic.ipynb"], by["bob/ex3_timescaling.ipynb"]
    assert [alice[q] for q in ("1.1", "1.2", "1.3")] == ["2.0", "4.0", "4.0"]
    assert alice["3.1"] == "" and alice["exercise"] == "ex1"
    assert [bob[q] for q in ("3.1", "3.2", "3.3")] == ["2.0", "2.0", "3.0"]
    assert float(bob["3.4"]) < 3 and float(bob["total"]) == 7 + float(bob["3.4"])
    assert by["carol/ex2_flatness.ipynb"]["message"].startswith("the file is not valid JSON")
    assert by["dave"]["message"] == "no .ipynb notebook in this folder (found: answers.py)"
    hank = by["hank/ex6_closed_loop.ipynb"]
    assert (hank["exercise"], hank["6.4"], hank["6.3"], hank["3.4"]) == ("ex6", "0.0", "2.0", "")


def test_results_json_beside_each_follows_the_schema_and_matches_the_row(klass):
    folder, csv_path, _ = klass
    for row in read_csv(csv_path):
        sub = folder / row["submission"]
        if sub.is_dir():
            results = sub / "results.json"
        elif sub.parent.name == "erin":
            results = sub.with_name(sub.stem + ".results.json")
        else:
            results = sub.parent / "results.json"
        data = json.loads(results.read_text())
        jsonschema.validate(data, SCHEMA)
        info = data["extra_data"]["batch"]
        assert data["score"] == float(row["total"]) == info["total"]
        for qid, score in info["questions"].items():
            assert float(row[qid]) == score
        if sub.is_file():
            assert info["sha256"] == hashlib.sha256(sub.read_bytes()).hexdigest()
    assert not (folder / "frank" / ".ipynb_checkpoints" / "results.json").exists()


def test_the_progress_line_counts_rates_and_time_left(klass):
    _, _, proc = klass
    lines = [ln for ln in proc.stderr.splitlines() if ln.startswith("[")]
    n = len(EXPECTED)
    pattern = re.compile(rf"^\[\s*(\d+)/{n}\] [\d.]+ per minute, about (\d+m\d\ds|\d+s) left")
    counts = [int(pattern.match(ln).group(1)) for ln in lines]
    assert counts == list(range(1, n + 1))
    assert f"{n} submissions (" in proc.stdout


def _mtimes(folder: Path) -> dict:
    return {p: p.stat().st_mtime_ns for p in folder.rglob("*results.json")}


def test_a_second_run_keeps_every_finished_result(klass, tmp_path):
    folder, csv_path, _ = klass
    before = _mtimes(folder)
    again = tmp_path / "again.csv"
    proc = grade_all(folder, again, "--jobs", "2")
    assert proc.returncode == 0, proc.stderr
    assert f"{len(EXPECTED)} kept from before" in proc.stderr
    assert _mtimes(folder) == before
    assert again.read_text() == csv_path.read_text()


def test_a_changed_notebook_is_graded_again_and_only_it(klass, tmp_path):
    folder, _, _ = klass
    copy = tmp_path / "class"
    shutil.copytree(folder, copy)
    before = _mtimes(copy)
    shutil.copyfile(SOLUTION1, copy / "frank" / "ex1_cubic.ipynb")  # frank finishes his work
    proc = grade_all(copy, tmp_path / "grades.csv")
    assert proc.returncode == 0, proc.stderr
    after = _mtimes(copy)
    changed = sorted(str(p.relative_to(copy)) for p in after if after[p] != before[p])
    assert changed == ["frank/results.json"]
    rows = {r["submission"]: r for r in read_csv(tmp_path / "grades.csv")}
    assert float(rows["frank/ex1_cubic.ipynb"]["total"]) == 10.0


def test_an_interrupted_batch_resumes_where_it_stopped(tmp_path):
    folder = tmp_path / "class"
    _copy(SOLUTION1, folder / "a" / "ex1_cubic.ipynb")
    slow = nbformat.read(SOLUTION1, as_version=4)
    slow.cells.insert(1, nbformat.v4.new_code_cell("import time\ntime.sleep(60)"))
    nbformat.write(slow, _copy(SOLUTION1, folder / "z" / "ex1_cubic.ipynb"))
    csv_path = tmp_path / "grades.csv"
    cmd = [sys.executable, "-m", "autograder", "grade-all", str(folder), "--csv", str(csv_path)]
    proc = subprocess.Popen(
        [*cmd, *ARGS],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tmp_path,
        # Ctrl-C as in a terminal: a suite started in the background (`make test &`) passes
        # SIGINT on ignored, and Python then ignores it too.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    first = folder / "a" / "results.json"
    for _ in range(600):
        if first.exists() or proc.poll() is not None:
            break
        time.sleep(0.1)
    time.sleep(1)  # the slow one is now running
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted; finished results are kept" in err
    assert [r["submission"] for r in read_csv(csv_path)] == ["a/ex1_cubic.ipynb"]
    assert not (folder / "z" / "results.json").exists()
    kept = first.stat().st_mtime_ns
    shutil.copyfile(SOLUTION1, folder / "z" / "ex1_cubic.ipynb")
    done = grade_all(folder, csv_path)
    assert done.returncode == 0, done.stderr
    assert first.stat().st_mtime_ns == kept and "1 kept from before" in done.stderr
    assert [float(r["total"]) for r in read_csv(csv_path)] == [10.0, 10.0]


def test_a_grader_failure_in_one_submission_is_a_row_and_the_rest_go_on(tmp_path, monkeypatch):
    folder = tmp_path / "class"
    for name in ("ok", "boom", "dies"):
        (folder / name).mkdir(parents=True)
        (folder / name / "ex1_cubic.ipynb").write_text("not a notebook")  # graded without a kernel
    real = batch_mod.grade_file

    def flaky(path, **kw):
        if path.parent.name == "boom":
            raise RuntimeError("the grader broke")
        if path.parent.name == "dies":
            import os

            os._exit(3)
        return real(path, **kw)

    monkeypatch.setattr(batch_mod, "grade_file", flaky)
    csv_path = tmp_path / "grades.csv"
    rows = batch_mod.grade_all(folder, csv_path, jobs=2)
    status = {r["submission"].split("/")[0]: (r["status"], r["message"]) for r in rows}
    assert status["ok"][0] == "unreadable"
    assert status["boom"] == ("grader_error", "the grader failed: RuntimeError: the grader broke")
    assert status["dies"] == (
        "grader_error",
        "the grader's process ended without a result (exit 3)",
    )
    for name in ("boom", "dies"):
        jsonschema.validate(json.loads((folder / name / "results.json").read_text()), SCHEMA)
    # A failure of the grader is not a finished result: the next run tries again.
    key = batch_mod.Options().key()
    subs = {s.path.parent.name: s for s in batch_mod.discover(folder)}
    assert batch_mod.finished(subs["boom"], key) is None
    assert batch_mod.finished(subs["ok"], key) is not None


def test_bad_arguments_are_refused_with_the_reason(tmp_path):
    proc = grade_all(tmp_path / "nope", tmp_path / "g.csv")
    assert proc.returncode == 2 and "`DIR` must be a folder" in proc.stderr
    proc = grade_all(tmp_path, tmp_path / "g.csv", "--jobs", "0")
    assert proc.returncode == 2 and "`jobs` must be positive; got 0" in proc.stderr
    proc = grade_all(tmp_path, tmp_path / "g.csv", "--roster", str(tmp_path / "none.txt"))
    assert proc.returncode == 2 and "grade-all: cannot read the roster" in proc.stderr


def test_after_the_warm_up_a_worker_imports_nothing_more(tmp_path):
    """The batch does once, before it forks, what every grading would repeat in its worker:
    a grading after the warm-up imports no module (the scipy of the references, the exercises,
    the scanner's IPython, the kernel spec are inherited)."""
    _copy(ROOT / "solutions" / "ex2_flatness.ipynb", tmp_path / "class" / "ann" / "ex2.ipynb")
    probe = (
        "import sys\n"
        "from autograder.reporting import batch\n"
        f"(sub,) = batch.discover(batch.Path({str(tmp_path / 'class')!r}))\n"
        "batch._warm_up()\n"
        "before = set(sys.modules)\n"
        "data = batch.grade_one(sub, batch.Options())\n"
        "print(data['score'], sorted(set(sys.modules) - before))\n"
    )
    run = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 0, run.stderr[-3000:]
    score, imported = run.stdout.strip().split(" ", 1)
    assert float(score) == 10.0 and imported == "[]", run.stdout


def test_a_broken_exercise_module_gives_every_submission_a_row_with_the_reason(tmp_path):
    """The warm-up before the workers fork reads the exercises too; a module of an extra folder
    that defines no exercise must not stop the batch there."""
    extra = tmp_path / "extra"
    extra.mkdir()
    (extra / "exbad.py").write_text("X = 1\n")
    _copy(SOLUTION1, tmp_path / "class" / "ann" / "ex1_cubic.ipynb")
    cmd = [sys.executable, "-m", "autograder", "grade-all", str(tmp_path / "class")]
    proc = subprocess.run(
        [*cmd, "--csv", str(tmp_path / "g.csv")],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "AUTOGRADER_EXERCISES": str(extra)},
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    (row,) = read_csv(tmp_path / "g.csv")
    assert row["status"] == "grader_error"
    assert f"exercise module {extra / 'exbad.py'} defines no EXERCISE" in row["message"]
