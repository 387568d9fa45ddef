"""Model of the nonholonomic figure (chapter 3): a Bezier curve -> the turn rate it demands.

A cubic Bezier curve with fixed ends ``P0``, ``P3`` and two movable inner control points
``P1``, ``P2`` is traversed uniformly in time, ``u = t / T``. A unicycle can only move along its
heading, so following the curve means facing along its tangent: ``theta = atan2(ydot, xdot)`` and
``omega = (xdot yddot - ydot xddot) / V^2``. With ``d/dt = (1/T) d/du`` that is
``omega = cross(B', B'') / (T |B'|^2)``: where the curve doubles back, ``|B'|`` gets small and
omega explodes.
"""

from __future__ import annotations

import numpy as np

from ..._extrema import first_max, first_min
from ...flatness import V_SINGULAR, flat_to_state_input

#: The fixed end points of the curve [m].
P0 = (0.0, 0.0)
P3 = (6.0, 0.0)
#: Shortest duration [s] the figure times the curve over.
T_MIN = 0.5
#: A speed below this fraction of the curve's mean speed counts as a stop (a cusp): the
#: heading flips there and omega is unbounded. The ratio does not depend on T.
CUSP_FRACTION = 0.02
#: Heading arrows drawn along the curve.
N_ARROWS = 13

# Bernstein polynomials of degree 3 and their first two derivatives in u, as functions of u.
_BERNSTEIN = (
    lambda u: np.stack([(1 - u) ** 3, 3 * u * (1 - u) ** 2, 3 * u**2 * (1 - u), u**3]),
    lambda u: np.stack(
        [
            -3 * (1 - u) ** 2,
            3 * (1 - u) ** 2 - 6 * u * (1 - u),
            6 * u * (1 - u) - 3 * u**2,
            3 * u**2,
        ]
    ),
    lambda u: np.stack([6 * (1 - u), 18 * u - 12, 6 - 18 * u, 6 * u]),
)


def bezier(points, u, derivative: int = 0) -> np.ndarray:
    """A cubic Bezier curve or its ``derivative``-th derivative (0, 1, 2) in ``u``.

    Parameters
    ----------
    points : array_like, shape (4, 2)
        Control points [m].
    u : array_like, shape (n,)
        Curve parameter in [0, 1].

    Returns
    -------
    ndarray, shape (n, 2)
        ``B(u)`` [m], ``B'(u)`` or ``B''(u)`` [m per unit u^k].
    """
    return _BERNSTEIN[derivative](np.asarray(u, dtype=float)).T @ np.asarray(points, dtype=float)


def unicycle_along(points, T: float, t) -> dict:
    """Heading, speed and turn rate a unicycle needs to follow the curve timed over ``T``.

    Returns
    -------
    dict
        ``x, y`` [m], ``xd, yd`` [m/s], ``theta`` [rad] (NaN where the robot stops,
        ``V < V_SINGULAR``), ``V`` [m/s], ``omega`` [rad/s] (inf where it stops).
    """
    u = np.asarray(t, dtype=float) / T
    p, d1, d2 = (bezier(points, u, k) / T**k for k in range(3))
    theta, V, omega = flat_to_state_input(*d1.T, *d2.T, at_rest="nan")
    omega = np.where(V < V_SINGULAR, np.inf, omega)  # a stop: the heading must flip in no time
    return {
        "x": p[:, 0],
        "y": p[:, 1],
        "xd": d1[:, 0],
        "yd": d1[:, 1],
        "theta": theta,
        "V": V,
        "omega": omega,
    }


