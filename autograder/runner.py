"""Run a list of code cells in a fresh kernel of their own, surviving what the cells do.

Each cell runs with its own time limit. A cell that overruns is interrupted; if the kernel does
not answer afterwards, or if a cell kills it (``os._exit``, a crash), the kernel is replaced and
the cells are run again from the top without the offending one, so that everything else still
gets a result. Only text comes back from the kernel (streams and error reports).
"""

from __future__ import annotations

import os
import re
import subprocess
import time
from dataclasses import dataclass, field

import nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellTimeoutError, DeadKernelError

#: ``ename`` nbclient reports for a cell that ran out of time (set via ``error_on_timeout``).
TIMEOUT_ENAME = "AutograderCellTimeout"
#: Characters of a student cell's printed output kept for the report.
MAX_STDOUT = 20_000
_ANSI = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")


class KernelUnavailable(RuntimeError):
    """No kernel could be started: the grader itself cannot grade."""


@dataclass
class CellRun:
    """What happened to one cell.

    ``status`` is ``ok``, ``error`` (it raised), ``timeout`` (interrupted after its limit),
    ``died`` (the kernel died while it ran), ``unresponsive`` (it ran out of time and the kernel
    did not recover), ``skipped`` or ``not_run``.
    """

    index: int
    status: str
    ename: str = ""
    evalue: str = ""
    traceback: str = ""
    stdout: str = ""
    seconds: float = 0.0
    note: str = ""


@dataclass
class Execution:
    runs: list[CellRun]
    restarts: int = 0
    events: list[str] = field(default_factory=list)


def strip_ansi(text: str) -> str:
    return _ANSI.sub("", text)


def _record(index: int, cell, reply: dict | None, seconds: float, keep_all: bool) -> CellRun:
    stdout, ename, evalue, tb = [], "", "", ""
    for out in cell.get("outputs", []):
        if out.get("output_type") == "stream":
            stdout.append(out.get("text", ""))
        elif out.get("output_type") == "error":
            ename, evalue = out.get("ename", ""), out.get("evalue", "")
            tb = strip_ansi("\n".join(out.get("traceback", [])))
    text = "".join(stdout)
    if not keep_all and len(text) > MAX_STDOUT:
        text = text[:MAX_STDOUT] + f"\n... [{len(text) - MAX_STDOUT} more characters]"
    content = (reply or {}).get("content", {})
    status = "ok"
    if content.get("status") == "error" or ename:
        status = "error"
        ename = ename or content.get("ename", "")
        evalue = evalue or content.get("evalue", "")
    if content.get("ename") == TIMEOUT_ENAME:
        status = "timeout"
    return CellRun(index, status, ename, evalue, tb, text, seconds)


