"""Run a test-built notebook's code in this process, for self-check tests that need its names."""

from __future__ import annotations

import io
from contextlib import redirect_stdout
from pathlib import Path

import nbformat


def exec_notebook(path: Path) -> dict:
    """Run the (trusted, test-built) notebook's code cells here; return the namespace.

    A cell that raises is skipped, as a student's stub would be.
    """
    ns: dict = {}
    for cell in nbformat.read(path, as_version=4).cells:
        if cell.cell_type == "code":
            try:
                with redirect_stdout(io.StringIO()):
                    exec(compile(cell.source, str(path), "exec"), ns)
            except Exception:
                pass
    return ns
