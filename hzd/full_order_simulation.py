"""Full-order closed-loop simulation: the independent check of the HZD evaluation.

The full stance model ``M q'' + Q = B (u + tau_passive)`` (Pinocchio path, foot 1 pinned)
is driven by the input-output linearizing controller of Sec. 2.3.2 with PD output dynamics
``y'' = -K_D y' - K_P y`` (Eq. 55) on ``y = h(theta) - q_J`` (Eq. 52). Each step ends at the
event ``theta = theta-``, where the impact map (Eqs. 19-29) is applied and the legs swap.
Nothing of the quadrature is reused: a gait is real when this reproduces it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hzdwalk.hzd.exceptions import InvalidGaitError
from hzdwalk.hzd.gait_evaluator import ModelSettings
from hzdwalk.hzd.gait_parameters import GaitParameters
from hzdwalk.hzd.limits import MAX_KD, MAX_KP, MAX_RHS_EVALUATIONS
from hzdwalk.hzd.orbit_constants import gravity_components
from hzdwalk.hzd.quadrature import cumulative_trapezoid, positive_part_integral
from hzdwalk.robot import ActuatorModel, PlanarBiped

#: Controller gains of Eq. 55 (the paper's K_P [1/s^2] and K_D [1/s]).
KP = 400.0
KD = 40.0


@dataclass(frozen=True)
class StepRecord:
    """What happened in one simulated step.

    Attributes:
        index: Step number from 0.
        completed: Whether the step reached theta- (False: it stopped or timed out).
        step_time: Duration [s].
        step_length: Swing-foot x at impact relative to the stance foot [m].
        L1_minus: Angular momentum about the stance foot just before impact [kg m^2/s].
        max_output_error: max |y| over the step [rad].
        min_normal_force: min F1z over the step, ground-on-robot [N] (must be > 0).
        max_friction_ratio: max |F1x| / F1z over the step [-] (must be <= mu0).
        impulse: Impact impulse at foot 2, ground-on-robot (x, z) [N s].
        swing_foot_height: Foot 2 height at impact [m] (0 for a closing contact).
        energy: Electric energy consumed by the actuators in the step [J].
        mechanical_positive: Positive mechanical work [J]; mechanical_negative likewise.
        static: Static electric energy c_stat u^2 [J].
        violations: Contact conditions violated in this step, by name.
    """

    index: int
    completed: bool
    step_time: float
    step_length: float
    L1_minus: float
    max_output_error: float
    min_normal_force: float
    max_friction_ratio: float
    impulse: tuple[float, float]
    swing_foot_height: float
    energy: float
    mechanical_positive: float
    mechanical_negative: float
    static: float
    violations: tuple[str, ...] = ()


@dataclass(frozen=True)
class SimulationResult:
    """Outcome of :func:`simulate`.

    Attributes:
        steps: One record per (attempted) step.
        times: Dense sample times per step [s], from the step start.
        states: Dense stance states ``(q, dq)`` per step, each of shape (K, 2 n).
        stance_foot_x: World x of the stance foot of each step [m].
        reason: Why the simulation ended early ("" when all steps completed).
    """

    steps: tuple[StepRecord, ...]
    times: tuple[np.ndarray, ...] = field(repr=False)
    states: tuple[np.ndarray, ...] = field(repr=False)
    stance_foot_x: tuple[float, ...] = ()
    reason: str = ""

    @property
    def success(self) -> bool:
        """All steps completed without contact violations."""
        return not self.reason and all(s.completed and not s.violations for s in self.steps)


class ClosedLoopBiped:
    """The stance dynamics under the input-output linearizing controller.

    Args:
        biped: The robot.
        params: Virtual constraints.
        settings: Springs, damping, actuator, friction.
        kp: Proportional gain K_P of the output dynamics [1/s^2].
        kd: Derivative gain K_D [1/s].
    """

    def __init__(
        self,
        biped: PlanarBiped,
        params: GaitParameters,
        settings: ModelSettings,
        kp: float = KP,
        kd: float = KD,
    ) -> None:
        self.biped = biped
        self.params = params
        self.settings = settings
        self.kp, self.kd = kp, kd
        self.passive = biped.passive_elements(settings.couplings, settings.damping)
        self.actuator = ActuatorModel(c_stat=settings.c_stat)
        d = biped.description
        self.c_theta = np.asarray(d.theta)
        self.n_J = d.n_actuated
        self._select_J = np.eye(self.n_J, len(self.c_theta))  # q_J = select_J @ q
        n = params.degree
        self.span = params.theta_minus - params.theta_plus
        D1 = n * (np.eye(n, n + 1, 1) - np.eye(n, n + 1))
        D2 = (n - 1) * (np.eye(n - 1, n, 1) - np.eye(n - 1, n)) @ D1
        self._powers = np.arange(n + 1.0)
        # h^(i)(theta) = sum_j A_i[:, j] s^j (1 - s)^(d_i - j) with the binomials folded in
        alpha = params.alpha
        self._bezier = [
            (alpha * _binomials(n), n),
            ((alpha @ D1.T) * _binomials(n - 1) / self.span, n - 1),
            ((alpha @ D2.T) * _binomials(n - 2) / self.span**2, n - 2),
        ]

    def reference(self, theta: float | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """h, dh/dtheta, d2h/dtheta2 at phases (Bezier extrapolated outside the step).

        Args:
            theta: A phase or an array of phases, shape (...) [rad].

        Returns:
            Each of shape (..., n_actuated).
        """
        s = np.asarray((theta - self.params.theta_plus) / self.span)[..., None]
        h, h1, h2 = (
            (s ** self._powers[: d + 1] * (1.0 - s) ** self._powers[d::-1]) @ coefficients.T
            for coefficients, d in self._bezier
        )
        return h, h1, h2

    def control(self, q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray, object]:
        """Motor torque u, the resulting accelerations, and the stance terms used."""
        terms = self.biped.stance_terms(q, dq)
        u, ddq = self.accelerations(q, dq, terms.M, terms.h)
        return u, ddq, terms

    def accelerations(
        self, q: np.ndarray, dq: np.ndarray, M: np.ndarray, h: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Motor torque u and accelerations ddq from the mass matrix M and the forces h.

        Args:
            q: Stance coordinates, shape (..., n) [rad].
            dq: Stance velocities, shape (..., n) [rad/s].
            M: Mass matrices at q, shape (..., n, n) [kg m^2].
            h: Bias forces at (q, dq), shape (..., n).

        Returns:
            ``(u, ddq)`` of shapes (..., n_actuated) [N m] and (..., n) [rad/s^2].
        """
        n_J = self.n_J
        theta, theta_dot = q @ self.c_theta, dq @ self.c_theta
        h_ref, h1, h2 = self.reference(theta)
        y = h_ref - q[..., :n_J]
        y_dot = h1 * theta_dot[..., None] - dq[..., :n_J]
        Phi = h1[..., :, None] * self.c_theta - self._select_J  # d y / d q
        tau_p = self.passive.torque(q[..., :n_J], dq[..., :n_J])
        B = self.biped.B
        # one factorization of M for M^-1 B and the drift M^-1 (B tau_p - h)
        stacked = [np.broadcast_to(B, (*M.shape[:-1], n_J)), (tau_p @ B.T - h)[..., None]]
        solved = np.linalg.solve(M, np.concatenate(stacked, -1))
        M_inv_B, drift = solved[..., :n_J], solved[..., n_J]
        target = (
            -self.kd * y_dot
            - self.kp * y
            - h2 * theta_dot[..., None] ** 2
            - (Phi @ drift[..., None])[..., 0]
        )
        u = np.linalg.solve(Phi @ M_inv_B, target[..., None])[..., 0]
        return u, (M_inv_B @ u[..., None])[..., 0] + drift

    def output_error(self, q: np.ndarray) -> np.ndarray:
        """max |y| at configurations q of shape (..., n) [rad], shape (...)."""
        h, _, _ = self.reference(q @ self.c_theta)
        return np.max(np.abs(h - q[..., : self.n_J]), axis=-1)


