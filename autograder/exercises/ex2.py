"""Exercise 2: the unicycle's flat map, the homework trajectory at t = 7.5, the whole pipeline."""

from __future__ import annotations

import math

import numpy as np

from ..authoring.spec import (
    Case,
    Exercise,
    FunctionQuestion,
    Item,
    Output,
    Property,
    ValueQuestion,
    reference,
)
from ..check.compare import Tol, as_array, fmt
from ..check.misconceptions import Mistake
from ..check.variants import Numbers
from ..reporting.feedback_plot import Arrows, Panel, Picture, Points, Series
from ._common import (
    DECREASING_POWERS,
    DURATION_15,
    EXACT_HEADINGS,
    ONE_ELEMENT,
    cubic,
    draw,
    duration,
    listed,
    one_element,
    poly_eval,
)

flat_to_state_input = reference("flat_to_state_input")
plan_unicycle = reference("plan_unicycle")

#: The homework spec: (0, 0) -> (5, 5), V = 0.5 and theta = -pi/2 at both ends, T = 15 s. With
#: a student identifier question 2.2 uses that student's spec (:data:`NUMBERS`).
HW_START = (0.0, 0.0, -math.pi / 2, 0.5)
HW_GOAL = (5.0, 5.0, -math.pi / 2, 0.5)
HW_T = 15.0

# --- Named mistakes -----------------------------------------------------------------------------

COS_SIN_SWAPPED = Mistake(
    "cos-sin-swapped",
    "cos and sin swapped",
    "Your boundary velocities have cos and sin swapped, so the robot starts and ends at "
    "the wrong headings.",
    "Picture the heading theta = 0: which of xdot and ydot carries the speed there?",
)
DEGREES_IN_TRIG = Mistake(
    "degrees-in-trig",
    "headings in degrees",
    "Your headings reached cos and sin in degrees, but numpy's trigonometric functions "
    "take radians.",
    "Print the angle you pass to np.cos at one end and compare it with the pose you were given.",
)
DEGREES_ANSWER = Mistake(
    "degrees-answer",
    "heading in degrees",
    "Your heading is given in degrees, but the answer is asked in radians.",
    "Leave the angle in the unit np.arctan2 returns.",
)
ATAN = Mistake(
    "atan",
    "arctan instead of atan2",
    "Your heading comes from arctan(yd / xd), which cannot tell moving right from moving "
    "left, so it is off by pi whenever xd < 0.",
    "Use the form of the arctangent that takes yd and xd as two separate arguments.",
    may_coincide=True,  # where xd > 0 arctan gives the right heading
)
OMEGA_SIGN = Mistake(
    "omega-sign",
    "omega with the opposite sign",
    "Your turn rate has the opposite sign: here omega is positive counter-clockwise.",
    "Check the order of the two products in the cross product of velocity and acceleration.",
)
OMEGA_OVER_V = Mistake(
    "omega-over-V",
    "omega divided by V, not V^2",
    "Your turn rate divides the cross product of velocity and acceleration by the wrong "
    "power of V.",
    "Differentiate theta = atan2(yd, xd) with the chain rule and look at the denominator.",
)
SPEED_ONE_COMPONENT = Mistake(
    "speed-one-component",
    "speed from one velocity component",
    "Your speed comes from one velocity component, V = yd / sin(theta) or V = xd / cos(theta), "
    "which is 0 / 0 or 0 when the robot moves along an axis.",
    "V is the length of the velocity vector (xd, yd): use both components.",
)
OMEGA_OVER_XD = Mistake(
    "omega-over-xd",
    "omega divided by xd",
    "Your turn rate divides by xd (from differentiating arctan(yd / xd)), which is 0 / 0 when "
    "the robot moves along the y axis.",
    "Multiply out xd^2 (1 + (yd / xd)^2) before you divide: it is xd^2 + yd^2.",
)
FD_STEP = Mistake(
    "fd-step",
    "finite differences with step T / N",
    "Your rates come from finite differences with step T / N, but N times from 0 to T are "
    "T / (N - 1) apart (and the times you are given need not be evenly spaced at all).",
    "Differentiate the cubics exactly, with poly_eval(a, t, 1) and poly_eval(a, t, 2).",
)
FLAT_MISTAKES = (ATAN, OMEGA_SIGN, OMEGA_OVER_V, SPEED_ONE_COMPONENT, OMEGA_OVER_XD)
#: Those a pipeline can show: along a sampled path xd is exactly 0 too rarely for
#: OMEGA_OVER_XD's 0 / 0 to appear.
PIPELINE_FLAT_MISTAKES = (ATAN, OMEGA_SIGN, OMEGA_OVER_V, SPEED_ONE_COMPONENT)