def nonholonomic_frame(
    p1x=2.0,
    p1y=3.0,
    p2x=4.0,
    p2y=-3.0,
    omega_max=0.5,
    T=10.0,
    n=241,
    n_arrows=N_ARROWS,
) -> dict:
    """One frame: the curve, its required heading and turn rate, and which pieces are too sharp.

    Parameters
    ----------
    p1x, p1y, p2x, p2y : float
        Inner control points ``P1``, ``P2`` [m]; ``P0`` and ``P3`` are fixed.
    omega_max : float
        Largest turn rate the robot can produce [rad/s].
    T : float
        Time to traverse the curve [s], uniform in the Bezier parameter.
    n : int
        Samples along the curve (``n - 1`` coloured pieces).
    n_arrows : int
        Heading arrows drawn along the curve.

    Returns
    -------
    dict
        ``t, x, y, V, omega`` (n,); ``mid_omega`` (n - 1,) |omega| at each piece's midpoint;
        ``too_fast`` (n - 1,) bool, true where a piece needs more than ``omega_max`` (or stops);
        ``arrows`` dict ``x, y, theta`` (n_arrows,); ``control`` (4, 2); ``peak_omega``,
        ``t_peak`` [s]; ``min_V``, ``t_min_V``; ``share_too_fast`` (fraction of T);
        ``omega_max``, ``T``; ``message`` (str, empty when all is well).
    """
    control = np.array([P0, (p1x, p1y), (p2x, p2y), P3], dtype=float)
    empty = np.array([])
    base = {"control": control, "omega_max": float(omega_max), "T": float(T)}
    if not T >= T_MIN:
        return {
            **base,
            **dict.fromkeys(("t", "x", "y", "V", "omega", "mid_omega"), empty),
            "too_fast": np.zeros(0, bool),
            "arrows": dict.fromkeys(("x", "y", "theta"), np.full(n_arrows, np.nan)),
            "peak_omega": np.nan,
            "t_peak": np.nan,
            "min_V": np.nan,
            "t_min_V": np.nan,
            "share_too_fast": np.nan,
            "message": f"T = {T:g} s is too short: choose a duration of at least {T_MIN:g} s.",
        }
    t = np.linspace(0.0, T, n)
    s = unicycle_along(control, T, t)
    t_mid = 0.5 * (t[:-1] + t[1:])
    mid = unicycle_along(control, T, t_mid)
    mid_omega = np.abs(mid["omega"])

    # The speed minimum decides whether the curve has a cusp; a fine grid finds it reliably.
    fine_t = np.linspace(0.0, T, 4001)
    fine = unicycle_along(control, T, fine_t)
    i_min = first_min(fine["V"])  # a symmetric curve: of its two equal extremes, the first
    min_V, t_min_V = float(fine["V"][i_min]), float(fine_t[i_min])
    mean_V = float(np.mean(fine["V"]))
    cusp = min_V < CUSP_FRACTION * mean_V
    w_fine = np.abs(fine["omega"])
    w_fine = np.where(np.isnan(w_fine), 0.0, w_fine)  # 0/0: stopped on a straight line
    i_peak = first_max(w_fine)

    too_fast = (mid_omega > omega_max) | (mid["V"] < CUSP_FRACTION * mean_V)
    ta = np.linspace(0.0, T, n_arrows)
    a = unicycle_along(control, T, ta)
    message = ""
    if cusp:
        message = (
            f"Cusp: the speed falls to {min_V:.2g} m/s ({100 * min_V / mean_V:.1f}% of its mean) "
            f"at t = {t_min_V:.2f} s, where the curve doubles back. The heading must flip there "
            "in an instant, so |ω| is unbounded: no unicycle can follow this curve."
        )
    return {
        **base,
        "t": t,
        "x": s["x"],
        "y": s["y"],
        "V": s["V"],
        "omega": s["omega"],
        "mid_omega": mid_omega,
        "too_fast": too_fast,
        "arrows": {"x": a["x"], "y": a["y"], "theta": a["theta"]},
        "peak_omega": float(w_fine[i_peak]),
        "t_peak": float(fine_t[i_peak]),
        "min_V": min_V,
        "t_min_V": t_min_V,
        "share_too_fast": float(np.mean(too_fast)),
        "message": message,
    }