class _StepBudgetError(Exception):
    """A simulated step used up :data:`hzd.limits.MAX_RHS_EVALUATIONS`."""


def _binomials(degree: int) -> np.ndarray:
    """C(degree, j) for j = 0 .. degree."""
    return np.array([math.comb(degree, j) for j in range(degree + 1)], dtype=float)


def orbit_start(
    biped: PlanarBiped, params: GaitParameters, theta_dot_plus: float
) -> tuple[np.ndarray, np.ndarray]:
    """Stance state at theta+ on the zero-dynamics manifold with phase rate dtheta+."""
    H_inv = np.linalg.inv(biped.description.H)
    n = params.degree
    span = params.theta_minus - params.theta_plus
    q = H_inv @ np.append(params.alpha[:, 0], params.theta_plus)
    sigma = H_inv @ np.append(n * (params.alpha[:, 1] - params.alpha[:, 0]) / span, 1.0)
    return q, sigma * theta_dot_plus


def contact_violations(
    force: np.ndarray,
    impulse: np.ndarray,
    mu0: float,
    force_tolerance: float,
    impulse_tolerance: float,
) -> list[str]:
    """The contact conditions a simulated step violates beyond the tolerances: the stance
    foot's normal force ``force[:, 1]`` [N] not below ``-force_tolerance`` and its friction
    ``|F_x| - mu0 F_z`` not above ``force_tolerance``; the impact impulse ``(x, z)`` [N s]
    likewise with ``impulse_tolerance`` (the same tolerance for every contact condition:
    between the quadrature samples an optimized gait's active contact rows dip slightly
    past their bounds, a normal force that touches zero as much as a friction ratio at
    mu0)."""
    normal = force[:, 1]
    violations = []
    if np.min(normal) < -force_tolerance:
        violations.append("unilateral_stance")
    elif np.max(np.abs(force[:, 0]) - mu0 * normal) > force_tolerance:
        violations.append("stiction_stance")
    if impulse[1] < -impulse_tolerance:
        violations.append("unilateral_impact")
    elif abs(impulse[0]) - mu0 * impulse[1] > impulse_tolerance:
        violations.append("stiction_impact")
    return violations


