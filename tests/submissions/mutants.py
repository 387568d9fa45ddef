"""Wrong and broken submissions, each built from a solution notebook by named edits.

Building them from ``solutions/`` keeps them in step with the exercises: an edit whose text no
longer occurs exactly once raises, so a changed solution cannot silently turn a mutant into a
correct notebook.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import nbformat
import pytest

from autograder.check import variants
from autograder.exercises import EXERCISES, ex3

ROOT = Path(__file__).resolve().parents[2]
FILES = {key: ex.filename for key, ex in EXERCISES.items()}
#: For tests that run a mistake here: numpy warns where it divides by zero (atan(y/x) at x = 0,
#: 0/0 in a rescale), which is the mistake the test is about, not news for the summary.
MISTAKES_DIVIDE_BY_ZERO = pytest.mark.filterwarnings("ignore:.*encountered in:RuntimeWarning")


@dataclass(frozen=True)
class Mutant:
    """A submission that differs from the solution of ``exercise`` by ``edits``.

    ``edits`` are ``(old, new)`` replacements, each of text occurring exactly once in the
    notebook's code cells; ``reshape`` may then rearrange cells. ``wrong`` lists the questions
    that must lose points (all others keep full marks). ``mistakes`` maps a question to the key
    of the named mistake (:mod:`autograder.misconceptions`) its feedback must give, and only
    that one; ``student_id`` goes into the notebook's ``STUDENT_ID``.
    """

    name: str
    exercise: str
    description: str
    edits: tuple[tuple[str, str], ...] = ()
    wrong: tuple[str, ...] = ()
    reshape: Callable[[nbformat.NotebookNode], None] | None = field(default=None, compare=False)
    mistakes: dict = field(default_factory=dict, compare=False)
    student_id: str = ""


def _replace_once(nb, old: str, new: str) -> None:
    hits = [c for c in nb.cells if c.cell_type == "code" and old in c.source]
    count = sum(c.source.count(old) for c in hits)
    if count != 1:
        raise ValueError(f"edit target must occur exactly once; {old!r} occurs {count} times")
    hits[0].source = hits[0].source.replace(old, new)


def _answer_cell(nb, qid: str) -> int:
    for i, c in enumerate(nb.cells):
        if c.metadata.get("trajgen", {}).get("question") == qid:
            return i
    raise ValueError(f"no answer cell for question {qid}")


def _check_cell(nb, qid: str) -> int:
    for i, c in enumerate(nb.cells):
        if c.metadata.get("trajgen", {}).get("self_check") == qid:
            return i
    raise ValueError(f"no self-check cell for question {qid}")


def _new_cell(source: str, cell_id: str):
    cell = nbformat.v4.new_code_cell(source)
    cell.id = cell_id
    return cell


def set_student_id(nb, student_id: str) -> None:
    """Put ``student_id`` into the notebook's ``STUDENT_ID = ""`` line."""
    _replace_once(nb, 'STUDENT_ID = ""', f"STUDENT_ID = {student_id!r}")


def build(m: Mutant) -> nbformat.NotebookNode:
    nb = nbformat.read(ROOT / "solutions" / FILES[m.exercise], as_version=4)
    if m.student_id:
        set_student_id(nb, m.student_id)
    for old, new in m.edits:
        _replace_once(nb, old, new)
    if m.reshape:
        m.reshape(nb)
    return nb


def write(m: Mutant, folder: Path) -> Path:
    """Write the mutant as ``folder/<exercise file name>`` inside a folder named after it."""
    path = Path(folder) / m.name / FILES[m.exercise]
    path.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(build(m), path)
    return path


def student_id(exercise: str, wanted) -> str:
    """The first STUDENT_ID whose numbers for ``exercise`` satisfy ``wanted(numbers)``."""
    for i in range(1000):
        sid = f"student-{i:03d}"
        if wanted(variants.numbers(exercise, sid)):
            return sid
    raise AssertionError("no identifier found")  # pragma: no cover


def turn_rate_binds_id() -> str:
    """A STUDENT_ID whose exercise-3 numbers make the turn-rate limit need the larger stretch."""

    def binds(n):
        p = ex3.peaks(n)
        return p["omega"] / n["omega_max"] > p["V"] / n["V_max"]

    return student_id("ex3", binds)


