"""Chapter 7's effort trade-off: one weight decides between a gentle glide and a rush."""

from __future__ import annotations

import html

import numpy as np

from .base import COLORS, InteractiveFigure, add_message, log_slider, show_message, slider
from .limits import hold_view
from .models.effort_tradeoff import effort_tradeoff_frame

#: Exponents of the weight slider: w from 10**W_EXP[0] to 10**W_EXP[1] [s^4].
W_EXP = (-3.0, 2.0)


class EffortTradeoff(InteractiveFigure):
    """Position, velocity and acceleration of the optimal 1-D motion, with the w -> inf limit."""

    main_control = "w"
    alt = (
        "Three panels over time: the position of a point moving from 0 to 1, its velocity and its "
        "acceleration, each solid for the optimum at the chosen effort weight and dashed for the "
        "minimum-effort cubic; a small weight gives an early, steep rush with large "
        "accelerations, a large weight a gentle glide that matches the cubic"
    )
    size = (10.0, 3.4)

    def make_controls(self):
        return {
            "w": log_slider("effort weight w [s⁴]", 0.1, *W_EXP),
            "T": slider("T [s]", 2.0, 0.0, 5.0, 0.1, ".1f"),
        }

    def static_values(self):
        return list(10.0 ** np.linspace(*W_EXP, self.static_frames))

    def model(self, **p):
        return effort_tradeoff_frame(**p)

    def build(self, frame):
        self.ax_x, self.ax_v, self.ax_u = self.fig.subplots(1, 3)
        blue, grey = COLORS["blue"], COLORS["grey"]
        (self.line_x,) = self.ax_x.plot([], [], color=blue, lw=2.5, label="optimum")
        (self.ref_x,) = self.ax_x.plot([], [], "--", color=grey, lw=1.5, label="w → ∞ (cubic)")
        self.goal = self.ax_x.axhline(1.0, color=COLORS["green"], lw=1, label="goal")
        (self.line_v,) = self.ax_v.plot([], [], color=blue, lw=2.5)
        (self.ref_v,) = self.ax_v.plot([], [], "--", color=grey, lw=1.5)
        (self.line_u,) = self.ax_u.plot([], [], color=COLORS["vermillion"], lw=2, ds="steps-post")
        (self.ref_u,) = self.ax_u.plot([], [], "--", color=grey, lw=1.5)
        self.ax_x.set(xlabel="t [s]", ylabel="x [m]", title="position")
        self.ax_v.set(xlabel="t [s]", ylabel="v [m/s]", title="velocity")
        self.ax_u.set(xlabel="t [s]", ylabel="u [m/s²]", title="acceleration (effort)")
        for ax in (self.ax_x, self.ax_v, self.ax_u):
            ax.grid(alpha=0.3)
            ax.axhline(0, color=grey, lw=0.8)
        self.ax_x.legend(loc="lower right", fontsize=8)
        self.terms = self.ax_u.text(
            0.97,
            0.97,
            "",
            transform=self.ax_u.transAxes,
            ha="right",
            va="top",
            fontsize=9,
            family="monospace",
            bbox={"facecolor": "white", "edgecolor": grey, "alpha": 0.85},
        )
        self.message = add_message(self.fig)

    def update(self, f):
        bad = show_message(self.message, f["message"])
        t = f["t"]
        self.line_x.set_data(t, f["x"])
        self.ref_x.set_data(t, f["x_ref"])
        self.line_v.set_data(t, f["v"])
        self.ref_v.set_data(t, f["v_ref"])
        if bad:
            self.line_u.set_data([], [])
            self.ref_u.set_data([], [])
            self.terms.set_text("")
            return
        T = f["T"]
        u = f["u"]
        self.line_u.set_data(t, np.append(u, u[-1]))  # steps-post: u_k held on [t_k, t_k+1)
        self.ref_u.set_data([0, T], [6 / T**2, -6 / T**2])
        self.terms.set_text(
            f"w·E = {f['w'] * f['effort']:8.3f}\n  L = {f['tracking']:8.3f}\n"
            f"max|u| = {f['peak_u']:6.2f}"
        )
        vtop = max(float(f["v"].max()), float(f["v_ref"].max()))
        ulo = min(float(u.min()), -f["u_ref_peak"])
        uhi = max(float(u.max()), f["u_ref_peak"])
        pad = 0.08 * (uhi - ulo)
        hold_view(self.ax_x, x=(0, T), y=(-0.05, max(1.1, 1.05 * float(f["x"].max()))))
        hold_view(self.ax_v, x=(0, T), y=(min(-0.05 * vtop, 1.1 * float(f["v"].min())), 1.1 * vtop))
        hold_view(self.ax_u, x=(0, T), y=(ulo - pad, uhi + pad))

    def readout_html(self, f):
        if f["message"]:
            return f"<b>{html.escape(f['message'])}</b>"
        rows = [
            ("effort weight w", f"{f['w']:.3g} s⁴", ""),
            (
                "effort E = Σ u² Δt",
                f"{f['effort']:.4f} m²/s³",
                f"w → ∞: 12/T³ = {12 / f['T'] ** 3:.4f}",
            ),
            ("tracking L = Σ (x − 1)² Δt", f"{f['tracking']:.4f} m² s", "time spent away from 1"),
            ("total J = w E + L", f"{f['cost']:.4f}", ""),
            (
                "peak |acceleration|",
                f"{f['peak_u']:.3f} m/s²",
                f"w → ∞: 6/T² = {f['u_ref_peak']:.3f}",
            ),
            ("peak velocity", f"{f['peak_v']:.3f} m/s", f"w → ∞: 1.5/T = {1.5 / f['T']:.3f}"),
            ("first at x ≥ 0.9", f"t = {f['t90']:.2f} s", f"of T = {f['T']:g} s"),
        ]
        body = "".join(f"<tr><td>{a}</td><td>{b}</td><td>{c}</td></tr>" for a, b, c in rows)
        return f"<table class='tg-readout'>{body}</table>"


def effort_tradeoff(**params) -> EffortTradeoff:
    """The chapter-7 figure; keyword arguments set initial control values."""
    return EffortTradeoff(**params)
