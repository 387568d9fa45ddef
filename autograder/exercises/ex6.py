"""Exercise 6: closing the loop (chapter 9).

The chapter's tracking law (by hand, with per-student numbers, then as a vectorised function),
one receding-horizon re-plan, and the closed loop under the chapter's seeded pushes, which must
end within the chapter's 0.15 m of the goal where open loop drifts, over hidden seeds.
"""

from __future__ import annotations

import math
from functools import cache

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
from ._common import EXACT_HEADINGS, cubic, draw

tracking_law = reference("tracking_law")
tracking_errors = reference("tracking_errors")
replan = reference("replan")
plan_unicycle = reference("plan_unicycle")
reference_at = reference("reference_at")
unicycle_step = reference("unicycle_step")
Disturbance = reference("Disturbance")

#: The chapter's gains (kx, ky, ktheta), its pushes and its homework run.
GAINS = (2.0, 8.0, 4.0)
WIND, SIGMA = (0.03, 0.0, 0.0), 0.05
START, GOAL, T_HW = (0.0, 0.0, -math.pi / 2, 0.5), (5.0, 5.0, -math.pi / 2, 0.5), 15.0
#: The chapter's claim: both closed loops end within this distance of the goal [m].
WITHIN = 0.15
MIN_HORIZON = 1.0

# --- Named mistakes, and the one computation that makes each ----------------------------------

WORLD_FRAME = Mistake(
    "error-in-world-frame",
    "error in the world frame",
    "Your e_x and e_y are x_r - x and y_r - y in the world's axes, but the law needs the "
    "error seen from the robot: ahead of it and to its left.",
    "Rotate (x_r - x, y_r - y) by -theta: e_x = cos(theta) dx + sin(theta) dy, and e_y likewise.",
)
CROSS_TRACK_SIGN = Mistake(
    "cross-track-sign",
    "e_y to the right instead of the left",
    "Your cross-track error has the opposite sign: e_y is positive when the reference is to the "
    "robot's left, so the robot steers away from it.",
    "A robot facing +x with the reference at larger y has the reference to its left: e_y > 0.",
)
UNSCALED_TURN = Mistake(
    "turn-correction-unscaled",
    "turn correction not multiplied by V_r",
    "Your turn-rate correction ky e_y + ktheta sin(e_theta) is not multiplied by the reference "
    "speed V_r.",
    "omega = omega_r + V_r (ky e_y + ktheta sin(e_theta)): a slower reference turns gentler.",
)
FULL_HORIZON = Mistake(
    "replan-full-horizon",
    "re-planned over the whole T",
    "Your plan runs over the whole duration T again, not over the time that remains until the "
    "goal is due, so the robot arrives late.",
    "At time t, T - t seconds remain.",
)
GOAL_NOT_AHEAD = Mistake(
    "replan-goal-not-ahead",
    "short horizon aimed at the goal itself",
    "With less than MIN_HORIZON left, your plan stretches to MIN_HORIZON but still ends at the "
    "goal, so it reaches the goal after it is due.",
    "Over the longer horizon, aim at where the goal would be by then if it kept moving at its "
    "own speed and heading.",
)
OPEN_LOOP = Mistake(
    "loop-left-open",
    "the plan's inputs replayed, not tracked",
    "Your loop sends the reference's V_r and omega_r whatever the measured pose, which is open "
    "loop: the pushes add up and the robot drifts.",
    "Give tracking_law the measured pose at every step.",
)
LAW_MISTAKES = (WORLD_FRAME, CROSS_TRACK_SIGN, UNSCALED_TURN)


def law(ref, pose, gains, mistake=None):
    """``((e_x, e_y, e_theta), (V, omega))`` of the tracking law, or as ``mistake`` has it."""
    ref, pose = np.asarray(ref, dtype=float), np.asarray(pose, dtype=float)
    xr, yr, thr, Vr, wr = np.moveaxis(ref, -1, 0)
    x, y, th = np.moveaxis(pose, -1, 0)
    dx, dy = xr - x, yr - y
    c, s = np.cos(th), np.sin(th)
    ex, ey = (dx, dy) if mistake is WORLD_FRAME else (c * dx + s * dy, -s * dx + c * dy)
    if mistake is CROSS_TRACK_SIGN:
        ey = -ey
    eth = np.angle(np.exp(1j * (thr - th)))
    kx, ky, kth = gains
    correction = ky * ey + kth * np.sin(eth)
    V = Vr * np.cos(eth) + kx * ex
    omega = wr + (correction if mistake is UNSCALED_TURN else Vr * correction)
    return (ex, ey, eth), (V, omega)


