"""Time scaling: timing laws, retiming, and the stretch that meets both limits."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from trajgen import (
    check_limits,
    min_duration_for_speed,
    plan_unicycle,
    poly_eval,
    required_stretch,
    retime,
    retime_coeffs,
    straight_line_peak_speed,
    timing_law,
    timing_law_peaks,
)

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
    ],
)
def test_errors_name_the_argument(call, exc, match):
    with pytest.raises(exc, match=match):
        call()
