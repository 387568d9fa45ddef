"""Exercise 4: is this motion drivable, and how fast may it go?

The side slip of sampled motion (chapter 3); slowing down only where a limit needs it, the clock
that follows from the arc length, and the comparison with the uniform stretch (chapter 6).
"""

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
from ..check.compare import Tol, as_array, fmt, is_verdict
from ..check.misconceptions import Mistake
from ..check.variants import Numbers
from ..reporting.feedback_plot import Panel, Picture, Series
from ._common import EXACT_HEADINGS, cubic, draw

side_slip = reference("side_slip")
pointwise_speed = reference("pointwise_speed")
arc_length_clock = reference("arc_length_clock")
pointwise_clock = reference("pointwise_clock")
required_stretch = reference("required_stretch")
plan_unicycle = reference("plan_unicycle")
UnicycleTrajectory = reference("UnicycleTrajectory")

# --- Named mistakes, and the one computation that makes each ----------------------------------

NO_TIME_STEP = Mistake(
    "gradient-without-t",
    "differences not divided by the time step",
    "Your velocities are differences of neighbouring samples that were not divided by the "
    "time between them, so your residual is not in m/s.",
    "np.gradient takes the sample times as its second argument.",
)
SIGNED_SLIP = Mistake(
    "slip-signed",
    "signed residual compared with the tolerance",
    "Your verdict compares the residual itself with the tolerance, so a motion that slides to "
    "the left, however fast, counts as drivable.",
    "A slip to either side breaks the constraint: compare the size of the residual.",
)
SPEED_UP = Mistake(
    "speed-up",
    "sped up where the limits allow",
    "Your speed is min(V_max, omega_max V / |omega|) without V itself, so the robot speeds up "
    "where the original motion was slower than the limits.",
    "Slowing down only where needed means that the new speed never exceeds the original V.",
)
TURN_LIMIT_AS_SPEED = Mistake(
    "turn-limit-as-speed",
    "omega_max taken as a speed",
    "Your speed is capped at omega_max itself, a turn rate, instead of at the speed "
    "omega_max V / |omega| at which this part of the path turns exactly at the limit.",
    "On the same path omega / V (the curvature) stays fixed: solve |omega| V~ / V = omega_max.",
)
OMEGA_NOT_RESCALED = Mistake(
    "omega-not-rescaled",
    "turn rate not rescaled",
    "Your turn rate is the original omega, but driving the same path at the speed V~ turns "
    "at omega V~ / V.",
    "The curvature omega / V belongs to the path and does not change with the speed.",
)
INTEGRATED_SPEED = Mistake(
    "clock-integrates-speed",
    "integral of V~ ds instead of ds / V~",
    "Your clock integrates the speed along the path, but covering ds at the speed V~ takes "
    "ds / V~.",
    "Check the units: the integral of V~ ds is in m^2/s, not in seconds.",
)
LEFT_SUM = Mistake(
    "clock-left-sum",
    "left Riemann sum instead of the trapezoid rule",
    "Your clock adds ds / V~ with the speed at the start of each step; the trapezoid rule "
    "averages 1 / V~ at both ends of the step.",
    "Work out the clock of two steps by hand with the trapezoid rule and compare.",
)
ZERO_OVER_ZERO = Mistake(
    "rescale-zero-over-zero",
    "0 / 0 where omega = 0",
    "Your new speed is NaN where omega = 0: your rescaling divides by omega there (the ratio "
    "omega~ / omega of a clipped turn rate, say), and 0 / 0 is not a number.",
    "Where omega = 0 the robot drives straight and the turn-rate limit does not bind: keep "
    "min(V, V_max) there, and divide only where omega != 0 (np.divide(..., where=...)).",
)
RESCALING = (SPEED_UP, TURN_LIMIT_AS_SPEED, OMEGA_NOT_RESCALED)


def slip(x, y, theta, t, mistake=None) -> np.ndarray:
    """The side-slip residual of sampled motion, or the version ``mistake`` leads to."""
    if mistake is NO_TIME_STEP:
        xd, yd = np.gradient(x), np.gradient(y)
    else:
        xd, yd = np.gradient(x, t), np.gradient(y, t)
    return xd * np.sin(theta) - yd * np.cos(theta)


def verdict(residual, tol, mistake=None) -> bool:
    """Whether the residual stays within ``tol`` (its sign ignored, unless ``mistake``)."""
    worst = np.max(residual) if mistake is SIGNED_SLIP else np.max(np.abs(residual))
    return bool(worst <= tol)


