"""A real JupyterLab in Debian's Chromium, for the end-to-end tests in ``test_lab_e2e.py``.

:class:`LabServer` runs ``jupyter lab`` on loopback with every Jupyter, IPython and matplotlib
folder in a temporary directory, so nothing is read from or written to the user's home.
:class:`LabBrowser` drives ``/usr/bin/chromium`` through Playwright (no downloaded browser) with a
fresh profile and lets through only requests to 127.0.0.1. :class:`NotebookPage` is one notebook
opened in the browser's JupyterLab page: wait for the kernel, run it, read its cells, find its
figures and work their controls the way a person does.
"""

from __future__ import annotations

import ctypes
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from chromium_launch import CHROMIUM as _CHROMIUM
from chromium_launch import CHROMIUM_ARGS, require_chromium

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = Path(_CHROMIUM)

# Written as JupyterLab user settings in the temporary settings folder: no news prompt, no
# update check, every cell kept in the page (windowing would drop off-screen cells from the
# DOM) and no autosave (the notebooks are copies, but nothing should be written anyway).
USER_SETTINGS = {
    "@jupyterlab/apputils-extension/notification": {
        "fetchNews": "false",
        "checkForUpdates": False,
    },
    "@jupyterlab/notebook-extension/tracker": {"windowingMode": "none"},
    "@jupyterlab/docmanager-extension/plugin": {"autosave": False},
}

# Folders the server, its kernels and matplotlib would otherwise take from the home directory.
ISOLATED_DIRS = (
    "JUPYTER_CONFIG_DIR",
    "JUPYTER_DATA_DIR",
    "JUPYTER_RUNTIME_DIR",
    "IPYTHONDIR",
    "MPLCONFIGDIR",
    "JUPYTERLAB_SETTINGS_DIR",
    "JUPYTERLAB_WORKSPACES_DIR",
)

# Generous waits: the machine is shared, so a slow moment must not fail a test. None of these
# is an assertion about speed; they only bound how long a broken page can hang the run.
SERVER_START_S = 90
KERNEL_IDLE_S = 90
RUN_ALL_S = 180
FIGURE_CHANGE_S = 60  # well under a second when quiet; a loaded machine has taken over 20 s
SETTLE_QUIET_S = 0.4
FAILING_FIGURE_WAIT_S = 3
RENDER_WAIT_S = 30
MOUSE_PAUSE_S = 0.04


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _exit_with_parent() -> None:
    """In the child before exec: get SIGTERM if the test process dies without cleaning up."""
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG; the server then shuts its kernels down


def _children(pid: int) -> list[int]:
    """Process ids of every descendant of ``pid`` (read from /proc)."""
    parent_of = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        # The command name (field 2) may contain spaces; the parent id follows its ')'.
        parent_of[int(entry.name)] = int(stat.rsplit(")", 1)[1].split()[1])
    found, frontier = [], [pid]
    while frontier:
        p = frontier.pop()
        kids = [c for c, pp in parent_of.items() if pp == p]
        found += kids
        frontier += kids
    return found


def copy_notebooks(dest: Path, folders=("chapters", "exercises")) -> Path:
    """Copy the course's notebook folders into ``dest``, which the server then serves.

    The committed notebooks stay untouched (and without outputs) whatever the page does.
    """
    for name in folders:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(
                src, dest / name, ignore=shutil.ignore_patterns(".ipynb_checkpoints", "_build")
            )
    return dest