def _law_wrong(mistake, ref, pose, gains):
    return [law(ref, pose, gains, mistake)[1]]


def horizon_and_target(goal, t, T, mistake=None):
    """The re-plan's horizon and where it aims (as :func:`trajgen.replan`, or a mistake's)."""
    x, y, th, V = goal
    remaining = T if mistake is FULL_HORIZON else T - t
    horizon = max(remaining, MIN_HORIZON)
    ahead = 0.0 if mistake is GOAL_NOT_AHEAD else V * (horizon - remaining)
    return horizon, (x + ahead * math.cos(th), y + ahead * math.sin(th), th, V)


def flat_cubics(start, goal, T):
    """``(ax, ay)``: the flat cubics from ``(x, y, theta, V)`` to another over T (chapter 5)."""
    (x0, y0, th0, V0), (xf, yf, thf, Vf) = start, goal
    ax = cubic(x0, V0 * math.cos(th0), xf, Vf * math.cos(thf), T)
    ay = cubic(y0, V0 * math.sin(th0), yf, Vf * math.sin(thf), T)
    return ax, ay


def _replan_wrong(mistake, pose, speed, goal, t, T):
    horizon, target = horizon_and_target(goal, t, T, mistake)
    return [flat_cubics((*pose, speed), target, horizon)]


def _replan_reference(pose, speed, goal, t, T):
    plan = replan(pose, speed, goal, T - t, MIN_HORIZON)
    return plan.ax, plan.ay


# --- The by-hand numbers (6.1) ------------------------------------------------------------------

HEADINGS = {"pi/2": math.pi / 2, "pi": math.pi, "-pi/2": -math.pi / 2}
FACING = {"pi/2": "facing +y", "pi": "facing -x", "-pi/2": "facing -y"}


def _build(picked) -> dict:
    x, y, heading, dx, dy, dth, Vr, wr = picked
    th = HEADINGS[heading]
    return {
        "pose": [float(x), float(y), th],
        "reference": [x + dx, y + dy, th + dth, Vr, wr],
        "heading": heading,
        "dtheta": dth,
    }


def _by_hand(n: dict, mistake=None) -> list[dict]:
    errors, commands = law(n["reference"], n["pose"], GAINS, mistake)
    return [{"errors": np.array(errors, dtype=float), "commands": np.array(commands, dtype=float)}]


def _by_hand_reference(n: dict) -> dict:
    errors = tracking_errors(n["reference"], n["pose"])
    commands = tracking_law(n["reference"], n["pose"], *GAINS)
    return {"errors": np.array(errors, dtype=float), "commands": np.array(commands, dtype=float)}


def _num(v) -> str:
    return f"{v:g}"


def _describe(n: dict) -> list[str]:
    x, y, _ = n["pose"]
    xr, yr, _, Vr, wr = n["reference"]
    h, d = n["heading"], n["dtheta"]
    return [
        f"question 6.1: the robot at x = {_num(x)}, y = {_num(y)}, theta = {h} ({FACING[h]});",
        f"              the reference at x_r = {_num(xr)}, y_r = {_num(yr)}, theta_r = {h} "
        f"{'+' if d > 0 else '-'} {_num(abs(d))}, with V_r = {_num(Vr)} m/s and omega_r = "
        f"{_num(wr)} rad/s; gains kx = 2, ky = 8, ktheta = 4",
    ]


NUMBERS = Numbers(
    default=_build([2, 1, "pi/2", -0.2, 0.3, 0.1, 0.8, 0.2]),
    choices=[
        (-2, -1, 0, 1, 2),  # x
        (-2, -1, 0, 1, 2),  # y
        tuple(HEADINGS),  # the robot's heading
        (-0.3, -0.2, -0.1, 0.1, 0.2, 0.3),  # x_r - x
        (-0.3, -0.2, -0.1, 0.1, 0.2, 0.3),  # y_r - y
        (-0.2, -0.1, 0.1, 0.2),  # theta_r - theta
        (0.5, 0.8, 1.2, 1.5),  # V_r
        (-0.4, -0.2, 0.2, 0.4),  # omega_r
    ],
    build=_build,
    describe=_describe,
)