def rescale(V, omega, v_max, omega_max, mistake=None):
    """``(V~, omega~)``: slowed down only where a limit needs it, or as ``mistake`` has it."""
    V, omega = np.asarray(V, dtype=float), np.asarray(omega, dtype=float)
    turn = np.abs(omega)
    turning = np.full(V.shape, np.inf)  # omega = 0: no turn-rate limit on the speed
    np.divide(omega_max * V, turn, out=turning, where=turn > 0)
    if mistake is TURN_LIMIT_AS_SPEED:
        turning = np.full(V.shape, float(omega_max))
    if mistake is ZERO_OVER_ZERO:  # V omega~ / omega, omega~ clipped: 0 / 0 where omega = 0
        with np.errstate(divide="ignore", invalid="ignore"):
            turning = V * np.clip(omega, -omega_max, omega_max) / omega
    V_tilde = np.minimum(v_max, turning)
    if mistake is not SPEED_UP:
        V_tilde = np.minimum(V, V_tilde)
    return V_tilde, omega if mistake is OMEGA_NOT_RESCALED else omega * (V_tilde / V)


def cumulative(f, s) -> np.ndarray:
    """Trapezoid rule, cumulative from 0: the integral of the samples ``f`` over ``s``."""
    return np.concatenate([[0.0], np.cumsum(np.diff(s) * (f[1:] + f[:-1]) / 2)])


def clock(s, V_tilde, mistake=None) -> np.ndarray:
    """``tau(s)``, the integral of ds / V~, or the version ``mistake`` leads to."""
    s, V_tilde = np.asarray(s, dtype=float), np.asarray(V_tilde, dtype=float)
    if mistake is INTEGRATED_SPEED:
        return cumulative(V_tilde, s)
    if mistake is LEFT_SUM:
        return np.concatenate([[0.0], np.cumsum(np.diff(s) / V_tilde[:-1])])
    return cumulative(1.0 / V_tilde, s)


def _slip_wrong(mistake, x, y, theta, t, tol):
    if mistake is SIGNED_SLIP:
        r = slip(x, y, theta, t)
        return [(r, verdict(r, tol, mistake))]
    r = slip(x, y, theta, t, mistake)
    return [(r, verdict(r, tol))]


def _rescale_wrong(mistake, V, omega, v_max, omega_max):
    V_tilde, omega_tilde = rescale(V, omega, v_max, omega_max, mistake)
    if mistake is ZERO_OVER_ZERO:
        # omega~ from the NaN speed is NaN too; the clipped turn rate itself is right (0).
        return [(V_tilde, omega_tilde), (V_tilde, rescale(V, omega, v_max, omega_max)[1])]
    return [(V_tilde, omega_tilde)]


def _clock_wrong(mistake, s, V_tilde):
    return [clock(s, V_tilde, mistake)]


# --- The by-hand numbers (4.2): three points of a path and the robot's limits -----------------

POINTS = ("A", "B", "C")


def _build(picked) -> dict:
    VA, VB, wB, VC, wC, v_max, w_max = picked
    return {"V": [VA, VB, VC], "omega": [0.0, wB, wC], "V_max": v_max, "omega_max": w_max}


def _friendly(n: dict) -> bool:
    """A: straight and too fast (the speed limit binds); B: turning too hard (the turn-rate
    limit binds, with an answer of at most four decimals); C: within both limits."""
    (VA, VB, VC), (_, wB, wC) = n["V"], n["omega"]
    v_max, w_max = n["V_max"], n["omega_max"]
    turning_B = w_max * VB / abs(wB)
    four_decimals = abs(turning_B * 1e4 - round(turning_B * 1e4)) < 1e-6
    return (
        VA > v_max * 1.1
        and turning_B < 0.9 * min(VB, v_max)
        and four_decimals
        and VC < 0.9 * v_max
        and abs(wC) < 0.9 * w_max
    )


def _num(v) -> str:
    return f"{v:g}"


def _describe(n: dict) -> list[str]:
    points = "; ".join(
        f"{p}: V = {_num(V)} m/s, omega = {_num(w)} rad/s"
        for p, V, w in zip(POINTS, n["V"], n["omega"])
    )
    return [
        f"question 4.2: limits V_max = {_num(n['V_max'])} m/s, omega_max = "
        f"{_num(n['omega_max'])} rad/s;",
        f"              {points}",
    ]


