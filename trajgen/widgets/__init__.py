"""Interactive figures of the lesson (matplotlib + ipywidgets), one module per figure.

Each chapter shows its figure with one line, e.g. ``cubic_explorer()``.
"""

from .cubic_explorer import cubic_explorer

__all__ = ["cubic_explorer"]
