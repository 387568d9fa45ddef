"""Chapter 2's cubic explorer: set four boundary conditions and T, watch M a = b solved live."""

from __future__ import annotations

import html

import numpy as np

from .base import COLORS, InteractiveFigure, add_message, show_message, slider
from .limits import hold_view
from .models.cubic_explorer import cubic_explorer_frame


class CubicExplorer(InteractiveFigure):
    """x(t) (orange) and xdot(t) (green) of the cubic through the chosen boundary conditions."""

    main_control = "T"
    alt = (
        "Two panels: left, the cubic x(t) from x(0) to x(T) with the boundary points marked; "
        "right, its velocity xdot(t) with the boundary velocities marked"
    )
    size = (9.0, 3.5)

    def make_controls(self):
        return {
            "x0": slider("x(0)", 0.0, -5, 5),
            "xdot0": slider("ẋ(0)", 1.0, -3, 3),
            "xf": slider("x(T)", 4.0, -5, 5),
            "xdotf": slider("ẋ(T)", 0.0, -3, 3),
            "T": slider("T [s]", 2.0, 0.0, 6.0, 0.05),
        }

    def static_values(self):
        return list(np.linspace(0.5, 6.0, self.static_frames))

    def model(self, **p):
        return cubic_explorer_frame(**p)

    def build(self, frame):
        self.ax_x, self.ax_v = self.fig.subplots(1, 2)
        (self.line_x,) = self.ax_x.plot([], [], color=COLORS["orange"], lw=2.5, label="x(t)")
        (self.line_v,) = self.ax_v.plot([], [], color=COLORS["green"], lw=2.5, label="ẋ(t)")
        self.ends_x = self.ax_x.scatter([], [], color=COLORS["black"], zorder=3)
        self.ends_v = self.ax_v.scatter([], [], color=COLORS["black"], zorder=3)
        self.ax_x.set(xlabel="t [s]", ylabel="x [m]", title="position x(t)")
        self.ax_v.set(xlabel="t [s]", ylabel="ẋ [m/s]", title="velocity ẋ(t)")
        # one time axis for every T: a longer T is seen as the same fit stretched out
        t_max = self.controls["T"].max
        for ax in (self.ax_x, self.ax_v):
            ax.set_xlim(0, t_max)
            ax.grid(alpha=0.3)
            ax.axhline(0, color=COLORS["grey"], lw=0.8)
        self.coeff_text = self.ax_x.text(
            0.02, 0.97, "", transform=self.ax_x.transAxes, va="top", family="monospace", fontsize=9
        )
        self.message = add_message(self.fig)

    def update(self, frame):
        bad = show_message(self.message, frame["message"])
        t, x, v = frame["t"], frame["x"], frame["xdot"]
        self.line_x.set_data(t, x)
        self.line_v.set_data(t, v)
        if bad:
            self.ends_x.set_offsets(np.empty((0, 2)))
            self.ends_v.set_offsets(np.empty((0, 2)))
            self.coeff_text.set_text("")
            return
        self.ends_x.set_offsets([[t[0], x[0]], [t[-1], x[-1]]])
        self.ends_v.set_offsets([[t[0], v[0]], [t[-1], v[-1]]])
        a = frame["coeffs"]
        self.coeff_text.set_text("\n".join(f"a{i} = {c:+.4f}" for i, c in enumerate(a)))
        for ax, y in ((self.ax_x, x), (self.ax_v, v)):
            lo, hi = float(y.min()), float(y.max())
            pad = 0.1 * max(hi - lo, 1.0)
            hold_view(ax, y=(lo - pad, hi + pad))

    def readout_html(self, frame):
        if frame["message"]:
            return f"<b>{html.escape(frame['message'])}</b>"
        M, b, a = frame["M"], frame["b"], frame["coeffs"]
        rows = "".join(
            "<tr>"
            + "".join(f"<td>{m:.4g}</td>" for m in M[i])
            + f"<td>&nbsp;</td><td>{b[i]:.4g}</td>"
            f"<td>&nbsp;</td><td>a{i} = {a[i]:.4f}</td></tr>"
            for i in range(4)
        )
        return (
            "<table class='tg-readout'><tr><th colspan=4>M</th><th></th><th>b</th><th></th>"
            f"<th>a = M⁻¹ b</th></tr>{rows}</table>"
        )


def cubic_explorer(**params) -> CubicExplorer:
    """The chapter-2 figure; keyword arguments set initial control values."""
    return CubicExplorer(**params)
