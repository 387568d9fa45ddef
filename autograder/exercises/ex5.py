"""Exercise 5: minimum jerk and minimum snap as a quadratic program (chapter 7).

The cost matrix of one polynomial segment (one entry by hand, with per-student numbers), the
equality constraints through waypoints, and the KKT solve. Graded against the reference and
against scipy's interpolating spline of the matching degree, which is the same optimum reached
by another route.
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
from ..check.compare import Tol, as_array, fmt
from ..check.misconceptions import Mistake
from ..check.variants import Numbers
from ..reporting.feedback_plot import Panel, Picture, Points, Series
from ._common import draw

derivative_cost_matrix = reference("derivative_cost_matrix")
min_derivative_constraints = reference("min_derivative_constraints")
min_derivative_cost = reference("min_derivative_cost")
min_derivative_trajectory = reference("min_derivative_trajectory")

ORDER_NAMES = {2: "acceleration", 3: "jerk", 4: "snap"}

# --- Named mistakes, and the one computation that makes each ----------------------------------

NO_FACTORS = Mistake(
    "cost-without-factors",
    "powers differentiated without their factors",
    "Your entries are T^p / p without the factors j!/(j-r)! and k!/(k-r)! that "
    "differentiating t^j and t^k r times brings down.",
    "Differentiate t^j r times by hand: what number stands in front of t^(j-r)?",
)
NOT_DIVIDED = Mistake(
    "cost-not-divided",
    "T^p not divided by p",
    "Your entries are f_j f_k T^p, but the integral of t^(p-1) from 0 to T is T^p / p.",
    "Integrate t^2 from 0 to T by hand and compare with your formula.",
)
CROSS_TERM_ONCE = Mistake(
    "cross-term-once",
    "cross term counted once",
    "Your cost counts the cross term c_j c_k Q_jk once, but a^T Q a holds it twice, as "
    "Q_jk and as Q_kj.",
    "Expand (c_j, c_k) [[Q_jj, Q_jk], [Q_kj, Q_kk]] (c_j, c_k)^T by hand.",
)
GLOBAL_TIME = Mistake(
    "global-time",
    "segment ends at global time",
    "Your rows evaluate the end of a segment at its global time, but every segment's "
    "polynomial runs in its own local time, from 0 to its duration.",
    "Whatever came before it, segment i ends at local time durations[i].",
)
POSITION_VELOCITY_ONLY = Mistake(
    "joints-position-velocity-only",
    "only position and velocity continuous",
    "Your joints match only position and velocity, but a minimum-derivative trajectory of "
    "order r keeps derivatives 0 to r - 1 continuous.",
    "Count the continuity rows at one joint: one for each derivative 0, ..., r - 1.",
)
MIN_NORM = Mistake(
    "min-norm-not-min-cost",
    "constraints solved without the cost",
    "Your coefficients meet the constraints but ignore the cost: the least-squares "
    "(minimum-norm) solution of A a = b is not the smoothest trajectory.",
    "Solve the KKT system [[2Q, A^T], [A, 0]] [a, lambda] = [0, b], which adds the cost.",
)
ENTRY_MISTAKES = (NO_FACTORS, NOT_DIVIDED)


def falling(j: int, r: int) -> float:
    """``j! / (j - r)!``: the factor the r-th derivative brings down on ``t^j`` (0 if j < r)."""
    return float(math.perm(j, r)) if j >= r else 0.0


def entry(j: int, k: int, T: float, r: int, mistake=None) -> float:
    """``Q_jk = f_j f_k T^p / p`` with ``p = j + k - 2r + 1``, or as ``mistake`` has it."""
    if j < r or k < r:
        return 0.0
    p = j + k - 2 * r + 1
    factors = 1.0 if mistake is NO_FACTORS else falling(j, r) * falling(k, r)
    return factors * T**p * (1.0 if mistake is NOT_DIVIDED else 1.0 / p)


def cost_entries(T, r, n, mistake=None) -> np.ndarray:
    """The ``n x n`` cost matrix of one segment, entry by entry (:func:`entry`)."""
    return np.array([[entry(j, k, T, r, mistake) for k in range(n)] for j in range(n)])


def _cost_wrong(mistake, T, r, n):
    return [cost_entries(T, r, n, mistake)]


# --- The by-hand numbers (5.1) ------------------------------------------------------------------


def _build(picked) -> dict:
    r, T, dj, dk, cj, ck = picked
    j = r + dj
    return {"r": r, "T": float(T), "j": j, "k": j + dk, "cj": float(cj), "ck": float(ck)}


def _friendly(n: dict) -> bool:
    """Powers within the polynomials the chapter uses (degree <= 2r + 1), and numbers that stay
    below 10^5."""
    return n["k"] <= 2 * n["r"] + 1 and abs(_by_hand(n)[0]["cost"]) < 1e5


def _by_hand(n: dict, mistake=None) -> list[dict]:
    j, k, T, r = n["j"], n["k"], n["T"], n["r"]
    q = {(a, b): entry(a, b, T, r, mistake) for a in (j, k) for b in (j, k)}
    cross = 1.0 if mistake is CROSS_TERM_ONCE else 2.0
    cost = n["cj"] ** 2 * q[j, j] + cross * n["cj"] * n["ck"] * q[j, k] + n["ck"] ** 2 * q[k, k]
    return [{"Q_jk": q[j, k], "cost": cost}]


def _by_hand_reference(n: dict) -> dict:
    j, k = n["j"], n["k"]
    Q = derivative_cost_matrix(n["T"], n["r"], k + 1)
    c = np.zeros(k + 1)
    c[j], c[k] = n["cj"], n["ck"]
    return {"Q_jk": Q[j, k], "cost": float(c @ Q @ c)}


def _polynomial(cj: float, j: int, ck: float, k: int) -> str:
    """``"2 t^2 - t^3"``: the two-term polynomial as a student would write it."""

    def size(c):
        return "" if abs(c) == 1 else f"{abs(c):g} "

    first = f"{'-' if cj < 0 else ''}{size(cj)}t^{j}"
    return f"{first} {'-' if ck < 0 else '+'} {size(ck)}t^{k}"


def _describe(n: dict) -> list[str]:
    poly = _polynomial(n["cj"], n["j"], n["ck"], n["k"])
    return [
        f"question 5.1: order r = {n['r']} (minimum {ORDER_NAMES[n['r']]}), T = {n['T']:g} s; "
        f"the entry Q_jk with j = {n['j']}, k = {n['k']};",
        f"              and the cost of x(t) = {poly} on [0, {n['T']:g}]",
    ]


NUMBERS = Numbers(
    default={"r": 2, "T": 2.0, "j": 2, "k": 3, "cj": 2.0, "ck": -1.0},
    choices=[
        (2, 3),  # order r
        (1, 2, 3),  # T
        (0, 1, 2, 3),  # j - r
        (1, 2, 3, 4),  # k - j
        (-3, -2, -1, 1, 2, 3),  # c_j
        (-3, -2, -1, 1, 2, 3),  # c_k
    ],
    build=_build,
    describe=_describe,
    acceptable=_friendly,
)

# --- Cases, properties and pictures (grader only) ----------------------------------------------

EXACT = Tol(rtol=1e-9, atol=1e-9)


def _hidden_cost(rng):
    cases = []
    for i in range(6):
        r = (2, 3, 4)[i % 3]
        n = int(rng.integers(r + 1, 2 * r + 3))
        cases.append(Case(f"hidden {i + 1}", (draw(rng, 0.5, 3), r, n)))
    return cases


def _square(case, got):
    n = case.args[2]
    Q, problem = as_array(got)
    if Q is None or Q.shape != (n, n) or not np.all(np.isfinite(Q)):
        return None, problem or f"expected a finite {n} x {n} matrix; got {fmt(got)}"
    return Q, ""


def _symmetric_property(case, got):
    Q, problem = _square(case, got)
    if Q is None:
        return False, problem
    gap = float(np.max(np.abs(Q - Q.T)))
    if gap > 1e-9 * (1 + float(np.max(np.abs(Q)))):
        j, k = np.unravel_index(int(np.argmax(np.abs(Q - Q.T))), Q.shape)
        return False, f"Q[{j}, {k}] = {fmt(Q[j, k])} but Q[{k}, {j}] = {fmt(Q[k, j])}"
    return True, "symmetric"


#: Test polynomials for the integral property, one per case (a fixed pattern, not random).
def _probe(n: int) -> np.ndarray:
    return np.array([(-1) ** i * (1 + i % 3) / (1 + i) for i in range(n)], dtype=float)


def _integral_property(case, got):
    """a^T Q a must be the integral of the squared r-th derivative, for a test polynomial."""
    Q, problem = _square(case, got)
    if Q is None:
        return False, problem
    T, r, n = case.args
    P = np.polynomial.polynomial
    a = _probe(n)
    d = P.polyder(a, r) if n > r else np.zeros(1)
    exact = float(P.polyval(T, P.polyint(P.polymul(d, d))))
    yours = float(a @ Q @ a)
    if abs(yours - exact) > 1e-8 * (1 + abs(exact)):
        return False, (
            f"for x(t) = {fmt(a, 4)} (increasing powers) a^T Q a = {fmt(yours)}, but the "
            f"integral of its squared derivative {r} over [0, {fmt(T)}] is {fmt(exact)}"
        )
    return True, "a^T Q a is the integral of the squared derivative"


def _cost_picture(case, got, expected):
    Q, _ = _square(case, got)
    if Q is None:
        return None
    ref = np.asarray(expected[0], float)
    j = int(np.argmax(np.max(np.abs(Q - ref), axis=1)))
    k = np.arange(Q.shape[1], dtype=float)
    panel = Panel(
        "column k",
        f"Q[{j}, k]",
        [
            Series(k, Q[j], f"your row {j}", markers=True),
            Series(k, ref[j], f"reference row {j}", "reference"),
        ],
        title=f"row {j}, where yours differs most",
    )
    return Picture(f"5.2 cost_matrix, {case.label}: your Q", [panel])


def _qp_case(label, waypoints, durations, r, why=""):
    args = ([float(w) for w in waypoints], [float(h) for h in durations], r)
    return Case(label, args, array_args=(0, 1), why=why)


#: The chapter's route (x coordinates of its four waypoints), 3 s per segment, minimum snap.
CHAPTER_X = ((0.0, 3.0, 4.0, 7.0), (3.0, 3.0, 3.0))


def _hidden_qp(rng, orders=(3, 4, 2, 3, 4)):
    cases = []
    for i, r in enumerate(orders):
        N = int(rng.integers(2, 5))
        w = np.round(np.cumsum(rng.normal(0, 2, N + 1)), 2)
        h = [draw(rng, 0.5, 3, 1) for _ in range(N)]
        cases.append(_qp_case(f"hidden {i + 1}", w, h, r))
    # One segment: no joints at all (a loop over the joints runs zero times), and the
    # constraints alone fix the coefficients.
    r = int(rng.integers(2, 5))
    w = [draw(rng, -3, 3), draw(rng, -3, 3)]
    why = "one segment: no joints, and the constraints alone fix the coefficients"
    cases.append(_qp_case("hidden one segment", w, [draw(rng, 0.5, 3, 1)], r, why))
    return cases


def _constraints_wrong(mistake, waypoints, durations, r):
    return [constraint_rows(waypoints, durations, r, mistake)]


def derivative_row(n: int, t: float, k: int) -> np.ndarray:
    """Row ``d`` with ``d @ a`` the k-th derivative of ``sum a_i t^i`` at ``t``."""
    return np.array([falling(i, k) * t ** (i - k) if i >= k else 0.0 for i in range(n)])


def constraint_rows(waypoints, durations, r, mistake=None):
    """``(A, b)`` in the documented row order, or as ``mistake`` builds them (numpy)."""
    w, h = np.asarray(waypoints, float), np.asarray(durations, float)
    N, nc = len(h), 2 * r
    ends = np.cumsum(h) if mistake is GLOBAL_TIME else h  # where each segment ends
    joints = 2 if mistake is POSITION_VELOCITY_ONLY else r
    rows, rhs = [], []

    def row(pieces):
        out = np.zeros(N * nc)
        for i, piece in pieces.items():
            out[i * nc : (i + 1) * nc] += piece
        return out

    for i in range(N):
        rows.append(row({i: derivative_row(nc, 0.0, 0)}))
        rhs.append(w[i])
    rows.append(row({N - 1: derivative_row(nc, ends[-1], 0)}))
    rhs.append(w[N])
    for i in range(1, N):
        for k in range(joints):
            rows.append(
                row({i - 1: derivative_row(nc, ends[i - 1], k), i: -derivative_row(nc, 0, k)})
            )
            rhs.append(0.0)
    for k in range(1, r):
        rows.append(row({0: derivative_row(nc, 0.0, k)}))
        rhs.append(0.0)
        rows.append(row({N - 1: derivative_row(nc, ends[-1], k)}))
        rhs.append(0.0)
    return np.array(rows), np.array(rhs)


def _constraints_reference(waypoints, durations, r):
    return min_derivative_constraints(waypoints, durations, r)


def _spline_coefficients(waypoints, durations, r) -> np.ndarray:
    """The optimum from scipy's clamped interpolating spline of degree 2r - 1 (an independent
    route): each segment's local coefficients are its Taylor coefficients at its start."""
    from scipy.interpolate import make_interp_spline  # grader only

    w, h = np.asarray(waypoints, float), np.asarray(durations, float)
    knots = np.concatenate([[0.0], np.cumsum(h)])
    rest = [(k, 0.0) for k in range(1, r)]
    spline = make_interp_spline(knots, w, k=2 * r - 1, bc_type=(rest, rest))
    return np.array(
        [[spline(t0, nu=k) / math.factorial(k) for k in range(2 * r)] for t0 in knots[:-1]]
    )


