"""Exercise 1: a cubic by hand, then ``cubic_coeffs`` and ``quintic_coeffs``."""

from __future__ import annotations

import numpy as np

import trajgen as tg
from trajgen.polynomial import derivative_row

from ..check.compare import Tol
from ..authoring.spec import (
    Case,
    Exercise,
    FunctionQuestion,
    Item,
    Mistake,
    Output,
    Property,
    ValueQuestion,
)
from ..check.variants import DEFAULTS
from ._common import boundary_property, draw, polynomial_picture, singular_system_solved

#: The by-hand case without a student identifier. The chapter's worked example is x(0)=0,
#: xdot(0)=1, x(2)=4, xdot(2)=0; this one differs in every condition and has friendly numbers:
#: a = [1, -1, 2.5, -0.5]. With an identifier the numbers come from :mod:`autograder.check.variants`.
HAND = DEFAULTS["ex1"]

COEFF_TOL = Tol(rtol=1e-6, atol=1e-9)


def _cubic_without(missing: int):
    """``cubic_coeffs`` with the velocity row at t = T lacking the factor 2 (or 3)."""

    def wrong(x0, xdot0, xf, xdotf, T):
        velocity = derivative_row(4, T, 1)
        velocity[missing] /= missing  # [0, 1, 2T, 3T^2]: the factor n sits at index n
        rows = [derivative_row(4, 0.0, 0), derivative_row(4, 0.0, 1)]
        M = np.array([*rows, derivative_row(4, T, 0), velocity])
        return np.linalg.solve(M, np.array([x0, xdot0, xf, xdotf], dtype=float))

    return wrong


def _quintic_rows_without_factors(x0, xdot0, xddot0, xf, xdotf, xddotf, T):
    """The quintic's matrix with velocity rows [0, 1, t, t^2, t^3, t^4]: singular, so a solver
    returns huge values (or raises) that nonetheless satisfy it."""
    rows = []
    for t in (0.0, T):
        rows.append(derivative_row(6, t, 0))
        rows.append(np.array([0.0, *(t**p for p in range(5))]))
        rows.append(derivative_row(6, t, 2))
    return np.array(rows)


def _reversed(f):
    return lambda *args: np.asarray(f(*args))[::-1]


def _at_T1(f):
    return lambda *args: f(*args[:-1], 1.0)


def _swapped(f):
    return lambda *args: np.asarray(f(*args))[[0, 1, 3, 2]]


CUBIC_MISTAKES = (
    Mistake("a2-a3-swapped", _swapped(tg.cubic_coeffs)),
    Mistake("velocity-factors", _cubic_without(2)),
    Mistake("velocity-factors", _cubic_without(3)),
    Mistake("T-for-t", _at_T1(tg.cubic_coeffs)),
    Mistake("decreasing-powers", _reversed(tg.cubic_coeffs)),
)


def _hand_value(f):
    return lambda n: {"a_hand": f(n["x0"], n["xdot0"], n["xf"], n["xdotf"], n["T"])}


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
    questions=(
        ValueQuestion(
            qid="1.1",
            title="a cubic by hand",
            points=2,
            items=(
                Item(
                    "a_hand",
                    "the coefficients [a0, a1, a2, a3] for your numbers (the lesson's: x(0)=1, "
                    "xdot(0)=-1, x(2)=5, xdot(2)=3)",
                    lambda n: tg.cubic_coeffs(**n),
                    Tol(rtol=0.0, atol=1e-6),
                    elementwise=True,
                    labels=("a0", "a1", "a2", "a3"),
                ),
            ),
            mistakes=tuple(Mistake(m.key, _hand_value(m.wrong)) for m in CUBIC_MISTAKES),
            picture=_hand_picture,
        ),
        FunctionQuestion(
            qid="1.2",
            title="cubic_coeffs",
            points=4,
            name="cubic_coeffs",
            signature="cubic_coeffs(x0, xdot0, xf, xdotf, T)",
            outputs=(Output("coefficients", COEFF_TOL),),
            reference=tg.cubic_coeffs,
            public=(
                Case("chapter example", (0.0, 1.0, 4.0, 0.0, 2.0)),
                Case("homework x(t)", (0.0, 0.0, 5.0, 0.0, 15.0)),
                Case("homework y(t)", (0.0, -0.5, 5.0, -0.5, 15.0)),
            ),
            hidden=_hidden_cubic,
            properties=(Property("boundary conditions met", boundary_property(2)),),
            mistakes=CUBIC_MISTAKES,
            picture=_fit_picture("1.2 cubic_coeffs"),
        ),
        FunctionQuestion(
            qid="1.3",
            title="quintic_coeffs",
            points=4,
            name="quintic_coeffs",
            signature="quintic_coeffs(x0, xdot0, xddot0, xf, xdotf, xddotf, T)",
            outputs=(Output("coefficients", COEFF_TOL),),
            reference=tg.quintic_coeffs,
            public=(
                Case("rest to rest, 0 -> 1 in 1 s", (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0)),
                Case("moving start, 0 -> 2 in 2 s", (0.0, 1.0, 0.0, 2.0, 0.0, 0.0, 2.0)),
                Case("accelerations at both ends", (1.0, 0.0, 0.5, -1.0, 0.0, -0.5, 3.0)),
            ),
            hidden=_hidden_quintic,
            properties=(Property("boundary conditions met", boundary_property(3)),),
            mistakes=(
                Mistake(
                    "velocity-factors", holds=singular_system_solved(_quintic_rows_without_factors)
                ),
                Mistake("T-for-t", _at_T1(tg.quintic_coeffs)),
                Mistake("decreasing-powers", _reversed(tg.quintic_coeffs)),
            ),
            picture=_fit_picture("1.3 quintic_coeffs"),
        ),
    ),
)
