"""Exercise 1: a cubic by hand, then ``cubic_coeffs`` and ``quintic_coeffs``."""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from ..authoring import rational
from ..authoring.spec import (
    Case,
    Exercise,
    FunctionQuestion,
    Item,
    Output,
    Property,
    ValueQuestion,
    reference,
)
from ..check.compare import Tol
from ..check.misconceptions import Mistake
from ..check.variants import Numbers
from ._common import (
    DECREASING_POWERS,
    boundary_property,
    cubic,
    draw,
    listed,
    polynomial_picture,
    singular_system_solved,
)

cubic_coeffs = reference("cubic_coeffs")
quintic_coeffs = reference("quintic_coeffs")
derivative_row = reference("polynomial.derivative_row")

COEFF_TOL = Tol(rtol=1e-6, atol=1e-9)

# --- Named mistakes ---------------------------------------------------------------------------

A2_A3_SWAPPED = Mistake(
    "a2-a3-swapped",
    "a2 and a3 swapped",
    "Your a2 and a3 are in each other's places.",
    "The list runs in increasing powers: check which of your two numbers multiplies t^3.",
)
VELOCITY_FACTORS = Mistake(
    "velocity-factors",
    "velocity row without its factors",
    "Your velocity condition at t = T is missing the factors that differentiating the "
    "powers of t brings down.",
    "Differentiate a_n t^n term by term once more and compare with your velocity row.",
)
T_FOR_T = Mistake(
    "T-for-t",
    "fitted for T = 1",
    "Your coefficients meet the end conditions at t = 1 instead of at t = T.",
    "Check that the rows of the end conditions are evaluated at the case's horizon T.",
)
MISTAKES = (A2_A3_SWAPPED, VELOCITY_FACTORS, T_FOR_T, DECREASING_POWERS)


def _cubic_without(p0, v0, pf, vf, T, missing: int) -> np.ndarray:
    """The cubic when the velocity row at t = T lacks the factor 2 (missing=2) or 3."""
    c2, c3 = (T, 3 * T**2) if missing == 2 else (2 * T, T**2)
    r1, r2 = pf - p0 - v0 * T, vf - v0
    det = T**2 * c3 - T**3 * c2
    return np.array([p0, v0, (r1 * c3 - T**3 * r2) / det, (T**2 * r2 - c2 * r1) / det])


def fitted(fit, mistake, start, end, T) -> list[np.ndarray]:
    """The coefficients ``fit(start, end, T)`` gives (derivatives at t = 0 and at t = T), or,
    with ``mistake`` made, the versions it leads to.

    ``fit`` is the numpy cubic for the by-hand question, the reference in the grader. The
    quintic's velocity rows without their factors make a singular system: no result to compute
    (see :func:`singular_system_solved`).
    """
    if mistake is T_FOR_T:
        return [np.asarray(fit(start, end, 1.0), dtype=float)]
    if mistake is VELOCITY_FACTORS:
        return [_cubic_without(*start, *end, T, n) for n in (2, 3)] if len(start) == 2 else []
    a = np.asarray(fit(start, end, T), dtype=float)
    if mistake is A2_A3_SWAPPED:
        return [a[[0, 1, 3, 2]]]
    return [listed(a, mistake)]


def _by_hand(n, mistake=None) -> list[dict]:
    start, end = (n["x0"], n["xdot0"]), (n["xf"], n["xdotf"])
    numpy_cubic = lambda s, e, T: cubic(*s, *e, T)  # noqa: E731
    return [{"a_hand": a} for a in fitted(numpy_cubic, mistake, start, end, n["T"])]


def _cubic_wrong(mistake, x0, xdot0, xf, xdotf, T):
    return fitted(lambda s, e, T: cubic_coeffs(*s, *e, T), mistake, (x0, xdot0), (xf, xdotf), T)


def _quintic_wrong(mistake, *args):
    return fitted(lambda s, e, T: quintic_coeffs(*s, *e, T), mistake, args[:3], args[3:6], args[6])


