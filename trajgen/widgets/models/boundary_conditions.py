"""Model of the boundary-conditions figure (chapter 1): two poses and speeds -> the trajectory.

A wheeled robot's boundary spec is ``x, y, theta, V`` at ``t = 0`` and at ``t = T``. Turned into
position and velocity of ``x(t)`` and ``y(t)`` (``xdot = V cos theta``, ``ydot = V sin theta``),
that is four conditions per coordinate: one cubic each, :func:`trajgen.plan_unicycle`.
"""

from __future__ import annotations

import numpy as np

from ...flatness import flat_to_state_input, plan_unicycle

#: Shortest horizon [s] the figure plans.
T_MIN = 0.5
#: An interior speed [m/s] below this is noted as a stop on the way, where the path doubles
#: back. A display threshold, looser than the library's ``V_SINGULAR`` on purpose: at the
#: figure's scale a slowdown to 1 mm/s already draws as a cusp, and the note should say so.
V_CUSP = 1e-3
#: Number of clock ticks marked along the curve (equal time steps).
N_TICKS = 10


def _nan_series(n):
    return {k: np.full(n, np.nan) for k in ("t", "x", "y", "V")}


def refusal(start, goal, T: float) -> str:
    """Why no trajectory can be drawn for these ends and horizon, or "" when one can.

    ``start``, ``goal`` are ``(x, y, theta, V)``; the message names the fix.
    """
    if not T >= T_MIN:
        return f"T = {T:g} s is too short: choose a horizon of at least {T_MIN:g} s."
    same_place = np.hypot(goal[0] - start[0], goal[1] - start[1]) < 1e-9
    if same_place and start[3] == 0 and goal[3] == 0:
        return (
            "Start equals goal and both speeds are 0: the robot never moves, so there is "
            "nothing to interpolate and its heading is undefined. Move the goal or give an end "
            "a speed."
        )
    return ""


def boundary_conditions_frame(
    start_x=0.0,
    start_y=0.0,
    start_theta=-90.0,
    start_V=0.5,
    goal_x=5.0,
    goal_y=5.0,
    goal_theta=-90.0,
    goal_V=0.5,
    T=15.0,
    n=201,
) -> dict:
    """One frame: the cubic trajectory honouring both poses and speeds, and what it achieves.

    Parameters
    ----------
    start_x, start_y, goal_x, goal_y : float
        Positions [m].
    start_theta, goal_theta : float
        Headings [deg] (as the sliders show them).
    start_V, goal_V : float
        Speeds [m/s], >= 0.
    T : float
        Horizon [s].
    n : int
        Samples along the trajectory.

    Returns
    -------
    dict
        ``t, x, y, V`` (n,); ``ticks`` (N_TICKS + 1, 2) positions at equal time steps;
        ``start``, ``goal`` (x, y, theta [rad], V) as asked; ``achieved`` dict with the same
        eight numbers read off the trajectory at t = 0 and t = T (keys ``x0, y0, theta0, V0,
        xT, yT, thetaT, VT``; a heading is NaN where the speed is 0); ``peak_V`` [m/s];
        ``notes`` (list of str); ``message`` (str, empty when the curve could be drawn).
    """
    start = (float(start_x), float(start_y), np.radians(start_theta), float(start_V))
    goal = (float(goal_x), float(goal_y), np.radians(goal_theta), float(goal_V))
    out = {
        "start": start,
        "goal": goal,
        "T": float(T),
        "ticks": np.empty((0, 2)),
        "achieved": None,
        "peak_V": np.nan,
        "slowest": (np.nan, np.nan),
        "notes": [],
        "message": "",
    }
    refused = refusal(start, goal, T)
    if refused:
        return {**out, **_nan_series(n), "message": refused}
    traj = plan_unicycle(start, goal, T)
    t = np.linspace(0.0, T, n)
    p, v = traj.flat(t), traj.flat(t, 1)
    speed = np.hypot(v[:, 0], v[:, 1])
    ends = traj.flat(np.array([0.0, T])), traj.flat(np.array([0.0, T]), 1)
    achieved = {}
    for i, tag in ((0, "0"), (1, "T")):
        (px, py), (vx, vy) = ends[0][i], ends[1][i]
        achieved.update(
            {
                f"x{tag}": float(px),
                f"y{tag}": float(py),
                f"theta{tag}": flat_to_state_input(vx, vy, 0.0, 0.0, at_rest="nan")[0],
                f"V{tag}": float(np.hypot(vx, vy)),
            }
        )
    notes = []
    for name, pose in (("start", start), ("goal", goal)):
        if pose[3] == 0:
            notes.append(
                f"V = 0 at the {name}: the velocity there is zero, so the cubic cannot impose the "
                f"{name} heading (it leaves or arrives in whatever direction it likes)."
            )
    v_low, t_low = traj.slowest()
    if v_low < V_CUSP:
        notes.append(
            f"The speed drops to 0 m/s at t = {t_low:.2f} s: the path doubles back there (a "
            "cusp), where the heading would have to flip in an instant (chapter 3)."
        )
    return {
        **out,
        "t": t,
        "x": p[:, 0],
        "y": p[:, 1],
        "V": speed,
        "ticks": traj.flat(np.linspace(0.0, T, N_TICKS + 1)),
        "achieved": achieved,
        "peak_V": float(speed.max()),
        "slowest": (v_low, t_low),
        "notes": notes,
    }
