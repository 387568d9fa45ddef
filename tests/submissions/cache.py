"""Each submission graded once per test session, shared by the test modules that look at it.

Every grading starts a kernel (seconds), and several modules look at the same gradings, so they
are cached here by name: ``solution:ex1``, ``exercise:ex2``, ``mutant:<name>``. Pictures go into a
folder per submission, as beside a ``results.json``. Under pytest-xdist the workers share the
cache (a folder the session names in ``TRAJGEN_TEST_SHARED``, see ``conftest.py``): the first to
need a grading makes it, under a file lock, and the others read its result.
"""

from __future__ import annotations

import atexit
import fcntl
import os
import pickle
import shutil
import tempfile
from functools import cache
from pathlib import Path

from autograder.running.grade import Limits, grade_file

from .mutants import BROKEN, FAILING, FILES, WRONG, write

ROOT = Path(__file__).resolve().parents[2]
if os.environ.get("TRAJGEN_TEST_SHARED"):
    FOLDER = Path(os.environ["TRAJGEN_TEST_SHARED"]) / "submissions"  # removed by the session
    FOLDER.mkdir(parents=True, exist_ok=True)
else:
    FOLDER = Path(tempfile.mkdtemp(prefix="trajgen-submissions-"))
    atexit.register(shutil.rmtree, FOLDER, ignore_errors=True)

MUTANTS = {m.name: m for m in WRONG} | BROKEN | FAILING
# Short limits where a submission provokes them; the defaults (30 s per cell) only slow tests.
LOOP_LIMITS = Limits(cell=1.0, case=0.3, probe=1.5)
SHORT = {"mutant:infinite-loops", "mutant:stretch-sampled-in-a-loop-short-limits"}


def path(name: str) -> Path:
    kind, _, key = name.partition(":")
    if kind == "solution":
        return ROOT / "solutions" / FILES[key]
    if kind == "exercise":
        return ROOT / "exercises" / FILES[key]
    return write(MUTANTS[key], FOLDER / "notebooks")


def pictures(name: str) -> Path:
    """Where the pictures of submission ``name`` are written."""
    return FOLDER / "pictures" / name.replace(":", "-")


@cache
def graded(name: str):
    """``(path, GradeResult)`` of the submission ``name``, graded once."""
    stored = FOLDER / "graded" / (name.replace(":", "-") + ".pickle")
    stored.parent.mkdir(parents=True, exist_ok=True)
    with open(stored.with_suffix(".lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # another worker may be grading it right now
        if stored.exists():  # written by this test session (a trusted pickle)
            return pickle.loads(stored.read_bytes())
        p = path(name)
        limits = LOOP_LIMITS if name in SHORT else None
        result = p, grade_file(p, limits=limits, pictures=pictures(name))
        stored.write_bytes(pickle.dumps(result))
        return result
