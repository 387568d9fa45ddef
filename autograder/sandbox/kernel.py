"""Starting the kernel inside the sandbox: how isolated it can be here, the interpreter the
account can run, the launcher's command, and the :class:`Sandbox` of one grading."""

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
from .files import kernel_view, lock_private, write_public_lib
from .limits import Limits
from .processes import _become_subreaper, processes, task_count


@dataclass(frozen=True)
class Isolation:
    """How far the kernel is kept from the network and from the grader's files.

    ``files`` is ``"namespace"`` (a mount namespace hides them; nothing on disk changes),
    ``"modes"`` ("other" permissions taken off them: the grader could not make namespaces) or
    ``"none"`` (the kernel runs as the grader's own user). ``network`` is whether the kernel has
    a network namespace of its own (a loopback and nothing else). ``why``: why not.
    """

    network: bool
    files: str
    why: str = ""

    def note(self) -> str:
        """What a report says about it ("" when the kernel was isolated)."""
        if self.network:
            return ""
        if self.files == "modes":
            return (
                "the network was not isolated: the student's kernel could reach it (the grader "
                f"could not give the kernel namespaces of its own: {self.why}); the grader's "
                "files were kept from it by taking other users' permissions off them"
            )
        return (
            "the network was not isolated: the student's kernel could reach it, and it ran as "
            f"the grader's own user, who can read the grader's files ({self.why})"
        )

    def to_json(self) -> dict:
        return {"network": self.network, "files": self.files, "note": self.note()}


NOT_ROOT = Isolation(False, "none", "the grader did not run as root")
LAUNCHER = Path(__file__).with_name("launch.py")
_ISOLATION: list[Isolation] = []


#: The kernel's program: ``ipykernel_launcher``, run after making debugpy unimportable. A grading
#: kernel is never debugged, and ipykernel would otherwise import debugpy (a tenth of a second of
#: every kernel's start) to offer it.
KERNEL_MAIN = (
    "import runpy, sys; sys.modules['debugpy'] = None; "
    "runpy.run_module('ipykernel_launcher', run_name='__main__', alter_sys=True)"
)


def launcher_argv(config: dict) -> list[str]:
    """The command of :mod:`.launch` with ``config``, to be followed by the kernel's."""
    return [sys.executable, "-I", "-S", str(LAUNCHER), json.dumps(config)]


def isolation(separate: bool) -> Isolation:
    """The isolation the kernel gets: none when it runs as the grader's own user; as a
    ``separate`` account (the grader is root), namespaces when the grader can make them here
    (probed once per process), else modes."""
    if not separate:
        return NOT_ROOT
    if not _ISOLATION:
        with tempfile.TemporaryDirectory(prefix="autograder-probe-") as tmp:
            config = {"rlimits": [], "uid": None, "gid": None, "cwd": "/"}
            config["view"] = {"hide": [tmp], "keep": []}
            try:
                proc = subprocess.run(
                    launcher_argv(config), capture_output=True, text=True, timeout=30
                )
                why = (proc.stderr.strip().splitlines() or [f"exit status {proc.returncode}"])[-1]
            except (OSError, subprocess.TimeoutExpired) as exc:
                proc, why = None, str(exc)
        ok = proc is not None and proc.returncode == 0
        _ISOLATION.append(Isolation(True, "namespace") if ok else Isolation(False, "modes", why))
    return _ISOLATION[0]


@dataclass(frozen=True)
class Interpreter:
    """How to start Python as the account: ``argv``, the extra ``PYTHONPATH`` it needs, and
    the folders it must see (kept in the kernel's view)."""

    argv: tuple[str, ...]
    path: tuple[str, ...] = ()
    needs: tuple[str, ...] = ()


def _site_dirs() -> list[str]:
    paths = sysconfig.get_paths()
    return list(dict.fromkeys([paths["purelib"], paths["platlib"]]))


_INTERPRETER: dict[tuple, Interpreter] = {}


def _candidates(acct: Account) -> list[Interpreter]:
    """The grader's own interpreter first; then, for another account that cannot run it
    (under ``/root`` without namespaces to show it), a system Python of the same version with
    the grader's site-packages on ``PYTHONPATH`` (``-S``: without the system's own)."""
    prefixes = [sys.prefix, sys.exec_prefix, sys.base_prefix, sys.base_exec_prefix]
    own = os.path.dirname(os.path.realpath(sys.executable))
    out = [Interpreter((sys.executable, "-s"), needs=tuple(dict.fromkeys([*prefixes, own])))]
    if acct.separate:
        version = "{}.{}".format(*sys.version_info[:2])
        seen = {os.path.realpath(sys.executable)}
        for name in (f"python{version}", "python3"):
            for folder in ("/usr/local/bin", "/usr/bin", "/bin"):
                exe = os.path.join(folder, name)
                real = os.path.realpath(exe)
                if os.path.isfile(real) and real not in seen:
                    seen.add(real)
                    site = tuple(_site_dirs())
                    out.append(Interpreter((exe, "-S", "-s"), site, needs=site))
    return out


def view_of(interpreter: Interpreter, sandbox_root: Path, iso: Isolation) -> dict | None:
    """The kernel's view of the file system (:func:`.files.kernel_view`), or None."""
    if iso.files != "namespace":
        return None
    return kernel_view([*interpreter.needs, str(sandbox_root)])


