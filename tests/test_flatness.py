"""Unicycle flatness: recovery formulas, the homework numbers, the V = 0 singularity."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from trajgen import (
    V_SINGULAR,
    FlatnessSingularity,
    NoMotionError,
    ViaPointError,
    drivable,
    flat_to_state_input,
    plan_unicycle,
    pose_to_flat,
    side_slip,
)

HOMEWORK = dict(start=(0, 0, -np.pi / 2, 0.5), goal=(5, 5, -np.pi / 2, 0.5), T=15)


def test_homework_cubics():
    tr = plan_unicycle(**HOMEWORK)
    # A coefficient that is 0 comes out as 0 or as rounding residue (cos(-pi/2) enters): an
    # absolute tolerance far above 1e-16 times the problem's scale (5 m), far below its values.
    np.testing.assert_allclose(tr.ax, [0, 0, 1 / 15, -2 / 675], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(tr.ay, [0, -1 / 2, 1 / 6, -1 / 135], rtol=1e-12, atol=1e-12)


def test_homework_midpoint_and_ends():
    tr = plan_unicycle(**HOMEWORK)
    s = tr.evaluate(7.5)
    assert s.V == pytest.approx(np.sqrt(13) / 4, rel=1e-12)
    assert s.V == pytest.approx(0.901388, abs=1e-6)
    assert s.theta == pytest.approx(0.982794, abs=1e-6)
    assert s.omega == pytest.approx(0.0, abs=1e-12)
    ends = tr.evaluate([0.0, 15.0])
    np.testing.assert_allclose(ends.omega, [4 / 15, -4 / 15], atol=1e-12)
    np.testing.assert_allclose(ends.V, [0.5, 0.5], atol=1e-12)
    np.testing.assert_allclose(ends.theta, [-np.pi / 2, -np.pi / 2], atol=1e-12)


def test_homework_turn_rate_peak_not_in_the_lesson():
    s = plan_unicycle(**HOMEWORK).evaluate(np.linspace(0, 15, 30001))
    i = np.argmax(np.abs(s.omega))
    assert abs(s.omega[i]) == pytest.approx(1.569, abs=1e-3)
    assert min(abs(s.t[i] - 1.4), abs(s.t[i] - 13.6)) < 0.05
    assert s.V[i] == pytest.approx(0.186, abs=1e-3)


def test_lesson_function_agrees():
    def lesson(xd, yd, xdd, ydd):
        V2 = xd * xd + yd * yd
        return np.arctan2(yd, xd), np.sqrt(V2), (xd * ydd - yd * xdd) / V2

    rng = np.random.default_rng(0)
    args = rng.normal(size=(4, 50))
    for got, want in zip(flat_to_state_input(*args), lesson(*args)):
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)  # args of order 1


@settings(max_examples=25, deadline=None)
@given(
    st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-np.pi, np.pi), st.floats(0.3, 2)),
    st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-np.pi, np.pi), st.floats(0.3, 2)),
    st.floats(2, 20),
)
def test_integrating_recovered_inputs_reproduces_the_flat_outputs(start, goal, T):
    tr = plan_unicycle(start, goal, T)
    t = np.linspace(0, T, 2001)
    s = tr.evaluate(t, v_min=0)
    if s.V.min() < 0.05:  # too close to the singularity for an accurate integration
        return
    theta = np.unwrap(s.theta)

    def rhs(tt, q):
        V = np.interp(tt, t, s.V)
        w = np.interp(tt, t, s.omega)
        return [V * np.cos(q[2]), V * np.sin(q[2]), w]

    sol = solve_ivp(
        rhs,
        (0, T),
        [start[0], start[1], theta[0]],
        t_eval=t,
        rtol=1e-10,
        atol=1e-10,
        max_step=T / 500,
    )
    scale = np.ptp(s.x) + np.ptp(s.y) + 1
    # the inputs are interpolated linearly between samples, hence the loose tolerance
    np.testing.assert_allclose(sol.y[0], s.x, atol=2e-3 * scale)
    np.testing.assert_allclose(sol.y[1], s.y, atol=2e-3 * scale)
    # no side slip: velocity is along the heading
    residual = s.xd * np.sin(s.theta) - s.yd * np.cos(s.theta)
    np.testing.assert_allclose(residual, 0, atol=1e-9)


def test_pose_to_flat_heading_south():
    b = pose_to_flat(0, 0, -np.pi / 2, 0.5)
    np.testing.assert_allclose(b, [[0, 0], [0, -0.5]], atol=1e-12)  # 0.5 cos(-pi/2) is not 0


def test_singularity_is_reported_not_returned():
    with pytest.raises(FlatnessSingularity, match=r"heading and turn rate are undefined"):
        flat_to_state_input(0.0, 0.0, 1.0, 0.0)
    with pytest.raises(FlatnessSingularity, match=r"first index 1"):
        flat_to_state_input([1.0, 1e-9, 1.0], [0.0, 0.0, 0.0], 0.0, 0.0)
    # rest-to-rest: the plan exists, but evaluating at the stopped ends is singular
    tr = plan_unicycle((0, 0, 0, 0), (1, 1, 0, 0), 3)
    assert tr.evaluate(1.5).V > 0
    with pytest.raises(FlatnessSingularity):
        tr.evaluate(0.0)


def test_singularity_is_a_value_error_for_callers_that_catch_those():
    assert issubclass(FlatnessSingularity, ValueError)


def test_via_point_is_visited_with_continuous_velocity():
    tr = plan_unicycle((0, 0, 0, 1), (4, 0, 0, 1), 6, via=(2, 2))
    tv = tr.breaks[1]
    np.testing.assert_allclose(tr.flat(tv), [2, 2], atol=1e-12)
    np.testing.assert_allclose(tr.flat(tv - 1e-9, 1), tr.flat(tv + 1e-9, 1), atol=1e-6)
    assert tr.T == 6


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        (dict(start=(0, 0, 0, 0), goal=(0, 0, 1, 0), T=1), ValueError, r"`goal` must differ from"),
        (dict(start=(0, 0, 0, 1), goal=(1, 0, 0, 1), T=-1), ValueError, r"`T` must be positive"),
        (
            dict(start=(0, 0, 0), goal=(1, 0, 0, 1), T=1),
            ValueError,
            r"`start` must have shape \(4\)",
        ),
        (dict(start=(0, 0, 0, -1), goal=(1, 0, 0, 1), T=1), ValueError, r"speed V must be >= 0"),
        (dict(start=(0, 0, 0, 1), goal=(1, np.nan, 0, 1), T=1), ValueError, r"`goal` must contain"),
        (dict(start=(0, 0, 0, 1), goal=(1, 0, 0, 1), T=1, via=(0, 0)), ValueError, r"`via` must"),
    ],
)
def test_plan_errors(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        plan_unicycle(**kwargs)


def test_evaluate_outside_the_horizon_is_an_error():
    tr = plan_unicycle(**HOMEWORK)
    with pytest.raises(ValueError, match=r"`t` must lie in \[0, T\] = \[0, 15\]"):
        tr.evaluate(16)


# -- the at-rest policy and the one threshold ---------------------------------------------------


def test_at_rest_nan_masks_exactly_the_stops_and_agrees_elsewhere():
    xd = np.array([1.0, 0.0, 0.3, 0.5 * V_SINGULAR, 2.0 * V_SINGULAR])
    yd = np.array([0.0, 0.0, -0.4, 0.0, 0.0])
    xdd, ydd = np.full(5, 0.2), np.full(5, -1.0)
    theta, V, omega = flat_to_state_input(xd, yd, xdd, ydd, at_rest="nan")
    stopped = np.hypot(xd, yd) < V_SINGULAR
    assert stopped.tolist() == [False, True, False, True, False]
    assert np.isnan(theta[stopped]).all() and np.isnan(omega[stopped]).all()
    np.testing.assert_allclose(V, np.hypot(xd, yd), rtol=1e-15)  # the speed is always defined
    go = ~stopped
    th_go, V_go, om_go = flat_to_state_input(xd[go], yd[go], xdd[go], ydd[go])  # "raise"
    np.testing.assert_array_equal(theta[go], th_go)
    np.testing.assert_array_equal(omega[go], om_go)
    # the default policy raises on the same input, at the first stop
    with pytest.raises(FlatnessSingularity, match=r"at 2 of 5 points \(first index 1\)"):
        flat_to_state_input(xd, yd, xdd, ydd)


def test_at_rest_policy_on_scalars_and_bad_values():
    theta, V, omega = flat_to_state_input(0.0, 0.0, 1.0, 0.0, at_rest="nan")
    assert isinstance(theta, float) and np.isnan(theta) and V == 0.0 and np.isnan(omega)
    with pytest.raises(
        ValueError, match=r"`at_rest` must be one of \['nan', 'raise'\]; got 'hold'"
    ):
        flat_to_state_input(1.0, 0.0, 0.0, 0.0, at_rest="hold")


def test_evaluate_takes_the_policy_through():
    tr = plan_unicycle((0, 0, 0, 0), (1, 1, 0, 0), 3)  # rest to rest
    s = tr.evaluate(np.array([0.0, 1.5, 3.0]), at_rest="nan")
    assert np.isnan(s.theta[[0, 2]]).all() and np.isnan(s.omega[[0, 2]]).all()
    mid = tr.evaluate(1.5)
    assert (s.theta[1], s.V[1], s.omega[1]) == (mid.theta, mid.V, mid.omega)
    assert np.isnan(tr.sample(5, at_rest="nan").theta[[0, -1]]).all()


# -- exception subclasses ---------------------------------------------------------------------


def test_plan_errors_have_their_own_classes():
    assert issubclass(NoMotionError, ValueError) and issubclass(ViaPointError, ValueError)
    with pytest.raises(NoMotionError):
        plan_unicycle((1, 2, 0, 0), (1, 2, 1, 0), 1)
    with pytest.raises(ViaPointError):
        plan_unicycle((0, 0, 0, 1), (1, 0, 0, 1), 1, via=(1, 0))
    with pytest.raises(ValueError) as other:  # any other bad argument is a plain ValueError
        plan_unicycle((0, 0, 0, 1), (1, 0, 0, 1), -1)
    assert type(other.value) is ValueError


# -- the slowest point ------------------------------------------------------------------------


def test_slowest_finds_the_exact_stop_of_a_trajectory_that_doubles_back():
    traj = plan_unicycle((0, 0, -np.pi / 2, 0.5), (0, 0, -np.pi / 2, 0.5), 15)  # same place
    V, t = traj.slowest()
    # x stays 0; ydot = -1/2 + t/5 - t^2/75 vanishes first at t = 37.5 (1/5 - sqrt(1/25 - 2/75)).
    assert t == pytest.approx(37.5 * (0.2 - np.sqrt(0.04 - 2 / 75)), rel=1e-9)
    assert V == pytest.approx(0, abs=1e-12)  # not the 1e-8 that sqrt of a rounded V^2 leaves


@pytest.mark.parametrize(
    "kwargs",
    [HOMEWORK, dict(start=(0, 0, 0, 1), goal=(4, 0, 0, 1), T=6, via=(2, 2))],
)
def test_slowest_agrees_with_a_dense_grid(kwargs):
    traj = plan_unicycle(**kwargs)
    V, t = traj.slowest()
    grid = np.linspace(0, traj.T, 200001)[1:-1]
    speed = np.hypot(*traj(grid, 1).T)
    assert V == pytest.approx(speed.min(), abs=1e-8)
    assert V <= speed.min() + 1e-12 and np.hypot(*traj(t, 1)) == pytest.approx(V, abs=1e-12)


@pytest.mark.parametrize("rounded_lower", [0, -1])
def test_of_two_equal_slowest_points_the_earliest_is_reported(monkeypatch, rounded_lower):
    """The homework is point-symmetric: its speed dips to the same minimum at t and at 15 - t.
    Whichever of the two a machine rounds lower, the earlier is reported."""
    traj = plan_unicycle(**HOMEWORK)
    norm = np.linalg.norm

    def another_cpus(x, *args, **kwargs):
        out = norm(x, *args, **kwargs)
        if np.ndim(out) == 1 and out.size > 1:
            tied = np.flatnonzero(out <= out.min() * (1 + 1e-9))
            assert len(tied) == 2
            out[tied[rounded_lower]] *= 1 - 1e-12  # more than rounding, far less than a tie
        return out

    monkeypatch.setattr(np.linalg, "norm", another_cpus)
    V, t = traj.slowest()
    assert t < 7.5 and np.hypot(*traj(15 - t, 1)) == pytest.approx(V, rel=1e-12)


def test_slowest_is_nan_when_the_speed_has_no_minimum_inside():
    traj = plan_unicycle((0, 0, 0, 0.1), (10, 0, 0, 1), 10)  # speeds up, then eases to 1 m/s
    speed = np.hypot(*traj(np.linspace(0, 10, 1001), 1).T)
    assert np.argmin(speed) == 0 and 0 < np.argmax(speed) < 1000  # a maximum, not a minimum
    assert all(np.isnan(traj.slowest()))


# --- The no-side-slip residual of sampled motion (chapter 3) ---------------------------------


def test_the_side_slip_of_a_sampled_plan_vanishes_as_the_samples_get_denser():
    traj = plan_unicycle((0, 0, -np.pi / 2, 0.5), (5, 5, -np.pi / 2, 0.5), 15.0)
    worst = []
    for n in (51, 201, 801):
        s = traj.sample(n)
        worst.append(np.abs(side_slip(s.x, s.y, s.theta, s.t)).max())
    assert worst[0] > worst[1] > worst[2] and worst[0] / worst[2] > 10  # first order at the ends
    s = traj.sample(801)
    assert drivable(s.x, s.y, s.theta, s.t, tol=0.01)


def test_a_heading_fitted_on_its_own_slips_sideways_at_half_a_metre_per_second():
    """Chapter 3's example: the homework curve with the heading held at -pi/2."""
    traj = plan_unicycle((0, 0, -np.pi / 2, 0.5), (5, 5, -np.pi / 2, 0.5), 15.0)
    s = traj.sample(1501)
    r = side_slip(s.x, s.y, np.full_like(s.t, -np.pi / 2), s.t)
    assert r[750] == pytest.approx(-0.5, abs=1e-6)  # t = 7.5 s: xd = 0.5 m/s, all sideways
    assert not drivable(s.x, s.y, np.full_like(s.t, -np.pi / 2), s.t, tol=0.1)


