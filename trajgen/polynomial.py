"""Polynomial boundary-value fits.

Coefficients are always in **increasing** powers, ``a[i]`` multiplies ``t**i`` (the lesson's
``a0 + a1 t + a2 t^2 + ...``); ``np.polyval`` wants the opposite order.
"""

from __future__ import annotations

import functools
import numbers

import numpy as np

from ._validate import choice, finite_array, integer, positive

#: Cost orders of the minimum-derivative splines: 2 = acceleration, 3 = jerk, 4 = snap.
ORDERS = {2: "acceleration", 3: "jerk", 4: "snap"}


def _falling(j, k):
    """``j! / (j - k)!`` (0 where j < k): the factor that the k-th derivative puts on ``t^j``."""
    j = np.asarray(j)
    out = np.ones(j.shape)
    for m in range(k):
        out = out * (j - m)
    return np.where(j >= k, out, 0.0)


@functools.cache
def _derivative_factors(n_coeffs: int, k: int) -> np.ndarray:
    """``_falling(j, k)`` for ``j = k .. n_coeffs - 1``, read-only: the factors the k-th derivative
    puts on the powers it keeps (every evaluation of a trajectory asks for one of a few tables)."""
    out = _falling(np.arange(k, n_coeffs), k)
    out.setflags(write=False)
    return out


def _check_order(order) -> int:
    """``order`` as an int, or raise unless it is one of :data:`ORDERS`."""
    return choice("order", integer("order", order), ORDERS)


def derivative_row(n_coeffs: int, t: float, order: int) -> np.ndarray:
    """Row ``r`` with ``r @ a`` = the ``order``-th derivative of ``sum a_i t^i`` at ``t``.

    Parameters
    ----------
    n_coeffs : int
        Number of coefficients (degree + 1).
    t : float
        Time at which the derivative is taken [s].
    order : int
        Derivative order (0 = position).

    Returns
    -------
    ndarray, shape (n_coeffs,)

    Examples
    --------
    The velocity row of a cubic at t = 2: ``x'(2) = a1 + 4 a2 + 12 a3``.

    >>> derivative_row(4, 2.0, 1)
    array([ 0.,  1.,  4., 12.])
    """
    i = np.arange(n_coeffs)
    row = np.zeros(n_coeffs)
    keep = i >= order
    row[keep] = _falling(i[keep], order) * float(t) ** (i[keep] - order)
    return row


def boundary_matrix(n_start: int, n_end: int, T: float) -> np.ndarray:
    """The matrix ``M`` of ``M a = b``: derivatives 0..n_start-1 at t=0, then 0..n_end-1 at t=T.

    For ``n_start = n_end = 2`` this is the lesson's 4x4 cubic matrix.

    Returns
    -------
    ndarray, shape (n_start + n_end, n_start + n_end)

    Examples
    --------
    >>> boundary_matrix(2, 2, 2.0)
    array([[ 1.,  0.,  0.,  0.],
           [ 0.,  1.,  0.,  0.],
           [ 1.,  2.,  4.,  8.],
           [ 0.,  1.,  4., 12.]])
    """
    T = positive("T", T)
    n = n_start + n_end
    rows = [derivative_row(n, 0.0, k) for k in range(n_start)]
    rows += [derivative_row(n, T, k) for k in range(n_end)]
    return np.array(rows)


def boundary_coeffs(start, end, T) -> np.ndarray:
    """Fit the polynomial of lowest degree that meets derivative conditions at both ends.

    Parameters
    ----------
    start : array_like, shape (m,) or (m, d)
        ``[position, velocity, acceleration, ...]`` at ``t = 0``; with a second axis, one
        column per coordinate.
    end : array_like, shape (p,) or (p, d)
        The same at ``t = T``.
    T : float
        Horizon [s], > 0.

    Returns
    -------
    ndarray, shape (m + p,) or (m + p, d)
        Coefficients in increasing powers of ``t``.

    Examples
    --------
    Position and velocity at both ends give a cubic; a second axis fits x and y at once.

    >>> a = boundary_coeffs([0, 1], [4, 0], T=2)
    >>> np.allclose(a, [0, 1, 2, -0.75])
    True
    >>> boundary_coeffs([[0, 0], [1, 0]], [[4, 2], [0, 0]], T=2).shape
    (4, 2)
    """
    start = finite_array("start", start)
    end = finite_array("end", end)
    T = positive("T", T)
    if start.ndim not in (1, 2) or start.shape[0] == 0:
        raise ValueError(
            f"`start` must be a non-empty list of derivatives; got shape {start.shape}"
        )
    if end.ndim not in (1, 2) or end.shape[0] == 0:
        raise ValueError(f"`end` must be a non-empty list of derivatives; got shape {end.shape}")
    if start.shape[1:] != end.shape[1:]:
        raise ValueError(
            f"`start` and `end` must have the same number of coordinates; "
            f"got shapes {start.shape} and {end.shape}"
        )
    M = boundary_matrix(len(start), len(end), T)
    return np.linalg.solve(M, np.concatenate([start, end]))