def find_interpreter(acct: Account, sandbox_root: Path, iso: Isolation = NOT_ROOT) -> Interpreter:
    """A Python the account can execute, in its view, that imports ipykernel and numpy (cached
    per process)."""
    key = (acct.separate, iso.files)
    if key in _INTERPRETER:
        return _INTERPRETER[key]
    tried = []
    for cand in _candidates(acct):
        code = "import sys, ipykernel_launcher, numpy; print('%d.%d' % sys.version_info[:2])"
        probe_dir = sandbox_root / "probe"
        probe_dir.mkdir(exist_ok=True)
        give(probe_dir, acct)
        env = {"PATH": "/usr/bin:/bin", "HOME": str(probe_dir)}
        if cand.path:
            env["PYTHONPATH"] = os.pathsep.join(cand.path)
        config = {"rlimits": [], "uid": acct.uid, "gid": acct.gid, "cwd": str(probe_dir)}
        config["view"] = view_of(cand, sandbox_root, iso)
        try:
            proc = subprocess.run(
                [*launcher_argv(config), *cand.argv, "-c", code],
                env=env,
                capture_output=True,
                text=True,
                timeout=60,
            )
        except (OSError, subprocess.TimeoutExpired) as exc:
            tried.append(f"{cand.argv[0]}: {exc}")
            continue
        if proc.returncode == 0 and proc.stdout.strip() == "{}.{}".format(*sys.version_info[:2]):
            _INTERPRETER[key] = cand
            return cand
        tail = (proc.stderr.strip().splitlines() or [f"exit status {proc.returncode}"])[-1]
        tried.append(f"{cand.argv[0]}: {tail}")
    raise SandboxError(
        f"user {acct.name} cannot run a Python {sys.version_info[0]}.{sys.version_info[1]} "
        f"with ipykernel and numpy ({'; '.join(tried)}); install one that other users may "
        "execute, or run the grader as an unprivileged user"
    )


def _tasks_of_uid(uid: int) -> int:
    return task_count([p for p in processes() if p.uid == uid])


class SandboxKernelManager(AsyncKernelManager):
    """A kernel manager whose kernel is started by :class:`Sandbox`'s launcher."""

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
        self.isolation = isolation(acct.separate)
        os.chmod(root, 0o711)
        self.lib = root / "lib"
        write_public_lib(self.lib, acct.gid if acct.separate else None)
        self.interpreter = find_interpreter(acct, root, self.isolation)
        self.view = view_of(self.interpreter, root, self.isolation)
        self.changed = (
            lock_private([*_site_dirs(), sys.prefix, *self.interpreter.path])
            if self.isolation.files == "modes"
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
        lists = font_lists()
        if lists:
            mpl = self.work / ".matplotlib"  # the kernel's MPLCONFIGDIR
            mpl.mkdir()
            for found in lists:
                shutil.copyfile(found, mpl / found.name)
                give(mpl / found.name, self.account, 0o600)
            give(mpl, self.account)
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
            "view": self.view,
        }
        kernel = [*self.interpreter.argv, "-c", KERNEL_MAIN, "-f", connection_file]
        return [*launcher_argv(config), *kernel, *extra]

    def kernel_manager(self) -> SandboxKernelManager:
        """A kernel manager whose channels are Unix sockets in the sandbox's ``conn`` folder:
        a kernel in a network namespace of its own cannot reach the grader over TCP."""
        _become_subreaper()
        km = SandboxKernelManager(kernel_name="python3", transport="ipc")
        km.sandbox = self
        km.connection_file = str(self.conn / f"kernel{self.runs}.json")
        km.ip = str(self.conn / f"kernel{self.runs}-ipc")
        return km

    def kill(self, pgid: int | None) -> None:
        """Kill the kernel's process group and every process of the account."""
        if pgid:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(pgid, signal.SIGKILL)
        kill_account(self.account, pgid=pgid)

    def tasks(self, pgid: int, scan: list | None = None) -> int:
        """Processes and threads the sandbox has now (in ``scan``, :func:`processes` just taken,
        when given)."""
        procs = processes() if scan is None else scan
        return task_count([p for p in procs if _belongs(p, self.account, pgid)])

    def kill_strays(self, kernel_pid: int) -> int:
        """Between cells: no process of the sandbox outlives the cell that started it. Returns
        the processes and threads the sandbox had before (the same scan of ``/proc``: it is
        taken after every cell)."""
        scan = processes()
        had = self.tasks(kernel_pid, scan)
        kill_account(self.account, pgid=kernel_pid, spare=kernel_pid, scan=scan)
        return had

    def after_run(self, pgid: int | None) -> None:
        self.kill(pgid)
        clean_shared_tmp(self.account)


def font_lists() -> list[Path]:
    """matplotlib's font lists in the grader's own cache folder (as matplotlib finds it). A
    kernel's configuration folder is new at every run: given a copy, a notebook that plots does
    not search the machine's fonts again (0.9 s). A list of another matplotlib version is not
    read by this one."""
    folder = os.environ.get("MPLCONFIGDIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "matplotlib"
    )
    return sorted(p for p in Path(folder).glob("fontlist-v*.json") if p.is_file())


@contextlib.contextmanager
def sandbox(limits: Limits):
    """A :class:`Sandbox` for one grading; everything it made is removed afterwards."""
    with account() as acct, tempfile.TemporaryDirectory(prefix="autograder-") as tmp:
        box = Sandbox(limits, acct, Path(tmp))
        try:
            yield box
        finally:
            box.after_run(None)
