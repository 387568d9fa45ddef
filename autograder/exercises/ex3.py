"""Exercise 3: time scaling. Peak speed of the cubic timing law, the shortest T under a speed
limit, the stretch that makes the homework trajectory feasible and what it does to the peaks,
retiming coefficients."""

from __future__ import annotations

import math
from functools import cache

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
from ..check.compare import Tol, as_array, fmt
from ..check.misconceptions import Mistake
from ..check.variants import Numbers
from ..reporting.feedback_plot import Panel, Picture, Series
from ._common import DURATION_15, HOMEWORK_T, cubic, draw, poly_eval, polynomial_picture

check_limits = reference("check_limits")
min_duration_for_speed = reference("min_duration_for_speed")
plan_unicycle = reference("plan_unicycle")
required_stretch = reference("required_stretch")
retime = reference("retime")
retime_coeffs = reference("retime_coeffs")
straight_line_peak_speed = reference("straight_line_peak_speed")

# --- Named mistakes -----------------------------------------------------------------------------

_STRETCH_HINT = "Work out the stretch each limit needs on its own; the trajectory must meet both."
_CHAIN_HINT = "apply the chain rule to x(t'/k) that many times."

SPEED_ALONE = Mistake(
    "speed-alone",
    "stretch from the speed limit alone",
    "Your stretch meets the speed limit only, but for these numbers the turn-rate limit "
    "needs a larger one.",
    _STRETCH_HINT,
    may_coincide=True,  # where the speed limit binds, its stretch is the right one
)
TURN_ALONE = Mistake(
    "turn-alone",
    "stretch from the turn-rate limit alone",
    "Your stretch meets the turn-rate limit only, but for these numbers the speed limit "
    "needs a larger one.",
    _STRETCH_HINT,
    may_coincide=True,
)
VELOCITY_K2 = Mistake(
    "velocity-k2",
    "speed scaled by 1/k^2",
    "Your new peak speed was divided by k^2, the factor of a second derivative.",
    "Count how many time derivatives a speed is, and " + _CHAIN_HINT,
)
ACCELERATION_K = Mistake(
    "acceleration-k",
    "acceleration scaled by 1/k",
    "Your new peak acceleration was divided by k, the factor of a first derivative.",
    "Count how many time derivatives an acceleration is, and " + _CHAIN_HINT,
)
SPEED_SIGN = Mistake(
    "speed-sign",
    "negative peak speed",
    "Your peak speed is negative for a move backwards, but a speed is a magnitude.",
    "A move from 2 to -4 is as fast as the same move from -4 to 2.",
)
RETIME_MULTIPLIES = Mistake(
    "retime-multiplies",
    "coefficients multiplied by k^i",
    "Your retimed coefficients are multiplied by powers of k, which makes the clock run k "
    "times faster instead of slower.",
    "Substitute t'/k for t in a_i t^i and simplify.",
)


def _peak_speed_wrong(mistake, x0, xf, T):
    return [1.5 * (xf - x0) / T]  # SPEED_SIGN: no absolute value


def _retime_wrong(mistake, coeffs, k):
    return [np.asarray(coeffs, float) * float(k) ** np.arange(len(coeffs))]  # RETIME_MULTIPLIES


# --- The stretch of the homework trajectory (3.3), in numpy -------------------------------------

#: Samples over [0, T] for peaks, as the notebook's own sampling.
N_SAMPLES = 30001


def trajectory(n: dict):
    """Coefficients of the homework trajectory for exercise 3's numbers."""
    xg, yg = n["goal"]
    return cubic(0.0, 0.0, xg, 0.0, n["T"]), cubic(0.0, -0.5, yg, -0.5, n["T"])


def peaks(n: dict, samples: int = N_SAMPLES, span: float | None = None) -> dict:
    """Peak speed, peak |turn rate|, peak |acceleration| and the lowest speed, sampled over
    [0, T] (or over [0, ``span``])."""
    return dict(_peaks(tuple(n["goal"]), n["T"], samples, n["T"] if span is None else span))


@cache
def _peaks(goal, T, samples, span):
    P = np.polynomial.polynomial
    ax, ay = trajectory({"goal": goal, "T": T})
    t = np.linspace(0.0, span, samples)
    xd, yd = P.polyval(t, P.polyder(ax)), P.polyval(t, P.polyder(ay))
    xdd, ydd = P.polyval(t, P.polyder(ax, 2)), P.polyval(t, P.polyder(ay, 2))
    V2 = xd * xd + yd * yd
    V, omega = np.sqrt(V2), (xd * ydd - yd * xdd) / V2
    return (
        ("V", float(V.max())),
        ("omega", float(np.abs(omega).max())),
        ("A", float(np.hypot(xdd, ydd).max())),
        ("V_min", float(V.min())),
    )


