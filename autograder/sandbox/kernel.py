"""Starting the kernel inside the sandbox: the interpreter the account can run, a wrapper that
sets the limits and drops privileges, and the :class:`Sandbox` of one grading."""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import subprocess
import sys
import sysconfig
import tempfile
from dataclasses import dataclass
from pathlib import Path

from jupyter_client.manager import AsyncKernelManager

from .accounts import Account, SandboxError, _belongs, account, clean_shared_tmp, give, kill_account
from .files import lock_private, write_public_lib
from .limits import Limits
from .processes import _become_subreaper, processes


@dataclass(frozen=True)
class Interpreter:
    """How to start Python as the account: ``argv`` and the extra ``PYTHONPATH`` it needs."""

    argv: tuple[str, ...]
    path: tuple[str, ...] = ()


def _site_dirs() -> list[str]:
    paths = sysconfig.get_paths()
    return list(dict.fromkeys([paths["purelib"], paths["platlib"]]))


_INTERPRETER: dict[bool, Interpreter] = {}


def find_interpreter(acct: Account, sandbox_root: Path) -> Interpreter:
    """A Python the account can execute that imports ipykernel and numpy (cached per process).

    The grader's own interpreter comes first. A root-only interpreter (say under ``/root``)
    cannot be executed by the sandbox user; then a system Python of the same version is used
    with the grader's site-packages on ``PYTHONPATH`` (``-S``: without the system's own).
    """
    if acct.separate in _INTERPRETER:
        return _INTERPRETER[acct.separate]
    candidates = [Interpreter((sys.executable, "-s"))]
    if acct.separate:
        version = "{}.{}".format(*sys.version_info[:2])
        seen = {os.path.realpath(sys.executable)}
        for name in (f"python{version}", "python3"):
            for folder in ("/usr/local/bin", "/usr/bin", "/bin"):
                exe = os.path.join(folder, name)
                real = os.path.realpath(exe)
                if os.path.isfile(real) and real not in seen:
                    seen.add(real)
                    candidates.append(Interpreter((exe, "-S", "-s"), tuple(_site_dirs())))
    tried = []
    for cand in candidates:
        code = "import sys, ipykernel_launcher, numpy; print('%d.%d' % sys.version_info[:2])"
        probe_dir = sandbox_root / "probe"
        probe_dir.mkdir(exist_ok=True)
        give(probe_dir, acct)
        env = {"PATH": "/usr/bin:/bin", "HOME": str(probe_dir)}
        if cand.path:
            env["PYTHONPATH"] = os.pathsep.join(cand.path)
        cmd = wrapper_argv({"rlimits": [], "uid": acct.uid, "gid": acct.gid, "cwd": str(probe_dir)})
        try:
            proc = subprocess.run(
                [*cmd, *cand.argv, "-c", code], env=env, capture_output=True, text=True, timeout=60
            )
        except (OSError, subprocess.TimeoutExpired) as exc:
            tried.append(f"{cand.argv[0]}: {exc}")
            continue
        if proc.returncode == 0 and proc.stdout.strip() == "{}.{}".format(*sys.version_info[:2]):
            _INTERPRETER[acct.separate] = cand
            return cand
        tail = (proc.stderr.strip().splitlines() or [f"exit status {proc.returncode}"])[-1]
        tried.append(f"{cand.argv[0]}: {tail}")
    raise SandboxError(
        f"user {acct.name} cannot run a Python {sys.version_info[0]}.{sys.version_info[1]} "
        f"with ipykernel and numpy ({'; '.join(tried)}); install one that other users may "
        "execute, or run the grader as an unprivileged user"
    )


# --- Launching -------------------------------------------------------------------------------

#: Runs as the grader's user: set the limits, drop to the account, exec the kernel.
_WRAPPER = """\
import json, os, resource, sys
cfg = json.loads(sys.argv[1])
for name, value in cfg["rlimits"]:
    resource.setrlimit(getattr(resource, name), (value, value))
if cfg["uid"] is not None:
    os.setgroups([])
    os.setgid(cfg["gid"])
    os.setuid(cfg["uid"])
try:
    import ctypes
    ctypes.CDLL(None).prctl(38, 1, 0, 0, 0)  # PR_SET_NO_NEW_PRIVS: no setuid programs
except Exception:
    pass
os.umask(0o077)
os.chdir(cfg["cwd"])
if len(sys.argv) > 2:
    os.execv(sys.argv[2], sys.argv[2:])
"""


def wrapper_argv(config: dict) -> list[str]:
    return [sys.executable, "-S", "-E", "-c", _WRAPPER, json.dumps(config)]


def _tasks_of_uid(uid: int) -> int:
    return sum(p.threads for p in processes() if p.uid == uid)


