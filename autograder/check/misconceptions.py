"""Typical mistakes, each named in one sentence with a hint, and how a wrong answer is matched.

The grader computes, from the reference, the answer a mistake leads to (see the ``mistakes`` of
the questions in :mod:`autograder.exercises`); a student's wrong value that fits that answer, and no
other mistake's, is said to come from it. The self-check does the same on the public cases with
answers stored by the generator, and on the by-hand questions with :mod:`autograder.hand`.

numpy only: the self-check imports this module in the student's kernel.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import variants
from .compare import Tol, as_array


@dataclass(frozen=True)
class Misconception:
    """A named mistake: ``short`` labels a case, ``message`` says what went wrong (one
    sentence), ``hint`` points the way without giving the answer."""

    key: str
    short: str
    message: str
    hint: str

    @property
    def text(self) -> str:
        return f"{self.message} Hint: {self.hint}"


_STRETCH_HINT = "Work out the stretch each limit needs on its own; the trajectory must meet both."
_CHAIN_HINT = "apply the chain rule to x(t'/k) that many times."

CATALOGUE: dict[str, Misconception] = {
    m.key: m
    for m in (
        Misconception(
            "a2-a3-swapped",
            "a2 and a3 swapped",
            "Your a2 and a3 are in each other's places.",
            "The list runs in increasing powers: check which of your two numbers multiplies t^3.",
        ),
        Misconception(
            "velocity-factors",
            "velocity row without its factors",
            "Your velocity condition at t = T is missing the factors that differentiating the "
            "powers of t brings down.",
            "Differentiate a_n t^n term by term once more and compare with your velocity row.",
        ),
        Misconception(
            "T-for-t",
            "fitted for T = 1",
            "Your coefficients meet the end conditions at t = 1 instead of at t = T.",
            "Check that the rows of the end conditions are evaluated at the case's horizon T.",
        ),
        Misconception(
            "decreasing-powers",
            "decreasing powers",
            "Your coefficients are in decreasing powers (np.polyval's order), but this course "
            "lists them in increasing powers.",
            "Look at which end of your list holds the constant term.",
        ),
        Misconception(
            "cos-sin-swapped",
            "cos and sin swapped",
            "Your boundary velocities have cos and sin swapped, so the robot starts and ends at "
            "the wrong headings.",
            "Picture the heading theta = 0: which of xdot and ydot carries the speed there?",
        ),
        Misconception(
            "degrees-in-trig",
            "headings in degrees",
            "Your headings reached cos and sin in degrees, but numpy's trigonometric functions "
            "take radians.",
            "Print the angle you pass to np.cos at one end and compare it with the pose you were "
            "given.",
        ),
        Misconception(
            "degrees-answer",
            "heading in degrees",
            "Your heading is given in degrees, but the answer is asked in radians.",
            "Leave the angle in the unit np.arctan2 returns.",
        ),
        Misconception(
            "atan",
            "arctan instead of atan2",
            "Your heading comes from arctan(yd / xd), which cannot tell moving right from moving "
            "left, so it is off by pi whenever xd < 0.",
            "Use the form of the arctangent that takes yd and xd as two separate arguments.",
        ),
        Misconception(
            "omega-sign",
            "omega with the opposite sign",
            "Your turn rate has the opposite sign: here omega is positive counter-clockwise.",
            "Check the order of the two products in the cross product of velocity and "
            "acceleration.",
        ),
        Misconception(
            "omega-over-V",
            "omega divided by V, not V^2",
            "Your turn rate divides the cross product of velocity and acceleration by the wrong "
            "power of V.",
            "Differentiate theta = atan2(yd, xd) with the chain rule and look at the denominator.",
        ),
        Misconception(
            "speed-alone",
            "stretch from the speed limit alone",
            "Your stretch meets the speed limit only, but for these numbers the turn-rate limit "
            "needs a larger one.",
            _STRETCH_HINT,
        ),
        Misconception(
            "turn-alone",
            "stretch from the turn-rate limit alone",
            "Your stretch meets the turn-rate limit only, but for these numbers the speed limit "
            "needs a larger one.",
            _STRETCH_HINT,
        ),
        Misconception(
            "velocity-k2",
            "speed scaled by 1/k^2",
            "Your new peak speed was divided by k^2, the factor of a second derivative.",
            "Count how many time derivatives a speed is, and " + _CHAIN_HINT,
        ),
        Misconception(
            "acceleration-k",
            "acceleration scaled by 1/k",
            "Your new peak acceleration was divided by k, the factor of a first derivative.",
            "Count how many time derivatives an acceleration is, and " + _CHAIN_HINT,
        ),
        Misconception(
            "speed-sign",
            "negative peak speed",
            "Your peak speed is negative for a move backwards, but a speed is a magnitude.",
            "A move from 2 to -4 is as fast as the same move from -4 to 2.",
        ),
        Misconception(
            "retime-multiplies",
            "coefficients multiplied by k^i",
            "Your retimed coefficients are multiplied by powers of k, which makes the clock run k "
            "times faster instead of slower.",
            "Substitute t'/k for t in a_i t^i and simplify.",
        ),
    )
}


def close(got, expected, tol: Tol) -> bool:
    """Whether numeric ``got`` is within ``tol`` of ``expected`` (same shape, finite)."""
    arr, _ = as_array(got)
    if arr is None:
        return False
    exp = np.asarray(expected, dtype=float)
    if exp.ndim == 0 and arr.size == 1:
        arr = arr.reshape(())
    if arr.shape != exp.shape or not np.all(np.isfinite(arr)) or not np.all(np.isfinite(exp)):
        return False
    err = np.abs(arr - exp)
    if tol.angle:
        err = np.abs((arr - exp + np.pi) % (2 * np.pi) - np.pi)
    return bool(np.all(err <= tol.atol + tol.rtol * np.abs(exp)))


def component_mistakes(got: list, expected: list, wrongs: dict, tols: list[Tol]) -> list:
    """The mistake that explains each component of a result (None where none does).

    Parameters
    ----------
    got, expected : list
        The result and the reference, one entry per component (``theta, V, omega``; a
        one-component result is a list of one).
    wrongs : dict
        Mistake key -> list of versions, each a list of components (the result the mistake
        leads to).
    tols : list of Tol
        Tolerance per component.

    Returns
    -------
    list
        Per component a key or None. A component counts for a mistake when it is wrong, a
        version of that mistake differs there from the reference and fits the student's value,
        and no other mistake's version fits it too.
    """
    out = []
    for i, (g, e, tol) in enumerate(zip(got, expected, tols)):
        if close(g, e, tol):
            out.append(None)
            continue
        fits = [
            key
            for key, versions in wrongs.items()
            if any(not close(w[i], e, tol) and close(g, w[i], tol) for w in versions)
        ]
        out.append(fits[0] if len(fits) == 1 else None)
    return out


def diagnose(got: list, expected: list, wrongs: dict, tols: list[Tol]) -> list[str]:
    """The mistakes that explain a wrong result (see :func:`component_mistakes`), in the order
    of ``wrongs``."""
    found = set(component_mistakes(got, expected, wrongs, tols))
    return [k for k in wrongs if k in found]


def diagnose_items(got: dict, expected: dict, wrongs: dict, tols: dict) -> dict:
    """:func:`component_mistakes` for entered values: ``{item name: key or None}``.

    ``wrongs`` maps a key to versions ``{item name: value}``; ``tols`` is per item.
    """
    names = list(expected)
    versions = {k: [[v[n] for n in names] for v in vs] for k, vs in wrongs.items()}
    keys = component_mistakes(
        [got.get(n) for n in names],
        [expected[n] for n in names],
        versions,
        [tols[n] for n in names],
    )
    return dict(zip(names, keys))


def summarise(per_case: list[list[str]]) -> list[str]:
    """Mistakes over a question's cases, the most frequent first (ties keep first seen)."""
    counts: dict[str, int] = {}
    for keys in per_case:
        for k in keys:
            counts[k] = counts.get(k, 0) + 1
    return sorted(counts, key=lambda k: -counts[k])


