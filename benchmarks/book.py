"""The book: a clean `make book` against a rebuild with nothing changed, in a fresh copy of the
repository (the working tree's own _build is left alone)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
VENV = Path(sys.prefix)
EXECUTED = re.compile(r"(\S+\.ipynb): Executed notebook in ([\d.]+) seconds")


def _make_book(tree: Path) -> tuple[float, str]:
    stamp = VENV / ".installed-stamp"
    t0 = time.perf_counter()
    out = subprocess.run(
        ["make", "-C", str(tree), "book", f"VENV={VENV}", "-o", str(stamp)],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    seconds = time.perf_counter() - t0
    if out.returncode:
        raise RuntimeError(f"make book failed in {tree}:\n{out.stdout[-3000:]}{out.stderr[-3000:]}")
    return seconds, out.stdout + out.stderr


def run() -> list[dict]:
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "course"
        subprocess.run(["git", "clone", "-q", str(ROOT), str(tree)], check=True)
        vendored = ROOT / "book" / "extra"
        if vendored.exists():  # skip fetching MathJax again; it is not what is measured
            shutil.copytree(vendored, tree / "book" / "extra")
            for f in (tree / "book" / "extra").rglob("*"):
                f.touch()
        clean, log = _make_book(tree)
        again, _ = _make_book(tree)
    per_nb = sorted(((float(s), Path(p).name) for p, s in EXECUTED.findall(log)), reverse=True)
    rows = [
        {
            "group": "book",
            "what": "rebuild with nothing changed (make book)",
            "value": f"{again:.1f} s",
            "baseline": f"clean build: {clean:.1f} s",
            "ratio": clean / again,
            "target": "< 15% of the clean build (speed-up > 6.7)",
            "met": again < 0.15 * clean,
        }
    ]
    for seconds, name in per_nb:
        rows.append(
            {
                "group": "book",
                "what": f"execute {name} (clean build)",
                "value": f"{seconds:.1f} s",
                "baseline": "",
                "ratio": None,
                "target": "",
                "met": True,
            }
        )
    return rows