# Real code that stores values one at a time, as real submissions of the homework did.
_ONE_AT_A_TIME = """    t = np.asarray(t, dtype=float)
    out = [[], [], [], [], []]
    for ti in t:
        one = np.array([ti])  # a one-element array per time
        xd, yd = poly_eval(ax, one, 1), poly_eval(ay, one, 1)
        th, v, om = flat_to_state_input(xd, yd, poly_eval(ax, one, 2), poly_eval(ay, one, 2))
        for values, value in zip(out, (poly_eval(ax, one), poly_eval(ay, one), th, v, om)):
            values.append(value)
    return tuple(np.array(values) for values in out)
"""
_INTO_ELEMENTS = """    t = np.asarray(t, dtype=float)
    x, y = np.zeros(t.size), np.zeros(t.size)
    for i in range(t.size):
        x[i] = poly_eval(ax, t[i : i + 1])  # a one-element array into one element
        y[i] = poly_eval(ay, t[i : i + 1])
    theta, V, omega = flat_to_state_input(
        poly_eval(ax, t, 1), poly_eval(ay, t, 1), poly_eval(ax, t, 2), poly_eval(ay, t, 2)
    )
    return x, y, theta, V, omega
"""
_PIPELINE_END = """    t = np.asarray(t, dtype=float)
    theta, V, omega = flat_to_state_input(
        poly_eval(ax, t, 1), poly_eval(ay, t, 1), poly_eval(ax, t, 2), poly_eval(ay, t, 2)
    )
    return poly_eval(ax, t), poly_eval(ay, t), theta, V, omega
"""
_FINITE_DIFFERENCES = """    t = np.asarray(t, dtype=float)
    h = T / len(t)  # the step between samples
    x, y = poly_eval(ax, t), poly_eval(ay, t)
    xd, yd = np.gradient(x, h), np.gradient(y, h)
    theta, V, omega = flat_to_state_input(xd, yd, np.gradient(xd, h), np.gradient(yd, h))
    return x, y, theta, V, omega
"""
_SAMPLED = """t = np.linspace(0.0, T_hw, 30001)
V, omega = speed_and_turn_rate(ax_hw, ay_hw, t)
A = acceleration(ax_hw, ay_hw, t)
"""
_SAMPLED_IN_A_LOOP = """t = np.linspace(0.0, T_hw, 30001)
V, omega, A = np.zeros(t.size), np.zeros(t.size), np.zeros(t.size)
for i in range(t.size):  # one time at a time
    V[i], omega[i] = speed_and_turn_rate(ax_hw, ay_hw, t[i])
    A[i] = acceleration(ax_hw, ay_hw, t[i])
"""
# Ten times the samples: a loop that no machine finishes within a few seconds.
_SAMPLED_IN_A_LONGER_LOOP = _SAMPLED_IN_A_LOOP.replace("30001", "300001")


# --- One named mistake each, beyond those in WRONG below (which name theirs too). -------------