def lines(keys, indent: str = "  ") -> list[str]:
    """Report lines naming each mistake: ``Likely mistake: <message> Hint: <hint>``."""
    return [f"{indent}Likely mistake: {CATALOGUE[k].text}" for k in keys]


# --- Grader side: the mistakes of a question, from its spec (the reference computes them) ----


def _components(value, n_outputs: int) -> list:
    values = [value] if n_outputs == 1 else list(value)
    return [np.asarray(v, dtype=float) if np.ndim(v) else float(v) for v in values]


def function_wrongs(q, case) -> dict:
    """Mistake key -> the results its versions lead to on ``case`` (as ``q.expected`` gives the
    reference's). A version whose own computation fails (a singular system) is left out."""
    out: dict = {}
    for m in q.mistakes:
        if m.wrong is None:
            continue
        try:
            with np.errstate(all="ignore"):
                value = _components(m.wrong(*case.call_args()), len(q.outputs))
        except Exception:  # the mistake makes the reference itself fail: no result to match
            continue
        out.setdefault(m.key, []).append(value)
    return out


def diagnose_function(q, case, got, expected) -> list[str]:
    """Mistakes explaining the student's wrong result ``got`` of function question ``q``."""
    n = len(q.outputs)
    if n > 1 and (not isinstance(got, list) or len(got) != n):
        return []
    parts = [got] if n == 1 else got
    keys = diagnose(parts, expected, function_wrongs(q, case), [o.tol for o in q.outputs])
    for m in q.mistakes:
        if not keys and m.holds is not None:
            try:
                if m.holds(case, got):
                    keys.append(m.key)
            except Exception:  # a test on a hostile result must not stop grading
                pass
    return keys


