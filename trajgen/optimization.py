"""Trajectory optimization: minimum-derivative splines through waypoints, and a direct method.

Two halves of the lesson's chapter 7:

* **Flatness meets optimization.** Piecewise polynomials are linear in their coefficients, so
  "integral of the squared r-th derivative" is a quadratic ``a^T Q a`` and the waypoint,
  continuity and end conditions are linear, ``A a = b``: a quadratic program.
  :func:`min_derivative_trajectory` solves it for minimum acceleration (r = 2), jerk (r = 3) or
  snap (r = 4), either through the dense KKT system (``method="dense"``, the readable version)
  or through a banded system whose cost grows linearly with the number of segments
  (``method="banded"``, the default).
* **The direct method.** :func:`direct_min_effort` discretizes the unicycle at N steps with
  forward Euler and hands the resulting nonlinear program to :func:`scipy.optimize.minimize`.

Polynomial coefficients are in **increasing** powers of the *local* time ``t - breaks[i]`` of
their segment; global time on many segments would ruin the conditioning.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass
from functools import cache

import numpy as np
from scipy.linalg import solveh_banded
from scipy.optimize import minimize

from ._validate import choice, finite_array, nonnegative, positive
from .polynomial import boundary_matrix, derivative_row

#: Cost orders: 2 = minimum acceleration, 3 = minimum jerk, 4 = minimum snap.
ORDERS = {2: "acceleration", 3: "jerk", 4: "snap"}


def _falling(j, k):
    """``j! / (j - k)!`` (0 where j < k): the factor that the k-th derivative puts on ``t^j``."""
    j = np.asarray(j)
    out = np.ones(j.shape)
    for m in range(k):
        out = out * (j - m)
    return np.where(j >= k, out, 0.0)


def _check_order(order) -> int:
    if isinstance(order, bool) or not isinstance(order, numbers.Integral):
        raise TypeError(f"`order` must be an integer; got {type(order).__name__} {order!r}")
    order = int(order)
    if order not in ORDERS:
        raise ValueError(f"`order` must be one of {sorted(ORDERS)}; got {order}")
    return order


def _check_derivative(derivative) -> int:
    if isinstance(derivative, bool) or not isinstance(derivative, numbers.Integral):
        raise TypeError(
            f"`derivative` must be an integer; got {type(derivative).__name__} {derivative!r}"
        )
    if derivative < 0:
        raise ValueError(f"`derivative` must be >= 0; got {derivative}")
    return int(derivative)


class PiecewisePolynomial:
    """A piecewise polynomial in local time, with the cost it was optimized for.

    Parameters
    ----------
    breaks : array_like, shape (N + 1,)
        Segment boundaries [s], strictly increasing, starting at 0.
    coeffs : array_like, shape (N, n_coeffs, d)
        Per segment, coefficients in increasing powers of the local time ``t - breaks[i]``;
        last axis is the coordinate.
    order : int, optional
        The derivative whose squared integral :meth:`cost` measures.
    scalar : bool
        If true (1-D waypoints), values have shape ``np.shape(t)`` instead of
        ``np.shape(t) + (d,)`` with d = 1.
    """

    def __init__(self, breaks, coeffs, order: int | None = None, *, scalar: bool = False):
        self.breaks = finite_array("breaks", breaks, ndim=1)
        self.coeffs = finite_array("coeffs", coeffs, ndim=3)
        if len(self.breaks) != len(self.coeffs) + 1:
            raise ValueError(
                f"`coeffs` must have shape ({len(self.breaks) - 1}, n, d) for "
                f"{len(self.breaks)} breaks; got {self.coeffs.shape}"
            )
        if self.breaks[0] != 0 or np.any(np.diff(self.breaks) <= 0):
            raise ValueError(f"`breaks` must start at 0 and increase; got {self.breaks.tolist()}")
        self.order = None if order is None else _check_order(order)
        self.scalar = bool(scalar) and self.coeffs.shape[2] == 1

    @property
    def T(self) -> float:
        """Duration [s]."""
        return float(self.breaks[-1])

    @property
    def durations(self) -> np.ndarray:
        """Segment durations [s], shape (N,)."""
        return np.diff(self.breaks)

    def __call__(self, t, derivative: int = 0) -> np.ndarray:
        """The ``derivative``-th time derivative at ``t``.

        Parameters
        ----------
        t : float or array_like
            Time(s) in [0, T] [s]. A knot belongs to the segment that starts there.
        derivative : int
            0 = position, 1 = velocity, ...

        Returns
        -------
        ndarray
            Shape ``np.shape(t) + (d,)``: ``(len(t), d)`` for a 1-D array of times, ``(d,)``
            for a scalar time (without the last axis for 1-D waypoints).
        """
        k = _check_derivative(derivative)
        t = finite_array("t", t)
        tol = 1e-12 * max(self.T, 1.0)
        if t.size and (t.min() < -tol or t.max() > self.T + tol):
            raise ValueError(
                f"`t` must lie in [0, T] = [0, {self.T:g}]; got {t.min():g}..{t.max():g}"
            )
        n_seg, n_coef, d = self.coeffs.shape
        seg = np.clip(np.searchsorted(self.breaks, t.ravel(), side="right") - 1, 0, n_seg - 1)
        tau = t.ravel() - self.breaks[seg]
        out = np.zeros((tau.size, d))
        for j in range(n_coef - 1, k - 1, -1):  # Horner on the k-th derivative, highest power first
            out = out * tau[:, None] + self.coeffs[seg, j] * _falling(j, k)
        out = out.reshape(t.shape + (d,))
        return out[..., 0] if self.scalar else out

    def cost(self, order: int | None = None) -> float:
        """Integral over [0, T] of the squared ``order``-th derivative, summed over coordinates.

        Parameters
        ----------
        order : int, optional
            Defaults to the order the trajectory was optimized for.
        """
        order = self.order if order is None else _check_order(order)
        if order is None:
            raise ValueError("`order` must be given for a trajectory built without one; got None")
        h = self.durations
        n_coef = self.coeffs.shape[1]
        # Normalized local time u = tau / h: c_j = a_j h^j, and the cost is h^(1-2r) c^T Q(1) c.
        c = self.coeffs * h[:, None, None] ** np.arange(n_coef)[None, :, None]
        Q1 = snap_cost_matrix(1.0, order, n_coef)
        per_seg = np.einsum("sjd,jk,skd->s", c, Q1, c)
        return float(np.sum(per_seg * h ** (1.0 - 2 * order)))

    def __repr__(self) -> str:
        name = ORDERS.get(self.order, "unknown")
        return (
            f"PiecewisePolynomial(T={self.T:g}, segments={len(self.coeffs)}, "
            f"dim={self.coeffs.shape[2]}, minimum {name})"
        )


# --------------------------------------------------------------------------------------------
# The readable version: a QP solved through its dense KKT system
# --------------------------------------------------------------------------------------------


def snap_cost_matrix(T, order: int, n_coeffs: int) -> np.ndarray:
    """The matrix Q of one segment's cost ``integral_0^T (x^(order)(t))^2 dt = a^T Q a``.

    With ``x(t) = sum_j a_j t^j`` the ``order``-th derivative is ``sum_j f_j a_j t^(j-order)``
    with ``f_j = j! / (j - order)!``, so ``Q[j, k] = f_j f_k T^p / p`` with
    ``p = j + k - 2 order + 1`` (and 0 where j or k is below ``order``).

    Parameters
    ----------
    T : float
        Segment duration [s], > 0.
    order : int
        Derivative in the cost: 2 acceleration, 3 jerk, 4 snap.
    n_coeffs : int
        Coefficients per segment (degree + 1).

    Returns
    -------
    ndarray, shape (n_coeffs, n_coeffs)
        Symmetric, positive semidefinite; rank ``n_coeffs - order``.
    """
    T = positive("T", T)
    order = _check_order(order)
    if isinstance(n_coeffs, bool) or not isinstance(n_coeffs, numbers.Integral) or n_coeffs < 1:
        raise ValueError(f"`n_coeffs` must be a positive integer; got {n_coeffs!r}")
    j = np.arange(n_coeffs)
    f = _falling(j, order)
    p = j[:, None] + j[None, :] - 2 * order + 1
    live = (j[:, None] >= order) & (j[None, :] >= order)
    ps = np.where(live, p, 1)
    return np.where(live, np.outer(f, f) * T ** ps.astype(float) / ps, 0.0)


def kkt_solve(Q, A, b) -> np.ndarray:
    """Solve ``min a^T Q a  subject to  A a = b`` through the KKT system.

    Setting the gradient of the Lagrangian ``a^T Q a + lam^T (A a - b)`` to zero and adding
    the constraints gives the square system::

        [[2Q, A^T],   [a  ]   [0]
         [A,  0  ]] @ [lam] = [b]

    Parameters
    ----------
    Q : array_like, shape (n, n)
        Symmetric positive semidefinite, positive definite on the null space of A.
    A : array_like, shape (m, n)
        Constraint rows, full row rank, m <= n.
    b : array_like, shape (m,) or (m, d)
        Right-hand sides; one column per coordinate.

    Returns
    -------
    ndarray, shape (n,) or (n, d)
        The minimizer ``a``.
    """
    Q = finite_array("Q", Q, ndim=2)
    A = finite_array("A", A, ndim=2)
    b = finite_array("b", b)
    n = Q.shape[0]
    m = A.shape[0]
    if Q.shape != (n, n):
        raise ValueError(f"`Q` must be square; got shape {Q.shape}")
    if A.shape[1] != n:
        raise ValueError(f"`A` must have {n} columns to match `Q`; got shape {A.shape}")
    if b.ndim not in (1, 2) or b.shape[0] != m:
        raise ValueError(f"`b` must have {m} rows to match `A`; got shape {b.shape}")
    K = np.block([[2 * Q, A.T], [A, np.zeros((m, m))]])
    rhs = np.concatenate([np.zeros((n,) + b.shape[1:]), b])
    return np.linalg.solve(K, rhs)[:n]


def _dense(waypoints, h, r):
    """Minimum-derivative coefficients via the dense KKT system; shape (N, 2r, d)."""
    N, d = len(h), waypoints.shape[1]
    nc = 2 * r  # degree 2r - 1 per segment
    Q = np.zeros((N * nc, N * nc))
    for i in range(N):
        Q[i * nc : (i + 1) * nc, i * nc : (i + 1) * nc] = snap_cost_matrix(h[i], r, nc)

    rows, rhs = [], []

    def row(pieces):
        """A constraint row from {segment: coefficient row}."""
        out = np.zeros(N * nc)
        for i, piece in pieces.items():
            out[i * nc : (i + 1) * nc] += piece
        return out

    # Waypoints: each segment starts at its waypoint, the last one also ends at the goal.
    for i in range(N):
        rows.append(row({i: derivative_row(nc, 0.0, 0)}))
        rhs.append(waypoints[i])
    rows.append(row({N - 1: derivative_row(nc, h[-1], 0)}))
    rhs.append(waypoints[N])
    # Continuity of derivatives 0..r-1 where segment i-1 ends and segment i begins.
    for i in range(1, N):
        for k in range(r):
            rows.append(row({i - 1: derivative_row(nc, h[i - 1], k), i: -derivative_row(nc, 0, k)}))
            rhs.append(np.zeros(d))
    # Rest at both ends: derivatives 1..r-1 are zero.
    for k in range(1, r):
        rows.append(row({0: derivative_row(nc, 0.0, k)}))
        rhs.append(np.zeros(d))
        rows.append(row({N - 1: derivative_row(nc, h[-1], k)}))
        rhs.append(np.zeros(d))

    a = kkt_solve(Q, np.array(rows), np.array(rhs))
    return a.reshape(N, nc, d)


# --------------------------------------------------------------------------------------------
# The fast version: a banded system, linear in the number of segments
# --------------------------------------------------------------------------------------------


@cache
def _hermite_tables(r):
    """The Hermite form of one segment in normalized time ``u`` on [0, 1].

    A polynomial of degree 2r-1 is fixed by its u-derivatives 0..r-1 at both ends,
    ``data = [d0_0..d0_{r-1}, d1_0..d1_{r-1}]``; its coefficients are ``H @ data``.

    Returns
    -------
    H : ndarray, shape (2r, 2r)
        Data to coefficients (increasing powers of u).
    G : ndarray, shape (2r, 2r)
        The cost in data form: ``integral_0^1 (d^r p / du^r)^2 du = data^T G data``.
    """
    H = np.linalg.inv(boundary_matrix(r, r, 1.0))
    G = H.T @ snap_cost_matrix(1.0, r, 2 * r) @ H
    G = 0.5 * (G + G.T)
    H.flags.writeable = G.flags.writeable = False  # cached: shared by every call
    return H, G


def _scales(q, r):
    """``q ** (k - r + 1/2)`` for k = 1..r-1, shape (r-1, len(q)): one square root, then divisions
    (a third of the time of ``**`` with fractional exponents on long arrays)."""
    out = np.empty((r - 1, len(q)))
    out[-1] = 1.0 / np.sqrt(q)
    for k in range(r - 3, -1, -1):
        out[k] = out[k + 1] / q
    return out


def _banded(waypoints, h, r):
    """Minimum-derivative coefficients via a banded Cholesky solve; shape (N, 2r, d).

    Each segment is written in Hermite form, by its derivatives 0..r-1 at both ends, so the
    waypoints, rest at both ends and continuity up to derivative r-1 hold by construction. The
    unknowns left are the derivatives 1..r-1 at the N-1 interior knots, and the cost is a
    quadratic in them: setting its gradient to zero gives a symmetric positive definite system,
    block tridiagonal with (r-1) x (r-1) blocks, since each segment couples only its two knots.
    (Its equations say that derivatives r..2r-2 are continuous too: the optimum is the spline
    of degree 2r-1.)

    Scaling: the unknown at knot i for derivative k is ``z = x^(k)(t_i) s_i^(k - r + 1/2)``,
    with ``s_i`` the geometric mean of the two durations around the knot. With equal durations
    every matrix entry is then a pure number, whatever the time scale.

    Arrays keep the segment index last, so that every operation runs over long rows; the
    result is a transposed view of that layout, not a copy.
    """
    N, d = len(h), waypoints.shape[1]
    m = r - 1  # unknown derivatives per knot
    H, G = _hermite_tables(r)
    s = np.empty(N + 1)
    s[0], s[-1] = h[0], h[-1]
    s[1:-1] = np.sqrt(h[:-1] * h[1:])
    # u-data of segment i = h_i^k x^(k) = h_i^(r-1/2) (h_i/s)^(k-r+1/2) z; the cost of segment i is
    # h_i^(1-2r) data^T G data, so in z the segment matrix is diag(g) G diag(g) with
    # g = (h_i / s)^(k - r + 1/2) on the unknowns and g = h_i^(1/2 - r) on the two positions.
    gl = _scales(h / s[:-1], r)  # (m, N), left end of each segment
    gr = _scales(h / s[1:], r)  # (m, N), right end
    hs = h ** (r - 0.5)
    gp = 1.0 / hs  # (N,), on the positions
    L, R = slice(1, r), slice(r + 1, 2 * r)  # unknown entries of the left / right end data
    wT = np.ascontiguousarray(waypoints.T)  # (d, N + 1)

    data = np.empty((2 * r, d, N))  # Hermite data per segment
    data[0] = wT[:, :-1]
    data[r] = wT[:, 1:]
    data[L, :, 0] = 0.0  # rest at both ends
    data[R, :, -1] = 0.0
    if N > 1:
        # Knot i (1..N-1) collects the right end of segment i-1 and the left end of segment i.
        gR, gL = gr[:, :-1], gl[:, 1:]
        # LAPACK lower banded storage, ab[a - b, b] = K[a, b] for a >= b (a quarter faster than
        # upper storage: LAPACK then works down contiguous columns); the unknown (knot i,
        # derivative e) is number (i - 1) m + e. Fortran order spares LAPACK a copy.
        bw = 2 * m - 1
        n = (N - 1) * m
        ab = np.zeros((bw + 1, n), order="F")
        for e in range(m):
            for f in range(e + 1):  # within a knot: row e, column f
                ab[e - f, f::m] = (
                    gR[e] * gR[f] * G[r + 1 + e, r + 1 + f] + gL[e] * gL[f] * G[1 + e, 1 + f]
                )
            for f in range(m):  # knot i+1 row f, knot i column e
                ab[m + f - e, e : n - m : m] = gl[e, 1:-1] * gr[f, 1:-1] * G[1 + e, r + 1 + f]
        # Gradient terms of the known positions w_{i-1}, w_i, w_{i+1}, moved to the right-hand
        # side, written straight into the unknowns' order.
        aR, aL = gR * gp[:-1], gL * gp[1:]
        b = np.empty((N - 1, m, d))
        for e in range(m):
            c_prev = aR[e] * G[r + 1 + e, 0]
            c_here = aR[e] * G[r + 1 + e, r] + aL[e] * G[1 + e, 0]
            c_next = aL[e] * G[1 + e, r]
            for k in range(d):
                b[:, e, k] = -(c_prev * wT[k, :-2] + c_here * wT[k, 1:-1] + c_next * wT[k, 2:])
        b = b.reshape(n, d)
        if n == 1:  # LAPACK's tridiagonal path rejects a 1 x 1 system
            sol = b / ab[0, 0]
        else:
            sol = solveh_banded(
                ab, b, overwrite_ab=True, overwrite_b=True, lower=True, check_finite=False
            )
        z = sol.reshape(N - 1, m, d).transpose(1, 2, 0)  # (m, d, N - 1)
        data[L, :, 1:] = (hs[1:] * gL)[:, None] * z
        data[R, :, :-1] = (hs[:-1] * gR)[:, None] * z

    # Coefficients in u, then in local time (a_j = c_j / h^j).
    c = (H @ data.reshape(2 * r, d * N)).reshape(2 * r, d, N)
    hp = np.ones(N)
    for j in range(1, 2 * r):
        hp = hp * h
        c[j] /= hp
    return c.transpose(2, 0, 1)


def min_derivative_trajectory(
    waypoints, durations, order: int = 4, method: str = "banded"
) -> PiecewisePolynomial:
    """Minimum acceleration, jerk or snap trajectory through waypoints, at rest at both ends.

    Minimizes ``integral_0^T |x^(order)(t)|^2 dt`` over piecewise polynomials of degree
    ``2*order - 1`` that pass through ``waypoints[i]`` at ``t_i = sum(durations[:i])``, are
    continuous with their first ``order - 1`` derivatives, and have derivatives
    ``1..order-1`` equal to zero at both ends. The optimum is continuous up to derivative
    ``2*order - 2``; it is the spline of ``scipy.interpolate.make_interp_spline(t_i, waypoints,
    k=2*order-1)`` with those clamped ends.

    Parameters
    ----------
    waypoints : array_like, shape (N + 1, d) or (N + 1,)
        Positions [m] to pass through, one row per knot.
    durations : array_like, shape (N,)
        Time [s] spent on each segment, all > 0.
    order : {2, 3, 4}
        Derivative in the cost: 2 acceleration, 3 jerk, 4 snap.
    method : {"banded", "dense"}
        ``"banded"`` solves a banded system whose cost grows linearly with N (use it);
        ``"dense"`` assembles the QP ``min a^T Q a s.t. A a = b`` and solves its KKT system,
        as in the chapter (cost grows as N^3: keep N to a few hundred).

    Returns
    -------
    PiecewisePolynomial
        ``pp(t, derivative)`` has shape ``(len(t), d)`` (``(d,)`` for scalar t); ``pp.coeffs``
        has shape (N, 2*order, d) in increasing powers of local time; ``pp.cost()`` is the
        minimized integral, summed over coordinates.
    """
    order = _check_order(order)
    choice("method", method, {"banded", "dense"})
    w = finite_array("waypoints", waypoints)
    if w.ndim not in (1, 2) or w.shape[0] < 2:
        raise ValueError(f"`waypoints` must have shape (N + 1, d) with N >= 1; got shape {w.shape}")
    scalar = w.ndim == 1
    w = w.reshape(len(w), -1)
    if w.shape[1] == 0:
        raise ValueError(f"`waypoints` must have at least one coordinate; got shape {w.shape}")
    h = finite_array("durations", durations, ndim=1)
    if len(h) != len(w) - 1:
        raise ValueError(
            f"`durations` must have one entry per segment, {len(w) - 1} for {len(w)} waypoints; "
            f"got {len(h)}"
        )
    if np.any(h <= 0):
        bad = np.flatnonzero(h <= 0)[0]
        raise ValueError(f"`durations` must all be positive; got {h[bad]} at index {bad}")
    coeffs = _dense(w, h, order) if method == "dense" else _banded(w, h, order)
    breaks = np.concatenate([[0.0], np.cumsum(h)])
    return PiecewisePolynomial(breaks, coeffs, order, scalar=scalar)


# --------------------------------------------------------------------------------------------
# The direct method: a discretized unicycle as a nonlinear program
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class DirectSolution:
    """Result of :func:`direct_min_effort`.

    Attributes
    ----------
    t : ndarray, shape (N + 1,)
        Time points [s].
    states : ndarray, shape (N + 1, 3)
        ``(x, y, theta)`` at each time point [m, m, rad].
    inputs : ndarray, shape (N, 2)
        ``(V, omega)`` held over each step [m/s, rad/s].
    cost : float
        ``sum (w_V V^2 + w_omega omega^2) dt``.
    success : bool
        The solver's verdict.
    message : str
        The solver's message.
    nit : int
        Solver iterations.
    """

    t: np.ndarray
    states: np.ndarray
    inputs: np.ndarray
    cost: float
    success: bool
    message: str
    nit: int = 0

    @property
    def dt(self) -> float:
        """Step [s]."""
        return float(self.t[1] - self.t[0])

    def residual(self) -> np.ndarray:
        """Forward-Euler defects ``x_{i+1} - x_i - dt f(x_i, u_i)``, shape (N, 3)."""
        return _euler_defects(self.states, self.inputs, self.dt)


def _euler_defects(X, U, dt):
    th, V, om = X[:-1, 2], U[:, 0], U[:, 1]
    f = np.stack([V * np.cos(th), V * np.sin(th), om], axis=1)
    return X[1:] - X[:-1] - dt * f


def effort_cost(inputs, dt, w_V: float = 1.0, w_omega: float = 1.0) -> float:
    """The direct method's cost ``sum (w_V V_i^2 + w_omega omega_i^2) dt``.

    Parameters
    ----------
    inputs : array_like, shape (N, 2)
        ``(V, omega)`` per step [m/s, rad/s].
    dt : float
        Step [s], > 0.
    w_V, w_omega : float
        Weights, >= 0.
    """
    U = finite_array("inputs", inputs, shape=(None, 2))
    dt = positive("dt", dt)
    w_V, w_omega = nonnegative("w_V", w_V), nonnegative("w_omega", w_omega)
    return float(dt * np.sum(w_V * U[:, 0] ** 2 + w_omega * U[:, 1] ** 2))


def direct_min_effort(
    start,
    goal,
    T,
    N: int = 30,
    v_max: float = 1.0,
    omega_max: float = 1.0,
    w_V: float = 1.0,
    w_omega: float = 1.0,
    maxiter: int = 200,
) -> DirectSolution:
    """Minimum-effort unicycle trajectory by the direct method (forward Euler + SLSQP).

    Unknowns are the states ``x_i = (x, y, theta)`` at ``t_i = i T / N`` (i = 0..N) and the
    inputs ``u_i = (V, omega)`` held over each step (i = 0..N-1). The nonlinear program is::

        minimize    sum_i (w_V V_i^2 + w_omega omega_i^2) dt
        subject to  x_{i+1} = x_i + dt (V_i cos theta_i, V_i sin theta_i, omega_i)
                    x_0 = start,  x_N = goal
                    |V_i| <= v_max,  |omega_i| <= omega_max

    solved by :func:`scipy.optimize.minimize` (SLSQP) with analytic gradients and Jacobians,
    from a straight-line initial guess.

    Parameters
    ----------
    start, goal : array_like, shape (3,)
        ``(x, y, theta)`` [m, m, rad]. The goal heading is used modulo 2 pi, as the angle
        nearest the start heading (no extra full turns).
    T : float
        Horizon [s], > 0.
    N : int
        Number of steps, >= 2.
    v_max, omega_max : float
        Bounds on |V| [m/s] and |omega| [rad/s], > 0.
    w_V, w_omega : float
        Cost weights, >= 0, not both zero.
    maxiter : int
        Iteration limit of the solver, >= 1.

    Returns
    -------
    DirectSolution
        Check ``success``: the solver may still fail when the goal is barely reachable.

    Raises
    ------
    ValueError
        On bad arguments, and when the goal is farther than ``v_max * T`` (out of reach).
    """
    start = finite_array("start", start, shape=(3,))
    goal = finite_array("goal", goal, shape=(3,)).copy()
    T = positive("T", T)
    for name, value, low in (("N", N, 2), ("maxiter", maxiter, 1)):
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            raise TypeError(f"`{name}` must be an integer; got {type(value).__name__} {value!r}")
        if value < low:
            raise ValueError(f"`{name}` must be >= {low}; got {value}")
    N = int(N)
    v_max, omega_max = positive("v_max", v_max), positive("omega_max", omega_max)
    w_V, w_omega = nonnegative("w_V", w_V), nonnegative("w_omega", w_omega)
    if w_V == 0 and w_omega == 0:
        raise ValueError("`w_V` and `w_omega` must not both be zero; got 0.0 and 0.0")
    goal[2] = start[2] + np.angle(np.exp(1j * (goal[2] - start[2])))
    dist = float(np.hypot(*(goal[:2] - start[:2])))
    if dist > v_max * T:
        raise ValueError(
            f"`T` must be at least distance / v_max = {dist / v_max:g} s to reach the goal at "
            f"speed <= v_max = {v_max:g} m/s; got {T:g}"
        )
    dt = T / N
    nx = 3 * (N + 1)

    def split(z):
        return z[:nx].reshape(N + 1, 3), z[nx:].reshape(N, 2)

    w = np.tile([w_V, w_omega], N)

    def cost(z):
        return dt * np.sum(w * z[nx:] ** 2)

    def cost_grad(z):
        g = np.zeros_like(z)
        g[nx:] = 2 * dt * w * z[nx:]
        return g

    def eq(z):
        X, U = split(z)
        return np.concatenate([_euler_defects(X, U, dt).ravel(), X[0] - start, X[-1] - goal])

    # Constant parts of the constraint Jacobian: +I on x_{i+1}, -I on x_i, the boundary rows.
    J0 = np.zeros((3 * N + 6, nx + 2 * N))
    ii = np.arange(3 * N)
    J0[ii, ii + 3] = 1.0
    J0[ii, ii] = -1.0
    J0[3 * N + np.arange(3), np.arange(3)] = 1.0
    J0[3 * N + 3 + np.arange(3), 3 * N + np.arange(3)] = 1.0
    steps = np.arange(N)

    def eq_jac(z):
        X, U = split(z)
        th, V = X[:-1, 2], U[:, 0]
        c, s = np.cos(th), np.sin(th)
        J = J0.copy()
        # d(defect)/d(theta_i): -dt (-V sin, V cos, 0)
        J[3 * steps, 3 * steps + 2] = dt * V * s
        J[3 * steps + 1, 3 * steps + 2] = -dt * V * c
        # d(defect)/d(V_i), d(defect)/d(omega_i)
        J[3 * steps, nx + 2 * steps] = -dt * c
        J[3 * steps + 1, nx + 2 * steps] = -dt * s
        J[3 * steps + 2, nx + 2 * steps + 1] = -dt
        return J

    # Straight-line guess: positions and heading interpolated, inputs their averages.
    u = np.linspace(0.0, 1.0, N + 1)[:, None]
    X0 = start + u * (goal - start)
    U0 = np.tile(
        [min(dist / T, v_max), np.clip((goal[2] - start[2]) / T, -omega_max, omega_max)], (N, 1)
    )
    z0 = np.concatenate([X0.ravel(), U0.ravel()])
    bounds = [(None, None)] * nx + [(-v_max, v_max), (-omega_max, omega_max)] * N

    res = minimize(
        cost,
        z0,
        jac=cost_grad,
        method="SLSQP",
        bounds=bounds,
        constraints=[{"type": "eq", "fun": eq, "jac": eq_jac}],
        options={"maxiter": int(maxiter), "ftol": 1e-10},
    )
    X, U = split(res.x)
    return DirectSolution(
        t=np.linspace(0.0, T, N + 1),
        states=X.copy(),
        inputs=U.copy(),
        cost=float(cost(res.x)),
        success=bool(res.success),
        message=str(res.message),
        nit=int(getattr(res, "nit", 0)),
    )