def headings(theta: float, mistake=None, *, typed: bool = False) -> list[float]:
    """The heading that reaches cos and sin, or the versions ``mistake`` puts in its place.

    ``typed``: the heading was typed from the printed numbers ("-pi/2"), so it can be typed in
    degrees; a heading already in radians can also be "converted" once more.
    """
    if mistake is COS_SIN_SWAPPED:
        return [math.pi / 2 - theta]  # cos(pi/2 - theta) = sin(theta)
    if mistake is DEGREES_IN_TRIG:
        return [math.degrees(theta)] + ([] if typed else [math.radians(theta)])
    return [theta]


def flat_with(mistake, theta, V, omega, xd, yd, xdd, ydd) -> list[tuple]:
    """The versions of ``(theta, V, omega)`` the flat map gives with ``mistake`` made, from the
    right values and the flat derivatives (the right values alone for any other mistake)."""
    xd, yd, xdd, ydd = (np.asarray(v, dtype=float) for v in (xd, yd, xdd, ydd))
    with np.errstate(divide="ignore", invalid="ignore"):  # the mistakes divide by zero
        if mistake is ATAN:
            wrong = np.arctan(yd / xd)
            # A turn rate worked out from the heading, (ydd cos - xdd sin) / V, flips with it.
            return [
                (wrong, V, omega),
                (wrong, V, (ydd * np.cos(wrong) - xdd * np.sin(wrong)) / V),
            ]
        if mistake is SPEED_ONE_COMPONENT:
            return [(theta, yd / np.sin(theta), omega), (theta, xd / np.cos(theta), omega)]
        if mistake is OMEGA_OVER_XD:
            return [(theta, V, (xd * ydd - yd * xdd) / (xd**2 * (1 + (yd / xd) ** 2)))]
        if mistake is OMEGA_SIGN:
            return [(theta, V, -omega)]
        if mistake is OMEGA_OVER_V:
            return [(theta, V, omega * V)]
    return [(theta, V, omega)]


def flat_map(xd, yd, xdd, ydd):
    """(theta, V, omega) of the unicycle from flat-output derivatives, in numpy."""
    V2 = xd * xd + yd * yd
    return np.arctan2(yd, xd), np.sqrt(V2), (xd * ydd - yd * xdd) / V2


def _derivatives(a, t):
    P = np.polynomial.polynomial
    return P.polyval(t, P.polyder(a)), P.polyval(t, P.polyder(a, 2))


def _coefficients(n: dict, theta0: float, thetaf: float, T: float | None = None):
    """x(t) and y(t) of the homework for boundary headings ``theta0``, ``thetaf`` (and a
    duration other than the numbers' own), in numpy."""
    (x0, y0, _, V0), (xf, yf, _, Vf) = n["start"], n["goal"]
    T = n["T"] if T is None else T
    ax = cubic(x0, V0 * math.cos(theta0), xf, Vf * math.cos(thetaf), T)
    ay = cubic(y0, V0 * math.sin(theta0), yf, Vf * math.sin(thetaf), T)
    return ax, ay


#: A velocity component this small beside the speed is a rounding residue of 0: the robot
#: moves along an axis there (a residue is about 1e-16 of it).
ALONG_AN_AXIS = 1e-9