def _quintic_rows_without_factors(x0, xdot0, xddot0, xf, xdotf, xddotf, T):
    """The quintic's matrix with velocity rows [0, 1, t, t^2, t^3, t^4]: singular, so a solver
    returns huge values (or raises) that nonetheless satisfy it."""
    rows = []
    for t in (0.0, T):
        rows.append(derivative_row(6, t, 0))
        rows.append(np.array([0.0, *(t**p for p in range(5))]))
        rows.append(derivative_row(6, t, 2))
    return np.array(rows)


# --- The by-hand numbers ------------------------------------------------------------------------

#: The by-hand case without a student identifier. The chapter's worked example is x(0)=0,
#: xdot(0)=1, x(2)=4, xdot(2)=0; this one differs in every condition and has friendly numbers:
#: a = [1, -1, 2.5, -0.5].
HAND = {"x0": 1.0, "xdot0": -1.0, "xf": 5.0, "xdotf": 3.0, "T": 2.0}
CHAPTER_EXAMPLE = {"x0": 0.0, "xdot0": 1.0, "xf": 4.0, "xdotf": 0.0, "T": 2.0}


def exact(n: dict) -> list[Fraction]:
    """The by-hand cubic in exact arithmetic (for choosing friendly numbers)."""
    return rational.cubic_coeffs(*(n[k] for k in ("x0", "xdot0", "xf", "xdotf", "T")))


def _build(picked) -> dict:
    x0, xdot0, dx, xdotf, T = picked
    return {
        "x0": float(x0),
        "xdot0": float(xdot0),
        "xf": float(x0 + dx),
        "xdotf": float(xdotf),
        "T": float(T),
    }


def _friendly(n: dict) -> bool:
    if n == CHAPTER_EXAMPLE:
        return False
    a = exact(n)
    if any(c.denominator not in (1, 2, 4, 8) or abs(c) > 6 for c in a[2:]):
        return False
    return a[3] != 0  # a cubic


def _num(v) -> str:
    return f"{v:g}"


def _describe(n: dict) -> list[str]:
    return [
        f"question 1.1: x(0) = {_num(n['x0'])}, xdot(0) = {_num(n['xdot0'])}, "
        f"x({_num(n['T'])}) = {_num(n['xf'])}, xdot({_num(n['T'])}) = {_num(n['xdotf'])}, "
        f"so T = {_num(n['T'])} s"
    ]


NUMBERS = Numbers(
    default=HAND,
    choices=[
        tuple(range(-3, 4)),  # x0
        (-2, -1, 0, 1, 2),  # xdot0
        tuple(d for d in range(-6, 7) if d),  # xf - x0
        (-2, -1, 0, 1, 2),  # xdotf
        (2, 3, 4),  # T
    ],
    build=_build,
    describe=_describe,
    acceptable=_friendly,
)

# --- Pictures and hidden cases (grader only) ----------------------------------------------------


def _hand_picture(numbers, values):
    n = numbers
    return polynomial_picture(
        "1.1 a cubic by hand: your x(t) and the conditions it must meet",
        values.get("a_hand"),
        None,
        n["T"],
        [(0.0, n["x0"], n["xdot0"]), (n["T"], n["xf"], n["xdotf"])],
    )


def _fit_picture(title):
    def picture(case, got, expected):
        args = case.args
        half = (len(args) - 1) // 2
        T = float(args[-1])
        conditions = [(0.0, *args[:half]), (T, *args[half : 2 * half])]
        return polynomial_picture(
            f"{title}, {case.label}: your x(t) against the reference",
            got,
            expected[0],
            T,
            [c[:3] for c in conditions],
        )

    return picture


def _hidden_cubic(rng):
    return [
        Case(
            f"hidden {i + 1}",
            (
                draw(rng, -5, 5),
                draw(rng, -2, 2),
                draw(rng, -5, 5),
                draw(rng, -2, 2),
                draw(rng, 0.5, 5),
            ),
        )
        for i in range(6)
    ]