def simulate(
    biped: PlanarBiped,
    params: GaitParameters,
    settings: ModelSettings,
    q0: np.ndarray,
    dq0: np.ndarray,
    steps: int = 5,
    kp: float = KP,
    kd: float = KD,
    samples_per_step: int = 1001,
    max_step_time: float = 5.0,
    rtol: float = 1e-10,
    atol: float = 1e-10,
    contact_tolerance: float = 1e-3,
) -> SimulationResult:
    """Simulate the full-order closed loop for a number of steps.

    Args:
        biped: The robot.
        params: Virtual constraints.
        settings: Springs, damping, actuator, friction.
        q0: Initial stance coordinates [rad].
        dq0: Initial stance velocities [rad/s].
        steps: Number of steps.
        kp: K_P of Eq. 55 [1/s^2].
        kd: K_D of Eq. 55 [1/s].
        samples_per_step: Dense samples per step used for forces and energies.
        max_step_time: A step longer than this is reported as stopped [s].
        rtol: Relative tolerance of the integrator.
        atol: Absolute tolerance of the integrator.
        contact_tolerance: Contact conditions hold within this, scaled as in the gait
            evaluation: forces by the weight m g, impulses by m x 1 m/s. Above TolCon
            (Table 2): an optimized gait meets its active constraints at the evaluation's
            quadrature samples, and between them the stiction margin dips slightly below
            (measured with 401 samples: up to 1.3e-4 m g, equally seen by a 4001-sample
            evaluation, so a discretization effect and not a model difference).

    Returns:
        Per-step records and dense trajectories.

    On a slope (``settings.slope``) Pinocchio's gravity is turned into the ground frame
    for the simulation (the ground is z = 0 of that frame) and restored after.
    """
    with biped.gravity_in_ground_frame(*gravity_components(biped.gravity, float(settings.slope))):
        return _simulate(
            biped, params, settings, q0, dq0, steps, kp, kd, samples_per_step,
            max_step_time, rtol, atol, contact_tolerance,
        )  # fmt: skip


