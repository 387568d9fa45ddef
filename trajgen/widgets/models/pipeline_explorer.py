"""Model of the pipeline explorer (chapter 5): the homework spec with its end speed, heading and T.

The recipe of the chapter, run on every slider move: robot boundary conditions (the same speed
and heading at both ends) -> flat conditions -> two cubics -> heading, speed and turn rate.
"""

from __future__ import annotations

import numpy as np

from ..._extrema import first_max, first_min
from ...flatness import FlatnessSingularity, plan_unicycle
from ...timescaling import check_limits
from .plots import break_wraps, trajectory_series

#: The homework's fixed end positions [m].
START, GOAL = (0.0, 0.0), (5.0, 5.0)
#: The limits chapter 6 enforces, drawn for reference: speed [m/s] and turn rate [rad/s].
V_MAX, OMEGA_MAX = 0.5, 1.0
#: Below this horizon [s] the cubics' accelerations are so large that the plot says no.
T_MIN = 0.5
#: A dip of the speed below this fraction of the end speed counts as a hairpin (a near-stop).
HAIRPIN = 0.05


def _empty(message: str) -> dict:
    e = np.array([])
    return {
        "series": {k: e for k in ("t", "x", "y", "V", "omega", "theta_t", "theta")},
        "ends": None,
        "mid": None,
        "peaks": None,
        "coeffs": None,
        "T": None,
        "message": message,
        "note": "",
    }


def pipeline_explorer_frame(V=0.5, theta_deg=-90.0, T=15.0, n=401) -> dict:
    """One frame: the trajectory from (0, 0) to (5, 5) with speed ``V`` and heading at both ends.

    Parameters
    ----------
    V : float
        Speed at both ends [m/s], >= 0.
    theta_deg : float
        Heading at both ends [deg] (the homework has -90).
    T : float
        Duration [s].
    n : int
        Samples on [0, T].

    Returns
    -------
    dict
        ``series`` (``t, x, y, V, omega`` and ``theta_t, theta`` with NaN at wraps; arrays),
        ``ends`` (2 x (x, y, theta [rad])), ``coeffs`` ((4,) x and y coefficients, increasing
        powers), ``mid`` (``t, x, y, V, theta, omega`` at T/2; NaN where undefined), ``peaks``
        (``V, t_V, omega, t_omega``: peak V and peak |omega| with their times), ``T``,
        ``message`` (why part of the figure is undefined; empty when all is well) and ``note``.
    """
    if not T >= T_MIN:
        return _empty(
            f"T = {T:g} s is too short: choose at least {T_MIN:g} s. As T -> 0 the robot must "
            "cover 7.1 m in no time and the accelerations blow up."
        )
    theta = np.radians(theta_deg)
    traj = plan_unicycle((*START, theta, V), (*GOAL, theta, V), T)
    s = trajectory_series(traj, n)
    theta_t, theta_b = break_wraps(s["t"], s["theta"])
    frame = {
        "series": {
            "t": s["t"],
            "x": s["x"],
            "y": s["y"],
            "V": s["V"],
            "omega": s["omega"],
            "theta_t": theta_t,
            "theta": theta_b,
        },
        "ends": np.array([[*START, theta], [*GOAL, theta]]),
        "coeffs": (traj.ax.copy(), traj.ay.copy()),
        "T": float(T),
        "message": "",
        "note": "",
    }
    mid = trajectory_series(traj, t=[T / 2])
    frame["mid"] = {
        "t": T / 2,
        "x": float(mid["x"][0]),
        "y": float(mid["y"][0]),
        "V": float(mid["V"][0]),
        "theta": float(mid["theta"][0]),
        "omega": float(mid["omega"][0]),
    }
    try:
        r = check_limits(traj, V_MAX, OMEGA_MAX)
        frame["peaks"] = {
            "V": r.peak_V,
            "t_V": r.t_peak_V,
            "omega": r.peak_omega,
            "t_omega": r.t_peak_omega,
        }
    except FlatnessSingularity:
        # The speed touches zero somewhere: peaks of what is defined, from the samples.
        w = np.abs(s["omega"])
        iv, iw = first_max(s["V"]), first_max(w) if np.any(np.isfinite(w)) else 0
        frame["peaks"] = {
            "V": float(s["V"][iv]),
            "t_V": float(s["t"][iv]),
            "omega": float(w[iw]) if np.isfinite(w[iw]) else np.nan,
            "t_omega": float(s["t"][iw]),
        }
    # Where the speed is smallest, on a grid fine enough to catch a hairpin between samples.
    dense = trajectory_series(traj, 4001)
    i_min = first_min(dense["V"])  # the homework is symmetric: slowest twice, the first
    v_min, t_min = float(dense["V"][i_min]), float(dense["t"][i_min])
    if V == 0:
        frame["message"] = (
            "V = 0 at both ends: the robot starts and finishes standing still, where its "
            "heading atan2(0, 0) and its turn rate (a division by V² = 0) are undefined. "
            "Give the ends a small speed (chapter 6)."
        )
    elif v_min < HAIRPIN * V:
        frame["message"] = (
            f"Hairpin: the speed dips to {v_min:.3f} m/s near t = {t_min:.2f} s, where the path "
            "doubles back. Heading and turn rate are undefined at a stop and huge near one "
            "(chapter 6); point the ends more toward the goal."
        )
    return frame