MISCONCEPTIONS = [
    Mutant(
        "hand-velocity-without-3",
        "ex1",
        "by hand, the velocity condition at t = T written without the factor 3",
        (
            (
                "a3 = (T * (xdot0 + xdotf) - 2 * (xf - x0)) / T**3\n"
                "a2 = (3 * (xf - x0) - T * (2 * xdot0 + xdotf)) / T**2\n",
                "a2, a3 = np.linalg.solve([[T**2, T**3], [2 * T, T**2]], "
                "[xf - x0 - xdot0 * T, xdotf - xdot0])\n",
            ),
        ),
        ("1.1",),
        mistakes={"1.1": "velocity-factors"},
    ),
    Mutant(
        "hand-fitted-for-T-1",
        "ex1",
        "by hand, the end conditions taken at t = 1",
        (('"xdotf", "T"))\n', '"xdotf", "T"))\nT = 1.0\n'),),
        ("1.1",),
        mistakes={"1.1": "T-for-t"},
    ),
    Mutant(
        "hand-decreasing-powers",
        "ex1",
        "by hand, the coefficients entered in decreasing powers",
        (("a_hand = [x0, xdot0, a2, a3]", "a_hand = [a3, a2, xdot0, x0]"),),
        ("1.1",),
        mistakes={"1.1": "decreasing-powers"},
    ),
    Mutant(
        "cubic-velocity-without-2",
        "ex1",
        "cubic_coeffs: the velocity row at t = T without the factor 2",
        (("[0.0, 1.0, 2 * T, 3 * T**2],  # xdot(T)", "[0.0, 1.0, T, 3 * T**2],  # xdot(T)"),),
        ("1.2",),
        mistakes={"1.2": "velocity-factors"},
    ),
    Mutant(
        "cubic-fitted-for-T-1",
        "ex1",
        "cubic_coeffs: the end rows evaluated at t = 1",
        (
            ("[1.0, T, T**2, T**3],  # x(T)", "[1.0, 1.0, 1.0, 1.0],  # x(T)"),
            ("[0.0, 1.0, 2 * T, 3 * T**2],  # xdot(T)", "[0.0, 1.0, 2.0, 3.0],  # xdot(T)"),
        ),
        ("1.2",),
        mistakes={"1.2": "T-for-t"},
    ),
    Mutant(
        "cubic-decreasing-powers",
        "ex1",
        "cubic_coeffs returns decreasing powers, np.polyval's order",
        (("return np.linalg.solve(M, b)\n", "return np.linalg.solve(M, b)[::-1]\n"),),
        ("1.2",),
        mistakes={"1.2": "decreasing-powers"},
    ),
    Mutant(
        "omega-opposite-sign",
        "ex2",
        "turn rate clockwise positive",
        (("omega = (xd * ydd - yd * xdd) / V2", "omega = (yd * xdd - xd * ydd) / V2"),),
        ("2.1",),
        mistakes={"2.1": "omega-sign"},
    ),
    Mutant(
        "omega-over-V",
        "ex2",
        "turn rate divided by V instead of V^2",
        (("/ V2  # cross", "/ V  # cross"),),
        ("2.1",),
        mistakes={"2.1": "omega-over-V"},
    ),
    Mutant(
        "homework-headings-in-degrees",
        "ex2",
        "the homework headings typed in degrees and passed to cos and sin",
        (
            (
                'xf, yf, thf, Vf = numbers["goal"]\n',
                'xf, yf, thf, Vf = numbers["goal"]\n'
                "th0, thf = np.degrees(th0), np.degrees(thf)  # -90, as typed\n",
            ),
        ),
        ("2.2",),
        mistakes={"2.2": "degrees-in-trig"},
    ),
    Mutant(
        "homework-cos-sin-swapped",
        "ex2",
        "the homework poses converted with cos and sin swapped",
        (
            (
                "ax_hw = cubic_coeffs(x0, V0 * np.cos(th0), xf, Vf * np.cos(thf), T)",
                "ax_hw = cubic_coeffs(x0, V0 * np.sin(th0), xf, Vf * np.sin(thf), T)",
            ),
            (
                "ay_hw = cubic_coeffs(y0, V0 * np.sin(th0), yf, Vf * np.sin(thf), T)",
                "ay_hw = cubic_coeffs(y0, V0 * np.cos(th0), yf, Vf * np.cos(thf), T)",
            ),
        ),
        ("2.2",),
        mistakes={"2.2": "cos-sin-swapped"},
    ),
    Mutant(
        "pipeline-radians-again",
        "ex2",
        "the pipeline 'converts' headings that are already in radians",
        (
            (
                "    xf, yf, thf, Vf = goal\n",
                "    xf, yf, thf, Vf = goal\n    th0, thf = np.radians(th0), np.radians(thf)\n",
            ),
        ),
        ("2.3",),
        mistakes={"2.3": "degrees-in-trig"},
    ),
    Mutant(
        "stretch-from-speed-limit-alone",
        "ex3",
        "stretch chosen from the speed limit alone, for numbers where the turn rate binds",
        (
            (
                "k_hw = max(1.0, V.max() / V_MAX, np.abs(omega).max() / OMEGA_MAX)",
                "k_hw = max(1.0, V.max() / V_MAX)",
            ),
        ),
        ("3.3",),
        mistakes={"3.3": "speed-alone"},
        student_id=turn_rate_binds_id(),
    ),
    Mutant(
        "peak-speed-over-k-squared",
        "ex3",
        "the stretched peak speed divided by k^2",
        (("V_peak_new = V.max() / k_hw  #", "V_peak_new = V.max() / k_hw**2  #"),),
        ("3.3",),
        mistakes={"3.3": "velocity-k2"},
    ),
    Mutant(
        "peak-acceleration-over-k",
        "ex3",
        "the stretched peak acceleration divided by k",
        (("A_peak_new = A.max() / k_hw**2", "A_peak_new = A.max() / k_hw"),),
        ("3.3",),
        mistakes={"3.3": "acceleration-k"},
    ),
]