class LabServer:
    """``jupyter lab`` on 127.0.0.1 with its own configuration, data and runtime folders."""

    def __init__(self, home: Path, notebook_dir: Path):
        self.home = home
        self.notebook_dir = notebook_dir
        self.port = _free_port()
        self.base_url = f"http://127.0.0.1:{self.port}"
        self.log_path = home / "jupyter-lab.log"
        self.proc: subprocess.Popen | None = None

    def environment(self) -> dict[str, str]:
        env = {k: v for k, v in os.environ.items() if not k.startswith(("JUPYTER", "IPYTHON"))}
        for name in ISOLATED_DIRS:
            folder = self.home / name.lower()
            folder.mkdir(parents=True, exist_ok=True)
            env[name] = str(folder)
        env.update(_private_home(self.home / "home"))  # whatever else looks in ~ finds this
        env.pop("TRAJGEN_STATIC", None)  # the live figures, not the static-site form
        env["PYTHONUNBUFFERED"] = "1"
        return env

    def write_settings(self, settings_dir: Path) -> None:
        for plugin, values in USER_SETTINGS.items():
            path = settings_dir / f"{plugin}.jupyterlab-settings"
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(values, indent=2))

    def command(self) -> list[str]:
        return [
            str(Path(sys.executable).with_name("jupyter")),
            "lab",
            "--no-browser",
            "--ip=127.0.0.1",
            f"--port={self.port}",
            "--port-retries=0",
            "--ServerApp.token=",
            "--ServerApp.password=",
            "--allow-root",
            f"--ServerApp.root_dir={self.notebook_dir}",
            "--LabApp.news_url=None",
            "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
            "--LabApp.expose_app_in_browser=True",
        ]

    def start(self) -> LabServer:
        env = self.environment()
        self.write_settings(Path(env["JUPYTERLAB_SETTINGS_DIR"]))
        with open(self.log_path, "wb") as log:  # the server keeps its own descriptor
            self.proc = subprocess.Popen(
                self.command(),
                cwd=self.notebook_dir,
                env=env,
                stdin=subprocess.DEVNULL,
                stdout=log,
                stderr=subprocess.STDOUT,
                start_new_session=True,  # its own process group, so stop() can end all of it
                preexec_fn=_exit_with_parent,
            )
        deadline = time.monotonic() + SERVER_START_S
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"jupyter lab exited with {self.proc.returncode}:\n{self.log()}")
            try:
                with urllib.request.urlopen(self.base_url + "/api/status", timeout=2) as r:
                    if r.status == 200:
                        return self
            except (urllib.error.URLError, OSError):
                pass
            time.sleep(0.2)
        self.stop()
        raise RuntimeError(f"jupyter lab did not answer within {SERVER_START_S} s:\n{self.log()}")

    def log(self) -> str:
        try:
            return self.log_path.read_text(errors="replace")
        except OSError:
            return ""

    def stop(self) -> None:
        """End the server, its kernels (own sessions, so found by parentage) and its group."""
        if self.proc is None or self.proc.poll() is not None:
            return
        pid = self.proc.pid
        kernels = _children(pid)
        try:
            os.killpg(pid, signal.SIGTERM)  # the server shuts its kernels down on SIGTERM
        except ProcessLookupError:
            pass
        try:
            self.proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(pid, signal.SIGKILL)
            self.proc.wait(timeout=10)
        for child in kernels:
            try:
                os.kill(child, signal.SIGKILL)
            except ProcessLookupError:
                pass


def _private_home(home: Path) -> dict[str, str]:
    """Environment that points HOME and the XDG folders into ``home``."""
    env = {"HOME": str(home)}
    for name, sub in (("XDG_CONFIG_HOME", ".config"), ("XDG_CACHE_HOME", ".cache")):
        (home / sub).mkdir(parents=True, exist_ok=True)
        env[name] = str(home / sub)
    return env


def _local(url: str) -> bool:
    return re.match(r"^(https?|wss?)://127\.0\.0\.1(:\d+)?(/|$)", url) is not None


class LabBrowser:
    """Debian's Chromium through Playwright, with a fresh profile and only loopback traffic."""

    def __init__(self, profile_dir: Path):
        self.profile_dir = profile_dir
        self.blocked: list[str] = []
        self.console: list[str] = []
        self._pw = None
        self.context = None
        self._page = None
        self._pages = 0

    def start(self) -> LabBrowser:
        from playwright.sync_api import sync_playwright

        self._pw = sync_playwright().start()
        try:
            self.context = self._pw.chromium.launch_persistent_context(
                str(self.profile_dir),  # Playwright passes it as --user-data-dir
                executable_path=str(CHROMIUM),
                args=CHROMIUM_ARGS,
                headless=True,
                viewport={"width": 1400, "height": 1000},
                service_workers="block",
                # Chromium keeps crash reports and caches under ~ whatever the profile is.
                env={**os.environ, **_private_home(self.profile_dir.parent / "browser-home")},
            )
            self.context.route("**/*", self._route)
            # Local websockets (the kernel's) are not routed at all; any other is closed.
            self.context.route_web_socket(re.compile(r"^wss?://(?!127\.0\.0\.1[:/])"), self._ws)
        except BaseException:
            self.stop()
            raise
        return self

    def lab_page(self, base_url: str):
        """The page holding JupyterLab, booted on first use or after :meth:`discard_page`."""
        if self._page is not None and not self._page.is_closed():
            return self._page
        page = self.context.new_page()
        page.on("console", lambda m: self.console.append(f"[{m.type}] {m.text}"))
        page.on("pageerror", lambda e: self.console.append(f"[pageerror] {e}"))
        page.set_default_timeout(30_000)
        # A workspace of its own, so no layout from an earlier run is restored.
        page.goto(f"{base_url}/lab/workspaces/e2e-{os.getpid()}-{self._pages}")
        self._pages += 1
        page.wait_for_function(
            "() => window.jupyterapp && document.querySelector('#jp-main-statusbar')",
            timeout=KERNEL_IDLE_S * 1000,
        )
        page.evaluate("async () => { await window.jupyterapp.restored; }")
        self._page = page
        return page

    def discard_page(self) -> None:
        """Close the page (after a failure), so the next notebook gets a freshly booted one."""
        if self._page is not None and not self._page.is_closed():
            self._page.close()
        self._page = None

    def _route(self, route) -> None:
        url = route.request.url
        if _local(url) or url.startswith(("data:", "blob:")):
            route.continue_()
        else:
            self.blocked.append(url)
            route.abort("blockedbyclient")

    def _ws(self, ws) -> None:
        self.blocked.append(ws.url)
        ws.close()

    def stop(self) -> None:
        try:
            if self.context is not None:
                self.context.close()
        finally:
            self.context = None
            if self._pw is not None:
                self._pw.stop()
                self._pw = None


