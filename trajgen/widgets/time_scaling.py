"""Chapter 6's time-scaling figure: the path stays, the clock stretches, the profiles flatten.

In JupyterLab the end of the speed curve, at t = T, is a handle: drag it right to stretch the
clock (the T slider follows).
"""

from __future__ import annotations

import html

import numpy as np

from .base import COLORS, TEXT_COLORS, InteractiveFigure, add_message, show_message, slider
from .handles import Handle
from .models.time_scaling import GOAL, T0, time_scaling_frame

#: Time axis and fixed value ranges of the profile panels, so that stretching is visible.
T_RANGE = (8.0, 40.0)
V_TOP, OMEGA_TOP = 1.8, 3.1


def _above(values, limit):
    """``values`` where ``|values|`` exceeds ``limit``, NaN elsewhere (the part drawn red)."""
    values = np.asarray(values, dtype=float)
    return np.where(np.abs(values) > limit, values, np.nan)


class TimeScaling(InteractiveFigure):
    """Top: the fixed path with 1 s clock ticks. Bottom: V(t) and omega(t) against the limits."""

    main_control = "T"
    alt = (
        "Top: the fixed path from (0, 0) to (5, 5) with dots where the robot is every second. "
        "Bottom left: the speed V(t) against a dashed limit V_max; bottom right: the turn rate "
        "omega(t) against dashed limits plus and minus omega_max; parts above a limit are red. "
        "A label says whether the trajectory is feasible"
    )
    size = (9.0, 6.4)

    def make_controls(self):
        return {
            "T": slider("T [s]", T0, *T_RANGE, 0.1, ".1f"),
            "v_max": slider("V_max [m/s]", 0.5, 0.0, 1.5, 0.05),
            "omega_max": slider("ω_max [rad/s]", 1.0, 0.0, 3.0, 0.05),
        }

    def static_values(self):
        # Every 2 s, plus the homework's 15 s (the default) and 27.1 s, just past the shortest
        # feasible duration (27.04 s).
        return sorted([*np.arange(8.0, 40.1, 2.0).tolist(), 15.0, 27.1])

    def model(self, **p):
        return time_scaling_frame(**p)

    def make_handles(self):
        # A stretch by k = T / T0 divides every speed by k, the arrival speed too.
        return [
            Handle(
                name="T",
                label="the end of the speed curve",
                ax=self.ax_v,
                place=lambda p: (p["T"], GOAL[3] * T0 / p["T"]),
                drag=lambda x, y, p: {"T": x},
                color=COLORS["green"],
            )
        ]

    def build(self, frame):
        ax = self.fig.subplot_mosaic([["path", "path"], ["V", "omega"]], height_ratios=[1.1, 1])
        self.ax_p, self.ax_v, self.ax_w = ax["path"], ax["V"], ax["omega"]
        (self.path_line,) = self.ax_p.plot([], [], color=COLORS["blue"], lw=2.5, label="path")
        (self.tick_dots,) = self.ax_p.plot(
            [], [], "o", ls="none", color=COLORS["black"], ms=4, label="robot every 1 s"
        )
        self.ax_p.set(xlabel="x [m]", ylabel="y [m]", title="the path (the same for every T)")
        self.ax_p.set_aspect("equal")
        self.ax_p.set_xlim(-1.5, 6.5)
        self.ax_p.set_ylim(-1.0, 6.0)
        self.ax_p.grid(alpha=0.3)
        self.ax_p.legend(loc="upper left", fontsize=8)
        self.verdict = self.ax_p.text(
            1.02, 0.5, "", transform=self.ax_p.transAxes, fontsize=14, weight="bold", va="center"
        )
        (self.v_line,) = self.ax_v.plot([], [], color=COLORS["green"], lw=2, label="V(t)")
        (self.v_over,) = self.ax_v.plot(
            [], [], color=COLORS["vermillion"], lw=3, label="over the limit"
        )
        self.v_lim = self.ax_v.axhline(0, color=COLORS["black"], ls="--", lw=1.2, label="V_max")
        (self.w_line,) = self.ax_w.plot([], [], color=COLORS["green"], lw=2, label="ω(t)")
        (self.w_over,) = self.ax_w.plot(
            [], [], color=COLORS["vermillion"], lw=3, label="over the limit"
        )
        self.w_lims = [
            self.ax_w.axhline(0, color=COLORS["black"], ls="--", lw=1.2, label=label)
            for label in ("±ω_max", None)
        ]
        self.ax_w.axhline(0, color=COLORS["grey"], lw=0.8)
        self.ax_v.set(xlabel="t [s]", ylabel="V [m/s]", title="speed", ylim=(0, V_TOP))
        self.ax_w.set(
            xlabel="t [s]", ylabel="ω [rad/s]", title="turn rate", ylim=(-OMEGA_TOP, OMEGA_TOP)
        )
        self.end_lines = []
        for a in (self.ax_v, self.ax_w):
            a.set_xlim(0, T_RANGE[1])
            a.grid(alpha=0.3)
            a.legend(loc="upper right", fontsize=8)
            self.end_lines.append(a.axvline(0, color=COLORS["grey"], lw=1, ls=":"))
        self.message = add_message(self.fig)

    def update(self, frame):
        show_message(self.message, frame["message"])
        self.path_line.set_data(*frame["path"])
        self.tick_dots.set_data(*frame["ticks"])
        t, V, w = frame["t"], frame["V"], frame["omega"]
        vm, wm = frame["v_max"], frame["omega_max"]
        self.v_line.set_data(t, V)
        self.v_over.set_data(t, _above(V, vm))
        self.v_lim.set_ydata([vm, vm])
        self.w_line.set_data(t, w)
        self.w_over.set_data(t, _above(w, wm))
        for line, sign in zip(self.w_lims, (1, -1)):
            line.set_ydata([sign * wm, sign * wm])
        for line in self.end_lines:
            line.set_xdata([frame["T"], frame["T"]])
        ok = frame["feasible"]
        self.verdict.set_text("feasible" if ok else "infeasible")
        self.verdict.set_color(COLORS["green"] if ok else COLORS["vermillion"])

    def readout_html(self, frame):
        def check(ok, peak, name, limit, unit):
            sign = "≤" if ok else ">"
            return f"peak {name} = {peak:.3f} {unit} {sign} {name}_max = {limit:g} {unit}"

        verdict = (
            f"<b style='color:{TEXT_COLORS['green']}'>feasible</b>"
            if frame["feasible"]
            else f"<b style='color:{TEXT_COLORS['vermillion']}'>infeasible</b>"
        )
        parts = [
            f"T = {frame['T']:.2f} s, stretch k = T/{T0:g} = {frame['k']:.4f}: {verdict}",
            check(frame["speed_ok"], frame["peak_V"], "V", frame["v_max"], "m/s"),
            check(frame["turn_ok"], frame["peak_omega"], "ω", frame["omega_max"], "rad/s"),
        ]
        if frame["message"]:
            parts.append(f"<b>{html.escape(frame['message'])}</b>")
        else:
            parts.append(
                f"shortest feasible duration T = {frame['T_needed']:.2f} s "
                f"(k = {frame['k_needed']:.4f})"
            )
        return "<br>".join(parts)


def time_scaling(**params) -> TimeScaling:
    """The chapter-6 figure; keyword arguments set initial control values.

    ``draggable=False`` keeps the slider form even where the figure could take the mouse.
    """
    return TimeScaling(**params)
