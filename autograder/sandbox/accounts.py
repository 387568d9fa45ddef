"""Who the kernel runs as: an unprivileged slot user when the grader is root, else the grader's
own user; and removing everything that account left behind."""

from __future__ import annotations

import contextlib
import fcntl
import os
import pwd
import shutil
import signal
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from .processes import Proc, _reap, processes


class SandboxError(RuntimeError):
    """The sandbox could not be set up (the grader cannot grade; the message says why)."""


USER_PREFIX = "trajgen-student"
SLOTS = 64
SLOT_DIR = Path(tempfile.gettempdir()) / "autograder-sandbox-slots"
#: Places any user may write to: cleaned of the sandbox account's files after each run.
SHARED_TMP = ("/tmp", "/var/tmp", "/dev/shm", "/run/lock")


@dataclass(frozen=True)
class Account:
    """Who the kernel runs as. ``uid`` is None when it runs as the grader's own user."""

    name: str
    uid: int | None = None
    gid: int | None = None

    @property
    def separate(self) -> bool:
        return self.uid is not None


def _ensure_user(name: str) -> Account:
    try:
        pw = pwd.getpwnam(name)
    except KeyError:
        useradd = shutil.which("useradd") or "/usr/sbin/useradd"
        cmd = [useradd, "--system", "--user-group", "--no-create-home"]
        cmd += ["--home-dir", "/nonexistent", "--shell", "/usr/sbin/nologin", name]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        try:
            pw = pwd.getpwnam(name)
        except KeyError:
            raise SandboxError(
                f"could not create the unprivileged user {name!r} for the student's kernel: "
                f"{proc.stderr.strip() or 'useradd failed'}"
            ) from None
    if pw.pw_uid == 0:
        raise SandboxError(f"the sandbox user {name!r} has uid 0")
    return Account(name, pw.pw_uid, pw.pw_gid)


@contextlib.contextmanager
def account():
    """The account for one grading: an unprivileged slot user when root, else the grader's own.

    The slot's lock is held until the context ends; leftover processes and files of the slot
    are removed on the way in and on the way out.
    """
    if os.geteuid() != 0:
        try:
            name = pwd.getpwuid(os.getuid()).pw_name
        except KeyError:  # a uid without a passwd entry (some containers)
            name = os.environ.get("USER") or str(os.getuid())
        yield Account(name)
        return
    SLOT_DIR.mkdir(mode=0o700, exist_ok=True)
    if SLOT_DIR.stat().st_uid != 0:
        raise SandboxError(f"{SLOT_DIR} is not owned by root")
    for slot in range(SLOTS):
        fd = os.open(SLOT_DIR / f"slot{slot}.lock", os.O_RDWR | os.O_CREAT, 0o600)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            continue
        try:
            acct = _ensure_user(f"{USER_PREFIX}{slot}")
        except BaseException:
            os.close(fd)
            raise
        try:
            kill_account(acct)
            clean_shared_tmp(acct)
            yield acct
        finally:
            try:
                kill_account(acct)
                clean_shared_tmp(acct)
            finally:
                os.close(fd)
        return
    raise SandboxError(f"all {SLOTS} sandbox slots are in use")


def kill_account(
    acct: Account, *, pgid: int | None = None, spare: int | None = None, scan: list | None = None
) -> int:
    """SIGKILL every process of the sandbox (its user, or its process group ``pgid``).

    ``spare`` is left alone (the kernel, between cells). Returns how many were killed. Stopped
    first, then killed, repeatedly, so that a process forking meanwhile is caught too; zombies
    adopted by the grader are reaped. ``scan``: :func:`processes` just taken by the caller, for
    the first round.
    """
    killed = 0
    for _ in range(200):
        procs = processes() if scan is None else scan
        scan = None
        mine = [p for p in procs if _belongs(p, acct, pgid) and p.pid != spare]
        live = [p for p in mine if p.state != "Z"]
        for p in mine:
            if p.state == "Z":
                _reap(p.pid)
        if not live:
            return killed
        for sig in (signal.SIGSTOP, signal.SIGKILL):
            for p in live:
                with contextlib.suppress(ProcessLookupError, PermissionError):
                    os.kill(p.pid, sig)
        killed += len(live)
        time.sleep(0.005)
        for p in live:
            _reap(p.pid)
    return killed


def _belongs(p: Proc, acct: Account, pgid: int | None) -> bool:
    if acct.separate:
        return p.uid == acct.uid
    return pgid is not None and p.pgrp == pgid


def clean_shared_tmp(acct: Account) -> None:
    """Remove what the sandbox user left in the world-writable directories."""
    if not acct.separate:
        return
    for place in SHARED_TMP:
        with contextlib.suppress(OSError):
            for entry in os.scandir(place):
                with contextlib.suppress(OSError):
                    if entry.stat(follow_symlinks=False).st_uid != acct.uid:
                        continue
                    if entry.is_dir(follow_symlinks=False):
                        shutil.rmtree(entry.path, ignore_errors=True)
                    else:
                        os.unlink(entry.path)


def give(path: Path, acct: Account, mode: int = 0o700) -> None:
    """Make ``path`` the account's own."""
    if acct.separate:
        os.chown(path, acct.uid, acct.gid)
    os.chmod(path, mode)
