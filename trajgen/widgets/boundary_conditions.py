"""Chapter 1's figure: set the start and goal poses and speeds, watch the trajectory honour them.

In JupyterLab the start (orange) and goal (green) are handles on the floor, each with a small
heading dot at the tip of its arrow; the sliders follow them and set the speeds and T.
"""

from __future__ import annotations

import html

import numpy as np

from .artists import place_robot, robot_patch
from .base import COLORS, InteractiveFigure, add_message, pose_controls, show_message, slider
from .handles import pose_handles
from .limits import hold_square, hold_view
from .models.boundary_conditions import boundary_conditions_frame, refusal

ARROW = 1.2  # heading arrow length on the floor [m]
HALF_SPAN = 6.6  # the floor shows at least [-HALF_SPAN, HALF_SPAN] in x and y [m]


def _deg(rad: float) -> str:
    return "undefined" if np.isnan(rad) else f"{np.degrees(rad):.1f}°"


class BoundaryConditions(InteractiveFigure):
    """Left: the floor with both poses, heading arrows and the trajectory's clock ticks.
    Right: x(t), y(t) and V(t), with the boundary values marked."""

    main_control = "start_theta"
    alt = (
        "Left, the floor: an orange start robot and a green goal robot with heading arrows, and "
        "the smooth curve between them that leaves and arrives along those headings, with dots "
        "at equal time steps; right, x(t) and y(t) above and the speed V(t) below, with the "
        "boundary speeds marked"
    )
    size = (10.0, 4.6)

    def make_controls(self):
        return {
            **pose_controls("start", "start", 0.0, 0.0, -90.0),
            "start_V": slider("start V [m/s]", 0.5, 0.0, 2.0, 0.05),
            **pose_controls("goal", "goal", 5.0, 5.0, -90.0),
            "goal_V": slider("goal V [m/s]", 0.5, 0.0, 2.0, 0.05),
            "T": slider("T [s]", 15.0, 0.0, 30.0, 0.5, ".1f"),
        }

    def static_values(self):
        # One full turn of the start heading; +180 degrees would repeat -180 as the last frame.
        return list(np.linspace(-180.0, 180.0, self.static_frames, endpoint=False))

    def model(self, **p):
        return boundary_conditions_frame(**p)

    def make_handles(self):
        return [
            *pose_handles(self.ax_map, "start", "start", COLORS["orange"], ARROW),
            *pose_handles(self.ax_map, "goal", "goal", COLORS["green"], ARROW),
        ]

    def rejection(self, p):
        pose = {
            end: (p[f"{end}_x"], p[f"{end}_y"], np.radians(p[f"{end}_theta"]), p[f"{end}_V"])
            for end in ("start", "goal")
        }
        return refusal(pose["start"], pose["goal"], p["T"])

    def build(self, frame):
        grid = self.fig.add_gridspec(2, 2, width_ratios=[1.3, 1])
        ax = self.ax_map = self.fig.add_subplot(grid[:, 0])
        self.ax_xy = self.fig.add_subplot(grid[0, 1])
        self.ax_v = self.fig.add_subplot(grid[1, 1], sharex=self.ax_xy)

        (self.curve,) = ax.plot([], [], color=COLORS["blue"], lw=2.5, label="trajectory")
        self.ticks = ax.scatter(
            [], [], s=14, color=COLORS["black"], zorder=4, label="equal time steps"
        )
        self.robots = {
            "start": robot_patch(ax, COLORS["orange"], scale=1.4),
            "goal": robot_patch(ax, COLORS["green"], scale=1.4),
        }
        # Annotations as arrows: tail at the robot (``xyann``), tip along the heading (``xy``).
        self.arrows = {
            name: ax.annotate(
                "",
                xy=(1, 0),
                xytext=(0, 0),
                arrowprops={"arrowstyle": "-|>", "lw": 2, "mutation_scale": 18, "color": colour},
                zorder=6,
            )
            for name, colour in (("start", COLORS["orange"]), ("goal", COLORS["green"]))
        }
        ax.set(xlabel="x [m]", ylabel="y [m]", title="the path on the floor")
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.legend(loc="lower right", fontsize=8)

        (self.line_x,) = self.ax_xy.plot([], [], color=COLORS["blue"], lw=2, label="x(t)")
        (self.line_y,) = self.ax_xy.plot([], [], color=COLORS["purple"], lw=2, label="y(t)")
        self.ax_xy.set(ylabel="position [m]", title="the same curve against the clock")
        self.ax_xy.legend(loc="best", fontsize=8)
        (self.line_v,) = self.ax_v.plot([], [], color=COLORS["black"], lw=2, label="V(t)")
        self.v_ends = self.ax_v.scatter(
            [0, 0], [0, 0], s=50, color=[COLORS["orange"], COLORS["green"]], zorder=4
        )
        self.ax_v.set(xlabel="t [s]", ylabel="V [m/s]")
        for a in (self.ax_xy, self.ax_v):
            a.grid(alpha=0.3)
        self.ax_xy.tick_params(labelbottom=False)
        self.message = add_message(self.fig)

    def update(self, frame):
        bad = show_message(self.message, frame["message"])
        for name in ("start", "goal"):
            x, y, theta, _ = frame[name]
            place_robot(self.robots[name], x, y, theta)
            self.arrows[name].set_position((x, y))
            self.arrows[name].xy = (x + ARROW * np.cos(theta), y + ARROW * np.sin(theta))
        t = frame["t"]
        self.curve.set_data(frame["x"], frame["y"])
        self.ticks.set_offsets(frame["ticks"])
        self.line_x.set_data(t, frame["x"])
        self.line_y.set_data(t, frame["y"])
        self.line_v.set_data(t, frame["V"])
        ends = np.array([frame["start"][:2], frame["goal"][:2]])
        tips = np.array([self.arrows[name].xy for name in ("start", "goal")])
        if bad:
            self.v_ends.set_offsets(np.empty((0, 2)))
            self._frame_floor(np.vstack([ends, tips]))
            self.ax_xy.set_xlim(0, max(frame["T"], 1.0))
            for a in (self.ax_xy, self.ax_v):
                a.set_ylim(-1, 1)
            return
        self.v_ends.set_offsets([[0.0, frame["start"][3]], [frame["T"], frame["goal"][3]]])
        self._frame_floor(np.vstack([np.column_stack([frame["x"], frame["y"]]), ends, tips]))
        hold_view(self.ax_xy, x=(0, frame["T"]))
        for a, ys in ((self.ax_xy, np.r_[frame["x"], frame["y"]]), (self.ax_v, frame["V"])):
            lo, hi = min(float(ys.min()), 0.0), float(ys.max())
            pad = 0.08 * max(hi - lo, 0.5)
            hold_view(a, y=(lo - pad, hi + pad))

    def _frame_floor(self, pts):
        """A square view that holds the curve, both robots and their heading dots; held
        still while a handle is dragged, so the floor does not move under the hand."""
        if self.dragging:
            return
        lo = np.minimum(pts.min(axis=0) - 1.0, -HALF_SPAN)
        hi = np.maximum(pts.max(axis=0) + 1.0, HALF_SPAN)
        hold_square(self.ax_map, lo, hi)

    def readout_html(self, frame):
        if frame["message"]:
            return f"<b>{html.escape(frame['message'])}</b>"
        a = frame["achieved"]
        rows = []
        for end, pose, tag in (("start", frame["start"], "0"), ("goal", frame["goal"], "T")):
            x, y, theta, V = pose
            got = (a["x" + tag], a["y" + tag], a["theta" + tag], a["V" + tag])
            for label, (px, py, th, v) in (("asked", (x, y, theta, V)), ("trajectory", got)):
                rows.append(
                    f"<tr><td>{end} (t = {tag}), {label}</td><td>{px:.2f}</td><td>{py:.2f}</td>"
                    f"<td>{_deg(th)}</td><td>{v:.2f}</td></tr>"
                )
        notes = "".join(f"<br>{html.escape(n)}" for n in frame["notes"])
        return (
            "<table class='tg-readout'><tr><th></th><th>x [m]</th><th>y [m]</th><th>θ</th>"
            f"<th>V [m/s]</th></tr>{''.join(rows)}</table>"
            f"T = {frame['T']:.1f} s, peak speed on the way {frame['peak_V']:.3f} m/s{notes}"
        )


def boundary_conditions(**params) -> BoundaryConditions:
    """The chapter-1 figure; keyword arguments set initial control values.

    ``draggable=False`` keeps the slider form even where the figure could take the mouse.
    """
    return BoundaryConditions(**params)
