"""The exercise modules' own computations against the reference and independent routes.

Each exercise computes its named mistakes (and, for the by-hand questions, the right answers)
in numpy, in the module that defines them; without a mistake those computations must be the
reference's. Where the grader builds its expected values from reference pieces (the closed
loop of exercise 6, scipy's spline in exercise 5), they are checked against the reference's
own functions. And the notebooks' given code, which students build on, is the reference's.
"""

import json
from pathlib import Path

import nbformat
import numpy as np
import pytest

import trajgen as tg
from autograder.exercises import EXERCISES, ex4, ex5, ex6
from autograder.running.grade import hidden_cases
from autograder.sandbox import Limits

ROOT = Path(__file__).resolve().parents[1]
RNG = np.random.default_rng(20260)


def _given(key: str) -> dict:
    """Run the notebook's given cells (those before the first question) and return them."""
    nb = nbformat.read(ROOT / "solutions" / EXERCISES[key].filename, as_version=4)
    ns: dict = {}
    for cell in nb.cells:
        if cell.cell_type == "markdown" and cell.source.startswith("## Question"):
            break
        if cell.cell_type == "code" and "your_numbers" not in cell.source:
            exec(cell.source, ns)
    return ns


# --- Exercise 4 -------------------------------------------------------------------------------


def test_exercise_4s_computations_without_a_mistake_are_the_references():
    for _ in range(20):
        t = np.sort(RNG.uniform(0, 5, 12))
        x, y, th = RNG.normal(size=(3, 12))
        np.testing.assert_allclose(ex4.slip(x, y, th, t), tg.side_slip(x, y, th, t), rtol=1e-12)
        V, omega = RNG.uniform(0.05, 2, 9), np.where(RNG.random(9) < 0.3, 0, RNG.normal(size=9))
        for mine, ref in zip(
            ex4.rescale(V, omega, 0.6, 0.8), tg.pointwise_speed(V, omega, 0.6, 0.8)
        ):
            np.testing.assert_allclose(mine, ref, rtol=1e-12)
        s = np.cumsum(RNG.uniform(0.1, 1, 9))
        np.testing.assert_allclose(ex4.clock(s, V), tg.arc_length_clock(s, V), rtol=1e-12)


def test_the_homework_is_exercise_4s_first_public_case_with_the_lessons_numbers():
    data = json.loads((ROOT / "autograder" / "data" / "public_cases.json").read_text())
    L, T_slow, T_uniform = data["questions"]["4.5"]["cases"][0]["expected"]
    assert (round(L, 3), round(T_slow, 2), round(T_uniform, 2)) == (8.494, 20.11, 27.04)
    homework = tg.plan_unicycle((0, 0, -np.pi / 2, 0.5), (5, 5, -np.pi / 2, 0.5), 15.0)
    given = _given("ex4")
    # Coefficients of order 1 from a solve: a zero one is a residue that differs by CPU.
    zero = 1e-12 * np.abs([homework.ax, homework.ay]).max()
    np.testing.assert_allclose(given["ax_hw"], homework.ax, atol=zero)
    np.testing.assert_allclose(given["ay_hw"], homework.ay, atol=zero)
    np.testing.assert_allclose([ex4.HW_AX, ex4.HW_AY], [homework.ax, homework.ay], atol=zero)


# --- Exercise 5 -------------------------------------------------------------------------------


@pytest.mark.parametrize("r", [2, 3, 4])
def test_exercise_5s_computations_without_a_mistake_are_the_references(r):
    for _ in range(5):
        N = int(RNG.integers(1, 5))
        w, h = RNG.normal(size=N + 1), RNG.uniform(0.3, 3, N)
        A, b = ex5.constraint_rows(w, h, r)
        A_ref, b_ref = tg.min_derivative_constraints(w, h, r)
        np.testing.assert_allclose(A, A_ref, rtol=1e-12)
        np.testing.assert_allclose(b, b_ref, rtol=1e-12)
        n = int(RNG.integers(r, 2 * r + 3))
        T = float(RNG.uniform(0.5, 3))
        np.testing.assert_allclose(
            ex5.cost_entries(T, r, n), tg.derivative_cost_matrix(T, r, n), rtol=1e-12
        )
        # scipy's clamped spline of degree 2r - 1, read as local coefficients, is the optimum.
        pp = tg.min_derivative_trajectory(w, h, order=r)
        spline = ex5._spline_coefficients(w, h, r)
        np.testing.assert_allclose(spline, pp.coeffs[:, :, 0], atol=1e-8 * np.abs(spline).max())


def test_the_given_derivative_row_is_the_references():
    given = _given("ex5")
    for n, t, k in [(4, 2.0, 1), (8, 1.5, 4), (6, 0.0, 2), (3, 2.0, 5)]:
        np.testing.assert_allclose(
            given["derivative_row"](n, t, k), tg.polynomial.derivative_row(n, t, k)
        )


# --- Exercise 6 -------------------------------------------------------------------------------


