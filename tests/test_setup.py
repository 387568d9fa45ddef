"""A student's set-up, done as a student does it, in a scratch clone of this repository: the
README's commands without make, then ``make lab`` in the same clone (as root here, in containers
and cloud workspaces). Each serves the course in JupyterLab on 127.0.0.1, and each leaves
nothing running.

The README's pip commands create the clone's environment. pip shares its cache with this
environment's installs, so only the first run on a machine downloads everything.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest
from lab_helpers import ISOLATED_DIRS, _children, _exit_with_parent, _free_port

# One group: the clone and its environment are set up once, for both ways of starting Lab.
pytestmark = [pytest.mark.slow, pytest.mark.xdist_group("setup"), pytest.mark.timeout(1200)]

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
BIN = Path(sys.executable).parent
FIRST_CHAPTER = "chapters/00_why_trajectories.ipynb"
AS_ROOT = os.geteuid() == 0
#: JupyterLab, started in a fresh clone whose environment exists, serves within this.
LAB_WITHIN_S = 60
#: The README's pip install downloads every package that pip's cache lacks.
PIP_INSTALL_S = 900


def scratch_clone(dest: Path) -> Path:
    """A fresh ``git clone`` of this repository, with this working tree's uncommitted changes
    (so that what is tested is what is here)."""
    subprocess.run(["git", "clone", "--quiet", "--no-hardlinks", ROOT, dest], check=True)

    def files(*args) -> list[str]:
        out = subprocess.run(["git", *args, "-z"], cwd=ROOT, capture_output=True, check=True)
        return [f for f in out.stdout.decode().split("\0") if f]

    for name in files("ls-files", "--modified", "--others", "--exclude-standard"):
        if (ROOT / name).is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, dest / name)
    for name in files("ls-files", "--deleted"):
        (dest / name).unlink(missing_ok=True)
    return dest


def environment(home: Path) -> dict[str, str]:
    """This process's environment with Jupyter's folders in ``home``, no display and no active
    virtual environment. HOME stays, and with it the installers' caches and configuration."""
    env = {
        k: v
        for k, v in os.environ.items()
        if not k.startswith(("JUPYTER", "IPYTHON", "VIRTUAL_ENV", "MAKE"))
        and k not in ("DISPLAY", "WAYLAND_DISPLAY", "MFLAGS", "PYTHONPATH", "TRAJGEN_TEST_SHARED")
    }
    env["PATH"] = os.pathsep.join(
        p for p in env.get("PATH", "").split(os.pathsep) if Path(p) != BIN
    )
    for name in ISOLATED_DIRS:
        (home / name.lower()).mkdir(parents=True, exist_ok=True)
        env[name] = str(home / name.lower())
    return env


def _running_in(folder: Path) -> list[str]:
    """Processes whose working directory or command line is inside ``folder``."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            cwd = os.readlink(entry / "cwd")
            cmd = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if cwd.startswith(str(folder)) or str(folder) in cmd:
            found.append(f"{entry.name}: {cmd.strip()}")
    return found


class Served:
    """A command that starts JupyterLab, in its own process group, with its output in a file."""

    def __init__(self, argv: list[str], cwd: Path, env: dict[str, str], log: Path):
        self.log_path = log
        with open(log, "wb") as out:
            self.proc = subprocess.Popen(
                argv,
                cwd=cwd,
                env=env,
                stdin=subprocess.DEVNULL,
                stdout=out,
                stderr=subprocess.STDOUT,
                start_new_session=True,
                preexec_fn=_exit_with_parent,
            )

    def log(self) -> str:
        return self.log_path.read_text(errors="replace")

    def url(self, within: float) -> str:
        """The loopback address with its token that the server prints, once it answers.

        Jupyter Server prints the address before its event loop has bound the port: on a busy
        machine a request right after the print can be refused.
        """
        deadline = time.monotonic() + within
        while time.monotonic() < deadline:
            found = re.search(r"http://127\.0\.0\.1:(\d+)/\S*\?token=\w+", self.log())
            if found and _accepts("127.0.0.1", int(found.group(1))):
                return found.group(0)
            if self.proc.poll() is not None:
                pytest.fail(f"exited with {self.proc.returncode} before serving:\n{self.log()}")
            time.sleep(0.25)
        pytest.fail(f"no JupyterLab address within {within:.0f} s:\n{self.log()[-4000:]}")

    def stop(self) -> None:
        """SIGTERM to the whole group (make and the server; the server ends its kernels)."""
        kids = _children(self.proc.pid)
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGTERM)
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(timeout=10)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and any(_alive(p) for p in kids):
            time.sleep(0.2)
        for pid in kids:
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)


def _accepts(host: str, port: int) -> bool:
    try:
        socket.create_connection((host, port), timeout=1).close()
    except OSError:
        return False
    return True


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def get(url: str) -> tuple[int, str]:
    with urllib.request.urlopen(url, timeout=30) as r:
        return r.status, r.read().decode(errors="replace")


def _served_from(url: str) -> None:
    """The address answers with JupyterLab (HTTP 200), serving the clone's first chapter."""
    status, page = get(url)
    assert status == 200 and 'id="jupyter-config-data"' in page, page[:500]
    base, token = url.split("/lab")[0], url.split("token=")[1]
    status, body = get(f"{base}/api/contents/{FIRST_CHAPTER}?content=0&token={token}")
    assert status == 200 and json.loads(body)["type"] == "notebook"


