"""Exercise 9 (the authoring guide's example): a rest-to-rest move and the speed limit.

Two questions: 9.1 by hand (the peak speed for the student's own numbers) and 9.2 a function
(the shortest duration under a speed limit), one hidden-case generator and one named mistake.
"""

from __future__ import annotations

import numpy as np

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
from ..check.compare import Tol, as_array, fmt
from ..check.misconceptions import Mistake
from ..check.variants import Numbers
from ..reporting.feedback_plot import Panel, Picture, Series
from ._common import draw

min_duration_for_speed = reference("min_duration_for_speed")

# --- The named mistake, and the one computation that makes it ---------------------------------

AVERAGE_SPEED = Mistake(
    "average-speed",
    "average speed for the peak",
    "Your peak speed is the average speed d / T, but the cubic timing law moves 1.5 times "
    "faster than that at its middle.",
    "Differentiate s(t) = 3 (t/T)^2 - 2 (t/T)^3 and evaluate it at t = T/2.",
)


def peak_factor(mistake=None) -> float:
    """Peak speed of the cubic timing law over its average speed (1 with the mistake made)."""
    return 1.0 if mistake is AVERAGE_SPEED else 1.5


def _by_hand(n: dict, mistake=None) -> list[dict]:
    return [{"v_peak": peak_factor(mistake) * n["d"] / n["T"]}]


def _duration_wrong(mistake, d, v_max):
    return [peak_factor(mistake) * d / v_max]


# --- The by-hand numbers ------------------------------------------------------------------------

NUMBERS = Numbers(
    default={"d": 6.0, "T": 4.0},
    choices=[(2, 3, 4, 5, 6, 8), (2, 4, 5, 8, 10)],
    build=lambda picked: {"d": float(picked[0]), "T": float(picked[1])},
    describe=lambda n: [f"question 9.1: a move of d = {n['d']:g} m in T = {n['T']:g} s"],
)

# --- Cases, a property and a picture (grader only) ----------------------------------------------


def _hidden(rng):
    return [Case(f"hidden {i + 1}", (draw(rng, 0.5, 10), draw(rng, 0.2, 3))) for i in range(5)]


def _within_limit(case, got):
    d, v_max = case.args
    T, problem = as_array(got)
    if T is None or T.size != 1 or not np.isfinite(T).all() or float(T.ravel()[0]) <= 0:
        return False, problem or f"expected one positive duration; got {fmt(got)}"
    peak = 1.5 * d / float(T.ravel()[0])
    if peak > v_max * (1 + 1e-9):
        return False, f"over T = {fmt(got)} s the peak speed is {fmt(peak)} > v_max = {fmt(v_max)}"
    return True, "the speed limit holds"


def _speed_picture(case, got, expected):
    """The speed over the student's T against the limit (and over the reference T)."""
    d, v_max = case.args
    T, _ = as_array(got)
    if T is None or T.size != 1 or not np.isfinite(T).all() or float(T.ravel()[0]) <= 0:
        return None
    series = []
    for label, role, duration in (
        ("yours", "student", float(T.ravel()[0])),
        ("reference", "reference", expected[0]),
    ):
        t = np.linspace(0.0, duration, 101)
        series.append(Series(t, 6 * d * t * (duration - t) / duration**3, label, role))
    series.append(
        Series(np.array([0.0, max(s.x[-1] for s in series)]), [v_max] * 2, "limit", "limit")
    )
    return Picture(
        f"9.2 travel_time, {case.label}: your speed", [Panel("t [s]", "speed [m/s]", series)]
    )


EXERCISE = Exercise(
    key="ex9",
    title="Exercise 9: a rest-to-rest move under a speed limit",
    filename="ex9_speed_limit.ipynb",
    numbers=NUMBERS,
    questions=(
        ValueQuestion(
            qid="9.1",
            title="the peak speed by hand",
            points=2,
            items=(Item("v_peak", "the peak speed [m/s] for your numbers", Tol(1e-6, 1e-9)),),
            answers=_by_hand,
            mistakes=(AVERAGE_SPEED,),
            reference=lambda n: {
                "v_peak": reference("straight_line_peak_speed")(0, n["d"], n["T"])
            },
        ),
        FunctionQuestion(
            qid="9.2",
            title="travel_time under a speed limit",
            points=3,
            name="travel_time",
            signature="travel_time(d, v_max)",
            outputs=(Output("T", Tol(1e-9, 1e-12)),),
            reference=min_duration_for_speed,
            public=(Case("6 m at 1.5 m/s", (6.0, 1.5)), Case("1 m at 0.25 m/s", (1.0, 0.25))),
            hidden=_hidden,
            properties=(Property("speed limit respected", _within_limit),),
            mistakes=(AVERAGE_SPEED,),
            wrong=_duration_wrong,
            picture=_speed_picture,
        ),
    ),
)
