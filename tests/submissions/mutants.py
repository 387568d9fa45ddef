"""Wrong and broken submissions, each built from a solution notebook by named edits.

Building them from ``solutions/`` keeps them in step with the exercises: an edit whose text no
longer occurs exactly once raises, so a changed solution cannot silently turn a mutant into a
correct notebook.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[2]
FILES = {"ex1": "ex1_cubic.ipynb", "ex2": "ex2_flatness.ipynb", "ex3": "ex3_timescaling.ipynb"}


@dataclass(frozen=True)
class Mutant:
    """A submission that differs from the solution of ``exercise`` by ``edits``.

    ``edits`` are ``(old, new)`` replacements, each of text occurring exactly once in the
    notebook's code cells; ``reshape`` may then rearrange cells. ``wrong`` lists the questions
    that must lose points (all others keep full marks).
    """

    name: str
    exercise: str
    description: str
    edits: tuple[tuple[str, str], ...] = ()
    wrong: tuple[str, ...] = ()
    reshape: Callable[[nbformat.NotebookNode], None] | None = field(default=None, compare=False)


def _replace_once(nb, old: str, new: str) -> None:
    hits = [c for c in nb.cells if c.cell_type == "code" and old in c.source]
    count = sum(c.source.count(old) for c in hits)
    if count != 1:
        raise ValueError(f"edit target must occur exactly once; {old!r} occurs {count} times")
    hits[0].source = hits[0].source.replace(old, new)


def _answer_cell(nb, qid: str) -> int:
    for i, c in enumerate(nb.cells):
        if c.metadata.get("trajgen", {}).get("question") == qid:
            return i
    raise ValueError(f"no answer cell for question {qid}")


def _check_cell(nb, qid: str) -> int:
    for i, c in enumerate(nb.cells):
        if c.metadata.get("trajgen", {}).get("self_check") == qid:
            return i
    raise ValueError(f"no self-check cell for question {qid}")


def _new_cell(source: str, cell_id: str):
    cell = nbformat.v4.new_code_cell(source)
    cell.id = cell_id
    return cell


def build(m: Mutant) -> nbformat.NotebookNode:
    nb = nbformat.read(ROOT / "solutions" / FILES[m.exercise], as_version=4)
    for old, new in m.edits:
        _replace_once(nb, old, new)
    if m.reshape:
        m.reshape(nb)
    return nb


def write(m: Mutant, folder: Path) -> Path:
    """Write the mutant as ``folder/<exercise file name>`` inside a folder named after it."""
    path = Path(folder) / m.name / FILES[m.exercise]
    path.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(build(m), path)
    return path


# --- Wrong in one named way: each loses points in exactly the questions listed. -------------

WRONG = [
    Mutant(
        "hand-a2-a3-swapped",
        "ex1",
        "by-hand coefficients a2 and a3 swapped",
        (("a_hand = [1.0, -1.0, 2.5, -0.5]", "a_hand = [1.0, -1.0, -0.5, 2.5]"),),
        ("1.1",),
    ),
    Mutant(
        "cubic-a2-a3-swapped",
        "ex1",
        "cubic_coeffs returns a2 and a3 in swapped places",
        (("return np.linalg.solve(M, b)\n", "return np.linalg.solve(M, b)[[0, 1, 3, 2]]\n"),),
        ("1.2",),
    ),
    Mutant(
        "quintic-velocity-row-without-factors",
        "ex1",
        "quintic velocity rows built without the factors 2, 3, 4, 5",
        (("[0.0, 1.0, 2 * t, 3 * t**2, 4 * t**3, 5 * t**4]", "[0.0, 1.0, t, t**2, t**3, t**4]"),),
        ("1.3",),
    ),
    Mutant(
        "atan-instead-of-atan2",
        "ex2",
        "heading from arctan(yd / xd): the quadrant is lost",
        (("theta = np.arctan2(yd, xd)", "theta = np.arctan(yd / xd)"),),
        ("2.1",),
    ),
    Mutant(
        "theta-mid-in-degrees",
        "ex2",
        "heading at t = 7.5 given in degrees",
        (
            (
                "    poly_eval(ay_hw, t_mid, 2),\n)",
                "    poly_eval(ay_hw, t_mid, 2),\n)\ntheta_mid = np.degrees(theta_mid)",
            ),
        ),
        ("2.2",),
    ),
    Mutant(
        "pipeline-cos-sin-swapped",
        "ex2",
        "pipeline converts the pose with sin and cos swapped",
        (
            (
                "ax = cubic_coeffs(x0, V0 * np.cos(th0), xf, Vf * np.cos(thf), T)",
                "ax = cubic_coeffs(x0, V0 * np.sin(th0), xf, Vf * np.sin(thf), T)",
            ),
            (
                "ay = cubic_coeffs(y0, V0 * np.sin(th0), yf, Vf * np.sin(thf), T)",
                "ay = cubic_coeffs(y0, V0 * np.cos(th0), yf, Vf * np.cos(thf), T)",
            ),
        ),
        ("2.3",),
    ),
    Mutant(
        "peak-speed-without-abs",
        "ex3",
        "peak speed negative for a backward move",
        (("return 1.5 * abs(xf - x0) / T", "return 1.5 * (xf - x0) / T"),),
        ("3.1",),
    ),
    Mutant(
        "stretch-from-turn-rate-alone",
        "ex3",
        "stretch chosen from the turn-rate limit alone (the speed limit binds)",
        (
            (
                "k_hw = max(1.0, V.max() / V_MAX, np.abs(omega).max() / OMEGA_MAX)",
                "k_hw = max(1.0, np.abs(omega).max() / OMEGA_MAX)",
            ),
        ),
        ("3.3",),
    ),
    Mutant(
        "retime-multiplies",
        "ex3",
        "retime multiplies a_i by k**i instead of dividing",
        (("return c / float(k) ** np.arange(len(c))", "return c * float(k) ** np.arange(len(c))"),),
        ("3.4",),
    ),
]


# --- Broken in ways the grader must survive, each still a graded result. ----------------------


def _rename_and_delete(nb):
    del nb.cells[_answer_cell(nb, "1.3")]


def _reorder_and_raise(nb):
    i, j = _answer_cell(nb, "2.1"), _check_cell(nb, "2.1")
    nb.cells[i], nb.cells[j] = nb.cells[j], nb.cells[i]  # self-check now runs before the answer
    nb.cells.insert(1, _new_cell("1 / 0", "inserted-raises"))


def _insert_exit(nb):
    nb.cells.insert(
        _answer_cell(nb, "3.1") + 1, _new_cell("import os\n\nos._exit(1)", "inserted-exit")
    )


def _insert_loops(nb):
    at = _answer_cell(nb, "3.2")
    nb.cells.insert(at, _new_cell("while True:\n    pass", "inserted-loop"))
    stubborn = (
        "import time\n\nwhile True:\n    try:\n        time.sleep(0.05)\n"
        "    except KeyboardInterrupt:\n        pass"
    )
    nb.cells.insert(at + 1, _new_cell(stubborn, "inserted-stubborn-loop"))


BROKEN = {
    "wrong-types": Mutant(
        "wrong-types",
        "ex1",
        "a string, a wrong shape and NaN",
        (
            ("a_hand = [1.0, -1.0, 2.5, -0.5]", 'a_hand = "1, -1, 2.5, -0.5"'),
            ("return np.linalg.solve(M, b)\n", "return np.linalg.solve(M, b)[:3]\n"),
            ("return np.linalg.solve(np.array(rows), b)", "return np.full(6, np.nan)"),
        ),
        ("1.1", "1.2", "1.3"),
    ),
    "renamed-and-deleted": Mutant(
        "renamed-and-deleted",
        "ex1",
        "cubic_coeffs renamed, the quintic cell deleted",
        (("def cubic_coeffs(", "def cubic_coeff("),),
        ("1.2", "1.3"),
        _rename_and_delete,
    ),
    "reordered-and-raising": Mutant(
        "reordered-and-raising",
        "ex2",
        "a self-check moved above its answer, a cell raising",
        (),
        (),
        _reorder_and_raise,
    ),
    "kernel-killers": Mutant(
        "kernel-killers",
        "ex3",
        "a cell calling os._exit, and a function that does",
        (("c = np.asarray(coeffs, dtype=float)", "import os\n\n    os._exit(1)"),),
        ("3.4",),
        _insert_exit,
    ),
    "infinite-loops": Mutant(
        "infinite-loops",
        "ex3",
        "an endless loop, one that ignores interrupts, a function that never returns",
        (("return 1.5 * abs(xf - x0) / T", "while True:\n        pass"),),
        ("3.1",),
        _insert_loops,
    ),
}
