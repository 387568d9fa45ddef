"""Run a list of code cells in a sandboxed kernel of their own, surviving what the cells do.

Each cell runs with its own time limit, and all of them together within the notebook's limit
(:class:`autograder.sandbox.Limits`). A cell that overruns is interrupted; if the kernel does not
answer afterwards, or if a cell kills it (``os._exit``, a crash, a limit), the kernel is replaced
and the cells are run again from the top, in a fresh directory, without the offending one, so
that everything else still gets a result. Only text comes back from the kernel: what the cells
print (the first ``kept_output`` characters of each, and the lines behind the grader's marker
whole) and their error reports. Plots and widget messages are dropped unread.
"""

from __future__ import annotations

import re
import subprocess
import time
from dataclasses import dataclass, field

import nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellTimeoutError, DeadKernelError

from .. import sandbox
from ..sandbox import Limits

#: ``ename`` nbclient reports for a cell that ran out of time (set via ``error_on_timeout``).
TIMEOUT_ENAME = "AutograderCellTimeout"
#: Characters kept of an error's message and of its traceback.
MAX_EVALUE, MAX_TRACEBACK = 2_000, 20_000
_ANSI = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")


class KernelUnavailable(RuntimeError):
    """No kernel could be started: the grader itself cannot grade."""


@dataclass
class CellRun:
    """What happened to one cell.

    ``status`` is ``ok``, ``error`` (it raised), ``timeout`` (interrupted after its limit),
    ``died`` (the kernel died or was stopped while it ran), ``unresponsive`` (it ran out of time
    and the kernel did not recover), ``skipped`` or ``not_run``. ``limit`` names the limit it hit
    (a key of :data:`autograder.sandbox.LIMIT_TEXT`), ``marked`` holds the text of the lines
    that began with the grader's marker.
    """

    index: int
    status: str
    ename: str = ""
    evalue: str = ""
    traceback: str = ""
    stdout: str = ""
    seconds: float = 0.0
    note: str = ""
    limit: str = ""
    limit_text: str = ""
    limit_detail: str = ""
    #: Why the kernel was lost, when it was neither a limit nor a crash.
    cause: str = ""
    marked: list[str] = field(default_factory=list)
    printed: int = 0


@dataclass
class Execution:
    runs: list[CellRun]
    restarts: int = 0
    events: list[str] = field(default_factory=list)
    #: How the kernel was isolated (:meth:`autograder.sandbox.Isolation.to_json`).
    isolation: dict = field(default_factory=dict)

    @property
    def notes(self) -> list[str]:
        """What a report must say about the run: that the kernel was not isolated, say."""
        return [self.isolation["note"]] if self.isolation.get("note") else []

    @property
    def limits(self) -> list[CellRun]:
        """The runs that hit a limit."""
        return [r for r in self.runs if r.limit]


def strip_ansi(text: str) -> str:
    return _ANSI.sub("", text)


class _Sink:
    """Everything one cell sends back, bounded: the head of its output, its marked lines,
    its error."""

    def __init__(self, keep: int, cap: int, marker: str | None, on_flood):
        self.keep, self.cap, self.marker, self.on_flood = keep, cap, marker, on_flood
        self.head: list[str] = []
        self.kept = self.size = 0
        self.partial = ""
        self.marked: list[str] = []
        self.error: dict | None = None
        self.flooded = False

    def stream(self, text: str) -> None:
        if self.flooded:
            return
        self.size += len(text)
        if self.marker is not None:
            self._scan(text)
        elif self.kept < self.keep:
            piece = text[: self.keep - self.kept]
            self.head.append(piece)
            self.kept += len(piece)
        if self.size > self.cap:
            self.flooded = True
            self.on_flood()

    def _scan(self, text: str) -> None:
        lines = (self.partial + text).split("\n")
        self.partial = lines.pop()
        for line in lines:
            if line.startswith(self.marker):
                self.marked.append(line[len(self.marker) :])
        # A partial line is kept only while it may still turn out to be a marked one.
        n = len(self.marker)
        if not (self.partial.startswith(self.marker) or self.marker.startswith(self.partial[:n])):
            self.partial = ""

    def finish(self) -> None:
        if self.marker is not None and self.partial.startswith(self.marker):
            self.marked.append(self.partial[len(self.marker) :])
        self.partial = ""

    def text(self) -> str:
        text = "".join(self.head)
        if self.size > self.kept and self.marker is None:
            text += f"\n... [{self.size - self.kept} more characters]"
        return text

    def set_error(self, content: dict) -> None:
        tb = strip_ansi("\n".join(str(t) for t in content.get("traceback", []) or []))
        self.error = {
            "ename": str(content.get("ename", ""))[:200],
            "evalue": str(content.get("evalue", ""))[:MAX_EVALUE],
            "traceback": tb[-MAX_TRACEBACK:],
        }


