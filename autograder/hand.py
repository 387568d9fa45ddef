"""The by-hand answers for given numbers, and the answers the named mistakes lead to.

A small implementation of its own, in numpy (closed-form cubics, the flat map, dense sampling),
independent of the reference implementation. The self-check uses it in the student's kernel,
where the reference is not imported; the grader computes the same answers with the reference
(:mod:`autograder.exercises`), and the tests check that the two agree for many identifiers.

Nothing here is secret: a student who reads this file can compute their answers, as they could
with the reference implementation installed beside it. What the per-student numbers prevent is
copying answers from one another, and the grader flags answers that fit someone else's numbers.
"""

from __future__ import annotations

import math
from fractions import Fraction
from functools import cache

import numpy as np

#: Questions whose answers are worked by hand or computed in the notebook, per exercise.
VALUE_QUESTIONS = {"ex1": "1.1", "ex2": "2.2", "ex3": "3.3"}
#: Samples over [0, T] for peaks, as the notebook's own sampling.
N_SAMPLES = 30001


def cubic(p0, v0, pf, vf, T) -> np.ndarray:
    """[a0, a1, a2, a3] of the cubic through (p0, v0) at t = 0 and (pf, vf) at t = T."""
    d = pf - p0
    return np.array(
        [p0, v0, (3 * d - T * (2 * v0 + vf)) / T**2, (T * (v0 + vf) - 2 * d) / T**3], dtype=float
    )


def ex1_exact(n: dict) -> list[Fraction]:
    """The by-hand cubic of exercise 1 in exact arithmetic (for choosing friendly numbers)."""
    x0, v0, xf, vf, T = (Fraction(n[k]) for k in ("x0", "xdot0", "xf", "xdotf", "T"))
    d = xf - x0
    return [x0, v0, (3 * d - T * (2 * v0 + vf)) / T**2, (T * (v0 + vf) - 2 * d) / T**3]


def _ex1_velocity_without(n: dict, missing: int) -> np.ndarray:
    """The cubic when the velocity row at t = T lacks the factor 2 (missing=2) or 3."""
    x0, v0, xf, vf, T = (n[k] for k in ("x0", "xdot0", "xf", "xdotf", "T"))
    c2, c3 = (T, 3 * T**2) if missing == 2 else (2 * T, T**2)
    r1, r2 = xf - x0 - v0 * T, vf - v0
    det = T**2 * c3 - T**3 * c2
    return np.array([x0, v0, (r1 * c3 - T**3 * r2) / det, (T**2 * r2 - c2 * r1) / det])


def _ex1(n: dict, mistake: str | None):
    a = cubic(n["x0"], n["xdot0"], n["xf"], n["xdotf"], n["T"])
    if mistake is None:
        return [{"a_hand": a}]
    if mistake == "a2-a3-swapped":
        return [{"a_hand": a[[0, 1, 3, 2]]}]
    if mistake == "velocity-factors":
        return [{"a_hand": _ex1_velocity_without(n, m)} for m in (2, 3)]
    if mistake == "T-for-t":
        return [{"a_hand": cubic(n["x0"], n["xdot0"], n["xf"], n["xdotf"], 1.0)}]
    if mistake == "decreasing-powers":
        return [{"a_hand": a[::-1].copy()}]
    raise KeyError(mistake)


def flat_map(xd, yd, xdd, ydd):
    """(theta, V, omega) of the unicycle from flat-output derivatives."""
    V2 = xd * xd + yd * yd
    return np.arctan2(yd, xd), np.sqrt(V2), (xd * ydd - yd * xdd) / V2


def _ex2_coeffs(n: dict, trig: str = "right"):
    (x0, y0, th0, V0), (xf, yf, thf, Vf) = n["start"], n["goal"]
    if trig == "degrees":
        th0, thf = math.degrees(th0), math.degrees(thf)
    c, s = (math.sin, math.cos) if trig == "swapped" else (math.cos, math.sin)
    T = n["T"]
    return cubic(x0, V0 * c(th0), xf, Vf * c(thf), T), cubic(y0, V0 * s(th0), yf, Vf * s(thf), T)


def _derivatives(a, t):
    P = np.polynomial.polynomial
    return P.polyval(t, P.polyder(a)), P.polyval(t, P.polyder(a, 2))


def _flat_derivatives(ax, ay, t):
    """xd, yd, xdd, ydd of the flat trajectory (ax, ay) at t."""
    (xd, xdd), (yd, ydd) = _derivatives(ax, t), _derivatives(ay, t)
    return xd, yd, xdd, ydd


def _ex2(n: dict, mistake: str | None):
    trig = {"cos-sin-swapped": "swapped", "degrees-in-trig": "degrees"}.get(mistake, "right")
    ax, ay = _ex2_coeffs(n, trig)
    xd, yd, xdd, ydd = _flat_derivatives(ax, ay, n["t_mid"])
    theta, V, omega = (float(v) for v in flat_map(xd, yd, xdd, ydd))
    out = {"ax_hw": ax, "ay_hw": ay, "V_mid": V, "theta_mid": theta, "omega_mid": omega}
    if mistake in (None, "cos-sin-swapped", "degrees-in-trig"):
        return [out]
    if mistake == "decreasing-powers":
        out.update(ax_hw=ax[::-1].copy(), ay_hw=ay[::-1].copy())
    elif mistake == "degrees-answer":
        out["theta_mid"] = math.degrees(theta)
    elif mistake == "atan":
        with np.errstate(divide="ignore"):
            out["theta_mid"] = float(np.arctan(np.float64(yd) / np.float64(xd)))
    elif mistake == "omega-sign":
        out["omega_mid"] = -omega
    elif mistake == "omega-over-V":
        out["omega_mid"] = omega * V
    else:
        raise KeyError(mistake)
    return [out]