# --- in the page ------------------------------------------------------------------------------

# The notebook panel for a path, through the application object that expose_app_in_browser puts
# on window.
_PANEL_JS = """
(path) => Array.from(window.jupyterapp.shell.widgets('main'))
    .find(w => w.context && w.context.path === path && w.content && w.content.widgets)
"""

_KERNEL_JS = f"""
(path) => {{
  const panel = ({_PANEL_JS})(path);
  const kernel = panel && panel.sessionContext.session && panel.sessionContext.session.kernel;
  const bar = document.querySelector('#jp-main-statusbar');
  return {{
    kernel: kernel ? kernel.status : null,
    connection: kernel ? kernel.connectionStatus : null,
    statusbar: bar ? bar.innerText : '',
  }};
}}
"""

# Code run in the kernel through the panel's kernel connection, its stdout collected.
_KERNEL_EXEC_JS = f"""
async ([path, code]) => {{
  const panel = ({_PANEL_JS})(path);
  const kernel = panel.sessionContext.session.kernel;
  const future = kernel.requestExecute({{code, silent: false, store_history: false}});
  let stdout = '', error = '';
  future.onIOPub = msg => {{
    const t = msg.header.msg_type;
    if (t === 'stream' && msg.content.name === 'stdout') stdout += msg.content.text;
    if (t === 'stream' && msg.content.name === 'stderr') error += msg.content.text;
    if (t === 'error') error += msg.content.ename + ': ' + msg.content.evalue;
  }};
  await future.done;
  return {{stdout, error}};
}}
"""

_CELLS_JS = f"""
(path) => {{
  const panel = ({_PANEL_JS})(path);
  return panel.content.widgets.map((cell, index) => {{
    const m = cell.model;
    const outputs = m.type === 'code' ? m.outputs.toJSON() : [];
    return {{
      index,
      type: m.type,
      tags: m.getMetadata('tags') || [],
      source: m.sharedModel.getSource(),
      execution_count: m.type === 'code' ? m.executionCount : null,
      // Queued or running: the model says so, and the prompt shows [*].
      running: m.type === 'code' && (m.executionState === 'running'
          || /\\*/.test((cell.node.querySelector('.jp-InputPrompt') || {{}}).innerText || '')),
      outputs: outputs.map(o => ({{
        output_type: o.output_type,
        name: o.name || null,
        ename: o.ename || null,
        evalue: o.evalue || null,
        text: Array.isArray(o.text) ? o.text.join('') : (o.text || ''),
        traceback: (o.traceback || []).join('\\n'),
        mimes: Object.keys(o.data || {{}}),
        plain: o.data && o.data['text/plain'] ? [].concat(o.data['text/plain']).join('') : '',
        html: o.data && o.data['text/html'] ? [].concat(o.data['text/html']).join('') : '',
      }})),
      widget_views: cell.node.querySelectorAll(
        '.jp-OutputArea-output .jupyter-widgets:not(.jupyter-widgets *)').length,
      shown_errors: cell.node.querySelectorAll(
        '.jp-OutputArea-output[data-mime-type="application/vnd.jupyter.stderr"]').length,
      shown_text: cell.model.type === 'code'
        ? Array.from(cell.node.querySelectorAll('.jp-OutputArea-output'))
            .map(e => e.innerText).join('\\n')
        : '',
    }};
  }});
}}
"""

# Every displayed widget that shows a picture (an ipywidgets Image or an ipympl canvas) is a
# figure; each gets a data attribute so that Playwright can address it and its controls.
_FIGURES_JS = f"""
(path) => {{
  const panel = ({_PANEL_JS})(path);
  const found = [];
  panel.content.widgets.forEach((cell, index) => {{
    if (cell.model.type !== 'code') return;
    cell.node.querySelectorAll('.jp-OutputArea-output').forEach(out => {{
      if (!out.querySelector('.jupyter-widgets')) return;
      if (!out.querySelector('img.widget-image, canvas')) return;
      const id = `${{index}}-${{found.length}}`;
      out.setAttribute('data-e2e-figure', id);
      found.push({{id, cell: index}});
    }});
  }});
  return found;
}}
"""