def _constraint_parts(case, got):
    if not isinstance(got, list) or len(got) != 2:
        return None, "expected (A, b)"
    A, problem = as_array(got[0])
    b, problem_b = as_array(got[1])
    n_unknowns = 2 * case.args[2] * len(case.args[1])
    if A is None or b is None:
        return None, problem or problem_b
    if A.ndim != 2 or A.shape[1] != n_unknowns or b.shape != (A.shape[0],):
        return None, (
            f"A must have {n_unknowns} columns and b one entry per row of A; got shapes "
            f"{A.shape} and {b.shape}"
        )
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(b))):
        return None, "A and b must be finite"
    return (A, b), ""


def _spline_meets_property(case, got):
    """The optimum (from scipy) must satisfy every row: none may ask for something else."""
    parts, problem = _constraint_parts(case, got)
    if parts is None:
        return False, problem
    A, b = parts
    a = _spline_coefficients(*case.args).ravel()
    residual = A @ a - b
    scale = 1 + np.abs(A).max(axis=1) * np.abs(a).max() + np.abs(b)
    bad = np.abs(residual) > 1e-7 * scale
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        return False, (
            f"row {i}: the minimum-derivative trajectory (scipy's spline) gives A a - b = "
            f"{fmt(residual[i])}, not 0: this row asks for something the optimum does not do"
        )
    return True, "the optimum meets every row"


