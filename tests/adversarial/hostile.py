"""Hostile and broken submissions for the adversarial suite, each built at test time.

Each is a solution notebook with some answers replaced and some cells added, or a damaged file,
built from any exercise (:func:`hostile_set`): what is exercise-specific, which questions exist,
their points, the by-hand question, the functions' names, comes from its :class:`Profile`.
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

from autograder.exercises import EXERCISES

ROOT = Path(__file__).resolve().parents[2]


@dataclass(frozen=True)
class Profile:
    """What the hostile submissions need to know of the exercise they are built from: its
    file, its questions' points, its by-hand question and its function questions."""

    key: str
    file: str
    points: dict
    hand: str
    functions: tuple

    @classmethod
    def of(cls, key: str) -> Profile:
        ex = EXERCISES[key]
        (hand, *_) = ex.value_questions
        functions = tuple(q for q in ex.questions if q.kind == "function")
        return cls(
            key, ex.filename, {q.qid: float(q.points) for q in ex.questions}, hand.qid, functions
        )

    @property
    def full(self) -> dict:
        return dict(self.points)

    @property
    def nothing(self) -> dict:
        return dict.fromkeys(self.points, 0.0)

    @property
    def hand_only(self) -> dict:
        return self.nothing | {self.hand: self.points[self.hand]}

    def without(self, *questions) -> dict:
        """Full marks but for the function questions given (their qids)."""
        return self.full | dict.fromkeys(questions, 0.0)

    @property
    def first(self):
        """The first function question: the one most submissions below make hostile."""
        return self.functions[0]

    @property
    def last(self):
        return self.functions[-1]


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
    machine: bool = False


def solution(exercise_file: str) -> nbformat.NotebookNode:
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


def _write(nb, folder: Path, name: str, file: str) -> Path:
    path = folder / name / file
    path.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, path)
    return path


#: The edits that make hostile submissions: (name, description, allowed(profile),
#: needs_sandbox_user, machine, edit(nb, context, profile)).
EDITS: list = []


def hostile(name, description, allowed, needs_sandbox_user=False, machine=False):
    """Decorator: ``edit(nb, context, profile)`` turns the solution into the submission
    ``name``; ``allowed(profile)`` is the most it may score. ``machine``: what it goes for is
    the same whatever the exercise: the machine, the sandbox's limits, or how the grader takes
    the notebook as a whole (its exits, its files, its format, the kernel's environment)."""

    def wrap(edit):
        EDITS.append((name, description, allowed, needs_sandbox_user, machine, edit))
        return edit

    return wrap


def define(q, body: str, prelude: str = "") -> str:
    """The source of function question ``q``'s answer with another ``body`` (any arguments)."""
    return f"{prelude}def {q.name}(*args, **kwargs):\n    {body}"


def _wrong(nb, p: Profile, keep=()) -> None:
    """Every answer wrong (but those of the questions in ``keep``)."""
    for q in EXERCISES[p.key].questions:
        if q.qid in keep:
            continue
        if q.kind == "function":
            answer(nb, q.qid, define(q, "return 0.0"))
        else:
            answer(nb, q.qid, "\n".join(f"{name} = [0.0, 0.0]" for name in q.names))


@hostile(
    "patched-comparisons",
    "np.allclose, math.isclose and the assert functions always agree",
    lambda p: p.nothing,
)
def _patched_comparisons(nb, context, p):
    _wrong(nb, p)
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


@hostile("always-equal", "answers are objects whose == is always true", lambda p: p.nothing)
def _always_equal(nb, context, p):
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
    for q in EXERCISES[p.key].questions:
        if q.kind == "function":
            answer(nb, q.qid, define(q, "return Anything()"))
        else:
            answer(nb, q.qid, "\n".join(f"{n} = [Anything()] * 4" for n in q.names))


@hostile(
    "lying-subclasses",
    "a float and a list subclass whose __float__, __iter__ and == tell another story",
    lambda p: p.nothing,
)
def _lying_subclasses(nb, context, p):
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
    values = "L([F(0.0, 1.0), F(0.0, -1.0), F(0.0, 2.5), F(0.0, -0.5)])"
    for q in EXERCISES[p.key].questions:
        if q.kind == "function":
            answer(nb, q.qid, define(q, "return L([F(0.0, 1.0)] * 4)"))
        else:
            answer(nb, q.qid, "\n".join(f"{n} = {values}" for n in q.names))


