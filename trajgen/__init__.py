"""Reference implementation of the lesson "From waypoints to trajectories".

Core modules use numpy and scipy only; figures live in :mod:`trajgen.widgets`. Scipy's
subpackages are imported by the functions that call them, so that importing the course stays
cheap for every kernel and grading command that does (a few tenths of a second each).
Polynomial coefficients are always in increasing powers (``a0 + a1 t + ...``).
The Examples in the docstrings assume ``import numpy as np`` and ``from trajgen import *``;
the test suite runs them.
"""

from .direct import DirectSolution, direct_min_effort, effort_cost
from .flatness import (
    V_SINGULAR,
    FlatnessSingularity,
    NoMotionError,
    UnicycleState,
    UnicycleTrajectory,
    ViaPointError,
    drivable,
    flat_to_state_input,
    plan_unicycle,
    pose_to_flat,
    side_slip,
)
from .piecewise import PiecewisePolynomial
from .polynomial import (
    boundary_coeffs,
    boundary_matrix,
    cubic_coeffs,
    derivative_cost_matrix,
    poly_deriv,
    poly_eval,
    quintic_coeffs,
    snap_cost_matrix,
)
from .splines import (
    kkt_solve,
    min_derivative_constraints,
    min_derivative_cost,
    min_derivative_trajectory,
)
from .timescaling import (
    LimitReport,
    PointwiseClock,
    arc_length_clock,
    check_limits,
    min_duration_for_speed,
    pointwise_clock,
    pointwise_speed,
    required_stretch,
    retime,
    retime_coeffs,
    straight_line_peak_speed,
    timing_law,
    timing_law_peaks,
)
from .tracking import (
    Comparison,
    Disturbance,
    Rollout,
    TrackingController,
    compare_open_closed,
    open_loop,
    receding_horizon,
    reference_at,
    replan,
    simulate_unicycle,
    tracking_errors,
    tracking_law,
    unicycle_step,
)

#: The scipy subpackages that the core functions import when first called. A process that forks
#: workers which will call them (the grader's batch) imports them once, before it forks.
SCIPY_SUBPACKAGES = ("scipy.integrate", "scipy.linalg", "scipy.optimize")

__all__ = [
    "Comparison",
    "DirectSolution",
    "Disturbance",
    "FlatnessSingularity",
    "LimitReport",
    "NoMotionError",
    "PiecewisePolynomial",
    "PointwiseClock",
    "Rollout",
    "TrackingController",
    "UnicycleState",
    "UnicycleTrajectory",
    "V_SINGULAR",
    "ViaPointError",
    "arc_length_clock",
    "boundary_coeffs",
    "boundary_matrix",
    "check_limits",
    "compare_open_closed",
    "cubic_coeffs",
    "derivative_cost_matrix",
    "direct_min_effort",
    "drivable",
    "effort_cost",
    "flat_to_state_input",
    "kkt_solve",
    "min_derivative_constraints",
    "min_derivative_cost",
    "min_derivative_trajectory",
    "min_duration_for_speed",
    "open_loop",
    "plan_unicycle",
    "pointwise_clock",
    "pointwise_speed",
    "poly_deriv",
    "poly_eval",
    "pose_to_flat",
    "quintic_coeffs",
    "receding_horizon",
    "reference_at",
    "replan",
    "required_stretch",
    "retime",
    "retime_coeffs",
    "side_slip",
    "simulate_unicycle",
    "snap_cost_matrix",
    "straight_line_peak_speed",
    "timing_law",
    "timing_law_peaks",
    "tracking_errors",
    "tracking_law",
    "unicycle_step",
]