#: Seconds nbclient waits for a cell's last output: usually, and after interrupting a cell that
#: ran out of time (IPython then formats the traceback that shows the line that was running).
IOPUB_WAIT, INTERRUPTED_IOPUB_WAIT = 2, 8


class _Client(NotebookClient):
    """nbclient that keeps streams and errors in bounded sinks instead of the notebook."""

    #: Called when a cell runs out of time, before the interrupt changes what it was doing.
    before_interrupt = None

    def setup_sinks(self, sinks: dict[int, _Sink]) -> None:
        self.sinks = sinks

    async def _async_handle_timeout(self, timeout, cell=None):
        self.iopub_timeout = INTERRUPTED_IOPUB_WAIT  # until the next cell starts
        if self.before_interrupt is not None:
            self.before_interrupt()
        return await super()._async_handle_timeout(timeout, cell)

    def output(self, outs, msg, display_id, cell_index):
        sink = self.sinks.get(cell_index)
        if sink is None:
            return None
        kind, content = msg["msg_type"], msg["content"]
        if kind == "stream":
            sink.stream(str(content.get("text", "")))
        elif kind == "error":
            sink.set_error(content)
        return None  # plots and rich output are never kept

    def handle_comm_msg(self, outs, msg, cell_index):
        return None

    def clear_output(self, outs, msg, cell_index):
        return None


def _asks_exit(reply: dict) -> bool:
    """Whether a cell called ``exit()`` or ``quit()``: IPython then ends the kernel."""
    payload = reply.get("content", {}).get("payload") or []
    return any(
        isinstance(p, dict) and p.get("source") == "ask_exit" and not p.get("keepkernel")
        for p in payload
    )


def _limit_of(run: CellRun) -> str:
    """The limit an error shows (memory, processes, disk), or ""."""
    if run.status in ("timeout", "unresponsive"):
        return "cell_time"
    if run.status != "error":
        return ""
    if run.ename == "MemoryError":
        return "memory"
    text = f"{run.evalue}\n{run.traceback}"
    if "File too large" in text:
        return "disk"
    spawn = ("fork", "Popen", "Process", "Thread", "spawn", "start_new_thread")
    if ("Resource temporarily unavailable" in text and any(w in text for w in spawn)) or (
        "can't start new thread" in text
    ):
        return "processes"
    return ""


