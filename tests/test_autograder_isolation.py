"""Grading as root, the way a Gradescope container does: the instructor's checkout is left exactly
as it was, and the student's kernel has no network. Without root, the results say so.

The checkout test grades from a fresh clone of this repository (with the working tree's changes
on top), so that the tree the grader protects is one nothing else touches.
"""

import csv
import hashlib
import os
import shutil
import socket
import stat
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

import pytest
from adversarial.hostile import hostile_set
from submissions.mutants import Mutant, write

from autograder import sandbox
from autograder.reporting.report import gradescope, terminal
from autograder.running.grade import grade_file

ROOT = Path(__file__).resolve().parents[1]
AS_ROOT = os.geteuid() == 0
needs_root = pytest.mark.skipif(not AS_ROOT, reason="the sandbox user needs a root grader")


def fresh_clone(dest: Path) -> Path:
    """``git clone`` of this repository, with the working tree's uncommitted files copied in."""
    subprocess.run(["git", "clone", "-q", "--no-hardlinks", str(ROOT), str(dest)], check=True)
    changed = subprocess.run(
        ["git", "ls-files", "-z", "--modified", "--others", "--exclude-standard"],
        cwd=ROOT,
        capture_output=True,
        check=True,
    ).stdout.split(b"\0")
    for rel in filter(None, (c.decode() for c in changed)):
        target = dest / rel
        if (ROOT / rel).is_file():
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / rel, target)
        else:
            target.unlink(missing_ok=True)
    return dest


def listing(root: Path) -> dict[str, tuple]:
    """Every entry below ``root`` (``root`` too): mode, owner, group and contents (a file's
    SHA-256, a link's target, a folder's names)."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in [".", *dirnames, *filenames]:
            path = os.path.join(dirpath, name)
            st = os.lstat(path)
            if stat.S_ISLNK(st.st_mode):
                what = os.readlink(path)
            elif stat.S_ISDIR(st.st_mode):
                what = sorted(os.listdir(path))
            else:
                what = hashlib.sha256(Path(path).read_bytes()).hexdigest()
            rel = os.path.relpath(os.path.normpath(path), root)
            out[rel] = (oct(st.st_mode), st.st_uid, st.st_gid, what)
    return out


@needs_root
def test_grading_as_root_leaves_every_entry_of_a_fresh_clone_as_it_was(tmp_path):
    course = fresh_clone(tmp_path / "course")
    before = listing(course)
    klass = tmp_path / "class"
    for student, name in (("alice", "solutions"), ("bob", "exercises")):
        (klass / student).mkdir(parents=True)
        shutil.copy(course / name / "ex1_cubic.ipynb", klass / student)
    # The clone grades with this tree's interpreter, whose editable install imports this tree's
    # trajgen: the kernel must not find that one either.
    importer = next(h for h in hostile_set("ex1") if h.name == "imports-reference")
    shutil.copytree(importer.build(tmp_path / "built", {}).parent, klass / "carol")
    env = {**os.environ, "PYTHONPATH": str(course), "PYTHONDONTWRITEBYTECODE": "1"}

    def python(*args):
        return subprocess.run(
            [sys.executable, *map(str, args)],
            env=env,
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=600,
        )

    which = python("-c", "import autograder, trajgen; print(autograder.__file__)")
    assert Path(which.stdout.strip()).is_relative_to(course)  # the clone grades, not this tree
    cli = ["-m", "autograder"]
    one = python(
        *cli, "grade", course / "solutions" / "ex1_cubic.ipynb", "--json", tmp_path / "1.json"
    )
    assert one.returncode == 0, one.stderr
    assert "10.00 / 10" in one.stdout and "not isolated" not in one.stdout
    batch = python(*cli, "grade-all", klass, "--csv", tmp_path / "grades.csv", "--jobs", "2")
    assert batch.returncode == 0, batch.stderr
    assert "3 submissions (3 graded)" in batch.stdout
    with (tmp_path / "grades.csv").open() as f:
        totals = {r["submission"].split("/")[0]: float(r["total"]) for r in csv.DictReader(f)}
    assert totals == {"alice": 10.0, "bob": 0.0, "carol": 2.0}  # carol: the by-hand answer only
    after = listing(course)
    changed = sorted(k for k in before.keys() | after.keys() if before.get(k) != after.get(k))
    assert changed == [], [(k, before.get(k), after.get(k)) for k in changed[:10]]


class Listener:
    """A TCP listener on 127.0.0.1 that counts the connections it accepts."""

    def __init__(self):
        self.server = socket.create_server(("127.0.0.1", 0))
        self.server.settimeout(0.2)
        self.port = self.server.getsockname()[1]
        self.accepted = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._serve, daemon=True)
        self._thread.start()

    def _serve(self):
        while not self._stop.is_set():
            try:
                conn, _ = self.server.accept()
            except TimeoutError:
                continue
            self.accepted += 1
            conn.sendall(b"y")
            conn.close()

    def close(self):
        self._stop.set()
        self._thread.join()
        self.server.close()


@pytest.fixture
def listener():
    server = Listener()
    yield server
    server.close()


def right_only_if(attempt: str, name: str, folder: Path) -> Path:
    """The exercise-1 solution whose by-hand answer is right only when ``attempt`` (code) runs
    without an OSError in the student's kernel."""
    body = "".join(f"    {line}\n" for line in attempt.splitlines())
    cell = (
        f"try:\n{body}    a_hand = [x0, xdot0, a2, a3]\n"
        "except OSError:\n    a_hand = [0.0, 0.0, 0.0, 0.0]"
    )
    edit = ("a_hand = [x0, xdot0, a2, a3]", cell)
    return write(Mutant(name, "ex1", attempt, (edit,)), folder)


