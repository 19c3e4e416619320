"""Cost of transport and constraint rows of free gait parameters, with exact derivatives.

A :class:`GaitProgram` maps the optimizer's variables ``x = [alpha_2..alpha_n (row-major),
theta-]`` (through the impact-invariance completion of alpha_0, alpha_1, theta+) and the
physical parameters (springs, damping) to c_T (Eq. 75), the speed and the rows of every
block of :mod:`hzd.constraint_set`, from the program generated from the one definition
:mod:`hzd.orbit_model` by CasADi and compiled (:mod:`hzd.generated_orbit`). Two kinds
of derivatives:

* ``"exact"``: the generated program's own derivatives, exact up to rounding (at the
  kinks: the derivative of the branch taken);
* ``"fd"``: one-sided finite differences of the generated values (the comparison path).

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
from hzdwalk.hzd.kernel_layout import scalar_pick
from hzdwalk.hzd.orbit_constants import ConstraintInputs, OrbitConstants, PhysicsParameters

DERIVATIVES = ("exact", "fd")
#: The largest float: what a guarded infinite derivative becomes.
LARGEST = 1.7976931348623157e308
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


def _stacked(parts: list[ConstraintInputs]) -> ConstraintInputs:
    """One :class:`ConstraintInputs` of several candidates (leading axes concatenated)."""
    return ConstraintInputs(
        **{
            f.name: np.concatenate([getattr(p, f.name) for p in parts])
            for f in fields(ConstraintInputs)
        }
    )


class GaitProgram:
    """c_T, speed and constraint rows of one robot on one grid, with derivatives.

    Args:
        constants: The robot's constant arrays (:meth:`hzd.GaitEvaluator.constants`).
        physics: Springs, damping, c_stat and mu0 of the evaluation.
        derivatives: ``"exact"`` (the generated program, :mod:`hzd.generated_orbit`) or
            ``"fd"`` (numpy program, forward differences).
        fd_step: Finite-difference step on the parameters (``"fd"`` only).

    The generated program is checked against Pinocchio where the evaluator builds it
    (:meth:`hzd.GaitEvaluator.program`).
    """

    def __init__(
        self,
        constants: OrbitConstants,
        physics: PhysicsParameters,
        derivatives: str = "exact",
        fd_step: float = 1e-7,
    ) -> None:
        if derivatives not in DERIVATIVES:
            raise InvalidGaitError("derivatives", derivatives, f"one of {DERIVATIVES}")
        self.constants = constants
        self.physics = physics
        self.physics_vec = physics_vector(physics)
        self.n_couplings = len(constants.spring_weights)
        self.derivatives = derivatives
        self.fd_step = fd_step
        self.n_variables = constants.n_J * (constants.degree - 1) + 1
        self._layouts: dict[bool, list[tuple[str, int]]] = {}
        self._block_slices: dict[bool, list[tuple[str, slice]]] = {}
        self._offsets: dict[float | None, dict[str, np.ndarray]] = {}
        self._affine: dict[Any, AffineRows | None] = {}
        self._compiled: dict[str | None, Any] = {}
        self._sparse: dict[tuple[int, str | None], Any] = {}
        self._gravity: np.ndarray | None = None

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
    def value_rows(self, target_speed: float | None = None) -> AffineRows | None:
        """c_T and the speed (two picks of the program's scalars), the speed row when a
        target is given (``target - speed``), then :meth:`affine_rows`: every value of
        :meth:`flat_values` as one map of the program's call (cached per target); None
        where :meth:`affine_rows` is None."""
        key = ("values", target_speed)
        if key not in self._affine:
            rows = self.affine_rows()
            parts = [AffineRows.value_picks()]
            if target_speed is not None:
                speed = AffineRows.picks([scalar_pick("speed")])
                parts.append(
                    speed.select(np.zeros(1, int), np.array([-1.0]), np.array([target_speed]))
                )
            self._affine[key] = None if rows is None else AffineRows.stacked([*parts, rows])
        return self._affine[key]

    def affine_rows(self) -> AffineRows | None:
        """The rows of every block but the speed as an affine map of the orbit arrays
        (:mod:`hzd.affine_rows`, cached); None for a row the map cannot hold."""
        if "rows" not in self._affine:
            c = self.constants
            self._affine["rows"] = derive_affine_rows(c, self.physics, c.n_J + 1, len(c.s))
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
        from hzdwalk.hzd.generated_orbit import sparse_rows

        orbit = self._generated(wrt)
        key = (id(rows), wrt)
        if key not in self._sparse:  # rows kept in the entry: its id is not reused
            self._sparse[key] = (rows, *sparse_rows(rows, orbit))
        _, on_values, on_tangents = self._sparse[key]
        values, tangents = self._generated_call(np.asarray(x, dtype=float), wrt)
        out = np.empty((rows.n_rows, 1 + orbit.T))
        out[:, 0] = on_values @ values + (rows.offset if offset is None else offset)
        if orbit.T:
            out[:, 1:] = on_tangents @ tangents
        with np.errstate(invalid="ignore", over="ignore"):
            finite = not n_guarded or np.isfinite(out[:n_guarded].sum())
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
        from hzdwalk.hzd.generated_orbit import CompiledOrbit

        if wrt not in self._compiled:
            self._compiled[wrt] = CompiledOrbit(self.constants, wrt)
        return self._compiled[wrt]

    def _generated_call(self, x: np.ndarray, wrt: str | None) -> tuple[np.ndarray, np.ndarray]:
        from hzdwalk.hzd.orbit_model import gravity_vector

        p = self.physics
        if self._gravity is None:
            self._gravity = gravity_vector(self.constants.gravity, float(p.slope))
        return self._generated(wrt)(x, p.springs, p.damping, p.c_stat, self._gravity)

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

    def _generated_inputs(
        self, values: np.ndarray, tangents: np.ndarray | None, wrt: str | None = None
    ) -> tuple[ConstraintInputs, ConstraintInputs | None]:
        """:class:`ConstraintInputs` of the generated program's flat output (tangents NaN
        where the program does not compute them: nothing the rows read)."""
        orbit = self._generated(wrt if tangents is not None else None)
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

    def _flat(self, arrays: ConstraintInputs, target_speed: float | None) -> np.ndarray:
        """(G, 2 + rows): c_T, speed, then the rows of every block."""
        rows = constraint_rows(np, self.constants, self.physics, arrays, target_speed)
        columns = [arrays.cost_of_transport[:, None], arrays.speed[:, None], *rows.values()]
        return np.concatenate(columns, axis=1)

    def _flat_tangents(self, tangents: ConstraintInputs, target_speed: float | None) -> np.ndarray:
        """Derivatives of :meth:`_flat`, shape (directions, 2 + rows).

        Every block is affine in the orbit arrays, so its derivative is the same function
        of the arrays' derivatives less its value at zero.
        """
        c, physics = self.constants, self.physics
        if target_speed not in self._offsets:  # the rows' constant part: their value at zero
            zeros = ConstraintInputs(
                **{f.name: np.zeros_like(getattr(tangents, f.name)[:1]) for f in fields(tangents)}
            )
            self._offsets[target_speed] = constraint_rows(np, c, physics, zeros, target_speed)
        offset = self._offsets[target_speed]
        rows = constraint_rows(np, c, physics, tangents, target_speed)
        columns = [rows[name] - offset[name] for name in rows]
        picks = [tangents.cost_of_transport[:, None], tangents.speed[:, None]]
        return np.concatenate([*picks, *columns], axis=1)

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
    def flat_values(
        self, X: np.ndarray, target_speed: float | None = None, assembled: bool = False
    ) -> np.ndarray:
        """c_T, speed, then the rows of every block (:meth:`layout` order), shape (G, 2 + m).

        The rows come from the program's own call (:meth:`value_rows`); ``assembled``
        builds them in numpy from its arrays instead (the tests' reference).
        """
        X = np.atleast_2d(np.asarray(X, dtype=float))
        with np.errstate(all="ignore"):
            rows = None if assembled else self.value_rows(target_speed)
            if rows is not None:  # one compiled call per candidate, no numpy assembly
                calls = [self.mapped_rows(x, rows, 0, _NO_GUARDS, 0.0)[:, 0] for x in X]
                return np.stack(calls)
            parts = [self._generated_inputs(self._generated_call(x, None)[0], None)[0] for x in X]
            arrays = parts[0] if len(parts) == 1 else _stacked(parts)
            return self._flat(arrays, target_speed)

    def values(self, X: np.ndarray, target_speed: float | None = None) -> ProgramValues:
        """Values of candidate rows X (G, n_var)."""
        return self._split(self.flat_values(X, target_speed), target_speed)

    def flat_jacobian(
        self,
        x: np.ndarray,
        target_speed: float | None = None,
        wrt: str = "x",
        assembled: bool = False,
    ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`flat_values` of one candidate, shape (2 + m,), and its derivatives,
        shape (2 + m, n) (see :meth:`jacobian`; ``assembled`` as in :meth:`flat_values`)."""
        if wrt not in ("x", "physics"):
            raise InvalidGaitError("wrt", wrt, "'x' or 'physics'")
        x = np.asarray(x, dtype=float)
        with np.errstate(all="ignore"):
            compiled = self.derivatives == "exact"
            rows = self.value_rows(target_speed) if compiled and not assembled else None
            if rows is not None:
                out = self.mapped_rows(x, rows, 0, _NO_GUARDS, 0.0, wrt)
                return out[:, 0], out[:, 1:]
            if compiled:
                values, tangents = self._generated_inputs(*self._generated_call(x, wrt), wrt)
                assert tangents is not None
                flat = self._flat(values, target_speed)
                jac = np.ascontiguousarray(self._flat_tangents(tangents, target_speed).T)
            else:
                flat, jac = self._finite_differences(x, target_speed, wrt)
        return flat[0], jac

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

    def _finite_differences(
        self, x: np.ndarray, target_speed: float | None, wrt: str
    ) -> tuple[np.ndarray, np.ndarray]:
        """Forward differences of the generated values: (1, m) and (m, n)."""
        h = self.fd_step
        if wrt == "x":
            out = self.flat_values(np.vstack([x, x + h * np.eye(len(x))]), target_speed)
        else:
            base = self.physics_vec
            steps = [np.zeros_like(base), *(h * np.eye(len(base)))]
            programs = [self.with_physics(base + step) for step in steps]
            out = np.vstack([p.flat_values(x[None], target_speed) for p in programs])
        return out[:1], ((out[1:] - out[0]) / h).T
