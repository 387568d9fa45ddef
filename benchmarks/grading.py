"""Grading cost: one notebook graded against merely executing it (the floor), and a batch of 40
submissions on two workers against one."""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import nbclient
import nbformat
import numpy as np

from autograder.running.grade import grade_file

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
