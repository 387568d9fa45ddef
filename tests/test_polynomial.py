"""Boundary-value fits: the lesson's numbers, properties, and independent cross-checks."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import BPoly, CubicHermiteSpline

import trajgen.optimization
from trajgen import (
    boundary_coeffs,
    boundary_matrix,
    cubic_coeffs,
    derivative_cost_matrix,
    poly_deriv,
    poly_eval,
    quintic_coeffs,
    snap_cost_matrix,
)

finite = st.floats(-10, 10, allow_nan=False)
horizon = st.floats(0.1, 20, allow_nan=False)


def test_lesson_cubic():
    a = cubic_coeffs(0, 1, 4, 0, T=2)
    np.testing.assert_allclose(a, [0, 1, 2, -0.75], atol=1e-12)
    np.testing.assert_allclose(poly_eval(a, [0, 2], derivative=2), [4, -5], atol=1e-12)


def test_lesson_matrix_for_T_2():
    np.testing.assert_array_equal(
        boundary_matrix(2, 2, 2.0), [[1, 0, 0, 0], [0, 1, 0, 0], [1, 2, 4, 8], [0, 1, 4, 12]]
    )


def test_lesson_quintic():
    np.testing.assert_allclose(
        quintic_coeffs(0, 0, 0, 1, 0, 0, 1), [0, 0, 0, 10, -15, 6], atol=1e-9
    )


@settings(max_examples=60, deadline=None)
@given(finite, finite, finite, finite, horizon)
def test_cubic_meets_its_boundary_conditions_and_matches_scipy_hermite(x0, v0, xf, vf, T):
    a = cubic_coeffs(x0, v0, xf, vf, T)
    scale = 1 + abs(x0) + abs(xf) + T * (abs(v0) + abs(vf))
    np.testing.assert_allclose(poly_eval(a, [0, T]), [x0, xf], atol=1e-9 * scale)
    np.testing.assert_allclose(poly_eval(a, [0, T], 1), [v0, vf], atol=1e-9 * scale)
    t = np.linspace(0, T, 17)
    ref = CubicHermiteSpline([0, T], [x0, xf], [v0, vf])
    np.testing.assert_allclose(poly_eval(a, t), ref(t), atol=1e-9 * scale)


@settings(max_examples=60, deadline=None)
@given(st.lists(finite, min_size=6, max_size=6), horizon)
def test_quintic_matches_bernstein_from_derivatives(bc, T):
    q = quintic_coeffs(*bc[:3], *bc[3:], T)
    ref = BPoly.from_derivatives([0, T], [bc[:3], bc[3:]])
    t = np.linspace(0, T, 11)
    scale = 1 + sum(abs(b) for b in bc) * (1 + T) ** 2
    np.testing.assert_allclose(poly_eval(q, t), ref(t), atol=1e-8 * scale)


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 4), st.integers(1, 4), st.data())
def test_any_order_meets_every_condition(m, p, data):
    T = data.draw(st.floats(0.5, 5))
    start = data.draw(st.lists(finite, min_size=m, max_size=m))
    end = data.draw(st.lists(finite, min_size=p, max_size=p))
    c = boundary_coeffs(start, end, T)
    assert c.shape == (m + p,)
    for k in range(m):
        assert poly_eval(c, 0.0, k) == pytest.approx(start[k], abs=1e-7 * (1 + abs(start[k])))
    for k in range(p):
        assert poly_eval(c, T, k) == pytest.approx(end[k], rel=1e-7, abs=1e-6)


def test_several_coordinates_at_once_equal_one_at_a_time():
    start, end = [[0, 0], [0, -0.5]], [[5, 5], [0, -0.5]]
    both = boundary_coeffs(start, end, 15)
    # Two solves of one system: equal up to rounding, and a zero coefficient up to residue.
    np.testing.assert_allclose(both[:, 0], cubic_coeffs(0, 0, 5, 0, 15), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(
        both[:, 1], cubic_coeffs(0, -0.5, 5, -0.5, 15), rtol=1e-12, atol=1e-12
    )
    t = np.array([0.0, 7.5])
    assert poly_eval(both, t).shape == (2, 2)


def test_derivative_agrees_with_numpy_polynomial():
    a = np.array([1.0, -2.0, 0.5, 3.0, -1.0])
    for k in range(6):
        ref = np.polynomial.Polynomial(a).deriv(k).coef if k < 5 else [0.0]
        np.testing.assert_allclose(poly_deriv(a, k), ref)
        assert poly_eval(a, 1.3, k) == pytest.approx(np.polynomial.Polynomial(a).deriv(k)(1.3))


@pytest.mark.parametrize(
    "call, exc, match",
    [
        (lambda: cubic_coeffs(0, 1, 4, 0, -1.0), ValueError, r"`T` must be positive; got -1\.0"),
        (lambda: cubic_coeffs(0, 1, 4, 0, 0), ValueError, r"`T` must be positive; got 0\.0"),
        (lambda: cubic_coeffs(0, 1, 4, 0, float("nan")), ValueError, r"`T` must be finite"),
        (lambda: cubic_coeffs(0, 1, 4, 0, "2"), TypeError, r"`T` must be a real number; got str"),
        (lambda: cubic_coeffs(np.nan, 1, 4, 0, 2), ValueError, r"`start` must contain only finite"),
        (lambda: quintic_coeffs(0, 0, 0, 1, np.inf, 0, 1), ValueError, r"`end` must contain only"),
        (lambda: boundary_coeffs([], [1], 1), ValueError, r"`start` must be a non-empty list"),
        (lambda: boundary_coeffs([[0, 1]], [1], 1), ValueError, r"same number of coordinates"),
        (lambda: boundary_coeffs("ab", [1], 1), TypeError, r"`start` must be an array of numbers"),
        (lambda: poly_deriv([1, 2], -1), ValueError, r"`order` must be >= 0; got -1"),
    ],
)
def test_errors_name_the_argument(call, exc, match):
    with pytest.raises(exc, match=match):
        call()


def test_snap_cost_matrix_is_the_old_name_of_derivative_cost_matrix():
    assert snap_cost_matrix is derivative_cost_matrix is trajgen.optimization.snap_cost_matrix
    assert trajgen.optimization.derivative_cost_matrix is derivative_cost_matrix


@pytest.mark.parametrize("order", [2, 3, 4])
def test_derivative_cost_matrix_integrates_every_order(order):
    """a^T Q a against numpy's polynomial algebra: differentiate, square, integrate exactly."""
    rng = np.random.default_rng(order)
    n, T = 2 * order, 1.7
    a = rng.normal(size=n)
    c = np.polynomial.Polynomial(a).deriv(order)
    want = (c * c).integ()(T)  # exact integral of the squared derivative
    assert a @ derivative_cost_matrix(T, order, n) @ a == pytest.approx(want, rel=1e-12)
