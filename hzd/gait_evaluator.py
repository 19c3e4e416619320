"""Gait evaluation by quadrature of the hybrid zero dynamics (Secs. 2.3.2 and 3.1).

For impact-invariant virtual constraints ``q_J = h(theta)`` the periodic orbit follows
without iteration: on n_theta phase samples from theta+ to theta-,

* ``f_theta = 1 / (H^-T M sigma)_theta`` with ``sigma = dq/dtheta``, ``f_L1 = -m g r_CoMx``
  (Eq. 61), ``V0 = int f_L1 / f_theta dtheta`` by the trapezoidal rule (Eq. 64);
* ``delta0 = 1 - r2x m (d r_CoMz / d theta) f_theta`` at theta- (Eq. 67), with the total
  derivative along the constraints;
* the fixed point ``L1-* = -sqrt(2 V0(theta-) / (1 - delta0^2))`` (Eq. 69), the Floquet
  multiplier delta0^2 (Eq. 70), ``L1(theta)`` (Eq. 63), ``t(theta)`` (Eq. 65);
* the full state, accelerations (Eqs. 58-60, 4), torques (Eq. 5), ground force (Eq. 17),
  impact impulse (Eq. 24), cost of transport (Eq. 75) and specific energies (Eqs. 82-87),
  the basin of attraction (Eqs. 71-74) and the constraints (Eqs. 76-80).

Everything is vectorized over the samples (:class:`robot.planar_chain.PlanarChain`); the
impact uses the Pinocchio model once per evaluation.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from hzd.bezier import BezierBasis
from hzd.exceptions import InvalidGaitError
from hzd.gait_evaluation import ORBIT_CONSTRAINTS, GaitEvaluation
from hzd.gait_parameters import GaitParameters
from hzd.quadrature import cumulative_trapezoid, positive_part_integral
from robot import C_STAT_BAUER2015, ActuatorModel, ElasticCoupling, PlanarBiped
from robot.planar_chain import PlanarChain

_TINY = 1e-12


@dataclass(frozen=True)
class ModelSettings:
    """Physical settings of a gait evaluation besides the robot itself.

    Attributes:
        couplings: Elastic couplings (Eqs. 37-41), rest angles in URDF joint angles.
        damping: Viscous joint damping d_J [N m s/rad] (the paper neglects it, d_J = 0,
            except in Sec. 4.2 where Table 1's 8.0 is used).
        c_stat: Coefficient of static electric power [W/(N m)^2].
        mu0: Coefficient of static friction [-].
    """

    couplings: tuple[ElasticCoupling, ...] = ()
    damping: float = 0.0
    c_stat: float = C_STAT_BAUER2015
    mu0: float = 0.6

    def __post_init__(self) -> None:
        object.__setattr__(self, "couplings", tuple(self.couplings))
        if not (math.isfinite(self.mu0) and self.mu0 > 0):
            raise InvalidGaitError("mu0", self.mu0, "a finite friction coefficient > 0")


def _swing_leg_pendulum(biped: PlanarBiped) -> tuple[float, float, float]:
    """(mass, hip-to-CoM distance, inertia about the hip) of leg 2 at the zero pose."""
    model, data = biped.model, biped.data
    pin.crba(model, data, pin.neutral(model))
    subtree = data.Ycrb[model.getJointId(biped.description.hips[1])]
    lever = float(np.hypot(subtree.lever[0], subtree.lever[2]))
    inertia_hip = float(subtree.inertia[1, 1] + subtree.mass * lever**2)
    return float(subtree.mass), lever, inertia_hip


class GaitEvaluator:
    """Evaluates gaits of one robot with fixed settings on a fixed phase grid.

    Args:
        biped: The robot.
        settings: Springs, damping, actuator and friction.
        n_theta: Number of quadrature samples (Table 2: 401).
        degree: Bezier degree n_alpha (Table 1: 11).
        tolerance: Constraint tolerance for feasibility (Table 2: TolCon = 1e-5).
    """

    def __init__(
        self,
        biped: PlanarBiped,
        settings: ModelSettings | None = None,
        n_theta: int = 401,
        degree: int = 11,
        tolerance: float = 1e-5,
    ) -> None:
        if n_theta < 3:
            raise InvalidGaitError("n_theta", n_theta, "an integer >= 3")
        self.biped = biped
        self.settings = settings or ModelSettings()
        self.n_theta = n_theta
        self.degree = degree
        self.tolerance = tolerance
        self.chain = PlanarChain(biped)
        self.s = np.linspace(0.0, 1.0, n_theta)
        self.basis = BezierBasis(degree, self.s)
        self.passive = biped.passive_elements(self.settings.couplings, self.settings.damping)
        self.actuator = ActuatorModel(c_stat=self.settings.c_stat)
        d = biped.description
        self.n_J = d.n_actuated
        self._H_inv = np.linalg.inv(d.H)
        self._momentum_row = self._H_inv.T[-1]  # L1 = row . (M dq)  (Eq. 11)
        self.mass = self.chain.total_mass
        self.weight = self.mass * biped.gravity
        leg_mass, leg_lever, leg_inertia = _swing_leg_pendulum(biped)
        k_leg_leg = sum(
            c.spring.k_plus
            for c in self.settings.couplings
            if c.kind == "leg_leg"
            and c.spring.nu_plus == 1.0
            and c.spring.k_plus == c.spring.k_minus
        )
        self.swing_leg_eigenfrequency = math.sqrt(
            (leg_mass * biped.gravity * leg_lever + k_leg_leg) / leg_inertia
        ) / (2 * math.pi)

    # --------------------------------------------------------------- evaluation
    def evaluate(
        self, params: GaitParameters, target_speed: float | None = None
    ) -> GaitEvaluation:
        """Evaluate one gait.

        Args:
            params: Impact-invariant parameters (see :func:`hzd.gait_parameters.impact_invariant`).
            target_speed: When given, the speed constraint (Eq. 76) is reported [m/s].

        Returns:
            The orbit, metrics and constraints; infeasible gaits carry their reasons.
        """
        if params.alpha.shape != (self.n_J, self.degree + 1):
            raise InvalidGaitError(
                "alpha shape", params.alpha.shape, f"({self.n_J}, {self.degree + 1})"
            )
        chain, H_inv = self.chain, self._H_inv
        N = self.n_theta
        span = params.theta_minus - params.theta_plus
        theta = params.theta_plus + self.s * span
        h, h_s, h_ss = self.basis.evaluate(params.alpha)
        q = np.column_stack([h, theta]) @ H_inv.T
        sigma = np.column_stack([h_s / span, np.ones(N)]) @ H_inv.T
        sigma_prime = np.column_stack([h_ss / span**2, np.zeros(N)]) @ H_inv.T

        samples = chain.samples(q, mass_matrix=False)
        velocity = chain.point_velocities(samples, sigma)  # per unit dtheta/dt
        curvature = chain.point_velocities(samples, sigma_prime) + chain.drift(samples, sigma)
        M_sigma = (
            chain.generalized_force(samples, velocity[:, :-1]) + sigma @ chain.rotational_mass
        )
        K = (
            chain.generalized_force(samples, curvature[:, :-1])
            + sigma_prime @ chain.rotational_mass
        )
        G = self.weight * samples.com_jacobian[:, 1]
        momentum_gain = M_sigma @ self._momentum_row  # L1 = momentum_gain * dtheta/dt
        f_theta = 1.0 / np.where(np.abs(momentum_gain) > _TINY, momentum_gain, _TINY)
        f_L1 = -self.weight * samples.com[:, 0]
        V0 = cumulative_trapezoid(f_L1 * momentum_gain, theta)

        foot_2 = samples.foot_2
        step_length = float(foot_2[-1, 0])
        com_rate_minus = float(samples.com_jacobian[-1, 1] @ sigma[-1])  # d r_CoMz / d theta
        delta0 = 1.0 - step_length * self.mass * com_rate_minus * f_theta[-1]
        V0_minus = float(V0[-1])
        floquet = delta0**2
        L1_minus = -math.sqrt(max(2.0 * V0_minus, _TINY) / max(1.0 - floquet, _TINY))
        L1_plus = delta0 * L1_minus
        L1_squared = L1_plus**2 + 2.0 * V0
        L1 = -np.sqrt(np.maximum(L1_squared, _TINY))
        theta_dot = f_theta * L1
        time = cumulative_trapezoid(1.0 / theta_dot, theta)
        step_time = float(time[-1])

        # Full state, accelerations, torques and ground force (Eqs. 58-60, 4, 5, 17)
        A = self.n_J  # the unactuated row (trunk angle)
        theta_ddot = -(theta_dot**2 * K[:, A] + G[:, A]) / M_sigma[:, A]
        dq = sigma * theta_dot[:, None]
        ddq = sigma * theta_ddot[:, None] + sigma_prime * theta_dot[:, None] ** 2
        tau = M_sigma * theta_ddot[:, None] + K * theta_dot[:, None] ** 2 + G
        q_J, dq_J = q[:, :A], dq[:, :A]
        passive = self.passive.torque(q_J, dq_J)
        u = tau[:, :A] - passive
        # sum_b m_b (dr_b/dtheta) and sum_b m_b (d2r_b/dtheta2), shape (N, 2)
        body_velocity = np.einsum("b,kbn->nk", chain.masses, velocity[:, :-1])
        body_curvature = np.einsum("b,kbn->nk", chain.masses, curvature[:, :-1])
        ground_force = (
            body_velocity * theta_ddot[:, None] + body_curvature * theta_dot[:, None] ** 2
        )
        ground_force[:, 1] += self.weight
        swing_velocity = velocity[:, -1].T * theta_dot[:, None]

        # Impact at theta- on the Pinocchio model (Eqs. 19-25)
        impact = self.biped.impact(q[-1], dq[-1])
        impulse = impact.impulse

        # Energies (Eqs. 75, 82-87) over the step, in time
        distance = self.weight * step_length
        denominator = distance if abs(distance) > _TINY else _TINY
        mechanical = u * dq_J
        static_power = self.settings.c_stat * u**2
        # positive parts of electric power, +mechanical and -mechanical power, in one pass
        powers = np.concatenate([static_power + mechanical, mechanical, -mechanical], axis=1)
        consumed, mech_pos, mech_neg = positive_part_integral(powers, time).reshape(3, -1).sum(1)
        dt = np.diff(time)
        static = float(dt @ (0.5 * (static_power[1:] + static_power[:-1])).sum(axis=1))
        kinetic = 0.5 * theta_dot**2 * np.einsum("ni,ni->n", sigma, M_sigma)
        elastic = self.passive.spring_energy(q_J)

        # Basin of attraction (Eqs. 71-74): F1 is affine in lambda = (L1-)^2
        mu0 = self.settings.mu0
        rate_gain = f_theta**2  # dtheta/dt^2 = f_theta^2 L1^2
        quadratic = body_curvature - (K[:, A] / M_sigma[:, A])[:, None] * body_velocity
        constant = -(G[:, A] / M_sigma[:, A])[:, None] * body_velocity
        constant[:, 1] += self.weight
        P = constant + quadratic * (rate_gain * 2.0 * V0)[:, None]
        Q = quadratic * (rate_gain * floquet)[:, None]
        bounds = []
        conditions = (  # a + c lambda <= 0: unilateral, then stiction on both sides
            (-P[:, 1], -Q[:, 1]),
            (P[:, 0] - mu0 * P[:, 1], Q[:, 0] - mu0 * Q[:, 1]),
            (-P[:, 0] - mu0 * P[:, 1], -Q[:, 0] - mu0 * Q[:, 1]),
        )
        for a, c in conditions:
            upper = c > _TINY  # a + c lambda <= 0  ->  lambda <= -a / c
            if np.any(upper):
                bounds.append(float(np.min(-a[upper] / c[upper])))
        lambda_max = min(bounds) if bounds else math.inf
        L1_min = -math.sqrt(lambda_max) if math.isfinite(lambda_max) and lambda_max >= 0 else None
        V0_min = float(np.min(V0))
        L1_max = -math.sqrt(max(-2.0 * V0_min, 0.0) / max(floquet, _TINY))
        basin = None if L1_min is None else (L1_max - L1_min) / abs(L1_minus)

        constraints = {
            "contact_closing": float(foot_2[-1, 1]),
            "unilateral_stance": float(np.max(-ground_force[:, 1])),
            "unilateral_impact": float(-impulse[1]),
            "stiction_stance": float(
                np.max(np.abs(ground_force[:, 0]) - mu0 * np.abs(ground_force[:, 1]))
            ),
            "stiction_impact": float(abs(impulse[0]) - mu0 * abs(impulse[1])),
            "contact_opening": float(-swing_velocity[0, 1]),
            "step_length": -step_length,
            "theta_order": float(span),
            "floquet": floquet - 1.0,
            "potential_end": -V0_minus,
            "impact_momentum_sign": -delta0,
            "momentum_squared": float(-np.min(L1_squared)),
            "theta_dot": float(np.max(f_theta * -np.sqrt(np.abs(L1_squared)))),
        }
        speed = step_length / step_time if abs(step_time) > _TINY else 0.0
        if target_speed is not None:
            constraints = {"speed": float(target_speed - speed), **constraints}
        constraints = {k: (v if math.isfinite(v) else 1e12) for k, v in constraints.items()}
        reasons = tuple(
            f"no periodic orbit: {name} = {constraints[name]:.6g} must be < 0"
            for name in ORBIT_CONSTRAINTS
            if not constraints[name] < 0.0
        )
        scalars = {
            "cost_of_transport": consumed / denominator,
            "speed": speed,
            "step_length": step_length,
            "step_time": step_time,
            "step_frequency": 1.0 / step_time if step_time > _TINY else 0.0,
            "double_step_frequency": 0.5 / step_time if step_time > _TINY else 0.0,
            "swing_leg_eigenfrequency": self.swing_leg_eigenfrequency,
            "theta_plus": params.theta_plus,
            "theta_minus": params.theta_minus,
            "delta0": delta0,
            "floquet_multiplier": floquet,
            "L1_minus": L1_minus,
            "L1_plus": L1_plus,
            "V0_minus": V0_minus,
            "basin_L1_max": L1_max,
            "basin_L1_min": L1_min,
            "basin_relative_size": basin,
            "e_mech_pos": mech_pos / denominator,
            "e_mech_neg": mech_neg / denominator,
            "e_imp": -(kinetic[0] - kinetic[-1]) / denominator,
            "e_ela": float(np.ptp(elastic)) / denominator,
            "e_stat": static / denominator,
            "energy_per_step": consumed,
            "mean_com_x": float(
                dt @ (0.5 * (samples.com[1:, 0] + samples.com[:-1, 0])) / step_time
            )
            if step_time > _TINY
            else 0.0,
            "max_abs_torque": float(np.max(np.abs(u))),
        }
        scalars = {
            k: (float(v) if v is not None and math.isfinite(v) else None)
            for k, v in scalars.items()
        }
        return GaitEvaluation(
            theta=theta,
            time=time,
            q=q,
            dq=dq,
            ddq=ddq,
            u=u,
            passive_torque=passive,
            ground_force=ground_force,
            swing_foot=foot_2,
            swing_foot_velocity=swing_velocity,
            L1=L1,
            V0=V0,
            f_theta=f_theta,
            f_L1=f_L1,
            impulse=impulse,
            scalars=scalars,
            constraints=constraints,
            orbit_exists=not reasons,
            tolerance=self.tolerance,
            reasons=reasons,
        )

    def evaluate_many(
        self, gaits: Sequence[GaitParameters], target_speed: float | None = None
    ) -> list[GaitEvaluation]:
        """Evaluate several gaits (convenience for sweeps)."""
        return [self.evaluate(g, target_speed) for g in gaits]
