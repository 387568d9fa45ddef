"""Model of the why-trajectories figure (chapter 0): one set of waypoints, driven two ways.

* **Polyline.** What a grid or sampling planner hands over: straight segments meeting at
  corners. A corner has zero turning radius, so the only way to drive it is to stop there, turn
  in place and set off again. Each straight run and each turn is a rest-to-rest motion with the
  cubic timing law ``s = 3 (t/h)^2 - 2 (t/h)^3`` over its share of the time.
* **Smooth.** The minimum-jerk trajectory through the same waypoints in the same total time
  (:func:`trajgen.min_derivative_trajectory` with ``order=3``): it starts and ends at rest but
  rolls through the interior waypoints without stopping.

Both are sampled at any time ``t`` in [0, T]; the figure's Drive control picks the time.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ...flatness import V_SINGULAR, flat_to_state_input
from ...splines import min_derivative_trajectory
from ...timescaling import timing_law

#: The planner's waypoints [m]: three straight runs with two sharp corners.
WAYPOINTS = ((0.0, 0.0), (3.0, 0.0), (4.0, 2.8), (7.0, 3.2))
#: Time both robots take from the first waypoint to the last [s].
T_TOTAL = 12.0
#: Share of the time the polyline robot spends turning in place at its corners.
TURN_SHARE = 0.25
#: Frames of the Drive animation (the Play control counts 0 .. N_FRAMES - 1).
N_FRAMES = 40
#: Samples of the paths and speed profiles drawn behind the robot.
N_SAMPLES = 481

MODES = ("polyline", "smooth")


def _check(waypoints):
    w = np.asarray(waypoints, dtype=float)
    if w.ndim != 2 or w.shape[1] != 2 or len(w) < 2:
        raise ValueError(f"`waypoints` must have shape (n, 2) with n >= 2; got shape {w.shape}")
    lengths = np.hypot(*np.diff(w, axis=0).T)
    if np.any(lengths == 0):
        raise ValueError(f"`waypoints` must not repeat a point; got {w.tolist()}")
    return w, lengths


@lru_cache(maxsize=8)
def polyline_schedule(waypoints=WAYPOINTS, T=T_TOTAL, turn_share=TURN_SHARE) -> dict:
    """Phases of the stop-turn-go drive along the polyline.

    Parameters
    ----------
    waypoints : tuple of (x, y) pairs
        Corners [m], at least two, no repeats.
    T : float
        Total time [s].
    turn_share : float
        Fraction of ``T`` spent turning in place, split over the corners in proportion to
        their turning angles (the rest is split over the runs in proportion to their lengths).

    Returns
    -------
    dict
        ``breaks`` (2n - 2,) phase boundaries [s]; ``kinds`` list of "drive" / "turn";
        ``index`` the segment (drive) or corner (turn) of each phase; ``headings`` (n - 1,)
        direction of each run [rad]; ``turns`` (n - 2,) signed turning angle at each corner
        [rad]; ``corner_times`` (n - 2, 2) when the robot stands at each interior corner [s].
    """
    w, lengths = _check(waypoints)
    d = np.diff(w, axis=0)
    headings = np.arctan2(d[:, 1], d[:, 0])
    turns = np.angle(np.exp(1j * np.diff(headings)))  # wrapped to (-pi, pi]
    total_turn = float(np.abs(turns).sum())
    share = turn_share if total_turn > 0 else 0.0
    drive = (1 - share) * T * lengths / lengths.sum()
    turn = share * T * np.abs(turns) / total_turn if total_turn > 0 else np.zeros(len(turns))
    durations, kinds, index = [], [], []
    for i in range(len(lengths)):
        if i > 0:
            durations.append(turn[i - 1])
            kinds.append("turn")
            index.append(i - 1)
        durations.append(drive[i])
        kinds.append("drive")
        index.append(i)
    breaks = np.concatenate([[0.0], np.cumsum(durations)])
    corner_times = np.array([[breaks[2 * i + 1], breaks[2 * i + 2]] for i in range(len(turns))])
    return {
        "breaks": breaks,
        "kinds": kinds,
        "index": index,
        "headings": headings,
        "turns": turns,
        "corner_times": corner_times.reshape(-1, 2),
    }


def polyline_state(t, waypoints=WAYPOINTS, T=T_TOTAL, turn_share=TURN_SHARE) -> dict:
    """Pose, speed and turn rate of the stop-turn-go robot at times ``t`` [s].

    Returns
    -------
    dict
        ``x, y`` [m], ``theta`` [rad], ``V`` [m/s], ``omega`` [rad/s], ``phase`` (int index
        into the schedule), each of shape ``np.shape(t)`` (1-D).
    """
    sched = polyline_schedule(tuple(map(tuple, waypoints)), float(T), float(turn_share))
    w = np.asarray(waypoints, dtype=float)
    t = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), 0.0, T)
    br = sched["breaks"]
    phase = np.clip(np.searchsorted(br, t, side="right") - 1, 0, len(br) - 2)
    out = {k: np.zeros(t.shape) for k in ("x", "y", "theta", "V", "omega")}
    out["phase"] = phase
    for p in np.unique(phase):
        m = phase == p
        h = br[p + 1] - br[p]
        s, sd, _ = timing_law(t[m] - br[p], h)
        i = sched["index"][p]
        if sched["kinds"][p] == "drive":
            a, b = w[i], w[i + 1]
            out["x"][m] = a[0] + s * (b[0] - a[0])
            out["y"][m] = a[1] + s * (b[1] - a[1])
            out["theta"][m] = sched["headings"][i]
            out["V"][m] = np.hypot(*(b - a)) * np.maximum(sd, 0.0)  # no -1e-15 at the ends
        else:  # standing on corner i + 1, turning in place
            out["x"][m], out["y"][m] = w[i + 1]
            out["theta"][m] = sched["headings"][i] + s * sched["turns"][i]
            out["omega"][m] = sd * sched["turns"][i]
    return out


@lru_cache(maxsize=8)
def smooth_trajectory(waypoints=WAYPOINTS, T=T_TOTAL):
    """Minimum-jerk trajectory through the waypoints in time ``T``, time split by run length.

    Returns
    -------
    trajgen.PiecewisePolynomial
        ``pp(t, k)`` of shape (len(t), 2); at rest (zero velocity and acceleration) at both ends.
    """
    w, lengths = _check(waypoints)
    return min_derivative_trajectory(w, T * lengths / lengths.sum(), order=3)


def smooth_state(t, waypoints=WAYPOINTS, T=T_TOTAL) -> dict:
    """Pose, speed and turn rate of the robot on the smooth trajectory at times ``t`` [s].

    At the two ends the robot is at rest, where the direction of motion is 0/0: the heading
    there is the limit of the direction of motion, taken just inside the interval.

    Returns
    -------
    dict
        ``x, y`` [m], ``theta`` [rad], ``V`` [m/s], ``omega`` [rad/s] (NaN at rest), 1-D.
    """
    pp = smooth_trajectory(tuple(map(tuple, waypoints)), float(T))
    t = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), 0.0, T)
    p, v, a = pp(t), pp(t, 1), pp(t, 2)
    _, V, omega = flat_to_state_input(*v.T, *a.T, at_rest="nan")
    edge = 1e-3 * T
    vh = pp(np.clip(t, edge, T - edge), 1)  # direction of motion, defined even at rest
    return {
        "x": p[:, 0],
        "y": p[:, 1],
        "theta": np.arctan2(vh[:, 1], vh[:, 0]),
        "V": V,
        "omega": omega,
    }


def state(mode: str, t, waypoints=WAYPOINTS, T=T_TOTAL) -> dict:
    """:func:`polyline_state` or :func:`smooth_state`, by ``mode``."""
    if mode == "polyline":
        return polyline_state(t, waypoints, T)
    if mode == "smooth":
        return smooth_state(t, waypoints, T)
    raise ValueError(f"`mode` must be one of {MODES}; got {mode!r}")


@lru_cache(maxsize=4)
def _background(waypoints, T):
    """Paths and speed profiles of both drives (they do not depend on the frame)."""
    t = np.linspace(0.0, T, N_SAMPLES)
    out = {"t": t}
    for mode in MODES:
        s = state(mode, t, waypoints, T)
        out[mode] = {"x": s["x"], "y": s["y"], "V": s["V"]}
    return out


def frame_time(drive: int, n_frames: int = N_FRAMES, T: float = T_TOTAL) -> float:
    """Time [s] shown at frame ``drive`` of ``n_frames`` (first frame 0, last frame T)."""
    return T * min(max(int(drive), 0), n_frames - 1) / (n_frames - 1)


def why_trajectories_frame(
    mode="polyline", drive=0, waypoints=WAYPOINTS, T=T_TOTAL, n_frames=N_FRAMES
) -> dict:
    """One frame: both paths and speed profiles, and the active robot at the frame's time.

    Parameters
    ----------
    mode : {"polyline", "smooth"}
        Which drive the robot and the speed dial follow.
    drive : int
        Frame index of the Drive control, 0 .. n_frames - 1.
    waypoints : tuple of (x, y) pairs
        Planner output [m].
    T : float
        Total time of both drives [s].

    Returns
    -------
    dict
        ``mode``, ``t`` [s], ``T``; ``robot`` dict ``x, y, theta, V, omega`` (floats);
        ``paths`` / ``profiles``: per mode, ``x, y`` and ``t, V`` arrays (N_SAMPLES,);
        ``waypoints`` (n, 2); ``corner_times`` (n - 2, 2) when the polyline robot stands at
        each corner; ``corner_V`` per mode, speed at the moments each interior waypoint is
        passed (n - 2,); ``min_V_inner`` per mode, lowest speed between the first and the
        last interior waypoint; ``dial_max`` [m/s]; ``status`` (str); ``message`` (str).
    """
    waypoints = tuple(map(tuple, np.asarray(waypoints, dtype=float).tolist()))
    if mode not in MODES:
        raise ValueError(f"`mode` must be one of {MODES}; got {mode!r}")
    t = frame_time(drive, n_frames, T)
    bg = _background(waypoints, float(T))
    sched = polyline_schedule(waypoints, float(T), TURN_SHARE)
    pp = smooth_trajectory(waypoints, float(T))
    # When each drive is at each interior waypoint: the polyline stands there during a turn.
    passing = {"polyline": sched["corner_times"].mean(axis=1), "smooth": pp.breaks[1:-1]}
    corner_V, min_V_inner = {}, {}
    for m in MODES:
        corner_V[m] = state(m, passing[m], waypoints, T)["V"] if len(passing[m]) else np.array([])
        lo, hi = (passing[m][0], passing[m][-1]) if len(passing[m]) else (0.0, T)
        inner = (bg["t"] >= lo) & (bg["t"] <= hi)
        min_V_inner[m] = float(bg[m]["V"][inner].min()) if inner.any() else float("nan")
    s = state(mode, t, waypoints, T)
    robot = {k: float(s[k][0]) for k in ("x", "y", "theta", "V", "omega")}
    peak = max(float(bg[m]["V"].max()) for m in MODES)
    return {
        "mode": mode,
        "t": t,
        "T": float(T),
        "robot": robot,
        "paths": {m: (bg[m]["x"], bg[m]["y"]) for m in MODES},
        "profiles": {m: (bg["t"], bg[m]["V"]) for m in MODES},
        "waypoints": np.array(waypoints),
        "corner_times": sched["corner_times"],
        "corner_V": corner_V,
        "min_V_inner": min_V_inner,
        "dial_max": float(np.ceil(peak / 0.25) * 0.25),
        "status": _status(mode, t, robot, sched),
        "message": "",
    }


def _status(mode, t, robot, sched) -> str:
    """One line saying what the robot is doing right now."""
    if mode == "polyline":
        for k, (a, b) in enumerate(sched["corner_times"]):
            if a <= t <= b:
                turn = np.degrees(sched["turns"][k])
                return f"corner {k + 1}: stopped, turning {turn:+.0f}° in place"
        if robot["V"] < V_SINGULAR:
            return "at rest"
        return f"driving straight at {robot['V']:.2f} m/s"
    if robot["V"] < V_SINGULAR:
        return "at rest"
    return f"rolling at {robot['V']:.2f} m/s, turning at {robot['omega']:+.2f} rad/s"