# What a figure shows: a digest of every picture's bytes (the Image widget's blob, a canvas'
# pixels) and the markup of its HTML readouts. Only loaded pictures count.
_STATE_JS = """
async (el) => {
  const hex = buf => Array.from(new Uint8Array(buf)).map(b => b.toString(16).padStart(2, '0'))
      .join('');
  const digest = async bytes => hex(await crypto.subtle.digest('SHA-256', bytes));
  const pictures = [];
  for (const img of el.querySelectorAll('img.widget-image')) {
    if (!img.src || !img.complete || img.naturalWidth === 0) { pictures.push(null); continue; }
    const r = await fetch(img.src);
    pictures.push(await digest(await r.arrayBuffer()));
  }
  // A canvas' pixels as they are (a PNG of them would cost five times as much, every poll).
  for (const c of el.querySelectorAll('canvas')) {
    const size = `${c.width}x${c.height}`;
    pictures.push(c.width && c.height ? size + ':' + await digest(
        c.getContext('2d').getImageData(0, 0, c.width, c.height).data) : size);
  }
  // The markup, not only the text: a readout may answer by emphasis (a row turning bold).
  const readout = Array.from(el.querySelectorAll('.widget-html, .widget-htmlmath'))
      .map(e => e.innerHTML.trim()).join('\\n');
  return {pictures, readout};
}
"""

# The operable controls of a figure, in the order a reader meets them.
_CONTROLS_JS = """
(el) => {
  const kinds = [
    ['.widget-slider', 'slider'],
    ['.widget-play', 'play'],
    ['.widget-toggle-buttons', 'toggle-buttons'],
    ['.widget-toggle-button', 'toggle-button'],
    ['.widget-checkbox', 'checkbox'],
    ['.widget-dropdown', 'dropdown'],
    ['.widget-radio-box', 'radio'],
  ];
  const known = kinds.map(k => k[0]).join(', ');
  const label = w => {
    const texts = Array.from(w.querySelectorAll('.widget-label, label, span'))
        .map(l => l.innerText.replace(/[\\u200b\\s]+/g, ' ').trim()).filter(t => t);
    if (w.matches('button')) texts.unshift(w.innerText.trim());
    return texts[0] || w.getAttribute('title') || '';
  };
  const controls = [];
  // Document order, so a checkbox that enables the sliders after it is met first.
  for (const w of el.querySelectorAll(known)) {
    const outer = w.parentElement && w.parentElement.closest(known);
    if (outer) continue;  // a button inside a ToggleButtons group, a slider's parts...
    const kind = kinds.find(k => w.matches(k[0]))[1];
    if (kind === 'slider' && !w.querySelector('.noUi-handle')) continue;
    const n = controls.length;
    w.setAttribute('data-e2e-control', String(n));
    const c = {index: n, kind, label: label(w)};
    if (kind === 'toggle-buttons')
      c.options = Array.from(w.querySelectorAll('button')).map(b => b.innerText.trim());
    controls.push(c);
  }
  // Anything else that takes input is reported, so a new kind of control is not silently
  // left untested.
  const other = Array.from(el.querySelectorAll(
      '.widget-button, .widget-text, .widget-textarea, .widget-select, .widget-select-multiple, '
      + '.widget-colorpicker, .widget-datepicker, .widget-combobox, .widget-tagsinput'))
    .filter(w => !w.closest(known))
    .map(w => w.className);
  return {controls, other};
}
"""


# What a person reads off a control: a slider's readout, the pressed toggle, the choice made.
_VALUE_JS = """
(w, kind) => {
  if (kind === 'slider') {
    const r = w.querySelector('.widget-readout');
    return r ? r.innerText.trim() : w.querySelector('.noUi-handle').getAttribute('aria-valuenow');
  }
  if (kind === 'toggle-buttons') {
    const b = w.querySelector('button.mod-active');
    return b ? b.innerText.trim() : '';
  }
  if (kind === 'toggle-button') return w.classList.contains('mod-active') ? 'on' : 'off';
  if (kind === 'checkbox') return w.querySelector('input').checked ? 'on' : 'off';
  if (kind === 'dropdown') return w.querySelector('select').value;
  if (kind === 'radio') {
    const r = w.querySelector('input[type=radio]:checked');
    return r ? r.value : '';
  }
  return '';
}
"""


