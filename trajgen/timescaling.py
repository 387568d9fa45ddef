"""Time scaling: keep the path, change the clock.

A trajectory is a path plus a timing law. Stretching time uniformly, ``t' = k t``, leaves the
path, the heading and the curvature unchanged and divides the d-th time derivative by ``k**d``:
speed and turn rate scale by ``1/k``, accelerations by ``1/k**2``.

A uniform stretch slows the whole trajectory down for the one place where a limit binds. The
pointwise alternative (:func:`pointwise_clock`) slows down only where a limit needs it: along the
arc length ``s`` the speed becomes ``V~ = min(V, v_max, omega_max V / |omega|)``, and the new
clock is ``tau(s) = integral ds / V~``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._extrema import first_max
from ._validate import choice, finite_array, integer, positive, real
from .flatness import UnicycleTrajectory
from .piecewise import PiecewisePolynomial

#: Timing laws s(t) on [0, T] that start and end at rest: name -> (s, sdot, sddot) of u = t/T.
_LAWS = {
    "cubic": (
        lambda u: 3 * u**2 - 2 * u**3,
        lambda u: 6 * u - 6 * u**2,
        lambda u: 6 - 12 * u,
    ),
    "quintic": (
        lambda u: 10 * u**3 - 15 * u**4 + 6 * u**5,
        lambda u: 30 * u**2 - 60 * u**3 + 30 * u**4,
        lambda u: 60 * u - 180 * u**2 + 120 * u**3,
    ),
}
#: Peaks of sdot * T and |sddot| * T^2 for each law (at u = 1/2 and u = 0 / u = 1/2 - sqrt(3)/6).
_PEAKS = {"cubic": (1.5, 6.0), "quintic": (15 / 8, 10 / np.sqrt(3))}


def timing_law(t, T, law: str = "cubic"):
    """A rest-to-rest timing law ``s(t)`` with ``s(0) = 0``, ``s(T) = 1``, zero end speeds.

    The cubic is ``s = 3 (t/T)^2 - 2 (t/T)^3``; the quintic also has zero end accelerations.

    Parameters
    ----------
    t : float or array_like
        Time(s) in [0, T] [s].
    T : float
        Duration [s], > 0.
    law : {"cubic", "quintic"}

    Returns
    -------
    s, sdot, sddot : float or ndarray
        Path parameter [-], its rate [1/s] and its acceleration [1/s^2].

    Examples
    --------
    Half-way through, the cubic law is half-way along at its peak rate 1.5 / T:

    >>> s, sdot, sddot = timing_law(0.5, T=1.0)
    >>> float(s), float(sdot), float(sddot)
    (0.5, 1.5, 0.0)
    """
    T = positive("T", T)
    choice("law", law, _LAWS)
    u = finite_array("t", t) / T
    s, sd, sdd = _LAWS[law]
    return s(u), sd(u) / T, sdd(u) / T**2


def timing_law_peaks(T, law: str = "cubic"):
    """Peak ``sdot`` [1/s] and peak ``|sddot|`` [1/s^2] of :func:`timing_law`.

    Cubic: ``1.5/T`` and ``6/T^2``. Quintic: ``15/(8T)`` and ``10/(sqrt(3) T^2)``.

    Examples
    --------
    >>> timing_law_peaks(2.0)
    (0.75, 1.5)
    >>> [round(float(p), 6) for p in timing_law_peaks(1.0, "quintic")]
    [1.875, 5.773503]
    """
    T = positive("T", T)
    choice("law", law, _PEAKS)
    v, a = _PEAKS[law]
    return v / T, a / T**2


def straight_line_peak_speed(x0, xf, T, law: str = "cubic") -> float:
    """Peak speed [m/s] along ``x(s) = x0 + s (xf - x0)`` driven by a timing law over ``T``.

    For the cubic law this is ``1.5 |xf - x0| / T``: doubling T halves it.

    Examples
    --------
    >>> straight_line_peak_speed(0.0, 3.0, T=2.0), straight_line_peak_speed(0.0, 3.0, T=4.0)
    (2.25, 1.125)
    """
    return abs(real("xf", xf) - real("x0", x0)) * timing_law_peaks(T, law)[0]


def min_duration_for_speed(distance, v_max, law: str = "cubic") -> float:
    """Shortest ``T`` [s] for which a straight move of ``distance`` [m] keeps speed <= ``v_max``.

    Examples
    --------
    >>> min_duration_for_speed(3.0, v_max=1.5)
    3.0
    """
    distance = abs(real("distance", distance))
    return distance * timing_law_peaks(1.0, law)[0] / positive("v_max", v_max)


def retime_coeffs(coeffs, k) -> np.ndarray:
    """Coefficients (increasing powers) of ``p(t / k)``: the same curve, ``k`` times slower.

    ``a_i`` becomes ``a_i / k**i``, so the d-th derivative scales by ``1/k**d``.

    Examples
    --------
    The lesson's cubic, twice as slow:

    >>> retime_coeffs([0.0, 1.0, 2.0, -0.75], 2.0)
    array([ 0.     ,  0.5    ,  0.5    , -0.09375])
    """
    k = positive("k", k)
    c = finite_array("coeffs", coeffs)
    if c.ndim == 0 or len(c) == 0:
        raise ValueError(f"`coeffs` must be a non-empty array; got {coeffs!r}")
    scale = k ** -np.arange(len(c), dtype=float)
    return c * scale.reshape((-1,) + (1,) * (c.ndim - 1))


def retime(traj, k):
    """Uniform time stretch: same path, duration ``k * T``; V and omega scale by ``1/k``.

    Works on any piecewise polynomial (a :class:`~trajgen.UnicycleTrajectory` from
    :func:`~trajgen.plan_unicycle`, or a spline from :func:`~trajgen.min_derivative_trajectory`)
    and returns one of the same class. Note that the boundary speeds scale too (a trajectory that
    started at 0.5 m/s starts at ``0.5 / k``).

    Parameters
    ----------
    traj : PiecewisePolynomial
        The trajectory, ``UnicycleTrajectory`` included.
    k : float
        Stretch factor, > 0 (k > 1 is slower).

    Returns
    -------
    PiecewisePolynomial
        Of the class of ``traj``, with breaks ``k * traj.breaks``.

    Examples
    --------
    >>> traj = plan_unicycle((0, 0, 0, 1), (4, 0, 0, 1), 4.0)
    >>> slow = retime(traj, 2.0)
    >>> slow.T, round(slow.evaluate(4.0).V, 9)
    (8.0, 0.5)
    """
    if not isinstance(traj, PiecewisePolynomial):
        raise TypeError(
            f"`traj` must be a UnicycleTrajectory or another PiecewisePolynomial; "
            f"got {type(traj).__name__}"
        )
    k = positive("k", k)
    coeffs = np.stack([retime_coeffs(c, k) for c in traj.coeffs])
    return traj.with_pieces(traj.breaks * k, coeffs)


def _peak(traj: UnicycleTrajectory, f, n: int = 2001):
    """Maximum of ``f(state)`` over [0, T]: a dense grid, then a bounded 1-D refinement. Of
    equal peaks, the earliest."""
    t = np.linspace(0.0, traj.T, n)
    vals = f(traj.evaluate(t))
    i = first_max(vals)  # a symmetric trajectory peaks twice: the earliest
    lo, hi = t[max(i - 1, 0)], t[min(i + 1, n - 1)]
    if hi > lo:
        from scipy.optimize import minimize_scalar  # see trajgen/__init__.py

        res = minimize_scalar(
            lambda s: -float(f(traj.evaluate(s))),
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": 1e-10 * max(traj.T, 1.0)},
        )
        if -res.fun > vals[i]:
            return float(-res.fun), float(res.x)
    return float(vals[i]), float(t[i])


@dataclass(frozen=True)
class LimitReport:
    """Peak speed and turn rate of a trajectory against its limits."""

    peak_V: float
    t_peak_V: float
    peak_omega: float
    t_peak_omega: float
    v_max: float
    omega_max: float

    @property
    def speed_ok(self) -> bool:
        return self.peak_V <= self.v_max * (1 + 1e-9)

    @property
    def turn_ok(self) -> bool:
        return self.peak_omega <= self.omega_max * (1 + 1e-9)

    @property
    def feasible(self) -> bool:
        return self.speed_ok and self.turn_ok

    @property
    def stretch(self) -> float:
        """Smallest ``k >= 1`` whose uniform time stretch meets both limits.

        Both V and omega scale by ``1/k``, so ``k = max(1, peak V / v_max, peak |omega| /
        omega_max)``.
        """
        return max(1.0, self.peak_V / self.v_max, self.peak_omega / self.omega_max)


def check_limits(traj: UnicycleTrajectory, v_max, omega_max) -> LimitReport:
    """Peak ``V`` and ``|omega|`` over [0, T] against ``v_max`` [m/s] and ``omega_max`` [rad/s].

    The peaks are found on a dense grid, then refined by a bounded 1-D search.

    Returns
    -------
    LimitReport
        ``peak_V``, ``t_peak_V``, ``peak_omega``, ``t_peak_omega``, the limits, and the verdicts
        ``speed_ok``, ``turn_ok``, ``feasible`` and the ``stretch`` that would fix them.

    Raises
    ------
    FlatnessSingularity
        If the robot stops somewhere on the trajectory (omega is undefined there).

    Examples
    --------
    The homework breaks both limits: V peaks mid-way, omega near t = 1.4 s (and, by symmetry,
    equally near 13.6 s; the earliest is reported).

    >>> traj = plan_unicycle((0, 0, -np.pi / 2, 0.5), (5, 5, -np.pi / 2, 0.5), 15)
    >>> r = check_limits(traj, v_max=0.5, omega_max=1.0)
    >>> round(r.peak_V, 6), round(r.t_peak_V, 3), round(r.peak_omega, 3), round(r.t_peak_omega, 1)
    (0.901388, 7.5, 1.569, 1.4)
    >>> r.speed_ok, r.turn_ok, round(r.stretch, 6)
    (False, False, 1.802776)
    """
    v_max, omega_max = positive("v_max", v_max), positive("omega_max", omega_max)
    pv, tv = _peak(traj, lambda s: s.V)
    pw, tw = _peak(traj, lambda s: np.abs(s.omega))
    return LimitReport(pv, tv, pw, tw, v_max, omega_max)


def required_stretch(traj: UnicycleTrajectory, v_max, omega_max) -> float:
    """Smallest ``k >= 1`` such that ``retime(traj, k)`` meets both limits.

    Both V and omega scale by ``1/k``, so ``k = max(1, peak V / v_max, peak |omega| / omega_max)``
    (:attr:`LimitReport.stretch` of :func:`check_limits`).

    Examples
    --------
    The homework: the speed limit binds, k = sqrt(13) / 2.

    >>> traj = plan_unicycle((0, 0, -np.pi / 2, 0.5), (5, 5, -np.pi / 2, 0.5), 15)
    >>> round(required_stretch(traj, v_max=0.5, omega_max=1.0), 6)
    1.802776
    """
    return check_limits(traj, v_max, omega_max).stretch


def pointwise_speed(V, omega, v_max, omega_max):
    """Slow down only where a limit needs it: the speed and turn rate at each point of a path.

    ``V~ = min(V, v_max, omega_max V / |omega|)`` and ``omega~ = omega V~ / V``: the speed never
    rises, the turn rate stays within ``omega_max`` and the curvature ``omega / V`` is kept.
    Where ``omega = 0`` the robot drives straight and the turn-rate limit does not bind.

    Parameters
    ----------
    V : array_like
        Speed along the path [m/s], > 0 (a path that moves).
    omega : array_like
        Turn rate [rad/s], broadcastable with ``V``.
    v_max, omega_max : float
        Limits [m/s], [rad/s], > 0.

    Returns
    -------
    V_tilde, omega_tilde : ndarray
        Of the broadcast shape of ``V`` and ``omega``.

    Examples
    --------
    Straight and slow (kept), straight and fast (speed limit), turning hard (turn-rate limit):

    >>> V_t, w_t = pointwise_speed([0.3, 0.9, 0.2], [0.0, 0.0, 1.6], v_max=0.5, omega_max=1.0)
    >>> V_t.tolist(), w_t.tolist()
    ([0.3, 0.5, 0.125], [0.0, 0.0, 1.0])
    """
    V, omega = np.broadcast_arrays(finite_array("V", V), finite_array("omega", omega))
    if np.any(V <= 0):
        raise ValueError(f"`V` must be positive everywhere (a path that moves); got {V.min():g}")
    v_max, omega_max = positive("v_max", v_max), positive("omega_max", omega_max)
    turn = np.abs(omega)
    turning = np.full(V.shape, np.inf)  # omega = 0: no turn-rate limit on the speed
    with np.errstate(over="ignore"):  # a tiny |omega| binds as little as none
        np.divide(omega_max * V, turn, out=turning, where=turn > 0)
    V_tilde = np.minimum(np.minimum(V, v_max), turning)
    return V_tilde, omega * (V_tilde / V)


def arc_length_clock(s, V_tilde) -> np.ndarray:
    """The clock of a path driven at speed ``V_tilde(s)``: ``tau(s) = integral_0^s ds' / V~``.

    Integrated with the trapezoid rule over the samples.

    Parameters
    ----------
    s : array_like, shape (n,)
        Arc length at the samples [m], increasing, n >= 2.
    V_tilde : array_like, shape (n,)
        Speed at the samples [m/s], > 0.

    Returns
    -------
    ndarray, shape (n,)
        Time [s] at which each sample is reached; ``tau[0] = 0``.

    Examples
    --------
    Two metres at 0.5 m/s, then one at 1 m/s (the speed changes linearly in between):

    >>> arc_length_clock([0.0, 2.0, 3.0], [0.5, 0.5, 1.0]).tolist()
    [0.0, 4.0, 5.5]
    """
    s = finite_array("s", s, ndim=1)
    V_tilde = finite_array("V_tilde", V_tilde, shape=(len(s),))
    if len(s) < 2 or np.any(np.diff(s) <= 0):
        raise ValueError(f"`s` must have at least 2 increasing samples; got {s.tolist()[:8]}")
    if np.any(V_tilde <= 0):
        raise ValueError(f"`V_tilde` must be positive; got {V_tilde.min():g}")
    from scipy.integrate import cumulative_trapezoid  # see trajgen/__init__.py

    return cumulative_trapezoid(1.0 / V_tilde, s, initial=0.0)


@dataclass(frozen=True)
class PointwiseClock:
    """A trajectory slowed down only where a limit needs it, sampled (:func:`pointwise_clock`).

    Attributes
    ----------
    t : ndarray, shape (n,)
        Original times of the samples [s].
    s : ndarray, shape (n,)
        Arc length [m].
    V, omega : ndarray, shape (n,)
        Original speed [m/s] and turn rate [rad/s].
    V_tilde, omega_tilde : ndarray, shape (n,)
        Rescaled speed and turn rate.
    tau : ndarray, shape (n,)
        The new clock: time at which each sample is reached [s].
    """

    t: np.ndarray
    s: np.ndarray
    V: np.ndarray
    omega: np.ndarray
    V_tilde: np.ndarray
    omega_tilde: np.ndarray
    tau: np.ndarray

    @property
    def length(self) -> float:
        """Arc length of the path [m]."""
        return float(self.s[-1])

    @property
    def T(self) -> float:
        """Duration on the new clock [s]."""
        return float(self.tau[-1])


def pointwise_clock(traj: UnicycleTrajectory, v_max, omega_max, n: int = 20001) -> PointwiseClock:
    """Retime a trajectory pointwise: slow down only where ``v_max`` or ``omega_max`` needs it.

    The trajectory is sampled at ``n`` times; its arc length ``s`` is the integral of ``V dt``,
    the speed along it becomes ``V~`` (:func:`pointwise_speed`) and the new clock is ``tau(s)``
    (:func:`arc_length_clock`), both with the trapezoid rule. The same path is driven; only
    where the original moves faster than a limit allows does it take longer. Unlike a uniform
    stretch, the speed is not lowered where the limits already hold.

    Parameters
    ----------
    traj : UnicycleTrajectory
        The trajectory; it must not stop on the way.
    v_max, omega_max : float
        Limits [m/s], [rad/s].
    n : int
        Samples, >= 2; the duration converges as ``1/n**2``.

    Returns
    -------
    PointwiseClock
        ``.length`` the arc length, ``.T`` the new duration.

    Examples
    --------
    The homework: 8.494 m of path, about 20.11 s instead of 27.04 s for the uniform stretch.

    >>> traj = plan_unicycle((0, 0, -np.pi / 2, 0.5), (5, 5, -np.pi / 2, 0.5), 15)
    >>> c = pointwise_clock(traj, v_max=0.5, omega_max=1.0)
    >>> round(c.length, 3), round(c.T, 2), round(required_stretch(traj, 0.5, 1.0) * traj.T, 2)
    (8.494, 20.11, 27.04)
    >>> round(float(c.V_tilde.max()), 9), round(float(np.abs(c.omega_tilde).max()), 9)
    (0.5, 1.0)
    """
    if not isinstance(traj, UnicycleTrajectory):
        raise TypeError(f"`traj` must be a UnicycleTrajectory; got {type(traj).__name__}")
    n = integer("n", n, 2)
    t = np.linspace(0.0, traj.T, n)
    state = traj.evaluate(t)
    from scipy.integrate import cumulative_trapezoid  # see trajgen/__init__.py

    s = cumulative_trapezoid(state.V, t, initial=0.0)
    V_tilde, omega_tilde = pointwise_speed(state.V, state.omega, v_max, omega_max)
    tau = arc_length_clock(s, V_tilde)
    return PointwiseClock(t, s, state.V, state.omega, V_tilde, omega_tilde, tau)
