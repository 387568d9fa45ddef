"""Limits and isolation for the student's kernel.

A grading gets a :class:`Sandbox`: a fresh directory, an account to run the kernel as, resource
limits, a watchdog, and the means to kill everything the kernel started.

- **Account.** When the grader runs as root, the kernel runs as an unprivileged user
  ``trajgen-student<N>`` (created with ``useradd`` when missing). ``N`` is a slot held with a lock
  for the whole grading, so two gradings running at once never share a user: the process limit,
  the processes killed afterwards and the files cleaned up all go by user. The grader first takes
  "other" access away from the reference implementation, the grader's package (hidden-case
  generators included) and, in a source checkout, every entry of the checkout (solutions, git
  history, built books) except the Python environment the kernel needs. Without root the kernel
  runs as the grader's own user; the limits, the fresh directory and the process-group kill still
  apply, the file protection does not.
- **Files.** The kernel starts in an empty directory of its own (its ``HOME`` and ``TMPDIR``), a new
  one for every run of the notebook, with a clean environment. The self-check modules it may
  import are copies in a read-only directory on ``PYTHONPATH``. The grader never reads anything the
  kernel writes; results come back only as JSON text (:mod:`autograder.channel`).
- **Limits** (:class:`Limits`): time per cell and for the whole notebook; memory (``RLIMIT_AS``
  per process, and the total resident size of the sandbox's processes); processes and threads
  (``RLIMIT_NPROC``); printed output per cell; bytes written. A limit that is hit kills the
  kernel's process group and every process of the sandbox account, and the result names it.

Set up through the kernel manager (:class:`SandboxKernelManager`): its launch command is a small
wrapper that sets the limits, drops to the account and ``exec``\\ s the kernel.
"""

from __future__ import annotations

import ast
import contextlib
import fcntl
import json
import os
import pwd
import shutil
import signal
import stat
import subprocess
import sys
import sysconfig
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from jupyter_client.manager import AsyncKernelManager

PACKAGE = Path(__file__).resolve().parent

#: What each limit is called in reports; ``{}`` takes the limit's value from :class:`Limits`.
LIMIT_TEXT = {
    "cell_time": "the time limit per cell ({cell:g} s)",
    "notebook_time": "the time limit for the whole notebook ({notebook:g} s)",
    "memory": "the memory limit ({memory} MB)",
    "processes": "the process limit ({processes} processes and threads)",
    "output": "the output limit ({output} MB printed by one cell)",
    "disk": "the disk limit ({disk} MB written)",
}


@dataclass
class Limits:
    """Limits of one grading.

    Parameters
    ----------
    cell : float
        Time per student cell [s]; the cell is interrupted, and the kernel replaced if it does not
        answer within ``probe`` seconds.
    case : float
        Time per call of a student function [s].
    probe : float
        Time a kernel gets to answer after an interrupt [s].
    notebook : float
        Time for the whole notebook, every re-run included [s].
    memory : int
        Address space per kernel process, and total resident memory of the sandbox [MB].
    processes : int
        Processes and threads the sandbox may have at once (the kernel alone uses about 15).
    output : int
        Output one cell may print [MB] before the kernel is stopped.
    disk : int
        Bytes the sandbox may write [MB], also the largest file.
    kept_output : int
        Characters of a cell's printed output kept for the report.
    """

    cell: float = 30.0
    case: float = 10.0
    probe: float = 5.0
    notebook: float = 300.0
    memory: int = 2048
    processes: int = 64
    output: int = 10
    disk: int = 200
    kept_output: int = 20_000

    def describe(self, limit: str) -> str:
        """Words for ``limit`` (a key of :data:`LIMIT_TEXT`) with its value."""
        return LIMIT_TEXT[limit].format(**vars(self))


class SandboxError(RuntimeError):
    """The sandbox could not be set up (the grader cannot grade; the message says why)."""


# --- Processes -------------------------------------------------------------------------------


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


# --- The account the kernel runs as ----------------------------------------------------------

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


def kill_account(acct: Account, *, pgid: int | None = None, spare: int | None = None) -> int:
    """SIGKILL every process of the sandbox (its user, or its process group ``pgid``).

    ``spare`` is left alone (the kernel, between cells). Returns how many were killed. Stopped
    first, then killed, repeatedly, so that a process forking meanwhile is caught too; zombies
    adopted by the grader are reaped.
    """
    killed = 0
    for _ in range(200):
        mine = [p for p in processes() if _belongs(p, acct, pgid) and p.pid != spare]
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


# --- The interpreter the account can run -----------------------------------------------------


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


# --- Keeping the reference and the grader's data away from the account -----------------------


