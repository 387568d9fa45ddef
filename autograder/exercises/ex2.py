"""Exercise 2: the unicycle's flat map, the homework trajectory at t = 7.5, the whole pipeline."""

from __future__ import annotations

import math

import numpy as np

import trajgen as tg

from ..check.compare import Tol, as_array, fmt
from ..reporting.feedback_plot import Arrows, Panel, Picture, Points, Series
from ..authoring.spec import (
    Case,
    Exercise,
    FunctionQuestion,
    Item,
    Mistake,
    Output,
    Property,
    ValueQuestion,
)
from ..check.variants import DEFAULTS
from ._common import draw

#: The homework spec: (0, 0) -> (5, 5), V = 0.5 and theta = -pi/2 at both ends, T = 15 s. With
#: a student identifier question 2.2 uses that student's spec (:mod:`autograder.check.variants`).
HW_START = (0.0, 0.0, -math.pi / 2, 0.5)
HW_GOAL = (5.0, 5.0, -math.pi / 2, 0.5)
HW_T = 15.0
T_MID = 7.5


def homework(numbers=None, heading=None):
    """The homework trajectory for ``numbers`` (default: the lesson's); ``heading`` maps each
    end's heading to the one a mistake puts in its place."""
    n = numbers or DEFAULTS["ex2"]
    start, goal = list(n["start"]), list(n["goal"])
    if heading is not None:
        start[2], goal[2] = heading(start[2]), heading(goal[2])
    return tg.plan_unicycle(start, goal, n["T"])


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


# --- Named mistakes and pictures --------------------------------------------------------------


def _flat_wrong(kind: str):
    """``flat_to_state_input`` with one mistake made."""

    def wrong(xd, yd, xdd, ydd):
        theta, V, omega = tg.flat_to_state_input(xd, yd, xdd, ydd)
        if kind == "atan":
            with np.errstate(divide="ignore", invalid="ignore"):
                theta = np.arctan(np.asarray(yd, dtype=float) / np.asarray(xd, dtype=float))
        elif kind == "omega-sign":
            omega = -omega
        elif kind == "omega-over-V":
            omega = omega * V
        return theta, V, omega

    return wrong


FLAT_MISTAKES = tuple(Mistake(k, _flat_wrong(k)) for k in ("atan", "omega-sign", "omega-over-V"))

# Headings a boundary conversion may use in place of the given one.


def swapped(th):
    """The heading that swaps cos and sin: cos(pi/2 - th) = sin(th)."""
    return math.pi / 2 - th


in_degrees = math.degrees  # -pi/2 typed as -90, then passed to cos and sin
radians_again = math.radians  # a heading already in radians "converted" once more


def _pipeline_wrong(kind: str, heading=None):
    def wrong(start, goal, T, t):
        start, goal = list(start), list(goal)
        if heading is not None:
            start[2], goal[2] = heading(start[2]), heading(goal[2])
        traj = tg.plan_unicycle(start, goal, T)
        s = traj.evaluate(t)
        theta, omega = s.theta, s.omega
        if kind == "atan":
            v = traj.flat(t, 1)
            with np.errstate(divide="ignore", invalid="ignore"):
                theta = np.arctan(v[:, 1] / v[:, 0])
        elif kind == "omega-sign":
            omega = -omega
        elif kind == "omega-over-V":
            omega = omega * s.V
        return s.x, s.y, theta, s.V, omega

    return wrong


PIPELINE_MISTAKES = (
    Mistake("cos-sin-swapped", _pipeline_wrong("", swapped)),
    Mistake("degrees-in-trig", _pipeline_wrong("", in_degrees)),
    Mistake("degrees-in-trig", _pipeline_wrong("", radians_again)),
    *(Mistake(k, _pipeline_wrong(k)) for k in ("atan", "omega-sign", "omega-over-V")),
)


def _homework_values(n, heading=None):
    traj = homework(n, heading)
    s = traj.evaluate(n["t_mid"])
    return {
        "ax_hw": traj.ax,
        "ay_hw": traj.ay,
        "V_mid": s.V,
        "theta_mid": s.theta,
        "omega_mid": s.omega,
    }


