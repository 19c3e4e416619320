"""The result of evaluating one gait: the periodic orbit, its energies and constraints."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: Constraints that are equalities (value must be 0); all others are ``value <= 0``.
EQUALITY_CONSTRAINTS = ("speed", "contact_closing")

#: Constraints whose violation means there is no periodic orbit at all.
ORBIT_CONSTRAINTS = (
    "theta_order",
    "floquet",
    "potential_end",
    "impact_momentum_sign",
    "momentum_squared",
    "theta_dot",
)

#: Human-readable meaning of each constraint (value <= 0 or == 0 is satisfied).
CONSTRAINT_MEANING = {
    "speed": "target speed - step length / step time (Eq. 76) [m/s]",
    "contact_closing": "swing-foot height at theta- (Eq. 77) [m]",
    "unilateral_stance": "max over the step of -F1z, ground-on-robot (Eq. 78) [N]",
    "unilateral_impact": "-F2z of the impact impulse, ground-on-robot (Eq. 78) [N s]",
    "stiction_stance": "max over the step of |F1x| - mu0 |F1z| (Eq. 79) [N]",
    "stiction_impact": "|F2x| - mu0 |F2z| of the impulse (Eq. 79) [N s]",
    "contact_opening": "-(swing-foot vertical velocity at theta+) (Eq. 80) [m/s]",
    "step_length": "-(step length r2x(theta-)) [m]",
    "theta_order": "theta- - theta+ (theta must decrease) [rad]",
    "floquet": "delta0^2 - 1 (Eq. 70)",
    "potential_end": "-V0(theta-) (Eq. 69 needs V0(theta-) > 0) [kg^2 m^4/s^2]",
    "impact_momentum_sign": "-delta0 (L1 keeps its sign over the impact)",
    "momentum_squared": "-min over the step of L1^2 (Eq. 63) [kg^2 m^4/s^2]",
    "theta_dot": "max over the step of dtheta/dt (must stay negative) [rad/s]",
    "foot_clearance": "max over mid-swing (5-95 %) of -(swing-foot height) [m]",
    "mid_step_clearance": "required clearance - swing-foot height at mid-step [m]",
    "joint_limits": "max over the step of the excess over the joint limits [rad]",
}


#: Scale of each constraint: tolerances apply to ``value / scale`` (forces by the weight m g,
#: impulses by m x 1 m/s, lengths by 1 m, speeds by 1 m/s); None: scaled by the robot.
CONSTRAINT_SCALE = {
    "speed": "speed",
    "contact_closing": "length",
    "unilateral_stance": "force",
    "unilateral_impact": "impulse",
    "stiction_stance": "force",
    "stiction_impact": "impulse",
    "contact_opening": "speed",
    "step_length": "length",
    "theta_order": "angle",
    "floquet": "unit",
    "potential_end": "momentum_squared",
    "impact_momentum_sign": "unit",
    "momentum_squared": "momentum_squared",
    "theta_dot": "rate",
    "foot_clearance": "length",
    "mid_step_clearance": "length",
    "joint_limits": "angle",
}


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
        value = self.constraints[name] / self.scales.get(CONSTRAINT_SCALE[name], 1.0)
        return abs(value) if name in EQUALITY_CONSTRAINTS else max(value, 0.0)

    def violations(self, tolerance: float | None = None) -> dict[str, float]:
        """Constraints violated beyond ``tolerance`` after scaling (default: TolCon).

        Orbit-existence conditions are strict (``value < 0``) whatever the tolerance.
        """
        tol = self.tolerance if tolerance is None else tolerance
        out = {}
        for name, value in self.constraints.items():
            bad = value >= 0.0 if name in ORBIT_CONSTRAINTS else self.scaled_violation(name) > tol
            if bad:
                out[name] = value
        return out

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
        out["max_scaled_violation"] = self.max_violation()
        return out
