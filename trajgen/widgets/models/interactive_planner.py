"""Model of the interactive planner (chapter 8): two poses, a duration, limits -> a drive.

Everything the lesson built, in one frame: the boundary poses and speeds become flat-output
boundary conditions, a cubic (or two, through a via point) is fitted with
:func:`trajgen.plan_unicycle`, and speed and turn rate are recovered by flatness and compared
with their limits. The plan depends only on the poses, T and the via point; the frame index of
the Drive control only picks a time on it, so the plan is cached and a drive re-uses it.
"""

from __future__ import annotations

import inspect
from functools import lru_cache

import numpy as np

from ...flatness import V_SINGULAR, NoMotionError, ViaPointError, plan_unicycle
from ...timescaling import check_limits

#: Frames of the Drive animation (the Play control counts 0 .. N_FRAMES - 1).
N_FRAMES = 30
#: Shortest duration [s] the figure plans; below it the numbers are meaningless.
T_MIN = 0.2


def _nan_state(n):
    nan = np.full(n, np.nan)
    return {k: nan.copy() for k in ("t", "x", "y", "theta", "V", "omega")}


@lru_cache(maxsize=64)
def plan(start, goal, T, via, v_max, omega_max, n=301) -> dict:
    """The plan for one setting of the controls (cached; tuples in, a dict of arrays out).

    Parameters
    ----------
    start, goal : tuple of 4 floats
        ``(x [m], y [m], theta [rad], V [m/s])``.
    T : float
        Duration [s].
    via : tuple of 2 floats or None
        A point the path must pass through.
    v_max, omega_max : float
        Limits [m/s], [rad/s].
    n : int
        Samples along the plan.

    Returns
    -------
    dict
        ``traj`` (UnicycleTrajectory or None), ``t, x, y, theta, V, omega`` (shape (n,), NaN
        where undefined), ``report`` (LimitReport or None), ``stretch`` (float),
        ``t_via`` (float or None), ``message`` (str), ``singular`` (str: "", "start", "goal",
        "both" or "interior").
    """
    out = {"traj": None, "report": None, "stretch": np.nan, "t_via": None, "singular": ""}
    if not T >= T_MIN:
        return {
            **out,
            **_nan_state(n),
            "message": f"T = {T:g} s is too short: choose a duration of at least {T_MIN:g} s.",
        }
    try:
        traj = plan_unicycle(start, goal, T, via=via)
    except NoMotionError:
        reason = (
            "Start and goal are the same point and both speeds are 0: the robot never "
            "moves, so it has no heading. Move the goal or give an end a speed."
        )
        return {**out, **_nan_state(n), "message": reason}
    except ViaPointError:
        reason = "The via point sits on the start or the goal: move it away."
        return {**out, **_nan_state(n), "message": reason}
    except ValueError as err:  # any other bad combination: the library's own message
        return {**out, **_nan_state(n), "message": str(err)}

    t = np.linspace(0.0, T, n)
    s = traj.evaluate(t, at_rest="nan")  # heading and turn rate NaN where the robot stops

    v_low, t_low = traj.slowest()
    ends = [name for name, pose in (("start", start), ("goal", goal)) if pose[3] < V_SINGULAR]
    message, singular = "", ""
    if ends:
        singular = "both" if len(ends) == 2 else ends[0]
        which = " and the goal" if len(ends) == 2 else ""
        message = (
            f"V = 0 at the {ends[0]}{which}: the flatness singularity. Heading and turn rate "
            "are undefined where the robot stands still; give the end a small speed."
        )
    elif v_low < V_SINGULAR:
        singular = "interior"
        message = (
            f"The speed drops to zero at t = {t_low:.2f} s: the robot would have to stop (and "
            "turn on the spot or reverse), so heading and turn rate are undefined there. "
            "Change a heading, a speed or T."
        )
    report = None if singular else check_limits(traj, v_max, omega_max)
    return {
        **out,
        "traj": traj,
        "t": t,
        "x": s.x,
        "y": s.y,
        "theta": s.theta,
        "V": s.V,
        "omega": s.omega,
        "report": report,
        "stretch": np.nan if report is None else report.stretch,
        "t_via": float(traj.breaks[1]) if via is not None else None,
        "v_low": v_low,
        "t_low": t_low,
        "message": message,
        "singular": singular,
    }


def _pose_at(p, i):
    """Robot pose at Drive frame ``i``: time, position and a heading defined even at a stop."""
    t = p["traj"].T * i / (N_FRAMES - 1)
    s = p["traj"].evaluate(t, at_rest="nan")
    if np.isfinite(s.theta):
        return t, s.x, s.y, s.theta, s.V, s.omega
    # Standing still: draw the robot with the heading of the nearest moving sample.
    theta = p["theta"]
    valid = np.flatnonzero(np.isfinite(theta))
    th = float(theta[valid[np.argmin(np.abs(p["t"][valid] - t))]]) if len(valid) else 0.0
    return t, s.x, s.y, th, s.V, np.nan


def interactive_planner_frame(
    start_x=0.0,
    start_y=0.0,
    start_theta=-90.0,
    start_V=0.5,
    goal_x=5.0,
    goal_y=5.0,
    goal_theta=-90.0,
    goal_V=0.5,
    T=15.0,
    v_max=0.5,
    omega_max=1.0,
    via=False,
    via_x=3.0,
    via_y=1.5,
    drive=0,
) -> dict:
    """One frame of the planner. Headings in degrees (as on the sliders), everything else SI.

    Returns
    -------
    dict
        The cached :func:`plan` entries plus ``start, goal`` (4,) in radians, ``via`` (2,) or
        None, ``frame`` (int), the robot's ``now = (t, x, y, theta, V, omega)`` (or None when
        there is no plan), ``v_max``, ``omega_max``, ``T``.
    """
    start = (float(start_x), float(start_y), float(np.deg2rad(start_theta)), float(start_V))
    goal = (float(goal_x), float(goal_y), float(np.deg2rad(goal_theta)), float(goal_V))
    via_pt = (float(via_x), float(via_y)) if via else None
    p = plan(start, goal, float(T), via_pt, float(v_max), float(omega_max))
    i = int(np.clip(drive, 0, N_FRAMES - 1))
    now = _pose_at(p, i) if p["traj"] is not None else None
    return {
        **p,
        "start": np.array(start),
        "goal": np.array(goal),
        "via": None if via_pt is None else np.array(via_pt),
        "frame": i,
        "now": now,
        "v_max": float(v_max),
        "omega_max": float(omega_max),
        "T": float(T),
    }


#: The controls' initial values: the figure's sliders start where the model's defaults are.
DEFAULTS = {
    name: p.default for name, p in inspect.signature(interactive_planner_frame).parameters.items()
}