#: rescale_speed's turn-rate limit on the speed, guarded at omega = 0 (the solution's) ...
_RESCALE_GUARDED = (
    "    turn = np.abs(omega)\n"
    "    turning = np.full(V.shape, np.inf)  # driving straight: no turn-rate limit\n"
    "    np.divide(omega_max * V, turn, out=turning, where=turn > 0)\n"
)
#: ... from the clipped turn rate, V omega~ / omega: 0 / 0 = NaN where omega = 0 ...
_RESCALE_BY_CLIPPED_RATIO = (
    "    # Clip the turn rate, then keep the curvature: V~ / V = omega~ / omega.\n"
    "    turning = V * np.clip(omega, -omega_max, omega_max) / omega\n"
)
#: ... and unguarded, omega_max V / |omega|: +inf where omega = 0, which the minimum ignores.
_RESCALE_UNGUARDED = "    turning = omega_max * V / np.abs(omega)\n"

EX4 = [
    Mutant(
        "slip-without-time-step",
        "ex4",
        "velocities from np.gradient without the sample times",
        (
            (
                "xd, yd = np.gradient(x, t), np.gradient(y, t)",
                "xd, yd = np.gradient(x), np.gradient(y)",
            ),
        ),
        ("4.1",),
        mistakes={"4.1": "gradient-without-t"},
    ),
    Mutant(
        "slip-signed",
        "ex4",
        "the signed residual compared with the tolerance",
        (
            (
                "return residual, bool(np.max(np.abs(residual)) <= tol)",
                "return residual, bool(np.max(residual) <= tol)",
            ),
        ),
        ("4.1",),
        mistakes={"4.1": "slip-signed"},
    ),
    Mutant(
        "hand-turn-limit-as-speed",
        "ex4",
        "by hand, the speed capped at omega_max itself",
        (
            ("min(V_A, V_MAX),  # A drives", "min(V_A, V_MAX, OMEGA_MAX),  # A drives"),
            ("min(V_B, V_MAX, OMEGA_MAX * V_B / abs(omega_B))", "min(V_B, V_MAX, OMEGA_MAX)"),
            ("min(V_C, V_MAX, OMEGA_MAX * V_C / abs(omega_C))", "min(V_C, V_MAX, OMEGA_MAX)"),
        ),
        ("4.2",),
        mistakes={"4.2": "turn-limit-as-speed"},
    ),
    Mutant(
        "rescale-speeds-up",
        "ex4",
        "rescale_speed without the original speed in the minimum",
        (
            (
                "V_tilde = np.minimum(np.minimum(V, v_max), turning)",
                "V_tilde = np.minimum(v_max, turning)",
            ),
        ),
        ("4.3",),
        mistakes={"4.3": "speed-up"},
    ),
    Mutant(
        "rescale-zero-over-zero",
        "ex4",
        "rescale_speed clips the turn rate and scales V by omega~ / omega: 0 / 0 where omega = 0",
        ((_RESCALE_GUARDED, _RESCALE_BY_CLIPPED_RATIO),),
        ("4.3",),
        mistakes={"4.3": "rescale-zero-over-zero"},
    ),
    Mutant(
        "rescale-omega-kept",
        "ex4",
        "rescale_speed returns the original turn rate",
        (("omega_tilde = omega * V_tilde / V", "omega_tilde = omega"),),
        ("4.3",),
        mistakes={"4.3": "omega-not-rescaled"},
    ),
    Mutant(
        "clock-integrates-speed",
        "ex4",
        "the clock integrates V~ ds",
        (("pace = 1.0 / V_tilde  # [s/m]", "pace = V_tilde"),),
        ("4.4",),
        mistakes={"4.4": "clock-integrates-speed"},
    ),
    Mutant(
        "clock-left-sum",
        "ex4",
        "the clock as a left Riemann sum",
        (("steps = np.diff(s) * (pace[1:] + pace[:-1]) / 2", "steps = np.diff(s) * pace[:-1]"),),
        ("4.4",),
        mistakes={"4.4": "clock-left-sum"},
    ),
]