def readme_commands(shell: str) -> list[str]:
    """The commands of the README's set-up without make, for ``shell`` (its code block after
    the line naming the shell)."""
    text = README.read_text()
    section = text.split("## Set-up without make", 1)[1].split("\n## ", 1)[0]
    found = re.search(rf"^{re.escape(shell)}[^\n]*:\n\n```\w+\n(.*?)```", section, re.M | re.S)
    assert found, f"no {shell} block in the README's set-up without make"
    return [ln for ln in found.group(1).splitlines() if ln.strip()]


def test_the_readme_gives_the_same_four_steps_for_powershell_and_bash():
    ps, sh = readme_commands("PowerShell"), readme_commands("bash or zsh")
    assert len(ps) == len(sh) == 4
    assert ps[0] == "py -m venv --upgrade-deps .venv"
    assert sh[0] == "python3 -m venv --upgrade-deps .venv"
    for a, b in zip(ps[1:], sh[1:]):
        assert a.replace("\\Scripts\\", "/bin/") == b
    assert "--no-deps -r requirements.lock" in sh[1] and "--no-deps -e ." in sh[2]
    assert sh[3] == f".venv/bin/jupyter lab --LabApp.default_url=/lab/tree/{FIRST_CHAPTER}"


@pytest.fixture(scope="module")
def readme_clone(tmp_path_factory) -> tuple[Path, dict[str, str], str]:
    """A scratch clone set up by the README's commands without make (all but the last, which
    starts JupyterLab): the clone, its environment variables and the last command."""
    tmp = tmp_path_factory.mktemp("readme")
    clone = scratch_clone(tmp / "course")
    env = environment(tmp / "jupyter")
    *install, start = readme_commands("bash or zsh")
    for line in install:  # literally, one after the other, as typed into bash
        run = subprocess.run(
            ["bash", "-c", line], cwd=clone, env=env, capture_output=True, text=True,
            timeout=PIP_INSTALL_S,
        )  # fmt: skip
        assert run.returncode == 0, f"{line}\n{run.stdout[-3000:]}\n{run.stderr[-3000:]}"
    return clone, env, start


def test_the_readmes_set_up_without_make_serves_the_first_chapter(readme_clone, tmp_path):
    clone, env, start = readme_clone
    # The README's advice for the last line: as root add --allow-root; without a display (as
    # here) add --no-browser.
    extra = " --no-browser" + (" --allow-root" if AS_ROOT else "")
    lab = Served(["bash", "-c", f"exec {start}{extra}"], clone, env, tmp_path / "lab.log")
    try:
        url = lab.url(within=LAB_WITHIN_S)
        _served_from(url)
        assert f"/lab/tree/{FIRST_CHAPTER}?token=" in url  # it opens on the first chapter
    finally:
        lab.stop()
    assert not _running_in(clone)


def test_make_lab_serves_lab_within_a_minute_in_a_clone_the_readme_set_up(readme_clone, tmp_path):
    """As root (here): ``--allow-root``; no display: the URL is printed, no browser tried.

    In the clone the README's pip commands set up, ``make lab`` finds every package of the lock
    installed and only adds its stamp. A fresh clone without an environment is what ``make
    test`` itself starts from (CI runs it in one); the environment it makes is checked below."""
    clone, env, _ = readme_clone
    # This environment's uv (its cache is shared anyway); a port of its own on a shared machine.
    args = [f"UV={BIN / 'uv'}"] if (BIN / "uv").exists() else []
    args.append(f"LAB_ARGS=--port={_free_port()}")
    lab = Served(["make", "lab", *args], clone, env, tmp_path / "make-lab.log")
    try:
        url = lab.url(within=LAB_WITHIN_S)  # a bound on the wait
        _served_from(url)
        assert f"/lab/tree/{FIRST_CHAPTER}?token=" in url  # it opens on the first chapter
        log = lab.log()
        assert "No display: open the URL below in a browser." in log
        assert "--no-browser" in log and ("--allow-root" in log) == AS_ROOT
        assert "Running as root is not recommended" not in log
    finally:
        lab.stop()
    assert (clone / ".venv" / ".installed-stamp").is_file()
    assert not _running_in(clone)


def test_the_environment_make_installs_holds_its_bytecode():
    """``make env`` (which made the environment these tests run in) installs with bytecode, as
    pip does: where PYTHONDONTWRITEBYTECODE is set, every kernel and server would otherwise
    compile what it imports at each start."""
    probe = (
        "import importlib.util as u, os, numpy, matplotlib.pyplot as m, jupyterlab as j;"
        "print([p.__name__ for p in (numpy, m, j) if not os.path.isfile(u.cache_from_source("
        "p.__file__))])"
    )
    compiled = subprocess.run(
        [sys.executable, "-c", probe],
        env={**os.environ, "PYTHONDONTWRITEBYTECODE": "1"},  # the probe itself writes none
        capture_output=True,
        text=True,
    )
    assert compiled.stdout.strip() == "[]", compiled.stdout + compiled.stderr