NUMBERS = Numbers(
    default={"V": [0.9, 0.2, 0.3], "omega": [0.0, 1.6, -0.2], "V_max": 0.5, "omega_max": 1.0},
    choices=[
        (0.6, 0.7, 0.8, 0.9, 1.0, 1.2),  # V at A, driving straight
        (0.2, 0.3, 0.4, 0.5, 0.6),  # V at B
        (1.2, 1.5, 1.6, 2.0, 2.4, 2.5, 3.0, -1.2, -1.5, -1.6, -2.0, -2.5, -3.0),  # omega at B
        (0.1, 0.2, 0.25, 0.3),  # V at C
        (0.1, 0.2, 0.25, 0.4, -0.1, -0.2, -0.25, -0.4),  # omega at C
        (0.4, 0.5, 0.6, 0.8),  # V_max
        (0.5, 0.8, 1.0, 1.2),  # omega_max
    ],
    build=_build,
    describe=_describe,
    acceptable=_friendly,
)


def _by_hand(n: dict, mistake=None) -> list[dict]:
    V_tilde, omega_tilde = rescale(n["V"], n["omega"], n["V_max"], n["omega_max"], mistake)
    return [{"V_tilde": V_tilde, "omega_tilde": omega_tilde}]


def _by_hand_reference(n: dict) -> dict:
    V_tilde, omega_tilde = pointwise_speed(n["V"], n["omega"], n["V_max"], n["omega_max"])
    return {"V_tilde": V_tilde, "omega_tilde": omega_tilde}


# --- Cases, properties and pictures (grader only) ---------------------------------------------


def _samples(t):
    return [round(float(v), 12) for v in t]


def _slip_case(label, x, y, theta, t, tol, why=""):
    args = (*[_samples(v) for v in (x, y, theta, t)], tol)
    return Case(label, args, array_args=(0, 1, 2, 3), why=why)


#: The homework's flat cubics (chapter 5), in numpy: the public cases are built in the
#: student's kernel too, where the reference cannot be imported.
HW_T = 15.0
HW_AX, HW_AY = cubic(0.0, 0.0, 5.0, 0.0, HW_T), cubic(0.0, -0.5, 5.0, -0.5, HW_T)
#: An S-bend: (0, 0) to (4, 2) facing +x at both ends, 0.8 m/s, in 8 s.
S_AX, S_AY = cubic(0.0, 0.8, 4.0, 0.8, 8.0), cubic(0.0, 0.0, 2.0, 0.0, 8.0)


def _public_slip():
    P = np.polynomial.polynomial
    t = np.linspace(0.0, 2.0, 5)
    arc = np.linspace(0.0, math.pi / 2, 16)
    hw_t = np.linspace(0.0, HW_T, 11)
    hw_x, hw_y = P.polyval(hw_t, HW_AX), P.polyval(hw_t, HW_AY)
    return (
        _slip_case(
            "along x, facing x",
            *(0.5 * t, 0 * t, 0 * t, t, 0.01),
            why="along its heading of exactly 0 (yd = 0): no slip, drivable",
        ),
        _slip_case(
            "crab: along y, facing x",
            *(0 * t, t, 0 * t, t, 0.05),
            why="sideways (xd = 0) while facing +x: the whole speed is slip, -1 m/s",
        ),
        _slip_case(
            "homework curve, heading held at -pi/2",
            *(hw_x, hw_y, 0 * hw_t - math.pi / 2, hw_t, 0.1),
            why="the homework's path with the heading held at exactly -pi/2: it slips",
        ),
        _slip_case(
            "quarter circle, facing along it",
            *(np.sin(arc), 1 - np.cos(arc), arc, arc, 0.1),
            why="turning, facing along the path: only the one-sided ends differ from 0",
        ),
    )


def _random_plan(rng, min_speed=0.15):
    """A flat cubic between random poses that keeps well away from stopping."""
    while True:
        start = (draw(rng, -3, 3), draw(rng, -3, 3), draw(rng, -3.1, 3.1, 3), draw(rng, 0.3, 1))
        goal = (draw(rng, -3, 3), draw(rng, -3, 3), draw(rng, -3.1, 3.1, 3), draw(rng, 0.3, 1))
        T = draw(rng, 6, 16, 1)
        if math.dist(start[:2], goal[:2]) < 2:
            continue
        traj = plan_unicycle(start, goal, T)
        if not traj.slowest()[0] < min_speed:  # NaN: no interior minimum, the ends are fast
            return traj