EX5 = [
    Mutant(
        "hand-cost-not-divided",
        "ex5",
        "by hand, T^p not divided by p",
        (
            (
                "return math.perm(a, r) * math.perm(b, r) * T**p / p",
                "return math.perm(a, r) * math.perm(b, r) * T**p",
            ),
        ),
        ("5.1",),
        mistakes={"5.1": "cost-not-divided"},
    ),
    Mutant(
        "hand-cross-term-once",
        "ex5",
        "by hand, the cross term of the cost counted once",
        (("+ 2 * c_j * c_k * q(j, k)", "+ c_j * c_k * q(j, k)"),),
        ("5.1",),
        mistakes={"5.1": "cross-term-once"},
    ),
    Mutant(
        "cost-without-factors",
        "ex5",
        "cost_matrix without the falling factorials",
        (("Q[j, k] = math.perm(j, r) * math.perm(k, r) * T**p / p", "Q[j, k] = T**p / p"),),
        ("5.2",),
        mistakes={"5.2": "cost-without-factors"},
    ),
    Mutant(
        "constraints-global-time",
        "ex5",
        "constraints evaluate the segment ends at global time",
        (
            (
                "    N, nc = len(durations), 2 * r\n    rows, b",
                "    N, nc = len(durations), 2 * r\n    ends = np.cumsum(durations)\n    rows, b",
            ),
            ("derivative_row(nc, durations[-1], 0)", "derivative_row(nc, ends[-1], 0)"),
            ("derivative_row(nc, durations[i - 1], k)", "derivative_row(nc, ends[i - 1], k)"),
            ("derivative_row(nc, durations[-1], k)", "derivative_row(nc, ends[-1], k)"),
        ),
        ("5.3",),
        mistakes={"5.3": "global-time"},
    ),
    Mutant(
        "constraints-position-velocity-only",
        "ex5",
        "constraints join only position and velocity",
        (
            (
                "        for k in range(r):\n            end",
                "        for k in range(2):\n            end",
            ),
        ),
        ("5.3",),
        mistakes={"5.3": "joints-position-velocity-only"},
    ),
    Mutant(
        "kkt-min-norm",
        "ex5",
        "the coefficients from least squares on the constraints alone",
        (
            (
                "a = np.linalg.solve(K, np.concatenate([np.zeros(N * nc), b]))[: N * nc]",
                "a = np.linalg.lstsq(A, b, rcond=None)[0]",
            ),
        ),
        ("5.4",),
        mistakes={"5.4": "min-norm-not-min-cost"},
    ),
]

EX6 = [
    Mutant(
        "hand-cross-track-sign",
        "ex6",
        "by hand, e_y measured to the right",
        (
            (
                "e_y = -np.sin(theta) * dx + np.cos(theta) * dy",
                "e_y = np.sin(theta) * dx - np.cos(theta) * dy",
            ),
        ),
        ("6.1",),
        mistakes={"6.1": "cross-track-sign"},
    ),
    Mutant(
        "law-world-frame",
        "ex6",
        "tracking_law with the error in the world's axes",
        (
            ("ahead = c * (x_r - x) + s * (y_r - y)", "ahead = x_r - x"),
            ("left = -s * (x_r - x) + c * (y_r - y)", "left = y_r - y"),
        ),
        ("6.2",),
        mistakes={"6.2": "error-in-world-frame"},
    ),
    Mutant(
        "law-turn-unscaled",
        "ex6",
        "tracking_law's turn correction without V_r",
        (
            (
                "omega = w_r + V_r * (k_y * left + k_th * np.sin(e_th))",
                "omega = w_r + k_y * left + k_th * np.sin(e_th)",
            ),
        ),
        ("6.2",),
        mistakes={"6.2": "turn-correction-unscaled"},
    ),
    Mutant(
        "replan-full-horizon",
        "ex6",
        "replan over the whole T",
        (("    remaining = T - t\n    horizon", "    remaining = T\n    horizon"),),
        ("6.3",),
        mistakes={"6.3": "replan-full-horizon"},
    ),
    Mutant(
        "replan-goal-not-ahead",
        "ex6",
        "replan aims at the goal itself over the minimum horizon",
        (("ahead = V_g * (horizon - remaining)", "ahead = 0.0"),),
        ("6.3",),
        mistakes={"6.3": "replan-goal-not-ahead"},
    ),
    Mutant(
        "loop-left-open",
        "ex6",
        "closed_loop replays the reference inputs",
        (("V, omega = tracking_law(ref, poses[:, k], GAINS)", "V, omega = ref[3], ref[4]"),),
        ("6.4",),
        mistakes={"6.4": "loop-left-open"},
    ),
]
# --- The real mistakes of the homework (issue "grading real code fairly"). ----------------------

