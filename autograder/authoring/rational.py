"""Reference answers in exact rational arithmetic, for public cases whose answers are rational.

A floating-point solve differs between CPUs and library builds in its last bits: a coefficient
that is 0 comes out as 0.0 on one machine and 1.4e-17 on another. The polynomial fits and the
timing-law formulas take and give rational numbers, so these functions compute them with
:class:`fractions.Fraction` (a float argument is read exactly) and the data file stores the
nearest double of the exact answer (:func:`nearest_float`), the same on every machine. They also
serve the tests as an implementation independent of the reference's numpy solve.
"""

from __future__ import annotations

from fractions import Fraction
from math import factorial

import numpy as np


def _solve(M: list[list[Fraction]], b: list[Fraction]) -> list[Fraction]:
    """``x`` with ``M x = b`` (Gauss-Jordan elimination; ``M`` square and nonsingular)."""
    n = len(b)
    A = [[*row, rhs] for row, rhs in zip(M, b)]
    for col in range(n):
        pivot = next((r for r in range(col, n) if A[r][col] != 0), None)
        if pivot is None:
            raise ValueError(f"`M` must be nonsingular; column {col} has no pivot")
        A[col], A[pivot] = A[pivot], A[col]
        head = A[col][col]
        A[col] = [v / head for v in A[col]]
        for r in range(n):
            if r != col and A[r][col] != 0:
                factor = A[r][col]
                A[r] = [v - factor * p for v, p in zip(A[r], A[col])]
    return [row[n] for row in A]


def _derivative_row(n: int, t: Fraction, order: int) -> list[Fraction]:
    """The exact counterpart of :func:`trajgen.polynomial.derivative_row`."""
    return [
        Fraction(factorial(i) // factorial(i - order)) * t ** (i - order) if i >= order else 0
        for i in range(n)
    ]


def boundary_coeffs(start, end, T) -> list[Fraction]:
    """Exact :func:`trajgen.boundary_coeffs` for one coordinate (increasing powers)."""
    T = Fraction(T)
    if T <= 0:
        raise ValueError(f"`T` must be positive; got {float(T)}")
    n = len(start) + len(end)
    rows = [_derivative_row(n, Fraction(0), k) for k in range(len(start))]
    rows += [_derivative_row(n, T, k) for k in range(len(end))]
    return _solve(rows, [Fraction(v) for v in [*start, *end]])


def cubic_coeffs(x0, xdot0, xf, xdotf, T) -> list[Fraction]:
    """Exact :func:`trajgen.cubic_coeffs`: ``[a0, a1, a2, a3]``."""
    return boundary_coeffs([x0, xdot0], [xf, xdotf], T)


def quintic_coeffs(x0, xdot0, xddot0, xf, xdotf, xddotf, T) -> list[Fraction]:
    """Exact :func:`trajgen.quintic_coeffs`: ``[a0, ..., a5]``."""
    return boundary_coeffs([x0, xdot0, xddot0], [xf, xdotf, xddotf], T)


def retime_coeffs(coeffs, k) -> list[Fraction]:
    """Exact :func:`trajgen.retime_coeffs` for one coordinate: ``a_i / k**i``."""
    k = Fraction(k)
    return [Fraction(a) / k**i for i, a in enumerate(coeffs)]


#: Peak of sdot * T for the cubic timing law s = 3 u^2 - 2 u^3 (at u = 1/2).
CUBIC_PEAK = Fraction(3, 2)


def peak_speed(x0, xf, T) -> Fraction:
    """Exact :func:`trajgen.straight_line_peak_speed` (cubic law): ``1.5 |xf - x0| / T``."""
    return CUBIC_PEAK * abs(Fraction(xf) - Fraction(x0)) / Fraction(T)


def min_duration(x0, xf, v_max) -> Fraction:
    """Exact shortest ``T`` of the cubic law under a speed limit: ``1.5 |xf - x0| / v_max``."""
    return CUBIC_PEAK * abs(Fraction(xf) - Fraction(x0)) / Fraction(v_max)


def nearest_float(value):
    """The nearest double of an exact answer (a Fraction or a list of them), as the reference
    returns it: a float, or a float array for a list."""
    if isinstance(value, list):
        return np.array([float(v) for v in value])
    return float(value)
