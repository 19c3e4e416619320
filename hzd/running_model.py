"""The one definition of a running step's physics, as CasADi expressions.

A running step is the walking step's single support (:class:`hzd.orbit_model.OrbitModel`:
virtual constraints ``q_J = h(theta)``, the zero dynamics by quadrature, the forces and
the power on each sample) up to a designed takeoff phase ``theta_takeoff``, then a flight
and a touchdown:

* flight: no foot on the ground, so the centre of mass flies ballistically,
  ``c(t) = c0 + dc0 t + g t^2 / 2``, and the angular momentum about it is conserved,
  ``L_c = l(q_J) . dq``; the actuated joints follow flight virtual constraints (Bezier
  polynomials in ``t / T``), the pitch rate follows from ``L_c`` (:meth:`pitch_rate`) and
  the pitch is its quadrature; the joint torques are those of the free-floating robot with
  the joints' accelerations prescribed (:meth:`flight_forces`);
* touchdown: foot 2 reaches the ground; the plastic impact with the flying foot 1's
  velocity and the leg relabeling (:meth:`OrbitModel.impact` with ``foot_velocity``).

Stance coordinates ``q = (q_J, q_u)``: the actuated joints, then the one unactuated
(absolute) angle; in flight foot 1 is free and carries the position of the robot. Every
quantity is built from the walking model's kinematics (``OrbitModel.stance``), so the two
gaits share one definition of the robot. Tested against Pinocchio's free-floating dynamics
(:class:`hzd.flight_phase.BallisticFlight` and ``tests/test_running_model.py``).
"""

from __future__ import annotations

from typing import Any

import casadi as ca

from hzdwalk.hzd.orbit_model import OrbitModel


class RunningModel(OrbitModel):
    """The flight of one robot as CasADi expressions (the stance is the walking model's)."""

    def _zeros(self) -> Any:
        return ca.SX.zeros(self.n)

    def relative(self, q: Any, dq: Any) -> dict[str, Any]:
        """Kinematics of the flying robot relative to foot 1 (not moving).

        Args:
            q: Coordinates (n,) [rad]; dq: their rates (n,) [rad/s].

        Returns:
            ``com`` and ``com_rate`` (x, z) of the CoM relative to foot 1 [m, m/s],
            ``foot`` and ``foot_rate`` of foot 2 relative to foot 1, ``momentum`` the
            angular momentum about the CoM ``L_c`` [kg m^2/s] (counterclockwise > 0).
        """
        zero = self._zeros()
        s = self.stance(q, dq, zero, ca.DM.zeros(2))
        L1 = ca.dot(s["M_sigma"], ca.DM(self.c.momentum_row))  # about foot 1, at rest
        c, v = s["com"], s["com_rate"]
        return {
            "com": ca.vertcat(*c),
            "com_rate": ca.vertcat(*v),
            "foot": ca.vertcat(*s["swing_foot"]),
            "foot_rate": ca.vertcat(*s["swing_rate"]),
            "momentum": L1 - self.c.mass * (c[0] * v[1] - c[1] * v[0]),
        }

    def pitch_rate(self, q_J: Any, dq_J: Any, momentum: Any) -> Any:
        """dq_u/dt [rad/s] that gives the angular momentum ``momentum`` about the CoM with
        joint rates ``dq_J`` (``L_c`` is linear in dq and independent of q_u)."""
        q = ca.vertcat(q_J, 0.0)
        joints = self.relative(q, ca.vertcat(dq_J, 0.0))["momentum"]
        unit = self.relative(q, ca.vertcat(ca.SX.zeros(self.n_J), 1.0))["momentum"]
        return (momentum - joints) / unit

    def _torques(self, q: Any, dq: Any, ddq: Any) -> Any:
        """Generalized forces (n,) of the free-floating robot at (q, dq, ddq): the linear
        momentum's balance gives foot 1's acceleration, gravity cancels (free fall)."""
        s = self.stance(q, dq, ddq, ca.DM.zeros(2))
        cos, sin = self._trig(q)
        share = [float(m) / self.c.mass for m in self.c.masses]
        fx = [share[b] * s["body_curvature"][0] for b in range(self.n_bodies)]
        fz = [share[b] * s["body_curvature"][1] for b in range(self.n_bodies)]
        return s["K"] - self._generalized_force(cos, sin, fx, fz)

    def flight_forces(self, q: Any, dq: Any, ddq_J: Any, physics: dict[str, Any]) -> dict:
        """The unactuated acceleration, the torques and the power on one flight sample.

        Args:
            q, dq: Coordinates and rates (n,); ddq_J: the joints' accelerations (n_J,).
            physics: As :meth:`OrbitModel.sample_forces` (``springs``, ``weights``,
                ``damping``, ``c_stat``).

        Returns:
            ``ddq_u`` [rad/s^2], ``u`` (n_J,) [N m], ``electric`` and ``mechanical``
            power per joint (n_J,) [W].
        """
        A = self.n_J
        # the torques are affine in the accelerations: those with q_u'' = 0 plus q_u'' times
        # the column of q_u'' (the velocity terms vanish with dq = 0)
        rest = self._torques(q, dq, ca.vertcat(ddq_J, 0.0))
        unit = self._torques(q, ca.SX.zeros(self.n), ca.vertcat(ca.SX.zeros(A), 1.0))
        ddq_u = -rest[A] / unit[A]
        tau = rest + ddq_u * unit
        springs = self.spring_torque(physics["springs"], physics["weights"], q[:A])
        u = tau[:A] - (springs - physics["damping"] * dq[:A])
        return {
            "ddq_u": ddq_u,
            "u": u,
            "electric": u * dq[:A] + physics["c_stat"] * u * u,
            "mechanical": u * dq[:A],
        }