def _flat_derivatives(ax, ay, t):
    """xd, yd, xdd, ydd of the flat trajectory (ax, ay) at t.

    A velocity component that is 0 up to rounding is made exactly 0. The coefficients come from
    a linear solve, whose residues differ from one CPU to another, and a mistake that divides by
    a component (or by the cosine of the heading it gives) turns a residue into any number at
    all: 0 / 1e-17 is 0 on every machine, 1.4e-17 / 6.1e-17 is not.
    """
    (xd, xdd), (yd, ydd) = _derivatives(ax, t), _derivatives(ay, t)
    tiny = ALONG_AN_AXIS * np.hypot(xd, yd)
    xd, yd = (np.where(np.abs(v) <= tiny, 0.0, v) for v in (xd, yd))
    return xd, yd, xdd, ydd


def _homework(n: dict, mistake=None) -> list[dict]:
    """The answers of 2.2 for numbers ``n``, or the versions ``mistake`` leads to (numpy)."""
    out = []
    th0, thf = n["start"][2], n["goal"][2]
    T = duration(n["T"], mistake)
    # With T hard-coded, the midpoint may be the given one or hard-coded too.
    mids = [n["t_mid"], T / 2] if mistake is DURATION_15 else [n["t_mid"]]
    for h0, hf in zip(headings(th0, mistake, typed=True), headings(thf, mistake, typed=True)):
        ax, ay = _coefficients(n, h0, hf, T)
        for t_mid in mids:
            xd, yd, xdd, ydd = _flat_derivatives(ax, ay, t_mid)
            with np.errstate(divide="ignore", invalid="ignore"):  # a mistake may stop the robot
                versions = flat_with(mistake, *flat_map(xd, yd, xdd, ydd), xd, yd, xdd, ydd)
            for theta, V, omega in versions:
                theta, V, omega = float(theta), float(V), float(omega)
                if mistake is DEGREES_ANSWER:
                    theta = math.degrees(theta)
                out.append(
                    {
                        "ax_hw": listed(ax, mistake),
                        "ay_hw": listed(ay, mistake),
                        "V_mid": V,
                        "theta_mid": theta,
                        "omega_mid": omega,
                    }
                )
    return out


def min_speed(n: dict) -> float:
    """The lowest speed of the homework trajectory for numbers ``n`` (sampled)."""
    ax, ay = _coefficients(n, n["start"][2], n["goal"][2])
    xd, yd, _, _ = _flat_derivatives(ax, ay, np.linspace(0.0, n["T"], 201))
    return float(np.hypot(xd, yd).min())


def _flat_wrong(mistake, xd, yd, xdd, ydd):
    return flat_with(mistake, *flat_to_state_input(xd, yd, xdd, ydd), xd, yd, xdd, ydd)


def _pipeline_wrong(mistake, start, goal, T, t):
    t = np.asarray(t, dtype=float)
    if mistake is ONE_ELEMENT:
        return [one_element(_reference_pipeline(start, goal, T, t))]
    if mistake is FD_STEP:
        return _finite_difference_pipeline(start, goal, T, t, T / t.size)
    out = []
    T_used = duration(T, mistake)
    for h0, hf in zip(headings(start[2], mistake), headings(goal[2], mistake)):
        traj = plan_unicycle([*start[:2], h0, start[3]], [*goal[:2], hf, goal[3]], T_used)
        ax, ay = traj.ax, traj.ay  # evaluated as polynomials: t may lie beyond T_used
        xd, yd, xdd, ydd = _flat_derivatives(ax, ay, t)
        with np.errstate(divide="ignore", invalid="ignore"):
            versions = flat_with(mistake, *flat_map(xd, yd, xdd, ydd), xd, yd, xdd, ydd)
        out += [(poly_eval(ax, t), poly_eval(ay, t), *v) for v in versions]
    return out


def _finite_difference_pipeline(start, goal, T, t, h):
    """The pipeline with the derivatives taken by ``np.gradient`` with step ``h`` from the right
    positions (first- and second-order ends)."""
    traj = plan_unicycle(start, goal, T)
    x, y = poly_eval(traj.ax, t), poly_eval(traj.ay, t)
    out = []
    for order in (1, 2):
        xd, yd = (np.gradient(v, h, edge_order=order) for v in (x, y))
        xdd, ydd = (np.gradient(v, h, edge_order=order) for v in (xd, yd))
        with np.errstate(divide="ignore", invalid="ignore"):
            out.append((x, y, *flat_map(xd, yd, xdd, ydd)))
    return out


