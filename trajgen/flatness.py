"""Differential flatness of the unicycle.

The flat output is the position ``z = (x, y)``. Heading, speed and turn rate follow from its
first two derivatives by algebra (lesson, chapter 4)::

    V     = sqrt(xd^2 + yd^2)
    theta = atan2(yd, xd)
    omega = (xd*ydd - yd*xdd) / (xd^2 + yd^2)

Both ``theta`` and ``omega`` are undefined where the robot stops. "Stopped" means
``V < V_SINGULAR`` everywhere in the library; what happens there is the caller's choice
(``at_rest``): raise :class:`FlatnessSingularity` (the default, for computation) or return NaN
heading and turn rate (for plots), never rounding noise like 1e15.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._extrema import first_min
from ._validate import choice, finite_array, nonnegative, positive, real
from .piecewise import PiecewisePolynomial
from .polynomial import boundary_coeffs

#: Speeds below this [m/s] count as stopped: theta and omega are not defined there. Far above
#: the rounding noise of a speed that should be zero (1e-16), far below any real speed.
V_SINGULAR = 1e-6
#: What the flatness map does where the robot stops: raise, or NaN heading and turn rate.
AT_REST = ("raise", "nan")


class FlatnessSingularity(ValueError):
    """The speed is (numerically) zero, so heading and turn rate cannot be recovered."""


class NoMotionError(ValueError):
    """Start equals goal and both speeds are zero: the robot never moves, so it has no heading."""


class ViaPointError(ValueError):
    """The via point coincides with the start or the goal position."""


def flat_to_state_input(xd, yd, xdd, ydd, *, v_min: float = V_SINGULAR, at_rest: str = "raise"):
    """Recover heading, speed and turn rate of the unicycle from flat-output derivatives.

    Parameters
    ----------
    xd, yd : float or array_like
        First derivatives of x(t), y(t) [m/s].
    xdd, ydd : float or array_like
        Second derivatives [m/s^2]. All four broadcast together.
    v_min : float
        Speeds below this [m/s] count as stopped.
    at_rest : {"raise", "nan"}
        Where the robot is stopped: raise :class:`FlatnessSingularity`, or return NaN for
        theta and omega there (V is still returned).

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
        With ``at_rest="raise"``, where ``V < v_min``: theta = atan2(0, 0) and omega = 0/0 are
        undefined.

    Examples
    --------
    Driving north-east at sqrt(2) m/s while turning left:

    >>> theta, V, omega = flat_to_state_input(1.0, 1.0, -1.0, 1.0)
    >>> round(theta, 6), round(V, 6), round(omega, 6)
    (0.785398, 1.414214, 1.0)

    A stop raises, unless NaN is asked for:

    >>> flat_to_state_input([1.0, 0.0], [0.0, 0.0], 0.0, 1.0, at_rest="nan")
    (array([ 0., nan]), array([1., 0.]), array([ 1., nan]))
    """
    choice("at_rest", at_rest, AT_REST)
    xd, yd, xdd, ydd = np.broadcast_arrays(
        *(finite_array(n, v) for n, v in zip(("xd", "yd", "xdd", "ydd"), (xd, yd, xdd, ydd)))
    )
    V2 = xd * xd + yd * yd
    V = np.sqrt(V2)
    stopped = V < v_min
    if at_rest == "raise" and np.any(stopped):
        where = np.flatnonzero(np.atleast_1d(stopped))
        raise FlatnessSingularity(
            f"speed V = {np.atleast_1d(V)[where[0]]:.3g} m/s is below v_min = {v_min:g} "
            f"at {len(where)} of {V.size} points (first index {where[0]}): heading and turn rate "
            "are undefined when the robot stops; keep V > 0 or split the trajectory there"
        )
    with np.errstate(divide="ignore", invalid="ignore"):
        theta = np.where(stopped, np.nan, np.arctan2(yd, xd))
        omega = np.where(stopped, np.nan, (xd * ydd - yd * xdd) / V2)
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

    Examples
    --------
    Heading north at 2 m/s from (1, 0):

    >>> np.round(pose_to_flat(1.0, 0.0, np.pi / 2, 2.0), 12)
    array([[1., 0.],
           [0., 2.]])
    """
    x, y, theta = real("x", x), real("y", y), real("theta", theta)
    V = nonnegative("V", V)
    return np.array([[x, y], [V * np.cos(theta), V * np.sin(theta)]])