def _independent_property(case, got):
    parts, problem = _constraint_parts(case, got)
    if parts is None:
        return False, problem
    A, _ = parts
    rank = int(np.linalg.matrix_rank(A))
    if rank < A.shape[0]:
        return False, (
            f"A has {A.shape[0]} rows but rank {rank}: some rows repeat others, and the KKT "
            "system would be singular"
        )
    return True, "the rows are independent"


def _constraints_picture(case, got, expected):
    """How far the optimum is from each of the student's rows (0 for every right row)."""
    parts, _ = _constraint_parts(case, got)
    if parts is None:
        return None
    A, b = parts
    a = _spline_coefficients(*case.args).ravel()
    rows = np.arange(len(A), dtype=float)
    panel = Panel(
        "row of your A",
        "A a - b",
        [
            Series(rows, A @ a - b, "your rows, at the optimum", markers=True),
            Series(rows[[0, -1]], [0.0, 0.0], "every right row gives 0", "reference"),
        ],
        title="the minimum-derivative trajectory put into your constraints",
    )
    note = f"your A has {len(A)} rows; the reference has {len(expected[0])}"
    return Picture(f"5.3 constraints, {case.label}: rows the optimum breaks", [panel], note)


def _coefficients_wrong(mistake, waypoints, durations, r):
    if mistake is MIN_NORM:
        A, b = constraint_rows(waypoints, durations, r)
        return [np.linalg.lstsq(A, b, rcond=None)[0].reshape(len(durations), 2 * r)]
    return []


