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
from hzd.quadrature import cumulative_trapezoid_batch, positive_part_integral_batch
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
        self._swing_window = (self.s >= 0.05) & (self.s <= 0.95)  # mid-swing samples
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
        momentum = self.mass * biped.gravity**0.5 * self._leg_length() ** 1.5  # m sqrt(g l) l
        #: Scales that make constraint values dimensionless (see ``CONSTRAINT_SCALE``).
        self.constraint_scales = {
            "speed": 1.0,
            "length": 1.0,
            "angle": 1.0,
            "unit": 1.0,
            "rate": 1.0,
            "force": self.weight,
            "impulse": self.mass * 1.0,
            "momentum_squared": momentum**2,
        }
        self.swing_leg_eigenfrequency = math.sqrt(
            (leg_mass * biped.gravity * leg_lever + k_leg_leg) / leg_inertia
        ) / (2 * math.pi)

    @property
    def walking_speed_limit(self) -> float:
        """sqrt(g l) [m/s]: at Froude number 1 the hip's arc over the stance foot needs more
        than gravity to hold it down, so no walking gait reaches this speed."""
        return math.sqrt(self.biped.gravity * self.leg_length)

    @property
    def leg_length(self) -> float:
        """Hip-to-foot distance of leg 1 at the zero pose [m]."""
        return self._leg_length()

    def _leg_length(self) -> float:
        """Hip-to-foot distance of leg 1 at the zero pose [m] (a length scale)."""
        zero = np.zeros(self.biped.model.nq)
        foot = self.biped.frame_position(zero, self.biped.foot_frame_ids[0])
        return float(max(np.hypot(*foot), 0.1))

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
        return self.evaluate_batch([params], target_speed)[0]

    def evaluate_batch(
        self, gaits: Sequence[GaitParameters], target_speed: float | None = None
    ) -> list[GaitEvaluation]:
        """Evaluate several gaits in one vectorized pass (same results as one by one)."""
        for params in gaits:
            if params.alpha.shape != (self.n_J, self.degree + 1):
                raise InvalidGaitError(
                    "alpha shape", params.alpha.shape, f"({self.n_J}, {self.degree + 1})"
                )
        alpha = np.array([g.alpha for g in gaits])
        theta_minus = np.array([g.theta_minus for g in gaits])
        theta_plus = np.array([g.theta_plus for g in gaits])
        arrays = self.orbit_arrays(alpha, theta_minus, theta_plus)
        constraints = self.constraint_values(arrays, target_speed)
        return [self._result(arrays, constraints, k) for k in range(len(gaits))]

    def orbit_arrays(
        self, alpha: np.ndarray, theta_minus: np.ndarray, theta_plus: np.ndarray
    ) -> dict[str, np.ndarray]:
        """The orbit of G gaits as arrays with a leading gait axis (the optimizers' hot path).

        Args:
            alpha: Shape (G, n_J, n_alpha + 1) [rad].
            theta_minus: Shape (G,) [rad].
            theta_plus: Shape (G,) [rad].

        Returns:
            Named arrays: per-sample quantities of shape (G, N, ...) and scalars of shape (G,).
        """
        chain, H_inv = self.chain, self._H_inv
        G, N, n, A = alpha.shape[0], self.n_theta, self.chain.n, self.n_J
        span = theta_minus - theta_plus  # (G,)
        theta = theta_plus[:, None] + self.s[None, :] * span[:, None]  # (G, N)
        # Bezier values and phase derivatives, (G, N, n_J)
        rows = alpha.reshape(-1, alpha.shape[2])  # (G n_J, n_alpha + 1), one matrix product each

        def curve(basis: np.ndarray) -> np.ndarray:
            return (rows @ basis.T).reshape(G, A, N).transpose(0, 2, 1)

        h = curve(self.basis.B0)
        h_s = curve(self.basis.B1) / span[:, None, None]
        h_ss = curve(self.basis.B2) / span[:, None, None] ** 2
        q = np.concatenate([h, theta[..., None]], axis=2) @ H_inv.T  # (G, N, n)
        sigma = np.concatenate([h_s, np.ones((G, N, 1))], axis=2) @ H_inv.T
        sigma_prime = np.concatenate([h_ss, np.zeros((G, N, 1))], axis=2) @ H_inv.T

        flat = (G * N, n)
        samples = chain.samples(q.reshape(flat), mass_matrix=False)
        sig, sig2 = sigma.reshape(flat), sigma_prime.reshape(flat)
        velocity = chain.point_velocities(samples, sig)  # (2, P, G N), per unit dtheta/dt
        curvature = chain.point_velocities(samples, sig2) + chain.drift(samples, sig)
        rot = chain.rotational_mass
        M_sigma = (chain.generalized_force(samples, velocity[:, :-1]) + sig @ rot).reshape(G, N, n)
        K = (chain.generalized_force(samples, curvature[:, :-1]) + sig2 @ rot).reshape(G, N, n)
        com = samples.com.reshape(G, N, 2)
        G_force = self.weight * samples.com_jacobian[:, 1].reshape(G, N, n)
        foot_2 = samples.foot_2.reshape(G, N, 2)
        momentum_gain = M_sigma @ self._momentum_row  # (G, N): L1 = gain * dtheta/dt
        f_theta = 1.0 / np.where(np.abs(momentum_gain) > _TINY, momentum_gain, _TINY)
        f_L1 = -self.weight * com[..., 0]
        dtheta = np.diff(theta, axis=1)
        V0 = cumulative_trapezoid_batch(f_L1 * momentum_gain, dtheta)

        step_length = foot_2[:, -1, 0]
        com_rate = np.einsum(
            "gi,gi->g", samples.com_jacobian[:, 1].reshape(G, N, n)[:, -1], sigma[:, -1]
        )
        delta0 = 1.0 - step_length * self.mass * com_rate * f_theta[:, -1]
        V0_minus = V0[:, -1]
        floquet = delta0**2
        L1_minus = -np.sqrt(np.maximum(2.0 * V0_minus, _TINY) / np.maximum(1.0 - floquet, _TINY))
        L1_plus = delta0 * L1_minus
        L1_squared = L1_plus[:, None] ** 2 + 2.0 * V0
        L1 = -np.sqrt(np.maximum(L1_squared, _TINY))
        theta_dot = f_theta * L1
        time = cumulative_trapezoid_batch(1.0 / theta_dot, dtheta)

        # Full state, accelerations, torques, ground force (Eqs. 58-60, 4, 5, 17)
        theta_ddot = -(theta_dot**2 * K[..., A] + G_force[..., A]) / M_sigma[..., A]
        dq = sigma * theta_dot[..., None]
        ddq = sigma * theta_ddot[..., None] + sigma_prime * theta_dot[..., None] ** 2
        tau = M_sigma * theta_ddot[..., None] + K * theta_dot[..., None] ** 2 + G_force
        passive = self.passive.torque(q[..., :A], dq[..., :A])
        u = tau[..., :A] - passive
        body_velocity = np.einsum("b,kbm->mk", chain.masses, velocity[:, :-1]).reshape(G, N, 2)
        body_curvature = np.einsum("b,kbm->mk", chain.masses, curvature[:, :-1]).reshape(G, N, 2)
        ground_force = (
            body_velocity * theta_ddot[..., None] + body_curvature * theta_dot[..., None] ** 2
        )
        ground_force[..., 1] += self.weight
        swing_velocity = velocity[:, -1].T.reshape(G, N, 2) * theta_dot[..., None]
        _, impulse = chain.impact(q[:, -1], dq[:, -1])

        # Energies (Eqs. 75, 82-87) in time
        dq_J = dq[..., :A]
        mechanical = u * dq_J
        static_power = self.settings.c_stat * u**2
        powers = np.concatenate([static_power + mechanical, mechanical, -mechanical], axis=2)
        integrals = (
            positive_part_integral_batch(powers, np.diff(time, axis=1)).reshape(G, 3, A).sum(2)
        )
        dt = np.diff(time, axis=1)
        static = np.einsum(
            "gn,gn->g", dt, 0.5 * (static_power[:, 1:] + static_power[:, :-1]).sum(2)
        )
        kinetic = 0.5 * theta_dot**2 * np.einsum("gni,gni->gn", sigma, M_sigma)
        elastic = self.passive.spring_energy(q[..., :A])

        # Basin of attraction (Eqs. 71-74): F1 is affine in lambda = (L1-)^2
        mu0 = self.settings.mu0
        ratio_K = (K[..., A] / M_sigma[..., A])[..., None]
        quadratic = (body_curvature - ratio_K * body_velocity) * f_theta[..., None] ** 2
        constant = -(G_force[..., A] / M_sigma[..., A])[..., None] * body_velocity
        constant[..., 1] += self.weight
        P = constant + quadratic * 2.0 * V0[..., None]
        Q = quadratic * floquet[:, None, None]
        lambda_max = np.full(G, np.inf)
        for a, c in (  # a + c lambda <= 0: unilateral, then stiction on both sides
            (-P[..., 1], -Q[..., 1]),
            (P[..., 0] - mu0 * P[..., 1], Q[..., 0] - mu0 * Q[..., 1]),
            (-P[..., 0] - mu0 * P[..., 1], -Q[..., 0] - mu0 * Q[..., 1]),
        ):
            bound = np.where(c > _TINY, -a / np.where(c > _TINY, c, 1.0), np.inf)
            lambda_max = np.minimum(lambda_max, bound.min(axis=1))
        L1_max = -np.sqrt(np.maximum(-2.0 * V0.min(axis=1), 0.0) / np.maximum(floquet, _TINY))
        L1_min = np.where(lambda_max >= 0, -np.sqrt(np.abs(lambda_max)), np.nan)

        return {
            "theta": theta,
            "time": time,
            "q": q,
            "dq": dq,
            "ddq": ddq,
            "u": u,
            "passive": passive,
            "ground_force": ground_force,
            "swing_foot": foot_2,
            "swing_velocity": swing_velocity,
            "L1": L1,
            "V0": V0,
            "f_theta": f_theta,
            "f_L1": f_L1,
            "impulse": impulse,
            "span": span,
            "theta_plus": theta_plus,
            "theta_minus": theta_minus,
            "step_length": step_length,
            "delta0": delta0,
            "floquet": floquet,
            "L1_minus": L1_minus,
            "L1_plus": L1_plus,
            "V0_minus": V0_minus,
            "L1_squared": L1_squared,
            "consumed": integrals[:, 0],
            "mech_pos": integrals[:, 1],
            "mech_neg": integrals[:, 2],
            "static": static,
            "kinetic": kinetic,
            "elastic": elastic,
            "com": com,
            "L1_basin_max": L1_max,
            "L1_basin_min": L1_min,
            "momentum_gain": momentum_gain,
        }

    def constraint_values(
        self, arrays: dict[str, np.ndarray], target_speed: float | None = None
    ) -> dict[str, np.ndarray]:
        """Scalar signed constraints of each gait (see ``CONSTRAINT_MEANING``), shape (G,)."""
        force, impulse, mu0 = arrays["ground_force"], arrays["impulse"], self.settings.mu0
        step_time = arrays["time"][:, -1]
        values = {
            "contact_closing": arrays["swing_foot"][:, -1, 1],
            "unilateral_stance": np.max(-force[..., 1], axis=1),
            "unilateral_impact": -impulse[:, 1],
            "stiction_stance": np.max(np.abs(force[..., 0]) - mu0 * np.abs(force[..., 1]), axis=1),
            "stiction_impact": np.abs(impulse[:, 0]) - mu0 * np.abs(impulse[:, 1]),
            "contact_opening": -arrays["swing_velocity"][:, 0, 1],
            "step_length": -arrays["step_length"],
            "theta_order": arrays["span"],
            "floquet": arrays["floquet"] - 1.0,
            "potential_end": -arrays["V0_minus"],
            "impact_momentum_sign": -arrays["delta0"],
            "momentum_squared": -np.min(arrays["L1_squared"], axis=1),
            "theta_dot": np.max(
                arrays["f_theta"] * -np.sqrt(np.abs(arrays["L1_squared"])), axis=1
            ),
        }
        d = self.biped.description
        if d.foot_clearance > 0:
            height = arrays["swing_foot"][..., 1]
            values["foot_clearance"] = np.max(-height[:, self._swing_window], axis=1)
            values["mid_step_clearance"] = d.foot_clearance - height[:, self.n_theta // 2]
        if d.joint_limits:
            values["joint_limits"] = np.max(self.limit_excess(arrays["q"]), axis=(1, 2))
        if target_speed is not None:
            speed = arrays["step_length"] / np.where(np.abs(step_time) > _TINY, step_time, _TINY)
            values = {"speed": target_speed - speed, **values}
        return {k: np.where(np.isfinite(v), v, 1e12) for k, v in values.items()}

    def limit_excess(self, q: np.ndarray) -> np.ndarray:
        """Excess over the description's joint limits, shape (G, N, 2 x limits) [rad]."""
        d = self.biped.description
        columns = []
        for name, lower, upper in d.joint_limits:
            angle = q[..., d.actuated_joints.index(name)]
            columns += [lower - angle, angle - upper]
        return np.stack(columns, axis=-1)

    def _result(
        self, arrays: dict[str, np.ndarray], constraint_arrays: dict[str, np.ndarray], k: int
    ) -> GaitEvaluation:
        """The :class:`GaitEvaluation` of gait k of a batch."""
        constraints = {name: float(v[k]) for name, v in constraint_arrays.items()}
        reasons = tuple(
            f"no periodic orbit: {name} = {constraints[name]:.6g} must be < 0"
            for name in ORBIT_CONSTRAINTS
            if not constraints[name] < 0.0
        )
        a = {name: value[k] for name, value in arrays.items()}
        step_length, step_time = float(a["step_length"]), float(a["time"][-1])
        distance = self.weight * step_length
        denominator = distance if abs(distance) > _TINY else _TINY
        dt = np.diff(a["time"])
        positive_time = step_time > _TINY
        L1_min = float(a["L1_basin_min"])
        basin = (float(a["L1_basin_max"]) - L1_min) / abs(float(a["L1_minus"]))
        scalars: dict[str, float | None] = {
            "cost_of_transport": float(a["consumed"]) / denominator,
            "speed": step_length / step_time if abs(step_time) > _TINY else 0.0,
            "step_length": step_length,
            "step_time": step_time,
            "step_frequency": 1.0 / step_time if positive_time else 0.0,
            "double_step_frequency": 0.5 / step_time if positive_time else 0.0,
            "swing_leg_eigenfrequency": self.swing_leg_eigenfrequency,
            "theta_plus": float(a["theta_plus"]),
            "theta_minus": float(a["theta_minus"]),
            "delta0": float(a["delta0"]),
            "floquet_multiplier": float(a["floquet"]),
            "L1_minus": float(a["L1_minus"]),
            "L1_plus": float(a["L1_plus"]),
            "V0_minus": float(a["V0_minus"]),
            "basin_L1_max": float(a["L1_basin_max"]),
            "basin_L1_min": L1_min,
            "basin_relative_size": basin,
            "e_mech_pos": float(a["mech_pos"]) / denominator,
            "e_mech_neg": float(a["mech_neg"]) / denominator,
            "e_imp": -float(a["kinetic"][0] - a["kinetic"][-1]) / denominator,
            "e_ela": float(np.ptp(a["elastic"])) / denominator,
            "e_stat": float(a["static"]) / denominator,
            "energy_per_step": float(a["consumed"]),
            "mean_com_x": float(dt @ (0.5 * (a["com"][1:, 0] + a["com"][:-1, 0])) / step_time)
            if positive_time
            else 0.0,
            "max_abs_torque": float(np.max(np.abs(a["u"]))),
        }
        scalars = {
            name: (value if value is not None and math.isfinite(value) else None)
            for name, value in scalars.items()
        }
        return GaitEvaluation(
            theta=a["theta"],
            time=a["time"],
            q=a["q"],
            dq=a["dq"],
            ddq=a["ddq"],
            u=a["u"],
            passive_torque=a["passive"],
            ground_force=a["ground_force"],
            swing_foot=a["swing_foot"],
            swing_foot_velocity=a["swing_velocity"],
            L1=a["L1"],
            V0=a["V0"],
            f_theta=a["f_theta"],
            f_L1=a["f_L1"],
            impulse=a["impulse"],
            scalars=scalars,
            constraints=constraints,
            orbit_exists=not reasons,
            tolerance=self.tolerance,
            reasons=reasons,
            scales=self.constraint_scales,
        )