def _stretched(p: dict, k: float, T: float, v_power: int = 1, a_power: int = 2) -> dict:
    return {
        "k_hw": k,
        "T_new": k * T,
        "V_peak_new": p["V"] / k**v_power,
        "A_peak_new": p["A"] / k**a_power,
    }


def _stretch(n: dict, mistake=None) -> list[dict]:
    """The answers of 3.3 for numbers ``n``, or the versions ``mistake`` leads to."""
    if mistake is DURATION_15:  # sampled over [0, 15] or over [0, T], then T_new = 15 k
        return [_stretch_over(n, span, HOMEWORK_T) for span in (HOMEWORK_T, n["T"])]
    p = peaks(n)
    kv, kw = p["V"] / n["V_max"], p["omega"] / n["omega_max"]
    k = max(1.0, kv, kw)
    if mistake is SPEED_ALONE:
        return [_stretched(p, max(1.0, kv), n["T"])]
    if mistake is TURN_ALONE:
        return [_stretched(p, max(1.0, kw), n["T"])]
    if mistake is VELOCITY_K2:
        return [_stretched(p, k, n["T"], v_power=2)]
    if mistake is ACCELERATION_K:
        return [_stretched(p, k, n["T"], a_power=1)]
    return [_stretched(p, k, n["T"])]


def _stretch_over(n: dict, span: float, T: float) -> dict:
    """The answers of 3.3 from peaks sampled over [0, ``span``] and the duration ``T``."""
    p = peaks(n, span=span)
    return _stretched(p, max(1.0, p["V"] / n["V_max"], p["omega"] / n["omega_max"]), T)


# --- The by-hand numbers ------------------------------------------------------------------------

_GOALS = ((5, 5), (4, 6), (6, 4), (6, 6), (3, 5), (5, 3), (4, 4), (6, 5), (5, 6), (4, 5), (5, 4))


def _build(picked) -> dict:
    goal, T, v_max, w_max = picked
    return {
        "goal": [float(goal[0]), float(goal[1])],
        "T": float(T),
        "V_max": v_max,
        "omega_max": w_max,
    }


def _friendly(n: dict) -> bool:
    """Both limits broken, one clearly worse, and the speed well away from 0."""
    p = peaks(n, samples=2001)
    kv, kw = p["V"] / n["V_max"], p["omega"] / n["omega_max"]
    return not (min(kv, kw) < 1.05 or abs(kv / kw - 1) < 0.05 or p["V_min"] < 0.15)


def _num(v) -> str:
    return f"{v:g}"


def _describe(n: dict) -> list[str]:
    xg, yg = n["goal"]
    return [
        f"question 3.3: the homework trajectory from (0, 0) to ({_num(xg)}, {_num(yg)}) in "
        f"T = {_num(n['T'])} s (V = 0.5 m/s, heading -pi/2 at both ends);",
        f"              limits V_max = {_num(n['V_max'])} m/s, omega_max = "
        f"{_num(n['omega_max'])} rad/s",
    ]


NUMBERS = Numbers(
    default={"goal": [5.0, 5.0], "T": 15.0, "V_max": 0.5, "omega_max": 1.0},
    choices=[
        _GOALS,
        (10, 12, 15, 16, 18, 20, 24, 25, 30),  # T
        (0.3, 0.4, 0.5, 0.6, 0.7, 0.8),  # V_max
        (0.4, 0.5, 0.6, 0.7, 0.8, 1.0, 1.2, 1.5),  # omega_max
    ],
    build=_build,
    describe=_describe,
    acceptable=_friendly,
)


# --- The same from the reference (grader and tests), cases, properties and pictures -------------


def homework(n):
    """Exercise 3's homework trajectory: (0, 0) to the goal, V = 0.5, heading -pi/2 at both ends."""
    xg, yg = n["goal"]
    return plan_unicycle((0.0, 0.0, -math.pi / 2, 0.5), (xg, yg, -math.pi / 2, 0.5), n["T"])


def _peak_acceleration(traj) -> float:
    """Largest |(xdd, ydd)|: the acceleration of a cubic is linear in t, so it peaks at an end."""
    return float(np.linalg.norm(traj.flat(np.array([0.0, traj.T]), 2), axis=1).max())


def _stretch_reference(n: dict) -> dict:
    traj = homework(n)
    k = required_stretch(traj, n["V_max"], n["omega_max"])
    slow = retime(traj, k)
    return {
        "k_hw": k,
        "T_new": k * n["T"],
        "V_peak_new": check_limits(slow, n["V_max"], n["omega_max"]).peak_V,
        "A_peak_new": _peak_acceleration(slow),
    }


REF_PEAK_SRC = """
def peak_speed(x0, xf, T):
    return 1.5 * abs(xf - x0) / T
"""