REAL = [
    Mutant(
        "speed-from-sin",
        "ex2",
        "the speed from one velocity component, V = yd / sin(theta)",
        (
            (
                "    V = np.sqrt(V2)\n    theta = np.arctan2(yd, xd)  # quadrant-correct heading\n",
                "    theta = np.arctan2(yd, xd)\n    V = yd / np.sin(theta)\n",
            ),
        ),
        ("2.1",),
        mistakes={"2.1": "speed-one-component"},
    ),
    Mutant(
        "speed-from-cos",
        "ex2",
        "the speed from one velocity component, V = xd / cos(theta)",
        (
            (
                "    V = np.sqrt(V2)\n    theta = np.arctan2(yd, xd)  # quadrant-correct heading\n",
                "    theta = np.arctan2(yd, xd)\n    V = xd / np.cos(theta)\n",
            ),
        ),
        ("2.1",),
        mistakes={"2.1": "speed-one-component"},
    ),
    Mutant(
        "omega-over-xd",
        "ex2",
        "the turn rate from differentiating arctan(yd / xd), divided by xd",
        (
            (
                "omega = (xd * ydd - yd * xdd) / V2  #",
                "omega = (xd * ydd - yd * xdd) / (xd**2 * (1 + (yd / xd) ** 2))  #",
            ),
        ),
        ("2.1",),
        mistakes={"2.1": "omega-over-xd"},
    ),
    Mutant(
        "atan-heading-turn-rate",
        "ex2",
        "heading from arctan(yd / xd), and a turn rate computed from that heading",
        (
            ("theta = np.arctan2(yd, xd)", "theta = np.arctan(yd / xd)"),
            (
                "omega = (xd * ydd - yd * xdd) / V2  #",
                "omega = (ydd * np.cos(theta) - xdd * np.sin(theta)) / V  #",
            ),
        ),
        ("2.1",),
        mistakes={"2.1": "atan"},  # the flipped turn rate is its side effect: no second hint
    ),
    Mutant(
        "duration-hard-coded",
        "ex2",
        "the pipeline's duration hard-coded to the homework's 15 s",
        (("    xf, yf, thf, Vf = goal\n", "    xf, yf, thf, Vf = goal\n    T = 15.0  # tf\n"),),
        ("2.3",),
        mistakes={"2.3": "duration-15"},
    ),
    Mutant(
        "stretch-with-T-15",
        "ex3",
        "the stretch sampled over [0, 15] and T_new = 15 k, for numbers with T other than 15",
        (
            ("t = np.linspace(0.0, T_hw, 30001)", "t = np.linspace(0.0, 15.0, 30001)"),
            ("T_new = k_hw * T_hw\n", "T_new = k_hw * 15.0\n"),
        ),
        ("3.3",),
        mistakes={"3.3": "duration-15"},
        student_id=student_id("ex3", lambda n: n["T"] != 15),
    ),
    Mutant(
        "finite-differences-T-over-N",
        "ex2",
        "the pipeline's rates from np.gradient with step T / N",
        ((_PIPELINE_END, _FINITE_DIFFERENCES),),
        ("2.3",),
        mistakes={"2.3": "fd-step"},
    ),
    Mutant(
        "one-element-arrays",
        "ex2",
        "the pipeline evaluated one time at a time, each value a one-element array",
        ((_PIPELINE_END, _ONE_AT_A_TIME),),
        ("2.3",),
        mistakes={"2.3": "one-element-arrays"},
    ),
]

# --- Code that fails for a reason the report must name first (see test_autograder_causes). ----

