"""Matplotlib artists shared by the figures that draw a robot on the floor."""

from __future__ import annotations

import numpy as np
from matplotlib.patches import Polygon

from .base import COLORS

# A unicycle drawn as an arrow-head triangle pointing along +x, in metres.
_ROBOT = np.array([[0.35, 0.0], [-0.2, 0.18], [-0.1, 0.0], [-0.2, -0.18]])


def robot_patch(ax, color: str = COLORS["blue"], scale: float = 1.0) -> Polygon:
    """Add a robot marker to ``ax``; move it with :func:`place_robot`."""
    patch = Polygon(_ROBOT * scale, closed=True, facecolor=color, edgecolor="black", zorder=5)
    patch._tg_scale = scale
    ax.add_patch(patch)
    return patch


def place_robot(patch: Polygon, x: float, y: float, theta: float) -> None:
    """Put the robot marker at ``(x, y)`` [m] facing ``theta`` [rad]."""
    c, s = np.cos(theta), np.sin(theta)
    pts = _ROBOT * patch._tg_scale
    patch.set_xy(
        np.column_stack([x + c * pts[:, 0] - s * pts[:, 1], y + s * pts[:, 0] + c * pts[:, 1]])
    )


def path_segments(x, y) -> np.ndarray:
    """Consecutive point pairs (n-1, 2, 2) of a polyline, to colour a path piece by piece."""
    p = np.column_stack([np.asarray(x, dtype=float), np.asarray(y, dtype=float)])
    return np.stack([p[:-1], p[1:]], axis=1)