# --- Cases, properties and pictures (grader only) ----------------------------------------------


def _law_case(label, ref, poses, gains, meta=None, why=""):
    args = (list(ref), [list(p) for p in poses], list(gains))
    return Case(label, args, (0, 1), meta or {}, why=why)


def _hidden_law(rng):
    """One reference, several robots: the first on it, the second displaced to its left."""
    cases = []
    for i in range(5):
        xr, yr, thr = draw(rng, -3, 3), draw(rng, -3, 3), draw(rng, -3.1, 3.1, 3)
        ref = [xr, yr, thr, draw(rng, 0.2, 1.5), draw(rng, -0.8, 0.8)]
        d = 0.2
        left = [round(xr - d * math.sin(thr), 12), round(yr + d * math.cos(thr), 12), thr]
        others = [[draw(rng, -3, 3), draw(rng, -3, 3), draw(rng, -3.1, 3.1, 3)] for _ in range(3)]
        gains = [draw(rng, 0.5, 3), draw(rng, 2, 10), draw(rng, 1, 6)]
        meta = {"on": 0, "left": 1, "d": d}
        cases.append(_law_case(f"hidden {i + 1}", ref, [ref[:3], left, *others], gains, meta))
    # Headings of exactly 0, pi/2, pi or -pi/2, where a cos or sin is 0 (up to rounding): the
    # reference facing along an axis, robots on either side of it, straight behind it, and
    # facing the other way (theta_r - theta = pi exactly, or -pi).
    thr, (ux, uy) = EXACT_HEADINGS[int(rng.integers(4))]
    xr, yr, d, behind = draw(rng, -3, 3), draw(rng, -3, 3), 0.2, draw(rng, 0.1, 0.5)
    ref = [xr, yr, thr, draw(rng, 0.2, 1.5), draw(rng, -0.8, 0.8)]
    left = [round(xr - d * uy, 12) + 0.0, round(yr + d * ux, 12) + 0.0, thr]
    right = [round(xr + d * uy, 12) + 0.0, round(yr - d * ux, 12) + 0.0, thr]
    back = [round(xr - behind * ux, 12) + 0.0, round(yr - behind * uy, 12) + 0.0, thr]
    reverse = [xr, yr, EXACT_HEADINGS[(EXACT_HEADINGS.index((thr, (ux, uy))) + 2) % 4][0]]
    gains = [draw(rng, 0.5, 3), draw(rng, 2, 10), draw(rng, 1, 6)]
    why = "the reference heading exactly 0, pi/2, pi or -pi/2; a robot facing the other way"
    meta = {"on": 0, "left": 1, "d": d}
    poses = [ref[:3], left, right, back, reverse]
    cases.append(_law_case("hidden exact headings", ref, poses, gains, meta, why))
    return cases


def _commands(case, got):
    if not isinstance(got, list) or len(got) != 2:
        return None, "expected (V, omega)"
    n = len(case.args[1])
    out = []
    for name, g in zip(("V", "omega"), got):
        arr, problem = as_array(g)
        if arr is None or arr.shape != (n,) or not np.all(np.isfinite(arr)):
            return None, problem or f"{name} must hold {n} finite commands, one per robot"
        out.append(arr)
    return out, ""


def _on_reference_property(case, got):
    parts, problem = _commands(case, got)
    if parts is None:
        return False, problem
    i, (_, _, _, Vr, wr) = case.meta["on"], case.args[0]
    V, omega = parts[0][i], parts[1][i]
    if abs(V - Vr) > 1e-9 * (1 + abs(Vr)) or abs(omega - wr) > 1e-9 * (1 + abs(wr)):
        return False, (
            f"a robot exactly on the reference gets V = {fmt(V)}, omega = {fmt(omega)}, not "
            f"the reference's V_r = {fmt(Vr)}, omega_r = {fmt(wr)}"
        )
    return True, "on the reference, the reference's inputs"


def _steers_back_property(case, got):
    """A robot beside the reference, facing the same way, turns towards it."""
    parts, problem = _commands(case, got)
    if parts is None:
        return False, problem
    i, wr = case.meta["left"], case.args[0][4]
    omega = parts[1][i]
    if not omega < wr:
        return False, (
            f"a robot {case.meta['d']} m to the left of the reference, facing its way, gets "
            f"omega = {fmt(omega)} >= omega_r = {fmt(wr)}: it turns away from the reference"
        )
    return True, "a robot to the left of the reference turns right, towards it"