def test_the_side_slip_is_the_velocity_across_the_heading_whatever_its_wrapping():
    t = np.linspace(0.0, 3.0, 31)
    x, y = 2 * t, -t  # velocity (2, -1)
    theta = np.full_like(t, 0.3)
    expected = 2 * np.sin(0.3) + np.cos(0.3)
    np.testing.assert_allclose(side_slip(x, y, theta, t), expected, rtol=1e-12)
    np.testing.assert_allclose(side_slip(x, y, theta + 4 * np.pi, t), expected, rtol=1e-12)
    # Uneven samples: numpy.gradient's second-order differences are still exact on a line.
    t2 = np.array([0.0, 0.1, 0.5, 0.6, 2.0])
    np.testing.assert_allclose(side_slip(2 * t2, -t2, 0.3 + 0 * t2, t2), expected, rtol=1e-12)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: side_slip([0, 1], [0, 0], [0, 0], [0, 0]), r"`t` must have at least 2 increasing"),
        (lambda: side_slip([0, 1, 2], [0, 0], [0, 0], [0, 1]), r"`x` must have shape \(2\)"),
        (lambda: drivable([0, 1], [0, 0], [0, 0], [0, 1], -1), r"`tol` must be >= 0; got -1"),
    ],
)
def test_side_slip_errors_name_the_argument(call, match):
    with pytest.raises(ValueError, match=match):
        call()
