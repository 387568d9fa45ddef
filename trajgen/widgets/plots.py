"""Static plots for the chapters (no controls): a trajectory's flat outputs and recovered inputs."""

from __future__ import annotations

import numpy as np

from ..flatness import UnicycleTrajectory
from .base import COLORS, new_figure, render_png
from .models.plots import break_wraps, trajectory_series


class StaticPlot:
    """A matplotlib figure that a notebook displays as a PNG.

    The figures here live outside pyplot (see :func:`~trajgen.widgets.base.new_figure`), so
    Jupyter would only print their repr; this wrapper supplies the image.

    Attributes
    ----------
    fig : matplotlib.figure.Figure
    axes : dict of str to Axes
    lines : dict of str to Line2D
    """

    def __init__(self, fig, axes: dict, lines: dict):
        self.fig, self.axes, self.lines = fig, axes, lines

    def _repr_png_(self) -> bytes:
        return render_png(self.fig, dpi=100)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(panels={list(self.axes)})"


def plot_trajectory(
    traj: UnicycleTrajectory, v_max: float | None = None, omega_max: float | None = None, n=401
) -> StaticPlot:
    """Six panels: the path, x(t), y(t), V(t), theta(t) and omega(t) of a unicycle trajectory.

    Parameters
    ----------
    traj : UnicycleTrajectory
    v_max : float, optional
        Speed limit [m/s], drawn dashed on the V(t) panel.
    omega_max : float, optional
        Turn-rate limit [rad/s], drawn dashed at +-omega_max on the omega(t) panel.
    n : int
        Number of samples on [0, T].

    Returns
    -------
    StaticPlot
        Panels ``"path", "x", "y", "V", "theta", "omega"`` and their lines under the same keys.
        Heading and turn rate are left blank where the robot stands still (V = 0).
    """
    if not isinstance(traj, UnicycleTrajectory):
        raise TypeError(f"`traj` must be a UnicycleTrajectory; got {type(traj).__name__}")
    s = trajectory_series(traj, n)
    fig = new_figure(10.0, 5.6)
    grid = fig.subplots(2, 3)
    names = ("path", "x", "y", "V", "theta", "omega")
    axes = dict(zip(names, grid.ravel()))
    t = s["t"]
    th_t, th = break_wraps(t, s["theta"])
    data = {
        "path": (s["x"], s["y"], COLORS["blue"], "x [m]", "y [m]", "path"),
        "x": (t, s["x"], COLORS["orange"], "t [s]", "x [m]", "x(t)"),
        "y": (t, s["y"], COLORS["orange"], "t [s]", "y [m]", "y(t)"),
        "V": (t, s["V"], COLORS["green"], "t [s]", "V [m/s]", "speed V(t)"),
        "theta": (th_t, th, COLORS["purple"], "t [s]", "θ [rad]", "heading θ(t)"),
        "omega": (t, s["omega"], COLORS["vermillion"], "t [s]", "ω [rad/s]", "turn rate ω(t)"),
    }
    lines = {}
    for name, (u, w, color, xlabel, ylabel, title) in data.items():
        ax = axes[name]
        (lines[name],) = ax.plot(u, w, color=color, lw=2)
        ax.set(xlabel=xlabel, ylabel=ylabel, title=title)
        ax.grid(alpha=0.3)
    axes["path"].plot(s["x"][[0, -1]], s["y"][[0, -1]], "o", color=COLORS["black"])
    axes["path"].set_aspect("equal", adjustable="datalim")
    axes["omega"].axhline(0, color=COLORS["grey"], lw=0.8)
    if v_max is not None:
        axes["V"].axhline(v_max, color=COLORS["black"], ls="--", lw=1.2, label="V_max")
        axes["V"].legend(loc="lower center", fontsize=8)
    if omega_max is not None:
        for sign in (1, -1):
            axes["omega"].axhline(sign * omega_max, color=COLORS["black"], ls="--", lw=1.2)
    if np.any(s["stopped"]):
        axes["theta"].set_title("heading θ(t) (undefined where V = 0)")
    return StaticPlot(fig, axes, lines)