def _arcs(poses, V, omega, h=0.5, n=11):
    """Where constant commands take each robot over ``h`` seconds, sampled along the arc."""
    tracks = []
    for p, v, w in zip(poses, V, omega):
        tracks.append(np.array([unicycle_step(p, v, w, s) for s in np.linspace(0.0, h, n)]))
    return tracks


def _poses_arrows(poses, label, role="student"):
    p = np.asarray(poses, float).reshape(-1, 3)
    return Arrows(p[:, 0], p[:, 1], np.cos(p[:, 2]), np.sin(p[:, 2]), label, role)


def _law_panel(ref, poses, V, omega, ref_commands=None):
    panel = Panel("x [m]", "y [m]", equal=True, title="where the commands take each robot in 0.5 s")
    for k, track in enumerate(_arcs(poses, V, omega)):
        panel.series.append(Series(track[:, 0], track[:, 1], "your commands" if k == 0 else ""))
    if ref_commands is not None:
        for k, track in enumerate(_arcs(poses, *ref_commands)):
            label = "the reference's commands" if k == 0 else ""
            panel.series.append(Series(track[:, 0], track[:, 1], label, "reference"))
    panel.arrows = [
        _poses_arrows(poses, "robots"),
        _poses_arrows(ref[:3], "reference pose", "given"),
    ]
    return panel


def _law_picture(case, got, expected):
    parts, _ = _commands(case, got)
    if parts is None:
        return None
    ref, poses = case.args[0], case.args[1]
    panel = _law_panel(ref, poses, *parts, ref_commands=expected)
    return Picture(f"6.2 tracking_law, {case.label}: your commands", [panel])


def _by_hand_picture(n, values):
    commands, _ = as_array(values.get("commands"))
    if commands is None or commands.shape != (2,) or not np.all(np.isfinite(commands)):
        return None
    panel = _law_panel(n["reference"], [n["pose"]], [commands[0]], [commands[1]])
    return Picture("6.1 where your commands take the robot in 0.5 s", [panel])


def _replan_case(label, pose, speed, goal, t, T, why=""):
    return Case(label, (list(pose), speed, list(goal), t, T), why=why)


def _hidden_replan(rng):
    cases = []
    for i in range(5):
        goal = [draw(rng, -4, 4), draw(rng, -4, 4), draw(rng, -3.1, 3.1, 3), draw(rng, 0.3, 1)]
        T = draw(rng, 8, 20, 1)
        t = round(T - (draw(rng, 0.1, 0.9) if i % 2 else draw(rng, 2, T - 1)), 2)
        pose = [draw(rng, -4, 4), draw(rng, -4, 4), draw(rng, -3.1, 3.1, 3)]
        cases.append(_replan_case(f"hidden {i + 1}", pose, draw(rng, 0.2, 1), goal, t, T))
    # Due now: no time remains (t = T), so the whole horizon is MIN_HORIZON; and T not 15.
    goal = [draw(rng, -4, 4), draw(rng, -4, 4), draw(rng, -3.1, 3.1, 3), draw(rng, 0.3, 1)]
    pose = [draw(rng, -4, 4), draw(rng, -4, 4), draw(rng, -3.1, 3.1, 3)]
    T = draw(rng, 8, 20, 1)
    why = "t = T: no time remains (not a division by 0), plan over MIN_HORIZON"
    cases.append(_replan_case("hidden due now", pose, draw(rng, 0.2, 1), goal, T, T, why))
    return cases


def _plan(got):
    if not isinstance(got, list) or len(got) != 2:
        return None, "expected (ax, ay)"
    out = []
    for name, g in zip(("ax", "ay"), got):
        arr, problem = as_array(g)
        if arr is None or arr.ndim != 1 or not np.all(np.isfinite(arr)) or arr.size < 2:
            return None, problem or f"{name} must be finite polynomial coefficients"
        out.append(arr)
    return out, ""


def _at(coeffs, tau, k=0):
    P = np.polynomial.polynomial
    return float(P.polyval(tau, P.polyder(coeffs, k)))


