"""Time scaling: timing laws, retiming, and the stretch that meets both limits."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from trajgen import (
    arc_length_clock,
    check_limits,
    min_duration_for_speed,
    plan_unicycle,
    pointwise_clock,
    pointwise_speed,
    poly_eval,
    required_stretch,
    retime,
    retime_coeffs,
    straight_line_peak_speed,
    timing_law,
    timing_law_peaks,
)
from trajgen._extrema import first_max, first_min
from trajgen.timescaling import _peak

HOMEWORK = plan_unicycle((0, 0, -np.pi / 2, 0.5), (5, 5, -np.pi / 2, 0.5), 15)


@pytest.mark.parametrize("law", ["cubic", "quintic"])
@pytest.mark.parametrize("T", [0.5, 2.0, 15.0])
def test_timing_laws_are_rest_to_rest_and_peaks_match_their_formulas(law, T):
    t = np.linspace(0, T, 200001)
    s, sd, sdd = timing_law(t, T, law)
    assert s[0] == 0 and s[-1] == pytest.approx(1)
    assert sd[0] == 0 and sd[-1] == pytest.approx(0, abs=1e-12)
    peak_v, peak_a = timing_law_peaks(T, law)
    assert sd.max() == pytest.approx(peak_v, rel=1e-9)
    assert np.abs(sdd).max() == pytest.approx(peak_a, rel=1e-6)
    np.testing.assert_allclose(np.gradient(s, t)[1:-1], sd[1:-1], atol=1e-6 / T)


def test_lesson_peak_formulas():
    assert timing_law_peaks(2.0) == (0.75, 1.5)
    v, a = timing_law_peaks(2.0, "quintic")
    assert v == pytest.approx(15 / 16) and a == pytest.approx(10 / (np.sqrt(3) * 4))
    assert straight_line_peak_speed(1, 4, 3) == pytest.approx(1.5)
    assert straight_line_peak_speed(4, 1, 6) == pytest.approx(0.75)  # doubling T halves it
    assert min_duration_for_speed(3, 1.5) == pytest.approx(3)


def test_homework_stretch():
    r = check_limits(HOMEWORK, 0.5, 1.0)
    assert not r.speed_ok and not r.turn_ok
    assert r.peak_V == pytest.approx(0.901388, abs=1e-6)
    assert r.peak_omega == pytest.approx(1.569, abs=1e-3)
    k = required_stretch(HOMEWORK, 0.5, 1.0)
    assert k == pytest.approx(1.802776, abs=1e-6)
    slow = retime(HOMEWORK, k)
    assert slow.T == pytest.approx(27.04, abs=0.01)
    after = check_limits(slow, 0.5, 1.0)
    assert after.feasible
    assert after.peak_omega == pytest.approx(0.870, abs=1e-3)


@pytest.mark.parametrize("later_by_ulps", [0, 1, 4])
def test_of_two_equal_peaks_the_earliest_is_reported(later_by_ulps):
    """The homework is symmetric: |omega| peaks at 1.4 s and again at 13.6 s. Whichever peak a
    CPU rounds a few units higher, the report names the first."""
    bump = 1 + later_by_ulps * np.finfo(float).eps
    peak, t = _peak(HOMEWORK, lambda s: np.abs(s.omega) * np.where(s.t > 7.5, bump, 1.0))
    assert peak == pytest.approx(1.569, abs=1e-3)
    assert t == pytest.approx(1.4, abs=0.05)
    assert check_limits(HOMEWORK, 0.5, 1.0).t_peak_omega == pytest.approx(1.4, abs=0.05)


@pytest.mark.parametrize("later_by_ulps", [0, 1, 4])
def test_of_values_equal_but_for_rounding_the_first_is_the_extreme(later_by_ulps):
    """What every figure and report uses to say where a quantity peaks or dips."""
    bump = later_by_ulps * np.finfo(float).eps
    values = np.array([1.0, 3.0, 2.0, np.nan, 3.0 * (1 + bump), 0.5])
    assert first_max(values) == 1
    assert first_min(-values) == 1
    assert first_min(np.array([0.0, 1.0, -0.0, 1e-17, 2.0])) == 0  # residues of a stop tie too
    times = np.array([0.0, 5.0, 1.0, 2.0, 3.0, 4.0])  # the values' times, out of order
    assert first_max(values[[0, 4, 2, 3, 1, 5]], order=times) == 4  # 3.0 at t = 3 before t = 5
    assert first_max([1.0, 3.0, 2.9]) == 1  # a real difference is not a tie
    with pytest.raises(ValueError, match="no finite value"):
        first_max([np.nan, np.nan])


def test_the_report_carries_the_stretch_that_required_stretch_returns():
    for v_max, omega_max in ((0.5, 1.0), (0.5, 100.0), (100.0, 0.5), (10.0, 10.0)):
        r = check_limits(HOMEWORK, v_max, omega_max)
        assert r.stretch == required_stretch(HOMEWORK, v_max, omega_max)
        assert r.stretch == max(1.0, r.peak_V / v_max, r.peak_omega / omega_max)
    assert check_limits(HOMEWORK, 0.5, 1.0).stretch == pytest.approx(np.sqrt(13) / 2, rel=1e-9)


def test_turn_rate_binding_picks_the_larger_stretch():
    k_speed_only = required_stretch(HOMEWORK, 0.5, 100.0)
    k_turn_only = required_stretch(HOMEWORK, 100.0, 0.5)
    k_both = required_stretch(HOMEWORK, 0.5, 0.5)
    assert k_turn_only == pytest.approx(1.569192 / 0.5, rel=1e-5)
    assert k_both == max(k_speed_only, k_turn_only) == k_turn_only
    assert required_stretch(HOMEWORK, 10, 10) == 1.0


@settings(max_examples=30, deadline=None)
@given(st.floats(0.2, 5), st.floats(0.05, 0.95))
def test_retime_keeps_path_and_scales_inputs(k, u):
    slow = retime(HOMEWORK, k)
    assert slow.T == pytest.approx(15 * k)
    a, b = HOMEWORK.evaluate(u * 15), slow.evaluate(u * 15 * k)
    assert (b.x, b.y, b.theta) == pytest.approx((a.x, a.y, a.theta), abs=1e-12)
    assert b.V == pytest.approx(a.V / k, rel=1e-9)
    assert b.omega == pytest.approx(a.omega / k, rel=1e-9, abs=1e-12)
    assert b.xdd == pytest.approx(a.xdd / k**2, rel=1e-9, abs=1e-12)


def test_retime_coeffs_scales_the_dth_derivative_by_k_to_the_minus_d():
    a = np.array([1.0, 2.0, -3.0, 0.5])
    b = retime_coeffs(a, 2.0)
    np.testing.assert_allclose(b, [1, 1, -0.75, 0.0625])
    for d in range(4):
        assert poly_eval(b, 2.0 * 0.7, d) == pytest.approx(poly_eval(a, 0.7, d) / 2.0**d)


@pytest.mark.parametrize(
    "call, exc, match",
    [
        (lambda: timing_law(0.5, 0), ValueError, r"`T` must be positive; got 0\.0"),
        (lambda: timing_law(0.5, 1, "linear"), ValueError, r"`law` must be one of \['cubic', "),
        (lambda: retime(HOMEWORK, -2), ValueError, r"`k` must be positive; got -2\.0"),
        (
            lambda: retime([1, 2], 2),
            TypeError,
            r"`traj` must be a UnicycleTrajectory or another PiecewisePolynomial; got list",
        ),
        (lambda: required_stretch(HOMEWORK, 0, 1), ValueError, r"`v_max` must be positive"),
        (lambda: required_stretch(HOMEWORK, 1, np.inf), ValueError, r"`omega_max` must be finite"),
        (lambda: retime_coeffs([], 2), ValueError, r"`coeffs` must be a non-empty array"),
        (lambda: min_duration_for_speed(1, -1), ValueError, r"`v_max` must be positive"),
        (lambda: pointwise_speed([0.5, 0.0], 0, 1, 1), ValueError, r"`V` must be positive every"),
        (lambda: pointwise_speed(0.5, 0, 1, -1), ValueError, r"`omega_max` must be positive"),
        (lambda: arc_length_clock([0, 1, 1], [1, 1, 1]), ValueError, r"`s` must have at least 2"),
        (lambda: arc_length_clock([0, 1], [1, 0]), ValueError, r"`V_tilde` must be positive"),
        (lambda: arc_length_clock([0, 1], [1]), ValueError, r"`V_tilde` must have shape \(2\)"),
        (lambda: pointwise_clock([1], 1, 1), TypeError, r"`traj` must be a UnicycleTrajectory"),
    ],
)
def test_errors_name_the_argument(call, exc, match):
    with pytest.raises(exc, match=match):
        call()


# --- Slowing down only where a limit needs it ------------------------------------------------


def _analytic_homework(v_max=0.5, omega_max=1.0):
    """Arc length and pointwise duration by adaptive quadrature of the exact speed and turn rate:
    ds = V dt, and d(tau) = ds / V~ = max(1, V / v_max, |omega| / omega_max) dt."""

    def state(t):
        return HOMEWORK.evaluate(t)

    def slowdown(t):
        s = state(t)
        return max(1.0, s.V / v_max, abs(s.omega) / omega_max)

    kinks = [1.4, 7.5, 13.6]  # near where the limits start and stop binding
    length = quad(lambda t: state(t).V, 0, 15, limit=400)[0]
    return length, quad(slowdown, 0, 15, limit=400, points=kinks)[0]


def test_the_homework_slowed_only_where_needed_takes_20_11_s_not_27_04():
    length, T = _analytic_homework()
    assert round(length, 3) == 8.494 and round(T, 2) == 20.11
    c = pointwise_clock(HOMEWORK, 0.5, 1.0)
    assert c.length == pytest.approx(length, rel=1e-7)
    assert c.T == pytest.approx(T, rel=1e-6)
    assert round(required_stretch(HOMEWORK, 0.5, 1.0) * 15, 2) == 27.04
    # Both limits hold everywhere on the new clock, and the same path is driven.
    assert c.V_tilde.max() <= 0.5 * (1 + 1e-12)
    assert np.abs(c.omega_tilde).max() <= 1.0 * (1 + 1e-12)
    np.testing.assert_allclose(np.gradient(c.tau, c.s), 1 / c.V_tilde, rtol=2e-2)


def test_the_sampled_clock_converges_to_the_integral():
    _, T = _analytic_homework()
    errors = [abs(pointwise_clock(HOMEWORK, 0.5, 1.0, n).T - T) for n in (101, 401, 1601)]
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-3 and errors[0] / errors[2] > 50  # about 1/n^2


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(0.05, 3), min_size=1, max_size=8),
    st.lists(st.floats(-4, 4), min_size=1, max_size=8),
    st.floats(0.1, 2),
    st.floats(0.1, 2),
)
def test_pointwise_speed_slows_down_only_and_keeps_the_curvature(V, omega, v_max, omega_max):
    n = min(len(V), len(omega))
    V, omega = np.array(V[:n]), np.array(omega[:n])
    Vt, wt = pointwise_speed(V, omega, v_max, omega_max)
    assert np.all(Vt <= V) and np.all(Vt <= v_max * (1 + 1e-12))
    assert np.all(np.abs(wt) <= omega_max * (1 + 1e-12))
    # The same curve. Absolute slack on the scale of the largest curvature allowed: a subnormal
    # turn rate (hypothesis finds them) keeps too few digits for a relative tolerance alone.
    np.testing.assert_allclose(wt / Vt, omega / V, rtol=1e-12, atol=1e-12 * omega_max / v_max)
    # It slows down no more than needed: at each point one of the three bounds is met.
    with np.errstate(over="ignore"):
        turning = np.where(omega != 0, omega_max * V / np.where(omega != 0, abs(omega), 1), np.inf)
    np.testing.assert_allclose(Vt, np.minimum.reduce([V, np.full(n, v_max), turning]), rtol=1e-12)


def test_driving_straight_the_turn_rate_limit_does_not_bind():
    with np.errstate(all="raise"):  # no division by omega = 0, not even a warning
        Vt, wt = pointwise_speed([0.2, 0.8], [0.0, -0.0], 0.5, 1.0)
    assert Vt.tolist() == [0.2, 0.5] and np.all(wt == 0)


def test_the_arc_length_clock_at_constant_speed_is_distance_over_speed():
    s = np.linspace(0, 3, 7)
    np.testing.assert_allclose(arc_length_clock(s, np.full(7, 0.5)), s / 0.5)
    # Linear speed: exact for 1/V~ piecewise linear in s.
    assert arc_length_clock([0.0, 1.0], [1.0, 0.5]).tolist() == [0.0, 1.5]


@pytest.mark.parametrize("v_max, omega_max", [(0.5, 1.0), (0.3, 2.0), (2.0, 0.4), (5.0, 5.0)])
def test_the_pointwise_clock_is_never_slower_than_the_uniform_stretch(v_max, omega_max):
    c = pointwise_clock(HOMEWORK, v_max, omega_max, 4001)
    k = required_stretch(HOMEWORK, v_max, omega_max)
    assert 15 * (1 - 1e-9) <= c.T <= k * 15 * (1 + 1e-6)
    if k == 1.0:  # nothing to slow down: the original clock
        np.testing.assert_allclose(c.tau, c.t, rtol=1e-5)  # two trapezoid rules: O(1/n^2)
