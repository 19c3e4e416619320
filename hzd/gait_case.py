"""A gait together with its robot and settings: what a gait file describes."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hzdwalk.hzd.exceptions import GaitFileError
from hzdwalk.hzd.full_order_simulation import SimulationResult, orbit_start, simulate
from hzdwalk.hzd.gait_evaluation import GaitEvaluation
from hzdwalk.hzd.gait_evaluator import GaitEvaluator, ModelSettings
from hzdwalk.hzd.gait_file import load_gait, save_gait
from hzdwalk.hzd.gait_parameters import GaitParameters, impact_invariant
from hzdwalk.hzd.gait_verification import verification_record
from hzdwalk.robot import PlanarBiped, RobotError, load_biped


def hip_ahead_at_touchdown(biped: PlanarBiped, params: GaitParameters) -> float:
    """Horizontal distance of the stance hip ahead of the stance foot at theta- [m]."""
    h_minus = params.alpha[:, -1]
    q_minus = np.linalg.solve(biped.description.H, np.append(h_minus, params.theta_minus))
    biped.full_configuration(q_minus)  # forward kinematics of the stance configuration
    hip = biped.data.oMi[biped.model.getJointId(biped.description.hips[0])].translation
    foot = biped.data.oMf[biped.foot_frame_ids[0]].translation
    return float(hip[0] - foot[0])


@dataclass(frozen=True)
class GaitCase:
    """Robot, settings and impact-invariant parameters of one gait.

    Attributes:
        robot: Robot name or URDF path as written in gait files.
        biped: The loaded robot.
        params: Impact-invariant parameters.
        settings: Couplings, damping, actuator, friction.
        target_speed: Desired speed, if any [m/s].
        n_theta: Quadrature samples.
        alpha_deviation: Max deviation of the stored alpha_0, alpha_1 from the
            impact-invariance conditions (0 for parameters built here) [rad].
    """

    robot: str
    biped: PlanarBiped
    params: GaitParameters
    settings: ModelSettings
    target_speed: float | None = None
    n_theta: int = 401
    alpha_deviation: float = 0.0

    @classmethod
    def from_file(cls, path: str | Path) -> GaitCase:
        """Load a gait file; alpha_0, alpha_1, theta+ are recomputed from impact invariance."""
        gait = load_gait(path)
        biped = load_biped(gait.robot)
        try:  # a coupling's rows must fit this robot (knee kinds need knees)
            biped.passive_elements(gait.settings.couplings).spring_torque(np.zeros(biped.n - 1))
        except RobotError as error:
            raise GaitFileError(str(path), "couplings", str(error)) from None
        params = impact_invariant(biped, gait.alpha[:, 2:], gait.theta_minus)
        ahead = hip_ahead_at_touchdown(biped, params)
        if ahead <= 0:
            raise GaitFileError(
                str(path),
                "theta_minus",
                f"{gait.theta_minus:g} rad is on the wrong side: at touchdown the hip is "
                f"{-ahead:.3f} m behind the stance foot; walking in +x needs it ahead",
            )
        deviation = float(np.max(np.abs(params.alpha[:, :2] - gait.alpha[:, :2])))
        return cls(
            gait.robot, biped, params, gait.settings, gait.target_speed, gait.n_theta, deviation
        )

    def evaluator(self) -> GaitEvaluator:
        """An evaluator for this robot, settings and grid."""
        return GaitEvaluator(self.biped, self.settings, self.n_theta, self.params.degree)

    def evaluate(self) -> GaitEvaluation:
        """Evaluate the gait (speed constraint against the target speed, if any)."""
        return self.evaluator().evaluate(self.params, self.target_speed)

    def simulate(
        self,
        steps: int = 5,
        perturbation: float = 0.0,
        evaluation: GaitEvaluation | None = None,
        **options: Any,
    ) -> SimulationResult:
        """Full-order simulation from the orbit's start, L1+ scaled by (1 + perturbation).

        Args:
            steps: Number of steps.
            perturbation: Relative perturbation of the angular momentum at theta+ (along
                the zero dynamics) [-].
            evaluation: The gait's evaluation, if already computed.
            **options: Passed to :func:`hzd.full_order_simulation.simulate`.
        """
        evaluation = evaluation or self.evaluate()
        theta_dot_plus = float(evaluation.f_theta[0] * evaluation.L1[0]) * (1.0 + perturbation)
        q0, dq0 = orbit_start(self.biped, self.params, theta_dot_plus)
        return simulate(self.biped, self.params, self.settings, q0, dq0, steps, **options)

    def verification(self, steps: int, evaluation: GaitEvaluation | None = None) -> dict[str, Any]:
        """Re-evaluate and (steps > 0, an orbit existing) simulate ``steps`` full-order steps.

        Returns:
            The record of :func:`hzd.gait_verification.verification_record`.
        """
        evaluation = evaluation or self.evaluate()
        simulated = steps > 0 and evaluation.orbit_exists
        run = self.simulate(steps, evaluation=evaluation) if simulated else None
        return verification_record(evaluation, run, self.biped.total_mass * self.biped.gravity)

    def save(self, path: str | Path, checks: dict[str, Any] | None = None, steps: int = 0) -> Path:
        """Write the gait file (atomically), re-evaluated, with its verification records.

        Args:
            path: Output file.
            checks: Records to store (e.g. the optimizer's); a missing re-evaluation is
                computed, a missing simulation is run for ``steps`` full-order steps (or
                recorded as skipped when ``steps`` is 0).
            steps: Full-order steps to simulate when ``checks`` has no simulation record.

        Returns:
            The path written.
        """
        evaluation = self.evaluate()  # the metrics of exactly what is written
        record = dict(checks or {})
        if "reevaluation" not in record or "simulation" not in record:
            todo = steps if "simulation" not in record else 0
            for key, value in self.verification(todo, evaluation).items():
                record.setdefault(key, value)
        return save_gait(
            path,
            self.robot,
            self.params,
            self.settings,
            evaluation.metrics(),
            self.target_speed,
            record,
            self.n_theta,
        )
