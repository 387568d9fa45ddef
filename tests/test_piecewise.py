"""One piecewise-polynomial type: splines and unicycle plans evaluate, bound time and retime alike.

Cross-checked against scipy's ``PPoly`` (the same object with decreasing powers) and
``CubicHermiteSpline`` (the plan's cubics from their end positions and velocities).
"""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.interpolate import CubicHermiteSpline, PPoly

from trajgen import (
    PiecewisePolynomial,
    UnicycleTrajectory,
    min_derivative_trajectory,
    plan_unicycle,
    retime,
)
from trajgen.piecewise import T_TOL

HOMEWORK = dict(start=(0, 0, -np.pi / 2, 0.5), goal=(5, 5, -np.pi / 2, 0.5), T=15)


def as_ppoly(pp):
    """The same piecewise polynomial as scipy stores it: c[m, i, :] multiplies tau^(n-1-m)."""
    return PPoly(np.transpose(pp.coeffs[:, ::-1], (1, 0, 2)), pp.breaks)


def spline():
    w = [[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [4.0, -1.0]]
    return min_derivative_trajectory(w, [1.0, 2.0, 1.5], order=3)


def plan():
    return plan_unicycle((0, 0, 0, 1), (4, 0, 0, 1), 6, via=(2, 2))


def test_a_unicycle_trajectory_is_a_piecewise_polynomial():
    traj = plan_unicycle(**HOMEWORK)
    assert isinstance(traj, PiecewisePolynomial) and isinstance(traj, UnicycleTrajectory)
    assert traj.T == 15 and traj.durations.tolist() == [15.0]


@pytest.mark.parametrize("make", [spline, plan])
def test_one_evaluation_call_matches_scipy_ppoly(make):
    pp = make()
    ref = as_ppoly(pp)
    t = np.linspace(0.0, pp.T, 97)
    for k in range(4):
        np.testing.assert_allclose(pp(t, k), ref(t, nu=k), rtol=1e-12, atol=1e-12)


def test_flat_is_the_evaluation_call_under_its_lesson_name():
    traj = plan()
    t = np.linspace(0.0, traj.T, 31)
    for k in range(3):
        np.testing.assert_array_equal(traj.flat(t, k), traj(t, k))
    assert traj.flat(2.0).shape == (2,) and traj(t).shape == (31, 2)


@pytest.mark.parametrize("make", [spline, plan])
def test_derivatives_are_the_evaluation_calls_stacked(make):
    pp = make()
    ref = as_ppoly(pp)
    for t in (np.linspace(0.0, pp.T, 31), pp.breaks[1], 0.4 * pp.T, [[0.0, pp.T]]):
        got = pp.derivatives(t, 5)  # past the degree of a cubic: zeros, as pp(t, 5) gives
        assert got.shape == (6,) + pp(t).shape
        for k in range(6):
            np.testing.assert_array_equal(got[k], pp(t, k))
            np.testing.assert_allclose(got[k], ref(t, nu=k), rtol=1e-12, atol=1e-12)
    with pytest.raises(ValueError, match=r"`t` must lie in \[0, T\]"):
        pp.derivatives(pp.T + 1.0, 2)
    with pytest.raises(ValueError, match=r"`upto` must be >= 0; got -1"):
        pp.derivatives(0.0, -1)


def test_derivatives_of_a_scalar_spline_have_no_coordinate_axis():
    pp = min_derivative_trajectory([0.0, 1.0, 3.0], [1.0, 2.0], order=3)
    assert pp.derivatives(0.5, 2).shape == (3,)
    assert pp.derivatives([0.5, 1.5], 2).shape == (3, 2)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(-3, 3), min_size=8, max_size=8),
    st.floats(0.5, 20),
    st.floats(0.1, 0.9),
)
def test_plan_with_a_via_point_is_scipys_cubic_hermite_spline(vals, T, frac):
    start = (vals[0], vals[1], vals[2], abs(vals[3]))
    goal = (vals[4], vals[5], vals[6], abs(vals[7]))
    via = (0.5 * (vals[0] + vals[4]) + 1.0, 0.5 * (vals[1] + vals[5]) - 1.0)
    assume(min(np.hypot(via[0] - p[0], via[1] - p[1]) for p in (start, goal)) > 0.1)
    traj = plan_unicycle(start, goal, T, via=via)
    b = traj.breaks
    pos, vel = traj(b), traj(b, 1)  # the Hermite data at the knots
    ref = CubicHermiteSpline(b, pos, vel)
    t = np.linspace(0.0, T, 53)
    scale = 1 + np.abs(pos).max() + np.abs(vel).max() * T
    for k in range(3):
        np.testing.assert_allclose(traj(t, k), ref(t, nu=k), atol=1e-10 * scale / T**k)


@pytest.mark.parametrize("make", [spline, plan])
def test_one_time_tolerance_for_both(make):
    pp = make()
    tol = T_TOL * max(pp.T, 1.0)
    np.testing.assert_allclose(pp(pp.T + 0.5 * tol), pp(pp.T), atol=1e-9)
    pp(-0.5 * tol)
    for t in (pp.T + 2 * tol, -2 * tol):
        with pytest.raises(ValueError, match=r"`t` must lie in \[0, T\] = \[0, "):
            pp(t)


def test_both_validate_their_pieces_with_one_message():
    with pytest.raises(ValueError, match=r"`coeffs` must have shape \(1, n, 2\) for 2 breaks"):
        UnicycleTrajectory([0.0, 1.0], np.zeros((1, 4, 3)))
    with pytest.raises(ValueError, match=r"`coeffs` must have shape \(1, n, d\) for 2 breaks"):
        PiecewisePolynomial([0.0, 1.0], np.zeros((2, 4, 3)))
    with pytest.raises(ValueError, match=r"`breaks` must start at 0 and increase"):
        UnicycleTrajectory([0.0, 0.0], np.zeros((1, 4, 2)))


@pytest.mark.parametrize("make", [spline, plan])
@pytest.mark.parametrize("k", [0.5, 1.0, 2.5])
def test_retime_takes_both_and_keeps_the_class(make, k):
    pp = make()
    slow = retime(pp, k)
    assert type(slow) is type(pp) and slow.T == pytest.approx(k * pp.T)
    np.testing.assert_allclose(slow.breaks, k * pp.breaks)
    ref = as_ppoly(pp)  # independent: scipy's p(t / k) by the chain rule
    t = np.linspace(0.0, slow.T, 41)
    for d in range(4):
        np.testing.assert_allclose(slow(t, d), ref(t / k, nu=d) / k**d, rtol=1e-10, atol=1e-10)


def test_retimed_spline_keeps_its_order_and_its_cost_scales():
    pp = spline()
    slow = retime(pp, 2.0)
    assert slow.order == pp.order == 3
    # integral of (x'''(t/k) / k^3)^2 dt over [0, kT] = k^(1 - 2r) times the original
    assert slow.cost() == pytest.approx(pp.cost() * 2.0 ** (1 - 2 * 3), rel=1e-12)


def test_retimed_scalar_spline_stays_scalar():
    pp = min_derivative_trajectory([0.0, 1.0, 3.0], [1.0, 1.0], order=2)
    slow = retime(pp, 3.0)
    assert slow.scalar and slow(np.array([0.0, 3.0, 6.0])).shape == (3,)
    assert slow(3.0) == pytest.approx(pp(1.0))
