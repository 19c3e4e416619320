"""Elastic couplings (mechanical springs) between the bodies of the biped (Sec. 2.1.3).

A coupling acts on a relative angle phi that is a linear function of the actuated joint
angles, ``phi = w @ q_J`` (URDF joint angles [rad]):

* leg-leg (l_l): ``phi = hip_2 - hip_1`` (the paper's q2 - q1), rest angle 0, symmetric;
* trunk-leg (t_l): two identical springs on ``phi = hip_1`` and ``phi = hip_2``; the paper's
  rest angle phi_0 on q_i = hip_i + pi becomes ``phi_0 - pi`` here (3.42 rad -> 0.2784).

Each spring follows the piecewise power law of Eq. 37; its joint torque is
``T_ec(phi) * grad phi`` (Eq. 38) and its potential energy ``V = k |d|^(nu+1) / (nu+1)``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hzdwalk.robot.exceptions import InvalidParameterError

COUPLING_KINDS = ("leg_leg", "trunk_leg")


#: Largest spring stiffness [N m/rad^nu] and exponent: far above the paper's end stops
#: (k 3.8e4, nu 12); beyond them the torques overflow on the grid.
MAX_STIFFNESS = 1e7
MAX_EXPONENT = 100.0
#: Largest viscous joint damping [N m s/rad] (read by hzd.limits).
MAX_DAMPING = 1e4


@dataclass(frozen=True)
class PowerLawSpring:
    """Torque-angle law of Eq. 37.

    Attributes:
        k_plus: Stiffness for ``phi >= phi_0`` [N m / rad^nu_plus].
        k_minus: Stiffness for ``phi < phi_0`` [N m / rad^nu_minus].
        nu_plus: Exponent for ``phi >= phi_0`` [-], > 0.
        nu_minus: Exponent for ``phi < phi_0`` [-], > 0.
        rest_angle: phi_0 in URDF joint angles [rad].
    """

    k_plus: float
    k_minus: float
    nu_plus: float = 1.0
    nu_minus: float = 1.0
    rest_angle: float = 0.0

    def __post_init__(self) -> None:
        for name in ("k_plus", "k_minus"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0 <= value <= MAX_STIFFNESS):
                allowed = f"a stiffness in [0, {MAX_STIFFNESS:g}] [N m/rad^nu]"
                raise InvalidParameterError(name, value, allowed)
        for name in ("nu_plus", "nu_minus"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0 < value <= MAX_EXPONENT):
                raise InvalidParameterError(name, value, f"an exponent in (0, {MAX_EXPONENT:g}]")
        if not math.isfinite(self.rest_angle):
            raise InvalidParameterError("rest_angle", self.rest_angle, "a finite angle [rad]")

    @classmethod
    def symmetric(cls, k: float, nu: float = 1.0, rest_angle: float = 0.0) -> PowerLawSpring:
        """Spring with ``k+ = k- = k`` and ``nu+ = nu- = nu``."""
        return cls(k, k, nu, nu, rest_angle)

    def torque(self, phi: np.ndarray) -> np.ndarray:
        """T_ec(phi) of Eq. 37 [N m], element-wise."""
        d = np.asarray(phi, dtype=float) - self.rest_angle
        positive = d >= 0
        magnitude = np.abs(d)
        return np.where(
            positive,
            -self.k_plus * magnitude**self.nu_plus,
            self.k_minus * magnitude**self.nu_minus,
        )

    def energy(self, phi: np.ndarray) -> np.ndarray:
        """Potential energy V(phi) with ``T_ec = -dV/dphi`` [J], element-wise."""
        d = np.asarray(phi, dtype=float) - self.rest_angle
        magnitude = np.abs(d)
        return np.where(
            d >= 0,
            self.k_plus * magnitude ** (self.nu_plus + 1) / (self.nu_plus + 1),
            self.k_minus * magnitude ** (self.nu_minus + 1) / (self.nu_minus + 1),
        )


@dataclass(frozen=True)
class ElasticCoupling:
    """One coupling topology with its spring law.

    Attributes:
        kind: ``"leg_leg"`` or ``"trunk_leg"``.
        spring: The torque-angle law (for trunk_leg: of each of the two springs).
    """

    kind: str
    spring: PowerLawSpring

    def __post_init__(self) -> None:
        if self.kind not in COUPLING_KINDS:
            raise InvalidParameterError("coupling kind", self.kind, f"one of {COUPLING_KINDS}")

    def angle_weights(self, hip_indices: tuple[int, int], n_actuated: int) -> np.ndarray:
        """Rows w with ``phi = w @ q_J``, shape (n_springs, n_actuated).

        Args:
            hip_indices: Positions of the two hip joints within q_J.
            n_actuated: Number of actuated joints.
        """
        i1, i2 = hip_indices
        if self.kind == "leg_leg":
            w = np.zeros((1, n_actuated))
            w[0, i2], w[0, i1] = 1.0, -1.0
            return w
        w = np.zeros((2, n_actuated))
        w[0, i1] = w[1, i2] = 1.0
        return w


@dataclass(frozen=True)
class PassiveElements:
    """Springs and viscous joint damping acting on the actuated joints.

    Attributes:
        couplings: The elastic couplings (any combination, possibly empty).
        damping: Viscous joint damping d_J on every actuated joint [N m s/rad].
        hip_indices: Positions of hip 1 and hip 2 within q_J.
        n_actuated: Number of actuated joints.
    """

    couplings: tuple[ElasticCoupling, ...] = ()
    damping: float = 0.0
    hip_indices: tuple[int, int] = (0, 1)
    n_actuated: int = 2

    def __post_init__(self) -> None:
        if not (math.isfinite(self.damping) and 0 <= self.damping <= MAX_DAMPING):
            allowed = f"in [0, {MAX_DAMPING:g}] [N m s/rad]"
            raise InvalidParameterError("damping", self.damping, allowed)

    def _weights(self) -> Sequence[tuple[np.ndarray, PowerLawSpring]]:
        return [
            (c.angle_weights(self.hip_indices, self.n_actuated), c.spring) for c in self.couplings
        ]

    def spring_torque(self, q_J: np.ndarray) -> np.ndarray:
        """Joint torques of all springs, Eq. 38 [N m]; q_J of shape (..., n_actuated)."""
        q_J = np.asarray(q_J, dtype=float)
        torque = np.zeros_like(q_J)
        for w, spring in self._weights():
            phi = q_J @ w.T
            torque = torque + spring.torque(phi) @ w
        return torque

    def spring_energy(self, q_J: np.ndarray) -> np.ndarray:
        """Total spring potential energy [J]; q_J of shape (..., n_actuated)."""
        q_J = np.asarray(q_J, dtype=float)
        energy = np.zeros(q_J.shape[:-1])
        for w, spring in self._weights():
            energy = energy + spring.energy(q_J @ w.T).sum(axis=-1)
        return energy

    def damping_torque(self, dq_J: np.ndarray) -> np.ndarray:
        """Viscous damping torques ``-d_J dq_J`` [N m]."""
        return -self.damping * np.asarray(dq_J, dtype=float)

    def torque(self, q_J: np.ndarray, dq_J: np.ndarray) -> np.ndarray:
        """Total passive joint torque (springs + damping) [N m]."""
        return self.spring_torque(q_J) + self.damping_torque(dq_J)