def _starts_property(case, got):
    parts, problem = _plan(got)
    if parts is None:
        return False, problem
    (x, y, th), speed = case.args[0], case.args[1]
    have = [_at(parts[0], 0.0), _at(parts[1], 0.0), _at(parts[0], 0.0, 1), _at(parts[1], 0.0, 1)]
    want = [x, y, speed * math.cos(th), speed * math.sin(th)]
    for name, h, w in zip(("x", "y", "xdot", "ydot"), have, want):
        if abs(h - w) > 1e-7 * (1 + abs(w)):
            return False, f"at the start of your plan {name} = {fmt(h)}, but the robot has {fmt(w)}"
    return True, "starts at the measured pose, at the given speed"


def _arrives_property(case, got):
    parts, problem = _plan(got)
    if parts is None:
        return False, problem
    horizon, (x, y, th, V) = horizon_and_target(*case.args[2:])
    have = [_at(parts[0], horizon), _at(parts[1], horizon)]
    want = [x, y]
    if any(abs(h - w) > 1e-6 * (1 + abs(w)) for h, w in zip(have, want)):
        return False, (
            f"after {fmt(horizon)} s your plan is at ({fmt(have[0])}, {fmt(have[1])}), but it "
            f"should be at ({fmt(x)}, {fmt(y)}): the goal, or where it will be by then"
        )
    return True, "arrives where the goal is due"


def _replan_picture(case, got, expected):
    parts, _ = _plan(got)
    if parts is None:
        return None
    pose, speed, goal, t, T = case.args
    horizon, _ = horizon_and_target(goal, t, T)
    panel = Panel("x [m]", "y [m]", equal=True, title="the plan from the measured pose")
    for coeffs, label, role, span in (
        (parts, "your plan", "student", max(horizon, T)),
        (expected, "reference plan", "reference", horizon),
    ):
        tau = np.linspace(0.0, span, 201)
        P = np.polynomial.polynomial
        xs, ys = P.polyval(tau, np.asarray(coeffs[0])), P.polyval(tau, np.asarray(coeffs[1]))
        panel.series.append(Series(xs, ys, f"{label}, {fmt(span, 3)} s", role))
    panel.arrows = [
        _poses_arrows([pose], "measured pose", "given"),
        _poses_arrows(goal[:3], "goal", "given"),
    ]
    return Picture(f"6.3 replan, {case.label}: your plan", [panel])


# The closed loop. The grader's reference runs every seed at once with the reference pieces
# (trajgen's plan, reference_at, tracking_law, unicycle_step and Disturbance);
# tests/test_autograder_exercise_computations.py checks it is simulate_unicycle with
# TrackingController.


@cache
def _references(start, goal, T, dt):
    """The plan's reference (x, y, theta, V, omega) at each step's start, and the step."""
    n = int(math.ceil(T / dt - 1e-9))
    h = T / n
    plan = plan_unicycle(start, goal, T)
    return np.array([reference_at(plan, k * h) for k in range(n)]), h


#: Runs already simulated: (case key, seed, closed) -> poses (n + 1, 3).
_RUNS: dict = {}


def _simulate(key, seeds, closed):
    """Poses (len(seeds), n + 1, 3) of the tracker (or of open loop), all seeds at once."""
    refs, h = _references(*key)
    pushes = np.stack([Disturbance(SIGMA, SIGMA, s, WIND).pushes(len(refs), h) for s in seeds])
    poses = np.empty((len(seeds), len(refs) + 1, 3))
    poses[:, 0] = key[0][:3]
    for k, ref in enumerate(refs):
        if closed:
            V, omega = tracking_law(ref, poses[:, k], *GAINS)
        else:
            V, omega = np.full(len(seeds), ref[3]), np.full(len(seeds), ref[4])
        poses[:, k + 1] = unicycle_step(poses[:, k].T, V, omega, h).T + pushes[:, k]
    return poses


def _key(start, goal, T, dt):
    return tuple(float(v) for v in start), tuple(float(v) for v in goal), float(T), float(dt)


def closed_loop_reference(start, goal, T, dt, seeds, closed=True):
    """Poses (len(seeds), n + 1, 3) of each seed's run of the tracker (or of open loop)."""
    key = _key(start, goal, T, dt)
    seeds = [int(s) for s in seeds]
    todo = sorted({s for s in seeds if (key, s, closed) not in _RUNS})
    if todo:
        for s, poses in zip(todo, _simulate(key, todo, closed)):
            _RUNS[key, s, closed] = poses
    return np.stack([_RUNS[key, s, closed] for s in seeds])


