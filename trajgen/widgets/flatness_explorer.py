"""Chapter 4's flatness explorer: pick a time on a flowing curve, read theta, V and omega there.

In JupyterLab you can draw the curve: press on the floor, drag and release, and the stroke
becomes a smooth flat output (:func:`~trajgen.widgets.models.flatness_explorer.fit_stroke`);
hovering near the curve then moves the read-out point, and the t slider follows. The preset
curves stay in the curve menu.
"""

from __future__ import annotations

import html

import ipywidgets as W
import numpy as np
from matplotlib.backend_tools import Cursors
from matplotlib.patches import Circle

from .artists import place_robot, robot_patch
from .base import COLORS, InteractiveFigure, add_message, show_message, slider
from .handles import clamp_to_box
from .models.flatness_explorer import CURVES, DRAWN, PERIOD, fit_stroke, flatness_explorer_frame

#: Length of the drawn heading arrow [m].
ARROW = 0.8
#: The pointer moves the read-out point when it is this close to the curve [px].
HOVER_PX = 15.0
#: RMS distance a fitted stroke may keep from the drawn points [px].
STROKE_TOLERANCE_PX = 1.0


class FlatnessExplorer(InteractiveFigure):
    """The curve with the robot, its heading arrow and curvature circle; theta, V, omega(t)."""

    main_control = "t"
    alt = (
        "Left: a figure-eight position curve with a robot marker at the chosen time, an arrow "
        "along its heading and the curvature circle of radius V over |omega| touching the curve. "
        "Right: the recovered heading, speed and turn rate over time with a cursor at that time"
    )
    size = (10.0, 4.6)
    free_gestures = True  # draw with the mouse, hover to read

    def __init__(self, **params):
        self.drawn = None  # the last curve drawn by hand (a DrawnCurve), once there is one
        self.stroke = []  # the points of the stroke being drawn [m]
        super().__init__(**params)
        self.controls["curve"].observe(self._enable_size, names="value")
        self._enable_size()

    def _enable_size(self, _change=None):
        # A drawing keeps the size it was drawn at.
        self.controls["size"].disabled = self.controls["curve"].value == DRAWN

    def make_controls(self):
        return {
            "curve": W.Dropdown(options=list(CURVES), value="figure eight", description="curve"),
            "t": slider("t [s]", 3.0, 0.0, PERIOD, 0.1, ".1f"),
            "size": slider("size [m]", 2.0, 0.0, 3.0, 0.1, ".1f"),
        }

    def static_values(self):
        return list(np.linspace(0.0, PERIOD, self.static_frames))

    def model(self, **p):
        return flatness_explorer_frame(**p, drawn=self.drawn)

    # -- drawing and hovering (canvas events; pixels in event.x, event.y) --------------------
    def _on_floor(self, event) -> np.ndarray:
        """The event's point in the floor's data coordinates, held inside the floor."""
        x, y, _ = clamp_to_box(event.x, event.y, self.ax.bbox)
        return self.ax.transData.inverted().transform((x, y))

    def free_press(self, event):
        if event.inaxes is not self.ax:
            return False  # a press on the time panels does nothing
        self.stroke = [self._on_floor(event)]
        self.throttle.request()
        return True

    def free_drag(self, event):
        self.stroke.append(self._on_floor(event))
        self.throttle.request()

    def free_release(self, event):
        self.stroke.append(self._on_floor(event))
        metres_per_px = 1.0 / abs(self.ax.transData.get_matrix()[0, 0])
        try:
            drawn = fit_stroke(self.stroke, tolerance=STROKE_TOLERANCE_PX * metres_per_px)
        except ValueError as err:
            self.drag_note = f"That stroke was not used: {err}. Press, drag and release to draw."
        else:
            self.drawn = drawn
            curve = self.controls["curve"]
            if DRAWN not in curve.options:
                curve.options = [*curve.options, DRAWN]
            self._limits_for = None  # refit the time panels to the new curve
            self.apply({"curve": DRAWN})
            self.drag_note = ""
        self.stroke = []
        self.throttle.request()

    def free_hover(self, event):
        if event.inaxes is not self.ax:
            return None
        pts = self.ax.transData.transform(self.frame["path"])
        d = np.hypot(pts[:, 0] - event.x, pts[:, 1] - event.y)
        i = int(np.argmin(d))
        if d[i] > HOVER_PX:
            return Cursors.SELECT_REGION  # a crosshair: pressing here draws
        if self.apply({"t": float(self.frame["series"]["t"][i])}, pointer=True):
            self.drag_note = ""
            self.throttle.request()
        return Cursors.HAND

    def build(self, frame):
        mosaic = [["plane", "theta"], ["plane", "V"], ["plane", "omega"]]
        ax = self.fig.subplot_mosaic(mosaic, width_ratios=[1.25, 1])
        self.ax, self.ax_th, self.ax_v, self.ax_w = (
            ax[k] for k in ("plane", "theta", "V", "omega")
        )
        (self.path_line,) = self.ax.plot([], [], color=COLORS["grey"], lw=2, label="z(t) = (x, y)")
        # The stroke being drawn, before it becomes a curve.
        (self.ink,) = self.ax.plot([], [], color=COLORS["black"], lw=1, ls="--", zorder=7)
        self.circle = Circle(
            (0, 0),
            1,
            fill=False,
            color=COLORS["sky"],
            lw=2,
            ls="--",
            label="curvature circle",
            zorder=2,  # over the grid like the lines; a moving patch under it redraws the axes
        )
        self.ax.add_patch(self.circle)
        (self.centre_dot,) = self.ax.plot([], [], "+", color=COLORS["sky"], ms=10, mew=2)
        (self.radius_line,) = self.ax.plot([], [], color=COLORS["sky"], lw=1)
        self.robot = robot_patch(self.ax, COLORS["blue"], scale=0.6)
        self.arrow = self.ax.quiver(
            [0.0],
            [0.0],
            [1.0],
            [0.0],
            angles="xy",
            scale_units="xy",
            scale=1,
            color=COLORS["orange"],
            width=0.012,
            zorder=6,
            label="heading θ",
        )
        self.ax.set(xlabel="x [m]", ylabel="y [m]", aspect="equal")
        self.ax.grid(alpha=0.3)
        self.ax.legend(loc="upper right", fontsize=8)
        panels = (
            (self.ax_th, COLORS["purple"], "θ [rad]"),
            (self.ax_v, COLORS["green"], "V [m/s]"),
            (self.ax_w, COLORS["vermillion"], "ω [rad/s]"),
        )
        self.series_lines, self.cursors, self.dots = [], [], []
        for a, color, label in panels:
            (line,) = a.plot([], [], color=color, lw=2)
            (dot,) = a.plot([], [], "o", color=color, ms=6)
            self.series_lines.append(line)
            self.dots.append(dot)
            self.cursors.append(a.axvline(0, color=COLORS["black"], lw=1))
            a.set_ylabel(label)
            a.set_xlim(0, PERIOD)
            a.grid(alpha=0.3)
        self.ax_th.set_ylim(-3.5, 3.5)
        self.ax_w.set_xlabel("t [s]")
        for a in (self.ax_th, self.ax_v):
            a.tick_params(labelbottom=False)
        self.message = add_message(self.fig)
        self._limits_for = None

    def _fit_axes(self, frame):
        # Re-fit the axes only when the curve or its size changes, so a time drag keeps them
        # still; a drawing stays on the floor it was drawn on.
        drawn = frame["curve"] == DRAWN
        key = (frame["curve"], id(self.drawn) if drawn else frame["size"])
        if key == self._limits_for:
            return
        self._limits_for = key
        p = frame["path"]
        if not drawn:
            half = max(float(np.abs(p).max()), 0.5) + 1.2
            self.ax.set_xlim(-half, half)
            self.ax.set_ylim(-half * 0.75, half * 0.75)
        s = frame["series"]
        for a, y in ((self.ax_v, s["V"]), (self.ax_w, s["omega"])):
            y = y[np.isfinite(y)]
            lo, hi = (min(float(y.min()), 0.0), max(float(y.max()), 0.0)) if len(y) else (0, 1)
            pad = 0.15 * max(hi - lo, 0.2)
            a.set_ylim(lo - pad, hi + pad)

    def update(self, frame):
        self._fit_axes(frame)
        self.path_line.set_data(frame["path"][:, 0], frame["path"][:, 1])
        ink = np.array(self.stroke).reshape(-1, 2)
        self.ink.set_data(ink[:, 0], ink[:, 1])
        s = frame["series"]
        for line, (u, w) in zip(
            self.series_lines, ((s["theta_t"], s["theta"]), (s["t"], s["V"]), (s["t"], s["omega"]))
        ):
            line.set_data(u, w)
        t = frame["t"]
        for cursor, dot, value in zip(
            self.cursors, self.dots, (frame["theta"], frame["V"], frame["omega"])
        ):
            cursor.set_xdata([t, t])
            dot.set_data([t], [value])
        x, y = frame["point"]
        stopped = bool(show_message(self.message, frame["message"]))
        th = 0.0 if stopped else frame["theta"]
        place_robot(self.robot, x, y, th)
        self.arrow.set_offsets([[x, y]])
        self.arrow.set_UVC([ARROW * np.cos(th)], [ARROW * np.sin(th)])
        self.arrow.set_visible(not stopped)
        self.robot.set_visible(not stopped)
        turning = frame["status"] == "turning"
        self.circle.set_visible(turning)
        self.centre_dot.set_visible(turning)
        self.radius_line.set_visible(turning)
        if turning:
            cx, cy = frame["centre"]
            self.circle.set_center((cx, cy))
            self.circle.set_radius(frame["radius"])
            self.centre_dot.set_data([cx], [cy])
            self.radius_line.set_data([x, cx], [y, cy])
        self.ax.set_title(self._title(frame))

    @staticmethod
    def _title(frame):
        if frame["status"] == "stopped":
            return f"t = {frame['t']:.1f} s: stopped, θ and ω undefined"
        radius = (
            "straight (infinite radius)"
            if frame["status"] == "straight"
            else f"radius V/|ω| = {frame['radius']:.2f} m"
        )
        omega = frame["omega"] if abs(frame["omega"]) >= 5e-4 else 0.0  # no "-0.000"
        return (
            f"t = {frame['t']:.1f} s   θ = {frame['theta']:+.3f}   V = {frame['V']:.3f}   "
            f"ω = {omega:+.3f}\n{radius}"
        )

    def readout_html(self, frame):
        (x, y), (xd, yd), (xdd, ydd) = frame["point"], frame["vel"], frame["acc"]
        flat = (
            f"t = {frame['t']:.2f} s: x = {x:+.3f}, y = {y:+.3f} m; ẋ = {xd:+.3f}, "
            f"ẏ = {yd:+.3f} m/s; ẍ = {xdd:+.3f}, ÿ = {ydd:+.3f} m/s²"
        )
        if frame["status"] == "stopped":
            return f"{flat}<br><b>{html.escape(frame['message'])}</b>"
        th = frame["theta"]
        note = ""
        if xd < 0:
            note = (
                f" (plain arctan(ẏ/ẋ) would give {frame['arctan']:+.3f} rad, off by π: "
                "ẋ < 0 puts the heading in the left half-plane)"
            )
        if frame["status"] == "straight":
            radius = "straight (infinite radius): ω ≈ 0, no curvature circle"
        else:
            turn = "left" if frame["omega"] > 0 else "right"
            radius = f"curvature circle radius V/|ω| = {frame['radius']:.3f} m, turning {turn}"
        return (
            f"{flat}<br>θ = atan2(ẏ, ẋ) = <b>{th:+.4f} rad</b> ({np.degrees(th):+.1f}°){note}"
            f"<br>V = √(ẋ² + ẏ²) = <b>{frame['V']:.4f} m/s</b>; "
            f"ω = (ẋÿ − ẏẍ)/V² = <b>{frame['omega']:+.4f} rad/s</b><br>{radius}"
        )


def flatness_explorer(**params) -> FlatnessExplorer:
    """The chapter-4 figure; keyword arguments set initial control values.

    ``draggable=False`` keeps the slider form even where the figure could take the mouse.
    """
    return FlatnessExplorer(**params)