def ex2_min_speed(n: dict) -> float:
    ax, ay = _ex2_coeffs(n)
    t = np.linspace(0.0, n["T"], 201)
    xd, yd, _, _ = _flat_derivatives(ax, ay, t)
    return float(np.hypot(xd, yd).min())


def ex3_trajectory(n: dict):
    """Coefficients of the homework trajectory for exercise 3's numbers."""
    xg, yg = n["goal"]
    return cubic(0.0, 0.0, xg, 0.0, n["T"]), cubic(0.0, -0.5, yg, -0.5, n["T"])


def ex3_peaks(n: dict, samples: int = N_SAMPLES) -> dict:
    """Peak speed, peak |turn rate|, peak |acceleration| and the lowest speed, sampled."""
    return dict(_peaks(tuple(n["goal"]), n["T"], samples))


@cache
def _peaks(goal, T, samples):
    ax, ay = ex3_trajectory({"goal": goal, "T": T})
    t = np.linspace(0.0, T, samples)
    xd, yd, xdd, ydd = _flat_derivatives(ax, ay, t)
    _, V, omega = flat_map(xd, yd, xdd, ydd)
    return (
        ("V", float(V.max())),
        ("omega", float(np.abs(omega).max())),
        ("A", float(np.hypot(xdd, ydd).max())),
        ("V_min", float(V.min())),
    )


def _stretched(peaks: dict, k: float, T: float, v_power: int = 1, a_power: int = 2) -> dict:
    return {
        "k_hw": k,
        "T_new": k * T,
        "V_peak_new": peaks["V"] / k**v_power,
        "A_peak_new": peaks["A"] / k**a_power,
    }


def _ex3(n: dict, mistake: str | None):
    p = ex3_peaks(n)
    kv, kw = p["V"] / n["V_max"], p["omega"] / n["omega_max"]
    k = max(1.0, kv, kw)
    if mistake is None:
        return [_stretched(p, k, n["T"])]
    if mistake == "speed-alone":
        return [_stretched(p, max(1.0, kv), n["T"])]
    if mistake == "turn-alone":
        return [_stretched(p, max(1.0, kw), n["T"])]
    if mistake == "velocity-k2":
        return [_stretched(p, k, n["T"], v_power=2)]
    if mistake == "acceleration-k":
        return [_stretched(p, k, n["T"], a_power=1)]
    raise KeyError(mistake)


_BY_EXERCISE = {"ex1": _ex1, "ex2": _ex2, "ex3": _ex3}

#: The named mistakes of each value question (keys of :mod:`autograder.check.misconceptions`).
MISTAKES = {
    "1.1": ("a2-a3-swapped", "velocity-factors", "T-for-t", "decreasing-powers"),
    "2.2": (
        "cos-sin-swapped",
        "degrees-in-trig",
        "decreasing-powers",
        "degrees-answer",
        "atan",
        "omega-sign",
        "omega-over-V",
    ),
    "3.3": ("speed-alone", "turn-alone", "velocity-k2", "acceleration-k"),
}
#: Mistakes that some numbers cannot reveal (their answer is right there), by design.
MAY_COINCIDE = {"atan", "speed-alone", "turn-alone"}


def _exercise(qid: str) -> str:
    return "ex" + qid.split(".")[0]


def answers(qid: str, n: dict) -> dict:
    """The right answers of value question ``qid`` for numbers ``n``: ``{name: value}``."""
    return _BY_EXERCISE[_exercise(qid)](n, None)[0]


def mistaken(qid: str, n: dict) -> dict[str, list[dict]]:
    """For each named mistake of ``qid``, the answers it leads to (one or more versions)."""
    f = _BY_EXERCISE[_exercise(qid)]
    return {key: f(n, key) for key in MISTAKES[qid]}


def _differs(a, b, rel: float = 1e-2) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape != b.shape or bool(np.any(np.abs(a - b) > rel * (1 + np.abs(b))))


def distinguishes(exercise: str, n: dict) -> bool:
    """Whether every named mistake (bar those in :data:`MAY_COINCIDE`) changes an answer, and
    the versions of different mistakes differ from each other."""
    qid = VALUE_QUESTIONS[exercise]
    right = answers(qid, n)
    seen = []
    for key, versions in mistaken(qid, n).items():
        for wrong in versions:
            changed = [k for k in right if _differs(wrong[k], right[k])]
            if not changed:
                if key in MAY_COINCIDE:
                    continue
                return False
            for other_key, other in seen:
                if other_key != key and not any(_differs(wrong[k], other[k]) for k in changed):
                    return False
            seen.append((key, wrong))
    return True