def derivative_cost_matrix(T, order: int, n_coeffs: int) -> np.ndarray:
    """The matrix Q of one segment's cost ``integral_0^T (x^(order)(t))^2 dt = a^T Q a``.

    With ``x(t) = sum_j a_j t^j`` the ``order``-th derivative is ``sum_j f_j a_j t^(j-order)``
    with ``f_j = j! / (j - order)!``, so ``Q[j, k] = f_j f_k T^p / p`` with
    ``p = j + k - 2 order + 1`` (and 0 where j or k is below ``order``). Also available as
    ``snap_cost_matrix``, its name in chapter 7.

    Parameters
    ----------
    T : float
        Segment duration [s], > 0.
    order : {2, 3, 4}
        Derivative in the cost: 2 acceleration, 3 jerk, 4 snap.
    n_coeffs : int
        Coefficients per segment (degree + 1).

    Returns
    -------
    ndarray, shape (n_coeffs, n_coeffs)
        Symmetric, positive semidefinite; rank ``n_coeffs - order``.

    Examples
    --------
    The acceleration cost of a cubic on [0, 1] penalizes only ``a2`` and ``a3``:

    >>> Q = derivative_cost_matrix(1.0, 2, 4)
    >>> bool(Q[:2].any() or Q[:, :2].any())
    False
    >>> Q[2:, 2:]
    array([[ 4.,  6.],
           [ 6., 12.]])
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


#: The name chapter 7 uses: the matrix serves every derivative order, not only snap.
snap_cost_matrix = derivative_cost_matrix


def cubic_coeffs(x0, xdot0, xf, xdotf, T) -> np.ndarray:
    """Cubic through position and velocity at both ends (the lesson's 4x4 solve).

    Parameters
    ----------
    x0, xdot0 : float
        Position [m] and velocity [m/s] at ``t = 0``.
    xf, xdotf : float
        Position [m] and velocity [m/s] at ``t = T``.
    T : float
        Horizon [s], > 0.

    Returns
    -------
    ndarray, shape (4,)
        ``[a0, a1, a2, a3]`` in increasing powers.

    Examples
    --------
    The lesson's cubic: x(0) = 0, xdot(0) = 1, x(2) = 4, xdot(2) = 0.

    >>> a = cubic_coeffs(0, 1, 4, 0, T=2)
    >>> [round(float(ai), 9) for ai in a]
    [0.0, 1.0, 2.0, -0.75]
    """
    return boundary_coeffs([x0, xdot0], [xf, xdotf], T)


def quintic_coeffs(x0, xdot0, xddot0, xf, xdotf, xddotf, T) -> np.ndarray:
    """Quintic through position, velocity and acceleration at both ends (a 6x6 solve).

    Returns
    -------
    ndarray, shape (6,)
        ``[a0, ..., a5]`` in increasing powers.

    Examples
    --------
    Rest to rest from 0 to 1 in 1 s: the classic ``10 t^3 - 15 t^4 + 6 t^5``.

    >>> a = quintic_coeffs(0, 0, 0, 1, 0, 0, T=1)
    >>> np.allclose(a, [0, 0, 0, 10, -15, 6])
    True
    """
    return boundary_coeffs([x0, xdot0, xddot0], [xf, xdotf, xddotf], T)


def poly_deriv(coeffs, order: int = 1) -> np.ndarray:
    """Coefficients (increasing powers) of the ``order``-th derivative; shape kept on axis 0.

    Examples
    --------
    >>> poly_deriv([0.0, 1.0, 2.0, -0.75])
    array([ 1.  ,  4.  , -2.25])
    >>> poly_deriv([0.0, 1.0, 2.0, -0.75], order=4)
    array([0.])
    """
    c = np.asarray(coeffs, dtype=float)
    if order < 0:
        raise ValueError(f"`order` must be >= 0; got {order}")
    for _ in range(order):
        if len(c) <= 1:
            return np.zeros((1,) + c.shape[1:])
        k = np.arange(1, len(c)).reshape((-1,) + (1,) * (c.ndim - 1))
        c = c[1:] * k
    return c


def poly_eval(coeffs, t, derivative: int = 0):
    """Evaluate ``sum a_i t^i`` (or its ``derivative``-th derivative) at ``t``.

    Parameters
    ----------
    coeffs : array_like, shape (n,) or (n, d)
        Increasing powers; a second axis evaluates several coordinates at once.
    t : float or array_like
        Time(s) [s].
    derivative : int
        0 = value, 1 = velocity, 2 = acceleration, ...

    Returns
    -------
    float or ndarray
        Shape ``np.shape(t)`` (plus ``(d,)`` for 2-D coefficients).

    Examples
    --------
    The lesson's cubic at both ends, and its acceleration at t = 2:

    >>> poly_eval([0.0, 1.0, 2.0, -0.75], [0.0, 2.0])
    array([0., 4.])
    >>> float(poly_eval([0.0, 1.0, 2.0, -0.75], 2.0, derivative=2))
    -5.0
    """
    c = poly_deriv(coeffs, derivative)
    t = np.asarray(t, dtype=float)
    out = np.zeros(t.shape + c.shape[1:])
    tt = t[..., None] if c.ndim == 2 else t
    for ck in c[::-1]:  # Horner, highest power first
        out = out * tt + ck
    return out[()] if out.ndim == 0 else out
