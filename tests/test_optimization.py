"""Minimum-derivative trajectories and the direct-method NLP.

The minimum-derivative solution is checked against an independent implementation (scipy's
clamped interpolating spline of degree 2r-1), against the dense KKT version, against its own
defining conditions, and against perturbed feasible alternatives.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.interpolate import make_interp_spline

from trajgen import (
    DirectSolution,
    PiecewisePolynomial,
    direct_min_effort,
    effort_cost,
    kkt_solve,
    min_derivative_constraints,
    min_derivative_cost,
    min_derivative_trajectory,
    snap_cost_matrix,
)
from trajgen.polynomial import poly_eval

orders = st.sampled_from([2, 3, 4])


@st.composite
def problems(draw, max_segments=12):
    """Random waypoints (N+1, d) and durations (N,)."""
    n = draw(st.integers(1, max_segments))
    d = draw(st.integers(1, 3))
    w = draw(
        st.lists(
            st.lists(st.floats(-10, 10, allow_nan=False), min_size=d, max_size=d),
            min_size=n + 1,
            max_size=n + 1,
        )
    )
    h = draw(st.lists(st.floats(0.2, 5.0), min_size=n, max_size=n))
    return np.array(w), np.array(h)


def scipy_oracle(w, h, r):
    knots = np.concatenate([[0.0], np.cumsum(h)])
    bc = [(k, np.zeros(w.shape[1])) for k in range(1, r)]
    return make_interp_spline(knots, w, k=2 * r - 1, bc_type=(bc, bc))


def rel_close(got, want, rtol, floor=1e-300):
    """``|got - want| <= rtol * max(|want|), with the scale kept above ``floor``."""
    scale = max(np.abs(want).max(), floor)
    np.testing.assert_allclose(got, want, rtol=0, atol=rtol * scale)


def natural_scale(w, h, k):
    """The size of a k-th derivative of the data: max |w| / min(h)^k."""
    return (np.abs(w).max() + 1e-12) / h.min() ** k


# ------------------------------------------------------------------ the independent oracle


@settings(max_examples=80, deadline=None)
@given(problems(), orders)
def test_banded_matches_scipy_clamped_spline(problem, r):
    w, h = problem
    pp = min_derivative_trajectory(w, h, order=r)
    sp = scipy_oracle(w, h, r)
    t = np.linspace(0, pp.T, 301)
    for k in range(2 * r - 1):  # values and every continuous derivative
        rel_close(pp(t, k), sp(t, nu=k), 1e-8, natural_scale(w, h, k))


@settings(max_examples=40, deadline=None)
@given(problems(max_segments=8), orders)
def test_dense_and_banded_agree(problem, r):
    w, h = problem
    banded = min_derivative_trajectory(w, h, order=r)
    dense = min_derivative_trajectory(w, h, order=r, method="dense")
    t = np.linspace(0, banded.T, 201)
    for k in range(r + 1):
        rel_close(dense(t, k), banded(t, k), 1e-8, natural_scale(w, h, k))
    assert dense.cost() == pytest.approx(banded.cost(), rel=1e-7)


def test_large_problem_runs_and_matches_scipy():
    rng = np.random.default_rng(7)
    n = 20_000
    w, h = rng.normal(size=(n + 1, 2)), rng.uniform(0.1, 2.0, n)
    pp = min_derivative_trajectory(w, h, order=4)
    assert pp.coeffs.shape == (n, 8, 2)
    t = rng.uniform(0, pp.T, 5000)
    rel_close(pp(t), scipy_oracle(w, h, 4)(t), 1e-8)


# ------------------------------------------------------------------ the defining conditions


@settings(max_examples=40, deadline=None)
@given(problems(), orders)
def test_waypoints_end_conditions_and_continuity(problem, r):
    w, h = problem
    pp = min_derivative_trajectory(w, h, order=r)
    scale = 1 + np.abs(w).max()
    # Waypoints, from both sides of every knot.
    np.testing.assert_allclose(pp(pp.breaks), w, atol=1e-9 * scale)
    ends = np.array([poly_eval(c, hi) for c, hi in zip(pp.coeffs, h)])
    np.testing.assert_allclose(ends, w[1:], atol=1e-9 * scale)
    # At rest at both ends: derivatives 1..r-1 vanish.
    for k in range(1, r):
        d_scale = scale / min(h) ** k
        np.testing.assert_allclose(pp(0.0, k), 0, atol=1e-9 * d_scale)
        np.testing.assert_allclose(pp(pp.T, k), 0, atol=1e-9 * d_scale)
    # Continuity of derivatives 0..2r-2 at interior knots.
    for k in range(2 * r - 1):
        left = np.array([poly_eval(c, hi, k) for c, hi in zip(pp.coeffs[:-1], h[:-1])])
        right = np.array([poly_eval(c, 0.0, k) for c in pp.coeffs[1:]])
        if len(left):
            np.testing.assert_allclose(left, right, atol=1e-8 * scale / min(h) ** k)


def test_derivative_2r_minus_1_jumps_so_the_degree_is_not_higher_than_needed():
    w = np.array([[0.0], [1.0], [-1.0], [2.0]])
    h = np.array([1.0, 1.5, 0.7])
    for r in (2, 3, 4):
        pp = min_derivative_trajectory(w, h, order=r)
        assert pp.coeffs.shape == (3, 2 * r, 1)
        k = 2 * r - 1
        left = np.array([poly_eval(c, hi, k) for c, hi in zip(pp.coeffs[:-1], h[:-1])])
        right = np.array([poly_eval(c, 0.0, k) for c in pp.coeffs[1:]])
        assert np.abs(left - right).max() > 1e-3


def test_single_segment_minimum_snap_is_the_rest_to_rest_septic():
    # One segment 0 -> 1 in T = 1 at rest to third order: 35 u^4 - 84 u^5 + 70 u^6 - 20 u^7.
    pp = min_derivative_trajectory([0.0, 1.0], [1.0], order=4)
    np.testing.assert_allclose(pp.coeffs[0, :, 0], [0, 0, 0, 0, 35, -84, 70, -20], atol=1e-10)


# ------------------------------------------------------------------ optimality and the cost


def bump_coeffs(h, r, n_coef):
    """Local-time coefficients of (u (1 - u))^r, u = tau / h: zero with r-1 derivatives at ends."""
    c = np.polynomial.polynomial.polypow([0.0, 1.0, -1.0], r)  # in u
    out = np.zeros(n_coef)
    out[: len(c)] = c / h ** np.arange(len(c))
    return out


@settings(max_examples=30, deadline=None)
@given(problems(max_segments=6), orders, st.integers(0, 2**32 - 1))
def test_cost_is_lower_than_perturbed_feasible_alternatives(problem, r, seed):
    w, h = problem
    pp = min_derivative_trajectory(w, h, order=r)
    rng = np.random.default_rng(seed)
    n_coef = 2 * r + 1  # room for the degree-2r bump
    base = np.zeros((len(h), n_coef, w.shape[1]))
    base[:, : 2 * r] = pp.coeffs
    bumps = np.array([bump_coeffs(hi, r, n_coef) for hi in h])[:, :, None]
    for _ in range(5):
        eps = rng.normal(size=(len(h), 1, w.shape[1])) * (1 + np.abs(w).max())
        other = PiecewisePolynomial(pp.breaks, base + eps * bumps, order=r)
        # Still feasible: through the waypoints, at rest at the ends.
        np.testing.assert_allclose(other(pp.breaks), w, atol=1e-8 * (1 + np.abs(w).max()))
        assert other.cost() > pp.cost()


@settings(max_examples=30, deadline=None)
@given(problems(max_segments=4), orders)
def test_cost_equals_the_integral_of_the_squared_derivative(problem, r):
    w, h = problem
    pp = min_derivative_trajectory(w, h, order=r)
    numeric = 0.0
    for a, b in zip(pp.breaks[:-1], pp.breaks[1:]):
        mid = 0.5 * (a + b)
        seg = np.searchsorted(pp.breaks, mid, side="right") - 1
        c = pp.coeffs[seg]
        numeric += quad(
            lambda t, c=c, t0=pp.breaks[seg]: float(np.sum(poly_eval(c, t - t0, r) ** 2)),
            a,
            b,
            epsabs=0,
            epsrel=1e-12,
        )[0]
    assert pp.cost() == pytest.approx(numeric, rel=1e-8)


def test_snap_cost_matrix_integrates_the_squared_derivative():
    rng = np.random.default_rng(3)
    for r in (2, 3, 4):
        for T in (0.3, 1.0, 2.5):
            a = rng.normal(size=2 * r)
            Q = snap_cost_matrix(T, r, 2 * r)
            numeric = quad(lambda t, a=a, r=r: poly_eval(a, t, r) ** 2, 0, T, epsrel=1e-12)[0]
            assert a @ Q @ a == pytest.approx(numeric, rel=1e-9)
            np.testing.assert_allclose(Q, Q.T)
            assert np.linalg.matrix_rank(Q) == r


def test_snap_cost_matrix_lesson_form_for_minimum_acceleration():
    # x = a0 + a1 t + a2 t^2 + a3 t^3: xdd = 2 a2 + 6 a3 t,
    # so Q[2:, 2:] = [[4T, 6T^2], [6T^2, 12T^3]].
    T = 2.0
    np.testing.assert_allclose(
        snap_cost_matrix(T, 2, 4)[2:, 2:], [[4 * T, 6 * T**2], [6 * T**2, 12 * T**3]]
    )
    assert not snap_cost_matrix(T, 2, 4)[:2].any()


def test_kkt_solve_small_qp():
    # min x^2 + y^2 subject to x + y = 1 has its minimum at (1/2, 1/2).
    a = kkt_solve(np.eye(2), [[1.0, 1.0]], [1.0])
    np.testing.assert_allclose(a, [0.5, 0.5])
    # Two right-hand sides at once.
    a2 = kkt_solve(np.eye(2), [[1.0, 1.0]], [[1.0, -2.0]])
    np.testing.assert_allclose(a2, [[0.5, -1.0], [0.5, -1.0]])


# ------------------------------------------------------------------ evaluation and shapes


def test_call_shapes():
    pp = min_derivative_trajectory(
        np.zeros((4, 3)) + [[0, 0, 0], [1, 2, 3], [0, 1, 0], [2, 2, 2]], [1, 1, 1]
    )
    assert pp(np.linspace(0, 3, 7)).shape == (7, 3)
    assert pp(1.5).shape == (3,)
    assert pp(1.5, derivative=2).shape == (3,)
    assert pp.T == 3.0
    np.testing.assert_array_equal(pp.breaks, [0, 1, 2, 3])
    flat = min_derivative_trajectory([0.0, 1.0, 3.0], [1.0, 2.0], order=3)
    assert flat(np.linspace(0, 3, 5)).shape == (5,)
    assert flat(3.0) == pytest.approx(3.0)


def test_knot_belongs_to_the_segment_starting_there():
    pp = min_derivative_trajectory([[0.0], [1.0], [5.0]], [1.0, 1.0], order=2)
    # Same value from both sides; the jerk (not continuous) is the right segment's.
    assert pp(1.0, 3)[0] == pytest.approx(poly_eval(pp.coeffs[1], 0.0, 3)[0])


# ------------------------------------------------------------------ validation


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        ({"order": 5}, ValueError, r"`order` must be one of \[2, 3, 4\]; got 5"),
        ({"order": 1}, ValueError, r"`order` must be one of \[2, 3, 4\]; got 1"),
        ({"order": 4.0}, TypeError, r"`order` must be an integer; got float 4.0"),
        ({"order": True}, TypeError, r"`order` must be an integer; got bool True"),
        ({"method": "qr"}, ValueError, r"`method` must be one of \['banded', 'dense'\]; got 'qr'"),
        (
            {"durations": [1.0, -2.0]},
            ValueError,
            r"`durations` must all be positive; got -2.0 at index 1",
        ),
        (
            {"durations": [0.0, 1.0]},
            ValueError,
            r"`durations` must all be positive; got 0.0 at index 0",
        ),
        (
            {"durations": [1.0]},
            ValueError,
            r"`durations` must have one entry per segment, 2 for 3 waypoints; got 1",
        ),
        ({"durations": [1.0, np.inf]}, ValueError, r"`durations` must contain only finite numbers"),
        (
            {"durations": [[1.0, 1.0]]},
            ValueError,
            r"`durations` must be 1-dimensional; got shape \(1, 2\)",
        ),
        (
            {"waypoints": [[0.0, np.nan], [1, 1], [2, 2]]},
            ValueError,
            r"`waypoints` must contain only finite",
        ),
        (
            {"waypoints": [[0.0, 0.0]]},
            ValueError,
            r"`waypoints` must have shape \(N \+ 1, d\) with N >= 1; got shape \(1, 2\)",
        ),
        (
            {"waypoints": np.zeros((3, 2, 2))},
            ValueError,
            r"`waypoints` must have shape \(N \+ 1, d\) with N >= 1; got shape \(3, 2, 2\)",
        ),
        ({"waypoints": "abc"}, TypeError, r"`waypoints` must be an array of numbers; got 'abc'"),
    ],
)
def test_min_derivative_rejects_bad_input(kwargs, exc, match):
    args = {"waypoints": [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]], "durations": [1.0, 1.0]}
    args.update(kwargs)
    with pytest.raises(exc, match=match):
        min_derivative_trajectory(**args)


def test_evaluation_rejects_bad_input():
    pp = min_derivative_trajectory([[0.0], [1.0]], [2.0])
    with pytest.raises(ValueError, match=r"`t` must lie in \[0, T\] = \[0, 2\]; got -1..1"):
        pp([-1.0, 1.0])
    with pytest.raises(ValueError, match=r"`t` must contain only finite numbers"):
        pp(np.nan)
    with pytest.raises(ValueError, match=r"`derivative` must be >= 0; got -1"):
        pp(1.0, derivative=-1)
    with pytest.raises(TypeError, match=r"`derivative` must be an integer; got float 1.5"):
        pp(1.0, derivative=1.5)
    with pytest.raises(
        ValueError, match=r"`order` must be given for a trajectory built without one"
    ):
        PiecewisePolynomial([0.0, 1.0], np.zeros((1, 4, 1))).cost()
    with pytest.raises(
        ValueError, match=r"`breaks` must start at 0 and increase; got \[0.0, 0.0\]"
    ):
        PiecewisePolynomial([0.0, 0.0], np.zeros((1, 4, 1)))
    with pytest.raises(ValueError, match=r"`coeffs` must have shape \(1, n, d\) for 2 breaks"):
        PiecewisePolynomial([0.0, 1.0], np.zeros((2, 4, 1)))


def test_helpers_reject_bad_input():
    with pytest.raises(ValueError, match=r"`T` must be positive; got -1.0"):
        snap_cost_matrix(-1.0, 4, 8)
    with pytest.raises(ValueError, match=r"`order` must be one of \[2, 3, 4\]; got 7"):
        snap_cost_matrix(1.0, 7, 8)
    with pytest.raises(ValueError, match=r"`n_coeffs` must be a positive integer; got 0"):
        snap_cost_matrix(1.0, 4, 0)
    with pytest.raises(ValueError, match=r"`Q` must be square; got shape \(2, 3\)"):
        kkt_solve(np.zeros((2, 3)), np.zeros((1, 3)), [0.0])
    with pytest.raises(
        ValueError, match=r"`A` must have 2 columns to match `Q`; got shape \(1, 3\)"
    ):
        kkt_solve(np.eye(2), np.zeros((1, 3)), [0.0])
    with pytest.raises(ValueError, match=r"`b` must have 1 rows to match `A`; got shape \(2,\)"):
        kkt_solve(np.eye(2), np.ones((1, 2)), [0.0, 1.0])


# ------------------------------------------------------------------ the direct method


def euler_rollout(start, inputs, dt):
    """Forward-Euler states from inputs: a feasible point of the NLP by construction."""
    X = [np.asarray(start, float)]
    for V, om in inputs:
        x, y, th = X[-1]
        X.append(np.array([x + dt * V * np.cos(th), y + dt * V * np.sin(th), th + dt * om]))
    return np.array(X)


@pytest.fixture(scope="module")
def hand_made():
    """A feasible, deliberately uneven trajectory: fast and turning, then slow and straighter."""
    N, T = 30, 6.0
    dt = T / N
    U = np.array([[0.8, 0.5]] * 15 + [[0.3, -0.1]] * 15)
    X = euler_rollout([0.0, 0.0, 0.0], U, dt)
    return N, T, U, X


@pytest.fixture(scope="module")
def solved(hand_made):
    N, T, U, X = hand_made
    return direct_min_effort(X[0], X[-1], T, N=N, v_max=1.0, omega_max=1.0)


def test_nlp_satisfies_dynamics_boundaries_and_bounds(hand_made, solved):
    N, T, U, X = hand_made
    s = solved
    assert isinstance(s, DirectSolution) and s.success, s.message
    assert s.states.shape == (N + 1, 3) and s.inputs.shape == (N, 2) and s.t.shape == (N + 1,)
    assert s.dt == pytest.approx(T / N)
    np.testing.assert_allclose(euler_rollout(s.states[0], s.inputs, s.dt), s.states, atol=1e-7)
    assert np.abs(s.residual()).max() < 1e-8
    np.testing.assert_allclose(s.states[0], X[0], atol=1e-9)
    np.testing.assert_allclose(s.states[-1], X[-1], atol=1e-8)
    assert np.all(np.abs(s.inputs[:, 0]) <= 1.0 + 1e-9)
    assert np.all(np.abs(s.inputs[:, 1]) <= 1.0 + 1e-9)
    assert s.cost == pytest.approx(effort_cost(s.inputs, s.dt))


def test_nlp_beats_a_feasible_hand_made_trajectory(hand_made, solved):
    N, T, U, X = hand_made
    hand = effort_cost(U, T / N)
    assert solved.cost < 0.95 * hand


def test_nlp_reverses_when_the_goal_is_behind():
    s = direct_min_effort([0, 0, 0], [-1, 0, 0], 6.0)
    assert s.success
    np.testing.assert_allclose(s.inputs[:, 0], -1 / 6, atol=1e-6)  # backing up beats turning


def test_nlp_is_no_worse_than_constant_inputs_that_reach_the_goal():
    N, T = 30, 5.0
    U = np.array([[0.5, 0.3]] * N)
    X = euler_rollout([1.0, -1.0, 0.4], U, T / N)
    s = direct_min_effort(X[0], X[-1], T, N=N, v_max=1.0, omega_max=1.0)
    assert s.success
    assert s.cost <= effort_cost(U, T / N) + 1e-9


def test_speed_bound_binds_when_the_free_optimum_exceeds_it():
    args = ([0, 0, 0], [0, 2, np.pi], 6.0)  # a U-turn: slow at the ends, fast in the middle
    free = direct_min_effort(*args, N=30, v_max=10.0, omega_max=10.0)
    peak = np.abs(free.inputs[:, 0]).max()
    capped = direct_min_effort(*args, N=30, v_max=0.8 * peak, omega_max=10.0)
    assert free.success and capped.success, capped.message
    assert np.abs(capped.inputs[:, 0]).max() == pytest.approx(0.8 * peak, rel=1e-6)
    assert capped.cost > free.cost
    assert np.abs(capped.residual()).max() < 1e-8


def test_turn_rate_weight_trades_turning_for_speed():
    args = ([0, 0, 0], [0, 2, np.pi], 6.0)
    cheap = direct_min_effort(*args, w_omega=0.1)
    dear = direct_min_effort(*args, w_omega=10.0)
    assert cheap.success and dear.success
    assert np.sum(dear.inputs[:, 1] ** 2) < np.sum(cheap.inputs[:, 1] ** 2)
    assert np.sum(dear.inputs[:, 0] ** 2) > np.sum(cheap.inputs[:, 0] ** 2)


def test_goal_heading_is_taken_modulo_two_pi():
    a = direct_min_effort([0, 0, 0], [2, 1, 0.3], 5.0)
    b = direct_min_effort([0, 0, 0], [2, 1, 0.3 + 2 * np.pi], 5.0)
    assert a.cost == pytest.approx(b.cost, rel=1e-6)
    assert b.states[-1, 2] == pytest.approx(0.3)


@pytest.mark.parametrize(
    "kwargs, exc, match",
    [
        ({"T": 0.0}, ValueError, r"`T` must be positive; got 0.0"),
        ({"T": 1.0}, ValueError, r"`T` must be at least distance / v_max = 2.23607 s .*; got 1"),
        ({"N": 1}, ValueError, r"`N` must be >= 2; got 1"),
        ({"N": 10.0}, TypeError, r"`N` must be an integer; got float 10.0"),
        ({"v_max": -1.0}, ValueError, r"`v_max` must be positive; got -1.0"),
        ({"omega_max": np.inf}, ValueError, r"`omega_max` must be finite; got inf"),
        ({"w_V": -1.0}, ValueError, r"`w_V` must be >= 0; got -1.0"),
        ({"w_V": 0.0, "w_omega": 0.0}, ValueError, r"`w_V` and `w_omega` must not both be zero"),
        ({"start": [0, 0]}, ValueError, r"`start` must have shape \(3\); got shape \(2,\)"),
        ({"goal": [0, 0, np.nan]}, ValueError, r"`goal` must contain only finite numbers"),
        ({"maxiter": 0}, ValueError, r"`maxiter` must be >= 1; got 0"),
    ],
)
def test_direct_min_effort_rejects_bad_input(kwargs, exc, match):
    args = {"start": [0, 0, 0], "goal": [2, 1, 0], "T": 5.0}
    args.update(kwargs)
    with pytest.raises(exc, match=match):
        direct_min_effort(**args)


def test_effort_cost_rejects_bad_input():
    with pytest.raises(ValueError, match=r"`inputs` must have shape \(n, 2\); got shape \(3,\)"):
        effort_cost([1.0, 2.0, 3.0], 0.1)
    with pytest.raises(ValueError, match=r"`dt` must be positive; got 0.0"):
        effort_cost([[1.0, 2.0]], 0.0)


# ------------------------------------------------------------------ the QP's parts, as functions


@settings(max_examples=30, deadline=None)
@given(problems(max_segments=5), orders)
def test_the_qp_parts_hold_the_optimum_and_its_cost(problem, r):
    """The banded optimum meets the constraints, and a^T Q a is its cost."""
    w, h = problem
    A, b = min_derivative_constraints(w, h, r)
    N = len(h)
    assert A.shape == (N + 1 + (N - 1) * r + 2 * (r - 1), 2 * r * N)
    assert np.linalg.matrix_rank(A) == len(A)  # independent rows
    pp = min_derivative_trajectory(w, h, order=r)
    a = pp.coeffs.reshape(N * 2 * r, -1)
    rel_close(A @ a, b, 1e-9, np.abs(w).max() + 1e-12)
    Q = min_derivative_cost(h, r)
    assert np.einsum("id,ij,jd->", a, Q, a) == pytest.approx(pp.cost(), rel=1e-8, abs=1e-12)


def test_the_constraint_rows_follow_their_documented_order():
    """Two quintic segments (order 3) of 1 s and 2 s: waypoints, the end, the joint, rest."""
    A, b = min_derivative_constraints([0.0, 1.0, 3.0], [1.0, 2.0], 3)
    assert A.shape == (3 + 3 + 4, 12) and b.tolist() == [0, 1, 3] + [0] * 7
    a = np.arange(12.0)  # any coefficients: each row reads off what it says
    seg0, seg1 = a[:6], a[6:]
    expected = [
        poly_eval(seg0, 0.0),
        poly_eval(seg1, 0.0),
        poly_eval(seg1, 2.0),
        *[poly_eval(seg0, 1.0, k) - poly_eval(seg1, 0.0, k) for k in range(3)],
        poly_eval(seg0, 0.0, 1),
        poly_eval(seg1, 2.0, 1),
        poly_eval(seg0, 0.0, 2),
        poly_eval(seg1, 2.0, 2),
    ]
    np.testing.assert_allclose(A @ a, expected)
    with pytest.raises(ValueError, match=r"`waypoints` must have one row per knot, 3 for 2"):
        min_derivative_constraints([0.0, 1.0], [1.0, 2.0], 3)
    with pytest.raises(ValueError, match=r"`durations` must all be positive; got 0.0 at index 1"):
        min_derivative_cost([1.0, 0.0], 2)