# A slider found by its label: the readout text and the knob's aria-valuenow.
_SLIDER_JS = """
(el, label) => {
  for (const w of el.querySelectorAll('.widget-slider')) {
    const l = w.querySelector('.widget-label');
    if (!l || l.innerText.replace(/[\\u200b\\s]+/g, ' ').trim() !== label) continue;
    const r = w.querySelector('.widget-readout'), k = w.querySelector('.noUi-handle');
    return {readout: r ? r.innerText.trim() : null,
            knob: k ? k.getAttribute('aria-valuenow') : null};
  }
  return null;
}
"""

_DISABLED_JS = """
(w) => w.querySelector('[disabled], .noUi-target[disabled]') !== null
    || w.matches('[disabled]')
"""


@dataclass
class Operation:
    """One control worked by hand and what the figure did in answer."""

    control: str
    action: str
    before: str = ""
    after: str = ""
    picture_changed: bool = False
    readout_changed: bool = False
    skipped: str = ""

    def __str__(self) -> str:
        if self.skipped:
            return f"{self.control}: not operated ({self.skipped})"
        moved = f" ({self.before} -> {self.after})" if self.before or self.after else ""
        seen = ", ".join(
            s
            for s, ok in (("picture", self.picture_changed), ("readout", self.readout_changed))
            if ok
        )
        return f"{self.control}: {self.action}{moved}; changed: {seen or 'nothing'}"


@dataclass
class FigureReport:
    figure: str
    has_readout: bool
    operations: list[Operation] = field(default_factory=list)
    other_inputs: list[str] = field(default_factory=list)


