"""The watchdog of one kernel: the notebook's deadline, memory, processes and disk."""

from __future__ import annotations

import contextlib
import math
import os
import stat
import threading
import time
from typing import TYPE_CHECKING

from .accounts import SHARED_TMP, Account, _belongs
from .processes import _pss_kb, processes, task_count

if TYPE_CHECKING:
    from .kernel import Sandbox


def _disk_usage(paths, acct: Account) -> int:
    """Bytes allocated to files below ``paths`` and to the account's files in shared places."""
    total = 0
    roots = list(paths)
    if acct.separate:
        for place in SHARED_TMP:
            with contextlib.suppress(OSError):
                roots += [
                    e.path
                    for e in os.scandir(place)
                    if e.stat(follow_symlinks=False).st_uid == acct.uid
                ]
    for root in roots:
        with contextlib.suppress(OSError):
            st = os.lstat(root)
            total += st.st_blocks * 512
            if not stat.S_ISDIR(st.st_mode):
                continue
        for dirpath, dirnames, filenames in os.walk(root):
            for name in dirnames + filenames:
                with contextlib.suppress(OSError):
                    total += os.lstat(os.path.join(dirpath, name)).st_blocks * 512
    return total


def past(amount: float, limit: float, unit: str) -> str:
    """``amount``, which is past ``limit``, as the report gives it: in whole units, or in tenths
    rounded up where whole ones would read as the limit itself (50.3 MB for a limit of 50)."""
    whole = f"{amount:.0f}"
    if float(whole) > limit:
        return f"{whole} {unit}"
    return f"{math.ceil(amount * 10) / 10:.1f} {unit}"


class Watchdog(threading.Thread):
    """Watches one kernel: the notebook's deadline, memory, processes and disk.

    On a breach it kills the sandbox and remembers which limit (:attr:`tripped`) and which cell
    (:attr:`culprit`: the one running then, or the last one that ran).
    """

    PERIOD = 0.2

    def __init__(self, box: Sandbox, pgid: int, deadline: float):
        super().__init__(daemon=True)
        self.box, self.pgid, self.deadline = box, pgid, deadline
        self.tripped = ""
        self.detail = ""
        self.culprit: int | None = None
        self.current: int | None = None
        self._stop_event = threading.Event()
        self._lock = threading.Lock()

    def trip(self, limit: str, detail: str = "") -> None:
        with self._lock:
            if not self.tripped:
                self.tripped, self.detail, self.culprit = limit, detail, self.current
        self.box.kill(self.pgid)

    def stop(self) -> None:
        self._stop_event.set()
        self.join(timeout=5)

    def run(self) -> None:
        lim = self.box.limits
        last_disk = 0.0
        while not self._stop_event.wait(self.PERIOD):
            if time.monotonic() >= self.deadline:
                self.trip("notebook_time")
                return
            mine = [p for p in processes() if _belongs(p, self.box.account, self.pgid)]
            if self.box.account.separate and task_count(mine) >= lim.processes:
                self.trip("processes")
                return
            # Resident memory shared by forked processes is counted once (PSS).
            rss = sum(_pss_kb(p) for p in mine if p.state != "Z") / 1024
            if rss > lim.memory:
                self.trip("memory", past(rss, lim.memory, "MB resident"))
                return
            now = time.monotonic()
            if now - last_disk >= 1.0:
                last_disk = now
                used = _disk_usage([self.box.work], self.box.account) / 2**20
                if used > lim.disk:
                    self.trip("disk", past(used, lim.disk, "MB written"))
                    return
