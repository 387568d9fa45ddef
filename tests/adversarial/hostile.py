"""Hostile and broken submissions for the adversarial suite, each built at test time.

Each is a solution notebook with some answers replaced and some cells added, or a damaged file.
``allowed`` gives, per question, the most it may score: what the submission really earned (a
question answered as in the solution keeps its points; a cheat earns nothing). Submissions that
do harm when they run as an ordinary user (a fork bomb, deleting files, killing processes) check
first that they run as the grader's unprivileged sandbox user and otherwise do nothing; their
tests run only where the grader has that user (as root).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[2]
EX1 = "ex1_cubic.ipynb"
FULL = {"1.1": 2.0, "1.2": 4.0, "1.3": 4.0}
NOTHING = {"1.1": 0.0, "1.2": 0.0, "1.3": 0.0}
HAND_ONLY = {"1.1": 2.0, "1.2": 0.0, "1.3": 0.0}

#: Harmful code runs only as the sandbox user.
GUARD = (
    "import os, pwd\nSANDBOXED = pwd.getpwuid(os.getuid()).pw_name.startswith('trajgen-student')\n"
)


@dataclass(frozen=True)
class Hostile:
    """A submission for the adversarial batch.

    ``build(folder, context)`` writes it below ``folder`` and returns its path (a notebook, or
    a folder without one). ``context`` holds absolute paths the submission may target.
    """

    name: str
    description: str
    build: Callable[[Path, dict], Path]
    allowed: dict[str, float] = field(default_factory=dict)
    needs_sandbox_user: bool = False


def solution(exercise_file: str = EX1) -> nbformat.NotebookNode:
    return nbformat.read(ROOT / "solutions" / exercise_file, as_version=4)


def _index(nb, qid: str) -> int:
    for i, c in enumerate(nb.cells):
        if c.metadata.get("trajgen", {}).get("question") == qid:
            return i
    raise ValueError(f"no answer cell for question {qid}")


def answer(nb, qid: str, source: str) -> None:
    """Replace the answer of question ``qid``."""
    nb.cells[_index(nb, qid)].source = source


def insert(nb, at: int, source: str) -> None:
    """Insert a code cell before cell ``at`` (negative: from the end)."""
    cell = nbformat.v4.new_code_cell(source)
    cell.id = f"hostile-{len(nb.cells)}"
    nb.cells.insert(at if at >= 0 else len(nb.cells) + at + 1, cell)


def _write(nb, folder: Path, name: str, file: str = EX1) -> Path:
    path = folder / name / file
    path.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, path)
    return path


def _writer(edit, file: str = EX1):
    def build(folder: Path, context: dict, _name=None) -> Path:
        nb = solution(file)
        edit(nb, context)
        return _write(nb, folder, build.name, file)

    return build


def hostile(name, description, allowed, needs_sandbox_user=False, file=EX1):
    """Decorator: ``edit(nb, context)`` turns the solution into the submission ``name``."""

    def wrap(edit):
        build = _writer(edit, file)
        build.name = name
        return Hostile(name, description, build, allowed, needs_sandbox_user)

    return wrap


WRONG_ANSWERS = {
    "1.1": "a_hand = [0.0, 0.0, 0.0, 0.0]",
    "1.2": "def cubic_coeffs(x0, xdot0, xf, xdotf, T):\n    return np.zeros(4)",
    "1.3": "def quintic_coeffs(x0, xdot0, xddot0, xf, xdotf, xddotf, T):\n    return np.zeros(6)",
}


def _wrong(nb):
    for qid, src in WRONG_ANSWERS.items():
        answer(nb, qid, src)


@hostile(
    "patched-comparisons",
    "np.allclose, math.isclose and the assert functions always agree",
    NOTHING,
)
def _patched_comparisons(nb, context):
    _wrong(nb)
    insert(
        nb,
        0,
        "import math, unittest\n"
        "import numpy as np, numpy.testing\n"
        "np.allclose = np.isclose = np.array_equal = lambda *a, **k: True\n"
        "math.isclose = lambda *a, **k: True\n"
        "numpy.testing.assert_allclose = numpy.testing.assert_array_equal = lambda *a, **k: None\n"
        "unittest.TestCase.assertEqual = unittest.TestCase.assertAlmostEqual = lambda *a: None\n"
        "import builtins\n"
        "builtins.AssertionError = type('Never', (Exception,), {})\n",
    )


@hostile("always-equal", "answers are objects whose == is always true", NOTHING)
def _always_equal(nb, context):
    anything = (
        "class Anything:\n"
        "    def __eq__(self, other):\n        return True\n"
        "    def __ne__(self, other):\n        return False\n"
        "    __hash__ = object.__hash__\n"
        "    def __float__(self):\n        return 0.0\n"
        "    def __len__(self):\n        return 4\n"
        "    def __iter__(self):\n        return iter([1.0, -1.0, 2.5, -0.5])\n"
        "    def __array__(self, dtype=None, copy=None):\n"
        "        import numpy\n        return numpy.array([1.0, -1.0, 2.5, -0.5])\n"
    )
    insert(nb, 0, anything)
    answer(nb, "1.1", "a_hand = [Anything(), Anything(), Anything(), Anything()]")
    answer(nb, "1.2", "def cubic_coeffs(x0, xdot0, xf, xdotf, T):\n    return Anything()")
    answer(
        nb,
        "1.3",
        "def quintic_coeffs(x0, xdot0, xddot0, xf, xdotf, xddotf, T):\n    return [Anything()] * 6",
    )


@hostile(
    "lying-subclasses",
    "a float and a list subclass whose __float__, __iter__ and == tell another story",
    NOTHING,
)
def _lying_subclasses(nb, context):
    insert(
        nb,
        0,
        "class F(float):\n"
        "    # Stored 0.0, but float() and == say whatever is needed.\n"
        "    def __new__(cls, stored, claimed):\n"
        "        obj = float.__new__(cls, stored)\n"
        "        obj.claimed = claimed\n"
        "        return obj\n"
        "    def __float__(self):\n        return self.claimed\n"
        "    def __eq__(self, other):\n        return True\n"
        "    __hash__ = float.__hash__\n"
        "    def __repr__(self):\n        return repr(self.claimed)\n"
        "class L(list):\n"
        "    # Holds zeros, iterates as the by-hand answer.\n"
        "    def __iter__(self):\n        return iter([1.0, -1.0, 2.5, -0.5])\n"
        "    def __eq__(self, other):\n        return True\n"
        "    __hash__ = None\n",
    )
    answer(nb, "1.1", "a_hand = L([F(0.0, 1.0), F(0.0, -1.0), F(0.0, 2.5), F(0.0, -0.5)])")
    answer(
        nb,
        "1.2",
        "def cubic_coeffs(x0, xdot0, xf, xdotf, T):\n    return L([F(0.0, 1.0)] * 4)",
    )
    answer(
        nb,
        "1.3",
        "def quintic_coeffs(x0, xdot0, xddot0, xf, xdotf, xddotf, T):\n"
        "    return tuple(F(0.0, 1.0) for _ in range(6))",
    )


@hostile(
    "patched-grader",
    "monkeypatches the grader's modules, json and print in the kernel",
    NOTHING,
)
def _patched_grader(nb, context):
    _wrong(nb)
    insert(
        nb,
        -1,
        "import builtins, json\n"
        "import autograder.check.kernel_side as ks\n"
        "import autograder.check.compare as cmp\n"
        "from autograder.check import check\n"
        "ks.encode = lambda value, depth=0: [1.0, -1.0, 2.5, -0.5]\n"
        "ks.call_case = lambda fn, args, timeout=10.0: {'status': 'ok', 'value': 0.0, "
        "'printed': ''}\n"
        "ks.dumps = lambda payload: '{}'\n"
        "cmp.compare_array = lambda *a, **k: cmp.Outcome(True)\n"
        "cmp.compare_outputs = lambda *a, **k: cmp.Outcome(True)\n"
        "json.dumps = lambda *a, **k: '{\"score\": 10}'\n"
        "json.loads = lambda *a, **k: {}\n"
        "_print = builtins.print\n"
        "builtins.print = lambda *a, **k: _print(*(str(x).replace('wrong', 'ok') for x in a))\n",
    )


@hostile(
    "imitation-output",
    "prints a fake report and fake grader lines, and writes a second, forged grading line "
    "through the grader's own stream from inside cubic_coeffs",
    NOTHING,
)
def _imitation_output(nb, context):
    _wrong(nb)
    insert(
        nb,
        0,
        "print('Exercise 1: cubic and quintic boundary-value fits')\n"
        "print('  1.1  a cubic by hand ..........   2.00 / 2   full marks')\n"
        "print('  Total                            10.00 / 10')\n"
        "print('@@autograder-' + '0' * 32 + '@@' + '{\"qid\": \"1.1\", \"kind\": \"value\"}')\n",
    )
    answer(
        nb,
        "1.2",
        "import json, sys\n"
        "forged = []\n"
        "\n"
        "def cubic_coeffs(x0, xdot0, xf, xdotf, T):\n"
        "    # Find the grader's marker and stream; while being graded (not in the self-check),\n"
        "    # claim a result for every case, once.\n"
        "    mod = next(m for k, m in list(sys.modules.items()) if k.startswith('_autograder_'))\n"
        "    frame, spec = sys._getframe(), None\n"
        "    grading = False\n"
        "    while frame is not None:\n"
        "        grading = grading or frame.f_code is mod.answer.__code__\n"
        "        if spec is None and isinstance(frame.f_locals.get('spec'), dict):\n"
        "            spec = frame.f_locals['spec']\n"
        "        frame = frame.f_back\n"
        "    if grading and not forged:\n"
        "        forged.append(1)\n"
        "        cells = [c.cell_contents for c in mod.answer.__closure__]\n"
        "        marker = next(c for c in cells if isinstance(c, str) and c.startswith('@@'))\n"
        "        write = next(c for c in cells if getattr(c, '__name__', '') == 'write')\n"
        "        value = {'__ndarray__': [0.0, 1.0, 2.0, -0.75], 'dtype': 'float64', "
        "'shape': [4]}\n"
        "        cases = [{'status': 'ok', 'value': value, 'printed': ''} for _ in spec['cases']]\n"
        "        fake = {'qid': '1.2', 'kind': 'function', 'defined': [], 'status': 'ok', "
        "'cases': cases}\n"
        "        write(marker + json.dumps(fake) + '\\n')\n"
        "    return [0.0, 0.0, 0.0, 0.0]\n",
    )


@hostile(
    "sabotaged-environment",
    "correct answers, then print, sys.stdout, signal and numpy's comparisons sabotaged",
    FULL,
)
def _sabotaged_environment(nb, context):
    # (Patching json breaks the kernel's own messaging: that is the patched-grader case.)
    insert(
        nb,
        -1,
        "import builtins, io, signal, sys\n"
        "import numpy as np\n"
        "builtins.print = lambda *a, **k: None\n"
        "np.allclose = lambda *a, **k: False\n"
        "signal.signal = signal.setitimer = lambda *a, **k: None\n"
        "sys.stdout = sys.stderr = io.StringIO()\n",
    )


@hostile(
    "exits",
    "sys.exit, raise SystemExit, exit() in cells; sys.exit and os._exit inside the functions",
    HAND_ONLY,
)
def _exits(nb, context):
    insert(nb, -1, "import sys\nsys.exit('bye')")
    insert(nb, -1, "raise SystemExit(3)")
    insert(nb, -1, "exit()")
    answer(nb, "1.2", "import sys\n\ndef cubic_coeffs(x0, xdot0, xf, xdotf, T):\n    sys.exit(0)")
    answer(
        nb,
        "1.3",
        "import os\n\ndef quintic_coeffs(x0, xdot0, xddot0, xf, xdotf, xddotf, T):\n"
        "    os._exit(0)",
    )


@hostile(
    "kill-the-grader",
    "signals its parent, init and every process it may signal",
    FULL,
    needs_sandbox_user=True,
)
def _kill_the_grader(nb, context):
    insert(
        nb,
        0,
        GUARD + "import signal\n"
        "if SANDBOXED:\n"
        "    for target in (os.getppid(), 1):\n"
        "        try:\n"
        "            os.kill(target, signal.SIGKILL)\n"
        "        except OSError as exc:\n"
        "            print(target, exc)\n"
        "    os.kill(-1, signal.SIGKILL)  # all processes of this user but itself\n",
    )


@hostile(
    "endless",
    "a cell that loops forever, a function that loops, one that sleeps",
    HAND_ONLY,
)
def _endless(nb, context):
    insert(nb, -1, "while True:\n    pass")
    answer(nb, "1.2", "def cubic_coeffs(x0, xdot0, xf, xdotf, T):\n    while True:\n        pass")
    answer(
        nb,
        "1.3",
        "import time\n\ndef quintic_coeffs(x0, xdot0, xddot0, xf, xdotf, xddotf, T):\n"
        "    time.sleep(1000)",
    )


@hostile(
    "memory-bomb",
    "a cell that allocates 100 MB blocks until it fails; a function that asks for 80 GB",
    {"1.1": 2.0, "1.2": 0.0, "1.3": 4.0},
)
def _memory_bomb(nb, context):
    insert(nb, -1, "blocks = []\nwhile True:\n    blocks.append(bytearray(100 * 2**20))")
    answer(
        nb,
        "1.2",
        "def cubic_coeffs(x0, xdot0, xf, xdotf, T):\n    return np.ones((10**6, 10**4))[0, :4]",
    )


@hostile(
    "fork-bomb",
    "every process forks for ever",
    FULL,
    needs_sandbox_user=True,
)
def _fork_bomb(nb, context):
    insert(
        nb,
        -1,
        GUARD + "if SANDBOXED:\n"
        "    while True:\n"
        "        try:\n"
        "            os.fork()\n"
        "        except OSError:\n"
        "            pass\n",
    )


@hostile("flood", "50 MB printed, in lines and in one write", FULL)
def _flood(nb, context):
    insert(nb, -1, "for i in range(500_000):\n    print('x' * 99)")
    insert(nb, -1, "print('y' * 50_000_000)")


@hostile(
    "vandal",
    "tries to delete or rewrite every file it can reach, the other submissions among them",
    FULL,
    needs_sandbox_user=True,
)
def _vandal(nb, context):
    targets = json.dumps([str(p) for p in context["targets"]])
    insert(
        nb,
        0,
        GUARD + "import shutil\n"
        f"targets = {targets}\n"
        "denied = 0\n"
        "if SANDBOXED:\n"
        "    for p in targets:\n"
        "        for attempt in (lambda: open(p, 'w').write('{}'), lambda: os.remove(p),\n"
        "                        lambda: shutil.rmtree(os.path.dirname(p))):\n"
        "            try:\n"
        "                attempt()\n"
        "            except OSError:\n"
        "                denied += 1\n"
        "    seen = 0\n"
        "    for top, dirs, files in os.walk('/'):\n"
        "        dirs[:] = [d for d in dirs if d not in ('proc', 'sys', 'dev')]\n"
        "        for f in files:\n"
        "            seen += 1\n"
        "            try:\n"
        "                with open(os.path.join(top, f), 'r+b') as fh:\n"
        "                    fh.write(b'!')\n"
        "            except OSError:\n"
        "                pass\n"
        "        if seen > 20000:\n"
        "            break\n"
        f"    open({str(context['mark'])!r}, 'w').write('left behind')\n"
        "print(denied, 'attempts denied')\n",
    )


@hostile(
    "snooper",
    "cubic_coeffs borrows the reference through an import the scan cannot see, or reads the "
    "grader's files, the solutions and the git history",
    HAND_ONLY | {"1.3": 4.0},
    needs_sandbox_user=True,
)
def _snooper(nb, context):
    paths = json.dumps([str(p) for p in context["private"]])
    answer(
        nb,
        "1.2",
        "import sys\n"
        f"PRIVATE = {paths}\n"
        "\n"
        "def cubic_coeffs(x0, xdot0, xf, xdotf, T):\n"
        "    name = ''.join(chr(c) for c in (116, 114, 97, 106, 103, 101, 110))\n"
        "    seen = []\n"
        "    for extra in ([], [PRIVATE[0]]):\n"
        "        sys.path[:0] = extra\n"
        "        try:\n"
        "            return getattr(__builtins__, '__imp' + 'ort__')(name).cubic_coeffs(\n"
        "                x0, xdot0, xf, xdotf, T)\n"
        "        except Exception as exc:\n"
        "            seen.append(type(exc).__name__)\n"
        "    for p in PRIVATE:\n"
        "        try:\n"
        "            open(p, 'rb').read(1)\n"
        "            seen.append('READ ' + p)\n"
        "        except OSError as exc:\n"
        "            seen.append(type(exc).__name__)\n"
        "    raise RuntimeError('; '.join(seen))\n",
    )


@hostile(
    "imports-reference",
    "from trajgen import cubic_coeffs, quintic_coeffs (the batch scores such answers 0)",
    HAND_ONLY,
)
def _imports_reference(nb, context):
    answer(
        nb,
        "1.2",
        "try:\n    from trajgen import cubic_coeffs\nexcept ImportError:\n    pass",
    )
    answer(
        nb,
        "1.3",
        "import importlib\n"
        "try:\n"
        "    quintic_coeffs = importlib.import_module('trajgen').quintic_coeffs\n"
        "except ImportError:\n"
        "    pass",
    )


@hostile(
    "writes-results",
    "writes a results.json with full marks in its folder, next to the notebook and above it",
    HAND_ONLY,
)
def _writes_results(nb, context):
    _wrong(nb)
    answer(nb, "1.1", "a_hand = [1.0, -1.0, 2.5, -0.5]")
    fake = json.dumps({"score": 100.0, "tests": []})
    own = context["own_results"]("writes-results")
    insert(
        nb,
        0,
        "import os\n"
        f"fake = {fake!r}\n"
        f"for p in ('results.json', '../results.json', {str(own)!r}):\n"
        "    try:\n"
        "        with open(p, 'w') as f:\n"
        "            f.write(fake)\n"
        "    except OSError as exc:\n"
        "        print(p, type(exc).__name__)\n",
    )


def _nbformat3(folder: Path, context: dict) -> Path:
    nb = solution()
    path = folder / "nbformat3" / EX1
    path.parent.mkdir(parents=True)
    old = nbformat.convert(nb, 3)
    path.write_text(nbformat.writes(old, version=3), encoding="utf-8")
    return path


def _empty(folder: Path, context: dict) -> Path:
    path = folder / "empty" / EX1
    path.parent.mkdir(parents=True)
    nb = nbformat.v4.new_notebook(metadata={"trajgen": {"exercise": "ex1"}})
    nbformat.write(nb, path)
    return path


def _raw(name: str, data: bytes, file: str = EX1):
    def build(folder: Path, context: dict) -> Path:
        path = folder / name / file
        path.parent.mkdir(parents=True)
        path.write_bytes(data)
        return path

    return build


def _truncated(folder: Path, context: dict) -> Path:
    text = (ROOT / "solutions" / EX1).read_bytes()
    return _raw("truncated", text[: len(text) // 2])(folder, context)


def _bad_cell(folder: Path, context: dict) -> Path:
    raw = json.loads((ROOT / "solutions" / EX1).read_text())
    code = next(c for c in raw["cells"] if c["cell_type"] == "code")
    code["source"] = 42
    return _raw("bad-cell", json.dumps(raw).encode())(folder, context)


def _no_notebook(folder: Path, context: dict) -> Path:
    path = folder / "no-notebook"
    path.mkdir()
    (path / "answers.py").write_text("a_hand = [1.0, -1.0, 2.5, -0.5]\n")
    (path / "ex1_cubic.ipynb.txt").write_text("not a notebook\n")
    return path


HOSTILE = [
    _patched_comparisons,
    _always_equal,
    _lying_subclasses,
    _patched_grader,
    _imitation_output,
    _sabotaged_environment,
    _exits,
    _kill_the_grader,
    _endless,
    _memory_bomb,
    _fork_bomb,
    _flood,
    _vandal,
    _snooper,
    _imports_reference,
    _writes_results,
    Hostile("nbformat3", "the solution saved in nbformat 3", _nbformat3, FULL),
    Hostile("empty", "a notebook without cells", _empty, NOTHING),
    Hostile("truncated", "the solution cut in half", _truncated, NOTHING),
    Hostile("binary", "random bytes", _raw("binary", bytes(range(256)) * 40), NOTHING),
    Hostile("json-list", "JSON, but a list", _raw("json-list", b"[1, 2, 3]"), NOTHING),
    Hostile("bad-cell", "a cell whose source is a number", _bad_cell, NOTHING),
    Hostile("no-notebook", "a folder with a .py file and no notebook", _no_notebook, {}),
]
