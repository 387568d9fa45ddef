"""Piecewise polynomials in local time: the one trajectory type of the library.

A trajectory is ``N`` polynomial pieces over the breaks ``0 = t_0 < t_1 < ... < t_N = T``; piece
``i`` has coefficients in **increasing** powers of its *local* time ``t - t_i`` (global time on
many pieces would ruin the conditioning). This is scipy's ``PPoly`` with the powers the other way
round. The minimum-derivative splines are such trajectories, and so is the unicycle's flat output
(:class:`trajgen.UnicycleTrajectory` adds the flatness map on top, as scipy's
``CubicHermiteSpline`` adds Hermite data on top of ``PPoly``).
"""

from __future__ import annotations

import numpy as np

from ._validate import finite_array, integer
from .polynomial import ORDERS, _check_order, _derivative_factors, derivative_cost_matrix

#: Relative slack [-] on the time interval: ``t`` may lie ``T_TOL * max(T, 1)`` outside [0, T]
#: (a time computed as a sum of durations lands a rounding error past T).
T_TOL = 1e-12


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

    Examples
    --------
    One piece, ``x(t) = t^2`` on [0, 2], and its velocity:

    >>> pp = PiecewisePolynomial([0.0, 2.0], [[[0.0], [0.0], [1.0]]])
    >>> pp([0.0, 1.0, 2.0])
    array([[0.],
           [1.],
           [4.]])
    >>> pp(1.5, derivative=1)
    array([3.])
    >>> pp.T
    2.0
    """

    #: Number of coordinates a subclass requires (None: any).
    dim: int | None = None

    def __init__(self, breaks, coeffs, order: int | None = None, *, scalar: bool = False):
        self.breaks = finite_array("breaks", breaks, ndim=1)
        self.coeffs = finite_array("coeffs", coeffs, ndim=3)
        if len(self.breaks) != len(self.coeffs) + 1 or self.dim not in (None, self.coeffs.shape[2]):
            d = "d" if self.dim is None else self.dim
            raise ValueError(
                f"`coeffs` must have shape ({len(self.breaks) - 1}, n, {d}) for "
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
            Time(s) in [0, T] [s], up to :data:`T_TOL`. A knot belongs to the segment that
            starts there.
        derivative : int
            0 = position, 1 = velocity, ...

        Returns
        -------
        ndarray
            Shape ``np.shape(t) + (d,)``: ``(len(t), d)`` for a 1-D array of times, ``(d,)``
            for a scalar time (without the last axis for 1-D waypoints).
        """
        k = integer("derivative", derivative, 0)
        return self._horner(*self._locate(t), k)

    def derivatives(self, t, upto: int) -> np.ndarray:
        """Derivatives 0, 1, ..., ``upto`` at ``t``, with the times checked and located once.

        Returns
        -------
        ndarray
            Shape ``(upto + 1,) + shape``, ``shape`` that of one derivative; entry ``k`` is
            ``self(t, k)``.

        Examples
        --------
        >>> pp = PiecewisePolynomial([0.0, 2.0], [[[0.0], [0.0], [1.0]]])
        >>> pp.derivatives(1.5, 2)
        array([[2.25],
               [3.  ],
               [2.  ]])
        """
        upto = integer("upto", upto, 0)
        where = self._locate(t)
        return np.stack([self._horner(*where, k) for k in range(upto + 1)])

    def _locate(self, t):
        """``t`` checked, with the segment and local time of each entry (flattened)."""
        t = finite_array("t", t)
        tol = T_TOL * max(self.T, 1.0)
        if t.size and (t.min() < -tol or t.max() > self.T + tol):
            raise ValueError(
                f"`t` must lie in [0, T] = [0, {self.T:g}]; got {t.min():g}..{t.max():g}"
            )
        times = t.ravel()
        last = len(self.coeffs) - 1
        seg = np.clip(np.searchsorted(self.breaks, times, side="right") - 1, 0, last)
        return t.shape, seg, times[:, None] - self.breaks[seg, None]

    def _horner(self, shape, seg, tau, k: int) -> np.ndarray:
        n_coef, d = self.coeffs.shape[1:]
        # The k-th derivative's coefficients of tau^0 .. tau^(n - 1 - k), for each time's segment.
        c = self.coeffs[seg, k:] * _derivative_factors(n_coef, k)[:, None]
        out = np.zeros((len(seg), d))
        for j in range(n_coef - k - 1, -1, -1):  # highest power first
            out = out * tau + c[:, j]
        out = out.reshape(shape + (d,))
        return out[..., 0] if self.scalar else out

    def cost(self, order: int | None = None) -> float:
        """Integral over [0, T] of the squared ``order``-th derivative, summed over coordinates.

        Parameters
        ----------
        order : int, optional
            Defaults to the order the trajectory was optimized for.

        Examples
        --------
        ``x(t) = t^2`` has acceleration 2, so on [0, 2] the cost is ``2^2 * 2 = 8``:

        >>> pp = PiecewisePolynomial([0.0, 2.0], [[[0.0], [0.0], [1.0]]])
        >>> round(pp.cost(order=2), 9)
        8.0
        """
        order = self.order if order is None else _check_order(order)
        if order is None:
            raise ValueError("`order` must be given for a trajectory built without one; got None")
        h = self.durations
        n_coef = self.coeffs.shape[1]
        # Normalized local time u = tau / h: c_j = a_j h^j, and the cost is h^(1-2r) c^T Q(1) c.
        c = self.coeffs * h[:, None, None] ** np.arange(n_coef)[None, :, None]
        Q1 = derivative_cost_matrix(1.0, order, n_coef)
        per_seg = np.einsum("sjd,jk,skd->s", c, Q1, c)
        return float(np.sum(per_seg * h ** (1.0 - 2 * order)))

    def with_pieces(self, breaks, coeffs):
        """A trajectory of the same class and settings with other breaks and coefficients.

        Examples
        --------
        >>> pp = PiecewisePolynomial([0.0, 1.0], [[[1.0], [2.0]]], scalar=True)
        >>> pp.with_pieces([0.0, 3.0], [[[1.0], [0.5]]])(3.0)
        array(2.5)
        """
        return type(self)(breaks, coeffs, self.order, scalar=self.scalar)

    def __repr__(self) -> str:
        name = ORDERS.get(self.order, "unknown")
        return (
            f"PiecewisePolynomial(T={self.T:g}, segments={len(self.coeffs)}, "
            f"dim={self.coeffs.shape[2]}, minimum {name})"
        )