def _coefficients_reference(waypoints, durations, r):
    return min_derivative_trajectory(waypoints, durations, order=r).coeffs[:, :, 0]


def _coefficients(case, got):
    N, r = len(case.args[1]), case.args[2]
    arr, problem = as_array(got)
    if arr is None or arr.shape != (N, 2 * r) or not np.all(np.isfinite(arr)):
        return None, problem or f"expected finite coefficients of shape ({N}, {2 * r})"
    return arr, ""


def _feasible_property(case, got):
    """Through the waypoints, continuous up to derivative r - 1, at rest at both ends."""
    a, problem = _coefficients(case, got)
    if a is None:
        return False, problem
    A, b = constraint_rows(*case.args)
    residual = A @ a.ravel() - b
    scale = 1 + np.abs(b).max() + np.abs(A).max(axis=1) * np.abs(a).max()
    bad = np.abs(residual) > 1e-7 * scale
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        return False, f"constraint row {i} (in 5.3's order) is off by {fmt(residual[i])}"
    return True, "every constraint holds"


def _spline_property(case, got):
    """The same trajectory as scipy's clamped spline of degree 2r - 1."""
    a, problem = _coefficients(case, got)
    if a is None:
        return False, problem
    spline = _spline_coefficients(*case.args)
    gap = np.abs(a - spline) / (1 + np.abs(spline).max(axis=1, keepdims=True))
    if gap.max() > 1e-6:
        i, k = np.unravel_index(int(np.argmax(gap)), gap.shape)
        return False, (
            f"segment {i}: your a_{k} = {fmt(a[i, k])}, scipy's interpolating spline of degree "
            f"{2 * case.args[2] - 1} has {fmt(spline[i, k])}"
        )
    return True, "the same as scipy's spline"


