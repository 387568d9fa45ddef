"""Static figures of chapters 6, 7 and 10: two clocks, optimization results, the autonomy stack.

* :func:`plot_two_clocks`: a trajectory slowed down only where a limit needs it against the
  uniform stretch, along the path;
* :func:`plot_direct_solution`: the path, speed and turn rate found by the direct method,
  against their bounds;
* :func:`plot_min_snap`: a minimum-snap trajectory through waypoints and its derivatives;
* :func:`stack_diagram`: where trajectory generation sits between planner and controller.

Each returns a :class:`~trajgen.widgets.plots.StaticPlot` (a figure that displays as a PNG).
"""

from __future__ import annotations

import numpy as np
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

from ..optimization import DirectSolution, PiecewisePolynomial
from ..timescaling import PointwiseClock
from .base import COLORS, new_figure
from .plots import StaticPlot


def plot_two_clocks(clock: PointwiseClock, k: float, v_max: float) -> StaticPlot:
    """Two panels along the path: the speed, and the time at which each point is reached.

    Left, the speed against the arc length: the original, the uniform stretch by ``k`` (the
    original divided by ``k`` everywhere) and the pointwise one, slowed down only where a limit
    needs it, with ``v_max`` dashed. Right, the clocks: the original ``t(s)``, the uniform
    stretch ``k t(s)`` and the pointwise ``tau(s)``, each labelled with its duration.

    Parameters
    ----------
    clock : PointwiseClock
        From :func:`trajgen.timescaling.pointwise_clock`.
    k : float
        The uniform stretch that meets the same limits (:func:`trajgen.required_stretch`).
    v_max : float
        The speed limit [m/s].

    Returns
    -------
    StaticPlot
        Panels ``"speed", "clock"``; lines ``"V", "V_uniform", "V_pointwise", "t",
        "t_uniform", "tau"``.
    """
    if not isinstance(clock, PointwiseClock):
        raise TypeError(f"`clock` must be a PointwiseClock; got {type(clock).__name__}")
    fig = new_figure(10.0, 3.6)
    ax_v, ax_t = fig.subplots(1, 2)
    s, lines = clock.s, {}
    styles = {
        "original": dict(color=COLORS["grey"], lw=1.4, ls=":"),
        "uniform": dict(color=COLORS["orange"], lw=2.0, ls="--"),
        "pointwise": dict(color=COLORS["blue"], lw=2.2),
    }
    for key, y, label, style in (
        ("V", clock.V, "original", "original"),
        ("V_uniform", clock.V / k, f"uniform stretch, k = {k:.3f}", "uniform"),
        ("V_pointwise", clock.V_tilde, "slowed down only where needed", "pointwise"),
    ):
        (lines[key],) = ax_v.plot(s, y, label=label, **styles[style])
    ax_v.axhline(v_max, color=COLORS["black"], ls="--", lw=1.0, label=f"V_max = {v_max:g} m/s")
    ax_v.set(xlabel="arc length s [m]", ylabel="V [m/s]", title="speed along the path")
    ax_v.legend(fontsize=8, loc="upper right")
    for key, y, name, style in (
        ("t", clock.t, "original", "original"),
        ("t_uniform", k * clock.t, "uniform stretch", "uniform"),
        ("tau", clock.tau, "slowed down only where needed", "pointwise"),
    ):
        (lines[key],) = ax_t.plot(s, y, label=f"{name}: {y[-1]:.2f} s", **styles[style])
    ax_t.set(xlabel="arc length s [m]", ylabel="time [s]", title="when each point is reached")
    ax_t.legend(fontsize=8, loc="upper left")
    axes = {"speed": ax_v, "clock": ax_t}
    for ax in axes.values():
        ax.grid(alpha=0.3)
    return StaticPlot(fig, axes, lines)


