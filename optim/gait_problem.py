"""The trajectory-optimization problem at one speed (Sec. 3.1), vectorized over candidates.

Variables are the free gait parameters ``x = [alpha_2..alpha_n (row-major), theta-]``
(URDF joint angles [rad]). The objective is the cost of transport c_T (Eq. 75); the
constraints are Eqs. 76-80 at every quadrature sample plus the orbit-existence conditions
(delta0^2 < 1, delta0 > 0, V0(theta-) > 0, L1^2 > 0 and dtheta/dt < 0 along the step) and
a positive step: the blocks of :mod:`hzd.constraint_set`, each divided by its scale
(weight, m x 1 m/s, ...) so that SLSQP sees comparable magnitudes. Values and derivatives
come from :class:`hzd.gait_program.GaitProgram` (exact, or finite differences from one
batched call).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np

from hzdwalk.hzd import GaitEvaluator, GaitParameters
from hzdwalk.hzd.affine_rows import AffineRows
from hzdwalk.hzd.constraint_set import BLOCKS_BY_NAME
from hzdwalk.hzd.exceptions import InvalidGaitError
from hzdwalk.hzd.gait_parameters import complete_batch, pinocchio_impacts
from hzdwalk.hzd.kernel_layout import scalar_pick

#: Values standing in for non-finite ones (the search is steered back by the constraints).
NONFINITE_OBJECTIVE = 1e3
NONFINITE_CONSTRAINT = 1e3


@dataclass(frozen=True)
class ProblemValues:
    """Scaled objective and constraints of G candidates.

    Attributes:
        objective: c_T, shape (G,) (a float for one candidate, :meth:`GaitProblem.value`).
        equality: Shape (G, m_eq); zero when satisfied.
        inequality: Shape (G, m_in); >= 0 when satisfied.
    """

    objective: np.ndarray | float
    equality: np.ndarray
    inequality: np.ndarray


#: Range of theta- [rad]: behind the hip (< 0) by at least 1 mrad, and above -1.3 rad
#: (the stance leg 75 degrees from the vertical, far beyond any walking step).
THETA_MINUS_BOUNDS = (-1.3, -1e-3)


class GaitProblem:
    """Objective and constraints of the gait optimization at one target speed.

    The rows are the blocks of :mod:`hzd.constraint_set`, each divided by its scale: the
    equality blocks as they are, every inequality block as ``-(row / scale) - margin >= 0``
    (scipy's sign). The objective is c_T with ``|consumed|`` and a step floor so that it
    stays >= 0 where no orbit exists.

    Args:
        evaluator: The gait evaluator (robot, settings, grid, Bezier degree).
        target_speed: Desired average speed v (Eq. 76) [m/s].
        fd_step: Finite-difference step on the variables [rad] (``derivatives="fd"``).
        derivatives: ``"exact"`` (:mod:`hzd.generated_orbit`) or ``"fd"`` (forward
            differences of the same rows).

    One candidate's objective and rows come from one call of the generated program
    (:meth:`hzd.GaitProgram.mapped_rows`): the objective (the program's guarded c_T,
    :meth:`hzd.orbit_model.OrbitModel.step_metrics`), the equality and the inequality rows
    as one affine map of its arrays, then the speed.

    Raises:
        InvalidGaitError: A constraint block the affine map cannot hold (a block that
            is not affine in the orbit arrays).
    """

    def __init__(
        self,
        evaluator: GaitEvaluator,
        target_speed: float,
        fd_step: float = 1e-7,
        derivatives: str = "exact",
    ) -> None:
        self.evaluator = evaluator
        self.biped = evaluator.biped
        self.target_speed = float(target_speed)
        self.fd_step = fd_step
        self.n_J = evaluator.n_J
        self.degree = evaluator.degree
        self.n_variables = self.n_J * (self.degree - 1) + 1
        self.program = evaluator.program(derivatives, fd_step)
        # where each block sits in the program's flat rows (c_T, speed, then the blocks),
        # with its scale factor and margin
        scales = evaluator.constraint_scales
        columns: dict[bool, list[np.ndarray]] = {True: [], False: []}
        factors: dict[bool, list[np.ndarray]] = {True: [], False: []}
        margins: list[np.ndarray] = []
        per_sample: list[np.ndarray] = []
        start = 2
        for name, count in self.program.layout(self.target_speed):
            block = BLOCKS_BY_NAME[name]
            columns[block.equality].append(np.arange(start, start + count))
            factors[block.equality].append(np.full(count, 1.0 / scales[block.scale]))
            if not block.equality:
                margins.append(np.full(count, block.margin))
                per_sample.append(np.full(count, count > 1))
            start += count
        self._eq_columns, self._in_columns = (np.concatenate(columns[e]) for e in (True, False))
        self._eq_factor = np.concatenate(factors[True])
        self._in_factor = -np.concatenate(factors[False])  # scipy's sign: >= 0 holds
        self._in_margin = np.concatenate(margins)
        self._per_sample = np.concatenate(per_sample)
        self._fused = self._fused_rows()
        self._offsets = self._offset()
        self._left_out: tuple[np.ndarray, np.ndarray] = (np.zeros(0, int), np.zeros(0))
        self._values: dict[bytes, ProblemValues] = {}
        self._derivatives: dict[bytes, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self._evaluations = [0]  # shared with the restricted copies

    @classmethod
    def at_speed(
        cls,
        evaluator: GaitEvaluator,
        target_speed: float,
        fd_step: float = 1e-7,
        derivatives: str = "exact",
    ) -> GaitProblem:
        """The problem at ``target_speed`` [m/s], copied from one built per evaluator and
        derivative setting (its rows, scales and row map do not depend on the speed, nor on
        the spring values: an evaluator of other springs,
        :meth:`hzd.GaitEvaluator.with_settings`, copies its template's), with its own
        caches and evaluation count."""
        # kept on the evaluator: a global map by evaluator (weak keys) never let one go,
        # since its problems refer to it (a worker's memory grew ~1.5 MB per solve)
        built = evaluator.derived.setdefault("problems_by_setting", {})
        key = (float(fd_step), derivatives)
        if key not in built:
            # the template's (never this evaluator's own here: the key is missing)
            shared = evaluator.template.derived.get("problems_by_setting", {}).get(key)
            built[key] = (
                shared.for_evaluator(evaluator)
                if shared is not None
                else cls(evaluator, target_speed, fd_step, derivatives)
            )
        problem = built[key].with_target_speed(target_speed)
        problem._evaluations = [0]
        return problem

    @property
    def evaluations(self) -> int:
        """Gait evaluations so far, by this problem and its :meth:`restricted` copies."""
        return self._evaluations[0]

    def restricted(self, x: np.ndarray, slack: float) -> GaitProblem:
        """This problem without the per-sample inequality rows far from active at x.

        A row of a per-sample block (one row per phase sample) whose scaled value at x
        exceeds ``slack`` (it holds with that much to spare) is left out; every equality
        and every single-row block is kept. A local solve from x does not reach the rows
        left out, and SQP's subproblem shrinks with them (RABBIT's 4,000 rows to a few
        hundred). The caller re-evaluates the result with every row (the verdict) and
        solves the full problem when a row left out is violated.

        Args:
            x: Free parameters of the start.
            slack: Scaled slack above which a per-sample row is left out [-].
        """
        x = np.asarray(x, dtype=float)
        start = self.value(x)
        keep = ~self._per_sample | (start.inequality < slack)
        other = copy.copy(self)
        other._in_columns, other._in_factor = self._in_columns[keep], self._in_factor[keep]
        other._in_margin, other._per_sample = self._in_margin[keep], self._per_sample[keep]
        other._fused = self._kept_rows(keep)
        other._offsets = other._offset()
        other._left_out = (
            np.concatenate([self._left_out[0], self._in_columns[~keep]]),
            np.concatenate([self._left_out[1], self._in_factor[~keep]]),
        )
        other._derivatives = {}
        other._values = {
            x.tobytes(): ProblemValues(start.objective, start.equality, start.inequality[keep])
        }
        return other

    def _fused_rows(self) -> tuple[AffineRows, np.ndarray, int]:
        """The rows of :meth:`value` as one map of the generated program's arrays.

        Returns:
            ``(map, stand-ins, speed row)``: the map's rows are the equality rows, the
            inequality rows (scaled, margins subtracted), the objective and the speed; the
            stand-ins replace non-finite values of the rows and the objective; the speed
            row's offset is for target 0 (:meth:`_offset` adds the target).
        """
        flat = self.program.value_rows(0.0)
        if flat is None:
            raise InvalidGaitError(
                "constraint rows", "not affine in the orbit arrays", "affine blocks"
            )
        parts = [
            flat.select(self._eq_columns, self._eq_factor, np.zeros(len(self._eq_columns))),
            flat.select(self._in_columns, self._in_factor, -self._in_margin),
            AffineRows.picks([scalar_pick("objective"), scalar_pick("speed")]),
        ]
        stand_in = np.concatenate(
            [
                np.full(len(self._eq_columns), NONFINITE_CONSTRAINT),
                np.full(len(self._in_columns), -NONFINITE_CONSTRAINT),
                [NONFINITE_OBJECTIVE],
            ]
        )
        speed_column = dict(self.program.block_slices(0.0))["speed"].start
        speed_row = int(np.flatnonzero(self._eq_columns == speed_column)[0])
        return AffineRows.stacked(parts), stand_in, speed_row

    def _offset(self) -> np.ndarray:
        """The map's offsets with this problem's target speed in the speed row."""
        rows, _, speed_row = self._fused
        offset = rows.offset.copy()
        offset[speed_row] += self._eq_factor[speed_row] * self.target_speed
        return offset

    def _kept_rows(self, keep: np.ndarray) -> tuple[AffineRows, np.ndarray, int]:
        """:meth:`_fused_rows` of this problem with only the inequality rows ``keep``
        (the same rows as building it for the restricted problem, one selection)."""
        rows, stand_in, speed_row = self._fused
        m_eq, m = len(self._eq_columns), len(stand_in) - 1
        guarded = np.concatenate([np.arange(m_eq), m_eq + np.flatnonzero(keep), [m]])
        index = np.concatenate([guarded, [m + 1]])  # then the speed
        ones, zeros = np.ones(len(index)), np.zeros(len(index))
        return rows.select(index, ones, zeros), stand_in[guarded], speed_row

    def _fused_out(self, x: np.ndarray, wrt: str | None) -> tuple[np.ndarray, int]:
        """The compiled call's rows of one candidate (:meth:`_fused_rows`) and the number
        of constraint rows before the objective."""
        rows, stand_in, _ = self._fused
        self._evaluations[0] += 1
        out = self.program.mapped_rows(
            x, rows, len(stand_in), stand_in, NONFINITE_CONSTRAINT, wrt, self._offsets
        )
        return out, len(stand_in) - 1

    def _fused_call(
        self, x: np.ndarray, wrt: str | None
    ) -> tuple[ProblemValues, tuple[np.ndarray, np.ndarray, np.ndarray] | None]:
        """:meth:`value` of one candidate from one compiled call and, with ``wrt="x"``,
        the derivatives of the objective, the equality rows and the inequality rows (views
        into the program's rows: no copy)."""
        out, m = self._fused_out(x, wrt)
        m_eq = len(self._eq_columns)
        values = ProblemValues(float(out[m, 0]), out[:m_eq, 0].copy(), out[m_eq:m, 0].copy())
        if wrt is None:
            return values, None
        return values, (out[m, 1:], out[:m_eq, 1:], out[m_eq:m, 1:])

    def for_evaluator(self, evaluator: GaitEvaluator) -> GaitProblem:
        """The same problem of an evaluator that differs from this one's in spring values
        only (:meth:`hzd.GaitEvaluator.with_settings`: same rows, scales and row map),
        evaluated with its program; caches not shared."""
        other = copy.copy(self)
        other.evaluator = evaluator
        other.program = evaluator.program(self.program.derivatives, self.fd_step)
        other._values, other._derivatives = {}, {}
        other._evaluations = [0]
        return other

    def with_target_speed(self, target_speed: float) -> GaitProblem:
        """The same problem aiming at another speed [m/s] (same rows; caches not shared)."""
        other = copy.copy(self)
        other.target_speed = float(target_speed)
        other._offsets = other._offset()
        other._values, other._derivatives = {}, {}
        return other

    def speed(self, x: np.ndarray) -> float:
        """Average speed step length / step time of one candidate on this grid [m/s]."""
        out, m = self._fused_out(np.asarray(x, dtype=float), None)
        return float(out[m + 1, 0])

    @property
    def rows_left_out(self) -> int:
        """Inequality rows :meth:`restricted` left out of this problem."""
        return len(self._left_out[0])

    def left_out_violated(self, x: np.ndarray) -> bool:
        """Whether a row left out by :meth:`restricted` is violated at x (scaled, < 0)."""
        columns, factor = self._left_out
        if not len(columns):
            return False
        x = np.asarray(x, dtype=float)
        flat = self.program.flat_values(x, self.target_speed)[0]
        self._evaluations[0] += 1
        return bool(np.any(~(flat[columns] * factor >= 0.0)))

    # ------------------------------------------------------------- variables
    def unpack(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(free coefficients (G, n_J, n_alpha - 1), theta- (G,)) of candidate rows X."""
        X = np.atleast_2d(X)
        return X[:, :-1].reshape(len(X), self.n_J, self.degree - 1), X[:, -1]

    def parameters(self, x: np.ndarray) -> GaitParameters:
        """Impact-invariant gait parameters of one candidate."""
        free, theta_minus = self.unpack(x)
        alpha, theta_plus = complete_batch(
            self.biped, pinocchio_impacts(self.biped), free, theta_minus
        )
        return GaitParameters(alpha[0], float(theta_minus[0]), float(theta_plus[0]))

    def bounds(self) -> list[tuple[float, float]]:
        """Box bounds that keep the search physical, about the standing pose
        (:meth:`robot.PlanarBiped.standing_pose`, whatever the URDF's zero pose): joint
        angles within +-pi of it, theta- below its theta.

        theta- is the URDF phase at impact: the stance leg must end behind the hip, by at
        least :data:`THETA_MINUS_BOUNDS`.
        """
        standing = self.biped.standing_pose()
        joints = np.repeat(standing[:-1], self.degree - 1)  # free_vector: row-major alpha
        theta = float(np.asarray(self.biped.description.theta) @ standing)
        low, high = THETA_MINUS_BOUNDS
        return [(q - np.pi, q + np.pi) for q in joints] + [(theta + low, theta + high)]

    # ---------------------------------------------------------------- values
    def values(self, X: np.ndarray) -> ProblemValues:
        """Objective and scaled constraints of candidate rows X (one call each)."""
        parts = [self._fused_call(x, None)[0] for x in np.atleast_2d(np.asarray(X, float))]
        return ProblemValues(
            np.array([v.objective for v in parts]),
            np.array([v.equality for v in parts]),
            np.array([v.inequality for v in parts]),
        )

    def value(self, x: np.ndarray) -> ProblemValues:
        """Values of one candidate, cached by x (line searches only need these)."""
        key = np.asarray(x, dtype=float).tobytes()
        if key not in self._values:
            if len(self._values) > 16:
                self._values.clear()
            self._values[key] = self._fused_call(np.asarray(x, dtype=float), None)[0]
        return self._values[key]

    def derivatives(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Derivatives at x (exact, or forward differences), cached for the latest x.

        SLSQP asks for the objective's and the constraints' derivatives at one point in
        turn; the one cached entry holds views into one compiled call's output (holding
        more cost fresh memory per call, measurably).

        Returns:
            ``(d objective, d equality, d inequality)``, shapes (n,), (m_eq, n), (m_in, n).
        """
        key = np.asarray(x, dtype=float).tobytes()
        if key not in self._derivatives:
            x = np.asarray(x, dtype=float)
            values, derivatives = self._fused_call(x, "x")
            assert derivatives is not None
            self._derivatives.clear()  # the latest point only (see the docstring)
            self._derivatives[key] = derivatives
            self._values.setdefault(key, values)
        return self._derivatives[key]

    def physics_gradient(self, x: np.ndarray) -> np.ndarray:
        """d c_T* / d (springs, damping) at a solution x (envelope theorem).

        At a local optimum the derivative of the optimal c_T with respect to a parameter of
        the problem is that of the Lagrangian at the solution. Springs and damping change
        only the motor torques: the zero dynamics, the ground forces, the impact and every
        other constraint do not depend on them (asserted in the tests), so the multiplier
        terms vanish and the derivative is the partial derivative of c_T at the gait.

        Returns:
            Shape (5 C + 1,): with respect to each coupling's (k+, k-, nu+, nu-, phi_0),
            then the damping (:func:`hzd.gait_program.physics_vector`).
        """
        _, jac = self.program.jacobian(np.asarray(x, dtype=float), self.target_speed, "physics")
        return np.nan_to_num(jac.cost_of_transport)