# --- The by-hand numbers ------------------------------------------------------------------------

HEADINGS = {"0": 0.0, "pi/2": math.pi / 2, "pi": math.pi, "-pi/2": -math.pi / 2}
POINTING = {"0": "right", "pi/2": "up", "pi": "left", "-pi/2": "down"}


def _build(picked) -> dict:
    xf, yf, h0, hf, V0, Vf, T = picked
    return {
        "start": [0.0, 0.0, HEADINGS[h0], float(V0)],
        "goal": [float(xf), float(yf), HEADINGS[hf], float(Vf)],
        "headings": [h0, hf],
        "T": float(T),
        "t_mid": T / 2,
    }


def _friendly(n: dict) -> bool:
    return math.dist(n["start"][:2], n["goal"][:2]) >= 4 and min_speed(n) >= 0.2


def _num(v) -> str:
    return f"{v:g}"


def _describe(n: dict) -> list[str]:
    (x0, y0, _, V0), (xf, yf, _, Vf) = n["start"], n["goal"]
    h0, hf = n["headings"]
    return [
        f"question 2.2: start (x, y) = ({_num(x0)}, {_num(y0)}), heading {h0} "
        f"(pointing {POINTING[h0]}), speed {_num(V0)} m/s;",
        f"              goal (x, y) = ({_num(xf)}, {_num(yf)}), heading {hf} "
        f"(pointing {POINTING[hf]}), speed {_num(Vf)} m/s;",
        f"              T = {_num(n['T'])} s, evaluated at t_mid = T/2 = {_num(n['t_mid'])} s",
    ]


NUMBERS = Numbers(
    default={
        "start": [0.0, 0.0, -math.pi / 2, 0.5],
        "goal": [5.0, 5.0, -math.pi / 2, 0.5],
        "headings": ["-pi/2", "-pi/2"],
        "T": 15.0,
        "t_mid": 7.5,
    },
    choices=[
        tuple(range(-6, 7)),  # goal x
        tuple(range(-6, 7)),  # goal y
        tuple(HEADINGS),  # start heading
        tuple(HEADINGS),  # goal heading
        (0.5, 1.0),  # start speed
        (0.5, 1.0),  # goal speed
        (10, 12, 15, 20),  # T
    ],
    build=_build,
    describe=_describe,
    acceptable=_friendly,
)


def homework(numbers=None):
    """The homework trajectory for ``numbers`` (default: the lesson's), from the reference."""
    n = numbers or NUMBERS.default
    return plan_unicycle(n["start"], n["goal"], n["T"])


def _homework_reference(n: dict) -> dict:
    traj = homework(n)
    s = traj.evaluate(n["t_mid"])
    return {
        "ax_hw": traj.ax,
        "ay_hw": traj.ay,
        "V_mid": s.V,
        "theta_mid": s.theta,
        "omega_mid": s.omega,
    }


# --- Cases, properties and pictures (grader only) ------------------------------------------------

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
#: The four directions along the axes, with their exact headings' names.
_AXES = [
    ((1.0, 0.0), "+x, heading 0"),
    ((0.0, 1.0), "+y, heading pi/2"),
    ((-1.0, 0.0), "-x, heading pi"),
    ((0.0, -1.0), "-y, heading -pi/2"),
]
_ON_AXIS = "one velocity component is exactly 0"


def _velocity(rng, quadrant):
    sx, sy = _QUADRANTS[quadrant % 4]
    return sx * draw(rng, 0.1, 2), sy * draw(rng, 0.1, 2)