def _hidden_slip(rng):
    cases = []
    for i in range(6):
        traj = _random_plan(rng)
        n = int(rng.integers(12, 40))
        t = np.sort(np.concatenate([[0.0, traj.T], rng.uniform(0, traj.T, n - 2)]))
        t = np.unique(np.round(t, 3))
        s = traj.evaluate(t)
        # Half drive along their heading; the others face a fixed angle off it, to the right
        # (a slip to the left, negative) or to the left.
        off = 0.0 if i % 2 == 0 else (-0.5 if i % 4 == 1 else 0.4)
        tol = draw(rng, 0.03, 0.1)
        cases.append(_slip_case(f"hidden {i + 1}", s.x, s.y, s.theta + off, t, tol))
    # Straight along an axis, facing exactly along it (0, pi/2, pi or -pi/2): one velocity
    # component is exactly 0, and cos or sin of the heading is 0 up to rounding.
    heading, (ux, uy) = EXACT_HEADINGS[int(rng.integers(4))]
    t = np.unique(np.round(np.concatenate([[0.0, 4.0], rng.uniform(0, 4, 8)]), 3))
    d = 0.5 * t + 0.05 * t**2  # speeding up
    x0, y0 = draw(rng, -3, 3), draw(rng, -3, 3)
    why = "straight along an axis, heading exactly 0, pi/2, pi or -pi/2: drivable"
    cases.append(
        _slip_case(
            "hidden on an axis", x0 + ux * d, y0 + uy * d, 0 * t + heading, t, 0.01, why=why
        )
    )
    return cases


def _slip_parts(case, got):
    if not isinstance(got, list) or len(got) != 2:
        return None, "expected (residual, drivable)"
    r, problem = as_array(got[0])
    n = len(case.args[3])
    if r is None:
        return None, f"residual: {problem}"
    if r.shape != (n,) or not np.all(np.isfinite(r)):
        return None, f"expected {n} finite residuals, one per sample; got shape {r.shape}"
    if not is_verdict(got[1]):
        return None, f"drivable: expected True or False; got {fmt(got[1])}"
    return (r, bool(got[1])), ""


def _verdict_property(case, got):
    """The verdict must follow from the returned residual and the tolerance."""
    parts, problem = _slip_parts(case, got)
    if parts is None:
        return False, problem
    r, ok = parts
    tol = case.args[4]
    worst = float(np.max(np.abs(r)))
    if ok != (worst <= tol):
        return False, (
            f"your residual reaches {fmt(worst)} m/s against the tolerance {fmt(tol)}, but your "
            f"verdict is drivable = {ok}"
        )
    return True, "the verdict follows from the residual"


def _slip_picture(case, got, expected):
    parts, _ = _slip_parts(case, got)
    if parts is None:
        return None
    t, tol = np.asarray(case.args[3]), case.args[4]
    series = [
        Series(t, parts[0], "your residual", markers=True),
        Series(t, expected[0], "reference", "reference"),
        Series(t[[0, -1]], [tol, tol], "+- tolerance", "limit"),
        Series(t[[0, -1]], [-tol, -tol], "", "limit"),
    ]
    panel = Panel("t [s]", "xd sin(theta) - yd cos(theta) [m/s]", series, title="side slip")
    note = f"drivable: yours {parts[1]}, reference {expected[1]}"
    return Picture(f"4.1 side_slip, {case.label}: your residual", [panel], note)


def _rescale_case(label, V, omega, v_max, omega_max, why=""):
    return Case(label, (list(V), list(omega), v_max, omega_max), array_args=(0, 1), why=why)


def _hidden_rescale(rng):
    cases = []
    for i in range(6):
        n = int(rng.integers(4, 9))
        V = [draw(rng, 0.05, 1.5) for _ in range(n)]
        omega = [0.0 if rng.random() < 0.25 else draw(rng, -3, 3) for _ in range(n)]
        omega[i % n] = 0.0  # every case drives straight somewhere
        v_max, w_max = draw(rng, 0.3, 1.0), draw(rng, 0.4, 1.5)
        why = f"omega exactly 0 at sample {i % n}: no turn-rate limit there"
        cases.append(_rescale_case(f"hidden {i + 1}", V, omega, v_max, w_max, why))
    # A straight stretch between two turns, and a path straight throughout; some samples
    # faster than V_max, some slower.
    v_max, w_max = draw(rng, 0.4, 0.8), draw(rng, 0.4, 1.2)
    V = [draw(rng, 0.1, 0.35), *(draw(rng, 0.9, 1.4) for _ in range(3)), draw(rng, 0.1, 0.35)]
    omega = [draw(rng, 1.5, 3), 0.0, 0.0, 0.0, draw(rng, -3, -1.5)]
    why = "a straight stretch: omega = 0 at three samples in a row, between turns both ways"
    cases.append(_rescale_case("hidden straight stretch", V, omega, v_max, w_max, why))
    V = [draw(rng, 0.1, 1.2) for _ in range(5)]
    why = "straight throughout: omega = 0 at every sample, only V_max binds"
    cases.append(_rescale_case("hidden straight", V, [0.0] * 5, v_max, w_max, why))
    return cases