def _simulate(
    biped: PlanarBiped,
    params: GaitParameters,
    settings: ModelSettings,
    q0: np.ndarray,
    dq0: np.ndarray,
    steps: int,
    kp: float,
    kd: float,
    samples_per_step: int,
    max_step_time: float,
    rtol: float,
    atol: float,
    contact_tolerance: float,
) -> SimulationResult:
    """:func:`simulate` under the gravity set by it."""
    from scipy.integrate import solve_ivp  # about 0.3 s: only when a simulation runs

    for name, value, high in (("kp", kp, MAX_KP), ("kd", kd, MAX_KD)):
        if isinstance(value, bool) or not (isinstance(value, (int, float)) and 0 < value <= high):
            raise InvalidGaitError(name, repr(value), f"a finite number in (0, {high:g}]")

    loop = ClosedLoopBiped(biped, params, settings, kp, kd)
    n = biped.n
    c_theta = loop.c_theta
    mu0 = settings.mu0
    force_tolerance = contact_tolerance * biped.total_mass * biped.gravity  # [N]
    impulse_tolerance = contact_tolerance * biped.total_mass * 1.0  # [N s]

    budget = [0]

    def rhs(_t: float, x: np.ndarray) -> np.ndarray:
        budget[0] += 1
        if budget[0] > MAX_RHS_EVALUATIONS:
            raise _StepBudgetError
        q, dq = x[:n], x[n:]
        _, ddq = loop.accelerations(q, dq, *biped.stance_dynamics(q, dq))
        return np.concatenate([dq, ddq])

    def impact_event(_t: float, x: np.ndarray) -> float:
        return float(c_theta @ x[:n] - params.theta_minus)

    impact_event.terminal = True  # type: ignore[attr-defined]
    impact_event.direction = -1.0  # type: ignore[attr-defined]

    def stop_event(_t: float, x: np.ndarray) -> float:
        return float(c_theta @ x[n:])

    stop_event.terminal = True  # type: ignore[attr-defined]
    stop_event.direction = 1.0  # type: ignore[attr-defined]

    x = np.concatenate([q0, dq0])
    records, times, states, feet = [], [], [], []
    foot_x, reason = 0.0, ""
    for index in range(steps):
        budget[0] = 0
        try:
            sol = solve_ivp(
                rhs,
                (0.0, max_step_time),
                x,
                method="DOP853",
                rtol=rtol,
                atol=atol,
                events=(impact_event, stop_event),
                dense_output=True,
            )
        except _StepBudgetError:
            reason = (
                f"step {index}: stopped after {MAX_RHS_EVALUATIONS} evaluations of the "
                "dynamics (the closed loop is too stiff to integrate; lower --kp/--kd)"
            )
            break
        completed = sol.status == 1 and len(sol.t_events[0]) > 0
        t_end = float(sol.t[-1])
        t = np.linspace(0.0, t_end, samples_per_step)
        X = sol.sol(t).T
        X[-1] = sol.y[:, -1]
        # Pinocchio per sample, the controller for all samples at once
        terms = [biped.stance_terms(xk[:n], xk[n:]) for xk in X]
        Q, dQ = X[:, :n], X[:, n:]
        u, ddq = loop.accelerations(
            Q, dQ, np.array([tk.M for tk in terms]), np.array([tk.h for tk in terms])
        )
        force = np.einsum("kij,kj->ki", np.array([tk.force_matrix for tk in terms]), ddq)
        force += np.array([tk.force_bias for tk in terms])
        errors = loop.output_error(Q)
        dq_J = X[:, n : n + loop.n_J]
        electric = loop.actuator.electric_power(u, dq_J)
        mechanical = u * dq_J
        q_minus, dq_minus = X[-1, :n], X[-1, n:]
        terms_minus = biped.stance_terms(q_minus, dq_minus)
        impact = biped.impact(q_minus, dq_minus)
        normal = force[:, 1]
        ratio = np.abs(force[:, 0]) / np.where(normal > 0, normal, np.nan)
        violations = contact_violations(
            force, np.asarray(impact.impulse), mu0, force_tolerance, impulse_tolerance
        )
        records.append(
            StepRecord(
                index=index,
                completed=completed,
                step_time=t_end,
                step_length=float(terms_minus.foot_2[0]),
                L1_minus=biped.stance_angular_momentum(q_minus, dq_minus),
                max_output_error=float(np.max(errors)),
                min_normal_force=float(np.min(normal)),
                max_friction_ratio=float(np.nanmax(ratio)) if np.any(normal > 0) else math.inf,
                impulse=(float(impact.impulse[0]), float(impact.impulse[1])),
                swing_foot_height=float(terms_minus.foot_2[1]),
                energy=float(np.sum(positive_part_integral(electric, t))),
                mechanical_positive=float(np.sum(positive_part_integral(mechanical, t))),
                mechanical_negative=float(np.sum(positive_part_integral(-mechanical, t))),
                static=float(np.sum(cumulative_trapezoid(settings.c_stat * u**2, t)[-1])),
                violations=tuple(violations),
            )
        )
        times.append(t)
        states.append(X)
        feet.append(foot_x)
        if not completed:
            reason = (
                f"step {index}: dtheta/dt reached 0 before theta- (the robot stopped or fell back)"
                if len(sol.t_events[1])
                else f"step {index}: theta- not reached within {max_step_time} s"
            )
            break
        foot_x += float(terms_minus.foot_2[0])
        x = np.concatenate([impact.q_plus, impact.dq_plus])
    return SimulationResult(
        steps=tuple(records),
        times=tuple(times),
        states=tuple(states),
        stance_foot_x=tuple(feet),
        reason=reason,
    )
