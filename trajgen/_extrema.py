"""Where a sampled quantity is largest or smallest, the same on every machine.

A symmetric trajectory has two equal extremes. Rounding makes one of them larger by a few units
in the last place, and which one differs between CPUs and BLAS builds, so ``argmax`` alone would
report one time here and the other elsewhere. Of values equal within :data:`TIE`, these report
the earliest.
"""

from __future__ import annotations

import numpy as np

#: Values within this fraction of the largest magnitude among them count as equal: well above
#: rounding, far below any difference a grid resolves (neighbours near a smooth peak of a grid of
#: a few thousand points differ by about 1e-5).
TIE = 1e-9


def first_max(values, order=None) -> int:
    """Index of the largest of ``values`` (NaN ignored); of values equal to it within
    :data:`TIE`, the first, or, given ``order`` (the times of ``values``), the earliest."""
    v = np.asarray(values, dtype=float)
    if not np.any(np.isfinite(v)):
        raise ValueError("no finite value to take the largest of")
    top = np.nanmax(v)
    tied = np.flatnonzero(v >= top - TIE * np.nanmax(np.abs(v[np.isfinite(v)])))
    if order is None:
        return int(tied[0])
    return int(tied[np.argmin(np.asarray(order, dtype=float)[tied])])


def first_min(values, order=None) -> int:
    """:func:`first_max` of the smallest value."""
    return first_max(-np.asarray(values, dtype=float), order)
