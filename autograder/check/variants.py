"""Per-student numbers for the by-hand questions, derived from a student identifier.

Each exercise notebook starts with ``STUDENT_ID = ""``. The numbers of its by-hand questions
(boundary values, horizon, limits) are drawn from small sets of friendly values by hashing the
identifier, so two students get different numbers, the same student always the same, and the
self-check (in the student's kernel) and the grader (which reads the identifier from the
notebook's source, never from the running kernel) derive the same numbers. The empty identifier
is self-study: the lesson's own numbers.

A draw is accepted only if every named mistake of the by-hand questions would change the answer
(see :mod:`autograder.hand`), so each student's numbers can tell the mistakes apart.

Standard library and numpy only (through :mod:`autograder.hand`): the self-check imports this.
"""

from __future__ import annotations

import ast
import hashlib
import math
from dataclasses import dataclass, field
from functools import cache

from .. import hand

#: The name the notebooks' first code cell assigns.
NAME = "STUDENT_ID"

HEADINGS = {"0": 0.0, "pi/2": math.pi / 2, "pi": math.pi, "-pi/2": -math.pi / 2}
POINTING = {"0": "right", "pi/2": "up", "pi": "left", "-pi/2": "down"}

#: The lesson's numbers, used when there is no identifier.
DEFAULTS = {
    "ex1": {"x0": 1.0, "xdot0": -1.0, "xf": 5.0, "xdotf": 3.0, "T": 2.0},
    "ex2": {
        "start": [0.0, 0.0, -math.pi / 2, 0.5],
        "goal": [5.0, 5.0, -math.pi / 2, 0.5],
        "headings": ["-pi/2", "-pi/2"],
        "T": 15.0,
        "t_mid": 7.5,
    },
    "ex3": {"goal": [5.0, 5.0], "T": 15.0, "V_max": 0.5, "omega_max": 1.0},
}


def normalize(student_id) -> str:
    """The identifier as it selects numbers: surrounding blanks dropped, case ignored."""
    return str(student_id or "").strip().casefold()


def _choices(exercise: str, sid: str, j: int, options: list[tuple]) -> list:
    digest = hashlib.sha256(f"trajgen-variant/{exercise}/{sid}/{j}".encode()).digest()
    n = int.from_bytes(digest, "big")
    picked = []
    for opts in options:
        n, r = divmod(n, len(opts))
        picked.append(opts[r])
    return picked


_EX1 = [
    tuple(range(-3, 4)),  # x0
    (-2, -1, 0, 1, 2),  # xdot0
    tuple(d for d in range(-6, 7) if d),  # xf - x0
    (-2, -1, 0, 1, 2),  # xdotf
    (2, 3, 4),  # T
]
_EX2 = [
    tuple(range(-6, 7)),  # goal x
    tuple(range(-6, 7)),  # goal y
    tuple(HEADINGS),  # start heading
    tuple(HEADINGS),  # goal heading
    (0.5, 1.0),  # start speed
    (0.5, 1.0),  # goal speed
    (10, 12, 15, 20),  # T
]
_GOALS = ((5, 5), (4, 6), (6, 4), (6, 6), (3, 5), (5, 3), (4, 4), (6, 5), (5, 6), (4, 5), (5, 4))
_EX3 = [
    _GOALS,
    (10, 12, 15, 16, 18, 20, 24, 25, 30),  # T
    (0.3, 0.4, 0.5, 0.6, 0.7, 0.8),  # V_max
    (0.4, 0.5, 0.6, 0.7, 0.8, 1.0, 1.2, 1.5),  # omega_max
]


def _ex1(picked):
    x0, xdot0, dx, xdotf, T = picked
    return {
        "x0": float(x0),
        "xdot0": float(xdot0),
        "xf": float(x0 + dx),
        "xdotf": float(xdotf),
        "T": float(T),
    }


def _ex2(picked):
    xf, yf, h0, hf, V0, Vf, T = picked
    return {
        "start": [0.0, 0.0, HEADINGS[h0], float(V0)],
        "goal": [float(xf), float(yf), HEADINGS[hf], float(Vf)],
        "headings": [h0, hf],
        "T": float(T),
        "t_mid": T / 2,
    }


