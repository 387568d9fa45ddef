"""Exercise 1: a cubic by hand, then ``cubic_coeffs`` and ``quintic_coeffs``."""

from __future__ import annotations

import trajgen as tg

from ..compare import Tol
from ..spec import Case, Exercise, FunctionQuestion, Item, Output, Property, ValueQuestion
from ._common import boundary_property, draw

#: The by-hand case. The chapter's worked example is x(0)=0, xdot(0)=1, x(2)=4, xdot(2)=0;
#: this one differs in every condition and has friendly numbers: a = [1, -1, 2.5, -0.5].
HAND = {"x0": 1.0, "xdot0": -1.0, "xf": 5.0, "xdotf": 3.0, "T": 2.0}

COEFF_TOL = Tol(rtol=1e-6, atol=1e-9)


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
                    "the coefficients [a0, a1, a2, a3] for x(0)=1, xdot(0)=-1, x(2)=5, xdot(2)=3",
                    lambda: tg.cubic_coeffs(**HAND),
                    Tol(rtol=0.0, atol=1e-6),
                    elementwise=True,
                    labels=("a0", "a1", "a2", "a3"),
                ),
            ),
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
        ),
    ),
)
