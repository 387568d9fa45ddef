"""Model of the time-scaling figure (chapter 6): one fixed path, a clock stretched to duration T.

The path is the homework trajectory of chapter 5. A duration ``T`` retimes it uniformly by
``k = T / 15``: the path is the same set of points, speed and turn rate shrink by ``1/k``.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from ...flatness import plan_unicycle
from ...timescaling import check_limits, retime
from .plots import trajectory_series

#: The homework trajectory's duration [s] and boundary poses (x, y, theta, V).
T0 = 15.0
START = (0.0, 0.0, -np.pi / 2, 0.5)
GOAL = (5.0, 5.0, -np.pi / 2, 0.5)
#: Time between the clock ticks drawn along the path [s].
TICK = 1.0


def homework_trajectory():
    """The chapter-5 trajectory, (0, 0) -> (5, 5) with V = 0.5 and theta = -pi/2 at both ends."""
    return plan_unicycle(START, GOAL, T0)


_BASE = homework_trajectory()
# The geometric path, sampled once: it is the same for every T, by construction.
_PATH = trajectory_series(_BASE, 401)


@cache
def _peaks():
    """The peaks at T0 (a stretch by k divides both by k): found when first drawn, not on import,
    which would load scipy's optimizer into every kernel that imports the figures."""
    return check_limits(_BASE, 1.0, 1.0)


def time_scaling_frame(T=15.0, v_max=0.5, omega_max=1.0, n=401) -> dict:
    """One frame: the fixed path, the retimed profiles V(t), omega(t) and the limit verdict.

    Parameters
    ----------
    T : float
        Duration [s] of the retimed trajectory, > 0.
    v_max : float
        Speed limit [m/s]; 0 cannot be met.
    omega_max : float
        Turn-rate limit [rad/s]; 0 cannot be met.
    n : int
        Samples of the profiles.

    Returns
    -------
    dict
        ``path`` (2, 401) x and y [m], the same arrays for every T; ``ticks`` (2, m): where the
        robot is at t = 0, 1, 2, ... s; ``t, V, omega`` (n,); ``k`` = T / 15; ``peak_V``,
        ``peak_omega``, ``t_peak_V``, ``t_peak_omega``; ``speed_ok``, ``turn_ok``, ``feasible``;
        ``k_needed`` (the stretch of the 15 s trajectory that just meets both limits; below 1
        when it could go faster) and ``T_needed`` = 15 k_needed [s]; ``message``.
    """
    if not T > 0:
        raise ValueError(f"`T` must be positive; got {T}")
    k = T / T0
    traj = retime(_BASE, k)
    s = trajectory_series(traj, n)
    ticks = trajectory_series(traj, t=np.arange(0.0, T + 1e-9, TICK))
    frame = {
        "path": np.array([_PATH["x"], _PATH["y"]]),
        "ticks": np.array([ticks["x"], ticks["y"]]),
        "t": s["t"],
        "V": s["V"],
        "omega": s["omega"],
        "T": float(T),
        "k": k,
        "v_max": float(v_max),
        "omega_max": float(omega_max),
        "message": "",
    }
    if not (v_max > 0 and omega_max > 0):
        zero = "V_max" if not v_max > 0 else "ω_max"
        frame.update(
            peak_V=float(s["V"].max()),
            peak_omega=float(np.abs(s["omega"]).max()),
            t_peak_V=np.nan,
            t_peak_omega=np.nan,
            speed_ok=v_max > 0 and s["V"].max() <= v_max,
            turn_ok=omega_max > 0 and np.abs(s["omega"]).max() <= omega_max,
            feasible=False,
            k_needed=np.inf,
            T_needed=np.inf,
            message=f"{zero} = 0 cannot be met by a robot that moves: no duration T is long "
            "enough. Raise the limit.",
        )
        return frame
    r = check_limits(traj, v_max, omega_max)
    # Shortest feasible duration: the larger of the two ratios (may be < 1: a speed-up).
    base = _peaks()
    k_needed = max(base.peak_V / v_max, base.peak_omega / omega_max)
    frame.update(
        peak_V=r.peak_V,
        peak_omega=r.peak_omega,
        t_peak_V=r.t_peak_V,
        t_peak_omega=r.t_peak_omega,
        speed_ok=r.speed_ok,
        turn_ok=r.turn_ok,
        feasible=r.feasible,
        k_needed=k_needed,
        T_needed=k_needed * T0,
    )
    return frame