def _loop_wrong(mistake, start, goal, T, dt, seeds):
    return [closed_loop_reference(start, goal, T, dt, seeds, closed=False)]


def final_errors(poses, goal) -> np.ndarray:
    return np.hypot(poses[:, -1, 0] - goal[0], poses[:, -1, 1] - goal[1])


def _loop_case(label, seeds, dt, why=""):
    return Case(label, (list(START), list(GOAL), T_HW, dt, list(seeds)), why=why)


def _hidden_loop(rng, per_case=5, cases=4):
    """Seeds whose pushes the reference tracker shakes off well within 0.15 m (a correct loop
    passes with room to spare) and open loop does not (it drifts at least 0.3 m)."""
    out = []
    while len(out) < cases:
        seeds: list[int] = []
        while len(seeds) < per_case:
            draws = [int(s) for s in rng.integers(10, 2**31, 2 * per_case)]
            track = final_errors(closed_loop_reference(START, GOAL, T_HW, 0.1, draws), GOAL)
            drift = final_errors(closed_loop_reference(START, GOAL, T_HW, 0.1, draws, False), GOAL)
            seeds += [s for s, a, b in zip(draws, track, drift) if a <= 0.12 and b >= 0.3]
        out.append(_loop_case(f"hidden {len(out) + 1}", seeds[:per_case], 0.1))
    return out


def _loop_poses(case, got):
    S, n = len(case.args[4]), int(math.ceil(case.args[2] / case.args[3] - 1e-9))
    arr, problem = as_array(got)
    if arr is None or arr.shape != (S, n + 1, 3) or not np.all(np.isfinite(arr)):
        return None, problem or f"expected finite poses of shape ({S}, {n + 1}, 3)"
    return arr, ""


def _within_property(case, got):
    poses, problem = _loop_poses(case, got)
    if poses is None:
        return False, problem
    start, goal, T, dt, seeds = case.args
    mine = final_errors(poses, goal)
    drift = final_errors(closed_loop_reference(start, goal, T, dt, seeds, closed=False), goal)
    worst = int(np.argmax(mine))
    text = (
        f"seed {seeds[worst]}: your closed loop ends {fmt(mine[worst], 3)} m from the goal "
        f"(open loop under the same pushes: {fmt(drift[worst], 3)} m)"
    )
    if mine[worst] > WITHIN:
        return False, f"{text}, more than {WITHIN} m"
    return True, f"every seed within {WITHIN} m; worst {text}"


def _loop_picture(case, got, expected):
    poses, _ = _loop_poses(case, got)
    if poses is None:
        return None
    start, goal, T, dt, seeds = case.args
    drift = closed_loop_reference(start, goal, T, dt, seeds[:1], closed=False)[0]
    ax, ay = flat_cubics(start, goal, T)
    t = np.linspace(0.0, T, 301)
    P = np.polynomial.polynomial
    panel = Panel("x [m]", "y [m]", equal=True, title=f"seed {seeds[0]}")
    panel.series = [
        Series(P.polyval(t, ax), P.polyval(t, ay), "the plan", "given"),
        Series(poses[0, :, 0], poses[0, :, 1], "your closed loop"),
        Series(expected[0][0, :, 0], expected[0][0, :, 1], "reference tracker", "reference"),
        Series(drift[:, 0], drift[:, 1], "open loop", "limit"),
    ]
    panel.points = [Points(np.array([goal[0]]), np.array([goal[1]]), "goal")]
    return Picture(f"6.4 closed_loop, {case.label}: your run against the tracker", [panel])


REF_LAW_SRC = """
def tracking_law(ref, pose, gains):
    ref, pose = np.asarray(ref, dtype=float), np.asarray(pose, dtype=float)
    xr, yr, thr, Vr, wr = np.moveaxis(ref, -1, 0)
    x, y, th = np.moveaxis(pose, -1, 0)
    dx, dy = xr - x, yr - y
    ex = np.cos(th) * dx + np.sin(th) * dy
    ey = -np.sin(th) * dx + np.cos(th) * dy
    eth = np.angle(np.exp(1j * (thr - th)))
    kx, ky, kth = gains
    return Vr * np.cos(eth) + kx * ex, wr + Vr * (ky * ey + kth * np.sin(eth))
"""

