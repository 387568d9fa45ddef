"""Model of open loop against closed loop (chapter 9): one seeded disturbance, three runs.

The homework trajectory (0, 0) -> (5, 5), heading -pi/2 and 0.5 m/s at both ends, T = 15 s, is
executed in steps of 0.1 s on a unicycle that a seeded disturbance pushes after every step:
open loop replays the planned V(t), omega(t); the tracker corrects towards the reference;
receding horizon re-plans from the measured pose every tick. All three runs are computed once
per (seed, strength) with :func:`trajgen.tracking.compare_open_closed` and cached; the Run
control only picks a time step in them.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ...tracking import Disturbance, compare_open_closed

START = (0.0, 0.0, -np.pi / 2, 0.5)
GOAL = (5.0, 5.0, -np.pi / 2, 0.5)
T = 15.0
DT = 0.1
#: Disturbance at strength 1: noise on x, y [m/sqrt(s)] and theta [rad/sqrt(s)], and a steady
#: drift (vx, vy, omega) [m/s, m/s, rad/s] (a light wind pushing towards +x).
SIGMA_XY, SIGMA_THETA, BIAS = 0.05, 0.05, (0.03, 0.0, 0.0)
#: The runs, in the order of the toggle, with the Comparison attribute holding each.
RUNS = {"open loop": "open_loop", "tracker": "tracking", "receding horizon": "receding"}
MODES = (*RUNS, "all three")
#: Frames of the Run animation (the Play control counts 0 .. N_FRAMES - 1).
N_FRAMES = 31


def disturbance(seed: int, strength: float) -> Disturbance:
    """The pushes of the figure: the strength scales the noise and the drift alike."""
    s = float(strength)
    return Disturbance(SIGMA_XY * s, SIGMA_THETA * s, int(seed), tuple(s * b for b in BIAS))


@lru_cache(maxsize=32)
def rollouts(seed: int, strength: float) -> dict:
    """All three runs for one disturbance (cached): arrays for the figure, errors for the text.

    Returns
    -------
    dict
        ``t`` (n+1,) [s]; ``ref`` (n+1, 3): the planned pose at each step; ``ref_path``
        (m, 2): the planned path, densely sampled; per run name (see :data:`RUNS`):
        ``poses`` (n+1, 3), ``deviation`` (n+1,) [m] from the planned position,
        ``final_error`` [m] to the goal; ``message`` (str).
    """
    try:
        cmp = compare_open_closed(START, GOAL, T, DT, disturbance(seed, strength))
    except ValueError as err:  # not expected for the figure's ranges; shown, never raised
        return {"message": f"This disturbance cannot be simulated: {err}"}
    ref = cmp.reference
    run0 = cmp.open_loop
    state = ref.evaluate(run0.t)
    dense = ref.flat(np.linspace(0.0, ref.T, 301))
    out = {
        "t": run0.t,
        "ref": np.column_stack([state.x, state.y, state.theta]),
        "ref_path": dense,
        "message": "",
    }
    for name, attr in RUNS.items():
        run = getattr(cmp, attr)
        out[name] = {
            "poses": run.poses,
            "deviation": run.deviation(ref),
            "final_error": run.final_error(cmp.goal),
        }
    return out


def open_vs_closed_frame(mode="all three", seed=0, strength=1.0, run=N_FRAMES - 1) -> dict:
    """One frame: the cached runs plus the time step that the Run control points at.

    Parameters
    ----------
    mode : str
        One of :data:`MODES`.
    seed : int
        Seed of the disturbance.
    strength : float
        Scale of the disturbance, >= 0 (0: a perfect world).
    run : int
        Frame of the Run control, 0 .. N_FRAMES - 1.

    Returns
    -------
    dict
        The :func:`rollouts` entries plus ``mode``, ``shown`` (run names drawn), ``k`` (step
        index), ``seed``, ``strength``, ``sigma_xy``, ``sigma_theta``, ``bias``.
    """
    base = {"mode": mode, "seed": int(seed), "strength": float(strength)}
    d = {
        "sigma_xy": SIGMA_XY * float(strength),
        "sigma_theta": SIGMA_THETA * float(strength),
        "bias": tuple(float(strength) * b for b in BIAS),
    }
    if mode not in MODES:
        return {**base, **d, "message": f"Unknown mode {mode!r}: choose one of {list(MODES)}."}
    if not strength >= 0:
        return {**base, **d, "message": f"The push strength must be >= 0; got {strength:g}."}
    r = rollouts(int(seed), float(strength))
    if r["message"]:
        return {**base, **d, **r}
    n = len(r["t"]) - 1
    i = int(np.clip(run, 0, N_FRAMES - 1))
    shown = list(RUNS) if mode == "all three" else [mode]
    return {**base, **d, **r, "shown": shown, "k": int(round(i * n / (N_FRAMES - 1)))}
