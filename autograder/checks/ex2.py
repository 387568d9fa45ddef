"""Exercise 2: the unicycle's flat map, the homework trajectory at t = 7.5, the whole pipeline."""

from __future__ import annotations

import math

import numpy as np

import trajgen as tg

from ..compare import Tol, as_array, fmt
from ..spec import Case, Exercise, FunctionQuestion, Item, Output, Property, ValueQuestion
from ._common import draw

#: The homework spec: (0, 0) -> (5, 5), V = 0.5 and theta = -pi/2 at both ends, T = 15 s.
HW_START = (0.0, 0.0, -math.pi / 2, 0.5)
HW_GOAL = (5.0, 5.0, -math.pi / 2, 0.5)
HW_T = 15.0
T_MID = 7.5


def homework():
    return tg.plan_unicycle(HW_START, HW_GOAL, HW_T)


# Reference versions of answers the pipeline may call (numpy only: they run in the kernel while
# question 2.3 is graded, in place of the student's own, see FunctionQuestion.isolate).
REF_FLAT_SRC = """
def flat_to_state_input(xd, yd, xdd, ydd):
    xd, yd, xdd, ydd = (np.asarray(v, dtype=float) for v in (xd, yd, xdd, ydd))
    V2 = xd * xd + yd * yd
    return np.arctan2(yd, xd), np.sqrt(V2), (xd * ydd - yd * xdd) / V2
"""
REF_CUBIC_SRC = """
def cubic_coeffs(x0, xdot0, xf, xdotf, T):
    M = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [1, T, T**2, T**3], [0, 1, 2 * T, 3 * T**2]],
                 dtype=float)
    return np.linalg.solve(M, np.array([x0, xdot0, xf, xdotf], dtype=float))
"""

ANGLE = Tol(rtol=0.0, atol=1e-9, angle=True)
TIGHT = Tol(rtol=1e-9, atol=1e-12)


def _slip_property(case, got):
    """V (cos theta, sin theta) must be the velocity (xd, yd): no sideways motion, V >= 0."""
    if not isinstance(got, list) or len(got) != 3:
        return False, "expected (theta, V, omega)"
    theta, problem = as_array(got[0])
    V, problem_v = as_array(got[1])
    if theta is None or V is None:
        return False, problem or problem_v
    xd, yd = np.asarray(case.args[0], float), np.asarray(case.args[1], float)
    if theta.shape != xd.shape or V.shape != xd.shape:
        return False, "theta and V must have the shape of the inputs"
    vx, vy = np.ravel(V * np.cos(theta)), np.ravel(V * np.sin(theta))
    xd, yd = np.ravel(xd), np.ravel(yd)
    err = np.hypot(vx - xd, vy - yd)
    bad = ~(err <= 1e-6 * (1 + np.hypot(xd, yd)))  # NaN counts as bad
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        return False, (
            f"V (cos theta, sin theta) = ({fmt(vx[i])}, {fmt(vy[i])}) but the velocity is "
            f"({fmt(xd[i])}, {fmt(yd[i])})"
        )
    return True, "the velocity points along the heading"


_QUADRANTS = [(1, 1), (-1, 1), (-1, -1), (1, -1)]


def _velocity(rng, quadrant):
    sx, sy = _QUADRANTS[quadrant % 4]
    return sx * draw(rng, 0.1, 2), sy * draw(rng, 0.1, 2)


def _hidden_flat(rng):
    cases = []
    for i in range(8):  # every quadrant, twice
        xd, yd = _velocity(rng, i)
        cases.append(Case(f"hidden {i + 1}", (xd, yd, draw(rng, -1, 1), draw(rng, -1, 1))))
    v = [_velocity(rng, q) for q in rng.permutation(4)]
    acc = [[draw(rng, -1, 1) for _ in v] for _ in range(2)]
    arrays = ([a for a, _ in v], [b for _, b in v], acc[0], acc[1])
    cases.append(Case("hidden arrays", arrays, array_args=(0, 1, 2, 3)))
    return cases


def _reference_pipeline(start, goal, T, t):
    s = tg.plan_unicycle(start, goal, T).evaluate(t)
    return s.x, s.y, s.theta, s.V, s.omega


