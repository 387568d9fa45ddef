"""Model of the flatness explorer (chapter 4): a flowing curve in, theta, V, omega at time t out.

Each preset curve is given analytically as a flat output ``(x(t), y(t))`` with its first two
derivatives, so the recovered heading, speed and turn rate are exact (no differencing). A curve
drawn by hand becomes a flat output through :func:`fit_stroke`: smoothing splines in t, timed
by the stroke's arc length, differentiated exactly.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ...flatness import FlatnessSingularity, flat_to_state_input
from .plots import break_wraps

if TYPE_CHECKING:
    from scipy.interpolate import BSpline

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


#: Name of the hand-drawn curve among the curve choices.
DRAWN = "your drawing"
#: A stroke needs this many distinct points and this length [m] to become a curve.
MIN_POINTS = 8
MIN_LENGTH = 0.5
#: Weight of a stroke's first and last point in the fit (the others weigh 1).
END_WEIGHT = 25.0
#: Before the fit the stroke is continued beyond each end, along a quadratic through its first
#: (last) stretch, for this share of its duration: a smoothing spline straightens out towards
#: the ends of its data, and this moves that out of the drawing.
END_CONTINUATION = 0.25
#: Range of the smoothing weight searched by :func:`fit_stroke` (powers of ten, in s^3).
_LOG_LAM = (-8.0, 4.0)


@dataclass(frozen=True)
class DrawnCurve:
    """A stroke drawn by hand, as a flat output over [0, PERIOD]: cubic smoothing splines.

    Attributes
    ----------
    x, y : scipy.interpolate.BSpline
        ``x(t)``, ``y(t)`` [m] for t [s] in [0, PERIOD]; twice continuously differentiable.
    points : ndarray, shape (m, 2)
        The stroke's distinct points [m], in drawing order.
    times : ndarray, shape (m,)
        When the curve passes them [s]: proportional to the arc length drawn so far.
    rms : float
        Root-mean-square distance [m] of the curve from the points at those times.
    """

    x: BSpline
    y: BSpline
    points: np.ndarray
    times: np.ndarray
    rms: float

    def __call__(self, t, size=None):
        """Position, velocity and acceleration at ``t``, each (..., 2), like the presets
        (``size`` does not apply: the drawing keeps the size it was drawn at)."""
        t = np.asarray(t, dtype=float)
        return tuple(np.stack([self.x(t, k), self.y(t, k)], axis=-1) for k in range(3))


def _continued(t, pts):
    """The stroke with quadratic continuations before its start and after its end."""
    n, span = len(t), END_CONTINUATION * PERIOD
    step = PERIOD / (n - 1)
    extra = np.arange(1, int(span / step) + 1) * step
    ts, ps = [t], [pts]
    for end, beyond in ((t <= span, -extra[::-1]), (t >= PERIOD - span, PERIOD + extra)):
        near = np.flatnonzero(end)
        if len(near) < 4:  # a quadratic needs a few points to go on
            near = np.arange(4) if beyond[0] < 0 else np.arange(n - 4, n)
        quad = [np.polynomial.Polynomial.fit(t[near], pts[near, k], 2) for k in (0, 1)]
        ts.append(beyond)
        ps.append(np.column_stack([q(beyond) for q in quad]))
    order = np.argsort(np.concatenate(ts))
    return np.concatenate(ts)[order], np.vstack(ps)[order]


def _splines(t, pts, log_lam):
    """Smoothing splines through the continued stroke, and their RMS distance from ``pts``."""
    tc, pc = _continued(t, pts)
    w = np.ones(len(tc))
    w[np.searchsorted(tc, [0.0, PERIOD])] = END_WEIGHT  # from where the stroke starts and ends
    lam = 10.0**log_lam
    from scipy.interpolate import make_smoothing_spline  # see trajgen/__init__.py

    sx, sy = (make_smoothing_spline(tc, pc[:, k], w=w, lam=lam) for k in (0, 1))
    rms = float(np.sqrt(np.mean((sx(t) - pts[:, 0]) ** 2 + (sy(t) - pts[:, 1]) ** 2)))
    return sx, sy, rms


def fit_stroke(points, tolerance: float = 0.02) -> DrawnCurve:
    """A smooth flat output through a stroke drawn by hand.

    The points are timed by arc length, ``t_i = PERIOD s_i / s_total``, so the robot drives
    the stroke at about constant speed in PERIOD seconds. ``x(t)`` and ``y(t)`` are cubic
    smoothing splines (:func:`scipy.interpolate.make_smoothing_spline`) with the strongest
    smoothing whose RMS distance from the points stays within ``tolerance``: the hand's jitter
    goes, the shape stays, and the second derivatives, hence omega, are continuous. (The
    splines are fitted to the stroke continued a little beyond both ends, so that the curve
    does not straighten out where the drawing stops.)

    Parameters
    ----------
    points : array_like, shape (m, 2)
        The stroke [m], in drawing order; repeated points are dropped.
    tolerance : float
        RMS distance [m] the curve may keep from the points (a pixel or so on screen), > 0.

    Returns
    -------
    DrawnCurve

    Raises
    ------
    ValueError
        Fewer than :data:`MIN_POINTS` distinct points, or shorter than :data:`MIN_LENGTH`.
    """
    if not tolerance > 0:
        raise ValueError(f"`tolerance` must be positive; got {tolerance}")
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if not np.isfinite(pts).all():
        raise ValueError("`points` must be finite")
    keep = [0] if len(pts) else []
    for i in range(1, len(pts)):  # distinct points, so that the times strictly increase
        if np.hypot(*(pts[i] - pts[keep[-1]])) > tolerance / 4:
            keep.append(i)
    pts = pts[keep]
    if len(pts) < MIN_POINTS:
        raise ValueError(
            f"`points` must hold at least {MIN_POINTS} distinct points; got {len(pts)}"
        )
    s = np.r_[0.0, np.cumsum(np.hypot(*np.diff(pts, axis=0).T))]
    if s[-1] < MIN_LENGTH:
        raise ValueError(f"the stroke must be at least {MIN_LENGTH:g} m long; got {s[-1]:.2f} m")
    t = PERIOD * s / s[-1]
    # The RMS distance grows with the smoothing weight: bisect (in decades) for the largest
    # weight within the tolerance.
    lo, hi = _LOG_LAM
    best = _splines(t, pts, lo)
    if best[2] <= tolerance:
        while hi - lo > 0.1:  # a tenth of a decade: the curve no longer changes visibly
            mid = (lo + hi) / 2
            trial = _splines(t, pts, mid)
            if trial[2] <= tolerance:
                lo, best = mid, trial
            else:
                hi = mid
    sx, sy, rms = best
    return DrawnCurve(sx, sy, pts, t, rms)


def flatness_explorer_frame(
    curve="figure eight", t=3.0, size=2.0, n=401, drawn: DrawnCurve | None = None
) -> dict:
    """One frame: the whole curve, its recovered inputs over time, and the state at ``t``.

    Parameters
    ----------
    curve : str
        One of :data:`CURVES`, or :data:`DRAWN` for ``drawn``.
    t : float
        Time [s] in [0, PERIOD] at which the heading, speed and turn rate are read.
    size : float
        Half-width of the curve [m], >= 0 (0 collapses it to a point: the robot never moves).
    n : int
        Samples of the curve and of the time series.
    drawn : DrawnCurve, optional
        The hand-drawn curve (from :func:`fit_stroke`), shown when ``curve`` is :data:`DRAWN`.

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
    if curve == DRAWN:
        if drawn is None:
            raise ValueError(f"`drawn` must be given for the curve {DRAWN!r}; got None")
        f = drawn
    elif curve in CURVES:
        f = CURVES[curve]
    else:
        raise ValueError(f"`curve` must be one of {sorted([*CURVES, DRAWN])}; got {curve!r}")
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