def _rescaled(case, got, finite=True):
    """``(V_tilde, omega_tilde)`` as arrays of one entry per sample (finite, unless not
    ``finite``: a picture shows a NaN too)."""
    if not isinstance(got, list) or len(got) != 2:
        return None, "expected (V_tilde, omega_tilde)"
    n = len(case.args[0])
    out = []
    for name, g in zip(("V_tilde", "omega_tilde"), got):
        arr, problem = as_array(g)
        if arr is None or arr.shape != (n,) or (finite and not np.all(np.isfinite(arr))):
            return None, problem or f"{name} must be {n} finite numbers; got {fmt(g)}"
        out.append(arr)
    return out, ""


def _limits_property(case, got):
    parts, problem = _rescaled(case, got)
    if parts is None:
        return False, problem
    (Vt, wt), (V, _, v_max, w_max) = parts, case.args
    for i in range(len(V)):
        if Vt[i] > min(V[i], v_max) * (1 + 1e-9):
            return False, (
                f"at sample {i} your speed {fmt(Vt[i])} exceeds min(V, V_max) = "
                f"{fmt(min(V[i], v_max))}: it sped up or broke the speed limit"
            )
        if abs(wt[i]) > w_max * (1 + 1e-9):
            return False, f"at sample {i} your turn rate {fmt(wt[i])} exceeds omega_max {w_max}"
    return True, "never faster than before, within both limits"


def _curvature_property(case, got):
    parts, problem = _rescaled(case, got)
    if parts is None:
        return False, problem
    (Vt, wt), (V, omega, _, _) = parts, case.args
    for i in range(len(V)):
        if Vt[i] <= 0:
            return False, f"at sample {i} your speed {fmt(Vt[i])} is not positive"
        kappa, yours = omega[i] / V[i], wt[i] / Vt[i]
        if abs(yours - kappa) > 1e-6 * (1 + abs(kappa)):
            return False, (
                f"at sample {i} your omega~ / V~ = {fmt(yours)} but the path's curvature is "
                f"omega / V = {fmt(kappa)}: the robot would leave the path"
            )
    return True, "the same path: omega~ / V~ = omega / V"


def _speed_panels(V, omega, v_max, w_max, yours, reference_values=None):
    x = np.arange(len(V), dtype=float)
    ticks = (list(x), [str(i) for i in range(len(V))])
    speeds = [
        Series(x, np.asarray(V, float), "original V", "given", markers=True),
        Series(x, np.asarray(yours[0], float), "your V~", markers=True),
        Series(x[[0, -1]], [v_max, v_max], "V_max", "limit"),
    ]
    turns = [
        Series(x, np.asarray(omega, float), "original omega", "given", markers=True),
        Series(x, np.asarray(yours[1], float), "your omega~", markers=True),
        Series(x[[0, -1]], [w_max, w_max], "+- omega_max", "limit"),
        Series(x[[0, -1]], [-w_max, -w_max], "", "limit"),
    ]
    if reference_values is not None:
        speeds.insert(2, Series(x, reference_values[0], "reference V~", "reference"))
        turns.insert(2, Series(x, reference_values[1], "reference omega~", "reference"))
    return [
        Panel("sample", "speed [m/s]", speeds, title="speed", xticks=ticks),
        Panel("sample", "turn rate [rad/s]", turns, title="turn rate", xticks=ticks),
    ]


def _rescale_picture(case, got, expected):
    parts, _ = _rescaled(case, got, finite=False)
    if parts is None:
        return None
    V, omega, v_max, w_max = case.args
    panels = _speed_panels(V, omega, v_max, w_max, parts, expected)
    return Picture(f"4.3 rescale_speed, {case.label}: your speeds and turn rates", panels)


def _by_hand_picture(n, values):
    """The student's V~ and omega~ at A, B, C against the original values and the limits."""
    yours = [values.get("V_tilde"), values.get("omega_tilde")]
    arrays = [as_array(v)[0] for v in yours]
    if any(a is None or a.shape != (3,) for a in arrays):
        return None
    panels = _speed_panels(n["V"], n["omega"], n["V_max"], n["omega_max"], arrays)
    for p in panels:
        p.xticks = ([0.0, 1.0, 2.0], list(POINTS))
        p.xlabel = "point"
    return Picture("4.2 your speeds and turn rates at A, B and C", panels)