class NotebookPage:
    """One notebook opened in the browser's JupyterLab page (File > Open, as a person does)."""

    def __init__(self, browser: LabBrowser, server: LabServer, path: str):
        self.server = server
        self.path = path
        self.page = browser.lab_page(server.base_url)
        self._console = browser.console
        self._console_from = len(browser.console)
        self.focus = None  # the figure being worked, shown in a failure screenshot
        self.unsettled = 0  # waits for a figure to rest that ran out of time

    @property
    def console(self) -> list[str]:
        """Browser console lines since this notebook was opened."""
        return self._console[self._console_from :]

    # -- opening and running ------------------------------------------------------------------
    def open(self) -> None:
        """Open the notebook, make it the current tab and wait until its kernel is idle."""
        self.page.evaluate(
            "(path) => { window.jupyterapp.commands.execute('docmanager:open', {path}); }",
            self.path,
        )
        self.page.wait_for_function(
            f"""(path) => {{
              const panel = ({_PANEL_JS})(path);
              if (!panel) return false;
              window.jupyterapp.shell.activateById(panel.id);
              panel.node.setAttribute('data-e2e-notebook', path);
              return window.jupyterapp.shell.currentWidget === panel;
            }}""",
            arg=self.path,
            timeout=KERNEL_IDLE_S * 1000,
        )
        self.wait_kernel_idle()

    def kernel_state(self) -> dict:
        return self.page.evaluate(_KERNEL_JS, self.path)

    def wait_kernel_idle(self, timeout: float = KERNEL_IDLE_S) -> None:
        """Idle as the status bar reads it, with a connected kernel behind it."""
        deadline = time.monotonic() + timeout
        state = {}
        while time.monotonic() < deadline:
            state = self.kernel_state()
            if (
                state["kernel"] == "idle"
                and state["connection"] == "connected"
                and re.search(r"\|\s*Idle\b", state["statusbar"])
            ):
                return
            time.sleep(0.2)
        raise AssertionError(f"{self.path}: kernel not idle after {timeout} s: {state}")

    def run_all(self) -> bool:
        """Run every cell (Run > Run All Cells); wait until no cell is queued or running.

        The command's promise settles early when a cell raises (the rest are still queued in
        the kernel), and the kernel reads idle for a moment between two cells, so the cells'
        own state decides, twice in a row with the kernel idle.
        """
        ok = self.page.evaluate(
            "async () => await window.jupyterapp.commands.execute('notebook:run-all-cells')"
        )
        deadline = time.monotonic() + RUN_ALL_S
        quiet = 0
        while quiet < 2:
            if time.monotonic() > deadline:
                running = [c["index"] + 1 for c in self.cells() if c["running"]]
                raise AssertionError(f"{self.path}: cells {running} still running")
            self.wait_kernel_idle(RUN_ALL_S)
            quiet = quiet + 1 if not any(c["running"] for c in self.cells()) else 0
            time.sleep(0.2)
        return bool(ok)

    def cells(self) -> list[dict]:
        return self.page.evaluate(_CELLS_JS, self.path)

    def shutdown_kernel(self) -> None:
        self.page.evaluate(
            f"async (path) => {{ const p = ({_PANEL_JS})(path); "
            "if (p) await p.sessionContext.shutdown(); }",
            self.path,
        )

    def kernel_eval(self, code: str) -> str:
        """Run ``code`` in the notebook's kernel, outside any cell (nothing is shown in the
        notebook), and return what it printed; a Python error raises AssertionError."""
        out = self.page.evaluate(_KERNEL_EXEC_JS, [self.path, code])
        if out["error"]:
            raise AssertionError(f"kernel code failed: {out['error']}\n{code}")
        return out["stdout"]

    def close(self) -> None:
        """Shut the kernel down and drop the tab unsaved (the served file stays as it was)."""
        self.shutdown_kernel()
        self.page.evaluate(
            f"(path) => {{ const p = ({_PANEL_JS})(path); if (p) p.dispose(); }}", self.path
        )

    # -- figures --------------------------------------------------------------------------------
    def figures(self) -> list[dict]:
        return self.page.evaluate(_FIGURES_JS, self.path)

    def figure(self, fig_id: str):
        return self.page.locator(f'[data-e2e-notebook="{self.path}"] [data-e2e-figure="{fig_id}"]')

    def state(self, fig) -> dict:
        return fig.evaluate(_STATE_JS)

    def wait_rendered(self, fig, timeout: float = FIGURE_CHANGE_S) -> dict:
        deadline = time.monotonic() + timeout
        state = self.state(fig)
        while time.monotonic() < deadline:
            if state["pictures"] and None not in state["pictures"]:
                return state
            time.sleep(0.1)
            state = self.state(fig)
        raise AssertionError(f"figure never showed a picture: {state}")

    def settle(self, fig) -> dict:
        """Wait until the kernel is idle and the figure has stopped changing.

        First a round trip through the kernel: the page's widget and mouse messages go on the
        same channel, in order, so every event sent before has been handled (and its draw sent)
        when it returns. On a busy machine the kernel may otherwise read idle before an event
        reaches it, and the quiet time pass before its picture arrives."""
        self.wait_kernel_idle()
        self.kernel_eval("pass")
        last, quiet_since = self.state(fig), time.monotonic()
        deadline = time.monotonic() + FIGURE_CHANGE_S
        while time.monotonic() < deadline:
            time.sleep(0.15)
            now = self.state(fig)
            if now != last:
                last, quiet_since = now, time.monotonic()
            elif time.monotonic() - quiet_since >= SETTLE_QUIET_S:
                break
        else:  # still changing: the summary says so (a figure that never rests costs time)
            self.unsettled += 1
        return last

    def wait_change(
        self, fig, before: dict, want_readout: bool, timeout: float = FIGURE_CHANGE_S
    ) -> dict:
        """Poll until the picture (and the readout, if wanted) differ from ``before``."""
        deadline = time.monotonic() + timeout
        now = before
        while time.monotonic() < deadline:
            now = self.state(fig)
            pic = now["pictures"] != before["pictures"] and None not in now["pictures"]
            text = now["readout"] != before["readout"]
            if pic and (text or not want_readout):
                return now
            time.sleep(0.1)
        return now

    def controls(self, fig) -> dict:
        return fig.evaluate(_CONTROLS_JS)

    def slider_reading(self, fig, label: str) -> dict | None:
        """What the slider labelled ``label`` shows: its readout and its knob's value."""
        return fig.evaluate(_SLIDER_JS, label)

    # -- the mouse on a canvas ----------------------------------------------------------------
    def canvas_box(self, fig) -> dict:
        """The figure's ipympl canvas, scrolled into view: its box in viewport CSS pixels."""
        canvas = fig.locator("canvas").first
        canvas.scroll_into_view_if_needed()
        return canvas.bounding_box()

    def mouse_path(self, points, press: bool = True, pause: float = MOUSE_PAUSE_S) -> None:
        """The pointer to ``points[0]``, the button down (if ``press``), a move to each further
        point ``pause`` seconds apart, the button up: as a hand drags (viewport CSS pixels)."""
        mouse = self.page.mouse
        mouse.move(*points[0])
        if press:
            mouse.down()
        for p in points[1:]:
            time.sleep(pause)
            mouse.move(*p)
        if press:
            time.sleep(pause)
            mouse.up()

    def operate(
        self, fig, control: dict, readout: bool, patience: float = FIGURE_CHANGE_S
    ) -> Operation:
        """Work one control like a person, then record what changed in the figure.

        ``patience`` bounds the wait for the figure's answer [s].
        """
        ctl = fig.locator(f'[data-e2e-control="{control["index"]}"]')
        kind = control["kind"]
        op = Operation(
            control=f"{kind} {control['label']!r}" if control["label"] else kind, action=""
        )
        before = self.settle(fig)
        if ctl.evaluate(_DISABLED_JS):
            op.skipped = "disabled"
            return op
        op.before = ctl.evaluate(_VALUE_JS, kind)
        if kind == "slider":
            # Keyboard on the focused handle; at the top of its range it goes the other way.
            handle = ctl.locator(".noUi-handle").first
            now = float(handle.get_attribute("aria-valuenow"))
            key = (
                "ArrowLeft" if now >= float(handle.get_attribute("aria-valuemax")) else "ArrowRight"
            )
            handle.focus()
            for _ in range(3):
                self.page.keyboard.press(key)
            op.action = f"3 x {key} on the focused handle"
        elif kind == "play":
            ctl.locator("button").first.click()  # the play/pause button
            op.action = "click Play"
        elif kind == "toggle-buttons":
            buttons = ctl.locator("button")
            target = next(i for i, t in enumerate(control["options"]) if t != op.before)
            buttons.nth(target).click()
            op.action = f"click {control['options'][target]!r}"
        elif kind == "toggle-button":
            ctl.click()
            op.action = "click"
        elif kind == "checkbox":
            ctl.locator("input").first.click()
            op.action = "click"
        elif kind == "dropdown":
            select = ctl.locator("select")
            values = select.locator("option").evaluate_all("os => os.map(o => o.value)")
            select.select_option(next(v for v in values if v != select.input_value()))
            op.action = "choose another option"
        elif kind == "radio":
            radios = ctl.locator("input[type=radio]")
            for i in range(radios.count()):
                if not radios.nth(i).is_checked():
                    radios.nth(i).click()
                    op.action = f"click option {i + 1}"
                    break
        now = self.wait_change(fig, before, want_readout=readout, timeout=patience)
        if kind == "play" and ctl.locator("button i.fa-pause").count():
            ctl.locator("button").first.click()  # pause, so the next control starts still
            op.action += ", then Pause"
        op.after = ctl.evaluate(_VALUE_JS, kind)
        op.picture_changed = now["pictures"] != before["pictures"]
        op.readout_changed = now["readout"] != before["readout"]
        return op

    def work_figures(self, figures: list[dict], cells: list[dict]):
        """Operate every control of every figure; returns (reports, failures).

        Each control must change the picture; where the figure has a readout, that too.
        """
        reports, failures = [], []
        for f in figures:
            fig = self.figure(f["id"])
            self.focus = fig
            lines = [ln for ln in cells[f["cell"]]["source"].splitlines() if ln.strip()]
            name = f"cell {f['cell'] + 1} `{lines[-1].strip() if lines else ''}`"
            start = self.wait_rendered(fig)
            found = self.controls(fig)
            report = FigureReport(name, bool(start["readout"]), other_inputs=found["other"])
            reports.append(report)
            if not found["controls"]:
                failures.append(f"{name}: no control found to operate ({found})")
            patience = FIGURE_CHANGE_S
            for control in found["controls"]:
                op = self.operate(fig, control, readout=report.has_readout, patience=patience)
                report.operations.append(op)
                if op.skipped:
                    continue
                if not op.picture_changed:
                    failures.append(f"{name}: {op} -- the picture did not change")
                elif report.has_readout and not op.readout_changed:
                    failures.append(f"{name}: {op} -- the readout did not change")
                else:
                    continue
                # Already failing: the remaining controls are still tried, but a figure that
                # has shown it does not answer is not waited for as long.
                patience = FAILING_FIGURE_WAIT_S
            if not any(not op.skipped for op in report.operations) and found["controls"]:
                failures.append(f"{name}: every control was disabled")
        return reports, failures

    # -- failure evidence ---------------------------------------------------------------------
    def save_evidence(self, folder: Path, name: str) -> list[Path]:
        folder.mkdir(parents=True, exist_ok=True)
        saved = []
        shot = folder / f"{name}.png"
        try:
            if self.focus is not None:
                self.focus.scroll_into_view_if_needed(timeout=5_000)
            self.page.screenshot(path=str(shot), full_page=True)
            saved.append(shot)
        except Exception as exc:  # the page may be the thing that broke
            self.console.append(f"[screenshot failed] {exc}")
        log = folder / f"{name}.console.txt"
        log.write_text("\n".join(self.console) + "\n")
        saved.append(log)
        try:
            cells = folder / f"{name}.cells.json"
            cells.write_text(json.dumps(self.cells(), indent=1))
            saved.append(cells)
        except Exception as exc:
            log.write_text(log.read_text() + f"[cells unavailable] {exc}\n")
        return saved


