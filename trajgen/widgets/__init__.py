"""Interactive figures of the lesson (matplotlib + ipywidgets), one module per figure.

Each chapter shows its figure with one line, e.g. ``cubic_explorer()``.
"""

from .cubic_explorer import cubic_explorer
from .effort_tradeoff import effort_tradeoff
from .interactive_planner import interactive_planner
from .open_vs_closed import open_vs_closed

__all__ = ["cubic_explorer", "effort_tradeoff", "interactive_planner", "open_vs_closed"]