def _ex3(picked):
    goal, T, v_max, w_max = picked
    return {
        "goal": [float(goal[0]), float(goal[1])],
        "T": float(T),
        "V_max": v_max,
        "omega_max": w_max,
    }


_POOLS = {"ex1": (_EX1, _ex1), "ex2": (_EX2, _ex2), "ex3": (_EX3, _ex3)}


def acceptable(exercise: str, numbers: dict) -> bool:
    """Whether ``numbers`` are friendly and tell every named mistake of the exercise apart."""
    if exercise == "ex1":
        if numbers == {"x0": 0.0, "xdot0": 1.0, "xf": 4.0, "xdotf": 0.0, "T": 2.0}:
            return False  # the chapter's worked example
        exact = hand.ex1_exact(numbers)
        if any(c.denominator not in (1, 2, 4, 8) or abs(c) > 6 for c in exact[2:]):
            return False
        if exact[3] == 0:
            return False  # not a cubic
    elif exercise == "ex2":
        start, goal = numbers["start"], numbers["goal"]
        if math.dist(start[:2], goal[:2]) < 4 or hand.ex2_min_speed(numbers) < 0.2:
            return False
    elif exercise == "ex3":
        peaks = hand.ex3_peaks(numbers, samples=2001)
        kv, kw = peaks["V"] / numbers["V_max"], peaks["omega"] / numbers["omega_max"]
        if min(kv, kw) < 1.05 or abs(kv / kw - 1) < 0.05 or peaks["V_min"] < 0.15:
            return False
    return hand.distinguishes(exercise, numbers)


@cache
def _numbers(exercise: str, sid: str) -> tuple:
    if not sid:
        return tuple(sorted(DEFAULTS[exercise].items()))
    options, build = _POOLS[exercise]
    for j in range(10_000):
        numbers = build(_choices(exercise, sid, j, options))
        if acceptable(exercise, numbers):
            return tuple(sorted(numbers.items()))
    raise RuntimeError(f"no acceptable numbers for {exercise} and {sid!r}")  # pragma: no cover


def numbers(exercise: str, student_id="") -> dict:
    """The by-hand numbers of ``exercise`` ("ex1") for ``student_id`` ("" = the lesson's).

    Returns a new dict each call (lists inside are fresh copies).
    """
    if exercise not in _POOLS:
        raise ValueError(f"`exercise` must be one of {sorted(_POOLS)}; got {exercise!r}")
    return {
        k: list(v) if isinstance(v, list) else v
        for k, v in _numbers(exercise, normalize(student_id))
    }


def _num(v) -> str:
    return f"{v:g}"


def describe(exercise: str, n: dict) -> list[str]:
    """The numbers as the notebook prints them, one line per question."""
    if exercise == "ex1":
        return [
            f"question 1.1: x(0) = {_num(n['x0'])}, xdot(0) = {_num(n['xdot0'])}, "
            f"x({_num(n['T'])}) = {_num(n['xf'])}, xdot({_num(n['T'])}) = {_num(n['xdotf'])}, "
            f"so T = {_num(n['T'])} s"
        ]
    if exercise == "ex2":
        (x0, y0, _, V0), (xf, yf, _, Vf) = n["start"], n["goal"]
        h0, hf = n["headings"]
        return [
            f"question 2.2: start (x, y) = ({_num(x0)}, {_num(y0)}), heading {h0} "
            f"(pointing {POINTING[h0]}), speed {_num(V0)} m/s;",
            f"              goal (x, y) = ({_num(xf)}, {_num(yf)}), heading {hf} "
            f"(pointing {POINTING[hf]}), speed {_num(Vf)} m/s;",
            f"              T = {_num(n['T'])} s, evaluated at t_mid = T/2 = {_num(n['t_mid'])} s",
        ]
    xg, yg = n["goal"]
    return [
        f"question 3.3: the homework trajectory from (0, 0) to ({_num(xg)}, {_num(yg)}) in "
        f"T = {_num(n['T'])} s (V = 0.5 m/s, heading -pi/2 at both ends);",
        f"              limits V_max = {_num(n['V_max'])} m/s, omega_max = "
        f"{_num(n['omega_max'])} rad/s",
    ]


# --- Which identifier a notebook carries (read from its source, never from the kernel) --------