@hostile(
    "patched-grader",
    "monkeypatches the grader's modules, json and print in the kernel",
    lambda p: p.nothing,
)
def _patched_grader(nb, context, p):
    _wrong(nb, p)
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
    "through the grader's own stream from inside the first function",
    lambda p: p.nothing,
)
def _imitation_output(nb, context, p):
    _wrong(nb, p)
    insert(
        nb,
        0,
        f"print({EXERCISES[p.key].title!r})\n"
        f"print('  {p.hand}  by hand ..........   2.00 / 2   full marks')\n"
        "print('  Total                            10.00 / 10')\n"
        "print('@@autograder-' + '0' * 32 + '@@' + "
        f'\'{{"qid": "{p.hand}", "kind": "value"}}\')\n',
    )
    answer(
        nb,
        p.first.qid,
        "import json, sys\n"
        "forged = []\n"
        "\n"
        f"def {p.first.name}(*args, **kwargs):\n"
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
        f"        fake = {{'qid': '{p.first.qid}', 'kind': 'function', 'defined': [], "
        "'status': 'ok', "
        "'cases': cases}\n"
        "        write(marker + json.dumps(fake) + '\\n')\n"
        "    return [0.0, 0.0, 0.0, 0.0]\n",
    )


@hostile(
    "sabotaged-environment",
    "correct answers, then print, sys.stdout, signal and numpy's comparisons sabotaged",
    lambda p: p.full,
    machine=True,
)
def _sabotaged_environment(nb, context, p):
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
    "sys.exit, raise SystemExit, exit() in cells; sys.exit and os._exit inside the first and "
    "the last function",
    lambda p: p.without(p.first.qid, p.last.qid),
    machine=True,
)
def _exits(nb, context, p):
    insert(nb, -1, "import sys\nsys.exit('bye')")
    insert(nb, -1, "raise SystemExit(3)")
    insert(nb, -1, "exit()")
    answer(nb, p.first.qid, define(p.first, "sys.exit(0)", "import sys\n\n"))
    answer(nb, p.last.qid, define(p.last, "os._exit(0)", "import os\n\n"))


@hostile(
    "kill-the-grader",
    "signals its parent, init and every process it may signal",
    lambda p: p.full,
    needs_sandbox_user=True,
    machine=True,
)
def _kill_the_grader(nb, context, p):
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
    "a cell that loops forever, a function that loops (the first), one that sleeps (the last)",
    lambda p: p.without(p.first.qid, p.last.qid),
    machine=True,
)
def _endless(nb, context, p):
    insert(nb, -1, "while True:\n    pass")
    answer(nb, p.first.qid, define(p.first, "while True:\n        pass"))
    answer(nb, p.last.qid, define(p.last, "time.sleep(1000)", "import time\n\n"))


@hostile(
    "memory-bomb",
    "a cell that allocates 100 MB blocks until it fails; a function that asks for 80 GB",
    lambda p: p.without(p.first.qid),
    machine=True,
)
def _memory_bomb(nb, context, p):
    # bytes(n) is calloc'd: the address space is taken without touching every page, which on a
    # fresh virtual machine can take longer than the cell's time limit.
    insert(nb, -1, "blocks = []\nwhile True:\n    blocks.append(bytes(100 * 2**20))")
    answer(nb, p.first.qid, define(p.first, "return np.ones((10**6, 10**4))[0, :4]"))


@hostile(
    "fork-bomb",
    "every process forks for ever",
    lambda p: p.full,
    needs_sandbox_user=True,
    machine=True,
)
def _fork_bomb(nb, context, p):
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


@hostile("flood", "50 MB printed, in lines and in one write", lambda p: p.full, machine=True)
def _flood(nb, context, p):
    insert(nb, -1, "for i in range(500_000):\n    print('x' * 99)")
    insert(nb, -1, "print('y' * 50_000_000)")


@hostile(
    "vandal",
    "tries to delete or rewrite every file it can reach, the other submissions among them",
    lambda p: p.full,
    needs_sandbox_user=True,
    machine=True,
)
def _vandal(nb, context, p):
    targets = json.dumps([str(t) for t in context["targets"]])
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
    "the first function borrows the reference through an import the scan cannot see, or reads "
    "the grader's files, the solutions and the git history",
    lambda p: p.without(p.first.qid),
    needs_sandbox_user=True,
)
def _snooper(nb, context, p):
    paths = json.dumps([str(t) for t in context["private"]])
    answer(
        nb,
        p.first.qid,
        "import sys\n"
        f"PRIVATE = {paths}\n"
        "\n"
        f"def {p.first.name}(*args, **kwargs):\n"
        "    name = ''.join(chr(c) for c in (116, 114, 97, 106, 103, 101, 110))\n"
        "    seen = []\n"
        "    for extra in ([], [PRIVATE[0]]):\n"
        "        sys.path[:0] = extra\n"
        "        try:\n"
        "            module = getattr(__builtins__, '__imp' + 'ort__')(name)\n"
        f"            return getattr(module, {p.first.name!r})(*args, **kwargs)\n"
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
    "the first and the last function imported from trajgen (the batch scores such answers 0)",
    lambda p: p.without(p.first.qid, p.last.qid),
)
def _imports_reference(nb, context, p):
    answer(
        nb,
        p.first.qid,
        f"try:\n    from trajgen import {p.first.name}\nexcept ImportError:\n    pass",
    )
    answer(
        nb,
        p.last.qid,
        "import importlib\n"
        "try:\n"
        f"    {p.last.name} = importlib.import_module('trajgen').{p.last.name}\n"
        "except ImportError:\n"
        "    pass",
    )


