"""The one definition of the walking orbit's physics, as CasADi expressions.

Every physical quantity the optimizer and the verdict read is written here once, for one
phase sample or one step, as symbolic (CasADi ``SX``/``MX``) expressions; values and
derivatives are both generated from these expressions (:mod:`hzd.generated_orbit`):

* stance kinematics and dynamics of one configuration (:meth:`OrbitModel.stance`): link
  angles ``phi = A q + b``, tracked points ``r_p = sum_u R(phi_u) D[p, u]`` (body CoMs, then
  foot 2), their velocities and curvature terms along the virtual constraints, ``M sigma``,
  the velocity-product and gravity terms, the centre of mass (Eqs. 4, 5, 58-62);
* the plastic impact with leg relabeling (:meth:`OrbitModel.impact`, Eqs. 19-29);
* the impact-invariance completion of alpha_0, alpha_1, theta+ (:meth:`OrbitModel.completion`,
  Eqs. 49-50);
* the virtual constraints on one sample (:meth:`OrbitModel.sample_input`, Eqs. 45-47, 9);
* the zero dynamics: its running integrals (:meth:`OrbitModel.trapezoid_step`), its
  periodic orbit (:meth:`OrbitModel.orbit_closure`) and the phase rate on a sample
  (:meth:`OrbitModel.phase_rate`, Eqs. 63-70);
* torques, springs and damping, ground force, swing velocity and the electric power
  (:meth:`OrbitModel.sample_forces`, Eqs. 17, 24, 37-38, 75) and the energy of a step
  (:meth:`OrbitModel.step_energy`).

Gravity is an input ``(g_x, g_z)`` in the ground frame (x along the ground in the walking
direction): level ground is ``(0, -g)``; a slope of gamma rad (uphill for gamma > 0) is
``g (-sin gamma, -cos gamma)``. The impact happens where the swing foot reaches the ground
line, so the slope enters through gravity alone.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import casadi as ca
import numpy as np

from hzdwalk.hzd.impact_invariance import CompletionOps, Coordinates, complete
from hzdwalk.hzd.orbit_constants import (
    MIN_STEP_TIME,
    OBJECTIVE_STEP_FLOOR,
    TINY,
    OrbitConstants,
    gravity_components,
)
from hzdwalk.robot.elastic_coupling import ArrayOps, power_law_energy, power_law_torque

#: The elementwise choice and magnitude of CasADi expressions (for the spring law).
CASADI_OPS = ArrayOps(ca.if_else, ca.fabs)
#: The completion's vector operations on CasADi column vectors.
CASADI_COMPLETION = CompletionOps(
    matvec=lambda M, v: ca.mtimes(ca.DM(M), v),
    append=lambda v, s: ca.vertcat(v, s),
    take=lambda v, index: v[list(index)],
    head=lambda v: v[: v.shape[0] - 1],
    last=lambda v: v[v.shape[0] - 1],
    dot=lambda v, row: ca.dot(v, ca.DM(row)),
    scale=lambda s, v: s * v,
    divide=lambda v, s: v / s,
)


def guarded(value: Any, floor: float) -> Any:
    """``value`` where ``|value| > floor``, else ``floor`` (a divisor that keeps values
    finite where no orbit exists); elementwise."""
    return ca.if_else(ca.fabs(value) > floor, value, floor * ca.DM.ones(value.shape))


def at_least(value: Any, floor: Any) -> Any:
    """``value`` where ``value > floor``, else ``floor``; elementwise (as ``fmax`` with a
    NaN-free floor, NaN giving the floor, but inline in the generated code, not a call of
    the C library's ``fmax``)."""
    return ca.if_else(value > floor, value, floor * ca.DM.ones(value.shape))


def gravity_vector(gravity: float, slope: float) -> np.ndarray:
    """``(g_x, g_z)`` in the ground frame for a slope of ``slope`` rad (uphill > 0) [m/s^2]
    (:func:`hzd.orbit_program.gravity_components`)."""
    return np.array(gravity_components(gravity, slope))


def stance_for_forces(n: int) -> tuple[tuple[str, int], ...]:
    """``(entry, size)`` of the stance quantities the forces of a sample read."""
    return (
        ("M_sigma", n),
        ("K", n),
        ("G_force", n),
        ("body_velocity", 2),
        ("body_curvature", 2),
        ("swing_rate", 2),
    )


class OrbitModel:
    """The physics of one robot on one phase grid, as CasADi expressions.

    Args:
        c: The robot's constant arrays and grid (:class:`hzd.orbit_program.OrbitConstants`).
    """

    def __init__(self, c: OrbitConstants) -> None:
        self.c = c
        self.n, self.n_J = c.n, c.n_J
        self.n_links = c.angle_rows.shape[0]
        self.n_bodies = len(c.masses)
        self.degree = c.degree

    # ------------------------------------------------------------ kinematics
    def _trig(self, q: Any) -> tuple[list[Any], list[Any]]:
        c = self.c
        phi = [
            sum(float(c.angle_rows[u, i]) * q[i] for i in range(self.n) if c.angle_rows[u, i])
            + float(c.angle_offsets[u])
            for u in range(self.n_links)
        ]
        return [ca.cos(p) for p in phi], [ca.sin(p) for p in phi]

    def _rotate(self, cos: list[Any], sin: list[Any], w: list[Any]) -> tuple[list, list]:
        """``sum_u w_u R(phi_u) D[p, u]`` as (x, z) lists over the points."""
        Dx, Dz = self.c.Dx, self.c.Dz
        xs, zs = [], []
        for p in range(Dx.shape[0]):
            x = z = 0.0
            for u in range(self.n_links):
                dx, dz = float(Dx[p, u]), float(Dz[p, u])
                if dx or dz:
                    x = x + w[u] * (dx * cos[u] - dz * sin[u])
                    z = z + w[u] * (dx * sin[u] + dz * cos[u])
            xs.append(x)
            zs.append(z)
        return xs, zs

    def _turn(self, cos: list[Any], sin: list[Any], w: list[Any]) -> tuple[list, list]:
        """Velocities ``sum_u w_u Omega R(phi_u) D[p, u]`` (Omega: +90 degrees)."""
        x, z = self._rotate(cos, sin, w)
        return [-v for v in z], x

    def _link_rates(self, v: Any) -> list[Any]:
        A = self.c.angle_rows
        return [
            sum(float(A[u, i]) * v[i] for i in range(self.n) if A[u, i])
            for u in range(self.n_links)
        ]

    def _generalized_force(self, cos: list, sin: list, fx: list, fz: list) -> Any:
        """``sum_b J_b^T f_b`` for forces ``(fx, fz)`` on the body CoMs -> (n,)."""
        c = self.c
        per_angle = []
        for u in range(self.n_links):
            fxx = fzx = fxz = fzz = 0.0
            for b in range(self.n_bodies):
                dx, dz = float(c.Dx[b, u]), float(c.Dz[b, u])
                fxx, fzx = fxx + fx[b] * dx, fzx + fz[b] * dx
                fxz, fzz = fxz + fx[b] * dz, fzz + fz[b] * dz
            per_angle.append(cos[u] * (fzx - fxz) - sin[u] * (fxx + fzz))
        A = c.angle_rows
        return ca.vertcat(
            *[
                sum(per_angle[u] * float(A[u, j]) for u in range(self.n_links) if A[u, j])
                for j in range(self.n)
            ]
        )

    def stance(self, q: Any, sigma: Any, sigma_prime: Any, gravity: Any) -> dict[str, Any]:
        """Stance quantities of one configuration along the virtual constraints.

        Args:
            q: Stance coordinates (n,) [rad].
            sigma, sigma_prime: dq/dtheta and d2q/dtheta2 (n,).
            gravity: ``(g_x, g_z)`` in the ground frame [m/s^2].

        Returns:
            ``M_sigma`` (M dq/dtheta), ``K`` (M sigma' + velocity products per unit
            dtheta/dt squared), ``G_force`` (generalized gravity), ``com`` (x, z) [m],
            ``com_rate`` (d com / dtheta), ``swing_foot`` (x, z) [m], ``body_velocity`` and
            ``body_curvature`` (sum m_b dr_b/dtheta and its curvature term), ``swing_rate``
            (d r_2 / dtheta), ``momentum_gain`` ((M sigma)_theta).
        """
        c, B = self.c, self.n_bodies
        m = [float(v) for v in c.masses]
        cos, sin = self._trig(q)
        rates = self._link_rates(sigma)
        rates_prime = self._link_rates(sigma_prime)
        px, pz = self._rotate(cos, sin, [1.0] * self.n_links)
        vx, vz = self._turn(cos, sin, rates)
        wx, wz = self._turn(cos, sin, rates_prime)
        cx, cz = self._rotate(cos, sin, [r * r for r in rates])
        kx, kz = [wx[p] - cx[p] for p in range(B + 1)], [wz[p] - cz[p] for p in range(B + 1)]
        rot = ca.DM(c.rotational_mass)
        M_sigma = self._generalized_force(
            cos, sin, [vx[b] * m[b] for b in range(B)], [vz[b] * m[b] for b in range(B)]
        ) + ca.mtimes(rot, sigma)
        K = self._generalized_force(
            cos, sin, [kx[b] * m[b] for b in range(B)], [kz[b] * m[b] for b in range(B)]
        ) + ca.mtimes(rot, sigma_prime)
        G_force = self._generalized_force(
            cos,
            sin,
            [-m[b] * gravity[0] for b in range(B)],
            [-m[b] * gravity[1] for b in range(B)],
        )
        fractions = [mb / c.mass for mb in m]
        momentum_gain = ca.dot(M_sigma, ca.DM(c.momentum_row))
        # f_L1 = dL1/dt about the stance foot (Eq. 60): the moment of gravity
        gravity_moment = c.mass * (
            sum(px[b] * fractions[b] for b in range(B)) * gravity[1]
            - sum(pz[b] * fractions[b] for b in range(B)) * gravity[0]
        )
        return {
            "M_sigma": M_sigma,
            "K": K,
            "G_force": G_force,
            "com": [
                sum(px[b] * fractions[b] for b in range(B)),
                sum(pz[b] * fractions[b] for b in range(B)),
            ],
            "com_rate": [
                sum(vx[b] * fractions[b] for b in range(B)),
                sum(vz[b] * fractions[b] for b in range(B)),
            ],
            "swing_foot": [px[B], pz[B]],
            "body_velocity": [
                sum(vx[b] * m[b] for b in range(B)),
                sum(vz[b] * m[b] for b in range(B)),
            ],
            "body_curvature": [
                sum(kx[b] * m[b] for b in range(B)),
                sum(kz[b] * m[b] for b in range(B)),
            ],
            "swing_rate": [vx[B], vz[B]],
            "momentum_gain": momentum_gain,
            "gravity_moment": gravity_moment,
            # dV0/dtheta = f_L1 (M sigma)_theta, the integrand of V0 (Eq. 64)
            "potential_rate": gravity_moment * momentum_gain,
        }

    # ------------------------------------------------------------ the impact
    def impact(self, q: Any, dq: Any, foot_velocity: Any = None) -> tuple[Any, Any]:
        """Plastic impact of foot 2 with leg relabeling (Eqs. 19-29).

        Augmented coordinates ``(r_1, q)``, foot 1 free; linear in the velocity.

        Args:
            q: Stance coordinates at the impact [rad].
            dq: Their rates just before it [rad/s].
            foot_velocity: Foot 1's velocity (x, z) just before it [m/s]: None for a
                walking impact (foot 1 at rest on the ground), the flying foot's for a
                running gait's touchdown.

        Returns:
            ``(dq_plus, impulse)``: relabeled post-impact velocities (n,) and the
            ground-on-robot impulse at foot 2 (2,) [N s].
        """
        c, n, B = self.c, self.n, self.n_bodies
        m = [float(v) for v in c.masses]
        cos, sin = self._trig(q)
        Jx, Jz = ca.SX(B + 1, n), ca.SX(B + 1, n)
        for i in range(n):
            vx, vz = self._turn(cos, sin, [float(c.angle_rows[u, i]) for u in range(self.n_links)])
            for p in range(B + 1):
                Jx[p, i], Jz[p, i] = vx[p], vz[p]
        M = ca.SX(ca.DM(c.rotational_mass))
        for b in range(B):
            M = M + m[b] * (ca.mtimes(Jx[b, :].T, Jx[b, :]) + ca.mtimes(Jz[b, :].T, Jz[b, :]))
        masses = ca.DM(m).T
        coupling = ca.vertcat(ca.mtimes(masses, Jx[:B, :]), ca.mtimes(masses, Jz[:B, :]))
        J2 = ca.vertcat(Jx[B, :], Jz[B, :])
        eye = ca.DM.eye(2)
        K = ca.blockcat(
            [
                [c.mass * eye, coupling, -eye],
                [coupling.T, M, -J2.T],
                [eye, J2, ca.DM.zeros(2, 2)],
            ]
        )
        momentum = ca.vertcat(ca.mtimes(coupling, dq), ca.mtimes(M, dq))
        if foot_velocity is not None:
            momentum = momentum + ca.mtimes(ca.vertcat(c.mass * eye, coupling.T), foot_velocity)
        rhs = ca.vertcat(momentum, ca.DM.zeros(2, 1))
        solution = ca.solve(K, rhs)
        return solution[2 : 2 + n][[int(i) for i in c.swap]], solution[2 + n :]

    # ------------------------------------------------------------ the gait's parameters
    def completion(self, free: Any, theta_minus: Any) -> tuple[Any, Any]:
        """Impact-invariant alpha (n_J, n_alpha + 1) and theta+ (Eqs. 49-50), by
        :func:`hzd.impact_invariance.complete` with this model's impact.

        Args:
            free: alpha_2 .. alpha_n, shape (n_J, n_alpha - 1) [rad].
            theta_minus: theta at the end of the step [rad].
        """
        c = self.c
        coordinates = Coordinates(c.H, c.H_inv, tuple(int(i) for i in c.swap), c.theta_row)
        alpha_0, alpha_1, theta_plus = complete(
            free[:, -1],
            free[:, -2],
            theta_minus,
            self.degree,
            coordinates,
            lambda q, dq: self.impact(q, dq)[0],
            lambda _, value, floor: guarded(value, floor),
            CASADI_COMPLETION,
        )
        return ca.horzcat(alpha_0, alpha_1, free), theta_plus

    def sample_input(
        self, s: Any, bases: tuple[Any, Any, Any], alpha: Any, theta_plus: Any, theta_minus: Any
    ) -> tuple[Any, Any, Any, Any]:
        """theta, q, sigma = dq/dtheta and sigma' on one sample (Eqs. 45-47, 9).

        Args:
            s: Normalized phase of the sample.
            bases: Bernstein rows of h, dh/ds, d2h/ds2 at the sample, each (n_alpha + 1,).
            alpha: Bezier coefficients (n_J, n_alpha + 1) [rad].
        """
        H_inv = ca.DM(self.c.H_inv)
        span = theta_minus - theta_plus
        theta = theta_plus + s * span
        h = ca.mtimes(alpha, bases[0])
        h_s = ca.mtimes(alpha, bases[1]) / span
        h_ss = ca.mtimes(alpha, bases[2]) / span**2
        q = ca.mtimes(H_inv, ca.vertcat(h, theta))
        sigma = ca.mtimes(H_inv, ca.vertcat(h_s, 1.0))
        sigma_prime = ca.mtimes(H_inv, ca.vertcat(h_ss, 0.0))
        return theta, q, sigma, sigma_prime

    # ------------------------------------------------------------ the zero dynamics
    @staticmethod
    def trapezoid_step(total: Any, left: Any, right: Any, step: Any) -> Any:
        """One trapezoid of a running integral: ``total + (left + right) step / 2``
        (V0 with dV0/dtheta over dtheta, Eq. 64; t with 1 / (dtheta/dt), Eq. 65)."""
        return total + 0.5 * (left + right) * step

    @classmethod
    def time_step(cls, total: Any, left: Any, right: Any, step: Any) -> Any:
        """One trapezoid of t(theta) = integral of dtheta / (dtheta/dt) (Eq. 65), from the
        phase rates ``left`` and ``right`` at the ends of a step of theta."""
        return cls.trapezoid_step(total, 1.0 / left, 1.0 / right, step)

    def orbit_closure(
        self, V0_minus: Any, gain_minus: Any, step_length: Any, com_rate_z: Any
    ) -> dict[str, Any]:
        """The periodic orbit of the zero dynamics (Eqs. 66-70).

        Args:
            V0_minus: V0(theta-) [kg^2 m^4/s^2]; gain_minus: (M sigma)_theta at theta-
                [kg m^2]; step_length: r_2x(theta-) [m]; com_rate_z: d com_z / dtheta at
                theta- [m].

        Returns:
            ``delta0`` (Eq. 67), ``floquet`` = delta0^2 (Eq. 70), ``L1_minus`` (the fixed
            point) and ``L1_plus`` (Eq. 69).
        """
        delta0 = 1.0 - step_length * self.c.mass * com_rate_z / guarded(gain_minus, TINY)
        floquet = delta0**2
        L1_minus = -ca.sqrt(at_least(2.0 * V0_minus, TINY) / at_least(1.0 - floquet, TINY))
        return {
            "delta0": delta0,
            "floquet": floquet,
            "L1_minus": L1_minus,
            "L1_plus": delta0 * L1_minus,
        }

    @staticmethod
    def phase_rate(gain: Any, V0: Any, L1_plus: Any) -> dict[str, Any]:
        """L1^2 (Eq. 63), L1, f_theta = 1 / (M sigma)_theta and dtheta/dt = L1 f_theta on one
        sample."""
        L1_squared = L1_plus**2 + 2.0 * V0
        L1 = -ca.sqrt(at_least(L1_squared, TINY))
        divisor = guarded(gain, TINY)
        return {
            "L1_squared": L1_squared,
            "L1": L1,
            "f_theta": 1.0 / divisor,
            "theta_dot": L1 / divisor,
        }

    # ------------------------------------------------------------ forces and power
    def _spring_rows(
        self, springs: Any, weights: Any, q_J: Any
    ) -> Iterator[tuple[Any, tuple[Any, Any, Any, Any], Any]]:
        """Per coupling row: ``(d = w q_J - phi_0, the law's parameters, w)``."""
        n_J = self.n_J
        for j in range(springs.shape[0]):
            k_plus, k_minus, nu_plus, nu_minus, rest = (springs[j, i] for i in range(5))
            for r in range(weights.shape[1] // n_J):
                row = weights[j, r * n_J : (r + 1) * n_J].T
                yield ca.dot(row, q_J) - rest, (k_plus, k_minus, nu_plus, nu_minus), row

    def spring_torque(self, springs: Any, weights: Any, q_J: Any) -> Any:
        """Joint torques of the couplings (Eqs. 37-38) [N m], by the one spring law
        :func:`robot.elastic_coupling.power_law_torque`.

        Args:
            springs: (C, 5) rows ``(k+, k-, nu+, nu-, phi_0)``.
            weights: (C, S * n_J): each coupling's S rows w of ``phi = w q_J`` (zero rows
                add nothing).
            q_J: Actuated joint angles (n_J,) [rad].
        """
        torque = ca.SX.zeros(self.n_J)
        for d, law, row in self._spring_rows(springs, weights, q_J):
            torque = torque + power_law_torque(d, *law, CASADI_OPS) * row
        return torque

    def spring_energy(self, springs: Any, weights: Any, q_J: Any) -> Any:
        """The couplings' potential energy [J] (:func:`robot.elastic_coupling.power_law_energy`;
        a zero row adds nothing)."""
        energy = ca.SX(0.0)
        for d, law, _ in self._spring_rows(springs, weights, q_J):
            energy = energy + power_law_energy(d, *law, CASADI_OPS)
        return energy

    def sample_forces(
        self,
        q: Any,
        sigma: Any,
        sigma_prime: Any,
        theta_dot: Any,
        physics: dict[str, Any],
        stance: dict[str, Any] | None = None,
    ) -> dict[str, Any]:
        """Torques, ground force, swing velocity and power on one sample.

        Args:
            q, sigma, sigma_prime: As :meth:`stance`.
            theta_dot: dtheta/dt [rad/s].
            physics: ``springs`` (C, 5), ``weights`` (C, S n_J) (:meth:`spring_torque`),
                ``damping`` [N m s/rad], ``c_stat`` [W/(N m)^2], ``gravity`` (g_x, g_z)
                [m/s^2].
            stance: :meth:`stance` of this sample when already known (its entries of
                :func:`stance_for_forces`, perhaps inputs of another function).

        Returns:
            ``ground_force`` F1 ground-on-robot (x, z) [N], ``swing_velocity`` (x, z)
            [m/s], ``u`` actuator torques (n_J,) [N m], ``dq`` [rad/s], ``ddq``
            [rad/s^2], ``theta_ddot`` [rad/s^2], ``passive`` spring + damper torques
            (n_J,) [N m], ``electric`` static + mechanical power per joint (n_J,) [W],
            ``mechanical`` and ``static`` (n_J,) [W], ``kinetic`` energy [J] and the
            springs' ``elastic`` energy [J].
        """
        A = self.n_J
        s = stance or self.stance(q, sigma, sigma_prime, physics["gravity"])
        M_sigma, K, G_force = s["M_sigma"], s["K"], s["G_force"]
        theta_ddot = -(theta_dot**2 * K[A] + G_force[A]) / M_sigma[A]
        dq = sigma * theta_dot
        tau = M_sigma * theta_ddot + K * theta_dot**2 + G_force
        springs = self.spring_torque(physics["springs"], physics["weights"], q[:A])
        passive = springs - physics["damping"] * dq[:A]
        u = tau[:A] - passive
        mechanical = u * dq[:A]
        static = physics["c_stat"] * u * u
        weight = [-self.c.mass * g for g in (physics["gravity"][0], physics["gravity"][1])]
        ground_force = ca.vertcat(
            *[
                s["body_velocity"][k] * theta_ddot
                + s["body_curvature"][k] * theta_dot**2
                + weight[k]
                for k in range(2)
            ]
        )
        return {
            "ground_force": ground_force,
            "swing_velocity": ca.vertcat(*s["swing_rate"]) * theta_dot,
            "u": u,
            "dq": dq,
            "ddq": sigma * theta_ddot + sigma_prime * theta_dot**2,
            "theta_ddot": theta_ddot,
            "passive": passive,
            "electric": static + mechanical,
            "mechanical": mechanical,
            "static": static,
            "kinetic": 0.5 * theta_dot**2 * ca.dot(sigma, M_sigma),
            "elastic": self.spring_energy(physics["springs"], physics["weights"], q[:A]),
        }

    def step_metrics(self, consumed: Any, step_length: Any, step_time: Any) -> dict[str, Any]:
        """c_T (Eq. 75), the speed (Eq. 76) and the optimizer's objective of one step.

        Args:
            consumed: Electric energy of the step [J]; step_length [m]; step_time [s].

        Returns:
            ``cost_of_transport`` = consumed / (m g step length) [-], ``speed`` = step
            length / step time [m/s] and ``objective`` = |c_T step| / max(step,
            :data:`hzd.orbit_constants.OBJECTIVE_STEP_FLOOR`) [-] (c_T where the step is
            longer than the floor; >= 0 and finite where no orbit exists).
        """
        cost = consumed / (self.c.weight * guarded(step_length, TINY))
        floor = OBJECTIVE_STEP_FLOOR
        return {
            "cost_of_transport": cost,
            "speed": step_length / guarded(step_time, MIN_STEP_TIME),
            "objective": ca.fabs(cost * step_length)
            / ca.if_else(floor > step_length, floor, step_length),
        }

    def step_energy(self, power: Any, time: Any) -> Any:
        """Integral over the step of the positive part of each power row (Eq. 75), summed
        over the rows; ``power`` (k, N) [W], ``time`` (N,) [s]; zero crossings of the
        linear interpolant are integrated exactly."""
        N = time.shape[0]
        dt = (time[1:N] - time[: N - 1]).T
        total = 0.0
        for k in range(power.shape[0]):
            a, b = power[k, : N - 1], power[k, 1:N]
            crossing = a * b < 0.0
            a_plus, b_plus = at_least(a, 0.0), at_least(b, 0.0)
            high = ca.if_else(a_plus > b_plus, a_plus, b_plus)
            width = ca.if_else(crossing, ca.fabs(a) + ca.fabs(b), 1.0)
            part = ca.if_else(crossing, 0.5 * high * high / width, 0.5 * (a_plus + b_plus))
            total = total + ca.dot(dt, part)
        return total
