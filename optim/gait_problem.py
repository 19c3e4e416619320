"""The trajectory-optimization problem at one speed (Sec. 3.1), vectorized over candidates.

Variables are the free gait parameters ``x = [alpha_2..alpha_n (row-major), theta-]``
(URDF joint angles [rad]). The objective is the cost of transport c_T (Eq. 75); the
constraints are Eqs. 76-80 at every quadrature sample plus the orbit-existence conditions
(delta0^2 < 1, delta0 > 0, V0(theta-) > 0, L1^2 > 0 and dtheta/dt < 0 along the step) and
a positive step, each divided by its scale (weight, m x 1 m/s, ...) so that SLSQP sees
comparable magnitudes. Finite-difference derivatives evaluate all perturbed candidates
in one batched call of the evaluator.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hzd import GaitEvaluator, GaitParameters
from hzd.gait_parameters import complete_batch

#: Margins that keep the optimizer inside the region where the orbit exists.
FLOQUET_MARGIN = 1e-3
DELTA0_MIN = 1e-2
MOMENTUM_MARGIN = 1e-4
MIN_STEP_LENGTH = 0.02  # [m]
MIN_PHASE_RANGE = 0.02  # [rad]


@dataclass(frozen=True)
class ProblemValues:
    """Scaled objective and constraints of G candidates.

    Attributes:
        objective: c_T, shape (G,).
        equality: Shape (G, m_eq); zero when satisfied.
        inequality: Shape (G, m_in); >= 0 when satisfied.
    """

    objective: np.ndarray
    equality: np.ndarray
    inequality: np.ndarray


class GaitProblem:
    """Objective and constraints of the gait optimization at one target speed.

    Args:
        evaluator: The gait evaluator (robot, settings, grid, Bezier degree).
        target_speed: Desired average speed v (Eq. 76) [m/s].
        fd_step: Finite-difference step on the variables [rad].
    """

    def __init__(
        self, evaluator: GaitEvaluator, target_speed: float, fd_step: float = 1e-6
    ) -> None:
        self.evaluator = evaluator
        self.biped = evaluator.biped
        self.target_speed = float(target_speed)
        self.fd_step = fd_step
        self.n_J = evaluator.n_J
        self.degree = evaluator.degree
        self.n_variables = self.n_J * (self.degree - 1) + 1
        scales = evaluator.constraint_scales
        self._force, self._impulse = scales["force"], scales["impulse"]
        self._momentum2 = scales["momentum_squared"]
        self._gain_scale = self._momentum2**0.5 / 10.0
        self._values: dict[bytes, ProblemValues] = {}
        self._derivatives: dict[bytes, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self.evaluations = 0

    # ------------------------------------------------------------- variables
    def unpack(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(free coefficients (G, n_J, n_alpha - 1), theta- (G,)) of candidate rows X."""
        X = np.atleast_2d(X)
        return X[:, :-1].reshape(len(X), self.n_J, self.degree - 1), X[:, -1]

    def parameters(self, x: np.ndarray) -> GaitParameters:
        """Impact-invariant gait parameters of one candidate."""
        free, theta_minus = self.unpack(x)
        alpha, theta_plus = complete_batch(
            self.biped, self.evaluator.chain.impact, free, theta_minus
        )
        return GaitParameters(alpha[0], float(theta_minus[0]), float(theta_plus[0]))

    def bounds(self) -> list[tuple[float, float]]:
        """Box bounds that keep the search physical: joint angles within +-pi, theta- < 0.

        theta- is the URDF phase at impact: the stance leg must end behind the hip.
        """
        return [(-np.pi, np.pi)] * (self.n_variables - 1) + [(-1.3, -1e-3)]

    # ---------------------------------------------------------------- values
    def values(self, X: np.ndarray) -> ProblemValues:
        """Objective and scaled constraints of candidate rows X (one batched evaluation)."""
        X = np.atleast_2d(X)
        self.evaluations += len(X)
        free, theta_minus = self.unpack(X)
        alpha, theta_plus = complete_batch(
            self.biped, self.evaluator.chain.impact, free, theta_minus
        )
        a = self.evaluator.orbit_arrays(alpha, theta_minus, theta_plus)
        mu0 = self.evaluator.settings.mu0
        step = a["step_length"]
        step_time = a["time"][:, -1]
        safe_time = np.where(np.abs(step_time) > 1e-9, step_time, 1e-9)
        # |consumed| and a step floor keep the objective >= 0 where no orbit exists (there
        # time can run backwards); the constraints steer the search back.
        objective = np.abs(a["consumed"]) / (self.evaluator.weight * np.maximum(step, 0.01))
        equality = np.column_stack(
            [self.target_speed - step / safe_time, a["swing_foot"][:, -1, 1]]
        )
        force = a["ground_force"] / self._force
        impulse = a["impulse"] / self._impulse
        inequality = np.concatenate(
            [
                force[..., 1],
                mu0 * force[..., 1] - force[..., 0],
                mu0 * force[..., 1] + force[..., 0],
                np.column_stack(
                    [
                        impulse[:, 1],
                        mu0 * impulse[:, 1] - impulse[:, 0],
                        mu0 * impulse[:, 1] + impulse[:, 0],
                        a["swing_velocity"][:, 0, 1],
                        1.0 - a["floquet"] - FLOQUET_MARGIN,
                        a["delta0"] - DELTA0_MIN,
                        a["V0_minus"] / self._momentum2 - MOMENTUM_MARGIN,
                        step - MIN_STEP_LENGTH,
                        -a["span"] - MIN_PHASE_RANGE,
                    ]
                ),
                a["L1_squared"] / self._momentum2 - MOMENTUM_MARGIN,
                a["momentum_gain"] / self._gain_scale - MOMENTUM_MARGIN,
            ],
            axis=1,
        )
        d = self.biped.description
        extra = []
        if d.foot_clearance > 0:
            height = a["swing_foot"][..., 1]
            extra += [
                height[:, self.evaluator._swing_window],
                (height[:, self.evaluator.n_theta // 2] - d.foot_clearance)[:, None],
            ]
        if d.joint_limits:
            excess = self.evaluator.limit_excess(a["q"])
            extra.append(-excess.reshape(len(X), -1))
        if extra:
            inequality = np.concatenate([inequality, *extra], axis=1)
        bad = ~np.isfinite(objective)
        objective = np.where(bad, 1e3, objective)
        return ProblemValues(
            objective,
            np.nan_to_num(equality, nan=1e3, posinf=1e3, neginf=-1e3),
            np.nan_to_num(inequality, nan=-1e3, posinf=1e3, neginf=-1e3),
        )

    def value(self, x: np.ndarray) -> ProblemValues:
        """Values of one candidate, cached by x (line searches only need these)."""
        key = np.asarray(x, dtype=float).tobytes()
        if key not in self._values:
            if len(self._values) > 16:
                self._values.clear()
            v = self.values(np.asarray(x, dtype=float))
            self._values[key] = ProblemValues(v.objective[0], v.equality[0], v.inequality[0])
        return self._values[key]

    def derivatives(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Forward-difference derivatives at x from one batched evaluation, cached by x.

        Returns:
            ``(d objective, d equality, d inequality)``, shapes (n,), (m_eq, n), (m_in, n).
        """
        key = np.asarray(x, dtype=float).tobytes()
        if key not in self._derivatives:
            x = np.asarray(x, dtype=float)
            base = self.value(x)
            v = self.values(x + self.fd_step * np.eye(self.n_variables))
            h = self.fd_step
            if len(self._derivatives) > 4:
                self._derivatives.clear()
            self._derivatives[key] = (
                (v.objective - base.objective) / h,
                ((v.equality - base.equality) / h).T,
                ((v.inequality - base.inequality) / h).T,
            )
        return self._derivatives[key]