class SandboxKernelManager(AsyncKernelManager):
    """A kernel manager whose kernel is started by :class:`Sandbox`'s wrapper."""

    sandbox: Sandbox | None = None

    def format_kernel_cmd(self, extra_arguments=None):
        assert self.sandbox is not None
        return self.sandbox.kernel_cmd(self.connection_file, list(extra_arguments or []))

    def write_connection_file(self, **kwargs):
        super().write_connection_file(**kwargs)
        assert self.sandbox is not None
        give(Path(self.connection_file), self.sandbox.account, 0o600)


class Sandbox:
    """The directory, account, interpreter, limits and watchdog of one grading."""

    def __init__(self, limits: Limits, acct: Account, root: Path):
        self.limits, self.account, self.root = limits, acct, root
        os.chmod(root, 0o711)
        self.lib = root / "lib"
        write_public_lib(self.lib)
        self.interpreter = find_interpreter(acct, root)
        self.changed = (
            lock_private([*_site_dirs(), sys.prefix, *self.interpreter.path])
            if acct.separate
            else []
        )
        self.conn = root / "conn"
        self.conn.mkdir()
        give(self.conn, acct)
        self.runs = 0
        self.work: Path | None = None

    # A fresh working directory for every run of the notebook: nothing carries over.
    def new_workdir(self) -> Path:
        if self.work is not None:
            shutil.rmtree(self.work, ignore_errors=True)
        self.runs += 1
        self.work = self.root / f"work{self.runs}"
        self.work.mkdir()
        give(self.work, self.account)
        return self.work

    def env(self) -> dict:
        work = str(self.work)
        env = {
            "PATH": "/usr/local/bin:/usr/bin:/bin",
            "HOME": work,
            "TMPDIR": work,
            "USER": self.account.name,
            "LOGNAME": self.account.name,
            "LANG": "C.UTF-8",
            "PYTHONPATH": os.pathsep.join([str(self.lib), *self.interpreter.path]),
            "PYTHONDONTWRITEBYTECODE": "1",
            "PYTHONNOUSERSITE": "1",
            "PYTHONHASHSEED": "0",  # the same submission runs the same way every time
            "MPLBACKEND": "Agg",
            "MPLCONFIGDIR": os.path.join(work, ".matplotlib"),
            "IPYTHONDIR": os.path.join(work, ".ipython"),
            "JUPYTER_CONFIG_DIR": os.path.join(work, ".jupyter"),
            "JUPYTER_DATA_DIR": os.path.join(work, ".jupyter", "data"),
            "JUPYTER_RUNTIME_DIR": os.path.join(work, ".jupyter", "runtime"),
            "OPENBLAS_NUM_THREADS": "1",
            "OMP_NUM_THREADS": "1",
            "MKL_NUM_THREADS": "1",
            "MALLOC_ARENA_MAX": "2",
        }
        return env

    def rlimits(self) -> list:
        mb = 1024 * 1024
        nproc = self.limits.processes
        if not self.account.separate:
            # RLIMIT_NPROC counts every task of the user: allow that many more than now.
            nproc += _tasks_of_uid(os.getuid())
        return [
            ("RLIMIT_AS", self.limits.memory * mb),
            ("RLIMIT_NPROC", nproc),
            ("RLIMIT_FSIZE", self.limits.disk * mb),
            ("RLIMIT_CORE", 0),
        ]

    def kernel_cmd(self, connection_file: str, extra: list[str]) -> list[str]:
        config = {
            "rlimits": self.rlimits(),
            "uid": self.account.uid,
            "gid": self.account.gid,
            "cwd": str(self.work),
        }
        kernel = [*self.interpreter.argv, "-m", "ipykernel_launcher", "-f", connection_file]
        return [*wrapper_argv(config), *kernel, *extra]

    def kernel_manager(self) -> SandboxKernelManager:
        _become_subreaper()
        km = SandboxKernelManager(kernel_name="python3")
        km.sandbox = self
        km.connection_file = str(self.conn / f"kernel{self.runs}.json")
        return km

    def kill(self, pgid: int | None) -> None:
        """Kill the kernel's process group and every process of the account."""
        if pgid:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(pgid, signal.SIGKILL)
        kill_account(self.account, pgid=pgid)

    def tasks(self, pgid: int) -> int:
        """Processes and threads the sandbox has now."""
        return sum(
            p.threads for p in processes() if _belongs(p, self.account, pgid) and p.state != "Z"
        )

    def kill_strays(self, kernel_pid: int) -> int:
        """Between cells: no process of the sandbox outlives the cell that started it."""
        return kill_account(self.account, pgid=kernel_pid, spare=kernel_pid)

    def after_run(self, pgid: int | None) -> None:
        self.kill(pgid)
        clean_shared_tmp(self.account)


@contextlib.contextmanager
def sandbox(limits: Limits):
    """A :class:`Sandbox` for one grading; everything it made is removed afterwards."""
    with account() as acct, tempfile.TemporaryDirectory(prefix="autograder-") as tmp:
        box = Sandbox(limits, acct, Path(tmp))
        try:
            yield box
        finally:
            box.after_run(None)