def side_slip(x, y, theta, t) -> np.ndarray:
    """The sideways velocity ``xd sin(theta) - yd cos(theta)`` of a sampled motion [m/s].

    Zero where the motion obeys the unicycle's no-side-slip constraint (lesson, chapter 3):
    the robot moves only along its heading. The velocity is estimated from the samples with
    :func:`numpy.gradient` (central differences inside, one-sided at the two ends).

    Parameters
    ----------
    x, y, theta : array_like, shape (n,)
        Position [m] and heading [rad] at the sample times; the heading may be wrapped or not.
    t : array_like, shape (n,)
        Sample times [s], increasing, n >= 2.

    Returns
    -------
    ndarray, shape (n,)
        Positive when the robot slides to its right.

    Examples
    --------
    Driving along x facing x: no slip. Facing y on the same motion: 1 m/s to the right.

    >>> t = np.linspace(0.0, 2.0, 5)
    >>> side_slip(t, 0 * t, 0 * t, t).tolist(), side_slip(t, 0 * t, 0 * t + np.pi / 2, t).tolist()
    ([0.0, 0.0, 0.0, 0.0, 0.0], [1.0, 1.0, 1.0, 1.0, 1.0])
    """
    t = finite_array("t", t, ndim=1)
    if len(t) < 2 or np.any(np.diff(t) <= 0):
        raise ValueError(f"`t` must have at least 2 increasing samples; got {t.tolist()[:8]}")
    x, y, theta = (
        finite_array(n, v, shape=(len(t),)) for n, v in (("x", x), ("y", y), ("theta", theta))
    )
    xd, yd = np.gradient(x, t), np.gradient(y, t)
    return xd * np.sin(theta) - yd * np.cos(theta)


def drivable(x, y, theta, t, tol) -> bool:
    """Whether a sampled motion is drivable by a unicycle: ``|side_slip| <= tol`` at every sample.

    Parameters
    ----------
    x, y, theta, t : array_like, shape (n,)
        As for :func:`side_slip`.
    tol : float
        Largest sideways speed accepted [m/s], >= 0 (differences of samples are not exact).

    Examples
    --------
    A quarter circle driven with the heading along it, and the same circle facing east:

    >>> t = np.linspace(0.0, np.pi / 2, 201)
    >>> drivable(np.sin(t), 1 - np.cos(t), t, t, tol=0.01)
    True
    >>> drivable(np.sin(t), 1 - np.cos(t), 0 * t, t, tol=0.01)
    False
    """
    tol = nonnegative("tol", tol)
    return bool(np.max(np.abs(side_slip(x, y, theta, t))) <= tol)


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


