"""Cost of transport and constraint rows of free gait parameters, with exact derivatives.

A :class:`GaitProgram` maps the optimizer's variables ``x = [alpha_2..alpha_n (row-major),
theta-]`` (through the impact-invariance completion of alpha_0, alpha_1, theta+) and the
physical parameters (springs, damping) to c_T (Eq. 75), the speed and the rows of every
block of :mod:`hzd.constraint_set`, from the program generated from the one definition
:mod:`hzd.orbit_model` by CasADi and compiled (:mod:`hzd.generated_orbit`). Two types,
one per kind of derivative (:data:`PROGRAMS`):

* :class:`GaitProgram` (``"exact"``): the generated program's own derivatives, exact up
  to rounding (at the kinks: the derivative of the branch taken);
* :class:`FiniteDifferenceProgram` (``"fd"``): one-sided finite differences of the same
  values (the comparison path).

The rows are :func:`hzd.constraint_set.constraint_rows`, applied as the affine map that
:mod:`hzd.affine_rows` derives from it.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from hzdwalk.hzd.affine_rows import AffineRows, _kernel_layout, derive_affine_rows, kernel_inputs
from hzdwalk.hzd.constraint_set import (
    BLOCKS_BY_NAME,
    block_values,
    constraint_rows,
    violations,
)
from hzdwalk.hzd.exceptions import InvalidGaitError
from hzdwalk.hzd.kernel_layout import SPEED_ROW, scalar_pick
from hzdwalk.hzd.orbit_constants import ConstraintInputs, OrbitConstants, PhysicsParameters

#: The largest float: what a guarded infinite derivative becomes.
LARGEST = 1.7976931348623157e308
#: Row maps :meth:`GaitProgram.mapped_rows` keeps as sparse matrices (one per restricted
#: problem; a worker reuses its programs for every solve of a spring layout).
MAX_ROW_MAPS = 64
#: :meth:`GaitProgram.mapped_rows` without guarded rows (the values keep NaN and inf).
_NO_GUARDS = np.zeros(0)


@dataclass(frozen=True)
class ProgramValues:
    """c_T, speed and constraint rows of G candidates (numpy arrays).

    Attributes:
        cost_of_transport: Shape (G,) [-].
        speed: Step length / step time, shape (G,) [m/s].
        rows: Block name -> rows, shape (G, m), physical units, ``<= 0`` (``== 0``) holds.
    """

    cost_of_transport: np.ndarray
    speed: np.ndarray
    rows: dict[str, np.ndarray]

    def verdict(self, scales: dict[str, float], tolerance: float) -> tuple[np.ndarray, np.ndarray]:
        """(orbit exists, feasible) per candidate, by the rule of :class:`hzd.GaitEvaluation`."""
        values = block_values(self.rows)
        G = len(self.cost_of_transport)
        exists, feasible = np.zeros(G, dtype=bool), np.zeros(G, dtype=bool)
        for g in range(G):
            bad = violations({k: float(v[g]) for k, v in values.items()}, scales, tolerance)
            exists[g] = not any(BLOCKS_BY_NAME[name].orbit for name in bad)
            feasible[g] = not bad
        return exists, feasible


@dataclass(frozen=True)
class ProgramJacobian:
    """Derivatives of one candidate's values with respect to n parameters.

    Attributes:
        cost_of_transport: Shape (n,).
        speed: Shape (n,).
        rows: Block name -> shape (m, n).
    """

    cost_of_transport: np.ndarray
    speed: np.ndarray
    rows: dict[str, np.ndarray]


def physics_vector(physics: PhysicsParameters) -> np.ndarray:
    """``[springs (C x 5, row-major), damping]``: what ``wrt="physics"`` differentiates."""
    springs = np.asarray(physics.springs, dtype=float).reshape(-1)
    return np.concatenate([springs, [physics.damping]])


class GaitProgram:
    """c_T, speed and constraint rows of one robot on one grid, with derivatives.

    Args:
        constants: The robot's constant arrays (:meth:`hzd.GaitEvaluator.constants`).
        physics: Springs, damping, c_stat and mu0 of the evaluation.
        fd_step: Finite-difference step on the parameters (:class:`FiniteDifferenceProgram`).

    Raises:
        InvalidGaitError: A constraint block the affine map of :mod:`hzd.affine_rows`
            cannot hold (first use).
    """

    #: The name results record for this kind of derivative (:data:`DERIVATIVES`).
    derivatives = "exact"
    #: The generated variants an optimization needs (built together on first use).
    variants: tuple[str | None, ...] = (None, "x")

    def __init__(
        self, constants: OrbitConstants, physics: PhysicsParameters, fd_step: float = 1e-7
    ) -> None:
        self.constants = constants
        self.physics = physics
        self.physics_vec = physics_vector(physics)
        self.n_couplings = len(constants.spring_weights)
        self.fd_step = fd_step
        self.n_variables = constants.n_J * (constants.degree - 1) + 1
        self._layouts: dict[bool, list[tuple[str, int]]] = {}
        self._block_slices: dict[bool, list[tuple[str, slice]]] = {}
        self._affine: dict[Any, AffineRows] = {}
        self._compiled: dict[str | None, Any] = {}
        self._sparse: dict[tuple[int, str | None], Any] = {}
        self._gravity: np.ndarray | None = None
        self._target_offset: tuple[float | None, np.ndarray] | None = None

    def with_physics(self, vector: np.ndarray) -> GaitProgram:
        """The same program at another :func:`physics_vector` (springs, then damping)."""
        vector = np.asarray(vector, dtype=float)
        other = copy.copy(self)
        p = self.physics
        other.physics = PhysicsParameters(
            vector[:-1].reshape(-1, 5), float(vector[-1]), p.c_stat, p.mu0, p.slope
        )
        other.physics_vec = physics_vector(other.physics)
        return other

    def with_springs(self, springs: np.ndarray) -> GaitProgram:
        """The same program with other spring parameters (same coupling layout)."""
        springs = np.asarray(springs, dtype=float).reshape(-1)
        return self.with_physics(np.append(springs, self.physics.damping))

    # ------------------------------------------------------------- fused rows
    def value_rows(self, target_speed: float | None = None) -> AffineRows:
        """c_T and the speed (two picks of the program's scalars), the speed row
        (``0 - speed``) when a target is given, then :meth:`affine_rows`: every value of
        :meth:`flat_values` as one map of the program's call (cached; :meth:`offsets`
        puts the target into the speed row)."""
        key = ("values", target_speed is not None)
        if key not in self._affine:
            parts = [AffineRows.value_picks()]
            if target_speed is not None:
                speed = AffineRows.picks([scalar_pick("speed")])
                parts.append(speed.select(np.zeros(1, dtype=int), np.array([-1.0]), np.zeros(1)))
            self._affine[key] = AffineRows.stacked([*parts, self.affine_rows()])
        return self._affine[key]

    def offsets(self, target_speed: float | None) -> np.ndarray:
        """The offsets of :meth:`value_rows` with ``target_speed`` in the speed row (the
        latest target's kept: a problem asks for one target many times)."""
        cached = self._target_offset
        if cached is not None and cached[0] == target_speed:
            return cached[1]
        offset = self.value_rows(target_speed).offset.copy()
        if target_speed is not None:
            offset[SPEED_ROW] += target_speed
        self._target_offset = (target_speed, offset)
        return offset

    def affine_rows(self) -> AffineRows:
        """The rows of every block but the speed as an affine map of the orbit arrays
        (:mod:`hzd.affine_rows`, cached)."""
        if "rows" not in self._affine:
            c = self.constants
            rows = derive_affine_rows(c, self.physics, c.n_J + 1, len(c.s))
            if rows is None:
                raise InvalidGaitError(
                    "constraint rows", "not affine in the orbit arrays", "affine blocks"
                )
            self._affine["rows"] = rows
        return self._affine["rows"]

    def mapped_rows(
        self,
        x: np.ndarray,
        rows: AffineRows,
        n_guarded: int,
        nan_value: np.ndarray,
        bound: float,
        wrt: str | None = None,
        offset: np.ndarray | None = None,
    ) -> np.ndarray:
        """``rows`` of one candidate from one compiled call, shape (m, 1 + directions):
        the values (plus ``offset``, the rows' own by default), then the derivatives along
        ``wrt`` (the first ``n_guarded`` rows get guards: a NaN value becomes
        ``nan_value[r]``, an infinite one ``+-bound``; a NaN derivative 0, an infinite one
        +-the largest float)."""
        key = (id(rows), wrt)
        entry = self._sparse.get(key)
        if entry is None:  # rows kept in the entry: its id is not reused
            if len(self._sparse) >= MAX_ROW_MAPS:  # shared by copies: bounded
                self._sparse.clear()
            from hzdwalk.hzd.generated_orbit import sparse_rows

            orbit = self._generated(wrt)
            entry = self._sparse[key] = (rows, orbit, *sparse_rows(rows, orbit))
        _, orbit, on_values, on_tangents = entry
        values, tangents = self._generated_call(x, wrt)
        head = on_values @ values
        head += rows.offset if offset is None else offset
        if orbit.T:
            out = np.empty((rows.n_rows, 1 + orbit.T))
            out[:, 0] = head
            out[:, 1:] = on_tangents @ tangents
        else:
            out = head[:, None]
        if not n_guarded:
            return out
        with np.errstate(invalid="ignore", over="ignore"):
            finite = np.isfinite(out[:n_guarded].sum())
        if not finite:  # rare: mend the guarded rows
            head = out[:n_guarded]
            v = head[:, 0]
            bad = np.isnan(v)
            v[bad] = nan_value[bad]
            v[np.isinf(v)] = np.sign(v[np.isinf(v)]) * bound
            d = head[:, 1:]
            d[np.isnan(d)] = 0.0
            np.clip(d, -LARGEST, LARGEST, out=d)
        return out

    def _generated(self, wrt: str | None) -> Any:
        """The compiled generated program of a variant (shared by copies of this program)."""
        from hzdwalk.hzd.generated_orbit import CompiledOrbit, build_libraries

        if wrt not in self._compiled:
            if not self._compiled:  # the variants every solve needs, built side by side
                build_libraries(self.constants, self.variants)
            self._compiled[wrt] = CompiledOrbit(self.constants, wrt)
        return self._compiled[wrt]

    def _gravity_vector(self) -> np.ndarray:
        """``(g_x, g_z)`` of this program's slope [m/s^2] (computed once)."""
        if self._gravity is None:
            from hzdwalk.hzd.orbit_model import gravity_vector

            self._gravity = gravity_vector(self.constants.gravity, float(self.physics.slope))
        return self._gravity

    def _generated_call(self, x: np.ndarray, wrt: str | None) -> tuple[np.ndarray, np.ndarray]:
        p = self.physics
        return self._generated(wrt)(x, p.springs, p.damping, p.c_stat, self._gravity_vector())

    # ------------------------------------------------------------- layout
    def layout(self, target_speed: float | None) -> list[tuple[str, int]]:
        """``(block name, number of rows)`` in output order (fixed by the shapes)."""
        key = target_speed is not None
        if key not in self._layouts:
            c = self.constants
            shapes = ConstraintInputs.zeros(1, len(c.s), c.n)  # the rows depend on shapes only
            with np.errstate(all="ignore"):
                rows = constraint_rows(np, c, self.physics, shapes, 1.0 if key else None)
            self._layouts[key] = [(name, value.shape[1]) for name, value in rows.items()]
        return self._layouts[key]

    def arrays(
        self, x: np.ndarray, wrt: str | None = None
    ) -> tuple[ConstraintInputs, ConstraintInputs | None]:
        """The orbit arrays the rows read at x, as :class:`ConstraintInputs` of one gait,
        and with ``wrt`` their tangents (one per direction; NaN where the program does not
        compute them: nothing the rows read)."""
        values, tangents = self._generated_call(np.asarray(x, dtype=float), wrt)
        orbit = self._generated(wrt)
        layout = orbit.layout
        full = np.array(values)[:, None]  # a copy: the program's buffer is reused
        if wrt is not None and tangents is not None:
            every = np.full((layout.n_elements, orbit.T), np.nan)
            every[orbit.tangent_elements] = tangents
            full = np.hstack([full, every])
        arrays = [
            full[start : start + A * B].reshape(A, B, -1).transpose(0, 2, 1)
            for (A, B), start in zip(layout.shapes, layout.starts, strict=True)
        ]
        duals = kernel_inputs(_kernel_layout(arrays))
        parts = {f.name: getattr(duals, f.name) for f in fields(duals)}
        head = ConstraintInputs(**{k: v[:1] for k, v in parts.items()})
        rest = ConstraintInputs(**{k: v[1:] for k, v in parts.items()}) if wrt else None
        return head, rest

    def block_slices(self, target_speed: float | None) -> list[tuple[str, slice]]:
        """Each block's rows in the flat order (after c_T and speed; cached, as the
        layout)."""
        key = target_speed is not None
        if key not in self._block_slices:
            blocks, start = [], 2
            for name, count in self.layout(target_speed):
                blocks.append((name, slice(start, start + count)))
                start += count
            self._block_slices[key] = blocks
        return self._block_slices[key]

    def _split(self, flat: np.ndarray, target_speed: float | None) -> ProgramValues:
        """Split (G, 2 + rows) into named parts."""
        rows = {name: flat[:, part] for name, part in self.block_slices(target_speed)}
        return ProgramValues(flat[:, 0], flat[:, 1], rows)

    # ------------------------------------------------------------- values
    def flat_values(self, X: np.ndarray, target_speed: float | None = None) -> np.ndarray:
        """c_T, speed, then the rows of every block (:meth:`layout` order), shape (G, 2 + m):
        one compiled call per candidate through :meth:`value_rows`."""
        X = np.asarray(X, dtype=float)
        rows, offset = self.value_rows(target_speed), self.offsets(target_speed)
        with np.errstate(all="ignore"):
            if X.ndim == 1:  # one candidate
                return self.mapped_rows(X, rows, 0, _NO_GUARDS, 0.0, None, offset).T
            calls = [self.mapped_rows(x, rows, 0, _NO_GUARDS, 0.0, None, offset) for x in X]
        return np.stack([out[:, 0] for out in calls])

    def values(self, X: np.ndarray, target_speed: float | None = None) -> ProgramValues:
        """Values of candidate rows X (G, n_var)."""
        return self._split(self.flat_values(X, target_speed), target_speed)

    def flat_jacobian(
        self, x: np.ndarray, target_speed: float | None = None, wrt: str = "x"
    ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`flat_values` of one candidate, shape (2 + m,), and its derivatives,
        shape (2 + m, n) (see :meth:`jacobian`)."""
        if wrt not in ("x", "physics"):
            raise InvalidGaitError("wrt", wrt, "'x' or 'physics'")
        rows, offset = self.value_rows(target_speed), self.offsets(target_speed)
        x = np.asarray(x, dtype=float)
        with np.errstate(all="ignore"):
            out = self.mapped_rows(x, rows, 0, _NO_GUARDS, 0.0, wrt, offset)
        return out[:, 0], out[:, 1:]

    def jacobian(
        self, x: np.ndarray, target_speed: float | None = None, wrt: str = "x"
    ) -> tuple[ProgramValues, ProgramJacobian]:
        """Values of one candidate and their derivatives.

        Args:
            x: Free parameters, shape (n_var,).
            target_speed: Desired speed [m/s] (the speed block) or None.
            wrt: ``"x"`` (the free gait parameters) or ``"physics"`` (the vector of
                :func:`physics_vector` without c_stat and mu0: springs, then damping).

        Returns:
            ``(values, jacobian)``; jacobian shapes (n,), (n,), {name: (m, n)}.
        """
        flat, jac = self.flat_jacobian(x, target_speed, wrt)
        rows = {name: jac[part] for name, part in self.block_slices(target_speed)}
        return self._split(flat[None], target_speed), ProgramJacobian(jac[0], jac[1], rows)


class FiniteDifferenceProgram(GaitProgram):
    """:class:`GaitProgram` with one-sided finite differences of its own values in place
    of the generated derivatives (the comparison path, ``derivatives="fd"``)."""

    derivatives = "fd"
    variants: tuple[str | None, ...] = (None,)

    def mapped_rows(
        self,
        x: np.ndarray,
        rows: AffineRows,
        n_guarded: int,
        nan_value: np.ndarray,
        bound: float,
        wrt: str | None = None,
        offset: np.ndarray | None = None,
    ) -> np.ndarray:
        """:meth:`GaitProgram.mapped_rows` with derivatives by forward differences of
        ``fd_step`` along ``wrt`` (NaN differences 0, infinite ones +-the largest float)."""
        values = super().mapped_rows(x, rows, n_guarded, nan_value, bound, None, offset)
        if wrt is None:
            return values
        h, x = self.fd_step, np.asarray(x, dtype=float)
        points: list[tuple[GaitProgram, np.ndarray]]
        if wrt == "x":
            points = [(self, x + h * e) for e in np.eye(len(x))]
        else:
            base = self.physics_vec
            points = [(self.with_physics(base + h * e), x) for e in np.eye(len(base))]
        steps = [
            GaitProgram.mapped_rows(p, at, rows, n_guarded, nan_value, bound, None, offset)
            for p, at in points
        ]
        with np.errstate(invalid="ignore", over="ignore"):
            jac = np.hstack([(s - values) / h for s in steps])
        return np.hstack([values, np.clip(np.nan_to_num(jac), -LARGEST, LARGEST)])


#: The program type of each kind of derivative.
PROGRAMS: dict[str, type[GaitProgram]] = {"exact": GaitProgram, "fd": FiniteDifferenceProgram}
#: The kinds of derivative, by name.
DERIVATIVES = tuple(PROGRAMS)
