"""The orbit arrays the rows read, named once: which array and which scalar is where.

The generated program (:mod:`hzd.generated_orbit`) returns :data:`ARRAYS` in this order,
the last one the block of :data:`SCALARS`; the rows' map (:mod:`hzd.affine_rows`)
addresses an element as ``(array, component, sample)`` with ``array`` an index of
:data:`ARRAYS` and, for a scalar, ``component`` its index in :data:`SCALARS`. Every
reader takes positions from here (:func:`array_index`, :func:`scalar_pick`), none restates
them.
"""

from __future__ import annotations

#: The kernel's arrays in return order, with their shapes (T: 1 + seed directions, N:
#: samples, n: stance coordinates): q (n, T, N), time (T, N), ground force (2, T, N),
#: swing foot (2, T, N), its velocity (2, T, N), L1^2 (T, N), momentum gain (T, N),
#: impulse (2, T), scalars (len(SCALARS), T).
ARRAYS = (
    "q",
    "time",
    "ground_force",
    "swing_foot",
    "swing_velocity",
    "L1_squared",
    "momentum_gain",
    "impulse",
    "scalars",
)
#: The rows of the ``scalars`` array.
SCALARS = (
    "span",
    "floquet",
    "V0_minus",
    "delta0",
    "consumed",
    "step_length",
    "cost_of_transport",
    "speed",
    "objective",
)
#: Index of the scalars' array among :data:`ARRAYS`.
SCALARS_ARRAY = ARRAYS.index("scalars")


#: Components of each array along the step (per sample), and of each at one point.
_ALONG = {"q": None, "time": 1, "ground_force": 2, "swing_foot": 2, "swing_velocity": 2}
_ALONG.update({"L1_squared": 1, "momentum_gain": 1})
_POINT = {"impulse": 2, "scalars": len(SCALARS)}
#: Rows of :meth:`hzd.GaitProgram.value_rows` before the blocks: c_T and the speed; with a
#: target the speed row follows at this index.
SPEED_ROW = 2


def array_shapes(n: int, N: int) -> tuple[tuple[int, int], ...]:
    """(components, samples) of each array of :data:`ARRAYS`, in order, for n stance
    coordinates on N samples (an array at one point has one sample)."""
    return tuple(((_ALONG[a] or n), N) if a in _ALONG else (_POINT[a], 1) for a in ARRAYS)


def array_index(name: str) -> int:
    """Position of the array ``name`` among the orbit arrays."""
    return ARRAYS.index(name)


def scalar_pick(name: str) -> tuple[int, int, int]:
    """``(array, component, sample)`` of the scalar ``name`` for an affine map."""
    return (SCALARS_ARRAY, SCALARS.index(name), 0)


def value_picks() -> list[tuple[int, int, int]]:
    """c_T and the speed: the two values before the rows (:meth:`hzd.GaitProgram.flat_values`)."""
    return [scalar_pick("cost_of_transport"), scalar_pick("speed")]