class _Pass:
    """One kernel, the cells in order, until the end or until the kernel is lost."""

    def __init__(self, sources, timeouts, *, cwd, kernel_name, probe_timeout, full_stdout):
        self.sources, self.timeouts = sources, timeouts
        self.cwd, self.kernel_name = cwd, kernel_name
        self.probe_timeout, self.full_stdout = probe_timeout, set(full_stdout)
        self.replies: dict[int, dict] = {}

    def _client(self, nb):
        def on_executed(cell, cell_index, execute_reply):
            self.replies[cell_index] = execute_reply

        return NotebookClient(
            nb,
            kernel_name=self.kernel_name,
            timeout_func=lambda cell: cell.metadata.get("autograder_timeout", 30),
            allow_errors=True,
            interrupt_on_timeout=True,
            error_on_timeout={
                "ename": TIMEOUT_ENAME,
                "evalue": "time limit reached",
                "traceback": [],
            },
            iopub_timeout=2,
            startup_timeout=60,
            shutdown_kernel="immediate",
            record_timing=False,
            resources={"metadata": {"path": self.cwd}},
            on_cell_executed=on_executed,
        )

    def run(self, skip: dict[int, CellRun]):
        cells = []
        for i, src in enumerate(self.sources):
            cell = nbformat.v4.new_code_cell(src)
            cell.metadata["autograder_timeout"] = self.timeouts[i]
            cells.append(cell)
        probe = nbformat.v4.new_code_cell("pass")
        probe.metadata["autograder_timeout"] = self.probe_timeout
        nb = nbformat.v4.new_notebook(cells=cells + [probe])
        client = self._client(nb)
        env = dict(os.environ, MPLBACKEND="Agg", PYTHONDONTWRITEBYTECODE="1")
        setup = client.setup_kernel(env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            setup.__enter__()
        except Exception as exc:
            raise KernelUnavailable(
                f"could not start a `{self.kernel_name}` kernel: {exc}"
            ) from exc
        runs: list[CellRun] = []
        try:
            for i, cell in enumerate(cells):
                if i in skip:
                    runs.append(skip[i])
                    continue
                t0 = time.monotonic()
                try:
                    client.execute_cell(cell, i)
                except DeadKernelError:
                    run = _record(i, cell, None, time.monotonic() - t0, i in self.full_stdout)
                    run.status = "died"
                    runs.append(run)
                    return runs, i
                except CellTimeoutError:
                    # Only raised when even the interrupt got no answer.
                    runs.append(CellRun(i, "unresponsive", seconds=time.monotonic() - t0))
                    return runs, i
                run = _record(
                    i, cell, self.replies.get(i), time.monotonic() - t0, i in self.full_stdout
                )
                runs.append(run)
                if run.status == "timeout" and not self._responsive(client, nb, len(cells)):
                    run.status = "unresponsive"
                    return runs, i
            return runs, None
        finally:
            try:
                setup.__exit__(None, None, None)
            except Exception:  # a kernel that is already gone cannot be shut down cleanly
                pass

    def _responsive(self, client, nb, index) -> bool:
        """After an interrupt: does the kernel run a trivial cell within the probe limit?"""
        try:
            client.execute_cell(nb.cells[index], index)
        except (DeadKernelError, CellTimeoutError):
            return False
        reply = self.replies.get(index, {}).get("content", {})
        return reply.get("ename") != TIMEOUT_ENAME


def execute(
    sources: list[str],
    timeouts: list[float],
    *,
    cwd: str,
    kernel_name: str = "python3",
    max_restarts: int = 3,
    probe_timeout: float = 5.0,
    full_stdout: set[int] = frozenset(),
) -> Execution:
    """Run ``sources`` in order in a new kernel whose working directory is ``cwd``.

    Parameters
    ----------
    sources : list of str
        Cell sources.
    timeouts : list of float
        Per-cell time limit [s].
    max_restarts : int
        How many times a lost kernel is replaced before the remaining cells are given up.
    full_stdout : set of int
        Cells whose printed output is kept whole (the grader's own cells).

    Returns
    -------
    Execution
        One :class:`CellRun` per source, in order.

    Raises
    ------
    KernelUnavailable
        If no kernel can be started at all.
    """
    runner = _Pass(
        sources,
        timeouts,
        cwd=cwd,
        kernel_name=kernel_name,
        probe_timeout=probe_timeout,
        full_stdout=full_stdout,
    )
    skip: dict[int, CellRun] = {}
    events: list[str] = []
    runs: list[CellRun] = []
    for attempt in range(max_restarts + 1):
        runs, lost = runner.run(skip)
        if lost is None:
            return Execution(runs, attempt, events)
        bad = runs[lost]
        what = (
            "the kernel died"
            if bad.status == "died"
            else "it ran out of time and the kernel stopped responding"
        )
        bad.note = f"{what}; the notebook was run again from the top without this cell"
        events.append(f"cell {lost}: {what}")
        skip[lost] = bad
    runs += [
        CellRun(i, "not_run", note="not run: the kernel was lost too many times")
        for i in range(len(runs), len(sources))
    ]
    return Execution(runs, max_restarts, events)
