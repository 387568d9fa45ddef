"""Helpers shared by the exercise modules: random inputs that read well, polynomial checks."""

from __future__ import annotations

import numpy as np

import trajgen as tg

from ..compare import as_array, fmt


def draw(rng: np.random.Generator, lo: float, hi: float, digits: int = 2) -> float:
    """A uniform draw rounded to ``digits`` decimals, so that reports stay readable."""
    return round(float(rng.uniform(lo, hi)), digits) + 0.0


def boundary_property(n_start: int):
    """Check that returned coefficients meet the case's own boundary conditions.

    The case's arguments are ``n_start`` derivatives at t = 0, as many at t = T, then T.
    """
    names = ["position", "velocity", "acceleration"]

    def check(case, got):
        arr, problem = as_array(got)
        if arr is None:
            return False, problem
        if arr.shape != (2 * n_start,):
            return False, f"expected {2 * n_start} coefficients; got shape {arr.shape}"
        if not np.all(np.isfinite(arr)):
            return False, "the coefficients are not all finite"
        T = float(case.args[-1])
        want = list(case.args[: 2 * n_start])
        for end, t in enumerate((0.0, T)):
            for k in range(n_start):
                w = want[end * n_start + k]
                v = float(tg.poly_eval(arr, t, k))
                if abs(v - w) > 1e-6 * (1 + abs(w)):
                    return False, (
                        f"the {names[k]} at t = {fmt(t)} is {fmt(v)}, but the condition is {fmt(w)}"
                    )
        return True, "all boundary conditions hold"

    return check