def _hidden_clock(rng):
    cases = []
    for i in range(6):
        n = int(rng.integers(4, 12))
        steps = [draw(rng, 0.05, 1.0) for _ in range(n - 1)]
        s = [0.0, *np.round(np.cumsum(steps), 2).tolist()]
        V = [draw(rng, 0.1, 1.2) for _ in range(n)]
        cases.append(Case(f"hidden {i + 1}", (s, V), array_args=(0, 1)))
    return cases


def _tau(case, got):
    arr, problem = as_array(got)
    n = len(case.args[0])
    if arr is None or arr.shape != (n,) or not np.all(np.isfinite(arr)):
        return None, problem or f"expected {n} finite times, one per sample; got {fmt(got)}"
    return arr, ""


def _clock_start_property(case, got):
    tau, problem = _tau(case, got)
    if tau is None:
        return False, problem
    if abs(tau[0]) > 1e-12:
        return False, f"your clock starts at tau = {fmt(tau[0])} s, not at 0"
    if np.any(np.diff(tau) <= 0):
        i = int(np.flatnonzero(np.diff(tau) <= 0)[0])
        return False, f"your clock does not advance from sample {i} to {i + 1}"
    return True, "starts at 0 and advances"


def _clock_bounds_property(case, got):
    """Each step takes between ds / (the faster end's speed) and ds / (the slower end's)."""
    tau, problem = _tau(case, got)
    if tau is None:
        return False, problem
    s, V = np.asarray(case.args[0], float), np.asarray(case.args[1], float)
    ds, dt = np.diff(s), np.diff(tau)
    lo, hi = ds / np.maximum(V[1:], V[:-1]), ds / np.minimum(V[1:], V[:-1])
    bad = (dt < lo * (1 - 1e-9)) | (dt > hi * (1 + 1e-9))
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        return False, (
            f"from s = {fmt(s[i])} to {fmt(s[i + 1])} m your clock advances {fmt(dt[i])} s, "
            f"but at speeds between {fmt(V[i])} and {fmt(V[i + 1])} m/s that takes between "
            f"{fmt(lo[i])} and {fmt(hi[i])} s"
        )
    return True, "every step takes a time the speeds allow"


def _clock_picture(case, got, expected):
    tau, _ = _tau(case, got)
    if tau is None:
        return None
    s = np.asarray(case.args[0], float)
    panel = Panel(
        "arc length s [m]",
        "tau [s]",
        [
            Series(s, tau, "your clock", markers=True),
            Series(s, expected[0], "reference", "reference"),
        ],
        title="the new clock",
    )
    return Picture(f"4.4 new_clock, {case.label}: your tau(s)", [panel])


REF_RESCALE_SRC = """
def rescale_speed(V, omega, v_max, omega_max):
    V, omega = np.asarray(V, dtype=float), np.asarray(omega, dtype=float)
    turn = np.abs(omega)
    turning = np.full(V.shape, np.inf)
    np.divide(omega_max * V, turn, out=turning, where=turn > 0)
    V_tilde = np.minimum(np.minimum(V, v_max), turning)
    return V_tilde, omega * (V_tilde / V)
"""
REF_CLOCK_SRC = """
def new_clock(s, V_tilde):
    s, f = np.asarray(s, dtype=float), 1.0 / np.asarray(V_tilde, dtype=float)
    return np.concatenate([[0.0], np.cumsum(np.diff(s) * (f[1:] + f[:-1]) / 2)])
"""


def _trajectory(ax, ay, T):
    coeffs = np.stack([np.asarray(ax, float), np.asarray(ay, float)], axis=-1)[None]
    return UnicycleTrajectory([0.0, float(T)], coeffs)


def _clocks_reference(ax, ay, T, v_max, omega_max):
    traj = _trajectory(ax, ay, T)
    c = pointwise_clock(traj, v_max, omega_max)
    return c.length, c.T, required_stretch(traj, v_max, omega_max) * T


def _clocks_case(label, ax, ay, T, v_max, omega_max, why=""):
    args = ([float(a) for a in ax], [float(a) for a in ay], float(T), v_max, omega_max)
    return Case(label, args, array_args=(0, 1), why=why)


