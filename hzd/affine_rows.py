"""The constraint rows as a sparse affine map of the orbit arrays.

Every block of :func:`hzd.constraint_set.constraint_rows` but the speed is affine in the
orbit arrays, and each row reads one sample of each array component it uses (a force
component at one phase sample, the impulse, a scalar). So the rows are

    row_r = offset_r + sum_e coefficient_e * array[source_e][component_e, t, sample_e]

for every dual t (t = 0 the value, t >= 1 the derivative directions; the
offset enters the value only). :func:`derive_affine_rows` reads this map off
``constraint_rows`` itself, from two probes per array component (ones, and the sample
number), and checks it on random arrays, so the rows stay defined once;
:meth:`hzd.gait_program.GaitProgram.mapped_rows` applies it to the generated program's
arrays as two sparse products, which spares the optimizer the numpy assembly of the rows and
their Jacobian.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hzdwalk.hzd.constraint_set import constraint_rows
from hzdwalk.hzd.kernel_layout import ARRAYS, SCALARS, array_shapes, value_picks
from hzdwalk.hzd.orbit_constants import ConstraintInputs, OrbitConstants, PhysicsParameters

#: Relative agreement of the derived map with ``constraint_rows`` on random arrays.
MAP_TOLERANCE = 1e-12


def kernel_inputs(out: tuple[np.ndarray, ...]) -> ConstraintInputs:
    """The kernel's orbit arrays as :class:`ConstraintInputs` of its T duals (value, then
    the directions): its layout (..., T, N) becomes (T, N, ...) (names from
    :mod:`hzd.kernel_layout`)."""
    arrays = dict(zip(ARRAYS, out, strict=True))
    for name in ("q", "ground_force", "swing_foot", "swing_velocity"):
        arrays[name] = arrays[name].transpose(1, 2, 0)
    arrays["impulse"] = arrays["impulse"].T
    scalars = arrays.pop("scalars").T
    named = {name: scalars[:, index] for index, name in enumerate(SCALARS)}
    return ConstraintInputs(**arrays, **named)


def _kernel_layout(arrays: list[np.ndarray]) -> tuple[np.ndarray, ...]:
    """(A, T, B) arrays in the shapes :func:`kernel_inputs` reads (time, L1^2 and the gain
    without their component axis, the impulse and the scalars without their sample axis)."""
    squeezed = {"time": 0, "L1_squared": 0, "momentum_gain": 0}  # (1, T, N) -> (T, N)
    pointwise = {"impulse", "scalars"}  # (k, T, 1) -> (k, T)
    return tuple(
        a[squeezed[name]] if name in squeezed else a[..., 0] if name in pointwise else a
        for name, a in zip(ARRAYS, arrays, strict=True)
    )


@dataclass(frozen=True)
class AffineRows:
    """Rows affine in the orbit arrays, in compressed sparse-row form.

    Attributes:
        pointer: Row r's entries are ``pointer[r]:pointer[r + 1]``, shape (m + 1,).
        source: Array index (:data:`hzd.kernel_layout.ARRAYS`) per entry.
        component: Component of that array per entry.
        sample: Phase sample (0 for the impulse and the scalars) per entry.
        coefficient: Per entry.
        offset: Constant part of each row, shape (m,).
    """

    pointer: np.ndarray
    source: np.ndarray
    component: np.ndarray
    sample: np.ndarray
    coefficient: np.ndarray
    offset: np.ndarray

    @property
    def n_rows(self) -> int:
        """Number of rows m."""
        return len(self.offset)

    def select(self, rows: np.ndarray, scale: np.ndarray, shift: np.ndarray) -> AffineRows:
        """Rows ``scale * row[rows] + shift`` (a row index of -1 gives the row ``shift``)."""
        rows = np.asarray(rows, dtype=np.int64)
        counts = np.where(rows >= 0, np.diff(self.pointer)[np.maximum(rows, 0)], 0)
        pointer = np.zeros(len(rows) + 1, dtype=np.int64)
        np.cumsum(counts, out=pointer[1:])
        starts = np.repeat(self.pointer[np.maximum(rows, 0)], counts)
        within = np.arange(pointer[-1]) - np.repeat(pointer[:-1], counts)
        entries = starts + within
        scale = np.broadcast_to(np.asarray(scale, dtype=float), rows.shape)
        offset = np.where(rows >= 0, self.offset[np.maximum(rows, 0)], 0.0) * scale + shift
        return AffineRows(
            pointer,
            self.source[entries],
            self.component[entries],
            self.sample[entries],
            self.coefficient[entries] * np.repeat(scale, counts),
            offset,
        )

    @classmethod
    def value_picks(cls) -> AffineRows:
        """Rows of c_T and the speed (:func:`hzd.kernel_layout.value_picks`)."""
        return cls.picks(value_picks())

    @classmethod
    def picks(cls, entries: list[tuple[int, int, int]]) -> AffineRows:
        """Rows that each read one array element ``(source, component, sample)``."""
        table = np.array(entries, dtype=np.int64).reshape(-1, 3)
        m = len(table)
        pointer = np.arange(m + 1, dtype=np.int64)
        return cls(pointer, table[:, 0], table[:, 1], table[:, 2], np.ones(m), np.zeros(m))

    @classmethod
    def stacked(cls, parts: list[AffineRows]) -> AffineRows:
        """The rows of ``parts`` one after the other."""
        starts = np.cumsum([0] + [p.pointer[-1] for p in parts])
        pointer = np.concatenate(
            [[0]] + [p.pointer[1:] + start for p, start in zip(parts, starts, strict=False)]
        )
        source, component, sample, coefficient, offset = (
            np.concatenate([getattr(p, name) for p in parts])
            for name in ("source", "component", "sample", "coefficient", "offset")
        )
        return cls(pointer.astype(np.int64), source, component, sample, coefficient, offset)

    def apply(self, arrays: list[np.ndarray]) -> np.ndarray:
        """The rows of (A, T, B) arrays, shape (m, T) (numpy: the map's own check;
        the optimizer's path is :meth:`hzd.gait_program.GaitProgram.mapped_rows`)."""
        T = arrays[0].shape[1]
        out = np.zeros((self.n_rows, T))
        out[:, 0] = self.offset
        row = np.repeat(np.arange(self.n_rows), np.diff(self.pointer))
        for a, array in enumerate(arrays):
            mine = self.source == a
            picked = array[self.component[mine], :, self.sample[mine]]  # (entries, T)
            np.add.at(out, row[mine], self.coefficient[mine, None] * picked)
        return out


def _rows(c: OrbitConstants, physics: PhysicsParameters, arrays: list[np.ndarray]) -> np.ndarray:
    """``constraint_rows`` (no speed block) of (A, T, B) arrays, shape (T, m)."""
    inputs: ConstraintInputs = kernel_inputs(_kernel_layout(arrays))
    rows = constraint_rows(np, c, physics, inputs, None)
    return np.concatenate(list(rows.values()), axis=1)


def derive_affine_rows(
    c: OrbitConstants, physics: PhysicsParameters, n: int, N: int, seed: int = 0
) -> AffineRows | None:
    """The map of ``constraint_rows`` (without the speed block), or None when a row is
    not of the form (one sample per array component) the map can hold.

    Args:
        c: Constants of the robot and grid.
        physics: The evaluation's settings (mu0 enters the stiction rows).
        n: Coordinates (the first array's components); N: phase samples.
        seed: Seed of the random arrays of the check.
    """
    shapes = array_shapes(n, N)
    components = [(a, i) for a, (A, _) in enumerate(shapes) for i in range(A)]
    P = 2 * len(components)

    def probes(fill: list[tuple[int, int, int, np.ndarray]], T: int) -> list[np.ndarray]:
        arrays = [np.zeros((A, T, B)) for A, B in shapes]
        for a, i, t, value in fill:
            arrays[a][i, t, :] = value
        return arrays

    with np.errstate(all="ignore"):
        offset = _rows(c, physics, probes([], 1))[0]
        fill = []
        for p, (a, i) in enumerate(components):
            B = shapes[a][1]
            fill += [(a, i, 2 * p, np.ones(B)), (a, i, 2 * p + 1, np.arange(1.0, B + 1.0))]
        response = _rows(c, physics, probes(fill, P)) - offset  # (P, m)
    ones, numbered = response[0::2], response[1::2]  # (components, m)
    used = ones != 0.0
    sample = np.zeros_like(ones)
    sample[used] = numbered[used] / ones[used] - 1.0
    whole = np.rint(sample)
    limits = np.array([shapes[a][1] for a, _ in components])[:, None]
    if np.any(used & ((np.abs(sample - whole) > 1e-9) | (whole < 0) | (whole >= limits))):
        return None
    comp, row = np.nonzero(used)  # entries: for each component the rows it enters
    order = np.lexsort((comp, row))
    comp, row = comp[order], row[order]
    m = len(offset)
    pointer = np.zeros(m + 1, dtype=np.int64)
    np.cumsum(np.bincount(row, minlength=m), out=pointer[1:])
    table = np.array(components, dtype=np.int64)
    rows = AffineRows(
        pointer,
        table[comp, 0],
        table[comp, 1],
        whole[comp, row].astype(np.int64),
        ones[comp, row],
        offset,
    )
    # the check: random arrays through the map and through constraint_rows
    rng = np.random.default_rng(seed)
    arrays = [rng.normal(size=(A, 3, B)) for A, B in shapes]
    with np.errstate(all="ignore"):
        expected = _rows(c, physics, arrays).T
    derived = rows.apply(arrays)
    derived[:, 1:] += offset[:, None]  # constraint_rows adds the offset to every dual
    scale = 1.0 + np.abs(expected).max(initial=0.0)
    if not np.all(np.abs(derived - expected) <= MAP_TOLERANCE * scale):
        return None
    return rows
