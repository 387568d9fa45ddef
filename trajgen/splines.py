"""Minimum-derivative splines through waypoints: the first half of the lesson's chapter 7.

Piecewise polynomials are linear in their coefficients, so "integral of the squared r-th
derivative" is a quadratic ``a^T Q a`` and the waypoint, continuity and end conditions are
linear, ``A a = b``: a quadratic program. :func:`min_derivative_trajectory` solves it for minimum
acceleration (r = 2), jerk (r = 3) or snap (r = 4), either through the dense KKT system
(``method="dense"``, the readable version) or through a banded system whose cost grows linearly
with the number of segments (``method="banded"``, the default).

Polynomial coefficients are in **increasing** powers of the *local* time ``t - breaks[i]`` of
their segment; global time on many segments would ruin the conditioning.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from ._validate import choice, finite_array
from .piecewise import PiecewisePolynomial
from .polynomial import _check_order, boundary_matrix, derivative_cost_matrix, derivative_row

# --------------------------------------------------------------------------------------------
# The readable version: a QP solved through its dense KKT system
# --------------------------------------------------------------------------------------------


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

    Examples
    --------
    The cubic from 0 to 1 at rest at both ends (four conditions fix it; the cost picks
    nothing here, but the KKT system solves it all the same):

    >>> Q = derivative_cost_matrix(1.0, 2, 4)
    >>> A = np.array([boundary_matrix(2, 2, 1.0)[i] for i in (0, 2, 1, 3)])
    >>> a = kkt_solve(Q, A, [0.0, 1.0, 0.0, 0.0])
    >>> np.allclose(a, [0, 0, 3, -2])
    True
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


def min_derivative_cost(durations, order: int) -> np.ndarray:
    """The cost matrix of a piecewise polynomial: one block per segment, in local time.

    Block ``i`` is :func:`~trajgen.polynomial.derivative_cost_matrix` of segment ``i``'s
    duration, for polynomials of degree ``2 order - 1`` (``2 order`` coefficients each), so
    that ``a^T Q a`` is the integral of the squared ``order``-th derivative over all segments.

    Parameters
    ----------
    durations : array_like, shape (N,)
        Segment durations [s], > 0.
    order : {2, 3, 4}

    Returns
    -------
    ndarray, shape (2 order N, 2 order N)
        Block diagonal; the unknowns are segment 0's coefficients, then segment 1's, ...

    Examples
    --------
    >>> Q = min_derivative_cost([1.0, 2.0], order=2)
    >>> Q.shape, bool(np.allclose(Q[4:, 4:], derivative_cost_matrix(2.0, 2, 4)))
    ((8, 8), True)
    """
    order = _check_order(order)
    h = _durations(durations)
    nc = 2 * order
    Q = np.zeros((len(h) * nc, len(h) * nc))
    for i, hi in enumerate(h):
        Q[i * nc : (i + 1) * nc, i * nc : (i + 1) * nc] = derivative_cost_matrix(hi, order, nc)
    return Q


def min_derivative_constraints(waypoints, durations, order: int):
    """The equality constraints ``A a = b`` of the minimum-derivative problem, row by row.

    The unknowns ``a`` are the coefficients of each segment in increasing powers of its local
    time (segment 0's ``2 order``, then segment 1's, ...). The rows, in this order:

    1. each segment starts at its waypoint: ``x_i(0) = w_i`` (N rows);
    2. the last segment ends at the last waypoint: ``x_{N-1}(h_{N-1}) = w_N`` (1 row);
    3. at each joint ``i = 1..N-1``, for ``k = 0..order-1``, the k-th derivatives meet:
       ``x_{i-1}^(k)(h_{i-1}) - x_i^(k)(0) = 0`` ((N-1) order rows);
    4. at rest at both ends, for ``k = 1..order-1``: ``x_0^(k)(0) = 0``, then
       ``x_{N-1}^(k)(h_{N-1}) = 0`` (2 (order-1) rows).

    Parameters
    ----------
    waypoints : array_like, shape (N + 1,) or (N + 1, d)
        Positions [m].
    durations : array_like, shape (N,)
        Segment durations [s], > 0.
    order : {2, 3, 4}

    Returns
    -------
    A : ndarray, shape (N + 1 + (N - 1) order + 2 (order - 1), 2 order N)
    b : ndarray, shape (len(A),) or (len(A), d)

    Examples
    --------
    One cubic segment from 0 to 1 at rest (order 2): position at both ends, velocity at both.

    >>> A, b = min_derivative_constraints([0.0, 1.0], [1.0], order=2)
    >>> A
    array([[1., 0., 0., 0.],
           [1., 1., 1., 1.],
           [0., 1., 0., 0.],
           [0., 1., 2., 3.]])
    >>> b
    array([0., 1., 0., 0.])
    """
    order = _check_order(order)
    h = _durations(durations)
    w = finite_array("waypoints", waypoints)
    if w.ndim not in (1, 2) or len(w) != len(h) + 1:
        raise ValueError(
            f"`waypoints` must have one row per knot, {len(h) + 1} for {len(h)} segments; got "
            f"shape {w.shape}"
        )
    N, nc = len(h), 2 * order
    rows, rhs = [], []
    zero = np.zeros(w.shape[1:])

    def row(pieces):
        """A constraint row from {segment: coefficient row}."""
        out = np.zeros(N * nc)
        for i, piece in pieces.items():
            out[i * nc : (i + 1) * nc] += piece
        return out

    for i in range(N):  # each segment starts at its waypoint, the last one also ends at the goal
        rows.append(row({i: derivative_row(nc, 0.0, 0)}))
        rhs.append(w[i])
    rows.append(row({N - 1: derivative_row(nc, h[-1], 0)}))
    rhs.append(w[N])
    for i in range(1, N):  # derivatives 0..r-1 continuous where segment i-1 ends and i begins
        for k in range(order):
            rows.append(row({i - 1: derivative_row(nc, h[i - 1], k), i: -derivative_row(nc, 0, k)}))
            rhs.append(zero)
    for k in range(1, order):  # rest at both ends: derivatives 1..r-1 are zero
        rows.append(row({0: derivative_row(nc, 0.0, k)}))
        rhs.append(zero)
        rows.append(row({N - 1: derivative_row(nc, h[-1], k)}))
        rhs.append(zero)
    return np.array(rows), np.array(rhs)


def _durations(durations) -> np.ndarray:
    """Segment durations as a float array: one or more, all positive."""
    h = finite_array("durations", durations, ndim=1)
    if len(h) == 0:
        raise ValueError("`durations` must have at least one segment; got none")
    if np.any(h <= 0):
        bad = np.flatnonzero(h <= 0)[0]
        raise ValueError(f"`durations` must all be positive; got {h[bad]} at index {bad}")
    return h


def _dense(waypoints, h, r):
    """Minimum-derivative coefficients via the dense KKT system; shape (N, 2r, d)."""
    A, b = min_derivative_constraints(waypoints, h, r)
    a = kkt_solve(min_derivative_cost(h, r), A, b)
    return a.reshape(len(h), 2 * r, waypoints.shape[1])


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
    G = H.T @ derivative_cost_matrix(1.0, r, 2 * r) @ H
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
            from scipy.linalg import solveh_banded  # see trajgen/__init__.py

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

    Examples
    --------
    Minimum jerk through three points in the plane, one and then two seconds per segment:

    >>> pp = min_derivative_trajectory([[0, 0], [1, 2], [3, 2]], [1.0, 2.0], order=3)
    >>> pp
    PiecewisePolynomial(T=3, segments=2, dim=2, minimum jerk)
    >>> np.allclose(pp(1.0), [1, 2]), np.allclose(pp([0.0, 3.0], derivative=1), 0)
    (True, True)
    >>> pp.coeffs.shape
    (2, 6, 2)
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
    h = _durations(h)
    coeffs = _dense(w, h, order) if method == "dense" else _banded(w, h, order)
    breaks = np.concatenate([[0.0], np.cumsum(h)])
    return PiecewisePolynomial(breaks, coeffs, order, scalar=scalar)
