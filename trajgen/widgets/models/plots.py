"""Sampling a unicycle trajectory for plotting, with the flatness singularity masked.

:meth:`trajgen.UnicycleTrajectory.evaluate` raises where the speed vanishes, which is right for
computation but not for a plot: a rest-to-rest trajectory should still draw, with heading and
turn rate left blank (NaN) at the instants where they are undefined.
"""

from __future__ import annotations

import numpy as np

from ...flatness import V_SINGULAR, UnicycleTrajectory


def trajectory_series(traj: UnicycleTrajectory, n: int = 401, t=None) -> dict:
    """Flat outputs and recovered inputs of ``traj`` on a time grid.

    Parameters
    ----------
    traj : UnicycleTrajectory
    n : int
        Number of evenly spaced samples on [0, T] (ignored when ``t`` is given).
    t : array_like, optional
        Times [s] in [0, T].

    Returns
    -------
    dict
        ``t, x, y, xd, yd, xdd, ydd, V, theta, omega`` (arrays, shape (n,); m, m/s, m/s^2, rad,
        rad/s) and ``stopped`` (bool array, True where ``V < V_SINGULAR``: theta and omega are
        NaN there).
    """
    t = np.linspace(0.0, traj.T, n) if t is None else np.asarray(t, dtype=float)
    s = traj.evaluate(t, at_rest="nan")
    keys = ("t", "x", "y", "xd", "yd", "xdd", "ydd", "V", "theta", "omega")
    return {**{k: getattr(s, k) for k in keys}, "stopped": s.V < V_SINGULAR}


def break_wraps(t, theta) -> tuple[np.ndarray, np.ndarray]:
    """``t`` and ``theta`` [rad] with a NaN inserted wherever the heading wraps by about 2 pi.

    Plotting a heading in (-pi, pi] draws a false vertical line at each wrap; the NaN breaks the
    line there instead. Both returned arrays are one element longer per wrap.
    """
    t, theta = np.asarray(t, dtype=float), np.asarray(theta, dtype=float)
    jumps = np.flatnonzero(np.abs(np.diff(theta)) > np.pi) + 1
    return np.insert(t, jumps, np.nan), np.insert(theta, jumps, np.nan)
