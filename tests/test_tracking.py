"""Simulation, open loop, closed-loop tracking and receding horizon under seeded disturbances."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from trajgen import (
    V_SINGULAR,
    Comparison,
    Disturbance,
    Rollout,
    TrackingController,
    compare_open_closed,
    open_loop,
    plan_unicycle,
    receding_horizon,
    reference_at,
    replan,
    simulate_unicycle,
    tracking_errors,
    tracking_law,
    unicycle_step,
)

# The homework spec of the lesson: (0, 0) -> (5, 5), heading -pi/2 and V = 0.5 at both ends.
START = (0.0, 0.0, -np.pi / 2, 0.5)
GOAL = (5.0, 5.0, -np.pi / 2, 0.5)
T = 15.0
WIND = dict(sigma_xy=0.02, sigma_theta=0.02, bias=(0.0, 0.1, 0.0))  # a steady side wind


@pytest.fixture(scope="module")
def ref():
    return plan_unicycle(START, GOAL, T)


# ------------------------------------------------------------------ exact integration


@settings(max_examples=60, deadline=None)
@given(
    st.floats(-2, 2),
    st.floats(-3, 3),
    st.floats(-np.pi, np.pi),
    st.floats(0.01, 2.0),
)
def test_constant_inputs_trace_the_exact_circle(V, omega, theta0, h):
    pose0 = np.array([0.3, -0.7, theta0])
    run = simulate_unicycle(pose0, lambda t, p: (V, omega), 10 * h, h)
    t = run.t
    th = theta0 + omega * t
    if abs(omega) > 1e-6:
        x = pose0[0] + V / omega * (np.sin(th) - np.sin(theta0))
        y = pose0[1] - V / omega * (np.cos(th) - np.cos(theta0))
    else:  # the straight line (with the first-order correction in omega)
        x = pose0[0] + V * t * np.cos(theta0 + omega * t / 2)
        y = pose0[1] + V * t * np.sin(theta0 + omega * t / 2)
    np.testing.assert_allclose(run.poses[:, 0], x, atol=1e-9)
    np.testing.assert_allclose(run.poses[:, 1], y, atol=1e-9)
    np.testing.assert_allclose(run.poses[:, 2], th, atol=1e-12)
    if abs(omega) > 1e-3:  # every pose lies on the circle of radius |V / omega|
        cx = pose0[0] - V / omega * np.sin(theta0)
        cy = pose0[1] + V / omega * np.cos(theta0)
        np.testing.assert_allclose(
            np.hypot(run.poses[:, 0] - cx, run.poses[:, 1] - cy), abs(V / omega), atol=1e-9
        )


@settings(max_examples=60, deadline=None)
@given(st.floats(-2, 2), st.floats(-3, 3), st.floats(-np.pi, np.pi), st.floats(0.01, 2.0))
def test_one_step_equals_two_half_steps(V, omega, theta, h):
    pose = np.array([1.0, 2.0, theta])
    half = unicycle_step(unicycle_step(pose, V, omega, h / 2), V, omega, h / 2)
    np.testing.assert_allclose(unicycle_step(pose, V, omega, h), half, atol=1e-12)


def test_turn_rate_near_zero_is_continuous_with_the_straight_line():
    pose = np.array([0.0, 0.0, 0.4])
    straight = unicycle_step(pose, 1.0, 0.0, 0.5)
    np.testing.assert_allclose(straight, [0.5 * np.cos(0.4), 0.5 * np.sin(0.4), 0.4])
    for omega in (1e-6, 1e-10, 1e-14, -1e-10):
        np.testing.assert_allclose(unicycle_step(pose, 1.0, omega, 0.5), straight, atol=1e-6)


def test_a_quarter_circle_by_hand():
    # V = 1, omega = 1, from the origin facing +x: after pi/2 s, at (1, 1) facing +y.
    run = simulate_unicycle([0, 0, 0], lambda t, p: (1.0, 1.0), np.pi / 2, np.pi / 8)
    np.testing.assert_allclose(run.poses[-1], [1.0, 1.0, np.pi / 2], atol=1e-12)


def test_steps_end_exactly_at_T_and_never_exceed_dt():
    run = simulate_unicycle([0, 0, 0], lambda t, p: (1.0, 0.0), 1.0, 0.3)
    assert len(run.t) == 5 and run.t[-1] == pytest.approx(1.0)
    assert np.diff(run.t).max() <= 0.3
    assert run.inputs.shape == (4, 2) and run.poses.shape == (5, 3) and run.pushes.shape == (4, 3)


# ------------------------------------------------------------------ the disturbance


def test_disturbance_statistics_scale_with_the_step():
    d = Disturbance(sigma_xy=0.2, sigma_theta=0.1, seed=5, bias=(0.3, -0.1, 0.05))
    for h in (0.01, 0.25):
        p = d.pushes(40_000, h)
        np.testing.assert_allclose(
            p.mean(0), np.array([0.3, -0.1, 0.05]) * h, atol=0.03 * np.sqrt(h)
        )
        np.testing.assert_allclose(p.std(0), np.array([0.2, 0.2, 0.1]) * np.sqrt(h), rtol=0.02)


def test_same_seed_same_run_other_seed_other_run(ref):
    a = simulate_unicycle(START[:3], open_loop(ref), T, 0.1, Disturbance(seed=3, **WIND))
    b = simulate_unicycle(START[:3], open_loop(ref), T, 0.1, Disturbance(seed=3, **WIND))
    c = simulate_unicycle(START[:3], open_loop(ref), T, 0.1, Disturbance(seed=4, **WIND))
    np.testing.assert_array_equal(a.poses, b.poses)
    assert np.abs(a.poses - c.poses).max() > 1e-3
    ra = receding_horizon(START, GOAL, T, 0.1, Disturbance(seed=3, **WIND))
    rb = receding_horizon(START, GOAL, T, 0.1, Disturbance(seed=3, **WIND))
    np.testing.assert_array_equal(ra.poses, rb.poses)


def test_open_loop_carries_every_position_push_to_the_end(ref):
    # Inputs that ignore the pose cannot undo a push: with no heading kicks, the final position
    # is the undisturbed one plus the sum of all pushes.
    calm = simulate_unicycle(START[:3], open_loop(ref), T, 0.05)
    d = Disturbance(sigma_xy=0.05, sigma_theta=0.0, seed=9, bias=(0.02, 0.1, 0.0))
    windy = simulate_unicycle(START[:3], open_loop(ref), T, 0.05, d)
    np.testing.assert_allclose(
        windy.poses[-1, :2] - calm.poses[-1, :2], windy.pushes[:, :2].sum(0), atol=1e-9
    )
    np.testing.assert_array_equal(windy.inputs, calm.inputs)


# ------------------------------------------------------------------ open loop, tracking, MPC


def test_open_loop_reproduces_the_reference_and_converges_with_the_step(ref):
    errs = []
    for dt in (0.1, 0.025):
        run = simulate_unicycle(START[:3], open_loop(ref), T, dt)
        errs.append(run.deviation(ref).max())
        s = ref.evaluate(run.t[:-1])
        np.testing.assert_allclose(run.inputs[:, 0], s.V, atol=1e-12)
        np.testing.assert_allclose(run.inputs[:, 1], s.omega, atol=1e-12)
    assert errs[1] < 0.03
    assert errs[0] / errs[1] > 3  # sample and hold is first order: 4x smaller step, ~4x smaller


def test_reference_at_rest_points_along_the_acceleration():
    traj = plan_unicycle((0, 0, 0, 0), (0, 2, np.pi / 2, 0), 4.0)  # rest to rest, straight up
    x, y, theta, V, omega = reference_at(traj, 0.0)
    assert (x, y, V, omega) == (0, 0, 0, 0)
    assert theta == pytest.approx(np.pi / 2)


def test_tracker_returns_reference_inputs_on_the_reference(ref):
    ctrl = TrackingController(ref)
    for t in (0.0, 3.3, 7.5, 14.0):
        x, y, th, V, om = reference_at(ref, t)
        np.testing.assert_allclose(ctrl.errors(t, [x, y, th]), 0, atol=1e-12)
        assert ctrl(t, np.array([x, y, th])) == pytest.approx((V, om), abs=1e-12)


def test_tracker_corrections_have_the_right_signs(ref):
    ctrl = TrackingController(ref, kx=1.0, ky=2.0, ktheta=3.0)
    x, y, th, V, om = reference_at(ref, 7.5)
    c, s = np.cos(th), np.sin(th)
    behind = np.array([x - 0.1 * c, y - 0.1 * s, th])  # 0.1 m behind: speed up by kx * 0.1
    assert ctrl(7.5, behind)[0] == pytest.approx(V + 0.1)
    right = np.array([x + 0.1 * s, y - 0.1 * c, th])  # 0.1 m to its right: turn left
    assert ctrl(7.5, right)[1] == pytest.approx(om + V * 2.0 * 0.1)
    turned = np.array([x, y, th - 0.2])  # heading 0.2 rad clockwise of the reference
    assert ctrl.errors(7.5, turned)[2] == pytest.approx(0.2)
    assert ctrl(7.5, turned)[1] == pytest.approx(om + V * 3.0 * np.sin(0.2))


def test_tracker_wraps_the_heading_error(ref):
    ctrl = TrackingController(ref)
    x, y, th, _, _ = reference_at(ref, 2.0)
    np.testing.assert_allclose(ctrl.errors(2.0, [x, y, th + 2 * np.pi]), 0, atol=1e-9)


def test_tracker_removes_an_initial_offset(ref):
    offset = np.array([0.3, -0.2, 0.3])
    run = simulate_unicycle(np.array(START[:3]) + offset, TrackingController(ref), T, 0.02)
    dev = run.deviation(ref)
    assert dev[0] > 0.3
    assert dev[-1] < dev[0] / 30
    loose = simulate_unicycle(np.array(START[:3]) + offset, open_loop(ref), T, 0.02)
    assert loose.deviation(ref)[-1] > 10 * dev[-1]


def test_receding_horizon_replans_from_the_measured_pose():
    d = Disturbance(seed=1, **WIND)
    run = receding_horizon(START, GOAL, T, 0.1, d, min_horizon=1.5, v_floor=0.1)
    assert isinstance(run, Rollout) and len(run.plans) == len(run.inputs) == 150
    for k in (0, 40, 149):
        plan = run.plans[k]
        np.testing.assert_allclose(plan.flat(0.0, 0), run.poses[k, :2], atol=1e-12)
        s = plan.evaluate(0.0)
        assert np.angle(np.exp(1j * (s.theta - run.poses[k, 2]))) == pytest.approx(0, abs=1e-9)
        assert run.inputs[k, 0] == pytest.approx(s.V) and run.inputs[k, 0] >= 0.1
        assert plan.T == pytest.approx(max(T - run.t[k], 1.5))
    assert run.plans[0].T == pytest.approx(T)


def test_receding_horizon_starts_from_rest_through_the_speed_floor():
    run = receding_horizon((0, 0, 0, 0), (3, 0, 0, 0), 6.0, 0.05, v_floor=0.05)
    assert run.inputs[0, 0] == pytest.approx(0.05)
    assert run.final_error((3, 0)) < 0.01


def test_without_disturbance_all_three_reach_the_goal():
    cmp = compare_open_closed(START, GOAL, T, 0.02)
    assert isinstance(cmp, Comparison)
    assert max(cmp.final_errors.values()) < 0.03


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_under_wind_open_loop_drifts_while_closed_loops_hold_the_goal(seed):
    cmp = compare_open_closed(START, GOAL, T, 0.05, Disturbance(seed=seed, **WIND))
    e = cmp.final_errors
    drift = np.hypot(*cmp.open_loop.pushes[:, :2].sum(0))  # what the wind alone adds up to
    assert e["open loop"] > 0.5 * drift > 0.5
    assert e["tracking"] < e["open loop"] / 5
    assert e["receding horizon"] < e["open loop"] / 5
    # All three met the very same pushes.
    np.testing.assert_array_equal(cmp.open_loop.pushes, cmp.tracking.pushes)
    np.testing.assert_array_equal(cmp.open_loop.pushes, cmp.receding.pushes)


# ------------------------------------------------------------------ validation


def test_simulate_rejects_bad_input():
    ok = lambda t, p: (1.0, 0.0)  # noqa: E731
    with pytest.raises(ValueError, match=r"`T` must be positive; got 0.0"):
        simulate_unicycle([0, 0, 0], ok, 0.0, 0.1)
    with pytest.raises(ValueError, match=r"`dt` must be positive; got -0.1"):
        simulate_unicycle([0, 0, 0], ok, 1.0, -0.1)
    with pytest.raises(ValueError, match=r"`dt` must be <= T = 1; got 2"):
        simulate_unicycle([0, 0, 0], ok, 1.0, 2.0)
    with pytest.raises(ValueError, match=r"`pose0` must have shape \(3\); got shape \(4,\)"):
        simulate_unicycle([0, 0, 0, 1], ok, 1.0, 0.1)
    with pytest.raises(
        TypeError, match=r"`controller` must be callable \(t, pose\) -> \(V, omega\); got 3"
    ):
        simulate_unicycle([0, 0, 0], 3, 1.0, 0.1)
    with pytest.raises(
        ValueError,
        match=r"`controller` must return two finite numbers \(V, omega\); got \[nan, 0.0\]",
    ):
        simulate_unicycle([0, 0, 0], lambda t, p: (np.nan, 0.0), 1.0, 0.1)
    with pytest.raises(
        ValueError, match=r"`controller` must return two finite numbers .*got \[1.0\]"
    ):
        simulate_unicycle([0, 0, 0], lambda t, p: (1.0,), 1.0, 0.1)
    with pytest.raises(TypeError, match=r"`disturbance` must be a Disturbance or None; got float"):
        simulate_unicycle([0, 0, 0], ok, 1.0, 0.1, disturbance=0.1)


def test_disturbance_rejects_bad_input():
    with pytest.raises(ValueError, match=r"`sigma_xy` must be >= 0; got -1.0"):
        Disturbance(sigma_xy=-1.0)
    with pytest.raises(ValueError, match=r"`sigma_theta` must be finite; got nan"):
        Disturbance(sigma_theta=np.nan)
    with pytest.raises(TypeError, match=r"`seed` must be an integer; got float 1.5"):
        Disturbance(seed=1.5)
    with pytest.raises(ValueError, match=r"`seed` must be >= 0; got -2"):
        Disturbance(seed=-2)
    with pytest.raises(ValueError, match=r"`bias` must have shape \(3\); got shape \(2,\)"):
        Disturbance(bias=(0.1, 0.0))
    with pytest.raises(ValueError, match=r"`h` must be positive; got 0.0"):
        Disturbance().pushes(3, 0.0)


def test_controllers_reject_bad_input(ref):
    wanted = r"`traj` must be a trajectory with .flat\(t, k\), .derivatives\(t, upto\) and .T"
    with pytest.raises(TypeError, match=wanted):
        open_loop([1, 2, 3])
    with pytest.raises(TypeError, match=r"`traj` must be a trajectory .*; got dict"):
        TrackingController({})
    with pytest.raises(ValueError, match=r"`ky` must be >= 0; got -1.0"):
        TrackingController(ref, ky=-1.0)
    with pytest.raises(TypeError, match=r"`kx` must be a real number; got str 'a'"):
        TrackingController(ref, kx="a")
    run = simulate_unicycle([0, 0, 0], lambda t, p: (1.0, 0.0), 1.0, 0.1)
    with pytest.raises(ValueError, match=r"`goal` must have at least \(x, y\); got shape \(1,\)"):
        run.final_error([1.0])
    with pytest.raises(TypeError, match=r"`traj` must be a trajectory"):
        run.deviation(None)


def test_receding_horizon_and_comparison_reject_bad_input():
    with pytest.raises(ValueError, match=r"`min_horizon` must be positive; got 0.0"):
        receding_horizon(START, GOAL, T, 0.1, min_horizon=0.0)
    with pytest.raises(ValueError, match=r"`v_floor` must be positive; got -0.1"):
        receding_horizon(START, GOAL, T, 0.1, v_floor=-0.1)
    with pytest.raises(ValueError, match=r"`start` must have shape \(4\); got shape \(3,\)"):
        receding_horizon(START[:3], GOAL, T, 0.1)
    with pytest.raises(ValueError, match=r"`goal` speed V must be >= 0 \(no reversing\); got -1.0"):
        receding_horizon(START, (5, 5, 0, -1.0), T, 0.1)
    with pytest.raises(ValueError, match=r"`T` must be positive; got -15.0"):
        receding_horizon(START, GOAL, -15.0, 0.1)
    with pytest.raises(
        ValueError, match=r"`start` speed V must be positive, so that the plan leaves"
    ):
        compare_open_closed((0, 0, 0, 0.0), GOAL, T, 0.1)
    with pytest.raises(ValueError, match=r"`gains` must have shape \(3\); got shape \(2,\)"):
        compare_open_closed(START, GOAL, T, 0.1, gains=(1.0, 2.0))


@pytest.mark.parametrize("V0, moving", [(0.5 * V_SINGULAR, False), (2 * V_SINGULAR, True)])
def test_reference_at_uses_the_librarys_one_stop_threshold(V0, moving):
    """Below V_SINGULAR the heading is the acceleration's; above, the velocity's (here north)."""
    traj = plan_unicycle((0, 0, np.pi / 2, V0), (3, 0, 0, 1), 3.0)  # sets off to the east
    x, y, theta, V, omega = reference_at(traj, 0.0)
    assert V == pytest.approx(V0, rel=1e-9)
    a = traj(0.0, 2)
    if moving:
        s = traj.evaluate(0.0)
        assert (theta, omega) == (s.theta, s.omega) and theta == pytest.approx(np.pi / 2)
    else:
        assert (theta, omega) == (pytest.approx(np.arctan2(a[1], a[0])), 0.0)


# --- The tracking law and one re-plan as functions (exercise 6 grades against them) ---------


@settings(max_examples=30, deadline=None)
@given(
    st.lists(st.floats(-3, 3), min_size=8, max_size=8),
    st.lists(st.floats(0, 5), min_size=3, max_size=3),
)
def test_the_tracking_law_in_frame_coordinates(values, gains):
    """Rotating and shifting the world changes nothing; the error is the reference seen from
    the robot, and the commands are the chapter's law."""
    xr, yr, thr, Vr, wr, x, y, th = values
    ref, pose = np.array([xr, yr, thr, Vr, wr]), np.array([x, y, th])
    V, omega = tracking_law(ref, pose, *gains)
    ex, ey, eth = tracking_errors(ref, pose)
    # The reference in the robot's frame, by a rotation matrix rather than the formula.
    R = np.array([[np.cos(th), np.sin(th)], [-np.sin(th), np.cos(th)]])
    np.testing.assert_allclose([ex, ey], R @ [xr - x, yr - y], atol=1e-12)
    assert np.cos(eth) == pytest.approx(np.cos(thr - th)) and abs(eth) <= np.pi
    kx, ky, kth = gains
    assert V == pytest.approx(Vr * np.cos(eth) + kx * ex, abs=1e-12)
    assert omega == pytest.approx(wr + Vr * (ky * ey + kth * np.sin(eth)), abs=1e-12)
    turn = 0.7  # the same situation in a rotated, shifted world
    c, s_ = np.cos(turn), np.sin(turn)

    def moved(p):
        return [c * p[0] - s_ * p[1] + 1.0, s_ * p[0] + c * p[1] - 2.0, p[2] + turn]

    V2, omega2 = tracking_law([*moved(ref[:3]), Vr, wr], moved(pose), *gains)
    assert (V2, omega2) == pytest.approx((V, omega), abs=1e-9)


