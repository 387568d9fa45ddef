"""Trajectory optimization, the lesson's chapter 7: both halves under the chapter's name.

The splines (minimum acceleration, jerk and snap through waypoints) live in
:mod:`trajgen.splines`, the direct method in :mod:`trajgen.direct`; the trajectory type they
return in :mod:`trajgen.piecewise`. Chapter 7 imports them from here.
"""

from .direct import DirectSolution, direct_min_effort, effort_cost
from .piecewise import PiecewisePolynomial
from .polynomial import derivative_cost_matrix, snap_cost_matrix
from .splines import kkt_solve, min_derivative_trajectory

__all__ = [
    "DirectSolution",
    "PiecewisePolynomial",
    "derivative_cost_matrix",
    "direct_min_effort",
    "effort_cost",
    "kkt_solve",
    "min_derivative_trajectory",
    "snap_cost_matrix",
]