def plot_direct_solution(
    sol: DirectSolution, v_max: float, omega_max: float, reference=None
) -> StaticPlot:
    """Three panels: the path with headings, V_i and omega_i held over each step, with bounds.

    Parameters
    ----------
    sol : DirectSolution
        From :func:`trajgen.optimization.direct_min_effort`.
    v_max, omega_max : float
        Bounds [m/s], [rad/s], drawn dashed.
    reference : UnicycleTrajectory, optional
        A trajectory to draw for comparison (e.g. the flat cubic between the same poses).

    Returns
    -------
    StaticPlot
        Panels ``"path", "V", "omega"``; lines ``"path", "V", "omega"`` (and ``"reference"``).
    """
    if not isinstance(sol, DirectSolution):
        raise TypeError(f"`sol` must be a DirectSolution; got {type(sol).__name__}")
    fig = new_figure(10.0, 3.6)
    ax_p, ax_v, ax_w = fig.subplots(1, 3, width_ratios=[1.2, 1, 1])
    X, U, t = sol.states, sol.inputs, sol.t
    lines = {}
    if reference is not None:
        ref = reference.flat(np.linspace(0.0, reference.T, 301))
        (lines["reference"],) = ax_p.plot(
            ref[:, 0], ref[:, 1], "--", color=COLORS["grey"], lw=1.5, label="flat cubic"
        )
    (lines["path"],) = ax_p.plot(
        X[:, 0], X[:, 1], "o-", color=COLORS["blue"], ms=3, lw=1.8, label="direct method"
    )
    every = max(1, len(X) // 15)  # about 15 heading arrows
    arrow = 0.08 * (float(np.ptp(X[:, :2], axis=0).max()) or 1.0)  # [m]
    ax_p.quiver(
        X[::every, 0],
        X[::every, 1],
        arrow * np.cos(X[::every, 2]),
        arrow * np.sin(X[::every, 2]),
        angles="xy",
        scale_units="xy",
        scale=1.0,
        color=COLORS["orange"],
        width=0.006,
        zorder=4,
        label="heading θ_i",
    )
    ax_p.set(xlabel="x [m]", ylabel="y [m]", title="path and headings")
    ax_p.set_aspect("equal", adjustable="datalim")
    ax_p.legend(fontsize=8, loc="best")
    # Inputs are held over [t_i, t_i+1): draw them as steps.
    tt = np.append(t[:-1], t[-1])
    for ax, k, lim, name, unit in (
        (ax_v, 0, v_max, "V", "m/s"),
        (ax_w, 1, omega_max, "ω", "rad/s"),
    ):
        (lines["V" if k == 0 else "omega"],) = ax.plot(
            tt, np.append(U[:, k], U[-1, k]), ds="steps-post", color=COLORS["green"], lw=2
        )
        for sign in (1, -1):
            ax.axhline(sign * lim, color=COLORS["black"], ls="--", lw=1.2)
        ax.axhline(0, color=COLORS["grey"], lw=0.8)
        ax.set(xlabel="t [s]", ylabel=f"{name} [{unit}]", title=f"{name}_i, bound ±{lim:g}")
        ax.set_ylim(-1.25 * lim, 1.25 * lim)
    axes = {"path": ax_p, "V": ax_v, "omega": ax_w}
    for ax in axes.values():
        ax.grid(alpha=0.3)
    return StaticPlot(fig, axes, lines)


def plot_min_snap(pp: PiecewisePolynomial, waypoints, n: int = 601) -> StaticPlot:
    """The path through the waypoints (left) and speed and acceleration magnitudes (right).

    Parameters
    ----------
    pp : PiecewisePolynomial
        A 2-D trajectory from :func:`trajgen.optimization.min_derivative_trajectory`.
    waypoints : array_like, shape (N + 1, 2)
        Drawn as dots [m].
    n : int
        Samples on [0, T].

    Returns
    -------
    StaticPlot
        Panels ``"path", "rates"``; lines ``"path", "speed", "accel"``.
    """
    w = np.asarray(waypoints, dtype=float)
    if w.ndim != 2 or w.shape[1] != 2 or pp.coeffs.shape[2] != 2:
        raise ValueError(
            f"`waypoints` and the trajectory must be 2-D, shape (N + 1, 2); got {w.shape} and "
            f"a trajectory of dimension {pp.coeffs.shape[2]}"
        )
    t = np.linspace(0.0, pp.T, n)
    p, v, a = pp.derivatives(t, 2)
    fig = new_figure(10.0, 3.6)
    ax_p, ax_r = fig.subplots(1, 2)
    lines = {}
    ax_p.plot(w[:, 0], w[:, 1], ":", color=COLORS["grey"], lw=1.2, label="polyline")
    (lines["path"],) = ax_p.plot(p[:, 0], p[:, 1], color=COLORS["blue"], lw=2.2, label="min snap")
    ax_p.plot(w[:, 0], w[:, 1], "o", color=COLORS["orange"], mec="black", ms=7, label="waypoints")
    ax_p.set(xlabel="x [m]", ylabel="y [m]", title="minimum snap through the waypoints")
    ax_p.set_aspect("equal", adjustable="datalim")
    ax_p.legend(fontsize=8)
    (lines["speed"],) = ax_r.plot(t, np.hypot(*v.T), color=COLORS["green"], lw=2, label="|v| [m/s]")
    (lines["accel"],) = ax_r.plot(
        t, np.hypot(*a.T), color=COLORS["vermillion"], lw=2, label="|a| [m/s²]"
    )
    for knot in pp.breaks[1:-1]:
        ax_r.axvline(knot, color=COLORS["grey"], lw=0.8, ls="--")
    ax_r.set(xlabel="t [s]", title="speed and acceleration (dashed: waypoint times)")
    ax_r.legend(fontsize=8)
    axes = {"path": ax_p, "rates": ax_r}
    for ax in axes.values():
        ax.grid(alpha=0.3)
    return StaticPlot(fig, axes, lines)


#: The stack, top to bottom: (title, what it hands down).
STACK = (
    ("Perception and localization", "map, measured pose"),
    ("Global planner (A*, RRT; Lesson 3)", "waypoints: a polyline, no clock"),
    ("Trajectory generation (this lesson)", "reference x(t), y(t), θ(t), V(t), ω(t)"),
    ("Controller / tracker (Lesson 6)", "wheel commands V, ω at every tick"),
    ("Robot (unicycle)", ""),
)


def stack_diagram() -> StaticPlot:
    """A block diagram of the Motion Planning & Control stack, this lesson's block highlighted.

    Returns
    -------
    StaticPlot
        Panel ``"stack"``; ``lines`` holds the feedback line; ``boxes`` (attribute) the block
        titles, top to bottom.
    """
    fig = new_figure(7.5, 5.4)
    ax = fig.add_subplot()
    ax.set_xlim(0, 10)
    ax.set_ylim(0, 10)
    ax.axis("off")
    n, h, left, width = len(STACK), 1.1, 0.8, 5.8
    gap = (10 - 0.4 - n * h) / (n - 1)
    ys = [10 - 0.2 - h - i * (h + gap) for i in range(n)]
    mid = left + width / 2
    ours = 2
    # The module that contains this lesson: planner, trajectory generation, controller.
    ax.add_patch(
        FancyBboxPatch(
            (0.35, ys[3] - 0.3),
            8.3,
            ys[1] + h - ys[3] + 0.5,
            boxstyle="round,pad=0.05",
            facecolor="none",
            edgecolor=COLORS["grey"],
            ls="--",
            lw=1.2,
        )
    )
    ax.text(
        8.55,
        ys[2] + h / 2,
        "Motion Planning\n& Control",
        ha="right",
        va="center",
        fontsize=9,
        color=COLORS["grey"],
        style="italic",
    )
    for i, ((title, handoff), y) in enumerate(zip(STACK, ys)):
        ax.add_patch(
            FancyBboxPatch(
                (left, y),
                width,
                h,
                boxstyle="round,pad=0.05",
                facecolor=COLORS["yellow"] if i == ours else "white",
                edgecolor=COLORS["black"],
                lw=2.0 if i == ours else 1.2,
            )
        )
        ax.text(
            mid,
            y + h / 2,
            title,
            ha="center",
            va="center",
            fontsize=10,
            weight="bold" if i == ours else "normal",
        )
        if i < n - 1:
            y_next = ys[i + 1] + h
            ax.add_patch(
                FancyArrowPatch(
                    (mid, y - 0.05),
                    (mid, y_next + 0.05),
                    arrowstyle="-|>",
                    mutation_scale=14,
                    color=COLORS["black"],
                    lw=1.4,
                )
            )
            ax.text(
                mid + 0.25,
                (y + y_next) / 2,
                handoff,
                ha="left",
                va="center",
                fontsize=8.5,
                color=COLORS["blue"],
            )
    # Sensor data flows back up from the robot to perception: the loop is closed there.
    x_fb = 9.3
    y_lo, y_hi = ys[-1] + h / 2, ys[0] + h / 2
    (fb,) = ax.plot(
        [left + width + 0.05, x_fb, x_fb],
        [y_lo, y_lo, y_hi],
        color=COLORS["grey"],
        ls="--",
        lw=1.2,
    )
    ax.add_patch(
        FancyArrowPatch(
            (x_fb, y_hi),
            (left + width + 0.1, y_hi),
            arrowstyle="-|>",
            mutation_scale=14,
            color=COLORS["grey"],
            lw=1.2,
        )
    )
    ax.text(
        x_fb + 0.15,
        (y_lo + y_hi) / 2,
        "sensor data (feedback)",
        rotation=90,
        ha="left",
        va="center",
        fontsize=8.5,
        color=COLORS["grey"],
    )
    plot = StaticPlot(fig, {"stack": ax}, {"feedback": fb})
    plot.boxes = [title for title, _ in STACK]
    return plot
