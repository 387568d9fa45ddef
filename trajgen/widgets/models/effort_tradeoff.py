"""Model of the effort trade-off (chapter 7): a small optimal control problem solved exactly.

A point on a line, ``xddot = u``, starts at rest at 0 and must be at rest at 1 at time T. With
N steps of ``dt = T/N`` and the acceleration held over each step (zero-order hold), the
discrete problem is::

    minimize    w * sum_k u_k^2 dt  +  sum_{k=1..N} (x_k - 1)^2 dt
                  (effort E)            (tracking L: time spent away from the goal)
    subject to  x_{k+1} = x_k + dt v_k + dt^2/2 u_k,   v_{k+1} = v_k + dt u_k,
                x_0 = v_0 = 0,   x_N = 1,   v_N = 0.

Positions are linear in the accelerations, ``x = G u``, so this is a quadratic program with two
equality constraints; its KKT system is solved directly (no iterations, no tolerance). A large
weight ``w`` makes effort expensive: the point glides, and as ``w -> inf`` the solution tends
to the minimum-effort motion, the cubic ``3 (t/T)^2 - 2 (t/T)^3`` with peak acceleration
``6/T^2``. A small ``w`` makes lingering expensive: the point rushes to the goal and waits.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

#: Steps of the discretization.
N_STEPS = 100
#: Shortest horizon [s]: below it the accelerations are too large to plot usefully.
T_MIN = 0.2


@lru_cache(maxsize=8)
def dynamics_matrices(T: float, N: int = N_STEPS):
    """Positions and velocities as linear maps of the accelerations, from rest at 0.

    Returns
    -------
    G : ndarray, shape (N, N)
        ``x_k = (G u)_{k-1}`` for k = 1..N [m per m/s^2].
    Gv : ndarray, shape (N, N)
        ``v_k = (Gv u)_{k-1}`` [m/s per m/s^2].
    """
    dt = T / N
    k = np.arange(1, N + 1)[:, None]
    j = np.arange(N)[None, :]
    before = j < k
    G = np.where(before, dt**2 * (k - j - 0.5), 0.0)
    Gv = np.where(before, dt, 0.0)
    G.flags.writeable = Gv.flags.writeable = False  # cached: shared by every call
    return G, Gv


def solve_tradeoff(w: float, T: float, N: int = N_STEPS) -> np.ndarray:
    """The optimal accelerations ``u`` (shape (N,), [m/s^2]) for weight ``w`` and horizon ``T``.

    With ``H = 2 dt (w I + G^T G)`` and ``f = -2 dt G^T 1`` the cost is ``u^T H u / 2 + f^T u``
    (plus a constant), and the end conditions are ``C u = d`` with ``C = [G_N; Gv_N]``,
    ``d = [1, 0]``. Stationarity of the Lagrangian and the constraints give the KKT system::

        [[H, C^T],   [u  ]   [-f]
         [C, 0  ]] @ [lam] = [ d]
    """
    G, Gv = dynamics_matrices(float(T), N)
    dt = T / N
    H = 2 * dt * (w * np.eye(N) + G.T @ G)
    f = -2 * dt * G.sum(axis=0)  # G^T 1
    C = np.vstack([G[-1], Gv[-1]])
    K = np.block([[H, C.T], [C, np.zeros((2, 2))]])
    rhs = np.concatenate([-f, [1.0, 0.0]])
    return np.linalg.solve(K, rhs)[:N]


def _empty(w, T, message):
    nothing = np.array([])
    arrays = dict.fromkeys(("t", "x", "v", "u", "x_ref", "v_ref"), nothing)
    return {**arrays, "w": w, "T": T, "message": message}


def effort_tradeoff_frame(w: float = 0.1, T: float = 2.0, N: int = N_STEPS) -> dict:
    """One frame: the optimal motion for effort weight ``w`` [s^4] over horizon ``T`` [s].

    Returns
    -------
    dict
        ``t`` (N+1,) [s], ``x`` (N+1,) [m], ``v`` (N+1,) [m/s], ``u`` (N,) [m/s^2] held on
        ``[t_k, t_k+1)``; ``x_ref, v_ref`` (N+1,): the minimum-effort cubic;
        ``w, T, effort, tracking, cost, peak_u, peak_v, t90`` (first time x >= 0.9, [s]),
        ``u_ref_peak`` (6/T^2), ``message``.
    """
    w, T = float(w), float(T)
    if not w > 0:
        return _empty(
            w,
            T,
            f"w = {w:g}: the effort weight must be positive (at w = 0 nothing limits the "
            "acceleration, and the point would jump to the goal at once).",
        )
    if not T >= T_MIN:
        return _empty(w, T, f"T = {T:g} s is too short: choose a horizon of at least {T_MIN:g} s.")
    u = solve_tradeoff(w, T, N)
    dt = T / N
    G, Gv = dynamics_matrices(T, N)
    x = np.concatenate([[0.0], G @ u])
    v = np.concatenate([[0.0], Gv @ u])
    t = np.linspace(0.0, T, N + 1)
    s = t / T
    effort = float(np.sum(u**2) * dt)
    tracking = float(np.sum((x[1:] - 1.0) ** 2) * dt)
    return {
        "t": t,
        "x": x,
        "v": v,
        "u": u,
        "x_ref": 3 * s**2 - 2 * s**3,
        "v_ref": (6 * s - 6 * s**2) / T,
        "w": w,
        "T": float(T),
        "effort": effort,
        "tracking": tracking,
        "cost": w * effort + tracking,
        "peak_u": float(np.max(np.abs(u))),
        "peak_v": float(np.max(np.abs(v))),
        "t90": float(t[np.argmax(x >= 0.9)]),
        "u_ref_peak": 6.0 / T**2,
        "message": "",
    }
