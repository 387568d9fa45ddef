"""Open loop and closed loop: executing a trajectory on a disturbed unicycle.

The lesson's chapter 9. A planned trajectory is open loop: a function of time only. Here it is
executed three ways on a unicycle that a seeded disturbance pushes each step:

* :func:`open_loop` replays the planned ``V(t), omega(t)`` and ignores where the robot is;
* :class:`TrackingController` compares the measured pose with the reference and corrects
  (the two-layer architecture: a reference plus a tracker);
* :func:`receding_horizon` re-plans a flat trajectory from the measured pose every tick and
  executes only its first slice.

:func:`compare_open_closed` runs all three on the same disturbance, for the chapter's figure.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._validate import finite_array, integer, nonnegative, positive
from .flatness import UnicycleTrajectory, _check_pose, flat_to_state_input, plan_unicycle


def _steps(T, dt):
    """Number of steps and the step [s]: ``n = ceil(T / dt)``, step ``T / n <= dt``."""
    T, dt = positive("T", T), positive("dt", dt)
    if dt > T:
        raise ValueError(f"`dt` must be <= T = {T:g}; got {dt:g}")
    n = int(np.ceil(T / dt - 1e-9))
    return n, T / n


def _check_traj(traj):
    if not all(hasattr(traj, name) for name in ("flat", "derivatives", "T")):
        raise TypeError(
            "`traj` must be a trajectory with .flat(t, k), .derivatives(t, upto) and .T (e.g. "
            f"from plan_unicycle); got {type(traj).__name__}"
        )
    return traj


def reference_at(traj, t):
    """Pose and inputs of a flat-output trajectory at one time, safe where it stops.

    Parameters
    ----------
    traj : UnicycleTrajectory
        Anything with ``.derivatives(t, upto)`` (derivatives of (x, y)) and ``.T``.
    t : float
        Time [s]; clipped to [0, T].

    Returns
    -------
    ndarray, shape (5,)
        ``(x, y, theta, V, omega)`` [m, m, rad, m/s, rad/s]. Where the robot is stopped
        (``V < V_SINGULAR``) the heading is that of the acceleration (the direction the robot
        is about to move) and omega is 0, instead of the undefined 0/0.

    Examples
    --------
    A rest-to-rest move along +y: at t = 0 the robot stands still, facing where it will go.

    >>> traj = plan_unicycle((0, 0, 0, 0), (0, 2, 0, 0), 2.0)
    >>> x, y, theta, V, omega = reference_at(traj, 0.0)
    >>> [round(float(v), 6) for v in (theta, V, omega)]
    [1.570796, 0.0, 0.0]
    """
    t = min(max(float(t), 0.0), traj.T)
    p, v, a = traj.derivatives(t, 2)
    theta, V, omega = flat_to_state_input(v[0], v[1], a[0], a[1], at_rest="nan")
    if np.isnan(theta):
        theta, omega = float(np.arctan2(a[1], a[0])), 0.0
    return np.array([p[0], p[1], theta, V, omega])


def unicycle_step(pose, V, omega, h) -> np.ndarray:
    """Exact unicycle motion over ``h`` seconds with ``V`` and ``omega`` held constant.

    The robot moves along a circular arc (a straight line when omega = 0). Written with
    ``sinc`` so it stays exact and smooth as omega -> 0::

        chord = V h sinc(omega h / 2),  direction = theta + omega h / 2

    Parameters
    ----------
    pose : array_like, shape (3,)
        ``(x, y, theta)`` [m, m, rad].
    V, omega : float
        Speed [m/s] and turn rate [rad/s].
    h : float
        Step [s].

    Returns
    -------
    ndarray, shape (3,)

    Examples
    --------
    A quarter circle of radius 2 / pi in 1 s, and a straight metre:

    >>> np.round(unicycle_step((0.0, 0.0, 0.0), 1.0, np.pi / 2, 1.0), 6)
    array([0.63662 , 0.63662 , 1.570796])
    >>> np.allclose(unicycle_step((0.0, 0.0, 0.0), 1.0, 0.0, 1.0), [1, 0, 0])
    True
    """
    x, y, th = pose
    half = 0.5 * omega * h
    chord = V * h * np.sinc(half / np.pi)  # np.sinc(x) = sin(pi x) / (pi x)
    mid = th + half
    return np.array([x + chord * np.cos(mid), y + chord * np.sin(mid), th + omega * h])


@dataclass(frozen=True)
class Disturbance:
    """A seeded push on the pose after every step: a steady drift plus random kicks.

    Over a step of ``h`` seconds the pose moves by ``bias * h`` plus Gaussian noise with
    standard deviations ``sigma_xy sqrt(h)`` (x and y) and ``sigma_theta sqrt(h)`` (theta), so
    the effect does not depend on the step size (a random walk with drift).

    Parameters
    ----------
    sigma_xy : float
        Noise intensity on x and y [m / sqrt(s)], >= 0.
    sigma_theta : float
        Noise intensity on the heading [rad / sqrt(s)], >= 0.
    seed : int
        Seed of :func:`numpy.random.default_rng`: the same seed gives the same pushes, so every
        controller meets the same disturbance and a run can be repeated.
    bias : array_like, shape (3,)
        Steady drift ``(vx, vy, omega)`` [m/s, m/s, rad/s], e.g. a side wind.
    """

    sigma_xy: float = 0.0
    sigma_theta: float = 0.0
    seed: int = 0
    bias: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        object.__setattr__(self, "sigma_xy", nonnegative("sigma_xy", self.sigma_xy))
        object.__setattr__(self, "sigma_theta", nonnegative("sigma_theta", self.sigma_theta))
        integer("seed", self.seed, 0)
        bias = finite_array("bias", self.bias, shape=(3,))
        object.__setattr__(self, "bias", tuple(float(b) for b in bias))

    def pushes(self, n: int, h: float) -> np.ndarray:
        """The pushes of ``n`` steps of ``h`` seconds, shape (n, 3); the same for the same seed."""
        h = positive("h", h)
        rng = np.random.default_rng(self.seed)
        sigma = np.array([self.sigma_xy, self.sigma_xy, self.sigma_theta])
        return np.asarray(self.bias) * h + rng.standard_normal((n, 3)) * sigma * np.sqrt(h)


@dataclass(frozen=True)
class Rollout:
    """A simulated run.

    Attributes
    ----------
    t : ndarray, shape (n + 1,)
        Times [s].
    poses : ndarray, shape (n + 1, 3)
        ``(x, y, theta)`` at each time, after that step's push; theta is not wrapped.
    inputs : ndarray, shape (n, 2)
        ``(V, omega)`` commanded over each step.
    pushes : ndarray, shape (n, 3)
        What the disturbance added after each step (zeros without one).
    plans : list of UnicycleTrajectory
        For receding horizon, the plan made at each tick (empty otherwise).
    """

    t: np.ndarray
    poses: np.ndarray
    inputs: np.ndarray
    pushes: np.ndarray
    plans: list = field(default_factory=list)

    def final_error(self, goal) -> float:
        """Distance [m] from the final position to ``goal`` (x, y, ...; extra entries ignored)."""
        goal = finite_array("goal", goal, ndim=1)
        if len(goal) < 2:
            raise ValueError(f"`goal` must have at least (x, y); got shape {goal.shape}")
        return float(np.hypot(*(self.poses[-1, :2] - goal[:2])))

    def deviation(self, traj) -> np.ndarray:
        """Distance [m] from the reference position at every time, shape (n + 1,)."""
        traj = _check_traj(traj)
        ref = traj.flat(np.clip(self.t, 0.0, traj.T), 0)
        return np.hypot(*(self.poses[:, :2] - ref).T)


def simulate_unicycle(pose0, controller, T, dt, disturbance: Disturbance | None = None) -> Rollout:
    """Run a controller on the unicycle, integrating each step exactly.

    At each step ``k`` the controller sees ``(t_k, pose_k)`` and returns ``(V, omega)``; they
    are held over the step (sample and hold) and the pose moves along the exact arc
    (:func:`unicycle_step`); then the disturbance pushes it.

    Parameters
    ----------
    pose0 : array_like, shape (3,)
        Initial ``(x, y, theta)`` [m, m, rad].
    controller : callable
        ``controller(t, pose) -> (V, omega)`` with ``t`` [s], ``pose`` an ndarray (3,).
    T : float
        Duration [s], > 0.
    dt : float
        Largest step [s], 0 < dt <= T. The step used is ``T / ceil(T / dt)`` so the run ends
        exactly at T.
    disturbance : Disturbance, optional
        Pushes after each step; None for a perfect world.

    Returns
    -------
    Rollout

    Examples
    --------
    Replaying a straight 4 m plan in a perfect world ends on the goal:

    >>> ref = plan_unicycle((0, 0, 0, 1), (4, 0, 0, 1), 4.0)
    >>> run = simulate_unicycle((0, 0, 0), open_loop(ref), T=4.0, dt=0.1)
    >>> run.poses.shape, bool(run.final_error((4, 0)) < 1e-9)
    ((41, 3), True)
    """
    pose = finite_array("pose0", pose0, shape=(3,))
    if not callable(controller):
        raise TypeError(
            f"`controller` must be callable (t, pose) -> (V, omega); got {controller!r}"
        )
    n, h = _steps(T, dt)
    if disturbance is not None and not isinstance(disturbance, Disturbance):
        raise TypeError(
            f"`disturbance` must be a Disturbance or None; got {type(disturbance).__name__}"
        )
    pushes = np.zeros((n, 3)) if disturbance is None else disturbance.pushes(n, h)
    t = np.arange(n + 1) * h
    poses = np.empty((n + 1, 3))
    inputs = np.empty((n, 2))
    poses[0] = pose
    for k in range(n):
        u = np.asarray(controller(float(t[k]), poses[k].copy()), dtype=float)
        if u.shape != (2,) or not np.all(np.isfinite(u)):
            raise ValueError(
                f"`controller` must return two finite numbers (V, omega); got {u.tolist()} "
                f"at t = {t[k]:g}"
            )
        inputs[k] = u
        poses[k + 1] = unicycle_step(poses[k], u[0], u[1], h) + pushes[k]
    return Rollout(t=t, poses=poses, inputs=inputs, pushes=pushes)


def open_loop(traj):
    """A controller that replays the trajectory's ``V(t), omega(t)`` and ignores the pose.

    Parameters
    ----------
    traj : UnicycleTrajectory
        The plan. After ``traj.T`` the robot stops (V = omega = 0).

    Returns
    -------
    callable
        ``(t, pose) -> (V, omega)``.

    Examples
    --------
    >>> ctrl = open_loop(plan_unicycle((0, 0, 0, 1), (4, 0, 0, 1), 4.0))
    >>> [round(float(u), 9) for u in ctrl(2.0, None)], ctrl(5.0, None)
    ([1.0, 0.0], (0.0, 0.0))
    """
    traj = _check_traj(traj)

    def controller(t, pose):
        if t > traj.T:
            return 0.0, 0.0
        _, _, _, V, omega = reference_at(traj, t)
        return V, omega

    return controller


def tracking_errors(reference, pose):
    """The tracking error in the robot's frame: ahead, to the left, and in heading.

    ::

        e_x     =  cos(theta) (x_r - x) + sin(theta) (y_r - y)
        e_y     = -sin(theta) (x_r - x) + cos(theta) (y_r - y)
        e_theta =  theta_r - theta, wrapped to (-pi, pi]

    Parameters
    ----------
    reference : array_like, shape (..., 3) or more
        ``(x_r, y_r, theta_r, ...)`` [m, m, rad]: the pose where the robot should be (entries
        after the third are ignored).
    pose : array_like, shape (..., 3)
        The measured ``(x, y, theta)``; broadcasts with ``reference`` (one reference, many
        robots).

    Returns
    -------
    e_x, e_y, e_theta : ndarray
        Of the broadcast shape [m, m, rad].

    Examples
    --------
    Facing north, the reference 1 m to the east is 1 m to the robot's right:

    >>> [round(float(e), 9) for e in tracking_errors((1.0, 0.0, np.pi / 2), (0.0, 0.0, np.pi / 2))]
    [0.0, -1.0, 0.0]
    """
    ref = finite_array("reference", reference)
    pose = finite_array("pose", pose)
    if ref.shape[-1:] < (3,) or pose.shape[-1:] != (3,):
        raise ValueError(
            f"`reference` and `pose` must end in (x, y, theta); got shapes {ref.shape} and "
            f"{pose.shape}"
        )
    x, y, th = np.moveaxis(pose, -1, 0)
    xr, yr, thr = np.moveaxis(ref[..., :3], -1, 0)
    c, s = np.cos(th), np.sin(th)
    dx, dy = xr - x, yr - y
    return c * dx + s * dy, -s * dx + c * dy, np.angle(np.exp(1j * (thr - th)))


def tracking_law(reference, pose, kx: float = 2.0, ky: float = 8.0, ktheta: float = 4.0):
    """The commands of the unicycle tracking law (Kanayama et al., 1990), vectorised.

    With the errors of :func:`tracking_errors` and the reference inputs ``V_r, omega_r``::

        V     = V_r cos(e_theta) + kx e_x
        omega = omega_r + V_r (ky e_y + ktheta sin(e_theta))

    On the reference every error is zero and the commands are the reference inputs.

    Parameters
    ----------
    reference : array_like, shape (..., 5)
        ``(x_r, y_r, theta_r, V_r, omega_r)`` [m, m, rad, m/s, rad/s].
    pose : array_like, shape (..., 3)
        The measured ``(x, y, theta)``; broadcasts with ``reference``.
    kx, ky, ktheta : float
        Gains [1/s], [1/m^2], [1/m], >= 0 (the chapter's 2, 8 and 4).

    Returns
    -------
    V, omega : ndarray
        Commands [m/s], [rad/s] of the broadcast shape.

    Examples
    --------
    One reference, two robots: on the plan, and 0.1 m to its right (it steers left):

    >>> ref = (1.0, 0.0, 0.0, 1.0, 0.0)
    >>> V, omega = tracking_law(ref, [[1.0, 0.0, 0.0], [1.0, -0.1, 0.0]])
    >>> V.tolist(), omega.round(6).tolist()
    ([1.0, 1.0], [0.0, 0.8])
    """
    ref = finite_array("reference", reference)
    if ref.shape[-1:] != (5,):
        raise ValueError(
            f"`reference` must end in (x_r, y_r, theta_r, V_r, omega_r); got shape {ref.shape}"
        )
    kx, ky, ktheta = (nonnegative(n, k) for n, k in (("kx", kx), ("ky", ky), ("ktheta", ktheta)))
    ex, ey, eth = tracking_errors(ref, pose)
    Vr, wr = ref[..., 3], ref[..., 4]
    return Vr * np.cos(eth) + kx * ex, wr + Vr * (ky * ey + ktheta * np.sin(eth))


class TrackingController:
    """Closed-loop tracker of a reference trajectory (the classical unicycle tracking law).

    The error is expressed in the robot's frame, with the reference pose ``(x_r, y_r,
    theta_r)``::

        e_x     =  cos(theta) (x_r - x) + sin(theta) (y_r - y)    (ahead)
        e_y     = -sin(theta) (x_r - x) + cos(theta) (y_r - y)    (to the left)
        e_theta =  theta_r - theta, wrapped to (-pi, pi]

    and the commands add corrections to the reference inputs ``V_r, omega_r``::

        V     = V_r cos(e_theta) + kx e_x
        omega = omega_r + V_r (ky e_y + ktheta sin(e_theta))

    With positive gains and a reference that keeps moving, the error decays (Kanayama et al.,
    1990). After ``traj.T`` the reference holds its final pose with ``V_r = omega_r = 0``.

    Parameters
    ----------
    traj : UnicycleTrajectory
        The reference.
    kx : float
        Along-track gain [1/s], >= 0.
    ky : float
        Cross-track gain [1/m^2], >= 0.
    ktheta : float
        Heading gain [1/m], >= 0.

    Examples
    --------
    A robot 0.1 m to the right of the reference steers left (omega > 0):

    >>> ref = plan_unicycle((0, 0, 0, 1), (4, 0, 0, 1), 4.0)
    >>> V, omega = TrackingController(ref)(1.0, np.array([1.0, -0.1, 0.0]))
    >>> round(V, 6), omega > 0
    (1.0, True)
    """

    def __init__(self, traj, kx: float = 2.0, ky: float = 8.0, ktheta: float = 4.0):
        self.traj = _check_traj(traj)
        self.kx = nonnegative("kx", kx)
        self.ky = nonnegative("ky", ky)
        self.ktheta = nonnegative("ktheta", ktheta)

    def errors(self, t, pose) -> np.ndarray:
        """``(e_x, e_y, e_theta)`` of ``pose`` against the reference at ``t``, shape (3,)."""
        return np.array(tracking_errors(reference_at(self.traj, t)[:3], pose))

    def __call__(self, t, pose):
        ref = reference_at(self.traj, t)
        if t > self.traj.T:
            ref[3:] = 0.0  # the reference holds its final pose
        V, omega = tracking_law(ref, pose, self.kx, self.ky, self.ktheta)
        return float(V), float(omega)


def replan(pose, speed, goal, remaining, min_horizon: float = 1.0) -> UnicycleTrajectory:
    """One receding-horizon re-plan: the flat cubic from the measured pose to the goal.

    The plan starts at the measured pose with the given speed and reaches the goal over the
    time remaining. When that is shorter than ``min_horizon`` (near the end, where a plan over
    almost no time would demand huge inputs), it looks ``min_horizon`` ahead instead, to where
    the goal's own motion (straight on at the goal speed) would be by then, so that it still
    passes the goal when it is due.

    Parameters
    ----------
    pose : array_like, shape (3,)
        Measured ``(x, y, theta)`` [m, m, rad].
    speed : float
        Speed to start the plan with [m/s], > 0 (at V = 0 the plan would lose the heading).
    goal : array_like, shape (4,)
        ``(x, y, theta, V)`` due when ``remaining`` has passed.
    remaining : float
        Time left until the goal is due [s], >= 0.
    min_horizon : float
        Shortest planning horizon [s], > 0.

    Returns
    -------
    UnicycleTrajectory
        The plan, in its own time from 0 to ``max(remaining, min_horizon)``.

    Examples
    --------
    Pushed 0.2 m to the left with 2 s to go, and with 0.5 s to go (1 s ahead, 0.5 m past the
    goal, where it would be by then):

    >>> plan = replan((2.0, 0.2, 0.0), 1.0, (4, 0, 0, 1), remaining=2.0)
    >>> plan.T, (np.round(plan.flat(2.0), 12) + 0.0).tolist()  # + 0.0: no "-0."
    (2.0, [4.0, 0.0])
    >>> late = replan((3.5, 0.1, 0.0), 1.0, (4, 0, 0, 1), remaining=0.5)
    >>> late.T, (np.round(late.flat(1.0), 12) + 0.0).tolist()
    (1.0, [4.5, 0.0])
    """
    pose = finite_array("pose", pose, shape=(3,))
    x, y, th, V = _check_pose("goal", goal)
    remaining = nonnegative("remaining", remaining)
    horizon = max(remaining, positive("min_horizon", min_horizon))
    ahead = V * (horizon - remaining)
    target = (x + ahead * np.cos(th), y + ahead * np.sin(th), th, V)
    return plan_unicycle((*pose, positive("speed", speed)), target, horizon)


class _RecedingHorizon:
    """A controller that re-plans every tick from the measured pose (used by
    :func:`receding_horizon`).

    At time ``t`` it fits ``plan_unicycle((x, y, theta, V_c), goal, T - t)`` from the measured
    pose (over at least ``min_horizon``, see :func:`replan`), with ``V_c`` the speed it is
    currently commanding, kept at least ``v_floor``: at V = 0 the flat map is singular and the
    plan would lose the measured heading. It returns that plan's inputs at its start. Called
    once per step, in order.

    Parameters
    ----------
    goal : array_like, shape (4,)
        ``(x, y, theta, V)`` to reach at ``T``.
    T : float
        Time [s] at which the goal is due.
    h : float
        Step [s] of the simulation that calls it.
    v0 : float
        Commanded speed at the start [m/s].
    min_horizon : float
        Shortest re-planning horizon [s]; near the end the plan would otherwise shrink to
        nothing and demand huge inputs.
    v_floor : float
        Smallest speed [m/s] used as the plan's starting speed.
    """

    def __init__(self, goal, T, h, v0, min_horizon, v_floor):
        self.goal = np.asarray(goal, dtype=float)
        self.T, self.h = float(T), float(h)
        self.v_cmd = float(v0)
        self.min_horizon, self.v_floor = float(min_horizon), float(v_floor)
        self.plans: list[UnicycleTrajectory] = []

    def __call__(self, t, pose):
        speed = max(self.v_cmd, self.v_floor)
        plan = replan(pose, speed, self.goal, self.T - t, self.min_horizon)
        self.plans.append(plan)
        _, _, _, _, omega = reference_at(plan, 0.0)
        # Where the plan expects to be one tick later: the speed to start the next plan from.
        self.v_cmd = reference_at(plan, self.h)[3]
        return speed, omega


def receding_horizon(
    start,
    goal,
    T,
    dt,
    disturbance: Disturbance | None = None,
    min_horizon: float = 1.0,
    v_floor: float = 0.05,
) -> Rollout:
    """Receding-horizon execution: re-plan a flat trajectory from the measured pose each tick.

    Each tick fits a cubic flat trajectory (:func:`~trajgen.flatness.plan_unicycle`) from the
    measured pose and the current commanded speed to the goal over the remaining time (never
    below ``min_horizon``), executes only its first slice of ``dt``, and repeats.

    Parameters
    ----------
    start, goal : array_like, shape (4,)
        ``(x, y, theta, V)`` [m, m, rad, m/s] at ``t = 0`` and ``t = T``.
    T : float
        Duration [s], > 0.
    dt : float
        Tick [s], 0 < dt <= T (the step used is ``T / ceil(T / dt)``).
    disturbance : Disturbance, optional
    min_horizon : float
        Shortest planning horizon [s], > 0.
    v_floor : float
        Smallest starting speed of a plan [m/s], > 0.

    Returns
    -------
    Rollout
        With ``plans``: the plan made at each tick.

    Examples
    --------
    >>> push = Disturbance(sigma_xy=0.05, seed=1)
    >>> run = receding_horizon((0, 0, 0, 1), (4, 0, 0, 1), T=4.0, dt=0.1, disturbance=push)
    >>> len(run.plans), bool(run.final_error((4, 0)) < 0.1)
    (40, True)
    """
    start = _check_pose("start", start)
    goal = _check_pose("goal", goal)
    n, h = _steps(T, dt)
    min_horizon = positive("min_horizon", min_horizon)
    v_floor = positive("v_floor", v_floor)
    ctrl = _RecedingHorizon(goal, n * h, h, start[3], min_horizon, v_floor)
    run = simulate_unicycle(start[:3], ctrl, T, dt, disturbance)
    return Rollout(t=run.t, poses=run.poses, inputs=run.inputs, pushes=run.pushes, plans=ctrl.plans)


@dataclass(frozen=True)
class Comparison:
    """Open loop, closed-loop tracking and receding horizon on the same disturbance.

    Attributes
    ----------
    reference : UnicycleTrajectory
        The plan from start to goal, what open loop replays and the tracker follows.
    goal : ndarray, shape (4,)
    open_loop, tracking, receding : Rollout
    """

    reference: UnicycleTrajectory
    goal: np.ndarray
    open_loop: Rollout
    tracking: Rollout
    receding: Rollout

    @property
    def final_errors(self) -> dict:
        """Final distance to the goal [m] of each run: keys "open loop", "tracking",
        "receding horizon"."""
        return {
            "open loop": self.open_loop.final_error(self.goal),
            "tracking": self.tracking.final_error(self.goal),
            "receding horizon": self.receding.final_error(self.goal),
        }


def compare_open_closed(
    start,
    goal,
    T,
    dt,
    disturbance: Disturbance | None = None,
    gains=(2.0, 8.0, 4.0),
    min_horizon: float = 1.0,
    v_floor: float = 0.05,
) -> Comparison:
    """Plan once, then run open loop, tracking and receding horizon under one disturbance.

    Parameters
    ----------
    start, goal : array_like, shape (4,)
        ``(x, y, theta, V)`` [m, m, rad, m/s]; the start speed must be positive (at V = 0 a
        flat plan's initial heading follows its acceleration, not theta, and open loop would
        start misaligned).
    T : float
        Duration [s], > 0.
    dt : float
        Step [s], 0 < dt <= T.
    disturbance : Disturbance, optional
        The same seeded pushes hit all three runs.
    gains : (kx, ky, ktheta)
        Of the :class:`TrackingController`.
    min_horizon, v_floor : float
        Of :func:`receding_horizon`.

    Returns
    -------
    Comparison
        ``.final_errors`` gives the three final distances to the goal.

    Examples
    --------
    Under the same seeded pushes, feedback ends nearer the goal than replaying the plan:

    >>> push = Disturbance(sigma_xy=0.05, seed=1)
    >>> c = compare_open_closed((0, 0, 0, 1), (4, 0, 0, 1), T=4.0, dt=0.1, disturbance=push)
    >>> e = c.final_errors
    >>> sorted(e), bool(e["tracking"] < e["open loop"])
    (['open loop', 'receding horizon', 'tracking'], True)
    """
    start = _check_pose("start", start)
    goal = _check_pose("goal", goal)
    if start[3] <= 0:
        raise ValueError(
            f"`start` speed V must be positive, so that the plan leaves along theta; got {start[3]}"
        )
    gains = finite_array("gains", gains, shape=(3,))
    ref = plan_unicycle(start, goal, T)
    return Comparison(
        reference=ref,
        goal=goal,
        open_loop=simulate_unicycle(start[:3], open_loop(ref), T, dt, disturbance),
        tracking=simulate_unicycle(start[:3], TrackingController(ref, *gains), T, dt, disturbance),
        receding=receding_horizon(start, goal, T, dt, disturbance, min_horizon, v_floor),
    )
