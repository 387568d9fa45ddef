"""Chapter 8's interactive planner: the whole lesson in one figure.

Start and goal poses with speeds go in; the flat cubic trajectory comes out, drawn on the floor
and coloured where it breaks a limit; V(t) and omega(t) are plotted against V_max and
omega_max; the Drive control moves the robot along it. In JupyterLab the start and goal are
handles on the floor with a heading dot each, and so is the via point when it is on; the
sliders follow them (and work in any front end).
"""

from __future__ import annotations

import html

import ipywidgets as W
import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.lines import Line2D

from ..flatness import plan_unicycle
from .artists import path_segments, place_robot, robot_patch
from .base import COLORS, InteractiveFigure, add_message, pose_controls, show_message, slider
from .handles import Handle, pose_handles
from .limits import hold_square, hold_view
from .models.interactive_planner import DEFAULTS, N_FRAMES, interactive_planner_frame

_OK, _BAD = COLORS["blue"], COLORS["vermillion"]
#: Distance from a pose to its heading dot on the floor [m].
ARROW = 1.0
#: Relative slack on the limits, as in :class:`trajgen.LimitReport` (a speed that equals its
#: limit up to rounding is within it).
_SLACK = 1 + 1e-9


def _over(values, limit):
    """``values`` where ``|values| > limit``, NaN elsewhere (to overdraw the violations)."""
    v = np.asarray(values, dtype=float)
    with np.errstate(invalid="ignore"):
        return np.where(np.abs(v) > limit * _SLACK, v, np.nan)