EXACT = Tol(rtol=1e-9, atol=1e-12)


def _hidden_peak(rng):
    cases = []
    for i in range(6):
        x0, xf = draw(rng, -10, 10), draw(rng, -10, 10)
        cases.append(Case(f"hidden {i + 1}", (x0, xf if xf != x0 else x0 + 1.0, draw(rng, 1, 20))))
    return cases


def _hidden_duration(rng):
    cases = []
    for i in range(6):
        x0, xf = draw(rng, -10, 10), draw(rng, -10, 10)
        cases.append(Case(f"hidden {i + 1}", (x0, xf if xf != x0 else x0 + 1.0, draw(rng, 0.1, 3))))
    return cases


def _limit_property(case, got):
    """The cubic law over the returned T must keep the speed within v_max."""
    x0, xf, v_max = case.args
    T, problem = as_array(got)
    if T is None:
        return False, problem
    if T.size != 1 or not np.isfinite(T).all() or float(T.ravel()[0]) <= 0:
        return False, f"expected one positive duration; got {fmt(got)}"
    peak = straight_line_peak_speed(x0, xf, float(T.ravel()[0]))
    if peak > v_max * (1 + 1e-6):
        return (
            False,
            f"over T = {fmt(float(T.ravel()[0]))} s the peak speed is {fmt(peak)} > "
            f"v_max = {fmt(v_max)}",
        )
    return True, "the speed limit holds"


def _hidden_retime(rng):
    cases = []
    for i in range(6):
        n = int(rng.integers(2, 7))
        coeffs = [draw(rng, -3, 3) for _ in range(n)]
        cases.append(Case(f"hidden {i + 1}", (coeffs, draw(rng, 0.5, 3)), array_args=(0,)))
    return cases


def _retimed(case, got):
    coeffs, k = np.asarray(case.args[0], float), float(case.args[1])
    arr, problem = as_array(got)
    if arr is None:
        return None, problem
    if arr.shape != coeffs.shape or not np.all(np.isfinite(arr)):
        return None, f"expected {len(coeffs)} finite coefficients; got {fmt(got)}"
    return (coeffs, k, arr), ""


_TIMES = np.linspace(0.0, 1.0, 5)


def _path_property(case, got):
    data, problem = _retimed(case, got)
    if data is None:
        return False, problem
    coeffs, k, new = data
    old, now = poly_eval(coeffs, _TIMES), poly_eval(new, k * _TIMES)
    bad = np.abs(now - old) > 1e-9 * (1 + np.abs(old))
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        return False, (
            f"the retimed polynomial at t' = k t = {fmt(k * _TIMES[i])} is {fmt(now[i])}, but the "
            f"original at t = {fmt(_TIMES[i])} is {fmt(old[i])}: the path moved"
        )
    return True, "p_new(k t) = p(t): same path"


def _velocity_property(case, got):
    data, problem = _retimed(case, got)
    if data is None:
        return False, problem
    coeffs, k, new = data
    old, now = poly_eval(coeffs, _TIMES, 1) / k, poly_eval(new, k * _TIMES, 1)
    bad = np.abs(now - old) > 1e-9 * (1 + np.abs(old))
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        return (
            False,
            f"velocity at t' = {fmt(k * _TIMES[i])} is {fmt(now[i])}, expected {fmt(old[i])} "
            "(1/k of the original)",
        )
    return True, "velocities scale by 1/k"


def _stretch_picture(n, values):
    """Speed and turn rate of the homework trajectory stretched by the student's k, against the
    limits (the right k is not shown)."""
    k = values.get("k_hw")
    if not isinstance(k, int | float) or not math.isfinite(k) or k <= 0:
        return None
    slow = retime(homework(n), float(k))
    t = np.linspace(0.0, slow.T, 401)
    s = slow.evaluate(t)
    panels = []
    for name, y, limit in (
        ("speed V [m/s]", s.V, n["V_max"]),
        ("turn rate |omega| [rad/s]", np.abs(s.omega), n["omega_max"]),
    ):
        panels.append(
            Panel(
                "t' [s]",
                name,
                [
                    Series(t, y, f"stretched by your k = {fmt(k, 5)}"),
                    Series(t[[0, -1]], [limit, limit], "limit", "limit"),
                ],
                title=name.split(" [")[0],
            )
        )
    note = ""
    T_new = values.get("T_new")
    if isinstance(T_new, int | float) and not math.isclose(T_new, k * n["T"], rel_tol=1e-3):
        note = (
            f"your T_new = {fmt(T_new, 5)} s, but your k_hw times your T = {fmt(n['T'], 5)} s "
            f"is {fmt(k * n['T'], 5)} s"
        )
    return Picture("3.3 your stretch: the homework trajectory against the limits", panels, note)