def _hidden_flat(rng):
    cases = []
    for i in range(8):  # every quadrant, twice
        xd, yd = _velocity(rng, i)
        cases.append(Case(f"hidden {i + 1}", (xd, yd, draw(rng, -1, 1), draw(rng, -1, 1))))
    for (ux, uy), where in _AXES:  # exactly along each axis, at a random speed
        v = draw(rng, 0.1, 2)
        args = (ux * v + 0.0, uy * v + 0.0, draw(rng, -1, 1), draw(rng, -1, 1))
        why = f"motion along {where}: {_ON_AXIS}"
        cases.append(Case(f"hidden {len(cases) + 1}", args, why=why))
    v = [_velocity(rng, q) for q in rng.permutation(4)]
    acc = [[draw(rng, -1, 1) for _ in v] for _ in range(2)]
    arrays = ([a for a, _ in v], [b for _, b in v], acc[0], acc[1])
    cases.append(Case("hidden arrays", arrays, array_args=(0, 1, 2, 3), why="array inputs"))
    axes = [_AXES[k][0] for k in rng.permutation(4)]
    speeds = [draw(rng, 0.1, 2) for _ in axes]
    arrays = (
        [u[0] * s + 0.0 for u, s in zip(axes, speeds)],
        [u[1] * s + 0.0 for u, s in zip(axes, speeds)],
        [draw(rng, -1, 1) for _ in axes],
        [draw(rng, -1, 1) for _ in axes],
    )
    why = f"arrays along the four axes: {_ON_AXIS} at each"
    cases.append(Case("hidden arrays on the axes", arrays, array_args=(0, 1, 2, 3), why=why))
    return cases


def _reference_pipeline(start, goal, T, t):
    s = plan_unicycle(start, goal, T).evaluate(t)
    return s.x, s.y, s.theta, s.V, s.omega


def _pipeline_case(label, start, goal, T, n=9, n_fd=0, why=""):
    """Times: ``n`` evenly spaced in [0, T], then pairs t -/+ h around ``n_fd`` interior times
    (for finite-difference property checks on the student's own x(t), y(t)). Without the pairs
    the times are exactly ``np.linspace(0, T, n)`` (and reports print them so); with them, all
    are rounded to 12 digits, to print short."""
    main = np.linspace(0.0, T, n)
    centers = sorted({round(k * (n - 1) / (n_fd + 1)) for k in range(1, n_fd + 1)})
    h = 1e-4 * T
    extra = [v for c in centers for v in (main[c] - h, main[c] + h)]
    t = [float(v) for v in main] if not n_fd else [round(float(v), 12) for v in [*main, *extra]]
    meta = {"n_main": n, "centers": centers, "h": h}
    return Case(label, (list(start), list(goal), T, t), array_args=(3,), meta=meta, why=why)


def _moves_enough(start, goal, T) -> bool:
    """Far enough apart, and never slower than 0.1 m/s: away from the flatness singularity
    (V = 0), where tolerances mean little."""
    if math.dist(start[:2], goal[:2]) < 2:
        return False
    v = plan_unicycle(start, goal, T).flat(np.linspace(0, T, 2001), 1)
    return bool(np.hypot(v[:, 0], v[:, 1]).min() >= 0.1)


def _hidden_pipeline(rng):
    cases = []
    while len(cases) < 4:
        start = (draw(rng, -5, 5), draw(rng, -5, 5), draw(rng, -3.1, 3.1, 3), draw(rng, 0.3, 1))
        goal = (draw(rng, -5, 5), draw(rng, -5, 5), draw(rng, -3.1, 3.1, 3), draw(rng, 0.3, 1))
        T = draw(rng, 5, 20, 1)
        if _moves_enough(start, goal, T):
            cases.append(_pipeline_case(f"hidden {len(cases) + 1}", start, goal, T, n=9, n_fd=3))
    # Straight along an axis: one velocity component is 0 throughout, and so is omega.
    heading, (ux, uy) = EXACT_HEADINGS[int(rng.integers(4))]
    v0, vf, T = draw(rng, 0.5, 1), draw(rng, 0.5, 1), draw(rng, 5, 12, 1)
    d = round((v0 + vf) / 2 * T, 2)
    start = (draw(rng, -3, 3), draw(rng, -3, 3), heading, v0)
    goal = (round(start[0] + ux * d, 2) + 0.0, round(start[1] + uy * d, 2) + 0.0, heading, vf)
    why = "straight along an axis: one velocity component and omega are 0 throughout"
    cases.append(_pipeline_case("hidden 5", start, goal, T, n=9, n_fd=3, why=why))
    while len(cases) < 6:  # headings of exactly 0, +-pi/2 or pi at both ends
        h0, hf = (EXACT_HEADINGS[int(k)][0] for k in rng.integers(4, size=2))
        start = (draw(rng, -5, 5), draw(rng, -5, 5), h0, draw(rng, 0.3, 1))
        goal = (draw(rng, -5, 5), draw(rng, -5, 5), hf, draw(rng, 0.3, 1))
        T = draw(rng, 5, 20, 1)
        if _moves_enough(start, goal, T):
            why = "headings of exactly 0, pi/2, pi or -pi/2 at the ends"
            cases.append(_pipeline_case("hidden 6", start, goal, T, n=9, n_fd=3, why=why))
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


