"""Minimum snap through many waypoints: the banded solver against scipy's spline, and the dense
teaching version for small N. Both sides solve the same random problem end to end."""

from __future__ import annotations

import time

import numpy as np
from scipy.interpolate import make_interp_spline

from trajgen import min_derivative_trajectory

ORDER = 4


def problem(n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    durations = rng.uniform(0.5, 2.0, n)
    waypoints = np.cumsum(rng.normal(size=(n + 1, 2)), axis=0)
    return waypoints, durations


def scipy_spline(waypoints, durations):
    knots = np.concatenate([[0.0], np.cumsum(durations)])
    clamped = [(k, np.zeros(waypoints.shape[1])) for k in range(1, ORDER)]
    return make_interp_spline(knots, waypoints, k=2 * ORDER - 1, bc_type=(clamped, clamped))


def best_of(fn, repeat: int) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def run() -> list[dict]:
    rows, ours_t = [], {}
    for n in (10, 100, 1_000, 10_000, 100_000):
        w, h = problem(n)
        repeat = 5  # best of five: the first call also pays for fresh memory
        t_ours, pp = best_of(lambda w=w, h=h: min_derivative_trajectory(w, h, order=ORDER), repeat)
        t_ref, sp = best_of(lambda w=w, h=h: scipy_spline(w, h), repeat)
        ours_t[n] = t_ours
        t = np.linspace(0, float(np.sum(h)), 2001)
        ref = sp(t)
        err = float(np.max(np.abs(pp(t) - ref)) / np.max(np.abs(ref)))
        rows.append(
            {
                "group": "min-snap",
                "what": f"N = {n:,} segments (banded), max rel. diff {err:.1e}",
                "value": f"{t_ours * 1e3:.2f} ms",
                "baseline": f"make_interp_spline(k=7): {t_ref * 1e3:.2f} ms",
                "ratio": t_ref / t_ours,
                "target": "within 3x of scipy (speed-up >= 0.33), agree to 1e-8"
                if n >= 1000
                else "agree to 1e-8",
                "met": err <= 1e-8 and (n < 1000 or t_ours <= 3 * t_ref),
            }
        )
    for n in (10, 100, 300):
        w, h = problem(n)
        t_dense, pd = best_of(lambda w=w, h=h: min_derivative_trajectory(w, h, ORDER, "dense"), 2)
        t_band, pb = best_of(lambda w=w, h=h: min_derivative_trajectory(w, h, ORDER), 3)
        t = np.linspace(0, float(np.sum(h)), 501)
        err = float(np.max(np.abs(pd(t) - pb(t))) / np.max(np.abs(pb(t))))
        rows.append(
            {
                "group": "min-snap",
                "what": f"N = {n} dense KKT (teaching) vs banded, max rel. diff {err:.1e}",
                "value": f"banded {t_band * 1e3:.2f} ms",
                "baseline": f"dense: {t_dense * 1e3:.1f} ms",
                "ratio": t_dense / t_band,
                "target": "agree to 1e-8",
                "met": err <= 1e-8,
            }
        )
    slope = np.log(ours_t[100_000] / ours_t[1_000]) / np.log(100)
    rows.append(
        {
            "group": "min-snap",
            "what": "growth exponent of the banded solver, N = 1,000 -> 100,000",
            "value": f"{slope:.2f}",
            "baseline": "linear = 1.00",
            "ratio": None,
            "target": "<= 1.2",
            "met": slope <= 1.2,
        }
    )
    return rows
