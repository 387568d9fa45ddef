"""Exercise 3: time scaling. Peak speed of the cubic timing law, the shortest T under a speed
limit, the stretch that makes the homework trajectory feasible, retiming coefficients."""

from __future__ import annotations

import numpy as np

import trajgen as tg

from ..compare import Tol, as_array, fmt
from ..spec import Case, Exercise, FunctionQuestion, Item, Output, Property, ValueQuestion
from ._common import draw
from .ex2 import homework

#: Limits of the homework robot.
V_MAX = 0.5
OMEGA_MAX = 1.0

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


def _stretch():
    return tg.required_stretch(homework(), V_MAX, OMEGA_MAX)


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
                    "smallest stretch k >= 1 meeting V <= 0.5 m/s and |omega| <= 1 rad/s",
                    _stretch,
                    Tol(rtol=1e-3, atol=0.0),
                ),
                Item(
                    "T_new",
                    "the new duration k * 15 [s]",
                    lambda: _stretch() * 15.0,
                    Tol(rtol=1e-3, atol=0.0),
                ),
            ),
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
        ),
    ),
)