def _vector(value):
    arr, _ = as_array(value)
    if arr is None or not np.all(np.isfinite(arr)):
        return None
    return arr


def _pose_arrows(poses, label="required poses"):
    xs, ys = [p[0] for p in poses], [p[1] for p in poses]
    us, vs = [math.cos(p[2]) for p in poses], [math.sin(p[2]) for p in poses]
    return Arrows(np.array(xs), np.array(ys), np.array(us), np.array(vs), label, "given")


def _sized(value, n: int):
    """``value`` as a flat float array of ``n`` entries (NaN allowed), or None: a result of
    shape (n, 1) is drawn too."""
    arr, _ = as_array(value)
    if arr is None or arr.size != n:
        return None
    return arr.astype(float).ravel()


def _shape_note(got, n: int) -> str:
    shapes = sorted({np.shape(np.asarray(g)) for g in got if _sized(g, n) is not None} - {(n,)})
    return f"your arrays have shape {shapes[0]}, not ({n},): drawn flattened" if shapes else ""


def _flat_picture(case, got, expected):
    """The student's heading at each input against the velocity (xd, yd), then the speed and
    the turn rate per input against the reference's (crosses where they are not numbers)."""
    if not isinstance(got, list) or len(got) != 3:
        return None
    xd = np.atleast_1d(np.asarray(case.args[0], float))
    yd = np.atleast_1d(np.asarray(case.args[1], float))
    parts = [_sized(g, xd.size) for g in got]
    if all(p is None for p in parts):
        return None
    x = 2.5 * np.arange(xd.size, dtype=float)
    ticks = (list(x), [str(i + 1) for i in range(x.size)])
    arrows = [Arrows(x, 0 * x, xd, yd, "velocity (xd, yd): the heading points along it", "given")]
    theta = parts[0]
    if theta is not None and np.isfinite(theta).any():
        ok = np.isfinite(theta)
        arrows.append(
            Arrows(x[ok], 0 * x[ok], np.cos(theta[ok]), np.sin(theta[ok]), "your heading theta")
        )
    panels = [
        Panel(
            "",
            "",
            arrows=arrows,
            points=[Points(x, 0 * x, "input points")],
            equal=True,
            xticks=ticks,
            arrow_length=1.0,
            title="headings",
        )
    ]
    for i, name in ((1, "speed V [m/s]"), (2, "turn rate omega [rad/s]")):
        series = [Series(x, np.atleast_1d(expected[i]), "reference", "reference", line=False)]
        if parts[i] is not None:
            series.insert(0, Series(x, parts[i], "yours", line=False))
        xlabel = "the case's inputs, in order" if i == 2 else ""
        panels.append(Panel(xlabel, name, series, xticks=ticks, aspect=0.3))
    return Picture(
        f"2.1 flat_to_state_input, {case.label}: your headings, speeds and turn rates",
        panels,
        _shape_note(got, xd.size),
        columns=1,
    )


def _path_panel(title):
    return Panel("x [m]", "y [m]", equal=True, title=title)