def _cheapest_property(case, got):
    """No feasible perturbation tried lowers the cost: along directions that keep every
    constraint (the null space of A), the cost rises both ways."""
    from scipy.linalg import null_space  # grader only

    a, problem = _coefficients(case, got)
    if a is None:
        return False, problem
    ok, why = _feasible_property(case, got)
    if not ok:
        return False, f"not feasible, so not the optimum: {why}"
    waypoints, durations, r = case.args
    A, _ = constraint_rows(waypoints, durations, r)
    Q = min_derivative_cost(durations, r)
    x = a.ravel()
    cost = float(x @ Q @ x)
    rng = np.random.default_rng(len(x))
    basis = null_space(A)
    if basis.shape[1] == 0:
        return True, "the constraints fix the coefficients: no feasible perturbation to try"
    for _ in range(8):
        d = basis @ rng.normal(size=basis.shape[1])
        d *= 1e-3 * (1 + np.linalg.norm(x)) / np.linalg.norm(d)
        for step in (d, -d):
            other = float((x + step) @ Q @ (x + step))
            if other < cost - 1e-9 * (1 + abs(cost)):
                return False, (
                    f"a feasible perturbation of your coefficients lowers the cost from "
                    f"{fmt(cost)} to {fmt(other)}"
                )
    return True, f"eight feasible perturbations, both ways, all cost more than {fmt(cost, 5)}"


