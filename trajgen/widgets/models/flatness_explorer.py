"""Model of the flatness explorer (chapter 4): a flowing curve in, theta, V, omega at time t out.

Each curve is given analytically as a flat output ``(x(t), y(t))`` with its first two
derivatives, so the recovered heading, speed and turn rate are exact (no differencing).
"""

from __future__ import annotations

import numpy as np

from ...flatness import FlatnessSingularity, flat_to_state_input
from .plots import break_wraps

#: Every curve takes this long [s] (one lap of the closed curves, two arches of the cycloid).
PERIOD = 20.0
#: Below this |omega| [rad/s] the motion counts as straight: the curvature circle is infinite.
OMEGA_STRAIGHT = 1e-3


def _figure_eight(t, size):
    w = 2 * np.pi / PERIOD
    u = w * t
    a, b = size, 0.6 * size
    p = np.stack([a * np.sin(u), b * np.sin(2 * u)], axis=-1)
    v = np.stack([a * w * np.cos(u), 2 * b * w * np.cos(2 * u)], axis=-1)
    acc = np.stack([-a * w**2 * np.sin(u), -4 * b * w**2 * np.sin(2 * u)], axis=-1)
    return p, v, acc


def _ellipse(t, size):
    w = 2 * np.pi / PERIOD
    u = w * t
    a, b = size, 0.6 * size
    p = np.stack([a * np.cos(u), b * np.sin(u)], axis=-1)
    v = np.stack([-a * w * np.sin(u), b * w * np.cos(u)], axis=-1)
    acc = np.stack([-a * w**2 * np.cos(u), -b * w**2 * np.sin(u)], axis=-1)
    return p, v, acc


def _cycloid(t, size):
    # A rolling-wheel curve: two arches, with a cusp (the robot stops) at t = 0, PERIOD/2, PERIOD.
    w = 4 * np.pi / PERIOD
    u = w * t
    r = size / np.pi
    p = np.stack([r * (u - np.sin(u)) - 2 * np.pi * r, r * (1 - np.cos(u)) - r], axis=-1)
    v = np.stack([r * w * (1 - np.cos(u)), r * w * np.sin(u)], axis=-1)
    acc = np.stack([r * w**2 * np.sin(u), r * w**2 * np.cos(u)], axis=-1)
    return p, v, acc


#: name -> function (t [s], size [m]) -> position, velocity, acceleration, each (..., 2).
CURVES = {
    "figure eight": _figure_eight,
    "ellipse": _ellipse,
    "cycloid (stops)": _cycloid,
}


def flatness_explorer_frame(curve="figure eight", t=3.0, size=2.0, n=401) -> dict:
    """One frame: the whole curve, its recovered inputs over time, and the state at ``t``.

    Parameters
    ----------
    curve : str
        One of :data:`CURVES`.
    t : float
        Time [s] in [0, PERIOD] at which the heading, speed and turn rate are read.
    size : float
        Half-width of the curve [m], >= 0 (0 collapses it to a point: the robot never moves).
    n : int
        Samples of the curve and of the time series.

    Returns
    -------
    dict
        ``path`` (n, 2); ``series`` with ``t, V, omega`` (n,) and ``theta_t, theta`` (heading
        with NaN breaks at wraps) [s, m/s, rad/s, rad]; at time ``t``: ``point`` (2,), ``vel``,
        ``acc`` (2,), ``theta, V, omega`` (floats; NaN when stopped), ``radius`` [m] (inf when
        straight, NaN when stopped), ``centre`` (2,) of the curvature circle, ``status``
        (``"turning"``, ``"straight"`` or ``"stopped"``), ``arctan`` (plain arctan(yd/xd), to
        compare with atan2) and ``message`` (empty unless stopped).
    """
    if curve not in CURVES:
        raise ValueError(f"`curve` must be one of {sorted(CURVES)}; got {curve!r}")
    f = CURVES[curve]
    ts = np.linspace(0.0, PERIOD, n)
    p, v, a = f(ts, size)
    theta, V, omega = flat_to_state_input(*v.T, *a.T, at_rest="nan")
    theta_t, theta_b = break_wraps(ts, theta)
    frame = {
        "curve": curve,
        "path": p,
        "series": {"t": ts, "V": V, "omega": omega, "theta_t": theta_t, "theta": theta_b},
        "t": float(t),
        "size": float(size),
    }
    pt, vt, at = (q.astype(float) for q in f(np.float64(t), size))
    frame.update(point=pt, vel=vt, acc=at)
    try:
        th, speed, om = flat_to_state_input(vt[0], vt[1], at[0], at[1])
    except FlatnessSingularity:
        frame.update(
            theta=np.nan,
            V=float(np.hypot(*vt)),
            omega=np.nan,
            radius=np.nan,
            centre=np.full(2, np.nan),
            status="stopped",
            arctan=np.nan,
            message=(
                f"V = 0 at t = {t:g} s: the robot is standing still, so its heading "
                "atan2(0, 0) and turn rate (a division by V² = 0) are undefined here. "
                "This is the flatness singularity of chapter 6."
            ),
        )
        return frame
    normal = np.array([-np.sin(th), np.cos(th)])  # left of the heading
    if abs(om) < OMEGA_STRAIGHT:
        radius, centre, status = np.inf, np.full(2, np.nan), "straight"
    else:
        # Signed radius V/omega puts the centre on the left for a left (counter-clockwise) turn.
        radius, centre, status = speed / abs(om), pt + (speed / om) * normal, "turning"
    frame.update(
        theta=th,
        V=speed,
        omega=om,
        radius=radius,
        centre=centre,
        status=status,
        arctan=float(np.arctan(vt[1] / vt[0])) if vt[0] != 0 else np.copysign(np.pi / 2, vt[1]),
        message="",
    )
    return frame
