"""Elastic couplings (mechanical springs) between the bodies of the biped (Sec. 2.1.3).

A coupling acts on a relative angle phi that is a linear function of the actuated joint
angles, ``phi = w @ q_J`` (URDF joint angles [rad]). The named kinds, by the joints of each
leg from the trunk (hip, then knee):

* leg-leg (l_l; thigh-thigh on a kneed robot): ``phi = hip_2 - hip_1`` (the paper's
  q2 - q1), one spring between the legs, rest angle 0, symmetric;
* trunk-leg (t_l; trunk-thigh): two identical springs on ``phi = hip_1`` and
  ``phi = hip_2``; the paper's rest angle phi_0 on q_i = hip_i + pi becomes ``phi_0 - pi``
  here (3.42 rad -> 0.2784);
* knee (thigh-shank): two identical springs on ``phi = knee_1``, ``phi = knee_2``;
* trunk-shank (biarticular, spanning hip and knee): two identical springs on
  ``phi = hip_i + knee_i``;
* shank-shank: one spring between the shanks, ``phi = (hip_2 + knee_2) - (hip_1 + knee_1)``.

A coupling may also carry its own rows ``w`` (a description's coupling defined by joint
weights); gait files store the rows, so any coupling replays.

Each spring follows the piecewise power law of Eq. 37; its joint torque is
``T_ec(phi) * grad phi`` (Eq. 38) and its potential energy ``V = k |d|^(nu+1) / (nu+1)``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from hzdwalk.robot.exceptions import InvalidParameterError

COUPLING_KINDS = ("leg_leg", "trunk_leg", "knee", "trunk_shank", "shank_shank")
#: Kinds with one spring between the legs (its angle changes sign with the leg relabeling,
#: so a periodic step needs a symmetric law with rest angle 0).
BETWEEN_LEGS = ("leg_leg", "shank_shank")
#: Kinds that need a knee on each leg.
KNEE_KINDS = ("knee", "trunk_shank", "shank_shank")


def kind_weights(kind: str, legs: Sequence[Sequence[int]], n_actuated: int) -> np.ndarray:
    """Rows w of ``phi = w @ q_J`` of a named kind, shape (n_springs, n_actuated).

    Args:
        kind: One of :data:`COUPLING_KINDS`.
        legs: Per leg, the positions within q_J of its joints from the trunk (hip first).
        n_actuated: Number of actuated joints.
    """
    if kind in KNEE_KINDS and min(len(leg) for leg in legs) < 2:
        raise InvalidParameterError("coupling kind", kind, "a robot with a knee on each leg")
    if kind not in COUPLING_KINDS:
        raise InvalidParameterError("coupling kind", kind, f"one of {COUPLING_KINDS}")
    # the joints whose angles sum to the coupled segment's angle relative to the trunk
    span = {"leg_leg": (0,), "trunk_leg": (0,), "knee": (1,)}.get(kind, (0, 1))
    segment = [[leg[j] for j in span] for leg in legs]
    rows = np.zeros((2, n_actuated))
    for row, joints in zip(rows, segment, strict=True):
        row[joints] = 1.0
    if kind in BETWEEN_LEGS:
        return (rows[1] - rows[0])[None, :]
    return rows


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
        """T_ec(phi) of Eq. 37 [N m], element-wise (:func:`power_law_torque`)."""
        d = np.asarray(phi, dtype=float) - self.rest_angle
        return power_law_torque(d, self.k_plus, self.k_minus, self.nu_plus, self.nu_minus)

    def energy(self, phi: np.ndarray) -> np.ndarray:
        """Potential energy V(phi) with ``T_ec = -dV/dphi`` [J], element-wise
        (:func:`power_law_energy`)."""
        d = np.asarray(phi, dtype=float) - self.rest_angle
        return power_law_energy(d, self.k_plus, self.k_minus, self.nu_plus, self.nu_minus)


@dataclass(frozen=True)
class ArrayOps:
    """The elementwise choice and magnitude of an array library, so that one law serves
    numpy arrays and symbolic expressions (CasADi: ``ca.if_else``, ``ca.fabs``).

    Attributes:
        where: ``where(condition, if_true, if_false)``.
        abs: ``abs(value)``.
    """

    where: Callable[[Any, Any, Any], Any]
    abs: Callable[[Any], Any]


NUMPY_OPS = ArrayOps(np.where, np.abs)


def _power(magnitude: Any, exponent: Any, ops: ArrayOps) -> Any:
    """``magnitude ** exponent`` (0 at 0), written so that its derivatives stay finite at 0."""
    nonzero = magnitude > 0.0
    return ops.where(nonzero, ops.where(nonzero, magnitude, 1.0) ** exponent, 0.0)


def power_law_torque(
    d: Any, k_plus: Any, k_minus: Any, nu_plus: Any, nu_minus: Any, ops: ArrayOps = NUMPY_OPS
) -> Any:
    """The spring law of Eq. 37 [N m]: ``-k+ d^nu+`` for ``d = phi - phi_0 >= 0``, else
    ``k- |d|^nu-``; the one definition, for numpy (default) or symbolic ``ops``."""
    magnitude = ops.abs(d)
    return ops.where(
        d >= 0.0,
        -k_plus * _power(magnitude, nu_plus, ops),
        k_minus * _power(magnitude, nu_minus, ops),
    )


def power_law_energy(
    d: Any, k_plus: Any, k_minus: Any, nu_plus: Any, nu_minus: Any, ops: ArrayOps = NUMPY_OPS
) -> Any:
    """The potential ``V = k |d|^(nu+1) / (nu+1)`` of :func:`power_law_torque`
    (``T = -dV/dd``) [J]."""
    magnitude = ops.abs(d)
    return ops.where(
        d >= 0.0,
        k_plus * _power(magnitude, nu_plus + 1.0, ops) / (nu_plus + 1.0),
        k_minus * _power(magnitude, nu_minus + 1.0, ops) / (nu_minus + 1.0),
    )


@dataclass(frozen=True)
class ElasticCoupling:
    """One coupling with its spring law.

    Attributes:
        kind: One of :data:`COUPLING_KINDS`, or the name of a coupling given by ``weights``.
        spring: The torque-angle law (of each spring of a pair).
        weights: Its own rows w of ``phi = w @ q_J`` (one per spring); empty for a named
            kind (the rows follow from the robot's legs).
    """

    kind: str
    spring: PowerLawSpring
    weights: tuple[tuple[float, ...], ...] = ()

    def __post_init__(self) -> None:
        if not self.weights and self.kind not in COUPLING_KINDS:
            raise InvalidParameterError(
                "coupling kind", self.kind, f"one of {COUPLING_KINDS} (or rows given as weights)"
            )
        rows = np.asarray(self.weights, dtype=float)
        if self.weights and (rows.ndim != 2 or not np.all(np.isfinite(rows)) or not rows.any()):
            raise InvalidParameterError(
                f"weights of coupling {self.kind!r}", self.weights, "rows of finite numbers"
            )

    def angle_weights(
        self,
        hip_indices: tuple[int, int],
        n_actuated: int,
        legs: Sequence[Sequence[int]] = (),
    ) -> np.ndarray:
        """Rows w with ``phi = w @ q_J``, shape (n_springs, n_actuated).

        Args:
            hip_indices: Positions of the two hip joints within q_J.
            n_actuated: Number of actuated joints.
            legs: Per leg, its joints' positions from the trunk (needed by the knee kinds;
                the hips alone otherwise).
        """
        if self.weights:
            rows = np.asarray(self.weights, dtype=float)
            if rows.shape[1] != n_actuated:
                raise InvalidParameterError(
                    f"weights of coupling {self.kind!r}",
                    self.weights,
                    f"rows of {n_actuated} values (one per actuated joint)",
                )
            return rows
        return kind_weights(self.kind, legs or [[hip_indices[0]], [hip_indices[1]]], n_actuated)


@dataclass(frozen=True)
class PassiveElements:
    """Springs and viscous joint damping acting on the actuated joints.

    Attributes:
        couplings: The elastic couplings (any combination, possibly empty).
        damping: Viscous joint damping d_J on every actuated joint [N m s/rad].
        hip_indices: Positions of hip 1 and hip 2 within q_J.
        n_actuated: Number of actuated joints.
        legs: Per leg, its joints' positions within q_J from the trunk (knee kinds).
    """

    couplings: tuple[ElasticCoupling, ...] = ()
    damping: float = 0.0
    hip_indices: tuple[int, int] = (0, 1)
    n_actuated: int = 2
    legs: tuple[tuple[int, ...], ...] = ()

    def __post_init__(self) -> None:
        if not (math.isfinite(self.damping) and 0 <= self.damping <= MAX_DAMPING):
            allowed = f"in [0, {MAX_DAMPING:g}] [N m s/rad]"
            raise InvalidParameterError("damping", self.damping, allowed)

    def _weights(self) -> Sequence[tuple[np.ndarray, PowerLawSpring]]:
        return [
            (c.angle_weights(self.hip_indices, self.n_actuated, self.legs), c.spring)
            for c in self.couplings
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