def _homework_wrong(kind: str):
    def wrong(n):
        if kind == "cos-sin-swapped":
            return _homework_values(n, swapped)
        if kind == "degrees-in-trig":
            return _homework_values(n, in_degrees)
        out = _homework_values(n)
        if kind == "decreasing-powers":
            out["ax_hw"], out["ay_hw"] = out["ax_hw"][::-1], out["ay_hw"][::-1]
        elif kind == "degrees-answer":
            out["theta_mid"] = math.degrees(out["theta_mid"])
        elif kind == "atan":
            v = homework(n).flat(n["t_mid"], 1).ravel()
            with np.errstate(divide="ignore", invalid="ignore"):
                out["theta_mid"] = float(np.arctan(np.float64(v[1]) / np.float64(v[0])))
        elif kind == "omega-sign":
            out["omega_mid"] = -out["omega_mid"]
        elif kind == "omega-over-V":
            out["omega_mid"] = out["omega_mid"] * out["V_mid"]
        return out

    return wrong


HOMEWORK_MISTAKES = tuple(
    Mistake(k, _homework_wrong(k))
    for k in (
        "cos-sin-swapped",
        "degrees-in-trig",
        "decreasing-powers",
        "degrees-answer",
        "atan",
        "omega-sign",
        "omega-over-V",
    )
)


def _vector(value):
    arr, _ = as_array(value)
    if arr is None or not np.all(np.isfinite(arr)):
        return None
    return arr


def _pose_arrows(poses, label="required poses"):
    xs, ys = [p[0] for p in poses], [p[1] for p in poses]
    us, vs = [math.cos(p[2]) for p in poses], [math.sin(p[2]) for p in poses]
    return Arrows(np.array(xs), np.array(ys), np.array(us), np.array(vs), label, "given")


def _flat_picture(case, got, expected):
    """Heading arrows: the student's heading at each input against the velocity (xd, yd)."""
    if not isinstance(got, list) or len(got) != 3:
        return None
    theta = _vector(got[0])
    xd, yd = (
        np.atleast_1d(np.asarray(case.args[0], float)),
        np.atleast_1d(np.asarray(case.args[1], float)),
    )
    if theta is None or theta.size != xd.size:
        return None
    theta = np.atleast_1d(theta).ravel()
    x = 1.5 * np.arange(xd.size, dtype=float)
    y = np.zeros_like(x)
    panel = Panel(
        "the case's inputs, in order",
        "",
        arrows=[
            Arrows(x, y, xd, yd, "velocity (xd, yd): the heading points along it", "given"),
            Arrows(x, y, np.cos(theta), np.sin(theta), "your heading theta"),
        ],
        points=[Points(x, y, "input points")],
        equal=True,
        xticks=(list(x), [str(i + 1) for i in range(x.size)]),
    )
    omega = _vector(got[2])
    note = ""
    if omega is not None and np.size(omega) == xd.size:
        note = f"omega: yours {fmt(omega, 4)}, reference {fmt(expected[2], 4)}"
    return Picture(f"2.1 flat_to_state_input, {case.label}: your headings", [panel], note)


def _path_panel(title):
    return Panel("x [m]", "y [m]", equal=True, title=title)


