"""Interactive figures of the lesson (matplotlib + ipywidgets), one module per figure.

Each chapter shows its figure with one line, e.g. ``cubic_explorer()``.
"""

from .boundary_conditions import boundary_conditions
from .cubic_explorer import cubic_explorer
from .effort_tradeoff import effort_tradeoff
from .flatness_explorer import flatness_explorer
from .interactive_planner import interactive_planner
from .nonholonomic import nonholonomic
from .open_vs_closed import open_vs_closed
from .pipeline_explorer import pipeline_explorer
from .plots import plot_trajectory
from .time_scaling import time_scaling
from .why_trajectories import why_trajectories

__all__ = [
    "boundary_conditions",
    "cubic_explorer",
    "effort_tradeoff",
    "flatness_explorer",
    "interactive_planner",
    "nonholonomic",
    "open_vs_closed",
    "pipeline_explorer",
    "plot_trajectory",
    "time_scaling",
    "why_trajectories",
]
