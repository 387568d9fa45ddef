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


def _field(status: bytes, key: bytes) -> list[bytes] | None:
    """The words after ``key`` (``b"\\nUid:"``) in a ``/proc/<pid>/status``, None if absent."""
    at = status.find(key)
    if at < 0:
        return None
    end = status.find(b"\n", at + 1)
    return status[at + len(key) : end if end >= 0 else None].split()


def _pgrp_from_stat(pid: str) -> int:
    """The process group from ``/proc/<pid>/stat`` (kernels before 4.1 have no NSpgid line)."""
    with open(f"/proc/{pid}/stat", "rb") as f:
        line = f.read()
    # The command name may contain spaces and parentheses: fields follow the last ")".
    return int(line[line.rfind(b")") + 2 :].split()[2])


def processes() -> list[Proc]:
    """Every process on the machine (from ``/proc``), zombies included.

    One read of each ``status`` file: the watchdog scans five times a second while a kernel
    runs, on a machine with hundreds of processes.
    """
    out = []
    for name in os.listdir("/proc"):
        if not name.isdigit():
            continue
        try:
            with open(f"/proc/{name}/status", "rb") as f:
                status = f.read()
            pgrp = _field(status, b"\nNSpgid:")
            rss = _field(status, b"\nVmRSS:")  # none for a zombie or a kernel thread
            out.append(
                Proc(
                    int(name),
                    int(_field(status, b"\nUid:")[0]),
                    int(pgrp[0]) if pgrp else _pgrp_from_stat(name),
                    _field(status, b"\nState:")[0].decode("ascii", "replace"),
                    int(_field(status, b"\nThreads:")[0]),
                    int(rss[0]) if rss else 0,
                )
            )
        except OSError:  # gone meanwhile
            continue
        except (TypeError, ValueError, IndexError):  # not a status file as this reads it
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