def log_console_text(nb: NotebookPage) -> str:
    """What the notebook's log console holds (widget callback tracebacks land there), or ""."""
    title = nb.page.evaluate(
        "() => { const i = document.querySelector('.jp-LogConsoleStatusItem [title]');"
        " return i ? i.getAttribute('title') : ''; }"
    )
    m = re.search(r"(\d+) log entr", title or "")
    if not m or int(m.group(1)) == 0:
        return ""
    nb.page.evaluate("() => window.jupyterapp.commands.execute('logconsole:open')")
    panel = nb.page.locator(".jp-LogConsolePanel").first
    panel.wait_for(state="attached")
    return panel.inner_text()


# --- one JupyterLab per test module -----------------------------------------------------------


def rel(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


def notebook_id(path: Path) -> str:
    return rel(path).removesuffix(".ipynb")


@dataclass
class Lab:
    server: LabServer
    browser: LabBrowser
    artifacts: Path
    summary: list[str]


def _artifacts_dir(config, name: str) -> Path:
    """``test-artifacts/<name>`` beside the JUnit report when there is one, else in the repo."""
    xml = getattr(config.option, "xmlpath", None)
    base = Path(xml).resolve().parent if xml else ROOT
    return base / "test-artifacts" / name


def _interrupt(signum, _frame):
    raise KeyboardInterrupt(f"signal {signum}")


def start_lab(request, name: str) -> Lab:
    """A JupyterLab server and a browser for one test module (call it from a module-scoped
    fixture); both are stopped when the module is done. Evidence of failures goes to
    ``test-artifacts/<name>``."""
    require_chromium()
    # A terminated run (a CI time-out sends SIGTERM) still tears the fixtures down.
    if signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:
        signal.signal(signal.SIGTERM, _interrupt)
        request.addfinalizer(lambda: signal.signal(signal.SIGTERM, signal.SIG_DFL))
    home = Path(tempfile.mkdtemp(prefix="trajgen-lab-"))
    request.addfinalizer(lambda: shutil.rmtree(home, ignore_errors=True))
    artifacts = _artifacts_dir(request.config, name)
    shutil.rmtree(artifacts, ignore_errors=True)  # only this run's evidence stays
    notebooks = copy_notebooks(home / "notebooks")

    server = LabServer(home, notebooks)
    request.addfinalizer(server.stop)  # registered first, so it runs after the browser's
    server.start()
    browser = LabBrowser(home / "chromium-profile")
    request.addfinalizer(browser.stop)
    browser.start()

    summary: list[str] = []

    def write_summary():
        if summary:
            artifacts.mkdir(parents=True, exist_ok=True)
            (artifacts / "operated.txt").write_text("\n".join(summary) + "\n")

    request.addfinalizer(write_summary)
    return Lab(server, browser, artifacts, summary)


@contextmanager
def opened(lab: Lab, path: Path):
    """The notebook open in JupyterLab; on failure its evidence is saved; always closed."""
    blocked_before = len(lab.browser.blocked)
    name = notebook_id(path).replace("/", "__")
    nb, failed = None, True
    try:
        nb = NotebookPage(lab.browser, lab.server, rel(path))
        yield nb
        blocked = lab.browser.blocked[blocked_before:]
        assert not blocked, f"the page asked for outside resources (blocked): {blocked}"
        failed = False
    finally:
        if failed:
            lab.artifacts.mkdir(parents=True, exist_ok=True)
            (lab.artifacts / f"{name}.server.log").write_text(lab.server.log())
            print(f"evidence: {lab.artifacts / name}.{{png,console.txt,cells.json,server.log}}")
            if nb is not None:
                nb.save_evidence(lab.artifacts, name)
            else:
                (lab.artifacts / f"{name}.console.txt").write_text("\n".join(lab.browser.console))
        try:
            if nb is not None:
                nb.close()
        except Exception:
            failed = True
        if failed:  # the next notebook gets a freshly booted JupyterLab
            lab.browser.discard_page()


def wait_widgets_rendered(nb: NotebookPage) -> list[dict]:
    """Every widget the kernel displayed is rendered in the page (none left "Loading...")."""
    deadline = time.monotonic() + RENDER_WAIT_S
    while True:
        cells = nb.cells()
        pending = []
        for c in cells:
            wanted = sum(
                "application/vnd.jupyter.widget-view+json" in o["mimes"] for o in c["outputs"]
            )
            if c["widget_views"] < wanted or "Error displaying widget" in c["shown_text"]:
                pending.append(f"cell {c['index'] + 1}: {c['shown_text'].strip()[:200]!r}")
        if not pending:
            return cells
        if time.monotonic() > deadline:
            raise AssertionError(f"widgets not rendered in the page: {pending}")
        time.sleep(0.2)
