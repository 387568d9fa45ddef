"""Chapter 3's figure: reshape a curve, see which pieces a unicycle cannot turn fast enough for.

In JupyterLab the inner control points P1 and P2 are handles: drag them and the pieces that
need more than omega_max turn vermillion as you go; the sliders follow them.
"""

from __future__ import annotations

import html

import numpy as np
from matplotlib.collections import LineCollection

from .artists import path_segments
from .base import COLORS, TEXT_COLORS, InteractiveFigure, add_message, show_message, slider
from .handles import Handle
from .models.nonholonomic import N_ARROWS, nonholonomic_frame

ARROW = 1.0  # heading arrow length on the floor [m]


def _colours(too_fast) -> list[str]:
    return [COLORS["vermillion"] if bad else COLORS["green"] for bad in too_fast]


class Nonholonomic(InteractiveFigure):
    """Left: the curve on the floor, heading arrows, pieces over omega_max in red.
    Right: the required |omega(t)| against the limit."""

    main_control = "p1x"
    alt = (
        "Two panels: left, a cubic Bezier curve from (0, 0) to (6, 0) with its control polygon and "
        "the heading a unicycle needs drawn as arrows along it, pieces that need a turn rate above "
        "omega_max in red and the others in green; right, the required turn rate |omega(t)| "
        "against the dashed limit omega_max"
    )
    size = (10.0, 4.4)

    def make_controls(self):
        return {
            "p1x": slider("P1 x [m]", 2.0, -2.0, 8.0),
            "p1y": slider("P1 y [m]", 3.0, -4.0, 4.0),
            "p2x": slider("P2 x [m]", 4.0, -2.0, 8.0),
            "p2y": slider("P2 y [m]", -3.0, -4.0, 4.0),
            "omega_max": slider("ω_max [rad/s]", 0.5, 0.1, 3.0, 0.05),
            "T": slider("T [s]", 10.0, 0.0, 30.0, 0.5, ".1f"),
        }

    def static_values(self):
        # P1 swept across the floor: the bends sharpen at both ends of the sweep (a hook
        # behind the start, then one past the goal), gentlest in between.
        return list(np.linspace(-2.0, 8.0, self.static_frames))

    def model(self, **p):
        return nonholonomic_frame(**p)

    def make_handles(self):
        def point(i):
            x, y = f"p{i}x", f"p{i}y"
            return Handle(
                name=f"P{i}",
                label=f"control point P{i}",
                ax=self.ax_map,
                place=lambda p: (p[x], p[y]),
                drag=lambda px, py, p: {x: px, y: py},
                color=COLORS["blue"],
            )

        return [point(1), point(2)]

    def build(self, frame):
        self.ax_map, self.ax_w = self.fig.subplots(1, 2, width_ratios=[3, 2])
        ax = self.ax_map
        (self.polygon,) = ax.plot([], [], "--", color=COLORS["grey"], lw=1, label="control polygon")
        self.ends = ax.scatter([], [], marker="s", s=50, color=COLORS["black"], zorder=4)
        self.inner = ax.scatter(
            [], [], s=70, facecolor="white", edgecolor=COLORS["blue"], lw=2, zorder=4
        )
        self.labels = [ax.text(0, 0, f"P{i}", fontsize=10, zorder=6) for i in range(4)]
        self.curve = LineCollection([], linewidths=6, capstyle="round", zorder=2)
        ax.add_collection(self.curve)
        zeros = np.zeros(N_ARROWS)
        self.arrows = ax.quiver(
            zeros,
            zeros,
            zeros,
            zeros,
            angles="xy",
            scale_units="xy",
            scale=1,
            width=0.005,
            headwidth=4,
            headlength=5,
            color=COLORS["black"],
            zorder=5,
        )
        self.peak = ax.scatter(
            [], [], marker="x", s=80, color=COLORS["black"], zorder=6, label="peak |ω|"
        )
        ax.set(xlabel="x [m]", ylabel="y [m]", title="heading the unicycle needs")
        # A Bezier curve stays inside the hull of its control points, so the sliders' ranges
        # bound everything drawn: fixed limits keep the floor still while dragging.
        ax.set(xlim=(-2.6, 8.6), ylim=(-4.6, 4.6))
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.legend(loc="lower left", fontsize=8)

        w = self.ax_w
        self.w_line = LineCollection([], linewidths=2.5, zorder=2)
        w.add_collection(self.w_line)
        self.limit = w.axhline(0, color=COLORS["black"], ls="--", lw=1.2, label="ω_max")
        self.clip_text = w.text(
            0.02, 0.97, "", transform=w.transAxes, va="top", fontsize=9, color=COLORS["vermillion"]
        )
        w.set(xlabel="t [s]", ylabel="|ω| [rad/s]", title="turn rate it demands")
        w.grid(alpha=0.3)
        w.legend(loc="upper right", fontsize=9)
        self.message = add_message(self.fig)
        self.message.set_position((0.5, 0.2))  # below the curve's usual place on the floor

    def update(self, frame):
        show_message(self.message, frame["message"])
        P = frame["control"]
        self.polygon.set_data(P[:, 0], P[:, 1])
        self.ends.set_offsets(P[[0, 3]])
        self.inner.set_offsets(P[[1, 2]])
        for i, label in enumerate(self.labels):
            label.set_position((P[i, 0] + 0.15, P[i, 1] + 0.15))
        self.limit.set_ydata([frame["omega_max"]] * 2)
        if len(frame["t"]) == 0:  # T too short: nothing to colour
            self.curve.set_segments([])
            self.w_line.set_segments([])
            self.arrows.set_UVC(np.zeros(N_ARROWS), np.zeros(N_ARROWS))
            self.peak.set_offsets(np.empty((0, 2)))
            self.clip_text.set_text("")
            return
        colours = _colours(frame["too_fast"])
        self.curve.set_segments(path_segments(frame["x"], frame["y"]))
        self.curve.set_colors(colours)
        a = frame["arrows"]
        self.arrows.set_offsets(np.column_stack([a["x"], a["y"]]))
        u = np.where(np.isnan(a["theta"]), 0.0, ARROW * np.cos(a["theta"]))
        v = np.where(np.isnan(a["theta"]), 0.0, ARROW * np.sin(a["theta"]))
        self.arrows.set_UVC(u, v)
        i = int(np.argmin(np.abs(frame["t"] - frame["t_peak"])))
        self.peak.set_offsets([[frame["x"][i], frame["y"][i]]])

        # |omega| panel: the chart is capped so that a near-cusp does not flatten everything else.
        t, w = frame["t"], np.abs(frame["omega"])
        cap = max(2.5 * frame["omega_max"], 1.0)
        shown = np.minimum(np.where(np.isnan(w), 0.0, w), 1.2 * cap)
        self.w_line.set_segments(path_segments(t, shown))
        self.w_line.set_colors(colours)
        self.ax_w.set_xlim(0, frame["T"])
        self.ax_w.set_ylim(0, 1.15 * cap)
        clipped = frame["peak_omega"] > 1.15 * cap
        self.clip_text.set_text(
            f"peak {_fmt(frame['peak_omega'])} rad/s is off the chart" if clipped else ""
        )

    def readout_html(self, frame):
        if not len(frame["t"]):
            return f"<b>{html.escape(frame['message'])}</b>"
        share = frame["share_too_fast"]
        verdict = (
            "<span style='color:{c}'><b>drivable</b></span>: every piece is within ω_max".format(
                c=TEXT_COLORS["green"]
            )
            if share == 0
            else "<span style='color:{c}'><b>not drivable</b></span>: {p:.0f}% of the curve "
            "needs more than ω_max".format(c=TEXT_COLORS["vermillion"], p=100 * share)
        )
        msg = f"<br><b>{html.escape(frame['message'])}</b>" if frame["message"] else ""
        return (
            f"peak |ω| = <b>{_fmt(frame['peak_omega'])} rad/s</b> at t = {frame['t_peak']:.2f} s "
            f"(limit ω_max = {frame['omega_max']:.2f} rad/s); "
            f"lowest speed V = {frame['min_V']:.3f} m/s at t = {frame['t_min_V']:.2f} s; "
            f"{verdict}.{msg}"
        )


def _fmt(value: float) -> str:
    return "∞" if np.isinf(value) else f"{value:.3f}"


def nonholonomic(**params) -> Nonholonomic:
    """The chapter-3 figure; keyword arguments set initial control values.

    ``draggable=False`` keeps the slider form even where the figure could take the mouse.
    """
    return Nonholonomic(**params)
