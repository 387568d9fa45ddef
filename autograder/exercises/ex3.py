"""Exercise 3: time scaling. Peak speed of the cubic timing law, the shortest T under a speed
limit, the stretch that makes the homework trajectory feasible and what it does to the peaks,
retiming coefficients."""

from __future__ import annotations

import math
from functools import cache

import numpy as np

import trajgen as tg

from ..check.compare import Tol, as_array, fmt
from ..reporting.feedback_plot import Panel, Picture, Series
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
from ._common import draw, polynomial_picture

#: Limits of the homework robot without a student identifier (with one, see
#: :mod:`autograder.check.variants`).
V_MAX = DEFAULTS["ex3"]["V_max"]
OMEGA_MAX = DEFAULTS["ex3"]["omega_max"]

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
    peak = tg.straight_line_peak_speed(x0, xf, float(T.ravel()[0]))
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
    old, now = tg.poly_eval(coeffs, _TIMES), tg.poly_eval(new, k * _TIMES)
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
    old, now = tg.poly_eval(coeffs, _TIMES, 1) / k, tg.poly_eval(new, k * _TIMES, 1)
    bad = np.abs(now - old) > 1e-9 * (1 + np.abs(old))
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        return (
            False,
            f"velocity at t' = {fmt(k * _TIMES[i])} is {fmt(now[i])}, expected {fmt(old[i])} "
            "(1/k of the original)",
        )
    return True, "velocities scale by 1/k"


def homework(n) -> tg.UnicycleTrajectory:
    """Exercise 3's homework trajectory: (0, 0) to the goal, V = 0.5, heading -pi/2 at both ends."""
    xg, yg = n["goal"]
    return tg.plan_unicycle((0.0, 0.0, -math.pi / 2, 0.5), (xg, yg, -math.pi / 2, 0.5), n["T"])


def _peak_acceleration(traj) -> float:
    """Largest |(xdd, ydd)|: the acceleration of a cubic is linear in t, so it peaks at an end."""
    return float(np.linalg.norm(traj.flat(np.array([0.0, traj.T]), 2), axis=1).max())


@cache
def _limits(goal, T, v_max, omega_max):
    traj = homework({"goal": goal, "T": T})
    r = tg.check_limits(traj, v_max, omega_max)
    return r.peak_V / v_max, r.peak_omega / omega_max


def _key(n):
    return tuple(n["goal"]), n["T"], n["V_max"], n["omega_max"]


def _stretch(n):
    return tg.required_stretch(homework(n), n["V_max"], n["omega_max"])


def _stretched(n, k, v_power=1, a_power=2):
    """The four answers of 3.3 for stretch ``k``; the powers say how the peaks were scaled."""
    traj = homework(n)
    slow = tg.retime(traj, k)
    peak_V = tg.check_limits(traj, n["V_max"], n["omega_max"]).peak_V
    A = _peak_acceleration(traj)
    return {
        "k_hw": k,
        "T_new": slow.T,
        "V_peak_new": tg.check_limits(slow, n["V_max"], n["omega_max"]).peak_V
        if v_power == 1
        else peak_V / k**v_power,
        "A_peak_new": _peak_acceleration(slow) if a_power == 2 else A / k**a_power,
    }


def _stretch_wrong(kind):
    def wrong(n):
        kv, kw = _limits(*_key(n))
        if kind == "speed-alone":
            return _stretched(n, max(1.0, kv))
        if kind == "turn-alone":
            return _stretched(n, max(1.0, kw))
        k = _stretch(n)
        return _stretched(n, k, v_power=2) if kind == "velocity-k2" else _stretched(n, k, a_power=1)

    return wrong


def _stretch_picture(n, values):
    """Speed and turn rate of the homework trajectory stretched by the student's k, against the
    limits (the right k is not shown)."""
    k = values.get("k_hw")
    if not isinstance(k, int | float) or not math.isfinite(k) or k <= 0:
        return None
    slow = tg.retime(homework(n), float(k))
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
    return Picture("3.3 your stretch: the homework trajectory against the limits", panels)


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
    questions=(
        FunctionQuestion(
            qid="3.1",
            title="peak_speed of the cubic timing law",
            points=2,
            name="peak_speed",
            signature="peak_speed(x0, xf, T)",
            outputs=(Output("peak speed", EXACT),),
            reference=tg.straight_line_peak_speed,
            public=(
                Case("unit move in 1 s", (0.0, 1.0, 1.0)),
                Case("backwards, 6 m in 3 s", (2.0, -4.0, 3.0)),
                Case("homework x, 5 m in 15 s", (0.0, 5.0, 15.0)),
            ),
            hidden=_hidden_peak,
            mistakes=(Mistake("speed-sign", lambda x0, xf, T: 1.5 * (xf - x0) / T),),
        ),
        FunctionQuestion(
            qid="3.2",
            title="min_duration under a speed limit",
            points=2,
            name="min_duration",
            signature="min_duration(x0, xf, v_max)",
            outputs=(Output("T", EXACT),),
            reference=lambda x0, xf, v_max: tg.min_duration_for_speed(xf - x0, v_max),
            public=(
                Case("homework x at 0.5 m/s", (0.0, 5.0, 0.5)),
                Case("backwards at 2 m/s", (1.0, -2.0, 2.0)),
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
                    _stretch,
                    Tol(rtol=1e-3, atol=0.0),
                ),
                Item(
                    "T_new",
                    "the new duration k * T [s]",
                    lambda n: _stretch(n) * n["T"],
                    Tol(rtol=1e-3, atol=0.0),
                ),
                Item(
                    "V_peak_new",
                    "the peak speed of the stretched trajectory [m/s]",
                    lambda n: _stretched(n, _stretch(n))["V_peak_new"],
                    Tol(rtol=1e-3, atol=0.0),
                ),
                Item(
                    "A_peak_new",
                    "the peak acceleration |(xdd, ydd)| of the stretched trajectory [m/s^2]",
                    lambda n: _stretched(n, _stretch(n))["A_peak_new"],
                    Tol(rtol=1e-3, atol=0.0),
                ),
            ),
            mistakes=tuple(
                Mistake(k, _stretch_wrong(k))
                for k in ("speed-alone", "turn-alone", "velocity-k2", "acceleration-k")
            ),
            picture=_stretch_picture,
        ),
        FunctionQuestion(
            qid="3.4",
            title="retime_coeffs",
            points=3,
            name="retime_coeffs",
            signature="retime_coeffs(coeffs, k)",
            outputs=(Output("coefficients", EXACT),),
            reference=tg.retime_coeffs,
            public=(
                Case("chapter cubic, k = 2", ([0.0, 1.0, 2.0, -0.75], 2.0), array_args=(0,)),
                Case("homework x, k = 1.8", ([0.0, 0.0, 1 / 15, -2 / 675], 1.8), array_args=(0,)),
                Case("quintic, k = 0.5", ([0.0, 0.0, 0.0, 10.0, -15.0, 6.0], 0.5), array_args=(0,)),
            ),
            hidden=_hidden_retime,
            properties=(
                Property("path unchanged", _path_property),
                Property("velocity scaled by 1/k", _velocity_property),
            ),
            mistakes=(
                Mistake(
                    "retime-multiplies",
                    lambda c, k: np.asarray(c, float) * float(k) ** np.arange(len(c)),
                ),
            ),
            picture=_retime_picture,
        ),
    ),
)
