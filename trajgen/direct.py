"""The direct method: a discretized unicycle as a nonlinear program (chapter 7, second half).

:func:`direct_min_effort` discretizes the unicycle at N steps with forward Euler and hands the
resulting nonlinear program to :func:`scipy.optimize.minimize`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._validate import finite_array, integer, nonnegative, positive


@dataclass(frozen=True)
class DirectSolution:
    """Result of :func:`direct_min_effort`.

    Attributes
    ----------
    t : ndarray, shape (N + 1,)
        Time points [s].
    states : ndarray, shape (N + 1, 3)
        ``(x, y, theta)`` at each time point [m, m, rad].
    inputs : ndarray, shape (N, 2)
        ``(V, omega)`` held over each step [m/s, rad/s].
    cost : float
        ``sum (w_V V^2 + w_omega omega^2) dt``.
    success : bool
        The solver's verdict.
    message : str
        The solver's message.
    nit : int
        Solver iterations.
    """

    t: np.ndarray
    states: np.ndarray
    inputs: np.ndarray
    cost: float
    success: bool
    message: str
    nit: int = 0

    @property
    def dt(self) -> float:
        """Step [s]."""
        return float(self.t[1] - self.t[0])

    def residual(self) -> np.ndarray:
        """Forward-Euler defects ``x_{i+1} - x_i - dt f(x_i, u_i)``, shape (N, 3)."""
        return _euler_defects(self.states, self.inputs, self.dt)


def _euler_defects(X, U, dt):
    th, V, om = X[:-1, 2], U[:, 0], U[:, 1]
    f = np.stack([V * np.cos(th), V * np.sin(th), om], axis=1)
    return X[1:] - X[:-1] - dt * f


def effort_cost(inputs, dt, w_V: float = 1.0, w_omega: float = 1.0) -> float:
    """The direct method's cost ``sum (w_V V_i^2 + w_omega omega_i^2) dt``.

    Parameters
    ----------
    inputs : array_like, shape (N, 2)
        ``(V, omega)`` per step [m/s, rad/s].
    dt : float
        Step [s], > 0.
    w_V, w_omega : float
        Weights, >= 0.

    Examples
    --------
    Two half-second steps at 1 m/s, turning at 0.5 rad/s one way and then the other:

    >>> effort_cost([[1.0, 0.5], [1.0, -0.5]], dt=0.5)
    1.25
    """
    U = finite_array("inputs", inputs, shape=(None, 2))
    dt = positive("dt", dt)
    w_V, w_omega = nonnegative("w_V", w_V), nonnegative("w_omega", w_omega)
    return float(dt * np.sum(w_V * U[:, 0] ** 2 + w_omega * U[:, 1] ** 2))


def direct_min_effort(
    start,
    goal,
    T,
    N: int = 30,
    v_max: float = 1.0,
    omega_max: float = 1.0,
    w_V: float = 1.0,
    w_omega: float = 1.0,
    maxiter: int = 200,
) -> DirectSolution:
    """Minimum-effort unicycle trajectory by the direct method (forward Euler + SLSQP).

    Unknowns are the states ``x_i = (x, y, theta)`` at ``t_i = i T / N`` (i = 0..N) and the
    inputs ``u_i = (V, omega)`` held over each step (i = 0..N-1). The nonlinear program is::

        minimize    sum_i (w_V V_i^2 + w_omega omega_i^2) dt
        subject to  x_{i+1} = x_i + dt (V_i cos theta_i, V_i sin theta_i, omega_i)
                    x_0 = start,  x_N = goal
                    |V_i| <= v_max,  |omega_i| <= omega_max

    solved by :func:`scipy.optimize.minimize` (SLSQP) with analytic gradients and Jacobians,
    from a straight-line initial guess.

    Parameters
    ----------
    start, goal : array_like, shape (3,)
        ``(x, y, theta)`` [m, m, rad]. The goal heading is used modulo 2 pi, as the angle
        nearest the start heading (no extra full turns).
    T : float
        Horizon [s], > 0.
    N : int
        Number of steps, >= 2.
    v_max, omega_max : float
        Bounds on |V| [m/s] and |omega| [rad/s], > 0.
    w_V, w_omega : float
        Cost weights, >= 0, not both zero.
    maxiter : int
        Iteration limit of the solver, >= 1.

    Returns
    -------
    DirectSolution
        Check ``success``: the solver may still fail when the goal is barely reachable.

    Raises
    ------
    ValueError
        On bad arguments, and when the goal is farther than ``v_max * T`` (out of reach).

    Examples
    --------
    Two metres ahead and one to the left in 4 s, on 10 steps:

    >>> sol = direct_min_effort((0, 0, 0), (2, 1, 0), T=4.0, N=10)
    >>> sol.success, sol.states.shape, sol.inputs.shape
    (True, (11, 3), (10, 2))
    >>> bool(np.abs(sol.residual()).max() < 1e-8), np.allclose(sol.states[-1], [2, 1, 0])
    (True, True)
    """
    start = finite_array("start", start, shape=(3,))
    goal = finite_array("goal", goal, shape=(3,)).copy()
    T = positive("T", T)
    N, maxiter = integer("N", N, 2), integer("maxiter", maxiter, 1)
    v_max, omega_max = positive("v_max", v_max), positive("omega_max", omega_max)
    w_V, w_omega = nonnegative("w_V", w_V), nonnegative("w_omega", w_omega)
    if w_V == 0 and w_omega == 0:
        raise ValueError("`w_V` and `w_omega` must not both be zero; got 0.0 and 0.0")
    goal[2] = start[2] + np.angle(np.exp(1j * (goal[2] - start[2])))
    dist = float(np.hypot(*(goal[:2] - start[:2])))
    if dist > v_max * T:
        raise ValueError(
            f"`T` must be at least distance / v_max = {dist / v_max:g} s to reach the goal at "
            f"speed <= v_max = {v_max:g} m/s; got {T:g}"
        )
    dt = T / N
    nx = 3 * (N + 1)

    def split(z):
        return z[:nx].reshape(N + 1, 3), z[nx:].reshape(N, 2)

    w = np.tile([w_V, w_omega], N)

    def cost(z):
        return dt * np.sum(w * z[nx:] ** 2)

    def cost_grad(z):
        g = np.zeros_like(z)
        g[nx:] = 2 * dt * w * z[nx:]
        return g

    def eq(z):
        X, U = split(z)
        return np.concatenate([_euler_defects(X, U, dt).ravel(), X[0] - start, X[-1] - goal])

    # Constant parts of the constraint Jacobian: +I on x_{i+1}, -I on x_i, the boundary rows.
    J0 = np.zeros((3 * N + 6, nx + 2 * N))
    ii = np.arange(3 * N)
    J0[ii, ii + 3] = 1.0
    J0[ii, ii] = -1.0
    J0[3 * N + np.arange(3), np.arange(3)] = 1.0
    J0[3 * N + 3 + np.arange(3), 3 * N + np.arange(3)] = 1.0
    steps = np.arange(N)

    def eq_jac(z):
        X, U = split(z)
        th, V = X[:-1, 2], U[:, 0]
        c, s = np.cos(th), np.sin(th)
        J = J0.copy()
        # d(defect)/d(theta_i): -dt (-V sin, V cos, 0)
        J[3 * steps, 3 * steps + 2] = dt * V * s
        J[3 * steps + 1, 3 * steps + 2] = -dt * V * c
        # d(defect)/d(V_i), d(defect)/d(omega_i)
        J[3 * steps, nx + 2 * steps] = -dt * c
        J[3 * steps + 1, nx + 2 * steps] = -dt * s
        J[3 * steps + 2, nx + 2 * steps + 1] = -dt
        return J

    # Straight-line guess: positions and heading interpolated, inputs their averages.
    u = np.linspace(0.0, 1.0, N + 1)[:, None]
    X0 = start + u * (goal - start)
    U0 = np.tile(
        [min(dist / T, v_max), np.clip((goal[2] - start[2]) / T, -omega_max, omega_max)], (N, 1)
    )
    z0 = np.concatenate([X0.ravel(), U0.ravel()])
    bounds = [(None, None)] * nx + [(-v_max, v_max), (-omega_max, omega_max)] * N

    from scipy.optimize import minimize  # see trajgen/__init__.py

    res = minimize(
        cost,
        z0,
        jac=cost_grad,
        method="SLSQP",
        bounds=bounds,
        constraints=[{"type": "eq", "fun": eq, "jac": eq_jac}],
        options={"maxiter": int(maxiter), "ftol": 1e-10},
    )
    X, U = split(res.x)
    return DirectSolution(
        t=np.linspace(0.0, T, N + 1),
        states=X.copy(),
        inputs=U.copy(),
        cost=float(cost(res.x)),
        success=bool(res.success),
        message=str(res.message),
        nit=int(getattr(res, "nit", 0)),
    )