class _Pass:
    """One kernel, the cells in order, until the end or until the kernel is lost."""

    def __init__(self, box, sources, timeouts, *, prelude, marker, marked, quiet, limits):
        self.box, self.sources, self.timeouts = box, sources, timeouts
        self.prelude, self.marker, self.marked, self.quiet = prelude, marker, marked, quiet
        self.limits = limits
        self.replies: dict[int, dict] = {}

    def _client(self, nb, km):
        def on_executed(cell, cell_index, execute_reply):
            self.replies[cell_index] = execute_reply

        return _Client(
            nb,
            km=km,
            timeout_func=lambda cell: cell.metadata.get("autograder_timeout", 30),
            allow_errors=True,
            interrupt_on_timeout=True,
            error_on_timeout={
                "ename": TIMEOUT_ENAME,
                "evalue": "time limit reached",
                "traceback": [],
            },
            iopub_timeout=IOPUB_WAIT,
            startup_timeout=60,
            shutdown_kernel="immediate",
            record_timing=False,
            on_cell_executed=on_executed,
        )

    def _record(self, i: int, sink: _Sink, seconds: float) -> CellRun:
        sink.finish()
        content = self.replies.get(i, {}).get("content", {})
        err = sink.error or {}
        run = CellRun(
            i,
            "ok",
            err.get("ename", ""),
            err.get("evalue", ""),
            err.get("traceback", ""),
            sink.text(),
            seconds,
            marked=sink.marked,
            printed=sink.size,
        )
        if content.get("status") == "error" or run.ename:
            run.status = "error"
            run.ename = run.ename or str(content.get("ename", ""))[:200]
            run.evalue = run.evalue or str(content.get("evalue", ""))[:MAX_EVALUE]
        if content.get("ename") == TIMEOUT_ENAME:
            run.status = "timeout"
        return run

    def run(self, skip: dict[int, CellRun], deadline: float):
        """Returns ``(runs, lost, stop)``: the runs so far, the index of the cell that lost the
        kernel (None if none did), and whether the notebook's time is up."""
        self.replies.clear()
        n = len(self.sources)
        cells = []
        for i, src in enumerate(self.sources):
            cell = nbformat.v4.new_code_cell(src)
            cell.metadata["autograder_timeout"] = self.timeouts[i]
            cells.append(cell)
        probe = nbformat.v4.new_code_cell("pass")
        probe.metadata["autograder_timeout"] = self.limits.probe
        head = nbformat.v4.new_code_cell(self.prelude or "pass")
        head.metadata["autograder_timeout"] = 60
        nb = nbformat.v4.new_notebook(cells=cells + [probe, head])
        self.box.new_workdir()
        km = self.box.kernel_manager()
        client = self._client(nb, km)
        watchdog: sandbox.Watchdog | None = None
        sinks: dict[int, _Sink] = {}

        def flood():
            if watchdog is not None:
                watchdog.trip("output")

        client.setup_sinks(sinks)
        setup = client.setup_kernel(
            env=self.box.env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
        )
        try:
            setup.__enter__()
        except Exception as exc:
            self.box.after_run(None)
            raise KernelUnavailable(f"could not start a kernel: {exc}") from exc
        pgid = km.provisioner.pgid or km.provisioner.pid
        watchdog = sandbox.Watchdog(self.box, pgid, deadline)
        watchdog.start()
        # Cells that ran out of time with their processes at the limit (forks failing in a
        # loop): that is what they were stuck on. Counted before the interrupt ends the forks,
        # since on a busy machine the watchdog may not have looked in time.
        at_limit: set[int] = set()

        def count_processes():
            if self.box.tasks(pgid) >= self.limits.processes:
                at_limit.add(watchdog.current)

        client.before_interrupt = count_processes
        runs: list[CellRun] = []
        keep, cap = self.limits.kept_output, self.limits.output * 2**20
        try:
            sinks[n + 1] = _Sink(keep, cap, None, flood)
            try:
                client.execute_cell(head, n + 1, store_history=False)
            except Exception as exc:  # no student code has run yet
                raise KernelUnavailable(
                    f"the kernel did not run the grader's set-up: {exc}"
                ) from None
            for i, cell in enumerate(cells):
                if i in skip:
                    runs.append(skip[i])
                    continue
                left = deadline - time.monotonic()
                if left <= 0:
                    return self._out_of_time(runs, i), None, True
                # The watchdog ends the notebook at its deadline; the cell's own limit must not
                # race it there.
                cell.metadata["autograder_timeout"] = min(
                    self.timeouts[i], left + self.limits.probe + 2
                )
                sinks[i] = _Sink(keep, cap, self.marker if i in self.marked else None, flood)
                watchdog.current = i
                client.iopub_timeout = IOPUB_WAIT
                t0 = time.monotonic()
                try:
                    client.execute_cell(cell, i, store_history=i not in self.quiet)
                except DeadKernelError:
                    run = self._record(i, sinks[i], time.monotonic() - t0)
                    run.status = "died"
                    run.limit, run.limit_detail = watchdog.tripped, watchdog.detail
                    culprit = watchdog.culprit
                    if run.limit and culprit is not None and culprit < i and culprit not in skip:
                        # The limit was hit by an earlier cell (its processes outlived it, say):
                        # that one is charged; this one runs again.
                        bad = runs[culprit]
                        bad.status, bad.limit, bad.limit_detail = (
                            "died",
                            run.limit,
                            run.limit_detail,
                        )
                        return runs[: culprit + 1], culprit, False
                    runs.append(run)
                    if run.limit == "notebook_time":
                        return self._out_of_time(runs, i + 1), None, True
                    return runs, i, False
                except CellTimeoutError:
                    # Only raised when even the interrupt got no answer.
                    run = CellRun(i, "unresponsive", seconds=time.monotonic() - t0)
                    run.limit = watchdog.tripped or ("processes" if i in at_limit else "cell_time")
                    runs.append(run)
                    return runs, i, run.limit == "notebook_time"
                except Exception as exc:  # messages the client cannot read
                    # (the cell patched what the kernel itself sends with, json say): the kernel
                    # is of no further use.
                    self.box.kill(pgid)
                    run = self._record(i, sinks[i], time.monotonic() - t0)
                    run.status = "died"
                    run.cause = (
                        f"the kernel sent messages that cannot be read ({type(exc).__name__})"
                    )
                    runs.append(run)
                    return runs, i, False
                run = self._record(i, sinks[i], time.monotonic() - t0)
                run.limit = _limit_of(run)
                if i in at_limit and run.limit in ("", "cell_time"):
                    run.limit = "processes"
                if _asks_exit(self.replies.get(i, {})):
                    # The kernel stops a moment later, in whichever cell runs next: charge this one.
                    run.status, run.cause = "died", "it called exit(), which stops the kernel"
                    runs.append(run)
                    return runs, i, False
                if watchdog.tripped:  # the reply came, but the kernel is gone
                    run.status, run.limit = "died", watchdog.tripped
                    run.limit_detail = watchdog.detail
                    runs.append(run)
                    if run.limit == "notebook_time":
                        return self._out_of_time(runs, i + 1), None, True
                    return runs, i, False
                runs.append(run)
                if run.status == "timeout" and not self._responsive(client, nb, n):
                    run.status = "unresponsive"
                    return runs, i, False
                # No process of the sandbox outlives the cell that started it. One that leaves
                # them at their limit is charged with it.
                full = self.box.kill_strays(km.provisioner.pid) >= self.limits.processes
                if full and run.limit in ("", "cell_time"):
                    run.limit = "processes"
            return runs, None, False
        finally:
            watchdog.stop()
            try:
                setup.__exit__(None, None, None)
            except Exception:  # a kernel that is already gone cannot be shut down cleanly
                pass
            self.box.after_run(pgid)

    def _out_of_time(self, runs: list[CellRun], start: int) -> list[CellRun]:
        note = "not run: the notebook's time was up"
        runs = list(runs)
        runs += [
            CellRun(i, "not_run", note=note, limit="notebook_time")
            for i in range(start, len(self.sources))
        ]
        return runs

    def _responsive(self, client, nb, index) -> bool:
        """After an interrupt: does the kernel run a trivial cell within the probe limit?"""
        try:
            client.execute_cell(nb.cells[index], index, store_history=False)
        except Exception:  # dead, silent or garbled: not responsive
            return False
        reply = self.replies.get(index, {}).get("content", {})
        return reply.get("ename") != TIMEOUT_ENAME


