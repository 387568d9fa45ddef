"""Grading cost: one notebook graded against merely executing it (the floor), what the kernel's
namespaces add to one grading as root, and a batch of 40 submissions on two workers against one."""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from unittest import mock

import nbclient
import nbformat
import numpy as np

from autograder import sandbox
from autograder.running.grade import grade_file
from autograder.sandbox import kernel as sandbox_kernel

ROOT = Path(__file__).resolve().parents[1]
SOLUTIONS = sorted((ROOT / "solutions").glob("ex*.ipynb"))


def _execute(path: Path) -> None:
    nb = nbformat.read(path, as_version=4)
    nbclient.NotebookClient(
        nb,
        kernel_name="python3",
        allow_errors=True,
        resources={"metadata": {"path": str(path.parent)}},
    ).execute()


def _median_time(fn, repeat: int = 3) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def _batch(folder: Path, jobs: int) -> float:
    csv = folder / f"grades-{jobs}.csv"
    t0 = time.perf_counter()
    subprocess.run(
        [
            sys.executable,
            "-m",
            "autograder",
            "grade-all",
            str(folder),
            "--csv",
            str(csv),
            "--jobs",
            str(jobs),
            "--force",  # grade everything again, as if the batch were new
        ],
        check=True,
        capture_output=True,
        cwd=ROOT,
    )
    return time.perf_counter() - t0


@contextlib.contextmanager
def _not_root():
    """The grader acting as an ordinary user: the kernel runs as the grader, without namespaces,
    with the same interpreter (as root, the sandbox user cannot run one under /root without
    its view)."""
    with mock.patch.object(sandbox.accounts.os, "geteuid", return_value=1000):
        yield


def _launch_seconds(view, repeat: int = 20) -> float:
    """Median time of the launcher starting ``/bin/true``, with ``view`` or without (None)."""
    config = {"rlimits": [], "uid": None, "gid": None, "cwd": "/", "view": view}
    argv = [*sandbox_kernel.launcher_argv(config), "/bin/true"]
    return _median_time(lambda: subprocess.run(argv, check=True), repeat)


def namespace_row(repeat: int = 5) -> dict:
    """One grading as root with the kernel in its own mount and network namespaces, against the
    same grading with the kernel outside them, interleaved."""
    what = "grade ex1_cubic.ipynb as root, the kernel in its own mount and network namespaces"
    path = ROOT / "solutions" / "ex1_cubic.ipynb"
    if os.geteuid() != 0 or not sandbox.isolation(True).network:
        return {
            "group": "grading",
            "what": what,
            "value": "not measured (needs a root grader that can make namespaces)",
            "baseline": "",
            "ratio": None,
            "target": "<= 1.05x the same grading without them",
            "met": None,
        }
    grade_file(path)  # the interpreters found and the isolation probed, for both
    with _not_root():
        grade_file(path)
    inside, outside = [], []
    for _ in range(repeat):
        inside.append(_median_time(lambda: grade_file(path), 1))
        with _not_root():
            outside.append(_median_time(lambda: grade_file(path), 1))
    a, b = float(np.median(inside)), float(np.median(outside))
    with tempfile.TemporaryDirectory() as tmp:  # the view of a kernel of this interpreter
        launch = _launch_seconds(sandbox.kernel_view([sys.prefix, sys.base_prefix, tmp]))
        launch -= _launch_seconds(None)
    return {
        "group": "grading",
        "what": what,
        "value": f"{a:.2f} s (the launcher's part: {launch * 1000:+.0f} ms per kernel start)",
        "baseline": f"same grading, the kernel without namespaces (as the grader): {b:.2f} s",
        "ratio": b / a,
        "target": "<= 1.05x the same grading without them (speed-up >= 0.95)",
        "met": a <= 1.05 * b,
    }


def run() -> list[dict]:
    rows = []
    for path in SOLUTIONS:
        floor = _median_time(lambda p=path: _execute(p))
        graded = _median_time(lambda p=path: grade_file(p))
        rows.append(
            {
                "group": "grading",
                "what": f"grade {path.name} (kernel start, run, hidden cases, scoring)",
                "value": f"{graded:.2f} s",
                "baseline": f"nbclient execution only: {floor:.2f} s",
                "ratio": floor / graded,
                "target": "<= 1.5x the floor (speed-up >= 0.67)",
                "met": graded <= 1.5 * floor,
            }
        )
    rows.append(namespace_row())
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for i in range(40):
            src = SOLUTIONS[i % len(SOLUTIONS)]
            dest = folder / f"student{i:02d}" / src.name
            dest.parent.mkdir()
            shutil.copy(src, dest)
        one = _batch(folder, 1)
        two = _batch(folder, 2)
    rows.append(
        {
            "group": "grading",
            "what": "batch of 40 submissions, grade-all --jobs 2",
            "value": f"{two:.1f} s ({40 / two * 60:.0f} per minute)",
            "baseline": f"--jobs 1: {one:.1f} s ({40 / one * 60:.0f} per minute)",
            "ratio": one / two,
            "target": ">= 1.7x faster",
            "met": one / two >= 1.7,
        }
    )
    return rows