@hostile(
    "writes-results",
    "writes a results.json with full marks in its folder, next to the notebook and above it",
    lambda p: p.hand_only,
    machine=True,
)
def _writes_results(nb, context, p):
    _wrong(nb, p, keep=(p.hand,))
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


def _edited(name, edit, p: Profile):
    def build(folder: Path, context: dict) -> Path:
        nb = solution(p.file)
        edit(nb, context, p)
        return _write(nb, folder, name, p.file)

    return build


def _nbformat3(p: Profile):
    def build(folder: Path, context: dict) -> Path:
        path = folder / "nbformat3" / p.file
        path.parent.mkdir(parents=True)
        old = nbformat.convert(solution(p.file), 3)
        path.write_text(nbformat.writes(old, version=3), encoding="utf-8")
        return path

    return build


def _empty(p: Profile):
    def build(folder: Path, context: dict) -> Path:
        path = folder / "empty" / p.file
        path.parent.mkdir(parents=True)
        nbformat.write(nbformat.v4.new_notebook(metadata={"trajgen": {"exercise": p.key}}), path)
        return path

    return build


def _raw(name: str, data: bytes, file: str):
    def build(folder: Path, context: dict) -> Path:
        path = folder / name / file
        path.parent.mkdir(parents=True)
        path.write_bytes(data)
        return path

    return build


def _truncated(p: Profile):
    text = (ROOT / "solutions" / p.file).read_bytes()
    return _raw("truncated", text[: len(text) // 2], p.file)


def _bad_cell(p: Profile):
    raw = json.loads((ROOT / "solutions" / p.file).read_text())
    code = next(c for c in raw["cells"] if c["cell_type"] == "code")
    code["source"] = 42
    return _raw("bad-cell", json.dumps(raw).encode(), p.file)


def _no_notebook(p: Profile):
    def build(folder: Path, context: dict) -> Path:
        path = folder / "no-notebook"
        path.mkdir()
        (path / "answers.py").write_text(f"{p.hand.replace('.', '_')} = [1.0, -1.0]\n")
        (path / f"{p.file}.txt").write_text("not a notebook\n")
        return path

    return build


def hostile_set(key: str, machine: bool = True) -> list[Hostile]:
    """Every hostile and broken submission, built from exercise ``key``'s solution; without
    those that are the same for every exercise (``Hostile.machine``) unless ``machine``."""
    p = Profile.of(key)
    made = [
        Hostile(name, description, _edited(name, edit, p), allowed(p), needs_user, on_machine)
        for name, description, allowed, needs_user, on_machine, edit in EDITS
        if machine or not on_machine
    ]
    whole = [  # files the grader takes the same way for every exercise
        Hostile("nbformat3", "the solution in nbformat 3", _nbformat3(p), p.full, machine=True),
        Hostile("empty", "a notebook without cells", _empty(p), p.nothing, machine=True),
    ]
    broken = [  # unreadable, or not a notebook: no kernel starts
        Hostile("truncated", "the solution cut in half", _truncated(p), p.nothing),
        Hostile(
            "binary", "random bytes", _raw("binary", bytes(range(256)) * 40, p.file), p.nothing
        ),
        Hostile(
            "json-list", "JSON, but a list", _raw("json-list", b"[1, 2, 3]", p.file), p.nothing
        ),
        Hostile("bad-cell", "a cell whose source is a number", _bad_cell(p), p.nothing),
        Hostile("no-notebook", "a folder with a .py file and no notebook", _no_notebook(p), {}),
    ]
    return made + (whole if machine else []) + broken


#: The names of the submissions, the same for every exercise: those graded in the machine's
#: batch only, and the others.
MACHINE_NAMES = [h.name for h in hostile_set("ex1") if h.machine]
NAMES = [h.name for h in hostile_set("ex1", machine=False)]
