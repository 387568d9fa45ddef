"""Chapter 5's pipeline explorer: the homework spec with its end speed, heading and duration."""

from __future__ import annotations

import html

import numpy as np

from .artists import place_robot, robot_patch
from .base import COLORS, InteractiveFigure, add_message, show_message, slider
from .limits import hold_view
from .models.pipeline_explorer import GOAL, OMEGA_MAX, START, V_MAX, pipeline_explorer_frame

#: The omega panel is clipped here [rad/s]: near-stops make the turn rate spike without bound.
OMEGA_CLIP = 6.0


class PipelineExplorer(InteractiveFigure):
    """Path from (0, 0) to (5, 5), with V(t) and omega(t) against the limits of chapter 6."""

    main_control = "T"
    alt = (
        "Left: the planned path from (0, 0) to (5, 5), leaving and arriving with the chosen "
        "heading, with a dot at the midpoint in time. Right: the speed V(t) against a dashed "
        "limit of 0.5 m/s and the turn rate omega(t) against dashed limits of plus and minus "
        "1 rad/s, with the peaks marked"
    )
    size = (10.0, 4.6)

    def make_controls(self):
        return {
            "V": slider("end speed V [m/s]", 0.5, 0.0, 1.5, 0.05),
            "theta_deg": slider("end heading θ [°]", -90.0, -180, 180, 5, ".0f"),
            "T": slider("T [s]", 15.0, 0.0, 40.0, 0.5, ".1f"),
        }

    def static_values(self):
        return list(np.linspace(5.0, 40.0, self.static_frames))

    def model(self, **p):
        return pipeline_explorer_frame(**p)

    def build(self, frame):
        ax = self.fig.subplot_mosaic([["path", "V"], ["path", "omega"]], width_ratios=[1, 1.2])
        self.ax_p, self.ax_v, self.ax_w = ax["path"], ax["V"], ax["omega"]
        (self.path_line,) = self.ax_p.plot([], [], color=COLORS["blue"], lw=2.5)
        (self.mid_dot,) = self.ax_p.plot(
            [], [], "o", color=COLORS["black"], ms=7, label="t = T/2", zorder=6
        )
        self.start_robot = robot_patch(self.ax_p, COLORS["orange"])
        self.goal_robot = robot_patch(self.ax_p, COLORS["green"])
        place_robot(self.start_robot, *START, 0.0)
        place_robot(self.goal_robot, *GOAL, 0.0)
        self.ax_p.set(xlabel="x [m]", ylabel="y [m]", title="path")
        self.ax_p.set_aspect("equal", adjustable="datalim")
        self.ax_p.margins(0.12)
        self.ax_p.grid(alpha=0.3)
        self.ax_p.legend(loc="upper left", fontsize=8)
        (self.v_line,) = self.ax_v.plot([], [], color=COLORS["green"], lw=2, label="V(t)")
        (self.w_line,) = self.ax_w.plot([], [], color=COLORS["vermillion"], lw=2, label="ω(t)")
        self.ax_v.axhline(V_MAX, color=COLORS["black"], ls="--", lw=1.2, label="V_max")
        for sign in (1, -1):
            self.ax_w.axhline(sign * OMEGA_MAX, color=COLORS["black"], ls="--", lw=1.2)
        self.ax_w.axhline(0, color=COLORS["grey"], lw=0.8)
        (self.v_peak,) = self.ax_v.plot([], [], "v", color=COLORS["black"], ms=8, label="peak")
        (self.w_peak,) = self.ax_w.plot([], [], "v", color=COLORS["black"], ms=8)
        self.mid_lines = [
            a.axvline(0, color=COLORS["grey"], lw=1, ls=":") for a in (ax["V"], ax["omega"])
        ]
        self.ax_v.set(ylabel="V [m/s]", title="speed and turn rate against the limits")
        for a in (self.ax_v, self.ax_w):  # one time axis for every T: stretching is seen as such
            a.set_xlim(0, self.controls["T"].max)
        self.ax_w.set(xlabel="t [s]", ylabel="ω [rad/s]")
        self.ax_v.tick_params(labelbottom=False)
        for a in (self.ax_v, self.ax_w):
            a.grid(alpha=0.3)
        self.ax_v.legend(loc="upper right", fontsize=8)
        self.message = add_message(self.fig)

    def update(self, frame):
        show_message(self.message, frame["message"])
        s = frame["series"]
        self.path_line.set_data(s["x"], s["y"])
        self.v_line.set_data(s["t"], s["V"])
        self.w_line.set_data(s["t"], s["omega"])
        if frame["T"] is None:  # nothing to draw
            for line in (self.mid_dot, self.v_peak, self.w_peak):
                line.set_data([], [])
            return
        for (x, y, th), robot in zip(frame["ends"], (self.start_robot, self.goal_robot)):
            place_robot(robot, x, y, th)
        mid = frame["mid"]
        self.mid_dot.set_data([mid["x"]], [mid["y"]])
        for line in self.mid_lines:
            line.set_xdata([mid["t"], mid["t"]])
        pk = frame["peaks"]
        self.v_peak.set_data([pk["t_V"]], [pk["V"]])
        w = np.interp(pk["t_omega"], s["t"], s["omega"]) if np.isfinite(pk["omega"]) else np.nan
        self.w_peak.set_data([pk["t_omega"]], [w])
        # Equal aspect with data limits: the panel keeps its size, the view holds path and robots.
        self.ax_p.relim()
        box = self.ax_p.dataLim
        hold_view(self.ax_p, x=(box.x0, box.x1), y=(box.y0, box.y1))
        top = OMEGA_MAX if not np.isfinite(pk["omega"]) else max(pk["omega"], OMEGA_MAX)
        top = min(1.15 * top, OMEGA_CLIP)
        hold_view(self.ax_v, y=(0, 1.15 * max(pk["V"], V_MAX)))
        hold_view(self.ax_w, y=(-top, top))

    def readout_html(self, frame):
        if frame["T"] is None:
            return f"<b>{html.escape(frame['message'])}</b>"
        mid, pk = frame["mid"], frame["peaks"]
        ax, ay = frame["coeffs"]

        def coeffs(c):
            return "[" + ", ".join(f"{v:+.6f}" for v in c) + "]"

        def verdict(peak, limit):
            if not np.isfinite(peak):
                return "undefined"
            return "within" if peak <= limit * (1 + 1e-9) else "<b>exceeds</b>"

        mid_text = (
            f"at t = T/2 = {mid['t']:.2f} s: V = <b>{mid['V']:.3f} m/s</b>, "
            f"θ = <b>{mid['theta']:.3f} rad</b> ({np.degrees(mid['theta']):.1f}°), "
            f"ω = <b>{round(mid['omega'], 3) + 0.0:.3f} rad/s</b>"
        )
        peaks = (
            f"peak V = {pk['V']:.3f} m/s at t = {pk['t_V']:.2f} s ({verdict(pk['V'], V_MAX)} "
            f"V_max = {V_MAX:g}); peak |ω| = {pk['omega']:.3f} rad/s at t = {pk['t_omega']:.2f} s "
            f"({verdict(pk['omega'], OMEGA_MAX)} ω_max = {OMEGA_MAX:g})"
        )
        msg = f"<br><b>{html.escape(frame['message'])}</b>" if frame["message"] else ""
        return (
            f"x(t) coefficients {coeffs(ax)}<br>y(t) coefficients {coeffs(ay)}<br>"
            f"{mid_text}<br>{peaks}{msg}"
        )


def pipeline_explorer(**params) -> PipelineExplorer:
    """The chapter-5 figure; keyword arguments set initial control values."""
    return PipelineExplorer(**params)