def execute(
    sources: list[str],
    timeouts: list[float],
    *,
    limits: Limits | None = None,
    prelude: str | None = None,
    marker: str | None = None,
    marked: set[int] = frozenset(),
    max_restarts: int = 3,
) -> Execution:
    """Run ``sources`` in order in a new sandboxed kernel.

    Parameters
    ----------
    sources : list of str
        Cell sources.
    timeouts : list of float
        Per-cell time limit [s].
    limits : Limits, optional
        The sandbox's limits (the notebook's time covers every re-run).
    prelude : str, optional
        Source run before the cells in every kernel (not in the kernel's history).
    marker : str, optional
        Lines beginning with it in the cells listed in ``marked`` come back whole in
        :attr:`CellRun.marked`; those cells run without being recorded in the history.
    max_restarts : int
        How many times a lost kernel is replaced before the remaining cells are given up.

    Returns
    -------
    Execution
        One :class:`CellRun` per source, in order.

    Raises
    ------
    KernelUnavailable
        If no kernel can be started at all, or the sandbox cannot be set up.
    """
    limits = limits or Limits()
    deadline = time.monotonic() + limits.notebook
    skip: dict[int, CellRun] = {}
    events: list[str] = []
    runs: list[CellRun] = []
    try:
        with sandbox.sandbox(limits) as box:
            iso = box.isolation.to_json()
            runner = _Pass(
                box,
                sources,
                timeouts,
                prelude=prelude,
                marker=marker,
                marked=set(marked),
                quiet=set(marked),
                limits=limits,
            )
            for attempt in range(max_restarts + 1):
                runs, lost, stop = runner.run(skip, deadline)
                if lost is None or stop:
                    runs += [
                        CellRun(i, "not_run", note="not run: the notebook's time was up")
                        for i in range(len(runs), len(sources))
                    ]
                    return _described(Execution(runs, attempt, events, iso), limits, timeouts)
                bad = runs[lost]
                what = (
                    "the kernel died"
                    if bad.status == "died"
                    else "it ran out of time and the kernel stopped responding"
                )
                if bad.limit and bad.limit != "cell_time":
                    what = f"it hit {limits.describe(bad.limit)} and the kernel was stopped"
                elif bad.cause:
                    what = bad.cause
                bad.note = f"{what}; the notebook was run again from the top without this cell"
                events.append(f"cell {lost}: {what}")
                skip[lost] = bad
    except sandbox.SandboxError as exc:
        raise KernelUnavailable(str(exc)) from None
    runs += [
        CellRun(i, "not_run", note="not run: the kernel was lost too many times")
        for i in range(len(runs), len(sources))
    ]
    return _described(Execution(runs, max_restarts, events, iso), limits, timeouts)


def _described(execution: Execution, limits: Limits, timeouts: list[float]) -> Execution:
    for run, seconds in zip(execution.runs, timeouts):
        if run.limit:
            run.limit_text = limits.describe(run.limit, seconds)
    return execution
