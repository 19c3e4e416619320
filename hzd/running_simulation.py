"""Full-order closed-loop simulation of running: contact switches on and off.

The independent check of a running gait (nothing of the optimizer's quadrature is reused):

* stance: foot 1 pinned, Pinocchio's stance dynamics under the input-output linearizing
  controller of the walking simulation (:class:`hzd.full_order_simulation.ClosedLoopBiped`)
  on the stance constraints, until ``theta = theta_takeoff``;
* event-based control (Chevallereau et al. 2005; Morris et al. 2006): each stride takes
  off at the gait's theta_takeoff shifted by a gain times its post-touchdown phase-rate
  error (:func:`stabilizing_gain`); without it the faster orbits of rabbit5 are unstable
  (x 1.01-1.05 per stride at 2.2-2.6 m/s, x 0.62-0.67 with it);
* flight: Pinocchio's free-floating dynamics ``M dv/dt + b = S^T (u + tau_passive)`` (CRBA,
  RNEA), the joints driven onto the flight path by the computed torque
  ``(S M^-1 S^T)^-1 (a + S M^-1 b)`` with PD output dynamics, until foot 2 reaches the
  ground (the path is extrapolated if that is after its end). Planning the path again at
  each takeoff (the gait's polynomial from the actual takeoff state, its duration the one
  that lands foot 2 ballistically, as Chevallereau et al. 2005) was measured and dropped:
  the strides converged slower (x 0.92 instead of 0.83 per stride at 1.5 m/s) and it did
  not stabilize the faster orbits (x 1.05 at 2.4 m/s);
* touchdown: :meth:`robot.PlanarBiped.touchdown_impact`, relabeling, the next stride.

A stride's deviation from the orbit is its post-touchdown state against the gait's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hzdwalk.hzd.exceptions import InvalidGaitError
from hzdwalk.hzd.flight_phase import bezier_joint_path
from hzdwalk.hzd.full_order_simulation import KD, KP, ClosedLoopBiped, contact_violations
from hzdwalk.hzd.gait_evaluator import ModelSettings
from hzdwalk.hzd.limits import MAX_RHS_EVALUATIONS
from hzdwalk.hzd.quadrature import positive_part_integral
from hzdwalk.hzd.running_gait import RunningGait
from hzdwalk.robot import ActuatorModel, PlanarBiped

#: How far below the ground a foot in flight may dip before it counts as a contact [m].
FOOT_TOLERANCE = 1e-4


@dataclass(frozen=True)
class StrideRecord:
    """One simulated stride (stance, flight, touchdown).

    Attributes:
        index: Stride number from 0; completed: it reached touchdown.
        stance_time, flight_time: Durations [s]; step_length: stance foot to the next [m].
        energy: Electric energy of the stride [J].
        min_normal_force: min F1z in stance [N]; min_foot_height: the takeoff foot's
            lowest height in flight after its first tenth [m].
        impulse: Touchdown impulse, ground-on-robot (x, z) [N s].
        deviation: max |state after touchdown - the orbit's| over q and dq.
        max_output_error: max |y| of the stance [rad].
        violations: Contact conditions violated, by name.
    """

    index: int
    completed: bool
    stance_time: float
    flight_time: float
    step_length: float
    energy: float
    min_normal_force: float
    min_foot_height: float
    impulse: tuple[float, float]
    deviation: float
    max_output_error: float
    violations: tuple[str, ...] = ()


@dataclass(frozen=True)
class RunningSimulation:
    """Outcome of :func:`simulate_running`.

    Attributes:
        strides: One record per attempted stride.
        trajectory: Per stride, ``(times, q_full)`` of stance then flight, world frame.
        states: The stance state ``(q, dq)`` after each touchdown, (strides, 2 n).
        reason: Why it ended early ("" when every stride completed).
    """

    strides: tuple[StrideRecord, ...]
    trajectory: tuple[tuple[np.ndarray, np.ndarray], ...] = field(repr=False)
    states: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 0)))
    reason: str = ""

    @property
    def success(self) -> bool:
        """Every stride completed without contact violations."""
        return not self.reason and all(s.completed and not s.violations for s in self.strides)


class _BudgetError(Exception):
    pass


def simulate_running(
    biped: PlanarBiped,
    gait: RunningGait,
    settings: ModelSettings,
    strides: int = 5,
    start: tuple[np.ndarray, np.ndarray] | None = None,
    kp: float = KP,
    kd: float = KD,
    samples: int = 201,
    rtol: float = 1e-10,
    atol: float = 1e-10,
    contact_tolerance: float = 1e-3,
    takeoff_gain: float | None = None,
) -> RunningSimulation:
    """Simulate strides of the full-order closed loop.

    Args:
        biped: The robot; gait: the running gait; settings: springs, damping, actuator.
        strides: Number of strides.
        start: Stance state ``(q, dq)`` to start from (default: the orbit's, after
            touchdown).
        kp, kd: Output dynamics gains [1/s^2, 1/s] of stance and flight.
        samples: Dense samples per phase for forces and energy.
        rtol, atol: Integrator tolerances.
        contact_tolerance: As :func:`hzd.full_order_simulation.simulate`.
        takeoff_gain: Event-based control [s]: each stride takes off at ``theta_takeoff +
            gain (dtheta+ - dtheta+*)``, the post-touchdown phase rate's error against
            the orbit's (None: the gait's ``takeoff_gain``; 0: always at theta_takeoff).
    """
    from scipy.integrate import solve_ivp

    stance_loop = ClosedLoopBiped(biped, gait.stance_constraints, settings, kp, kd)
    path = bezier_joint_path(gait.beta, gait.flight_time)
    actuator = ActuatorModel(c_stat=settings.c_stat)
    n, J = biped.n, biped.actuated_index
    c_theta = stance_loop.c_theta
    force_tol = contact_tolerance * biped.total_mass * biped.gravity
    impulse_tol = contact_tolerance * biped.total_mass
    budget = [0]

    def stance_rhs(_t: float, x: np.ndarray) -> np.ndarray:
        budget[0] += 1
        if budget[0] > MAX_RHS_EVALUATIONS:
            raise _BudgetError
        _, ddq = stance_loop.accelerations(x[:n], x[n:], *biped.stance_dynamics(x[:n], x[n:]))
        return np.concatenate([x[n:], ddq])

    theta_takeoff = [gait.theta_takeoff]  # this stride's, with the event-based correction

    def takeoff(_t: float, x: np.ndarray) -> float:
        return float(c_theta @ x[:n] - theta_takeoff[0])

    takeoff.terminal = True  # type: ignore[attr-defined]
    takeoff.direction = float(np.sign(gait.theta_takeoff - gait.theta_plus))  # type: ignore[attr-defined]

    def flight_control(t: float, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(u, dv/dt) of the flight controller at time t after takeoff."""
        q_ref, dq_ref, ddq_ref = path(t)
        a = ddq_ref + kd * (dq_ref - v[J]) + kp * (q_ref - q[J])
        M, b = biped.mass_matrix_full(q), biped.bias_full(q, v)
        M_inv_S = np.linalg.solve(M, np.eye(len(v))[:, J])
        drift = np.linalg.solve(M, b)
        total = np.linalg.solve(M_inv_S[J], a + drift[J])  # u + tau_passive
        u = total - stance_loop.passive.torque(q[J], v[J])
        return u, M_inv_S @ total - drift

    def flight_rhs(t: float, y: np.ndarray) -> np.ndarray:
        budget[0] += 1
        if budget[0] > MAX_RHS_EVALUATIONS:
            raise _BudgetError
        nq = len(y) // 2
        return np.concatenate([y[nq:], flight_control(t, y[:nq], y[nq:])[1]])

    def foot_2_down(_t: float, y: np.ndarray) -> float:
        return float(biped.frame_position(y[: len(y) // 2], biped.foot_frame_ids[1])[1])

    foot_2_down.terminal = True  # type: ignore[attr-defined]
    foot_2_down.direction = -1.0  # type: ignore[attr-defined]

    q, dq = start if start is not None else (gait.q_plus, gait.dq_plus)
    foot_x, records, trajectory, states, reason = 0.0, [], [], [], ""
    longest = 10.0 * (gait.flight_time + 1.0)
    rate_plus = float(c_theta @ gait.dq_plus)
    gain = gait.takeoff_gain if takeoff_gain is None else takeoff_gain
    for index in range(strides):
        budget[0] = 0
        theta_takeoff[0] = gait.theta_takeoff + gain * (float(c_theta @ dq) - rate_plus)
        try:
            st = solve_ivp(stance_rhs, (0.0, 5.0), np.concatenate([q, dq]), method="DOP853",
                           rtol=rtol, atol=atol, events=takeoff, dense_output=True)  # fmt: skip
        except _BudgetError:
            reason = f"stride {index}: the stance used up {MAX_RHS_EVALUATIONS} evaluations"
            break
        if st.status != 1:
            reason = f"stride {index}: theta_takeoff not reached in stance"
            break
        t_s = np.linspace(0.0, st.t[-1], samples)
        X = st.sol(t_s).T
        X[-1] = st.y[:, -1]
        terms = [biped.stance_terms(xk[:n], xk[n:]) for xk in X]
        u_s, ddq = stance_loop.accelerations(
            X[:, :n], X[:, n:], np.array([k.M for k in terms]), np.array([k.h for k in terms])
        )
        force = np.einsum("kij,kj->ki", np.array([k.force_matrix for k in terms]), ddq)
        force += np.array([k.force_bias for k in terms])
        energy = float(np.sum(positive_part_integral(
            actuator.electric_power(u_s, X[:, n : n + len(J)]), t_s)))  # fmt: skip
        q_to, dq_to = X[-1, :n], X[-1, n:]
        q_full = biped.full_configuration(q_to, (foot_x, 0.0))
        v_full = biped.full_velocity(q_to, dq_to)
        budget[0] = 0
        try:
            fl = solve_ivp(flight_rhs, (0.0, longest), np.concatenate([q_full, v_full]),
                           method="DOP853", rtol=rtol, atol=atol, events=foot_2_down,
                           dense_output=True)  # fmt: skip
        except _BudgetError:
            reason = f"stride {index}: the flight used up {MAX_RHS_EVALUATIONS} evaluations"
            break
        nq = len(q_full)
        t_f = np.linspace(0.0, fl.t[-1], samples)
        Y = fl.sol(t_f).T
        Y[-1] = fl.y[:, -1]
        u_f = np.array([flight_control(t, y[:nq], y[nq:])[0] for t, y in zip(t_f, Y, strict=True)])
        energy += float(np.sum(positive_part_integral(
            actuator.electric_power(u_f, Y[:, nq:][:, J]), t_f)))  # fmt: skip
        heights = [biped.frame_position(y[:nq], biped.foot_frame_ids[0])[1] for y in Y]
        min_height = float(min(heights[samples // 10 :]))
        completed = fl.status == 1
        impact = biped.touchdown_impact(Y[-1, :nq], Y[-1, nq:])
        violations = contact_violations(force, np.asarray(impact.impulse), settings.mu0,
                                        force_tol, impulse_tol)  # fmt: skip
        if min(heights[1:]) < -FOOT_TOLERANCE:
            violations.append("takeoff_foot_in_ground")
        new_foot_x = float(biped.frame_position(Y[-1, :nq], biped.foot_frame_ids[1])[0])
        q, dq = impact.q_plus, impact.dq_plus
        states.append(np.concatenate([q, dq]))
        deviation = float(max(np.abs(q - gait.q_plus).max(), np.abs(dq - gait.dq_plus).max()))
        stance_full = np.array([biped.full_configuration(xk[:n], (foot_x, 0.0)) for xk in X])
        trajectory.append(
            (np.concatenate([t_s, st.t[-1] + t_f]), np.vstack([stance_full, Y[:, :nq]]))
        )
        records.append(StrideRecord(
            index=index, completed=completed, stance_time=float(st.t[-1]),
            flight_time=float(fl.t[-1]), step_length=new_foot_x - foot_x, energy=energy,
            min_normal_force=float(force[:, 1].min()), min_foot_height=min_height,
            impulse=(float(impact.impulse[0]), float(impact.impulse[1])), deviation=deviation,
            max_output_error=float(np.max(stance_loop.output_error(X[:, :n]))),
            violations=tuple(violations),
        ))  # fmt: skip
        if not completed:
            reason = f"stride {index}: foot 2 did not touch down within {longest:.3g} s"
            break
        foot_x = new_foot_x
        if not math.isfinite(deviation):
            reason = f"stride {index}: the state became non-finite"
            break
    return RunningSimulation(tuple(records), tuple(trajectory), np.array(states), reason)


def stabilizing_gain(
    biped: PlanarBiped,
    gait: RunningGait,
    settings: ModelSettings,
    target: float = 0.5,
    probe: float = -0.01,
) -> float:
    """The event-based takeoff gain [s] (:func:`simulate_running`) that makes one stride
    shrink a phase-rate error to ``target`` times itself, to first order.

    From two one-stride simulations started 1 % off the orbit's rates: without the gain the
    error ``e`` after touchdown becomes ``a e``, a takeoff shift ``K e`` adds ``b K e``; the
    gain is ``(target - a) / b``. The slow mode of the stride map is this phase-rate (energy)
    mode: the output errors decay within the stance under the PD output dynamics.
    """
    c_theta = np.asarray(biped.description.theta)
    start = (gait.q_plus, gait.dq_plus * 1.01)
    rate = float(c_theta @ gait.dq_plus)
    error = 0.01 * rate

    def after(gain: float) -> float:
        run = simulate_running(biped, gait, settings, 1, start=start, takeoff_gain=gain)
        if not run.strides or not run.strides[0].completed:
            raise InvalidGaitError("running gait", "a probe stride failed", "a stride that lands")
        return float(c_theta @ run.states[0][biped.n :]) - rate

    a, shifted = after(0.0) / error, after(probe) / error
    b = (shifted - a) / probe
    return float((target - a) / b) if abs(b) > 1e-12 else 0.0