FAILING = {
    m.name: m
    for m in (
        Mutant(
            "crashed-answer-cell",
            "ex2",
            "the cell of the 2.2 answers raises (the homework's name tf for T), after the "
            "exercise's placeholders",
            (
                (
                    'x0, y0, th0, V0 = numbers["start"]\n',
                    "ax_hw = ay_hw = V_mid = theta_mid = omega_mid = None  # your answer\n"
                    'x0, y0, th0, V0 = numbers["start"]\n',
                ),
                ('T, t_mid = numbers["T"], numbers["t_mid"]', 'T, t_mid = numbers["tf"], 7.5'),
            ),
            ("2.2",),
        ),
        Mutant(
            "cumtrapz-import",
            "ex2",
            "the 2.1 cell starts with `from scipy.integrate import cumtrapz` (removed in SciPy "
            "1.14)",
            (
                (
                    "def flat_to_state_input(",
                    "from scipy.integrate import cumtrapz\n\n\ndef flat_to_state_input(",
                ),
            ),
            ("2.1", "2.2"),
        ),
        Mutant(
            "np-math",
            "ex2",
            "the heading from np.math.atan2 (np.math was removed in NumPy 2.0)",
            (("theta = np.arctan2(yd, xd)", "theta = np.math.atan2(yd, xd)"),),
            ("2.1", "2.2"),
        ),
        Mutant(
            "array-into-element",
            "ex2",
            "the pipeline stores one-element arrays into array elements (NumPy 2 refuses)",
            ((_PIPELINE_END, _INTO_ELEMENTS),),
            ("2.3",),
        ),
        Mutant(
            "rescale-unguarded-infinity",
            "ex4",
            "rescale_speed divides by |omega| unguarded: +inf where omega = 0, a warning, and "
            "right",
            ((_RESCALE_GUARDED, _RESCALE_UNGUARDED),),
            (),
        ),
        Mutant(
            "stretch-sampled-in-a-loop",
            "ex3",
            "3.3 sampled by a Python loop over the 30,001 times: slow, and right",
            ((_SAMPLED, _SAMPLED_IN_A_LOOP),),
            (),
        ),
        Mutant(
            "stretch-sampled-in-a-loop-short-limits",
            "ex3",
            "the same loop over ten times the samples, graded with a 1 s cell limit (4 s for "
            "the 3.3 cell): it runs out of time on any machine",
            ((_SAMPLED, _SAMPLED_IN_A_LONGER_LOOP),),
            ("3.3",),
        ),
    )
}

# --- Wrong in one named way: each loses points in exactly the questions listed. -------------

WRONG = [
    Mutant(
        "hand-a2-a3-swapped",
        "ex1",
        "by-hand coefficients a2 and a3 swapped",
        (("a_hand = [x0, xdot0, a2, a3]", "a_hand = [x0, xdot0, a3, a2]"),),
        ("1.1",),
        mistakes={"1.1": "a2-a3-swapped"},
    ),
    Mutant(
        "cubic-a2-a3-swapped",
        "ex1",
        "cubic_coeffs returns a2 and a3 in swapped places",
        (("return np.linalg.solve(M, b)\n", "return np.linalg.solve(M, b)[[0, 1, 3, 2]]\n"),),
        ("1.2",),
        mistakes={"1.2": "a2-a3-swapped"},
    ),
    Mutant(
        "quintic-velocity-row-without-factors",
        "ex1",
        "quintic velocity rows built without the factors 2, 3, 4, 5",
        (("[0.0, 1.0, 2 * t, 3 * t**2, 4 * t**3, 5 * t**4]", "[0.0, 1.0, t, t**2, t**3, t**4]"),),
        ("1.3",),
        mistakes={"1.3": "velocity-factors"},
    ),
    Mutant(
        "atan-instead-of-atan2",
        "ex2",
        "heading from arctan(yd / xd): the quadrant is lost",
        (("theta = np.arctan2(yd, xd)", "theta = np.arctan(yd / xd)"),),
        ("2.1",),
        mistakes={"2.1": "atan"},
    ),
    Mutant(
        "theta-mid-in-degrees",
        "ex2",
        "heading at t = 7.5 given in degrees",
        (
            (
                "    poly_eval(ay_hw, t_mid, 2),\n)",
                "    poly_eval(ay_hw, t_mid, 2),\n)\ntheta_mid = np.degrees(theta_mid)",
            ),
        ),
        ("2.2",),
        mistakes={"2.2": "degrees-answer"},
    ),
    Mutant(
        "pipeline-cos-sin-swapped",
        "ex2",
        "pipeline converts the pose with sin and cos swapped",
        (
            (
                "ax = cubic_coeffs(x0, V0 * np.cos(th0), xf, Vf * np.cos(thf), T)",
                "ax = cubic_coeffs(x0, V0 * np.sin(th0), xf, Vf * np.sin(thf), T)",
            ),
            (
                "ay = cubic_coeffs(y0, V0 * np.sin(th0), yf, Vf * np.sin(thf), T)",
                "ay = cubic_coeffs(y0, V0 * np.cos(th0), yf, Vf * np.cos(thf), T)",
            ),
        ),
        ("2.3",),
        mistakes={"2.3": "cos-sin-swapped"},
    ),
    Mutant(
        "peak-speed-without-abs",
        "ex3",
        "peak speed negative for a backward move",
        (("return 1.5 * abs(xf - x0) / T", "return 1.5 * (xf - x0) / T"),),
        ("3.1",),
        mistakes={"3.1": "speed-sign"},
    ),
    Mutant(
        "stretch-from-turn-rate-alone",
        "ex3",
        "stretch chosen from the turn-rate limit alone (the speed limit binds)",
        (
            (
                "k_hw = max(1.0, V.max() / V_MAX, np.abs(omega).max() / OMEGA_MAX)",
                "k_hw = max(1.0, np.abs(omega).max() / OMEGA_MAX)",
            ),
        ),
        ("3.3",),
        mistakes={"3.3": "turn-alone"},
    ),
    Mutant(
        "retime-multiplies",
        "ex3",
        "retime multiplies a_i by k**i instead of dividing",
        (("return c / float(k) ** np.arange(len(c))", "return c * float(k) ** np.arange(len(c))"),),
        ("3.4",),
        mistakes={"3.4": "retime-multiplies"},
    ),
    *MISCONCEPTIONS,
    *EX4,
    *EX5,
    *EX6,
    *REAL,
]


