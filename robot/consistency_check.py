"""Physical self-check of a loaded biped: conservation laws its dynamics must satisfy.

Used by ``biped info`` and the demo so that users loading their own URDF see at once
whether the model behaves physically (and by the tests on the bundled robot).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from hzdwalk.robot.planar_biped import PlanarBiped


@dataclass(frozen=True)
class ConsistencyReport:
    """Residuals of conservation laws; all should be tiny.

    Attributes:
        min_mass_eigenvalue: Smallest eigenvalue of the stance mass matrix [kg m^2].
        energy_drift: Relative drift of kinetic + potential energy over the passive
            (unactuated, undamped) stance motion [-].
        duration: Length of that passive motion [s].
        impact_momentum_residual: |L2+ - L2-| / |L2-| over the impact (Eq. 30) [-].
        impact_foot_velocity: Speed of foot 2 just after impact (Eq. 21) [m/s].
    """

    min_mass_eigenvalue: float
    energy_drift: float
    duration: float
    impact_momentum_residual: float
    impact_foot_velocity: float

    def success(self, tolerance: float = 1e-6) -> bool:
        """True when every residual is below ``tolerance`` and M is positive definite."""
        return (
            self.min_mass_eigenvalue > 0
            and self.energy_drift < tolerance
            and self.impact_momentum_residual < tolerance
            and self.impact_foot_velocity < tolerance
        )


def check_consistency(
    biped: PlanarBiped, duration: float = 1.0, seed: int = 0
) -> ConsistencyReport:
    """Integrate passive stance motion and apply one impact from a seeded random state.

    Args:
        biped: The robot.
        duration: Length of the passive motion [s].
        seed: Seed of the random initial state.

    Returns:
        The residuals.
    """
    rng = np.random.default_rng(seed)
    n = biped.n
    q0 = rng.uniform(-0.3, 0.3, n)
    dq0 = rng.uniform(-1.0, 1.0, n)
    zero_torque = np.zeros(biped.description.n_actuated)
    weight = biped.total_mass * biped.gravity

    def rhs(_t: float, x: np.ndarray) -> np.ndarray:
        return np.concatenate([x[n:], biped.stance_accelerations(x[:n], x[n:], zero_torque)])

    def energy(x: np.ndarray) -> float:
        terms = biped.stance_terms(x[:n], x[n:])
        return float(0.5 * x[n:] @ terms.M @ x[n:] + weight * terms.com[1])

    x0 = np.concatenate([q0, dq0])
    sol = solve_ivp(
        rhs,
        (0.0, duration),
        x0,
        method="DOP853",
        rtol=1e-11,
        atol=1e-11,
        t_eval=np.linspace(0.0, duration, 11),
    )
    energies = np.array([energy(x) for x in sol.y.T])
    scale = max(float(np.max(np.abs(energies))), 1e-12)
    drift = float(np.max(np.abs(energies - energies[0])) / scale) if sol.success else np.inf

    q_full = biped.full_configuration(q0)
    v_minus = biped.full_velocity(q0, dq0)
    result = biped.impact(q0, dq0)
    foot_2 = biped.frame_position(q_full, biped.foot_frame_ids[1])
    before = biped.angular_momentum(q_full, v_minus, foot_2)
    after = biped.angular_momentum(q_full, result.v_full_plus, foot_2)
    foot_velocity = biped.frame_jacobian(q_full, biped.foot_frame_ids[1]) @ result.v_full_plus
    return ConsistencyReport(
        min_mass_eigenvalue=float(np.linalg.eigvalsh(biped.stance_mass_matrix(q0))[0]),
        energy_drift=drift,
        duration=duration,
        impact_momentum_residual=abs(after - before) / max(abs(before), 1e-12),
        impact_foot_velocity=float(np.linalg.norm(foot_velocity)),
    )