HAND_TOL = Tol(rtol=1e-3, atol=1e-4)
TIGHT = Tol(rtol=1e-9, atol=1e-9)

EXERCISE = Exercise(
    key="ex6",
    title="Exercise 6: closing the loop",
    filename="ex6_closed_loop.ipynb",
    numbers=NUMBERS,
    questions=(
        ValueQuestion(
            qid="6.1",
            title="the tracking law by hand",
            points=2,
            items=(
                Item("errors", "e_x, e_y, e_theta", HAND_TOL, True, ("e_x", "e_y", "e_theta")),
                Item("commands", "V, omega", HAND_TOL, True, ("V", "omega")),
            ),
            answers=_by_hand,
            mistakes=LAW_MISTAKES,
            reference=_by_hand_reference,
            picture=_by_hand_picture,
        ),
        FunctionQuestion(
            qid="6.2",
            title="tracking_law, for many robots at once",
            points=3,
            name="tracking_law",
            signature="tracking_law(ref, pose, gains)",
            outputs=(Output("V", TIGHT), Output("omega", TIGHT)),
            reference=lambda ref, pose, gains: tracking_law(ref, pose, *gains),
            public=(
                _law_case(
                    "chapter 9: 0.1 m right of the reference",
                    (1.0, 0.0, 0.0, 1.0, 0.0),
                    [(1.0, -0.1, 0.0)],
                    GAINS,
                    why="chapter 9's example: heading exactly 0, the reference to the left",
                ),
                _law_case(
                    "four robots around one reference",
                    (2.0, 1.0, math.pi / 2, 0.8, 0.3),
                    [(2.0, 1.0, math.pi / 2), (2.2, 0.9, 1.4), (1.7, 1.2, 2.0), (2.0, 0.5, -3.0)],
                    GAINS,
                    why="poses of shape (4, 3); one on the reference; e_theta wraps past pi",
                ),
            ),
            hidden=_hidden_law,
            properties=(
                Property("on the reference, its inputs", _on_reference_property),
                Property("turns towards the reference", _steers_back_property),
            ),
            mistakes=LAW_MISTAKES,
            wrong=_law_wrong,
            picture=_law_picture,
        ),
        FunctionQuestion(
            qid="6.3",
            title="replan: one receding-horizon step",
            points=2,
            name="replan",
            signature="replan(pose, speed, goal, t, T)",
            outputs=(Output("ax", Tol(1e-6, 1e-9)), Output("ay", Tol(1e-6, 1e-9))),
            reference=_replan_reference,
            public=(
                _replan_case(
                    "pushed aside, 9 s to go",
                    *((1.6, 0.3, -0.9), 0.7, GOAL, 6.0, T_HW),
                    why="the homework's goal, 9 s left: over T - t, not T",
                ),
                _replan_case(
                    "0.4 s to go",
                    *((4.9, 4.8, -1.5), 0.55, GOAL, 14.6, T_HW),
                    why="less than MIN_HORIZON left: aim where the goal will be",
                ),
            ),
            hidden=_hidden_replan,
            properties=(
                Property("starts at the measured pose", _starts_property),
                Property("arrives where the goal is due", _arrives_property),
            ),
            mistakes=(FULL_HORIZON, GOAL_NOT_AHEAD),
            wrong=_replan_wrong,
            picture=_replan_picture,
        ),
        FunctionQuestion(
            qid="6.4",
            title="closed_loop under the chapter's pushes",
            points=3,
            name="closed_loop",
            signature="closed_loop(start, goal, T, dt, seeds)",
            outputs=(Output("poses", Tol(rtol=1e-6, atol=1e-6)),),
            reference=closed_loop_reference,
            public=(
                _loop_case(
                    "the chapter's seeds 0 to 2, dt = 0.5 s",
                    *((0, 1, 2), 0.5),
                    why="chapter 9's seeds, three at once, in coarse steps",
                ),
                _loop_case(
                    "seed 0, dt = 0.1 s",
                    *((0,), 0.1),
                    why="chapter 9's step of 0.1 s: 150 steps",
                ),
            ),
            hidden=_hidden_loop,
            properties=(
                Property(f"ends within {WITHIN} m where open loop drifts", _within_property),
            ),
            isolate={"tracking_law": REF_LAW_SRC},
            mistakes=(OPEN_LOOP,),
            wrong=_loop_wrong,
            picture=_loop_picture,
        ),
    ),
)