def value_wrongs(q, numbers: dict) -> dict:
    """Mistake key -> versions ``{item name: value}`` for value question ``q``."""
    out: dict = {}
    for m in q.mistakes:
        try:
            version = m.wrong(numbers)
        except Exception:  # pragma: no cover - the reference failed with the mistake made
            continue
        out.setdefault(m.key, []).append(version)
    return out


def _safe_picture(make, *args):
    try:
        return make(*args)
    except Exception:  # a picture is a courtesy: a hostile answer must not stop grading
        return None


def annotate_function(q, cases, gots, outcomes, res, no_result) -> None:
    """Name the mistakes of a function question's failing cases and choose its picture.

    Sets ``Outcome.mistakes`` per case, ``res.mistakes`` (most frequent first) and, when the
    question draws pictures, ``res.figure`` from the first failing public case (the one with
    the most input points), else the first failing hidden one.
    """
    per_case, candidates = [], []
    n_public = len(q.public)
    for i, (case, got, (_, o)) in enumerate(zip(cases, gots, outcomes)):
        if o.passed or got is no_result:
            continue
        try:
            expected = q.expected(case)
        except Exception:  # pragma: no cover - the reference answers every case
            continue
        keys = diagnose_function(q, case, got, expected)
        o.mistakes = tuple(keys)
        per_case.append(keys)
        candidates.append((i >= n_public, -np.size(case.args[0]), i, case, got, expected))
    res.mistakes = summarise(per_case)
    if q.picture is None:
        return
    for hidden, _, _, case, got, expected in sorted(candidates, key=lambda c: c[:3]):
        picture = _safe_picture(q.picture, case, got, expected)
        if picture is not None:
            res.figure, res.figure_group = picture, "hidden" if hidden else "public"
            return


def annotate_values(q, ctx, got: dict, cases, res) -> None:
    """Name the mistakes of a value question's wrong answers, flag answers that fit another
    identifier's numbers (``res.flag``, ``res.flag_id``) and build its picture."""
    items = {it.name: it for it in q.items}
    expected = {n: it.expected_value(ctx.numbers) for n, it in items.items()}
    tols = {n: it.tol for n, it in items.items()}
    answered = {n: v for n, v in got.items() if v is not None and n in items}
    by_item = diagnose_items(answered, expected, value_wrongs(q, ctx.numbers), tols)
    for label, o in cases:
        key = by_item.get(label.split("[")[0].split(" ")[0])
        if not o.passed and key:
            o.mistakes = (key,)
    res.mistakes = summarise([[k] for k in by_item.values() if k])
    wrong = [n for n, v in answered.items() if not close(v, expected[n], tols[n])]
    for description, other in ctx.others if wrong else ():
        theirs = variants.numbers(ctx.exercise, other)
        fit = {n: items[n].expected_value(theirs) for n in wrong}
        if all(close(answered[n], fit[n], tols[n]) for n in wrong):
            mine = f"{variants.NAME} {ctx.student_id!r}" if ctx.student_id else "this notebook"
            res.flag = (
                f"{q.qid}: the answers {', '.join(wrong)} fit {description}, not those of "
                f"{mine}: they are graded as wrong. Use the numbers the notebook prints for "
                f"your {variants.NAME}."
            )
            res.flag_id = other
            break
    if q.picture is not None and answered and not all(o.passed for _, o in cases):
        res.figure = _safe_picture(q.picture, ctx.numbers, answered)
        res.figure_group = "answers" if res.figure is not None else ""