def _public_clocks():
    return (
        _clocks_case(
            "homework, V_max = 0.5, omega_max = 1",
            *(HW_AX, HW_AY, HW_T, 0.5, 1.0),
            why="the lesson's homework: 8.494 m, 20.11 s against 27.04 s",
        ),
        _clocks_case(
            "homework, V_max = 1, omega_max = 0.5",
            *(HW_AX, HW_AY, HW_T, 1.0, 0.5),
            why="the same path with only the turn-rate limit binding",
        ),
        _clocks_case(
            "S-bend, V_max = 0.6, omega_max = 0.8",
            *(S_AX, S_AY, 8.0, 0.6, 0.8),
            why="turns both ways, and T = 8 s (not 15)",
        ),
    )


def _hidden_clocks(rng):
    cases = []
    while len(cases) < 4:
        traj = _random_plan(rng)
        v_max, w_max = draw(rng, 0.3, 1.0), draw(rng, 0.3, 1.2)
        if required_stretch(traj, v_max, w_max) < 1.05:
            continue  # nothing to slow down: no comparison to make
        label = f"hidden {len(cases) + 1}"
        cases.append(_clocks_case(label, traj.ax, traj.ay, traj.T, v_max, w_max))
    # Straight along an axis, at an exact heading: omega = 0 throughout, and only the speed
    # limit binds.
    heading, (ux, uy) = EXACT_HEADINGS[int(rng.integers(4))]
    v0, vf, T = draw(rng, 0.3, 0.6), draw(rng, 0.3, 0.6), draw(rng, 6, 14, 1)
    d = round(draw(rng, 1.2, 1.6) * (v0 + vf) / 2 * T, 2)  # faster in the middle than at the ends
    x0, y0 = draw(rng, -3, 3), draw(rng, -3, 3)
    ax = cubic(x0, ux * v0 + 0.0, x0 + ux * d, ux * vf + 0.0, T)
    ay = cubic(y0, uy * v0 + 0.0, y0 + uy * d, uy * vf + 0.0, T)
    v_max = round(0.8 * float(np.max(np.hypot(*_speeds(ax, ay, T)))), 2)
    why = "straight along an axis: omega = 0 throughout, only the speed limit binds"
    cases.append(_clocks_case("hidden straight", ax, ay, T, v_max, draw(rng, 0.3, 1.2), why))
    return cases


def _speeds(ax, ay, T, n=2001):
    """xd and yd of the flat trajectory (ax, ay) at n times over [0, T]."""
    P = np.polynomial.polynomial
    t = np.linspace(0.0, T, n)
    return P.polyval(t, P.polyder(ax)), P.polyval(t, P.polyder(ay))


def _clocks_parts(got):
    if not isinstance(got, list) or len(got) != 3:
        return None, "expected (L, T_slow, T_uniform)"
    out = []
    for name, g in zip(("L", "T_slow", "T_uniform"), got):
        arr, problem = as_array(g)
        if arr is None or arr.size != 1 or not np.isfinite(arr).all():
            return None, problem or f"{name} must be one finite number; got {fmt(g)}"
        out.append(float(arr.ravel()[0]))
    return out, ""


def _order_property(case, got):
    """Never faster than the original clock, never slower than the uniform stretch."""
    parts, problem = _clocks_parts(got)
    if parts is None:
        return False, problem
    _, T_slow, T_uniform = parts
    T = case.args[2]
    if not T * (1 - 1e-4) <= T_slow <= T_uniform * (1 + 1e-4):
        return False, (
            f"T_slow = {fmt(T_slow)} s should lie between the original T = {fmt(T)} s and "
            f"T_uniform = {fmt(T_uniform)} s"
        )
    return True, "T <= T_slow <= T_uniform"


def _length_property(case, got):
    parts, problem = _clocks_parts(got)
    if parts is None:
        return False, problem
    ax, ay, T = case.args[:3]
    chord = math.hypot(
        float(np.polynomial.polynomial.polyval(T, ax)) - ax[0],
        float(np.polynomial.polynomial.polyval(T, ay)) - ay[0],
    )
    if parts[0] < chord * (1 - 1e-6):
        return False, f"L = {fmt(parts[0])} m is shorter than the straight line, {fmt(chord)} m"
    return True, "the path is at least as long as the straight line"


SLIP_TOL = Tol(rtol=1e-9, atol=1e-9)
HAND_TOL = Tol(rtol=1e-3, atol=1e-6)
SAMPLED = Tol(rtol=1e-4, atol=1e-6)

