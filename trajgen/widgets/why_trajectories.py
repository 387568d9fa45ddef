"""Chapter 0's figure: the same waypoints driven as a polyline and as a smooth trajectory.

A mode toggle picks the drive, the Drive control (an ``ipywidgets.Play``) moves the robot, and
a speed dial shows the speed at that instant: the polyline robot brakes to zero at every corner,
the smooth one keeps rolling.
"""

from __future__ import annotations

import html

import ipywidgets as W
import numpy as np
from matplotlib.patches import Wedge

from .artists import place_robot, robot_patch
from .base import COLORS, InteractiveFigure, add_message, show_message
from .models.why_trajectories import MODES, N_FRAMES, frame_time, why_trajectories_frame
from .static import static_figure_html

_COLOUR = {"polyline": COLORS["orange"], "smooth": COLORS["blue"]}
_LABEL = {"polyline": "polyline: stop at every corner", "smooth": "smooth trajectory"}
_R_IN, _R_OUT = 0.72, 1.0  # dial ring radii (dial axes units)


def _dial_angle(V: float, V_max: float) -> float:
    """Needle angle [deg]: 180 at 0 m/s, 0 at the top of the scale."""
    return 180.0 * (1.0 - min(max(V / V_max, 0.0), 1.0))


class WhyTrajectories(InteractiveFigure):
    """Left: the floor with waypoints, both paths and the robot. Right: speed dial and V(t)."""

    main_control = "drive"
    alt = (
        "Left: four waypoints joined by a jagged orange polyline and by a smooth blue curve, with "
        "a robot driving along the selected one; top right: a speed dial with a needle; bottom "
        "right: speed against time for both drives, the polyline's falling to zero at each corner "
        "while the smooth trajectory's stays well above zero between the ends"
    )
    size = (10.0, 4.4)
    static_frames = N_FRAMES // 2 + 1

    def make_controls(self):
        return {
            "mode": W.ToggleButtons(
                options=[(_LABEL[m], m) for m in MODES],
                value="polyline",
                description="drive",
                style={"description_width": "initial"},
            ),
            "drive": W.Play(
                value=0, min=0, max=N_FRAMES - 1, step=1, interval=100, description="Drive"
            ),
        }

    def static_values(self):
        # Every other frame of the Drive (and the last): the static page carries two animations.
        return list(range(0, N_FRAMES - 1, 2)) + [N_FRAMES - 1]

    def static_label(self, value, frame):
        return f"t = {frame['t']:.1f} s"

    def model(self, **p):
        return why_trajectories_frame(**p)

    # -- view -------------------------------------------------------------------------------
    def build(self, frame):
        grid = self.fig.add_gridspec(2, 2, width_ratios=[1.55, 1], height_ratios=[1.1, 1])
        self.ax_map = self.fig.add_subplot(grid[:, 0])
        self.ax_dial = self.fig.add_subplot(grid[0, 1])
        self.ax_v = self.fig.add_subplot(grid[1, 1])

        ax = self.ax_map
        self.path_lines = {}
        for m in MODES:
            x, y = frame["paths"][m]
            (self.path_lines[m],) = ax.plot(x, y, color=_COLOUR[m], lw=2.5, label=_LABEL[m])
        w = frame["waypoints"]
        ax.scatter(w[:, 0], w[:, 1], marker="s", s=45, color=COLORS["black"], zorder=4)
        for i, (x, y) in enumerate(w):
            ax.annotate(f"w{i}", (x, y), xytext=(6, -12), textcoords="offset points", fontsize=9)
        self.robot = robot_patch(ax, COLORS["sky"], scale=1.3)
        self.robot.set_zorder(6)
        self.status = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=10)
        pts = np.vstack([w] + [np.column_stack(frame["paths"][m]) for m in MODES])
        lo, hi = pts.min(axis=0) - 0.7, pts.max(axis=0) + 0.7
        hi[1] += 0.8  # room for the status line
        ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), xlabel="x [m]", ylabel="y [m]")
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.legend(loc="lower right", fontsize=8)

        self._build_dial(frame["dial_max"])

        v = self.ax_v
        self.profile_lines = {}
        for m in MODES:
            t, V = frame["profiles"][m]
            (self.profile_lines[m],) = v.plot(t, V, color=_COLOUR[m], lw=2)
        self.now_line = v.axvline(0, color=COLORS["grey"], lw=1)
        (self.now_dot,) = v.plot([], [], "o", color=COLORS["sky"], mec="black", zorder=5)
        v.set(xlim=(0, frame["T"]), ylim=(0, 1.08 * frame["dial_max"]), xlabel="t [s]")
        v.set_ylabel("V [m/s]")
        v.grid(alpha=0.3)
        self.message = add_message(self.fig)

    def _build_dial(self, V_max: float) -> None:
        d = self.ax_dial
        self.dial_max = V_max
        d.set(xlim=(-1.25, 1.25), ylim=(-0.42, 1.2), aspect="equal")
        d.axis("off")
        d.add_patch(Wedge((0, 0), _R_OUT, 0, 180, width=_R_OUT - _R_IN, color="#e8e8e8"))
        # A red sliver at the bottom of the scale: "stopped".
        d.add_patch(
            Wedge((0, 0), _R_OUT, 174, 180, width=_R_OUT - _R_IN, color=COLORS["vermillion"])
        )
        self.dial_fill = Wedge((0, 0), _R_OUT, 180, 180, width=_R_OUT - _R_IN, alpha=0.85)
        d.add_patch(self.dial_fill)
        for V in np.linspace(0, V_max, 7):
            a = np.radians(_dial_angle(V, V_max))
            c, s = np.cos(a), np.sin(a)
            d.plot([_R_OUT * c, 1.06 * c], [_R_OUT * s, 1.06 * s], color=COLORS["black"], lw=1)
            d.text(1.17 * c, 1.17 * s, f"{V:g}", ha="center", va="center", fontsize=8)
        (self.needle,) = d.plot([0, -0.9], [0, 0], color=COLORS["black"], lw=3, zorder=5)
        d.add_patch(Wedge((0, 0), 0.07, 0, 360, color=COLORS["black"], zorder=6))
        self.dial_text = d.text(0, -0.25, "", ha="center", va="center", fontsize=13)
        d.set_title("speed dial [m/s]", fontsize=10)

    def update(self, frame):
        show_message(self.message, frame["message"])
        mode, r = frame["mode"], frame["robot"]
        for m in MODES:
            active = m == mode
            self.path_lines[m].set(lw=3.2 if active else 1.5, alpha=1.0 if active else 0.35)
            self.profile_lines[m].set(lw=2.6 if active else 1.2, alpha=1.0 if active else 0.35)
        place_robot(self.robot, r["x"], r["y"], r["theta"])
        self.status.set_text(f"t = {frame['t']:4.1f} s   {frame['status']}")
        angle = _dial_angle(r["V"], self.dial_max)
        a = np.radians(angle)
        self.needle.set_data([0, 0.9 * np.cos(a)], [0, 0.9 * np.sin(a)])
        self.dial_fill.set_theta1(angle)
        stopped = r["V"] < 1e-3
        self.dial_fill.set_color(COLORS["vermillion"] if stopped else _COLOUR[mode])
        self.dial_text.set_text(f"V = {r['V']:.2f} m/s")
        self.dial_text.set_color(COLORS["vermillion"] if stopped else COLORS["black"])
        self.now_line.set_xdata([frame["t"]] * 2)
        self.now_dot.set_data([frame["t"]], [r["V"]])
        self.now_dot.set_color(_COLOUR[mode])

    def readout_html(self, frame):
        r = frame["robot"]
        cv = {m: ", ".join(f"{v:.2f}" for v in frame["corner_V"][m]) for m in MODES}
        omega = "undefined (at rest)" if np.isnan(r["omega"]) else f"{r['omega']:+.2f} rad/s"
        return (
            f"<b>{html.escape(_LABEL[frame['mode']])}</b>, t = {frame['t']:.2f} s of "
            f"{frame['T']:g} s: V = <b>{r['V']:.2f} m/s</b>, ω = {omega} "
            f"({html.escape(frame['status'])}).<br>"
            f"Speed at the interior waypoints: polyline {cv['polyline']} m/s, smooth "
            f"{cv['smooth']} m/s. Lowest speed between them: polyline "
            f"{frame['min_V_inner']['polyline']:.2f} m/s, smooth "
            f"{frame['min_V_inner']['smooth']:.2f} m/s."
        )

    # -- controls ---------------------------------------------------------------------------
    @property
    def widget(self) -> W.Widget:
        """Mode toggle, Drive (play/pause) with a slider to scrub it, the image, the readout.

        The slider reads the drive's time in seconds, not its frame number.
        """
        if not hasattr(self, "_widget"):
            play = self.controls["drive"]
            scrub = W.IntSlider(
                value=play.value, min=play.min, max=play.max, description="t", readout=False
            )
            W.jslink((play, "value"), (scrub, "value"))
            clock = W.Label(f"{frame_time(play.value):.1f} s")
            play.observe(lambda c: setattr(clock, "value", f"{frame_time(c.new):.1f} s"), "value")
            row = W.HBox([play, scrub, clock])
            self._widget = W.VBox([self.controls["mode"], row, self.image, self.readout])
        return self._widget

    def static_html(self) -> str:
        """Both drives as precomputed animations, polyline first (there is no kernel to toggle)."""
        mode = self.controls["mode"]
        chosen, parts = mode.value, []
        for m in MODES:
            mode.value = m
            part = static_figure_html(self)
            parts.append(f"<p><strong>{html.escape(_LABEL[m].capitalize())}</strong></p>{part}")
        mode.value = chosen
        return "".join(parts)


def why_trajectories(**params) -> WhyTrajectories:
    """The chapter-0 figure; keyword arguments set initial control values."""
    return WhyTrajectories(**params)