def _hidden_quintic(rng):
    return [
        Case(
            f"hidden {i + 1}",
            (
                draw(rng, -5, 5),
                draw(rng, -2, 2),
                draw(rng, -1, 1),
                draw(rng, -5, 5),
                draw(rng, -2, 2),
                draw(rng, -1, 1),
                draw(rng, 0.5, 5),
            ),
        )
        for i in range(6)
    ]


EXERCISE = Exercise(
    key="ex1",
    title="Exercise 1: cubic and quintic boundary-value fits",
    filename="ex1_cubic.ipynb",
    numbers=NUMBERS,
    questions=(
        ValueQuestion(
            qid="1.1",
            title="a cubic by hand",
            points=2,
            items=(
                Item(
                    "a_hand",
                    "the coefficients [a0, a1, a2, a3] for your numbers (the defaults: x(0)=1, "
                    "xdot(0)=-1, x(2)=5, xdot(2)=3)",
                    Tol(rtol=0.0, atol=1e-6),
                    elementwise=True,
                    labels=("a0", "a1", "a2", "a3"),
                ),
            ),
            answers=_by_hand,
            mistakes=MISTAKES,
            reference=lambda n: {"a_hand": cubic_coeffs(**n)},
            picture=_hand_picture,
        ),
        FunctionQuestion(
            qid="1.2",
            title="cubic_coeffs",
            points=4,
            name="cubic_coeffs",
            signature="cubic_coeffs(x0, xdot0, xf, xdotf, T)",
            outputs=(Output("coefficients", COEFF_TOL),),
            reference=cubic_coeffs,
            exact=rational.cubic_coeffs,
            public=(
                Case(
                    "chapter example", (0.0, 1.0, 4.0, 0.0, 2.0), why="the chapter's worked example"
                ),
                Case(
                    "homework x(t)",
                    (0.0, 0.0, 5.0, 0.0, 15.0),
                    why="at rest at both ends, T = 15 s",
                ),
                Case(
                    "homework y(t)",
                    (0.0, -0.5, 5.0, -0.5, 15.0),
                    why="the same nonzero velocity at both ends",
                ),
            ),
            hidden=_hidden_cubic,
            properties=(Property("boundary conditions met", boundary_property(2)),),
            mistakes=MISTAKES,
            wrong=_cubic_wrong,
            picture=_fit_picture("1.2 cubic_coeffs"),
        ),
        FunctionQuestion(
            qid="1.3",
            title="quintic_coeffs",
            points=4,
            name="quintic_coeffs",
            signature="quintic_coeffs(x0, xdot0, xddot0, xf, xdotf, xddotf, T)",
            outputs=(Output("coefficients", COEFF_TOL),),
            reference=quintic_coeffs,
            exact=rational.quintic_coeffs,
            public=(
                Case(
                    "rest to rest, 0 -> 1 in 1 s",
                    (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0),
                    why="the famous [0, 0, 0, 10, -15, 6]",
                ),
                Case(
                    "moving start, 0 -> 2 in 2 s",
                    (0.0, 1.0, 0.0, 2.0, 0.0, 0.0, 2.0),
                    why="a start velocity, and T = 2 s: T^4 and T^5 differ from T",
                ),
                Case(
                    "accelerations at both ends",
                    (1.0, 0.0, 0.5, -1.0, 0.0, -0.5, 3.0),
                    why="nonzero accelerations, which a cubic could not meet",
                ),
            ),
            hidden=_hidden_quintic,
            properties=(Property("boundary conditions met", boundary_property(3)),),
            mistakes=(T_FOR_T, DECREASING_POWERS),
            wrong=_quintic_wrong,
            holds={VELOCITY_FACTORS: singular_system_solved(_quintic_rows_without_factors)},
            picture=_fit_picture("1.3 quintic_coeffs"),
        ),
    ),
)
