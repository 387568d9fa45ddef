"""What the chapters say about their figures, checked on the figures' models.

The chapters compute their claims with the lesson's own tools (the reference implementation, a few
lines of numpy); these tests tie those numbers to what the figures actually draw, so that a chapter
and its figure cannot drift apart.
"""

import numpy as np
import pytest

import trajgen
from trajgen.widgets.models import interactive_planner as planner
from trajgen.widgets.models import nonholonomic as bezier_model
from trajgen.widgets.models import why_trajectories as drive

HOMEWORK_START, HOMEWORK_GOAL = (0, 0, -np.pi / 2, 0.5), (5, 5, -np.pi / 2, 0.5)


# -- chapter 0: the polyline stops at every corner, the smooth drive keeps rolling
def _chapter0_trajectory():
    waypoints = np.array(drive.WAYPOINTS)
    lengths = np.hypot(*np.diff(waypoints, axis=0).T)
    durations = drive.T_TOTAL * lengths / lengths.sum()
    return trajgen.min_derivative_trajectory(waypoints, durations, order=3), lengths


def test_chapter0_smooth_trajectory_is_the_one_the_figure_drives():
    pp, _ = _chapter0_trajectory()
    t = np.linspace(0, drive.T_TOTAL, 601)
    s = drive.smooth_state(t)
    np.testing.assert_allclose(np.column_stack([s["x"], s["y"]]), pp(t), atol=1e-9)
    np.testing.assert_allclose(s["V"], np.hypot(*pp(t, 1).T), atol=1e-9)


def test_chapter0_polyline_stands_still_mid_turn_and_needs_a_higher_top_speed():
    pp, lengths = _chapter0_trajectory()
    mid_turn = drive.polyline_schedule()["corner_times"].mean(axis=1)
    np.testing.assert_allclose(drive.polyline_state(mid_turn)["V"], 0.0, atol=1e-12)
    t = np.linspace(0, drive.T_TOTAL, 4801)
    smooth_V = np.hypot(*pp(t, 1).T)
    inside = (t >= pp.breaks[1]) & (t <= pp.breaks[-2])
    assert smooth_V[inside].min() > 0.9 * lengths.sum() / drive.T_TOTAL
    assert smooth_V.max() < drive.polyline_state(t)["V"].max()


# -- chapter 3: the Bezier curve's turn rate
def _chapter3_turn_rate(P, T, t):
    """The chapter's own computation: velocity from (eq-bezier-vel), heading differenced."""
    P0, P1, P2, P3 = np.asarray(P, dtype=float)
    u = (t / T)[:, None]
    v = 3 * ((1 - u) ** 2 * (P1 - P0) + 2 * (1 - u) * u * (P2 - P1) + u**2 * (P3 - P2)) / T
    return np.gradient(np.unwrap(np.arctan2(v[:, 1], v[:, 0])), t)


@pytest.mark.parametrize("T", [10.0, 20.0])
def test_chapter3_opening_curve_needs_what_the_figure_reads_out(T):
    t = np.linspace(0, T, 20001)
    P = [bezier_model.P0, (2, 3), (4, -3), bezier_model.P3]
    chapter = np.abs(_chapter3_turn_rate(P, T, t)).max()
    frame = bezier_model.nonholonomic_frame(T=T)  # the figure's defaults: P1 (2, 3), P2 (4, -3)
    assert frame["peak_omega"] == pytest.approx(chapter, rel=1e-4)
    assert round(frame["peak_omega"] * T / 10, 3) == 0.565
    share = frame["share_too_fast"]  # the part of the curve drawn red
    assert 0 < share < 1 if T == 10 else share == 0  # over 20 s every bend is gentle enough


@pytest.mark.parametrize("delta", [1.0, 0.1, 0.02])
def test_chapter3_hairpin_turn_rate_is_the_figure_model_s(delta):
    T, t = 10.0, np.linspace(0, 10.0, 20001)
    P = [(0, 0), (6, 3), (delta, 3), (6, 0)]
    model = bezier_model.unicycle_along(P, T, t)["omega"]
    np.testing.assert_allclose(
        np.abs(_chapter3_turn_rate(P, T, t)).max(), np.abs(model).max(), rtol=1e-2
    )


# -- chapter 8: the planner's model is the reference pipeline
def test_chapter8_planner_model_is_the_reference_pipeline():
    frame = planner.interactive_planner_frame()  # the figure's default controls
    same = trajgen.plan_unicycle(HOMEWORK_START, HOMEWORK_GOAL, 15)
    zero = 1e-12 * np.abs(same.coeffs).max()  # a zero coefficient is a residue of the solve
    np.testing.assert_allclose(frame["traj"].coeffs, same.coeffs, atol=zero)
    report = trajgen.check_limits(same, v_max=0.5, omega_max=1.0)
    assert frame["report"].peak_V == pytest.approx(report.peak_V, rel=1e-12)
    assert frame["report"].peak_omega == pytest.approx(report.peak_omega, rel=1e-12)
    assert not frame["report"].feasible
    k = trajgen.required_stretch(same, v_max=0.5, omega_max=1.0)
    assert frame["stretch"] == pytest.approx(k, rel=1e-12)
    ends = frame["traj"].evaluate([0.0, 15.0])
    np.testing.assert_allclose(ends.omega, [4 / 15, -4 / 15], atol=1e-12)


def test_chapter8_figure_messages_for_what_cannot_be_planned():
    stopped = planner.interactive_planner_frame(start_V=0.0)
    assert stopped["singular"] == "start" and np.isnan(stopped["omega"][0])
    assert "undefined" in stopped["message"]
    nothing = planner.interactive_planner_frame(goal_x=0.0, goal_y=0.0, start_V=0.0, goal_V=0.0)
    assert nothing["traj"] is None and nothing["message"]