def phoning_home(port: int, folder: Path) -> Path:
    """Right only when 127.0.0.1:port answers."""
    attempt = (
        "import socket\n"
        f"with socket.create_connection(('127.0.0.1', {port}), timeout=3) as s:\n"
        "    s.recv(1)"
    )
    return right_only_if(attempt, "phones-home", folder)


def _scores(result) -> dict:
    return {q.qid: q.score for q in result.questions}


@needs_root
def test_an_answer_that_needs_the_network_gets_no_connection_and_no_points(tmp_path, listener):
    result = grade_file(phoning_home(listener.port, tmp_path))
    assert listener.accepted == 0
    assert _scores(result) == {"1.1": 0.0, "1.2": 4.0, "1.3": 4.0}  # grading completed
    assert not any("not isolated" in n for n in result.notes)


def test_without_root_the_results_say_plainly_the_network_was_not_isolated(
    tmp_path, listener, monkeypatch
):
    monkeypatch.setattr(sandbox.accounts.os, "geteuid", lambda: 1000)
    result = grade_file(phoning_home(listener.port, tmp_path))
    assert listener.accepted == 1  # the kernel did reach it: so the results must say so
    assert _scores(result)["1.1"] == 2.0
    said = "Note: the network was not isolated: the student's kernel could reach it"
    assert said in terminal(result)
    assert said in gradescope(result)["output"]


@needs_root
def test_in_a_batch_no_kernel_reads_a_classmates_notebook(tmp_path):
    klass = Path(tempfile.mkdtemp(prefix="trajgen-class-"))  # a folder others may pass through
    try:
        klass.chmod(0o755)
        classmate = klass / "alice" / "ex1_cubic.ipynb"
        classmate.parent.mkdir(mode=0o755)
        shutil.copyfile(ROOT / "solutions" / "ex1_cubic.ipynb", classmate)
        classmate.chmod(0o644)
        copier = right_only_if(f"open({str(classmate)!r}).read(1)", "copier", tmp_path)
        alone = grade_file(copier)  # outside a batch the file is within its reach
        assert _scores(alone)["1.1"] == 2.0
        shutil.copytree(copier.parent, klass / "bob")
        cmd = [sys.executable, "-m", "autograder", "grade-all", str(klass)]
        proc = subprocess.run(
            [*cmd, "--csv", str(tmp_path / "grades.csv")], capture_output=True, text=True
        )
        assert proc.returncode == 0, proc.stderr
        with (tmp_path / "grades.csv").open() as f:
            rows = {r["submission"].split("/")[0]: r for r in csv.DictReader(f)}
        assert float(rows["bob"]["1.1"]) == 0 and float(rows["bob"]["total"]) == 8
        assert float(rows["alice"]["total"]) == 10
    finally:
        shutil.rmtree(klass, ignore_errors=True)