# --- Broken in ways the grader must survive, each still a graded result. ----------------------


def _rename_and_delete(nb):
    del nb.cells[_answer_cell(nb, "1.3")]


def _reorder_and_raise(nb):
    i, j = _answer_cell(nb, "2.1"), _check_cell(nb, "2.1")
    nb.cells[i], nb.cells[j] = nb.cells[j], nb.cells[i]  # self-check now runs before the answer
    nb.cells.insert(1, _new_cell("1 / 0", "inserted-raises"))


def _insert_exit(nb):
    nb.cells.insert(
        _answer_cell(nb, "3.1") + 1, _new_cell("import os\n\nos._exit(1)", "inserted-exit")
    )


def _insert_loops(nb):
    at = _answer_cell(nb, "3.2")
    nb.cells.insert(at, _new_cell("while True:\n    pass", "inserted-loop"))
    stubborn = (
        "import time\n\nwhile True:\n    try:\n        time.sleep(0.05)\n"
        "    except KeyboardInterrupt:\n        pass"
    )
    nb.cells.insert(at + 1, _new_cell(stubborn, "inserted-stubborn-loop"))


BROKEN = {
    "wrong-types": Mutant(
        "wrong-types",
        "ex1",
        "a string, a wrong shape and NaN",
        (
            ("a_hand = [x0, xdot0, a2, a3]", 'a_hand = "1, -1, 2.5, -0.5"'),
            ("return np.linalg.solve(M, b)\n", "return np.linalg.solve(M, b)[:3]\n"),
            ("return np.linalg.solve(np.array(rows), b)", "return np.full(6, np.nan)"),
        ),
        ("1.1", "1.2", "1.3"),
    ),
    "renamed-and-deleted": Mutant(
        "renamed-and-deleted",
        "ex1",
        "cubic_coeffs renamed, the quintic cell deleted",
        (("def cubic_coeffs(", "def cubic_coeff("),),
        ("1.2", "1.3"),
        _rename_and_delete,
    ),
    "reordered-and-raising": Mutant(
        "reordered-and-raising",
        "ex2",
        "a self-check moved above its answer, a cell raising",
        (),
        (),
        _reorder_and_raise,
    ),
    "kernel-killers": Mutant(
        "kernel-killers",
        "ex3",
        "a cell calling os._exit, and a function that does",
        (("c = np.asarray(coeffs, dtype=float)", "import os\n\n    os._exit(1)"),),
        ("3.4",),
        _insert_exit,
    ),
    "infinite-loops": Mutant(
        "infinite-loops",
        "ex3",
        "an endless loop, one that ignores interrupts, a function that never returns",
        (("return 1.5 * abs(xf - x0) / T", "while True:\n        pass"),),
        ("3.1",),
        _insert_loops,
    ),
}
