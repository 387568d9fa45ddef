"""Compare an encoded answer with an expected value: the one comparison the self-check and the
grader share.

Imports numpy only (the self-check runs in the student's kernel and must not need the reference
implementation). Values arrive as produced by :func:`autograder.check.kernel_side.encode`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from .known_errors import explain


@dataclass(frozen=True)
class Tol:
    """Tolerance ``|got - expected| <= atol + rtol * |expected|``; ``angle``: modulo 2 pi."""

    rtol: float = 1e-6
    atol: float = 1e-9
    angle: bool = False

    def describe(self) -> str:
        if not (self.rtol or self.atol or self.angle):
            return "exactly"
        rel = f" + {self.rtol:g}*|expected|" if self.rtol else ""
        text = f"|got - expected| <= {self.atol:g}{rel}"
        return text + " (modulo 2 pi)" if self.angle else text

    def to_json(self) -> dict:
        return {"rtol": self.rtol, "atol": self.atol, "angle": self.angle}

    @classmethod
    def from_json(cls, d: dict) -> Tol:
        return cls(d["rtol"], d["atol"], d["angle"])


@dataclass(frozen=True)
class Foreign:
    """Something that is not a number or an array (its type name and a short repr)."""

    kind: str
    text: str

    def __str__(self) -> str:
        return f"a {self.kind} ({self.text})" if self.text else f"a {self.kind}"


@dataclass
class Outcome:
    """The verdict on one case, with the texts a report shows."""

    passed: bool
    got: str = ""
    expected: str = ""
    tolerance: str = ""
    problem: str = ""
    traceback: str = ""
    status: str = "ok"  # ok | wrong | error | not_implemented | timeout | missing
    #: Keys of the named mistakes that explain a wrong value
    #: (:mod:`autograder.check.misconceptions`).
    mistakes: tuple[str, ...] = ()
    #: Why the case is there (:attr:`autograder.authoring.spec.Case.why`).
    why: str = ""


def decode(value):
    """Inverse of ``encode``: arrays back to ndarrays, other objects to :class:`Foreign`."""
    if isinstance(value, list):
        return [decode(v) for v in value]
    if isinstance(value, dict):
        if "__ndarray__" in value:
            data = value["__ndarray__"]
            if value.get("dtype") == "bool":
                return np.array(data, dtype=bool).reshape(value["shape"])
            return np.array(data, dtype=float).reshape(value["shape"])
        if "__complex__" in value:
            return Foreign("complex number", str(value["__complex__"]))
        if "__object__" in value:
            return Foreign(str(value["__object__"]), str(value.get("repr", "")))
        return Foreign("dict", str(value)[:200])
    return value


def fmt(value, digits: int = 6, limit: int = 8) -> str:
    """Short human-readable text of a number, an array or anything else."""
    if isinstance(value, Foreign):
        return str(value)
    if value is None:
        return "None"
    if isinstance(value, bool | np.bool_):
        return repr(bool(value))
    if isinstance(value, str):
        return repr(value) if len(value) < 60 else repr(value[:57] + "...")
    if isinstance(value, int | float | np.integer | np.floating):
        v = float(value)
        if math.isnan(v) or math.isinf(v):
            return str(v)
        text = f"{v:.{digits}g}"
        return "0" if text == "-0" else text
    if isinstance(value, tuple):
        return "(" + ", ".join(fmt(v, digits, limit) for v in value) + ")"
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return "[" + ", ".join(fmt(v, digits, limit) for v in value) + "]"
    if arr.ndim == 0:
        return fmt(float(arr), digits)
    if arr.ndim > 1:
        return "[" + ", ".join(fmt(row, digits, limit) for row in arr) + "]"
    items = [fmt(float(v), digits) for v in arr[:limit]]
    if arr.size > limit:
        items.append(f"... ({arr.size} values)")
    return "[" + ", ".join(items) + "]"


#: Denominators of the multiples of pi and of the fractions :func:`literal` writes exactly.
_PI_DENOMINATORS = (1, 2, 3, 4, 6, 8, 12)
_MAX_DENOMINATOR = 1000


def _pi_text(k: int, d: int) -> str:
    num = {1: "np.pi", -1: "-np.pi"}.get(k, f"{k} * np.pi")
    return num if d == 1 else f"{num} / {d}"


def _exact_text(v: float) -> str | None:
    """``v`` as a multiple of pi or a small fraction whose Python text evaluates to exactly
    ``v`` (``-np.pi / 2``, ``2 / 15``), or None."""
    for d in _PI_DENOMINATORS:
        k = round(v * d / math.pi)
        if k and math.gcd(k, d) == 1 and abs(k) <= 4 * d:
            pi_k = -math.pi if k == -1 else k * math.pi
            if (pi_k if d == 1 else pi_k / d) == v:
                return _pi_text(k, d)
    q = Fraction(v).limit_denominator(_MAX_DENOMINATOR)
    if q.denominator > 1 and q.numerator / q.denominator == v:
        return f"{q.numerator} / {q.denominator}"
    return None


def literal(value) -> str:
    """Python text that gives back exactly ``value`` when typed in, so that a printed failing
    call reproduces: full precision (``repr``), multiples of pi and small fractions written as
    such (``-np.pi / 2``, ``2 / 15``), arrays as ``np.array([...])`` or ``np.linspace(...)``."""
    if isinstance(value, bool | np.bool_) or value is None or isinstance(value, str):
        return repr(value)
    if isinstance(value, int | np.integer):
        return repr(int(value))
    if isinstance(value, float | np.floating):
        v = float(value)
        if math.isnan(v):
            return "np.nan"
        if math.isinf(v):
            return "np.inf" if v > 0 else "-np.inf"
        text = repr(v)
        if len(text.lstrip("-")) <= 7:  # short already: 0.5, 15.0, 2.444
            return text
        return _exact_text(v) or text
    if isinstance(value, np.ndarray):
        flat = value.astype(float).ravel()
        if value.ndim == 1 and flat.size > 2 and flat[0] != flat[-1]:
            again = np.linspace(flat[0], flat[-1], flat.size)
            if np.array_equal(again, flat):
                return f"np.linspace({literal(flat[0])}, {literal(flat[-1])}, {flat.size})"
        return f"np.array({_list_text(value.tolist())})"
    if isinstance(value, tuple):
        return "(" + ", ".join(literal(v) for v in value) + ("," if len(value) == 1 else "") + ")"
    if isinstance(value, list):
        return _list_text(value)
    return repr(value)


def _list_text(items) -> str:
    if isinstance(items, list):
        return "[" + ", ".join(_list_text(v) for v in items) + "]"
    return literal(items)


def describe_type(value) -> str:
    """What the student returned, in words."""
    if value is None:
        return "None (did the function forget to `return` its result?)"
    if isinstance(value, Foreign):
        return str(value)
    if isinstance(value, bool):
        return f"a bool ({value})"
    if isinstance(value, str):
        return f"a string {fmt(value)}"
    if isinstance(value, list):
        return f"a list of {len(value)} items"
    return type(value).__name__


def as_array(value):
    """``(array, None)`` for numeric data, ``(None, problem)`` otherwise."""
    if value is None or isinstance(value, Foreign | str | bool | np.bool_):
        return None, f"expected numbers; got {describe_type(value)}"
    if isinstance(value, np.ndarray) and value.dtype == bool:
        return None, "expected numbers; got an array of booleans"
    if isinstance(value, list):
        for v in _flatten(value):
            if not isinstance(v, int | float) or isinstance(v, bool):
                return None, f"expected numbers; found {describe_type(v)} inside the list"
    try:
        return np.asarray(value, dtype=float), None
    except (TypeError, ValueError):
        return None, "expected a rectangular array of numbers; got a ragged nested list"


def _flatten(items):
    for v in items:
        if isinstance(v, list):
            yield from _flatten(v)
        elif isinstance(v, np.ndarray):
            yield from (float(x) for x in v.ravel())
        else:
            yield v


def _angle_error(got: np.ndarray, expected: np.ndarray) -> np.ndarray:
    return np.abs((got - expected + np.pi) % (2 * np.pi) - np.pi)


def is_verdict(value) -> bool:
    """Whether ``value`` is a yes/no answer (a bool), compared exactly rather than as a number."""
    return isinstance(value, bool | np.bool_)


def _compare_verdict(got, expected: bool, reveal: bool) -> Outcome:
    out = Outcome(
        passed=False,
        got=fmt(got),
        expected=fmt(expected) if reveal else "",
        tolerance="exactly",
        status="wrong",
    )
    if not is_verdict(got):
        out.problem = f"expected True or False; got {describe_type(got)}"
    elif bool(got) == expected:
        out.passed, out.status = True, "ok"
    else:
        out.problem = "the verdict is the other one" if reveal else "not the expected answer"
    return out


def compare_array(got, expected, tol: Tol, *, reveal: bool = True) -> Outcome:
    """Compare numeric ``got`` with ``expected`` (a float or an ndarray) within ``tol``; a
    yes/no ``expected`` (a bool) is compared exactly."""
    if is_verdict(expected):
        return _compare_verdict(got, bool(expected), reveal)
    exp = np.asarray(expected, dtype=float)
    out = Outcome(
        passed=False,
        got=fmt(got),
        expected=fmt(exp if exp.ndim else float(exp)) if reveal else "",
        tolerance=tol.describe(),
        status="wrong",
    )
    arr, problem = as_array(got)
    if arr is None:
        out.problem = problem
        return out
    if exp.ndim == 0 and arr.size == 1:
        arr = arr.reshape(())
    if arr.shape != exp.shape:
        want = "a single number" if exp.ndim == 0 else f"shape {exp.shape}"
        have = "a single number" if arr.ndim == 0 else f"shape {arr.shape}"
        out.problem = f"wrong shape: expected {want}, got {have}"
        return out
    bad = ~np.isfinite(arr)
    if np.any(bad):
        where = "" if arr.ndim == 0 else f" at index {np.argwhere(bad)[0].tolist()}"
        out.problem = f"got {fmt(arr[bad].ravel()[0])}{where}: expected a finite number"
        return out
    err = _angle_error(arr, exp) if tol.angle else np.abs(arr - exp)
    allowed = tol.atol + tol.rtol * np.abs(exp)
    if np.all(err <= allowed):
        out.passed, out.status = True, "ok"
        return out
    i = np.unravel_index(int(np.argmax(err - allowed)), err.shape) if err.ndim else ()
    index = [int(k) for k in i]  # plain ints: numpy 2 prints np.int64(9) otherwise
    at = f" at index {index if len(index) > 1 else index[0]}" if err.ndim else ""
    out.problem = f"largest error {fmt(float(err[i]), 3)}{at} (allowed {fmt(float(allowed[i]), 3)})"
    if not reveal:
        out.problem = "not within the tolerance of the expected answer"
    return out


def _tolerances(names, tols) -> str:
    """``"theta: ...; V, omega: ..."``: outputs with the same tolerance share one entry."""
    groups: dict[str, list[str]] = {}
    for nm, t in zip(names, tols):
        groups.setdefault(t.describe(), []).append(nm)
    return "; ".join(f"{', '.join(nms)}: {text}" for text, nms in groups.items())


def compare_outputs(got, expected: list, names: list[str], tols: list[Tol], *, reveal=True):
    """Compare a function's tuple of results component by component.

    ``expected`` has one entry per component. A single-component output compares ``got``
    directly.
    """
    if len(names) == 1:
        return compare_array(got, expected[0], tols[0], reveal=reveal)
    n = len(names)
    shown_exp = "(" + ", ".join(fmt(e) for e in expected) + ")" if reveal else ""
    if not isinstance(got, list) or len(got) != n:
        what = describe_type(got)
        if isinstance(got, list):
            what = f"{len(got)} values"
        return Outcome(
            passed=False,
            got=fmt(got),
            expected=shown_exp,
            tolerance=_tolerances(names, tols),
            problem=f"expected {n} values ({', '.join(names)}); got {what}",
            status="wrong",
        )
    parts = [compare_array(g, e, t, reveal=reveal) for g, e, t in zip(got, expected, tols)]
    failing = [f"{nm}: {p.problem}" for nm, p in zip(names, parts) if not p.passed]
    return Outcome(
        passed=not failing,
        got="(" + ", ".join(p.got for p in parts) + ")",
        expected=shown_exp,
        tolerance=_tolerances(names, tols),
        problem="; ".join(failing),
        status="ok" if not failing else "wrong",
    )


def call_outcome(result: dict) -> Outcome | None:
    """An :class:`Outcome` for a call that did not return (``None`` when it did)."""
    status = result.get("status")
    if status == "ok":
        return None
    if status == "not_implemented":
        return Outcome(
            False,
            got="raised NotImplementedError",
            problem="not done yet",
            status="not_implemented",
        )
    if status == "timeout":
        return Outcome(
            False,
            got="no result",
            problem=result.get("error", "timed out"),
            traceback=result.get("traceback", ""),
            status="timeout",
        )
    error = result.get("error", "an error")
    ename, _, evalue = error.partition(": ")
    return Outcome(
        False,
        got=f"raised {error}",
        problem=explain(ename, evalue) or "the function raised an exception",
        traceback=result.get("traceback", ""),
        status="error",
    )


def compare_item(got, expected, tol: Tol, *, elementwise: bool, labels, name: str, reveal=True):
    """Outcomes for one entered value: one per entry when ``elementwise``, else one.

    Returns a list of ``(label, Outcome)``.
    """
    if not elementwise:
        return [(name, compare_array(got, expected, tol, reveal=reveal))]
    exp = np.asarray(expected, dtype=float)
    arr, problem = as_array(got)
    if arr is not None and arr.shape != exp.shape:
        problem = f"expected {exp.size} numbers (shape {exp.shape}); got shape {arr.shape}"
    if problem:
        return [
            (
                f"{name}[{i}] ({lab})",
                Outcome(
                    False, got=fmt(got), tolerance=tol.describe(), problem=problem, status="wrong"
                ),
            )
            for i, lab in enumerate(labels)
        ]
    return [
        (f"{name}[{i}] ({lab})", compare_array(float(arr[i]), float(exp[i]), tol, reveal=reveal))
        for i, lab in enumerate(labels)
    ]


def outcome_lines(label: str, o: Outcome, indent: str = "  ", *, reveal: bool = True) -> list[str]:
    """Report lines for one failing case: the case, got, expected, tolerance, then any traceback.

    ``reveal=False`` leaves out the expected value (answers students may resubmit).
    """
    pad = indent + "     "
    lines = [f"{indent}FAIL {label}"]
    if o.why:
        lines.append(f"{pad}why        {o.why}")
    if o.got:
        lines.append(f"{pad}got        {o.got}")
    if o.expected and reveal:
        lines.append(f"{pad}expected   {o.expected}")
    if o.tolerance and o.status not in ("error", "not_implemented", "timeout", "missing"):
        lines.append(f"{pad}tolerance  {o.tolerance}")
    if o.problem:
        problem = o.problem
        if not reveal and problem.startswith("largest error"):
            problem = "not within the tolerance of the expected answer"
        lines.append(f"{pad}problem    {problem}")
    if o.mistakes:
        from .misconceptions import named  # imported here: it imports this module

        lines.append(f"{pad}looks like {'; '.join(named(k).short for k in o.mistakes)}")
    if o.traceback:
        lines.append(f"{pad}traceback:")
        lines += [pad + "  " + ln for ln in o.traceback.rstrip().splitlines()]
    return lines