def test_exercise_6s_computations_without_a_mistake_are_the_references():
    for _ in range(20):
        ref = np.concatenate([RNG.normal(size=3) * 2, RNG.uniform(0.1, 2, 1), RNG.normal(size=1)])
        poses = RNG.normal(size=(4, 3)) * 2
        gains = RNG.uniform(0.5, 8, 3)
        errors, commands = ex6.law(ref, poses, gains)
        np.testing.assert_allclose(errors, tg.tracking_errors(ref, poses), atol=1e-12)
        np.testing.assert_allclose(commands, tg.tracking_law(ref, poses, *gains), atol=1e-12)
        goal = (*RNG.normal(size=3), float(RNG.uniform(0.2, 1)))
        T = float(RNG.uniform(3, 15))
        t = float(RNG.choice([RNG.uniform(0, T - 1), RNG.uniform(T - 1, T)]))
        horizon, target = ex6.horizon_and_target(goal, t, T)
        plan = tg.replan(poses[0], 0.7, goal, T - t)
        np.testing.assert_allclose(
            ex6.flat_cubics((*poses[0], 0.7), target, horizon), [plan.ax, plan.ay], atol=1e-12
        )


def test_the_graders_closed_loop_is_the_references_tracker_and_open_loop():
    """Exercise 6 runs all seeds at once from reference pieces; seed by seed, that is
    simulate_unicycle with TrackingController (and with open_loop)."""
    start, goal, T = ex6.START, ex6.GOAL, ex6.T_HW
    plan = tg.plan_unicycle(start, goal, T)
    seeds = [0, 7, 123456]
    for dt in (0.1, 0.5):
        closed = ex6.closed_loop_reference(start, goal, T, dt, seeds)
        opened = ex6.closed_loop_reference(start, goal, T, dt, seeds, closed=False)
        for k, seed in enumerate(seeds):
            push = tg.Disturbance(ex6.SIGMA, ex6.SIGMA, seed, ex6.WIND)
            tracked = tg.simulate_unicycle(start[:3], tg.TrackingController(plan), T, dt, push)
            replayed = tg.simulate_unicycle(start[:3], tg.open_loop(plan), T, dt, push)
            np.testing.assert_allclose(closed[k], tracked.poses, atol=1e-9)
            np.testing.assert_allclose(opened[k], replayed.poses, atol=1e-9)


def test_the_hidden_seeds_are_ones_where_the_chapters_claim_holds_with_room_to_spare():
    q = EXERCISES["ex6"].question("6.4")
    for seed in range(3):
        for case in hidden_cases(EXERCISES["ex6"], seed)["6.4"]:
            start, goal, T, dt, seeds = case.args
            tracked = ex6.final_errors(ex6.closed_loop_reference(*case.args), goal)
            drifted = ex6.final_errors(ex6.closed_loop_reference(*case.args, closed=False), goal)
            assert np.all(tracked <= 0.12) and np.all(drifted >= 0.3)
            assert len(set(seeds)) == len(seeds) == 5 and min(seeds) >= 10  # not the chapter's
            ok, message = q.properties[0].check(case, q.expected(case)[0])
            assert ok and message.startswith("every seed within 0.15 m")


def test_the_given_robot_and_pushes_are_the_references():
    given = _given("ex6")
    for seed in (0, 5):
        np.testing.assert_array_equal(
            given["pushes"](seed, 150, 0.1),
            tg.Disturbance(ex6.SIGMA, ex6.SIGMA, seed, ex6.WIND).pushes(150, 0.1),
        )
    assert (given["SIGMA_XY"], given["SIGMA_THETA"], given["WIND"]) == (0.05, 0.05, ex6.WIND)
    assert given["GAINS"] == ex6.GAINS and given["MIN_HORIZON"] == ex6.MIN_HORIZON
    poses = RNG.normal(size=(5, 3))
    V, omega = RNG.uniform(0, 1, 5), np.array([0.0, 1e-9, 0.5, -2.0, 3.0])
    stepped = given["unicycle_step"](poses, V, omega, 0.3)
    for k in range(5):
        np.testing.assert_allclose(stepped[k], tg.unicycle_step(poses[k], V[k], omega[k], 0.3))
    plan = tg.plan_unicycle(ex6.START, ex6.GOAL, ex6.T_HW)
    ax, ay = given["flat_plan"](ex6.START, ex6.GOAL, ex6.T_HW)
    np.testing.assert_allclose(given["reference_state"](ax, ay, 4.2), tg.reference_at(plan, 4.2))


def test_the_closed_loop_question_states_the_graders_time_limit():
    nb = nbformat.read(ROOT / "solutions" / EXERCISES["ex6"].filename, as_version=4)
    text = next(c.source for c in nb.cells if c.source.startswith("## Question 6.4"))
    assert f"allows {Limits().case:g} s per call" in text
    assert "five seeds at once" in text
    assert all(len(c.args[4]) == 5 for c in hidden_cases(EXERCISES["ex6"], 0)["6.4"])
