"""Static figures of chapters 7 and 10: they draw the numbers they are given."""

import numpy as np
import pytest
from matplotlib.colors import to_hex
from matplotlib.patches import FancyBboxPatch

from trajgen import plan_unicycle, pointwise_clock, required_stretch
from trajgen.optimization import direct_min_effort, min_derivative_trajectory
from trajgen.widgets.base import COLORS
from trajgen.widgets.diagrams import (
    plot_direct_solution,
    plot_min_snap,
    plot_two_clocks,
    stack_diagram,
)


@pytest.fixture(scope="module")
def solution():
    return direct_min_effort((0, 0, 0), (2, 1, 0), 5.0, N=8, v_max=0.8, omega_max=0.6)


def test_direct_solution_plot_draws_states_inputs_and_bounds(solution):
    ref = plan_unicycle((0, 0, 0, 0.4), (2, 1, 0, 0.4), 5.0)
    p = plot_direct_solution(solution, 0.8, 0.6, reference=ref)
    np.testing.assert_array_equal(p.lines["path"].get_xydata(), solution.states[:, :2])
    V = p.lines["V"].get_ydata()
    np.testing.assert_array_equal(V[:-1], solution.inputs[:, 0])  # held over each step
    assert p.lines["V"].get_drawstyle() == "steps-post"
    np.testing.assert_array_equal(p.lines["omega"].get_ydata()[:-1], solution.inputs[:, 1])
    for name, lim in (("V", 0.8), ("omega", 0.6)):
        dashed = {round(ln.get_ydata()[0], 9) for ln in p.axes[name].lines if ln.get_ls() == "--"}
        assert dashed == {lim, -lim}
    np.testing.assert_allclose(p.lines["reference"].get_xydata()[-1], [2, 1], atol=1e-12)
    assert p._repr_png_()[:8] == b"\x89PNG\r\n\x1a\n"


def test_direct_solution_plot_rejects_other_objects():
    with pytest.raises(TypeError, match="`sol` must be a DirectSolution; got dict"):
        plot_direct_solution({}, 1.0, 1.0)


def test_min_snap_plot_passes_through_the_waypoints():
    w = np.array([(0, 0), (3, 0), (4, 2.8), (7, 3.2)], float)
    pp = min_derivative_trajectory(w, [3, 3, 3], order=4)
    p = plot_min_snap(pp, w, n=601)
    # The solve's rounding, which its conditioning amplifies and which differs from one run or
    # machine to the next: tolerances scaled to the problem, as in test_optimization.py.
    scale = 1 + np.abs(w).max()
    xy = p.lines["path"].get_xydata()
    np.testing.assert_allclose(xy[[0, 200, 400, 600]], w, atol=1e-9 * scale)  # t = 0, 3, 6, 9
    speed = p.lines["speed"].get_ydata()
    np.testing.assert_allclose(speed[[0, -1]], 0, atol=1e-9 * scale / 3)  # at rest at both ends
    t = np.linspace(0, 9, 601)
    np.testing.assert_allclose(p.lines["accel"].get_ydata(), np.hypot(*pp(t, 2).T), atol=1e-12)


def test_min_snap_plot_wants_two_coordinates():
    pp = min_derivative_trajectory([0.0, 1.0, 3.0], [1, 1], order=3)
    with pytest.raises(ValueError, match="must be 2-D"):
        plot_min_snap(pp, [0.0, 1.0, 3.0])


def test_stack_diagram_puts_trajectory_generation_between_planner_and_controller():
    p = stack_diagram()
    boxes = p.boxes
    planner = next(i for i, b in enumerate(boxes) if "planner" in b)
    ours = next(i for i, b in enumerate(boxes) if "Trajectory generation" in b)
    tracker = next(i for i, b in enumerate(boxes) if "Controller" in b)
    assert planner + 1 == ours == tracker - 1
    ax = p.axes["stack"]
    texts = {t.get_text(): t for t in ax.texts}
    # Block titles are drawn top to bottom in the order of the stack.
    heights = [texts[b].get_position()[1] for b in boxes]
    assert heights == sorted(heights, reverse=True)
    filled = [pt for pt in ax.patches if isinstance(pt, FancyBboxPatch)]
    yellow = [pt for pt in filled if to_hex(pt.get_facecolor()) == COLORS["yellow"].lower()]
    assert len(yellow) == 1  # only this lesson's block is highlighted
    y_ours = texts[boxes[ours]].get_position()[1]
    box = yellow[0]
    assert box.get_y() < y_ours < box.get_y() + box.get_height()
    assert p._repr_png_()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_two_clocks_plot_draws_both_speeds_and_both_clocks_along_the_path():
    traj = plan_unicycle((0, 0, -np.pi / 2, 0.5), (5, 5, -np.pi / 2, 0.5), 15)
    clock = pointwise_clock(traj, 0.5, 1.0, n=2001)
    k = required_stretch(traj, 0.5, 1.0)
    p = plot_two_clocks(clock, k, 0.5)
    np.testing.assert_array_equal(p.lines["V_pointwise"].get_xdata(), clock.s)
    np.testing.assert_array_equal(p.lines["V_pointwise"].get_ydata(), clock.V_tilde)
    np.testing.assert_allclose(p.lines["V_uniform"].get_ydata(), clock.V / k)
    np.testing.assert_array_equal(p.lines["tau"].get_ydata(), clock.tau)
    np.testing.assert_allclose(p.lines["t_uniform"].get_ydata()[-1], k * 15)
    labels = [t.get_text() for t in p.axes["clock"].get_legend().get_texts()]
    assert labels == [
        "original: 15.00 s",
        "uniform stretch: 27.04 s",
        "slowed down only where needed: 20.11 s",
    ]
    limit = [ln for ln in p.axes["speed"].lines if ln.get_ls() == "--" and ln.get_ydata()[0] == 0.5]
    assert limit  # V_max drawn
    assert p._repr_png_()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(TypeError, match="`clock` must be a PointwiseClock; got UnicycleTrajectory"):
        plot_two_clocks(traj, k, 0.5)
