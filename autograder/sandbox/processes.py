"""The processes on the machine, read from ``/proc``, and reaping the kernel's orphans."""

from __future__ import annotations

import contextlib
import os
import sys
from dataclasses import dataclass


@dataclass(frozen=True)
class Proc:
    pid: int
    uid: int
    pgrp: int
    state: str
    threads: int
    rss_kb: int


def processes() -> list[Proc]:
    """Every process on the machine (from ``/proc``), zombies included."""
    out = []
    for entry in os.scandir("/proc"):
        if not entry.name.isdigit():
            continue
        try:
            with open(f"/proc/{entry.name}/stat", "rb") as f:
                stat_line = f.read().decode("ascii", "replace")
            with open(f"/proc/{entry.name}/status", "rb") as f:
                status = f.read().decode("ascii", "replace")
        except OSError:  # gone meanwhile
            continue
        # The command name may contain spaces and parentheses: fields follow the last ")".
        fields = stat_line[stat_line.rfind(")") + 2 :].split()
        info = dict(line.split(":", 1) for line in status.splitlines() if ":" in line)
        try:
            out.append(
                Proc(
                    int(entry.name),
                    int(info["Uid"].split()[0]),
                    int(fields[2]),
                    fields[0],
                    int(info.get("Threads", "1")),
                    int(info.get("VmRSS", "0 kB").split()[0]),
                )
            )
        except (KeyError, ValueError, IndexError):
            continue
    return out


def task_count(procs: list[Proc]) -> int:
    """Processes and threads as the kernel's process limit counts them: a zombie counts until
    it is reaped."""
    return sum(p.threads if p.state != "Z" else 1 for p in procs)


_SUBREAPER = False


def _become_subreaper() -> None:
    """Adopt the kernel's orphans, so that they can be reaped (init here does not reap them)."""
    global _SUBREAPER
    if _SUBREAPER or not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(36, 1, 0, 0, 0)  # PR_SET_CHILD_SUBREAPER
        _SUBREAPER = True
    except (OSError, AttributeError):
        pass


def _pss_kb(p: Proc) -> int:
    """Proportional resident memory of a process [kB] (its RSS when that is all there is)."""
    try:
        with open(f"/proc/{p.pid}/smaps_rollup", "rb") as f:
            for line in f.read().decode("ascii", "replace").splitlines():
                if line.startswith("Pss:"):
                    return int(line.split()[1])
    except (OSError, ValueError, IndexError):
        pass
    return p.rss_kb


def _reap(pid: int) -> None:
    with contextlib.suppress(ChildProcessError, OSError):
        os.waitpid(pid, os.WNOHANG)