EXERCISE = Exercise(
    key="ex4",
    title="Exercise 4: is this motion drivable, and how fast may it go?",
    filename="ex4_drivable.ipynb",
    numbers=NUMBERS,
    questions=(
        FunctionQuestion(
            qid="4.1",
            title="side_slip of sampled motion",
            points=2,
            name="side_slip",
            signature="side_slip(x, y, theta, t, tol)",
            outputs=(Output("residual", SLIP_TOL), Output("drivable", Tol(0.0, 0.0))),
            reference=lambda x, y, theta, t, tol: (
                side_slip(x, y, theta, t),
                bool(np.max(np.abs(side_slip(x, y, theta, t))) <= tol),
            ),
            public=_public_slip(),
            hidden=_hidden_slip,
            properties=(Property("verdict follows from the residual", _verdict_property),),
            mistakes=(NO_TIME_STEP, SIGNED_SLIP),
            wrong=_slip_wrong,
            picture=_slip_picture,
        ),
        ValueQuestion(
            qid="4.2",
            title="slowing down by hand at three points",
            points=2,
            items=(
                Item("V_tilde", "new speed at A, B, C [m/s]", HAND_TOL, True, POINTS),
                Item("omega_tilde", "new turn rate at A, B, C [rad/s]", HAND_TOL, True, POINTS),
            ),
            answers=_by_hand,
            mistakes=RESCALING,
            reference=_by_hand_reference,
            picture=_by_hand_picture,
        ),
        FunctionQuestion(
            qid="4.3",
            title="rescale_speed: slow down only where needed",
            points=2,
            name="rescale_speed",
            signature="rescale_speed(V, omega, v_max, omega_max)",
            outputs=(Output("V_tilde", SLIP_TOL), Output("omega_tilde", SLIP_TOL)),
            reference=pointwise_speed,
            public=(
                _rescale_case(
                    "the three points of the lesson",
                    *([0.9, 0.2, 0.3], [0.0, 1.6, -0.2], 0.5, 1.0),
                    why="omega = 0 at A (straight, too fast); the turn-rate limit binds at B",
                ),
                _rescale_case(
                    "straight, then turning both ways",
                    *([0.4, 1.2, 0.9, 0.6, 0.3], [0.0, 0.0, -1.5, 0.3, 2.0], 1.0, 0.6),
                    why="omega = 0 at two samples in a row, then turns of both signs",
                ),
            ),
            hidden=_hidden_rescale,
            properties=(
                Property("slower only, within both limits", _limits_property),
                Property("the same path", _curvature_property),
            ),
            mistakes=(*RESCALING, ZERO_OVER_ZERO),
            wrong=_rescale_wrong,
            picture=_rescale_picture,
        ),
        FunctionQuestion(
            qid="4.4",
            title="new_clock from the arc length",
            points=2,
            name="new_clock",
            signature="new_clock(s, V_tilde)",
            outputs=(Output("tau", SLIP_TOL),),
            reference=arc_length_clock,
            public=(
                Case(
                    "2 m at 0.5 m/s, then 1 m",
                    ([0.0, 2.0, 3.0], [0.5, 0.5, 1.0]),
                    (0, 1),
                    why="steps of 2 m and 1 m: each step takes its own length",
                ),
                Case(
                    "speeding up and slowing down",
                    ([0.0, 0.5, 1.0, 2.0, 2.5], [0.25, 0.5, 1.0, 0.5, 0.2]),
                    (0, 1),
                    why="the speed differs at the two ends of every step: trapezoids",
                ),
            ),
            hidden=_hidden_clock,
            properties=(
                Property("starts at 0 and advances", _clock_start_property),
                Property("every step as long as its speeds allow", _clock_bounds_property),
            ),
            mistakes=(INTEGRATED_SPEED, LEFT_SUM),
            wrong=_clock_wrong,
            picture=_clock_picture,
        ),
        FunctionQuestion(
            qid="4.5",
            title="compare_clocks: pointwise against uniform",
            points=2,
            name="compare_clocks",
            signature="compare_clocks(ax, ay, T, v_max, omega_max)",
            outputs=(Output("L", SAMPLED), Output("T_slow", SAMPLED), Output("T_uniform", SAMPLED)),
            reference=_clocks_reference,
            public=_public_clocks(),
            hidden=_hidden_clocks,
            properties=(
                Property("T <= T_slow <= T_uniform", _order_property),
                Property("at least the straight line", _length_property),
            ),
            isolate={"rescale_speed": REF_RESCALE_SRC, "new_clock": REF_CLOCK_SRC},
        ),
    ),
)