class UnicycleTrajectory(PiecewisePolynomial):
    """Piecewise-polynomial flat outputs ``x(t), y(t)`` with the unicycle's state and inputs.

    A :class:`~trajgen.piecewise.PiecewisePolynomial` with two coordinates, (x, y): ``traj(t,
    k)`` (or its alias ``traj.flat(t, k)``) is the k-th derivative of the position, and
    :meth:`evaluate` adds heading, speed and turn rate by flatness.

    Parameters
    ----------
    breaks : array_like, shape (n_seg + 1,)
        Segment boundaries [s], strictly increasing, starting at 0.
    coeffs : array_like, shape (n_seg, n_coeffs, 2)
        Per segment, coefficients in increasing powers of the *local* time ``t - breaks[i]``;
        last axis is (x, y).

    Examples
    --------
    A straight run along x at 1 m/s for 2 s:

    >>> traj = UnicycleTrajectory([0.0, 2.0], [[[0.0, 0.0], [1.0, 0.0]]])
    >>> traj(1.0)
    array([1., 0.])
    >>> s = traj.evaluate(1.0)
    >>> s.x, s.theta, s.V, s.omega
    (1.0, 0.0, 1.0, 0.0)
    """

    dim = 2

    @property
    def ax(self) -> np.ndarray:
        """x(t) coefficients of a single-segment trajectory (increasing powers)."""
        return self.coeffs[0, :, 0]

    @property
    def ay(self) -> np.ndarray:
        """y(t) coefficients of a single-segment trajectory (increasing powers)."""
        return self.coeffs[0, :, 1]

    def flat(self, t, derivative: int = 0) -> np.ndarray:
        """The ``derivative``-th derivative of (x, y) at ``t``: ``traj(t, derivative)``.

        Returns
        -------
        ndarray, shape ``np.shape(t) + (2,)``
        """
        return self(t, derivative)

    def evaluate(self, t, *, v_min: float = V_SINGULAR, at_rest: str = "raise") -> UnicycleState:
        """Flat outputs and recovered ``theta, V, omega`` at time(s) ``t`` in [0, T].

        Parameters
        ----------
        t : float or array_like
            Time(s) [s]; a scalar gives plain floats.
        v_min, at_rest
            As in :func:`flat_to_state_input`.

        Raises
        ------
        FlatnessSingularity
            If the speed vanishes at a requested time and ``at_rest="raise"``.

        Examples
        --------
        Rest to rest: the ends are stops, where heading and turn rate are undefined.

        >>> traj = plan_unicycle((0, 0, 0, 0), (1, 1, 0, 0), 3.0)
        >>> s = traj.evaluate([0.0, 1.5], at_rest="nan")
        >>> s.V.round(6).tolist(), np.isnan(s.theta).tolist()
        ([0.0, 0.707107], [True, False])
        >>> traj.evaluate(0.0)
        Traceback (most recent call last):
        ...
        trajgen.flatness.FlatnessSingularity: speed V = ... m/s is below v_min = 1e-06 ...
        """
        t = np.asarray(t, dtype=float)
        p, v, a = self.derivatives(t, 2)
        theta, V, omega = flat_to_state_input(
            v[..., 0], v[..., 1], a[..., 0], a[..., 1], v_min=v_min, at_rest=at_rest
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

    def sample(self, n: int = 401, **kwargs) -> UnicycleState:
        """:meth:`evaluate` on ``n`` evenly spaced times covering [0, T]."""
        return self.evaluate(np.linspace(0.0, self.T, n), **kwargs)

    def slowest(self) -> tuple[float, float]:
        """Lowest speed [m/s] inside (0, T) and when [s], exactly.

        On each piece the squared speed is a polynomial, so its interior minima are real roots
        of its derivative where its second derivative is >= 0; the inner knots are candidates
        too. The two ends are not (their speeds are the boundary conditions).

        Returns
        -------
        V, t : float
            NaN, NaN when the speed has no minimum inside (for instance when it only rises).

        Examples
        --------
        Out at 1 m/s along +x and back at 1 m/s along -x: the robot stops half-way.

        >>> traj = plan_unicycle((0, 0, 0, 1), (0, 0, np.pi, 1), 4.0)
        >>> V, t = traj.slowest()
        >>> round(V, 9), round(t, 9)
        (0.0, 2.0)
        """
        P = np.polynomial.Polynomial
        cand = [self.breaks[1:-1]]
        for i, (t0, h) in enumerate(zip(self.breaks[:-1], self.durations)):
            v2 = P(self.coeffs[i, :, 0]).deriv() ** 2 + P(self.coeffs[i, :, 1]).deriv() ** 2
            r = v2.deriv().roots()
            tau = np.real(r[(np.abs(np.imag(r)) < 1e-9) & (np.real(r) > 0) & (np.real(r) < h)])
            cand.append(t0 + tau[v2.deriv(2)(tau) >= 0])  # minima, not maxima
        t = np.concatenate(cand)
        if t.size == 0:
            return float("nan"), float("nan")
        # The speed from the velocity itself: sqrt of a rounded V^2 would leave 1e-8 at a stop.
        speed = np.linalg.norm(self(t, 1), axis=-1)
        i = first_min(speed, order=t)  # a symmetric trajectory is slowest twice: the earliest
        return float(speed[i]), float(t[i])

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
    NoMotionError
        When start equals goal with zero speed at both ends (the robot would never move, so
        heading is undefined throughout).
    ViaPointError
        When ``via`` coincides with the start or the goal position.
    ValueError
        On other bad arguments (both errors above are ValueErrors too).

    Examples
    --------
    The lesson's homework: (0, 0) to (5, 5), heading south at 0.5 m/s at both ends, in 15 s.

    >>> traj = plan_unicycle((0, 0, -np.pi / 2, 0.5), (5, 5, -np.pi / 2, 0.5), 15)
    >>> np.allclose(traj.ax, [0, 0, 1 / 15, -2 / 675])
    True
    >>> np.allclose(traj.ay, [0, -1 / 2, 1 / 6, -1 / 135])
    True
    >>> round(traj.evaluate(7.5).V, 6)
    0.901388
    """
    start, goal = _check_pose("start", start), _check_pose("goal", goal)
    T = positive("T", T)
    if np.allclose(start[:2], goal[:2]) and start[3] == 0 and goal[3] == 0 and via is None:
        raise NoMotionError(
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
        raise ViaPointError(f"`via` must differ from start and goal positions; got {via.tolist()}")
    t_via = T * d0 / (d0 + d1)
    v_via = 0.5 * ((via - b0[0]) / t_via + (b1[0] - via) / (T - t_via))
    bm = np.array([via, v_via])
    c0 = boundary_coeffs(b0, bm, t_via)
    c1 = boundary_coeffs(bm, b1, T - t_via)
    return UnicycleTrajectory([0.0, t_via, T], np.stack([c0, c1]))