def test_the_tracking_law_runs_many_robots_at_once_as_the_controller_runs_one():
    ref = plan_unicycle(START, GOAL, T)
    ctrl = TrackingController(ref, 2.0, 8.0, 4.0)
    rng = np.random.default_rng(3)
    poses = reference_at(ref, 4.0)[:3] + rng.normal(scale=0.3, size=(6, 3))
    V, omega = tracking_law(reference_at(ref, 4.0), poses)
    assert V.shape == omega.shape == (6,)
    for k, p in enumerate(poses):
        assert (V[k], omega[k]) == pytest.approx(ctrl(4.0, p), abs=1e-12)
    with pytest.raises(ValueError, match=r"`reference` must end in \(x_r, y_r, theta_r, V_r"):
        tracking_law([0, 0, 0], [0, 0, 0])


@pytest.mark.parametrize("remaining", [12.0, 3.0, 1.0, 0.4, 0.0])
def test_a_replan_starts_at_the_measured_pose_and_meets_the_goal_when_it_is_due(remaining):
    pose, speed = np.array([1.0, -0.5, 0.4]), 0.7
    plan = replan(pose, speed, GOAL, remaining)
    start = plan.evaluate(0.0)
    assert (start.x, start.y, start.theta, start.V) == pytest.approx((*pose, speed), abs=1e-12)
    assert plan.T == max(remaining, 1.0)
    # At the goal's time the plan is at the goal, moving on along the goal's heading.
    ahead = plan.T - remaining
    end = plan.evaluate(remaining)
    if ahead == 0:
        assert (end.x, end.y, end.V) == pytest.approx((5.0, 5.0, 0.5), abs=1e-9)
    else:  # the goal moved on at 0.5 m/s along -pi/2 (south) by the end of the plan
        fin = plan.evaluate(plan.T)
        assert (fin.x, fin.y) == pytest.approx((5.0, 5.0 - 0.5 * ahead), abs=1e-9)


def test_receding_horizon_makes_its_plans_by_replan():
    push = Disturbance(sigma_xy=0.05, seed=4)
    run = receding_horizon(START, GOAL, T, 0.5, push)
    k = 20
    again = replan(run.poses[k], run.plans[k].evaluate(0.0).V, GOAL, T - run.t[k])
    np.testing.assert_allclose(again.coeffs, run.plans[k].coeffs, atol=1e-12)
