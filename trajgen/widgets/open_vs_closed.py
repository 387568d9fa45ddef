"""Chapter 9's open loop against closed loop: the same pushes, three ways of driving."""

from __future__ import annotations

import html

import ipywidgets as W
import numpy as np

from .artists import place_robot, robot_patch
from .base import COLORS, InteractiveFigure, add_message, show_message, slider
from .models.open_vs_closed import GOAL, MODES, N_FRAMES, RUNS, START, open_vs_closed_frame

#: One colour per run, the same in both panels.
RUN_COLORS = {
    "open loop": COLORS["vermillion"],
    "tracker": COLORS["purple"],
    "receding horizon": COLORS["blue"],
}


class OpenVsClosed(InteractiveFigure):
    """Floor view of the runs against the plan (left), distance from the plan over time (right)."""

    main_control = "run"
    alt = (
        "Left: the floor, with the planned path from the orange start to the green goal dashed "
        "in grey, and the paths actually driven under the same random pushes: open loop in red "
        "drifts away from the plan, the tracker in pink and receding horizon in blue stay near "
        "it and end at the goal. Right: each run's distance from the planned position over time"
    )
    size = (10.0, 4.4)
    static_frames = N_FRAMES

    def make_controls(self):
        return {
            "mode": W.ToggleButtons(options=list(MODES), value="all three", description="run"),
            "seed": W.IntSlider(value=0, min=0, max=50, description="seed", continuous_update=True),
            "strength": slider("push strength", 1.0, 0.0, 3.0, 0.1, ".1f"),
            "run": W.Play(value=0, min=0, max=N_FRAMES - 1, step=1, interval=120),
        }

    def static_values(self):
        return list(range(N_FRAMES))

    def static_label(self, value, frame):
        return f"t = {frame['t'][frame['k']]:.1f} s" if len(frame["t"]) else f"frame {value}"

    def model(self, **p):
        return open_vs_closed_frame(**p)

    def build(self, frame):
        self.ax_xy, self.ax_e = self.fig.subplots(1, 2, width_ratios=[1.0, 1.1])
        ax = self.ax_xy
        ax.set(xlabel="x [m]", ylabel="y [m]", title="the floor", aspect="equal")
        ax.grid(alpha=0.3)
        (self.plan_line,) = ax.plot([], [], "--", color=COLORS["grey"], lw=2, label="the plan")
        ghost = dict(scale=1.2)
        self.start_robot = robot_patch(ax, COLORS["orange"], **ghost)
        self.goal_robot = robot_patch(ax, COLORS["green"], **ghost)
        for g in (self.start_robot, self.goal_robot):
            g.set_alpha(0.7)
        place_robot(self.start_robot, *START[:3])
        place_robot(self.goal_robot, *GOAL[:3])
        self.ref_robot = robot_patch(ax, COLORS["grey"], scale=1.0)
        self.ref_robot.set_alpha(0.6)
        self.traces, self.robots, self.err_lines, self.err_dots = {}, {}, {}, {}
        self.whole = {}  # the whole run, faint, so that the first frame already tells the story
        for name, color in RUN_COLORS.items():
            (self.whole[name],) = ax.plot([], [], color=color, lw=1.2, alpha=0.35)
            (self.traces[name],) = ax.plot([], [], color=color, lw=2.4, label=name)
            self.robots[name] = robot_patch(ax, color, scale=1.0)
            self.robots[name].set_zorder(7)
            (self.err_lines[name],) = self.ax_e.plot([], [], color=color, lw=2, label=name)
            (self.err_dots[name],) = self.ax_e.plot([], [], "o", color=color, mec="black")
        ax.legend(loc="lower right", fontsize=8, framealpha=0.85)
        self.clock = ax.text(0.02, 0.98, "", transform=ax.transAxes, va="top", fontsize=10)
        self.ax_e.set(
            xlabel="t [s]", ylabel="distance [m]", title="distance from the planned position"
        )
        self.ax_e.title.set_fontsize(10)
        self.ax_e.grid(alpha=0.3)
        self.now = self.ax_e.axvline(0, color=COLORS["grey"], lw=1)
        self.ax_e.legend(loc="upper left", fontsize=8)
        self.message = add_message(self.fig)

    def update(self, f):
        bad = show_message(self.message, f["message"])
        if bad:
            for name in RUNS:
                self.traces[name].set_data([], [])
                self.whole[name].set_data([], [])
                self.err_lines[name].set_data([], [])
                self.err_dots[name].set_data([], [])
                self.robots[name].set_visible(False)
            self.clock.set_text("")
            return
        t, k = f["t"], f["k"]
        self.plan_line.set_data(f["ref_path"][:, 0], f["ref_path"][:, 1])
        place_robot(self.ref_robot, *f["ref"][k])
        top = 0.0
        for name in RUNS:
            run = f[name]
            on = name in f["shown"]
            p = run["poses"]
            self.traces[name].set_data(p[: k + 1, 0], p[: k + 1, 1])
            self.whole[name].set_data(p[:, 0], p[:, 1])
            self.traces[name].set_visible(on)
            self.whole[name].set_visible(on)
            self.robots[name].set_visible(on)
            place_robot(self.robots[name], *p[k])
            self.err_lines[name].set_data(t, run["deviation"])
            self.err_lines[name].set_alpha(1.0 if on else 0.25)
            self.err_dots[name].set_data([t[k]], [run["deviation"][k]] if on else [np.nan])
            top = max(top, float(run["deviation"].max()))
        self.now.set_xdata([t[k], t[k]])
        self.clock.set_text(f"t = {t[k]:.1f} s of {t[-1]:g} s")
        self.ax_e.set_xlim(0, t[-1])
        self.ax_e.set_ylim(0, 1.1 * max(top, 0.1))
        pts = np.vstack([f["ref_path"]] + [f[name]["poses"][:, :2] for name in f["shown"]])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        centre, half = (lo + hi) / 2, float(np.max(hi - lo)) / 2 + 0.7
        self.ax_xy.set_xlim(centre[0] - half, centre[0] + half)
        self.ax_xy.set_ylim(centre[1] - half, centre[1] + half)

    def readout_html(self, f):
        if f["message"]:
            return f"<b>{html.escape(f['message'])}</b>"
        k = f["k"]
        rows = []
        for name in RUNS:
            run = f[name]
            cells = (
                name,
                f"{run['final_error']:.3f} m",
                f"{run['deviation'][k]:.3f} m",
                f"{run['deviation'].max():.3f} m",
            )
            row = "".join(f"<td>{c}</td>" for c in cells)
            rows.append(
                f"<tr style='font-weight:bold'>{row}</tr>"
                if name in f["shown"]
                else f"<tr>{row}</tr>"
            )
        head = (
            "<tr><th>run</th><th>final distance to the goal</th>"
            f"<th>off the plan at t = {f['t'][k]:.1f} s</th><th>largest off the plan</th></tr>"
        )
        push = (
            f"Pushes (seed {f['seed']}): noise {f['sigma_xy']:.3f} m/√s on x and y, "
            f"{f['sigma_theta']:.3f} rad/√s on θ, drift {f['bias'][0]:.3f} m/s towards +x, "
            "after every 0.1 s step; the same pushes hit all three runs."
        )
        if f["strength"] == 0:
            push += (
                " No pushes: what open loop still misses comes from holding V and ω "
                "constant over each step, a small model error of its own."
            )
        return f"<table class='tg-readout'>{head}{''.join(rows)}</table><p>{push}</p>"

    @property
    def widget(self) -> W.Widget:
        c = self.controls
        rows = [
            c["mode"],
            W.HBox([c["seed"], c["strength"]], layout=W.Layout(flex_flow="row wrap")),
            W.HBox([W.Label("Run"), c["run"]]),
        ]
        return W.VBox(rows + [self.image, self.readout])


def open_vs_closed(**params) -> OpenVsClosed:
    """The chapter-9 figure; keyword arguments set initial control values."""
    return OpenVsClosed(**params)
