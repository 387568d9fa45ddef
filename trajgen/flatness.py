"""Differential flatness of the unicycle.

The flat output is the position ``z = (x, y)``. Heading, speed and turn rate follow from its
first two derivatives by algebra (lesson, chapter 4)::

    V     = sqrt(xd^2 + yd^2)
    theta = atan2(yd, xd)
    omega = (xd*ydd - yd*xdd) / (xd^2 + yd^2)

Both ``theta`` and ``omega`` are undefined where ``V = 0``; the functions here detect that and
raise :class:`FlatnessSingularity` instead of returning NaN or rounding noise like 1e15.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validate import finite_array, nonnegative, positive, real
from .polynomial import boundary_coeffs, poly_eval

#: Speeds below this [m/s] count as stopped: theta and omega are not defined there.
V_SINGULAR = 1e-6


class FlatnessSingularity(ValueError):
    """The speed is (numerically) zero, so heading and turn rate cannot be recovered."""


def flat_to_state_input(xd, yd, xdd, ydd, *, v_min: float = V_SINGULAR):
    """Recover heading, speed and turn rate of the unicycle from flat-output derivatives.

    Parameters
    ----------
    xd, yd : float or array_like
        First derivatives of x(t), y(t) [m/s].
    xdd, ydd : float or array_like
        Second derivatives [m/s^2]. All four broadcast together.
    v_min : float
        Speeds below this [m/s] raise :class:`FlatnessSingularity`.

    Returns
    -------
    theta : float or ndarray
        Heading [rad], in (-pi, pi].
    V : float or ndarray
        Forward speed [m/s], >= 0.
    omega : float or ndarray
        Turn rate [rad/s], counter-clockwise positive.

    Raises
    ------
    FlatnessSingularity
        Where ``V < v_min``: theta = atan2(0, 0) and omega = 0/0 are undefined.
    """
    xd, yd, xdd, ydd = np.broadcast_arrays(
        *(finite_array(n, v) for n, v in zip(("xd", "yd", "xdd", "ydd"), (xd, yd, xdd, ydd)))
    )
    V2 = xd * xd + yd * yd
    V = np.sqrt(V2)
    if np.any(V < v_min):
        where = np.flatnonzero(np.atleast_1d(V) < v_min)
        raise FlatnessSingularity(
            f"speed V = {np.atleast_1d(V)[where[0]]:.3g} m/s is below v_min = {v_min:g} "
            f"at {len(where)} of {V.size} points (first index {where[0]}): heading and turn rate "
            "are undefined when the robot stops; keep V > 0 or split the trajectory there"
        )
    theta = np.arctan2(yd, xd)
    omega = (xd * ydd - yd * xdd) / V2
    if theta.ndim == 0:
        return float(theta), float(V), float(omega)
    return theta, V, omega


def pose_to_flat(x, y, theta, V):
    """Boundary conditions of the flat output from a pose and a speed.

    The flatness map run backwards: ``xd = V cos(theta)``, ``yd = V sin(theta)``.

    Returns
    -------
    ndarray, shape (2, 2)
        ``[[x, y], [xd, yd]]``: position row, then velocity row.
    """
    x, y, theta = real("x", x), real("y", y), real("theta", theta)
    V = nonnegative("V", V)
    return np.array([[x, y], [V * np.cos(theta), V * np.sin(theta)]])


@dataclass(frozen=True)
class UnicycleState:
    """Flat outputs, their derivatives and the recovered state and inputs at times ``t``."""

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    xd: np.ndarray
    yd: np.ndarray
    xdd: np.ndarray
    ydd: np.ndarray
    theta: np.ndarray
    V: np.ndarray
    omega: np.ndarray


class UnicycleTrajectory:
    """Piecewise-polynomial flat outputs ``x(t), y(t)`` with the unicycle's state and inputs.

    Parameters
    ----------
    breaks : array_like, shape (n_seg + 1,)
        Segment boundaries [s], strictly increasing, starting at 0.
    coeffs : array_like, shape (n_seg, n_coeffs, 2)
        Per segment, coefficients in increasing powers of the *local* time ``t - breaks[i]``;
        last axis is (x, y).
    """

    def __init__(self, breaks, coeffs):
        self.breaks = finite_array("breaks", breaks, ndim=1)
        self.coeffs = finite_array("coeffs", coeffs, ndim=3)
        if len(self.breaks) != len(self.coeffs) + 1 or self.coeffs.shape[2] != 2:
            raise ValueError(
                f"`coeffs` must have shape ({len(self.breaks) - 1}, n, 2) for "
                f"{len(self.breaks)} breaks; got {self.coeffs.shape}"
            )
        if self.breaks[0] != 0 or np.any(np.diff(self.breaks) <= 0):
            raise ValueError(f"`breaks` must start at 0 and increase; got {self.breaks.tolist()}")

    @property
    def T(self) -> float:
        """Duration [s]."""
        return float(self.breaks[-1])

    @property
    def ax(self) -> np.ndarray:
        """x(t) coefficients of a single-segment trajectory (increasing powers)."""
        return self.coeffs[0, :, 0]

    @property
    def ay(self) -> np.ndarray:
        """y(t) coefficients of a single-segment trajectory (increasing powers)."""
        return self.coeffs[0, :, 1]

    def flat(self, t, derivative: int = 0) -> np.ndarray:
        """The ``derivative``-th derivative of (x, y) at ``t``; shape ``np.shape(t) + (2,)``."""
        t = finite_array("t", t)
        if np.any(t < -1e-12) or np.any(t > self.T * (1 + 1e-12)):
            raise ValueError(
                f"`t` must lie in [0, T] = [0, {self.T:g}]; got {t.min():g}..{t.max():g}"
            )
        seg = np.clip(np.searchsorted(self.breaks, t, side="right") - 1, 0, len(self.coeffs) - 1)
        out = np.empty(t.shape + (2,))
        for i in np.unique(seg):
            m = seg == i
            out[m] = poly_eval(self.coeffs[i], t[m] - self.breaks[i], derivative)
        return out

    def evaluate(self, t, *, v_min: float = V_SINGULAR) -> UnicycleState:
        """Flat outputs and recovered ``theta, V, omega`` at time(s) ``t`` in [0, T].

        Raises
        ------
        FlatnessSingularity
            If the speed vanishes at a requested time.
        """
        t = np.asarray(t, dtype=float)
        p, v, a = (self.flat(t, k) for k in range(3))
        theta, V, omega = flat_to_state_input(
            v[..., 0], v[..., 1], a[..., 0], a[..., 1], v_min=v_min
        )
        fields = dict(
            t=t,
            x=p[..., 0],
            y=p[..., 1],
            xd=v[..., 0],
            yd=v[..., 1],
            xdd=a[..., 0],
            ydd=a[..., 1],
            theta=theta,
            V=V,
            omega=omega,
        )
        if t.ndim == 0:  # a scalar time gives plain floats, like flat_to_state_input
            fields = {k: float(val) for k, val in fields.items()}
        return UnicycleState(**fields)

    def sample(self, n: int = 401) -> UnicycleState:
        """:meth:`evaluate` on ``n`` evenly spaced times covering [0, T]."""
        return self.evaluate(np.linspace(0.0, self.T, n))

    def __repr__(self) -> str:
        return f"UnicycleTrajectory(T={self.T:g}, segments={len(self.coeffs)})"


def _check_pose(name, pose):
    pose = finite_array(name, pose, shape=(4,))
    if pose[3] < 0:
        raise ValueError(f"`{name}` speed V must be >= 0 (no reversing); got {pose[3]}")
    return pose


def plan_unicycle(start, goal, T, via=None) -> UnicycleTrajectory:
    """Plan a unicycle trajectory by fitting cubic flat outputs (the lesson's pipeline).

    Parameters
    ----------
    start, goal : array_like, shape (4,)
        ``(x, y, theta, V)``: position [m], heading [rad] and speed [m/s] at ``t = 0`` and
        ``t = T``.
    T : float
        Duration [s], > 0.
    via : array_like, shape (2,), optional
        A point the path passes through. The time is split in proportion to the straight-line
        distances, and the velocity there is the average of the two chords' velocities
        (Catmull-Rom), so the two cubics join with continuous velocity.

    Returns
    -------
    UnicycleTrajectory

    Raises
    ------
    ValueError
        On bad arguments, or when start equals goal with zero speed at both ends (the robot
        would never move, so heading is undefined throughout).
    """
    start, goal = _check_pose("start", start), _check_pose("goal", goal)
    T = positive("T", T)
    if np.allclose(start[:2], goal[:2]) and start[3] == 0 and goal[3] == 0 and via is None:
        raise ValueError(
            f"`goal` must differ from `start` when both speeds are 0; got start={start.tolist()}, "
            f"goal={goal.tolist()}: the robot would not move, so its heading is undefined"
        )
    b0 = pose_to_flat(*start)
    b1 = pose_to_flat(*goal)
    if via is None:
        return UnicycleTrajectory([0.0, T], boundary_coeffs(b0, b1, T)[None])
    via = finite_array("via", via, shape=(2,))
    d0 = np.linalg.norm(via - b0[0])
    d1 = np.linalg.norm(b1[0] - via)
    if d0 == 0 or d1 == 0:
        raise ValueError(f"`via` must differ from start and goal positions; got {via.tolist()}")
    t_via = T * d0 / (d0 + d1)
    v_via = 0.5 * ((via - b0[0]) / t_via + (b1[0] - via) / (T - t_via))
    bm = np.array([via, v_via])
    c0 = boundary_coeffs(b0, bm, t_via)
    c1 = boundary_coeffs(bm, b1, T - t_via)
    return UnicycleTrajectory([0.0, t_via, T], np.stack([c0, c1]))