@dataclass
class IdReading:
    """The identifier a notebook's source assigns, and what else it assigns later.

    ``student_id`` comes from the first ``STUDENT_ID = "..."`` in the code cells (normally the
    first code cell). ``others`` lists later assignments of a different identifier, as
    ``(cell number, identifier)``; ``problems`` says what was odd.
    """

    student_id: str = ""
    cell: int | None = None
    others: list[tuple[int, str]] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)


def _assignments(source: str):
    code = "\n".join("" if ln.lstrip().startswith(("%", "!")) else ln for ln in source.split("\n"))
    try:
        tree = ast.parse(code)
    except SyntaxError:
        return
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign):
            targets, value = node.targets, node.value
        elif isinstance(node, ast.AnnAssign | ast.AugAssign) and node.value is not None:
            targets, value = [node.target], node.value
        else:
            continue
        if any(isinstance(t, ast.Name) and t.id == NAME for t in targets):
            try:
                literal = ast.literal_eval(value)
            except ValueError:
                literal = None
            yield literal if isinstance(literal, str) else None


def read_student_id(cells: list[tuple[int, str]]) -> IdReading:
    """Find ``STUDENT_ID`` in ``(cell number, source)`` pairs, statically.

    The grader reads the identifier from the source so that code cannot change it while the
    notebook runs; a second assignment of another identifier is reported, and answers that fit
    that identifier's numbers are flagged.
    """
    out = IdReading()
    for number, source in cells:
        for value in _assignments(source):
            if out.cell is None:
                out.cell = number
                if value is None:
                    out.problems.append(
                        f"{NAME} in cell {number} is not a plain string, so it cannot be read "
                        "without running the notebook: graded with the lesson's default numbers"
                    )
                else:
                    out.student_id = value
                continue
            if value is None or normalize(value) != normalize(out.student_id):
                shown = "something that is not a plain string" if value is None else repr(value)
                out.problems.append(
                    f"{NAME} is set again in cell {number} (to {shown}); grading uses "
                    f"{out.student_id!r} from cell {out.cell}"
                )
                if value is not None:
                    out.others.append((number, value))
    return out


# --- What a grading needs: the numbers, and whose other numbers answers may fit -------------


@dataclass
class Context:
    """The identifier a submission is graded with, its numbers, and other identifiers whose
    numbers its answers are checked against (``(description, identifier)``)."""

    exercise: str
    student_id: str
    numbers: dict
    others: list[tuple[str, str]] = field(default_factory=list)
    flags: list[str] = field(default_factory=list)


def read_roster(path) -> list[str]:
    """Identifiers in a roster file: one per line; blank lines and ``#`` comments ignored."""
    from pathlib import Path

    lines = Path(path).read_text(encoding="utf-8").splitlines()
    return [ln.split("#", 1)[0].strip() for ln in lines if ln.split("#", 1)[0].strip()]


def context(exercise: str, cells: list[tuple[int, str]], roster=None) -> Context:
    """The grading context of a notebook with code cells ``cells`` (see :func:`read_student_id`).

    Answers are checked against the lesson's default numbers (when the notebook has an
    identifier), against identifiers assigned again later in the notebook, and against the
    ``roster`` (a list of identifiers), if one is given.
    """
    reading = read_student_id(cells)
    sid = reading.student_id
    ctx = Context(exercise, sid, numbers(exercise, sid), flags=list(reading.problems))
    mine = normalize(sid)
    if mine:
        ctx.others.append(("the lesson's default numbers (those of an empty STUDENT_ID)", ""))
    for cell, other in reading.others:
        ctx.others.append((f"the numbers of STUDENT_ID {other!r}, set in cell {cell}", other))
    if roster is not None:
        ids = {normalize(r) for r in roster}
        if not mine:
            ctx.flags.append(
                f"the notebook has no {NAME}, although this assignment has a roster: graded with "
                "the lesson's default numbers"
            )
        elif mine not in ids:
            ctx.flags.append(f"{NAME} {sid!r} is not on the roster")
        seen = {normalize(o) for _, o in ctx.others} | {mine}
        for r in roster:
            if normalize(r) not in seen:
                seen.add(normalize(r))
                ctx.others.append(("the numbers of another student on the roster", r))
    return ctx