class InteractivePlanner(InteractiveFigure):
    """Floor view of the planned drive (left), V(t) and omega(t) against their limits (right)."""

    main_control = "drive"
    alt = (
        "Left: the floor, with the orange start pose, the green goal pose and the planned path "
        "between them, blue where the robot stays within its speed and turn-rate limits and red "
        "where it breaks one; a blue robot drives along it. Right: the speed V(t) under a dashed "
        "line at V_max, and the turn rate omega(t) between dashed lines at plus and minus "
        "omega_max, with a marker at the robot's current time"
    )
    size = (10.0, 4.6)
    static_frames = N_FRAMES

    def make_controls(self):
        d = DEFAULTS  # the model's defaults are the sliders' initial values
        c = {}
        c.update(pose_controls("start", "start", d["start_x"], d["start_y"], d["start_theta"]))
        c["start_V"] = slider("start V [m/s]", d["start_V"], 0.0, 2.0, 0.05)
        c.update(pose_controls("goal", "goal", d["goal_x"], d["goal_y"], d["goal_theta"]))
        c["goal_V"] = slider("goal V [m/s]", d["goal_V"], 0.0, 2.0, 0.05)
        c["T"] = slider("T [s]", d["T"], 0.0, 60.0, 0.5, ".1f")
        c["v_max"] = slider("V_max [m/s]", d["v_max"], 0.1, 3.0, 0.05)
        c["omega_max"] = slider("ω_max [rad/s]", d["omega_max"], 0.1, 5.0, 0.05)
        c["via"] = W.Checkbox(value=d["via"], description="via point", indent=False)
        c["via_x"] = slider("via x", d["via_x"], -6.0, 6.0)
        c["via_y"] = slider("via y", d["via_y"], -6.0, 6.0)
        c["drive"] = W.Play(value=d["drive"], min=0, max=N_FRAMES - 1, step=1, interval=120)
        return c

    def __init__(self, **params):
        super().__init__(**params)
        self.controls["via"].observe(self._enable_via, names="value")
        self._enable_via()

    def _enable_via(self, _change=None):
        for name in ("via_x", "via_y"):
            self.controls[name].disabled = not self.controls["via"].value

    def static_values(self):
        return list(range(N_FRAMES))

    def static_label(self, value, frame):
        return f"t = {frame['now'][0]:.1f} s" if frame["traj"] is not None else f"frame {value}"

    def model(self, **p):
        return interactive_planner_frame(**p)

    def make_handles(self):
        via = Handle(
            name="via",
            label="the via point",
            ax=self.ax_xy,
            place=lambda p: (p["via_x"], p["via_y"]),
            drag=lambda x, y, p: {"via_x": x, "via_y": y},
            color=COLORS["purple"],
            shown=lambda p: p["via"],
        )
        return [
            *pose_handles(self.ax_xy, "start", "start", COLORS["orange"], ARROW),
            *pose_handles(self.ax_xy, "goal", "goal", COLORS["green"], ARROW),
            via,
        ]

    def rejection(self, p):
        def pose(end):
            return (p[f"{end}_x"], p[f"{end}_y"], np.deg2rad(p[f"{end}_theta"]), p[f"{end}_V"])

        try:  # the model's plan, without its limit checks: cheap enough for every mouse move
            via = (p["via_x"], p["via_y"]) if p["via"] else None
            plan_unicycle(pose("start"), pose("goal"), p["T"], via)
        except ValueError:
            return interactive_planner_frame(**p)["message"]
        return ""

    # -- view -------------------------------------------------------------------------------
    def build(self, frame):
        gs = self.fig.add_gridspec(2, 2, width_ratios=[1.05, 1.0])
        self.ax_xy = self.fig.add_subplot(gs[:, 0])
        self.ax_V = self.fig.add_subplot(gs[0, 1])
        self.ax_w = self.fig.add_subplot(gs[1, 1], sharex=self.ax_V)

        ax = self.ax_xy
        ax.set(xlabel="x [m]", ylabel="y [m]", title="the floor", aspect="equal")
        ax.grid(alpha=0.3)
        self.path = LineCollection([], linewidths=3, capstyle="round")
        ax.add_collection(self.path)
        self.start_robot = robot_patch(ax, COLORS["orange"], scale=1.2)
        self.goal_robot = robot_patch(ax, COLORS["green"], scale=1.2)
        self.robot = robot_patch(ax, COLORS["sky"], scale=1.2)
        self.robot.set_zorder(6)
        for ghost in (self.start_robot, self.goal_robot):
            ghost.set_alpha(0.8)
        # Thin lines along the end headings, to the heading dots where those can be dragged.
        self.headings = {
            end: ax.plot([], [], color=colour, lw=1.5, zorder=5)[0]
            for end, colour in (("start", COLORS["orange"]), ("goal", COLORS["green"]))
        }
        self.via_mark = ax.scatter(
            [], [], marker="D", s=60, color=COLORS["purple"], edgecolor="black", zorder=6
        )
        self.clock = ax.text(0.02, 0.98, "", transform=ax.transAxes, va="top", fontsize=10)
        ax.legend(
            handles=[
                Line2D([], [], color=_OK, lw=3, label="within limits"),
                Line2D([], [], color=_BAD, lw=3, label="over a limit"),
                Line2D([], [], color=COLORS["orange"], marker=">", ls="", label="start"),
                Line2D([], [], color=COLORS["green"], marker=">", ls="", label="goal"),
            ],
            loc="lower right",
            fontsize=8,
            framealpha=0.85,
        )

        for ax, name, unit in ((self.ax_V, "V", "m/s"), (self.ax_w, "ω", "rad/s")):
            ax.grid(alpha=0.3)
            ax.set_ylabel(f"{name} [{unit}]")
            ax.axhline(0, color=COLORS["grey"], lw=0.8)
        self.ax_V.set_title("speed and turn rate against their limits", fontsize=10)
        self.ax_w.set_xlabel("t [s]")
        (self.line_V,) = self.ax_V.plot([], [], color=_OK, lw=2, label="V(t)")
        (self.over_V,) = self.ax_V.plot([], [], color=_BAD, lw=2.5)
        (self.lim_V,) = self.ax_V.plot([], [], "--", color=COLORS["black"], lw=1.2, label="V_max")
        (self.line_w,) = self.ax_w.plot([], [], color=_OK, lw=2, label="ω(t)")
        (self.over_w,) = self.ax_w.plot([], [], color=_BAD, lw=2.5)
        (self.lim_w,) = self.ax_w.plot([], [], "--", color=COLORS["black"], lw=1.2, label="±ω_max")
        self.now_V = self.ax_V.axvline(0, color=COLORS["grey"], lw=1)
        self.now_w = self.ax_w.axvline(0, color=COLORS["grey"], lw=1)
        (self.dot_V,) = self.ax_V.plot([], [], "o", color=COLORS["sky"], mec="black", zorder=5)
        (self.dot_w,) = self.ax_w.plot([], [], "o", color=COLORS["sky"], mec="black", zorder=5)
        self.ax_V.legend(loc="upper right", fontsize=8)
        self.ax_w.legend(loc="upper right", fontsize=8)
        self.message = add_message(self.fig)

    def update(self, f):
        show_message(self.message, f["message"])
        start, goal = f["start"], f["goal"]
        place_robot(self.start_robot, *start[:3])
        place_robot(self.goal_robot, *goal[:3])
        for end, (x0, y0, th, _) in (("start", start), ("goal", goal)):
            self.headings[end].set_data(
                [x0, x0 + ARROW * np.cos(th)], [y0, y0 + ARROW * np.sin(th)]
            )
        via = f["via"]
        self.via_mark.set_offsets(np.empty((0, 2)) if via is None else [via])

        t, x, y, V, w = f["t"], f["x"], f["y"], f["V"], f["omega"]
        vmax, wmax = f["v_max"], f["omega_max"]
        has_plan = f["traj"] is not None
        seg = path_segments(x, y) if has_plan else np.empty((0, 2, 2))
        with np.errstate(invalid="ignore"):
            bad = (V > vmax * _SLACK) | (np.abs(w) > wmax * _SLACK) | ~np.isfinite(w)
        bad_seg = bad[:-1] | bad[1:] if has_plan else np.zeros(0, bool)
        self.path.set_segments(seg)
        self.path.set_color([_BAD if b else _OK for b in bad_seg])

        self.line_V.set_data(t, V)
        self.over_V.set_data(t, _over(V, vmax))
        self.line_w.set_data(t, w)
        self.over_w.set_data(t, _over(w, wmax))
        T = f["T"] if has_plan else 1.0
        self.lim_V.set_data([0, T], [vmax, vmax])
        self.lim_w.set_data([0, T, np.nan, 0, T], [wmax, wmax, np.nan, -wmax, -wmax])

        if has_plan:
            tn, xn, yn, thn, Vn, wn = f["now"]
            place_robot(self.robot, xn, yn, thn)
            self.robot.set_visible(True)
            self.clock.set_text(f"t = {tn:.1f} s of {f['T']:g} s")
            for line, dot, val in ((self.now_V, self.dot_V, Vn), (self.now_w, self.dot_w, wn)):
                line.set_xdata([tn, tn])
                dot.set_data([tn], [val])
        else:
            self.robot.set_visible(False)
            self.clock.set_text("")
            for dot in (self.dot_V, self.dot_w):
                dot.set_data([], [])
        self._limits(f, has_plan)

    def _limits(self, f, has_plan):
        if not self.dragging:  # the floor holds still under a dragging hand
            pts = [f["start"][:2], f["goal"][:2]]
            for p in (f["start"], f["goal"]):
                pts.append(p[:2] + ARROW * np.array([np.cos(p[2]), np.sin(p[2])]))
            if f["via"] is not None:
                pts.append(f["via"])
            pts = np.array(pts)
            if has_plan:
                pts = np.vstack([pts, np.column_stack([f["x"], f["y"]])])
            hold_square(self.ax_xy, pts.min(axis=0) - 0.7, pts.max(axis=0) + 0.7)

        self.ax_V.set_xlim(0, f["T"] if has_plan else 1.0)
        vmax, wmax = f["v_max"], f["omega_max"]
        peak_V = np.nanmax(f["V"]) if has_plan else 0.0
        peak_w = np.nanmax(np.abs(f["omega"])) if has_plan and np.isfinite(f["omega"]).any() else 0
        # Keep the limit in view, but do not let a huge spike flatten everything else. A drag
        # that outgrows a view takes it to that ceiling at once: one re-layout, not one a step.
        top_V = 1.15 * min(max(peak_V, 1.2 * vmax), 4 * vmax)
        top_w = 1.15 * min(max(peak_w, 1.2 * wmax), 4 * wmax)
        if self.dragging:
            if top_V > self.ax_V.get_ylim()[1]:
                top_V = 1.15 * 4 * vmax
            if top_w > self.ax_w.get_ylim()[1]:
                top_w = 1.15 * 4 * wmax
        hold_view(self.ax_V, y=(0, top_V))
        hold_view(self.ax_w, y=(-top_w, top_w))

    # -- readout ----------------------------------------------------------------------------
    def readout_html(self, f):
        msg = f"<p><b>{html.escape(f['message'])}</b></p>" if f["message"] else ""
        if f["traj"] is None:
            return msg
        r = f["report"]
        if r is None:
            peak_V = float(np.nanmax(f["V"]))
            finite = np.isfinite(f["omega"])
            peak_w = float(np.nanmax(np.abs(f["omega"]))) if finite.any() else np.nan
            rows = [
                ("peak V (where defined)", f"{peak_V:.3f} m/s", f"V_max = {f['v_max']:g}"),
                ("peak |ω| (where defined)", f"{peak_w:.3f} rad/s", f"ω_max = {f['omega_max']:g}"),
            ]
            verdict = "<b>undefined</b>: the plan stops somewhere (see the message)"
        else:
            rows = [
                (
                    "peak V",
                    f"{r.peak_V:.3f} m/s at t = {r.t_peak_V:.2f} s",
                    f"V_max = {r.v_max:g}: {'ok' if r.speed_ok else 'over'}",
                ),
                (
                    "peak |ω|",
                    f"{r.peak_omega:.3f} rad/s at t = {r.t_peak_omega:.2f} s",
                    f"ω_max = {r.omega_max:g}: {'ok' if r.turn_ok else 'over'}",
                ),
            ]
            if r.feasible:
                verdict = "<b>feasible</b>: both limits hold"
            else:
                k = f["stretch"]
                verdict = (
                    f"<b>infeasible</b>: stretching time by k = {k:.3f} (T = {k * f['T']:.2f} s, "
                    "same path, end speeds / k) would meet both limits"
                )
        tn, xn, yn, thn, Vn, wn = f["now"]
        now = (
            f"robot at t = {tn:.2f} s: x = {xn:.2f} m, y = {yn:.2f} m, "
            f"θ = {np.rad2deg(thn):.1f}°, V = {Vn:.3f} m/s, ω = "
            + ("undefined" if not np.isfinite(wn) else f"{wn:.3f} rad/s")
        )
        if f["t_via"] is not None:
            now += f"; the via point is passed at t = {f['t_via']:.2f} s"
        table = "".join(f"<tr><td>{a}</td><td>{b}</td><td>{c}</td></tr>" for a, b, c in rows)
        return f"{msg}<table class='tg-readout'>{table}</table><p>{verdict}</p><p>{now}</p>"

    # -- layout -----------------------------------------------------------------------------
    @property
    def widget(self) -> W.Widget:
        c = self.controls
        wrap = W.Layout(flex_flow="row wrap")
        rows = [
            W.HBox([c[k] for k in ("start_x", "start_y", "start_theta", "start_V")], layout=wrap),
            W.HBox([c[k] for k in ("goal_x", "goal_y", "goal_theta", "goal_V")], layout=wrap),
            W.HBox([c[k] for k in ("T", "v_max", "omega_max")], layout=wrap),
            W.HBox([c[k] for k in ("via", "via_x", "via_y")], layout=wrap),
            W.HBox([W.Label("Drive"), c["drive"]]),
        ]
        return W.VBox(rows + self.view_widgets())


def interactive_planner(**params) -> InteractivePlanner:
    """The chapter-8 figure; keyword arguments set initial control values.

    ``draggable=False`` keeps the slider form even where the figure could take the mouse.
    """
    return InteractivePlanner(**params)
