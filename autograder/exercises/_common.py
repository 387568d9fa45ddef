"""What the exercise modules share: random inputs that read well, the cubic in numpy, the
mistake of listing coefficients the wrong way round, polynomial checks, mistakes of linear
systems and feedback pictures of polynomials. Not an exercise (its name starts with ``_``)."""

from __future__ import annotations

import math

import numpy as np

from ..authoring.spec import reference
from ..check.compare import as_array, fmt
from ..check.misconceptions import Mistake
from ..reporting.feedback_plot import Panel, Picture, Points, Series

poly_eval = reference("poly_eval")

DECREASING_POWERS = Mistake(
    "decreasing-powers",
    "decreasing powers",
    "Your coefficients are in decreasing powers (np.polyval's order), but this course "
    "lists them in increasing powers.",
    "Look at which end of your list holds the constant term.",
)


DURATION_15 = Mistake(
    "duration-15",
    "T hard-coded to 15",
    "Your duration is 15 s whatever the T you are given: the homework's value is written into "
    "the code.",
    "Use the duration you are given (the argument T, or your numbers) wherever a duration "
    "appears.",
    may_coincide=True,  # right wherever T is 15
)
ONE_ELEMENT = Mistake(
    "one-element-arrays",
    "one-element arrays",
    "Your arrays have one row of one element per time (shape (N, 1)): each value was stored "
    "as a one-element array instead of a number.",
    "Evaluate on the whole array t at once (numpy functions take arrays), or store plain "
    "numbers (value.item()).",
)
#: The homework's duration [s], the one :data:`DURATION_15` writes into the code.
HOMEWORK_T = 15.0


def duration(T: float, mistake=None) -> float:
    """The duration the computation uses: ``T``, or 15 s with :data:`DURATION_15` made."""
    return HOMEWORK_T if mistake is DURATION_15 else T


def one_element(values) -> list:
    """Each array of ``values`` as :data:`ONE_ELEMENT` stores it: one row of one element per
    entry, shape (N, 1)."""
    return [np.reshape(np.asarray(v, dtype=float), (-1, 1)) for v in values]


def listed(coeffs, mistake=None) -> np.ndarray:
    """Coefficients as a student lists them: in increasing powers, or reversed by
    :data:`DECREASING_POWERS`."""
    a = np.asarray(coeffs, dtype=float)
    return a[::-1].copy() if mistake is DECREASING_POWERS else a


#: Exact headings, where real code trips (a cos or sin that is 0, or 0 only up to rounding),
#: and the unit vectors they point along.
EXACT_HEADINGS = [
    (0.0, (1.0, 0.0)),
    (math.pi / 2, (0.0, 1.0)),
    (math.pi, (-1.0, 0.0)),
    (-math.pi / 2, (0.0, -1.0)),
]


def cubic(p0, v0, pf, vf, T) -> np.ndarray:
    """[a0, a1, a2, a3] of the cubic through (p0, v0) at t = 0 and (pf, vf) at t = T."""
    d = pf - p0
    return np.array(
        [p0, v0, (3 * d - T * (2 * v0 + vf)) / T**2, (T * (v0 + vf) - 2 * d) / T**3], dtype=float
    )


def draw(rng: np.random.Generator, lo: float, hi: float, digits: int = 2) -> float:
    """A uniform draw rounded to ``digits`` decimals, so that reports stay readable."""
    return round(float(rng.uniform(lo, hi)), digits) + 0.0


def boundary_property(n_start: int):
    """Check that returned coefficients meet the case's own boundary conditions.

    The case's arguments are ``n_start`` derivatives at t = 0, as many at t = T, then T.
    """
    names = ["position", "velocity", "acceleration"]

    def check(case, got):
        arr, problem = as_array(got)
        if arr is None:
            return False, problem
        if arr.shape != (2 * n_start,):
            return False, f"expected {2 * n_start} coefficients; got shape {arr.shape}"
        if not np.all(np.isfinite(arr)):
            return False, "the coefficients are not all finite"
        T = float(case.args[-1])
        want = list(case.args[: 2 * n_start])
        for end, t in enumerate((0.0, T)):
            for k in range(n_start):
                w = want[end * n_start + k]
                v = float(poly_eval(arr, t, k))
                if abs(v - w) > 1e-6 * (1 + abs(w)):
                    return False, (
                        f"the {names[k]} at t = {fmt(t)} is {fmt(v)}, but the condition is {fmt(w)}"
                    )
        return True, "all boundary conditions hold"

    return check


def singular_system_solved(matrix):
    """``holds(case, got)`` for a mistake that makes the linear system singular.

    A solver then raises or returns huge values; the values still satisfy the mistaken system
    to rounding (small backward error), which the right coefficients do not. ``matrix`` takes
    the case's arguments; the right-hand side is the case's arguments but the last (T).
    """

    def holds(case, got):
        arr, _ = as_array(got)
        M = matrix(*case.call_args())
        if arr is None or arr.shape != (M.shape[1],) or not np.all(np.isfinite(arr)):
            return False
        b = np.asarray(case.args[:-1], dtype=float)
        residual = np.linalg.norm(M @ arr - b)
        scale = np.linalg.norm(M) * np.linalg.norm(arr) + np.linalg.norm(b)
        return bool(residual <= 1e-8 * scale)

    return holds


def _finite_vector(value):
    arr, _ = as_array(value)
    if arr is None or arr.ndim != 1 or arr.size == 0 or not np.all(np.isfinite(arr)):
        return None
    return arr


def polynomial_picture(title, got, expected, T, conditions, *, t_label="t [s]"):
    """Position and velocity of the student's polynomial over [0, T], against the reference
    (``expected``; None shows only the ``conditions``, ``(t, x, xdot)`` triples)."""
    arr = _finite_vector(got)
    if arr is None:
        return None
    t = np.linspace(0.0, float(T), 201)
    panels = []
    for k, name in ((0, "position x"), (1, "velocity xdot")):
        series = [Series(t, poly_eval(arr, t, k), "yours")]
        ylim = None
        if expected is not None:
            ref = poly_eval(np.asarray(expected, dtype=float), t, k)
            series.append(Series(t, ref, "reference", "reference"))
            ylim = _clip_limits(ref, series[0].y)
        pts = Points(
            np.array([c[0] for c in conditions]),
            np.array([c[1 + k] for c in conditions]),
            "conditions",
        )
        panels.append(Panel(t_label, name, series, points=[pts], title=name, ylim=ylim))
    note = ""
    if any(p.ylim for p in panels):
        note = "your curve leaves the plot: it is far larger than the reference"
    return Picture(title, panels, note)


def _clip_limits(ref, yours):
    """Axis limits around the reference when the student's curve is far out of scale."""
    lo, hi = float(np.min(ref)), float(np.max(ref))
    span = max(hi - lo, 1e-9, 0.1 * max(abs(lo), abs(hi)))
    if np.max(np.abs(yours - (lo + hi) / 2)) <= 20 * span:
        return None
    return (lo - span, hi + span)