def _pipeline_case(label, start, goal, T, n=9, n_fd=0):
    """Times: ``n`` evenly spaced in [0, T], then pairs t -/+ h around ``n_fd`` interior times (for
    finite-difference property checks on the student's own x(t), y(t))."""
    main = np.linspace(0.0, T, n)
    centers = sorted({round(k * (n - 1) / (n_fd + 1)) for k in range(1, n_fd + 1)})
    h = 1e-4 * T
    extra = [v for c in centers for v in (main[c] - h, main[c] + h)]
    t = [round(float(v), 12) for v in np.concatenate([main, extra])]
    meta = {"n_main": n, "centers": centers, "h": h}
    return Case(label, (list(start), list(goal), T, t), array_args=(3,), meta=meta)


def _hidden_pipeline(rng):
    cases = []
    while len(cases) < 4:
        start = (draw(rng, -5, 5), draw(rng, -5, 5), draw(rng, -3.1, 3.1, 3), draw(rng, 0.3, 1))
        goal = (draw(rng, -5, 5), draw(rng, -5, 5), draw(rng, -3.1, 3.1, 3), draw(rng, 0.3, 1))
        T = draw(rng, 5, 20, 1)
        if math.dist(start[:2], goal[:2]) < 2:
            continue
        # Stay well away from the flatness singularity (V = 0), where tolerances mean little.
        v = tg.plan_unicycle(start, goal, T).flat(np.linspace(0, T, 2001), 1)
        if np.hypot(v[:, 0], v[:, 1]).min() < 0.1:
            continue
        cases.append(_pipeline_case(f"hidden {len(cases) + 1}", start, goal, T, n=9, n_fd=3))
    return cases


def _pipeline_parts(case, got):
    if not isinstance(got, list) or len(got) != 5:
        return None, "expected (x, y, theta, V, omega)"
    n_t = len(case.args[3])
    parts = []
    for name, g in zip(("x", "y", "theta", "V", "omega"), got):
        arr, problem = as_array(g)
        if arr is None:
            return None, f"{name}: {problem}"
        if arr.shape != (n_t,):
            return None, f"{name} must have one value per time ({n_t}); got shape {arr.shape}"
        if not np.all(np.isfinite(arr)):
            return None, f"{name} contains values that are not finite"
        parts.append(arr)
    return parts, ""


def _boundary_pose_property(case, got):
    parts, problem = _pipeline_parts(case, got)
    if parts is None:
        return False, problem
    x, y, theta, V, _ = parts
    n = case.meta["n_main"]
    for label, i, pose in (("t = 0", 0, case.args[0]), ("t = T", n - 1, case.args[1])):
        have = (x[i], y[i], theta[i], V[i])
        for name, h, w in zip(("x", "y", "theta", "V"), have, pose):
            err = (
                abs((h - w + math.pi) % (2 * math.pi) - math.pi) if name == "theta" else abs(h - w)
            )
            if err > 1e-6 * (1 + abs(w)):
                return False, f"at {label}, {name} = {fmt(h)} but the pose asks for {fmt(w)}"
    return True, "pose and speed match at both ends"


def _finite_differences(case, parts):
    x, y, theta, V, _ = parts
    n, h = case.meta["n_main"], case.meta["h"]
    for j, c in enumerate(case.meta["centers"]):
        lo, hi = n + 2 * j, n + 2 * j + 1
        yield c, (x[hi] - x[lo]) / (2 * h), (y[hi] - y[lo]) / (2 * h), theta[c], V[c]


def _no_slip_property(case, got):
    parts, problem = _pipeline_parts(case, got)
    if parts is None:
        return False, problem
    for c, xd, yd, th, _ in _finite_differences(case, parts):
        r = xd * math.sin(th) - yd * math.cos(th)
        if abs(r) > 1e-5 * (1 + math.hypot(xd, yd)):
            t = case.args[3][c]
            return False, (
                f"at t = {fmt(t)} the sideways velocity xd sin(theta) - yd cos(theta) = {fmt(r)} "
                "(from your x(t), y(t) and theta), should be 0"
            )
    return True, "no sideways velocity along the path"


