"""The result of evaluating one gait: the periodic orbit, its energies and constraints."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hzdwalk.hzd.constraint_set import CONSTRAINT_BLOCKS, scaled_violation, violations

#: Constraints that are equalities (value must be 0); all others are ``value <= 0``.
EQUALITY_CONSTRAINTS = tuple(b.name for b in CONSTRAINT_BLOCKS if b.equality)
#: Constraints whose violation means there is no periodic orbit at all.
ORBIT_CONSTRAINTS = tuple(b.name for b in CONSTRAINT_BLOCKS if b.orbit)
#: Human-readable meaning of each constraint (value <= 0 or == 0 is satisfied).
CONSTRAINT_MEANING = {b.name: b.meaning for b in CONSTRAINT_BLOCKS}


@dataclass(frozen=True)
class GaitEvaluation:
    """Periodic orbit of the hybrid zero dynamics and everything derived from it.

    Scalars are SI; angles URDF [rad]. Arrays are sampled on the phase grid from theta+
    (index 0) to theta- (index -1). When no orbit exists (``orbit_exists`` False) the
    orbit quantities are computed from clamped values so that they stay finite, and must
    not be used; ``reasons`` says why.

    Attributes:
        theta: Phase samples [rad], shape (N,).
        time: t(theta), Eq. 65 [s].
        q, dq, ddq: Stance coordinates and their rates along the orbit, shape (N, n).
        u: Motor torques, Eq. 5 [N m], shape (N, n_J).
        passive_torque: Spring + damper torques on the actuated joints [N m].
        ground_force: F1 ground-on-robot (x, z) [N], shape (N, 2).
        swing_foot, swing_foot_velocity: Foot 2 relative to foot 1 [m], [m/s].
        L1: Angular momentum about foot 1 [kg m^2/s]; V0: Eq. 64; f_theta, f_L1: Eq. 61.
        impulse: Ground-on-robot impact impulse at foot 2 [N s].
        scalars: Named scalar metrics (see :meth:`metrics`).
        constraints: Named signed constraint values (see ``CONSTRAINT_MEANING``).
        orbit_exists: Whether a periodic orbit exists.
        reasons: Violated conditions, each with its value.
    """

    theta: np.ndarray
    time: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    u: np.ndarray
    passive_torque: np.ndarray
    ground_force: np.ndarray
    swing_foot: np.ndarray
    swing_foot_velocity: np.ndarray
    L1: np.ndarray
    V0: np.ndarray
    f_theta: np.ndarray
    f_L1: np.ndarray
    impulse: np.ndarray
    scalars: dict[str, float | None]
    constraints: dict[str, float]
    orbit_exists: bool
    tolerance: float
    reasons: tuple[str, ...] = field(default=())
    scales: dict[str, float] = field(default_factory=dict)

    def __getattr__(self, name: str) -> Any:
        scalars = self.__dict__.get("scalars", {})
        if name in scalars:
            return scalars[name]
        raise AttributeError(name)

    def scaled_violation(self, name: str) -> float:
        """Violation of one constraint divided by its scale (0 when satisfied)."""
        return scaled_violation(name, self.constraints[name], self.scales)

    def violations(self, tolerance: float | None = None) -> dict[str, float]:
        """Constraints violated beyond ``tolerance`` after scaling (default: TolCon).

        Orbit-existence conditions are strict (``value < 0``) whatever the tolerance.
        """
        tol = self.tolerance if tolerance is None else tolerance
        return violations(self.constraints, self.scales, tol)

    @property
    def max_violation(self) -> float:
        """Largest scaled constraint violation (0 when all hold)."""
        return float(max((self.scaled_violation(k) for k in self.constraints), default=0.0))

    @property
    def feasible(self) -> bool:
        """True when the orbit exists and every constraint holds within tolerance."""
        return self.orbit_exists and not self.violations()

    def metrics(self) -> dict[str, Any]:
        """JSON-ready metrics: all scalars, feasibility, reasons and the constraints."""
        out: dict[str, Any] = dict(self.scalars)
        out["feasible"] = self.feasible
        out["orbit_exists"] = self.orbit_exists
        out["reasons"] = list(self.reasons) + [
            f"{name} = {value:.6g} violates {CONSTRAINT_MEANING[name]}"
            for name, value in self.violations().items()
            if name not in ORBIT_CONSTRAINTS
        ]
        out["constraints"] = dict(self.constraints)
        out["max_scaled_violation"] = self.max_violation
        return out