def _coefficients_picture(case, got, expected):
    a, _ = _coefficients(case, got)
    if a is None:
        return None
    waypoints, durations, r = case.args
    knots = np.concatenate([[0.0], np.cumsum(durations)])
    P = np.polynomial.polynomial
    panels = []
    for k, name in ((0, "position x"), (r, f"derivative {r}")):
        yours, ref, ts = [], [], []
        for i, (t0, h) in enumerate(zip(knots[:-1], durations)):
            tl = np.linspace(0.0, h, 41)
            ts.append(t0 + tl)
            yours.append(P.polyval(tl, P.polyder(a[i], k)))
            ref.append(P.polyval(tl, P.polyder(np.asarray(expected[0][i]), k)))
        t = np.concatenate(ts)
        series = [
            Series(t, np.concatenate(yours), "yours"),
            Series(t, np.concatenate(ref), "reference", "reference"),
        ]
        points = [Points(knots, np.asarray(waypoints), "waypoints")] if k == 0 else []
        panels.append(Panel("t [s]", name, series, points=points, title=name))
    return Picture(f"5.4 min_derivative_coeffs, {case.label}: your trajectory", panels)


REF_COST_SRC = """
def cost_matrix(T, r, n):
    import math
    f = [math.perm(j, r) if j >= r else 0 for j in range(n)]
    Q = np.zeros((n, n))
    for j in range(r, n):
        for k in range(r, n):
            p = j + k - 2 * r + 1
            Q[j, k] = f[j] * f[k] * T**p / p
    return Q
"""
REF_CONSTRAINTS_SRC = """
def constraints(waypoints, durations, r):
    import math
    w, h = np.asarray(waypoints, float), np.asarray(durations, float)
    N, nc = len(h), 2 * r

    def d(t, k):
        return np.array([math.perm(i, k) * t ** (i - k) if i >= k else 0.0 for i in range(nc)])

    def row(pieces):
        out = np.zeros(N * nc)
        for i, piece in pieces.items():
            out[i * nc:(i + 1) * nc] += piece
        return out

    rows = [row({i: d(0.0, 0)}) for i in range(N)] + [row({N - 1: d(h[-1], 0)})]
    rhs = list(w)
    for i in range(1, N):
        for k in range(r):
            rows.append(row({i - 1: d(h[i - 1], k), i: -d(0.0, k)}))
            rhs.append(0.0)
    for k in range(1, r):
        rows += [row({0: d(0.0, k)}), row({N - 1: d(h[-1], k)})]
        rhs += [0.0, 0.0]
    return np.array(rows), np.array(rhs)
"""