def _speed_property(case, got):
    parts, problem = _pipeline_parts(case, got)
    if parts is None:
        return False, problem
    for c, xd, yd, _, v in _finite_differences(case, parts):
        speed = math.hypot(xd, yd)
        if abs(v - speed) > 1e-5 * (1 + speed):
            return False, (
                f"at t = {fmt(case.args[3][c])} V = {fmt(v)} but your x(t), y(t) move at "
                f"{fmt(speed)}"
            )
    return True, "V is the speed of the path"


POS = Tol(rtol=1e-6, atol=1e-8)

EXERCISE = Exercise(
    key="ex2",
    title="Exercise 2: differential flatness of the unicycle",
    filename="ex2_flatness.ipynb",
    questions=(
        FunctionQuestion(
            qid="2.1",
            title="flat_to_state_input",
            points=3,
            name="flat_to_state_input",
            signature="flat_to_state_input(xd, yd, xdd, ydd)",
            outputs=(Output("theta", ANGLE), Output("V", TIGHT), Output("omega", TIGHT)),
            reference=tg.flat_to_state_input,
            public=(
                Case("homework, t = 7.5", (0.5, 0.75, 0.0, 0.0)),
                Case("homework, t = 0", (0.0, -0.5, 2 / 15, 1 / 3)),
                Case("moving left and down", (-1.0, -0.5, 0.2, -0.3)),
                Case(
                    "arrays, one point per quadrant",
                    (
                        [1.0, -1.0, -1.0, 1.0],
                        [1.0, 1.0, -1.0, -1.0],
                        [0.5, 0.5, 0.5, 0.5],
                        [0.0, 0.2, -0.2, 0.1],
                    ),
                    array_args=(0, 1, 2, 3),
                ),
            ),
            hidden=_hidden_flat,
            properties=(Property("velocity along the heading", _slip_property),),
        ),
        ValueQuestion(
            qid="2.2",
            title="the homework trajectory at t = 7.5",
            points=3,
            items=(
                Item(
                    "ax_hw",
                    "coefficients of x(t), increasing powers",
                    lambda: homework().ax,
                    Tol(rtol=1e-3, atol=1e-6),
                ),
                Item(
                    "ay_hw",
                    "coefficients of y(t), increasing powers",
                    lambda: homework().ay,
                    Tol(rtol=1e-3, atol=1e-6),
                ),
                Item(
                    "V_mid",
                    "speed at t = 7.5 [m/s]",
                    lambda: homework().evaluate(T_MID).V,
                    Tol(rtol=1e-4, atol=1e-6),
                ),
                Item(
                    "theta_mid",
                    "heading at t = 7.5 [rad]",
                    lambda: homework().evaluate(T_MID).theta,
                    Tol(rtol=0.0, atol=1e-4, angle=True),
                ),
                Item(
                    "omega_mid",
                    "turn rate at t = 7.5 [rad/s]",
                    lambda: homework().evaluate(T_MID).omega,
                    Tol(rtol=0.0, atol=1e-5),
                ),
            ),
        ),
        FunctionQuestion(
            qid="2.3",
            title="unicycle_trajectory: the whole pipeline",
            points=4,
            name="unicycle_trajectory",
            signature="unicycle_trajectory(start, goal, T, t)",
            outputs=(
                Output("x", POS),
                Output("y", POS),
                Output("theta", Tol(0.0, 1e-6, True)),
                Output("V", POS),
                Output("omega", POS),
            ),
            reference=_reference_pipeline,
            public=(
                _pipeline_case("homework", HW_START, HW_GOAL, HW_T, n=5),
                _pipeline_case(
                    "quarter turn", (1.0, 2.0, 0.0, 1.0), (4.0, -1.0, -math.pi / 2, 0.5), 8.0, n=5
                ),
            ),
            hidden=_hidden_pipeline,
            properties=(
                Property("boundary poses met", _boundary_pose_property),
                Property("no side-slip", _no_slip_property),
                Property("V is the path's speed", _speed_property),
            ),
            isolate={"flat_to_state_input": REF_FLAT_SRC, "cubic_coeffs": REF_CUBIC_SRC},
        ),
    ),
)