def _is_checkout(root: Path) -> bool:
    """A source checkout, or the source folder of a Gradescope autograder."""
    return (root / "pyproject.toml").is_file() or (root / "run_autograder").is_file()


def private_paths(keep: list[str]) -> list[Path]:
    """What the sandbox user must not read.

    The ``trajgen`` and ``autograder`` packages wherever they are installed; in a source
    checkout (the folder holding this package, with a ``pyproject.toml`` or a
    ``run_autograder``) every entry of the
    checkout except those on the way to ``keep`` (the kernel's Python environment).
    """
    import trajgen

    out = [PACKAGE, Path(trajgen.__file__).resolve().parent]
    root = PACKAGE.parent
    if _is_checkout(root):
        needed = [Path(os.path.realpath(k)) for k in keep]
        for entry in root.iterdir():
            if not any(n == entry or entry in n.parents for n in needed):
                out.append(entry)
    return list(dict.fromkeys(out))


def lock_private(keep: list[str]) -> list[Path]:
    """Take every "other" permission off :func:`private_paths`; the checkout itself keeps only
    "other" execute when the environment lies inside it. Returns the paths changed."""
    changed = []
    targets = [(p, 0) for p in private_paths(keep)]
    root = PACKAGE.parent
    if _is_checkout(root):
        inside = any(Path(os.path.realpath(k)).is_relative_to(root) for k in keep)
        targets.append((root, stat.S_IXOTH if inside else 0))
    for path, allowed in targets:
        with contextlib.suppress(OSError):
            st = os.lstat(path)
            if stat.S_ISLNK(st.st_mode):
                continue
            mode = stat.S_IMODE(st.st_mode)
            new = (mode & ~0o007) | allowed
            if new != mode:
                os.chmod(path, new)
                changed.append(path)
    return changed


# --- The self-check modules the kernel may import --------------------------------------------


def public_modules() -> list[str]:
    """Module files of the package the self-check needs: ``check.py`` and what it imports."""
    todo, seen = ["check"], set()
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        path = PACKAGE / (name.replace(".", "/") + ".py")
        if not path.is_file():
            path = PACKAGE / name.replace(".", "/") / "__init__.py"
        if not path.is_file():
            continue
        base = name.rsplit(".", 1)[0] if "." in name else ""
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.level:
                parent = base if node.level == 1 else ""
                mod = ".".join(x for x in (parent, node.module or "") if x)
                if node.module:
                    todo.append(mod)
                todo += [".".join(x for x in (mod, a.name) if x) for a in node.names]
            elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("autograder"):
                todo.append(node.module.removeprefix("autograder").lstrip("."))
    files = []
    for name in sorted(n for n in seen if n):
        for rel in (name.replace(".", "/") + ".py", name.replace(".", "/") + "/__init__.py"):
            if (PACKAGE / rel).is_file():
                files.append(rel)
    return ["__init__.py", *files]


def write_public_lib(dest: Path) -> None:
    """Copy the self-check's modules and the package's data (nothing named secret, private or
    hidden) to ``dest/autograder``, readable by all."""
    pkg = dest / "autograder"
    for rel in public_modules():
        target = pkg / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(PACKAGE / rel, target)
    data = PACKAGE / "data"
    if data.is_dir():
        for f in data.iterdir():
            if f.is_file() and not any(w in f.name for w in ("secret", "private", "hidden")):
                (pkg / "data").mkdir(parents=True, exist_ok=True)
                shutil.copyfile(f, pkg / "data" / f.name)
    for dirpath, _, filenames in os.walk(dest):
        os.chmod(dirpath, 0o755)
        for name in filenames:
            os.chmod(os.path.join(dirpath, name), 0o644)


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


def give(path: Path, acct: Account, mode: int = 0o700) -> None:
    """Make ``path`` the account's own."""
    if acct.separate:
        os.chown(path, acct.uid, acct.gid)
    os.chmod(path, mode)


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
            tasks = sum(p.threads for p in mine if p.state != "Z")
            if self.box.account.separate and tasks >= lim.processes:
                self.trip("processes")
                return
            # Resident memory shared by forked processes is counted once (PSS).
            rss = sum(_pss_kb(p) for p in mine if p.state != "Z") / 1024
            if rss > lim.memory:
                self.trip("memory", f"{rss:.0f} MB resident")
                return
            now = time.monotonic()
            if now - last_disk >= 1.0:
                last_disk = now
                used = _disk_usage([self.box.work], self.box.account) / 2**20
                if used > lim.disk:
                    self.trip("disk", f"{used:.0f} MB written")
                    return


@dataclass
class LimitHit:
    """A limit one cell hit."""

    limit: str
    cell: int
    detail: str = ""
    extra: dict = field(default_factory=dict)
