"""What each figure's handles mean, in the lesson's words, for the drag tests (headless and in
JupyterLab): the control values a pointer target ``(x, y)`` in data coordinates implies, given
the values before. Written from the lesson, not from the figures' code."""

import math


def _position(end):
    return lambda x, y, p: {f"{end}_x": x, f"{end}_y": y}


def _heading(end):
    # "Drag the small dots on each to set the start/goal heading": it points at the dot.
    return lambda x, y, p: {
        f"{end}_theta": math.degrees(math.atan2(y - p[f"{end}_y"], x - p[f"{end}_x"]))
    }


MEANING = {
    "start": _position("start"),
    "start_heading": _heading("start"),
    "goal": _position("goal"),
    "goal_heading": _heading("goal"),
    "P1": lambda x, y, p: {"p1x": x, "p1y": y},
    "P2": lambda x, y, p: {"p2x": x, "p2y": y},
    "T": lambda x, y, p: {"T": x},  # the end of the speed curve, at t = T
    "via": lambda x, y, p: {"via_x": x, "via_y": y},
}

#: The handles each figure must have (the via point shows when it is on).
HANDLES = {
    "boundary_conditions": ["start", "start_heading", "goal", "goal_heading"],
    "nonholonomic": ["P1", "P2"],
    "time_scaling": ["T"],
    "interactive_planner": ["start", "start_heading", "goal", "goal_heading", "via"],
}