EXERCISE = Exercise(
    key="ex5",
    title="Exercise 5: minimum jerk and minimum snap as a quadratic program",
    filename="ex5_min_snap_qp.ipynb",
    numbers=NUMBERS,
    questions=(
        ValueQuestion(
            qid="5.1",
            title="one entry of Q and a cost, by hand",
            points=2,
            items=(
                Item("Q_jk", "the entry Q_jk of your cost matrix", Tol(rtol=1e-6, atol=1e-9)),
                Item("cost", "the cost of your polynomial", Tol(rtol=1e-6, atol=1e-9)),
            ),
            answers=_by_hand,
            mistakes=(*ENTRY_MISTAKES, CROSS_TERM_ONCE),
            reference=_by_hand_reference,
        ),
        FunctionQuestion(
            qid="5.2",
            title="cost_matrix of one segment",
            points=2,
            name="cost_matrix",
            signature="cost_matrix(T, r, n)",
            outputs=(Output("Q", EXACT),),
            reference=derivative_cost_matrix,
            public=(
                Case(
                    "acceleration of a cubic on [0, 2] (chapter 7)",
                    (2.0, 2, 4),
                    why="chapter 7's example; T = 2, so each power of T shows",
                ),
                Case(
                    "jerk, quintic, T = 1",
                    (1.0, 3, 6),
                    why="T = 1: every power of T is 1, the factors alone show",
                ),
                Case(
                    "snap, degree 7, T = 1.5",
                    (1.5, 4, 8),
                    why="minimum snap: the factors j! / (j - 4)! reach 840",
                ),
            ),
            hidden=_hidden_cost,
            properties=(
                Property("symmetric", _symmetric_property),
                Property("a^T Q a is the integral", _integral_property),
            ),
            mistakes=ENTRY_MISTAKES,
            wrong=_cost_wrong,
            picture=_cost_picture,
        ),
        FunctionQuestion(
            qid="5.3",
            title="constraints through waypoints",
            points=3,
            name="constraints",
            signature="constraints(waypoints, durations, r)",
            outputs=(Output("A", EXACT), Output("b", EXACT)),
            reference=_constraints_reference,
            public=(
                _qp_case(
                    "one jerk segment, 0 to 1 in 2 s",
                    *((0.0, 1.0), (2.0,), 3),
                    why="one segment: no joints, only the two ends",
                ),
                _qp_case(
                    "two jerk segments of 1 s and 2 s",
                    *((0.0, 1.0, 3.0), (1.0, 2.0), 3),
                    why="one joint; the second segment ends at local time 2, global time 3",
                ),
                _qp_case(
                    "the chapter's route in x, minimum snap",
                    *CHAPTER_X,
                    4,
                    why="chapter 7's route: two joints, derivatives 0 to 3 continuous",
                ),
            ),
            hidden=_hidden_qp,
            properties=(
                Property("the optimum meets every row", _spline_meets_property),
                Property("independent rows", _independent_property),
            ),
            mistakes=(GLOBAL_TIME, POSITION_VELOCITY_ONLY),
            wrong=_constraints_wrong,
            picture=_constraints_picture,
        ),
        FunctionQuestion(
            qid="5.4",
            title="min_derivative_coeffs: the KKT solve",
            points=3,
            name="min_derivative_coeffs",
            signature="min_derivative_coeffs(waypoints, durations, r)",
            outputs=(Output("coefficients", Tol(rtol=1e-6, atol=1e-8)),),
            reference=_coefficients_reference,
            public=(
                _qp_case(
                    "two jerk segments of 1 s and 2 s",
                    *((0.0, 1.0, 3.0), (1.0, 2.0), 3),
                    why="segments of different lengths: each block of Q has its own",
                ),
                _qp_case(
                    "the chapter's route in x, minimum snap",
                    *CHAPTER_X,
                    4,
                    why="chapter 7's minimum-snap route, 3 s per segment",
                ),
                _qp_case(
                    "minimum acceleration, three segments",
                    *((0.0, 2.0, 1.0, 3.0), (1.0, 1.5, 1.0), 2),
                    why="r = 2 (cubic segments), and a route that turns back",
                ),
            ),
            hidden=_hidden_qp,
            properties=(
                Property("every constraint holds", _feasible_property),
                Property("scipy's interpolating spline", _spline_property),
                Property("no feasible perturbation is cheaper", _cheapest_property),
            ),
            isolate={"cost_matrix": REF_COST_SRC, "constraints": REF_CONSTRAINTS_SRC},
            mistakes=(MIN_NORM,),
            wrong=_coefficients_wrong,
            picture=_coefficients_picture,
        ),
    ),
)