def _pipeline_picture(case, got, expected):
    """The student's path with heading arrows against the reference, and the poses."""
    if not isinstance(got, list) or len(got) != 5:
        return None
    x, y, theta = (_vector(g) for g in got[:3])
    n = case.meta.get("n_main", len(case.args[3]))
    if any(v is None or v.shape != (len(case.args[3]),) for v in (x, y, theta)):
        return None
    start, goal, T = case.args[0], case.args[1], case.args[2]
    dense = tg.plan_unicycle(start, goal, T).evaluate(np.linspace(0.0, T, 201))
    ex, ey, eth = (np.asarray(e, dtype=float)[:n] for e in expected[:3])
    panel = _path_panel("path and headings")
    panel.series = [
        Series(x[:n], y[:n], "your path", markers=True),
        Series(dense.x, dense.y, "reference path", "reference"),
    ]
    step = max(1, n // 8)
    panel.arrows = [
        Arrows(
            x[:n:step], y[:n:step], np.cos(theta[:n:step]), np.sin(theta[:n:step]), "your heading"
        ),
        Arrows(
            ex[::step],
            ey[::step],
            np.cos(eth[::step]),
            np.sin(eth[::step]),
            "reference heading",
            "reference",
        ),
        _pose_arrows([start, goal]),
    ]
    return Picture(
        f"2.3 unicycle_trajectory, {case.label}: your path against the reference", [panel]
    )


def _homework_picture(n, values):
    """The student's homework path and heading at t_mid against the poses it must meet (the
    reference path is not shown: these are entered answers)."""
    ax, ay = _vector(values.get("ax_hw")), _vector(values.get("ay_hw"))
    if ax is None or ay is None or ax.ndim != 1 or ay.ndim != 1:
        return None
    t = np.linspace(0.0, n["T"], 201)
    panel = _path_panel("your path, and the poses at t = 0 and t = T")
    panel.series = [Series(tg.poly_eval(ax, t), tg.poly_eval(ay, t), "your x(t), y(t)")]
    panel.arrows = [_pose_arrows([n["start"], n["goal"]])]
    theta = values.get("theta_mid")
    if isinstance(theta, int | float) and math.isfinite(theta):
        xm, ym = tg.poly_eval(ax, n["t_mid"]), tg.poly_eval(ay, n["t_mid"])
        panel.arrows.append(
            Arrows(
                np.array([xm]),
                np.array([ym]),
                np.array([math.cos(theta)]),
                np.array([math.sin(theta)]),
                f"your theta_mid at t = {n['t_mid']:g}",
            )
        )
    return Picture("2.2 the homework trajectory: your path and heading", [panel])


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
            mistakes=FLAT_MISTAKES,
            picture=_flat_picture,
        ),
        ValueQuestion(
            qid="2.2",
            title="the homework trajectory at its midpoint",
            points=3,
            items=(
                Item(
                    "ax_hw",
                    "coefficients of x(t), increasing powers",
                    lambda n: homework(n).ax,
                    Tol(rtol=1e-3, atol=1e-6),
                ),
                Item(
                    "ay_hw",
                    "coefficients of y(t), increasing powers",
                    lambda n: homework(n).ay,
                    Tol(rtol=1e-3, atol=1e-6),
                ),
                Item(
                    "V_mid",
                    "speed at t_mid = T/2 [m/s]",
                    lambda n: homework(n).evaluate(n["t_mid"]).V,
                    Tol(rtol=1e-4, atol=1e-6),
                ),
                Item(
                    "theta_mid",
                    "heading at t_mid [rad]",
                    lambda n: homework(n).evaluate(n["t_mid"]).theta,
                    Tol(rtol=0.0, atol=1e-4, angle=True),
                ),
                Item(
                    "omega_mid",
                    "turn rate at t_mid [rad/s]",
                    lambda n: homework(n).evaluate(n["t_mid"]).omega,
                    Tol(rtol=0.0, atol=1e-5),
                ),
            ),
            mistakes=HOMEWORK_MISTAKES,
            picture=_homework_picture,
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
                _pipeline_case("homework", HW_START, HW_GOAL, HW_T, n=25),
                _pipeline_case(
                    "quarter turn", (1.0, 2.0, 0.0, 1.0), (4.0, -1.0, -math.pi / 2, 0.5), 8.0, n=25
                ),
                _pipeline_case("U-turn", (0.0, 0.0, 0.0, 1.0), (0.0, 3.0, math.pi, 1.0), 8.0, n=25),
            ),
            hidden=_hidden_pipeline,
            properties=(
                Property("boundary poses met", _boundary_pose_property),
                Property("no side-slip", _no_slip_property),
                Property("V is the path's speed", _speed_property),
            ),
            isolate={"flat_to_state_input": REF_FLAT_SRC, "cubic_coeffs": REF_CUBIC_SRC},
            mistakes=PIPELINE_MISTAKES,
            picture=_pipeline_picture,
        ),
    ),
)