def _retime_picture(case, got, expected):
    coeffs, k = np.asarray(case.args[0], float), float(case.args[1])
    return polynomial_picture(
        f"3.4 retime_coeffs, {case.label}: your p_new(t') against the reference",
        got,
        expected[0],
        k,
        [(0.0, float(coeffs[0]), float(coeffs[1]) / k)],
        t_label="t' = k t [s]",
    )


EXERCISE = Exercise(
    key="ex3",
    title="Exercise 3: time scaling",
    filename="ex3_timescaling.ipynb",
    numbers=NUMBERS,
    questions=(
        FunctionQuestion(
            qid="3.1",
            title="peak_speed of the cubic timing law",
            points=2,
            name="peak_speed",
            signature="peak_speed(x0, xf, T)",
            outputs=(Output("peak speed", EXACT),),
            reference=straight_line_peak_speed,
            exact=rational.peak_speed,
            public=(
                Case("unit move in 1 s", (0.0, 1.0, 1.0), why="the peak is 1.5 times the average"),
                Case(
                    "backwards, 6 m in 3 s", (2.0, -4.0, 3.0), why="xf < x0: a speed is still >= 0"
                ),
                Case("homework x, 5 m in 15 s", (0.0, 5.0, 15.0), why="the homework's x(t)"),
            ),
            hidden=_hidden_peak,
            mistakes=(SPEED_SIGN,),
            wrong=_peak_speed_wrong,
        ),
        FunctionQuestion(
            qid="3.2",
            title="min_duration under a speed limit",
            points=2,
            name="min_duration",
            signature="min_duration(x0, xf, v_max)",
            outputs=(Output("T", EXACT),),
            reference=lambda x0, xf, v_max: min_duration_for_speed(xf - x0, v_max),
            exact=rational.min_duration,
            public=(
                Case("homework x at 0.5 m/s", (0.0, 5.0, 0.5), why="the homework's x and V_max"),
                Case("backwards at 2 m/s", (1.0, -2.0, 2.0), why="xf < x0: a duration is > 0"),
            ),
            hidden=_hidden_duration,
            properties=(Property("speed limit respected", _limit_property),),
            isolate={"peak_speed": REF_PEAK_SRC},
        ),
        ValueQuestion(
            qid="3.3",
            title="stretching the homework trajectory",
            points=3,
            items=(
                Item(
                    "k_hw",
                    "smallest stretch k >= 1 meeting V <= V_max and |omega| <= omega_max",
                    Tol(rtol=1e-3, atol=0.0),
                ),
                Item(
                    "T_new",
                    "the new duration k * T [s]",
                    Tol(rtol=1e-3, atol=0.0),
                ),
                Item(
                    "V_peak_new",
                    "the peak speed of the stretched trajectory [m/s]",
                    Tol(rtol=1e-3, atol=0.0),
                ),
                Item(
                    "A_peak_new",
                    "the peak acceleration |(xdd, ydd)| of the stretched trajectory [m/s^2]",
                    Tol(rtol=1e-3, atol=0.0),
                ),
            ),
            answers=_stretch,
            mistakes=(SPEED_ALONE, TURN_ALONE, VELOCITY_K2, ACCELERATION_K, DURATION_15),
            reference=_stretch_reference,
            picture=_stretch_picture,
            # 30,001 samples: a Python loop over them takes seconds to tens of seconds here.
            time_factor=4.0,
        ),
        FunctionQuestion(
            qid="3.4",
            title="retime_coeffs",
            points=3,
            name="retime_coeffs",
            signature="retime_coeffs(coeffs, k)",
            outputs=(Output("coefficients", EXACT),),
            reference=retime_coeffs,
            exact=rational.retime_coeffs,
            public=(
                Case(
                    "chapter cubic, k = 2",
                    ([0.0, 1.0, 2.0, -0.75], 2.0),
                    array_args=(0,),
                    why="the chapter's cubic, twice as slow",
                ),
                Case(
                    "homework x, k = 1.8",
                    ([0.0, 0.0, 1 / 15, -2 / 675], 1.8),
                    array_args=(0,),
                    why="the homework's x(t) and about its stretch",
                ),
                Case(
                    "quintic, k = 0.5",
                    ([0.0, 0.0, 0.0, 10.0, -15.0, 6.0], 0.5),
                    array_args=(0,),
                    why="k < 1 speeds the clock up; six coefficients",
                ),
            ),
            hidden=_hidden_retime,
            properties=(
                Property("path unchanged", _path_property),
                Property("velocity scaled by 1/k", _velocity_property),
            ),
            mistakes=(RETIME_MULTIPLIES,),
            wrong=_retime_wrong,
            picture=_retime_picture,
        ),
    ),
)