def _pipeline_picture(case, got, expected):
    """The student's path with heading arrows against the reference and the poses, then the
    speed and the turn rate over time against the reference's."""
    if not isinstance(got, list) or len(got) != 5:
        return None
    n_t = len(case.args[3])
    x, y, theta, V, omega = (_sized(g, n_t) for g in got)
    n = case.meta.get("n_main", n_t)
    start, goal, T = case.args[0], case.args[1], case.args[2]
    t = np.asarray(case.args[3], dtype=float)[:n]
    dense_t = np.linspace(0.0, T, 201)
    dense = plan_unicycle(start, goal, T).evaluate(dense_t)
    ex, ey, eth = (np.asarray(e, dtype=float)[:n] for e in expected[:3])
    step = max(1, n // 8)
    panel = _path_panel("path and headings")
    panel.series = [Series(dense.x, dense.y, "reference", "reference")]
    panel.arrows = [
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
    if x is not None and y is not None:
        panel.series.insert(0, Series(x[:n], y[:n], "yours", markers=True))
        if theta is not None:
            ok = np.isfinite(x[:n:step]) & np.isfinite(y[:n:step]) & np.isfinite(theta[:n:step])
            xs, ys, ths = x[:n:step][ok], y[:n:step][ok], theta[:n:step][ok]
            panel.arrows.insert(0, Arrows(xs, ys, np.cos(ths), np.sin(ths), "your heading"))
    panels = [panel]
    for name, mine, ref in (
        ("speed V [m/s]", V, dense.V),
        ("turn rate omega [rad/s]", omega, dense.omega),
    ):
        series = [Series(dense_t, ref, "reference", "reference")]
        if mine is not None:
            series.insert(0, Series(t, mine[:n], "yours", markers=True))
        panels.append(Panel("t [s]", name, series, title=name.split(" [")[0]))
    if x is None and V is None and omega is None:
        return None
    return Picture(
        f"2.3 unicycle_trajectory, {case.label}: your trajectory against the reference",
        panels,
        _shape_note(got, n_t),
    )


def _homework_picture(n, values):
    """The student's homework path and heading at t_mid against the poses it must meet (the
    reference path is not shown: these are entered answers)."""
    ax, ay = _vector(values.get("ax_hw")), _vector(values.get("ay_hw"))
    if ax is None or ay is None or ax.ndim != 1 or ay.ndim != 1:
        return None
    t = np.linspace(0.0, n["T"], 201)
    panel = _path_panel("your path, and the poses at t = 0 and t = T")
    panel.series = [Series(poly_eval(ax, t), poly_eval(ay, t), "your x(t), y(t)")]
    panel.arrows = [_pose_arrows([n["start"], n["goal"]])]
    theta = values.get("theta_mid")
    if isinstance(theta, int | float) and math.isfinite(theta):
        xm, ym = poly_eval(ax, n["t_mid"]), poly_eval(ay, n["t_mid"])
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
    numbers=NUMBERS,
    questions=(
        FunctionQuestion(
            qid="2.1",
            title="flat_to_state_input",
            points=3,
            name="flat_to_state_input",
            signature="flat_to_state_input(xd, yd, xdd, ydd)",
            outputs=(Output("theta", ANGLE), Output("V", TIGHT), Output("omega", TIGHT)),
            reference=flat_to_state_input,
            public=(
                Case(
                    "homework, t = 7.5",
                    (0.5, 0.75, 0.0, 0.0),
                    why="the chapter's worked numbers at the midpoint",
                ),
                Case(
                    "homework, t = 0",
                    (0.0, -0.5, 2 / 15, 1 / 3),
                    why="moving straight down (-y): xd = 0, heading exactly -pi/2",
                ),
                Case(
                    "moving left and down",
                    (-1.0, -0.5, 0.2, -0.3),
                    why="xd < 0: arctan(yd / xd) is off by pi here",
                ),
                Case(
                    "along +x, speeding up",
                    (1.0, 0.0, 0.5, 0.0),
                    why="heading exactly 0 with yd = 0, and omega = 0",
                ),
                Case(
                    "arrays, one point per quadrant",
                    (
                        [1.0, -1.0, -1.0, 1.0],
                        [1.0, 1.0, -1.0, -1.0],
                        [0.5, 0.5, 0.5, 0.5],
                        [0.0, 0.2, -0.2, 0.1],
                    ),
                    array_args=(0, 1, 2, 3),
                    why="array inputs, one velocity in each quadrant",
                ),
                Case(
                    "arrays along the four axes",
                    (
                        [1.0, 0.0, -1.0, 0.0],
                        [0.0, 1.0, 0.0, -1.0],
                        [0.0, -0.3, 0.2, 0.5],
                        [0.4, 0.0, 0.1, -0.2],
                    ),
                    array_args=(0, 1, 2, 3),
                    why=f"headings exactly 0, pi/2, pi and -pi/2: {_ON_AXIS} at each",
                ),
            ),
            hidden=_hidden_flat,
            properties=(Property("velocity along the heading", _slip_property),),
            mistakes=FLAT_MISTAKES,
            wrong=_flat_wrong,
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
                    Tol(rtol=1e-3, atol=1e-6),
                ),
                Item(
                    "ay_hw",
                    "coefficients of y(t), increasing powers",
                    Tol(rtol=1e-3, atol=1e-6),
                ),
                Item(
                    "V_mid",
                    "speed at t_mid = T/2 [m/s]",
                    Tol(rtol=1e-4, atol=1e-6),
                ),
                Item(
                    "theta_mid",
                    "heading at t_mid [rad]",
                    Tol(rtol=0.0, atol=1e-4, angle=True),
                ),
                Item(
                    "omega_mid",
                    "turn rate at t_mid [rad/s]",
                    Tol(rtol=0.0, atol=1e-5),
                ),
            ),
            answers=_homework,
            mistakes=(
                COS_SIN_SWAPPED,
                DEGREES_IN_TRIG,
                DECREASING_POWERS,
                DEGREES_ANSWER,
                ATAN,
                OMEGA_SIGN,
                OMEGA_OVER_V,
                DURATION_15,
            ),
            reference=_homework_reference,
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
                _pipeline_case(
                    "homework",
                    HW_START,
                    HW_GOAL,
                    HW_T,
                    n=25,
                    why="the lesson's homework: heading exactly -pi/2 (down) at both ends",
                ),
                _pipeline_case(
                    "quarter turn",
                    (1.0, 2.0, 0.0, 1.0),
                    (4.0, -1.0, -math.pi / 2, 0.5),
                    8.0,
                    n=25,
                    why="from heading 0 to -pi/2, in T = 8 s (not 15)",
                ),
                _pipeline_case(
                    "U-turn",
                    (0.0, 0.0, 0.0, 1.0),
                    (0.0, 3.0, math.pi, 1.0),
                    8.0,
                    n=25,
                    why="from heading 0 to pi: it ends moving along -x",
                ),
                _pipeline_case(
                    "straight along +x",
                    (0.0, 0.0, 0.0, 1.0),
                    (4.0, 0.0, 0.0, 1.0),
                    5.0,
                    n=13,
                    why="y = 0, yd = 0 and omega = 0 throughout",
                ),
                _pipeline_case(
                    "straight up",
                    (0.0, 0.0, math.pi / 2, 0.5),
                    (0.0, 3.0, math.pi / 2, 0.5),
                    6.0,
                    n=13,
                    why="heading exactly pi/2 throughout: xd is 0 up to rounding",
                ),
            ),
            hidden=_hidden_pipeline,
            properties=(
                Property("boundary poses met", _boundary_pose_property),
                Property("no side-slip", _no_slip_property),
                Property("V is the path's speed", _speed_property),
            ),
            isolate={"flat_to_state_input": REF_FLAT_SRC, "cubic_coeffs": REF_CUBIC_SRC},
            mistakes=(
                COS_SIN_SWAPPED,
                DEGREES_IN_TRIG,
                *PIPELINE_FLAT_MISTAKES,
                DURATION_15,
                FD_STEP,
                ONE_ELEMENT,
            ),
            wrong=_pipeline_wrong,
            picture=_pipeline_picture,
        ),
    ),
)
