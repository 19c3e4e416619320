"""The kernel's layout is named once (hzd.kernel_layout) and matches what it returns."""

from __future__ import annotations

from dataclasses import fields

import numpy as np

from hzdwalk.hzd import GaitEvaluator, ModelSettings, symmetric_gait
from hzdwalk.hzd.kernel_layout import ARRAYS, SCALARS, array_index, scalar_pick, value_picks
from hzdwalk.hzd.orbit_program import ConstraintInputs


def test_the_layout_names_every_constraint_input_once():
    named = [*ARRAYS[:-1], *SCALARS]
    assert sorted(named) == sorted(f.name for f in fields(ConstraintInputs))
    assert len(set(named)) == len(named)


def test_the_kernel_returns_the_named_layout(biped):
    from hzdwalk.hzd.gait_program import _kernel_arguments
    from hzdwalk.hzd.orbit_kernel import orbit_duals

    evaluator = GaitEvaluator(biped, ModelSettings(), n_theta=101)
    program = evaluator.program("exact")
    x = symmetric_gait(biped).free_vector()
    out = orbit_duals(
        *_kernel_arguments(program.constants, program._kernel, program.physics, x, None)
    )
    assert len(out) == len(ARRAYS)
    assert out[array_index("scalars")].shape == (len(SCALARS), 1)
    reference = program._numpy_arrays(x[None])
    scalars = out[array_index("scalars")]
    for name in SCALARS:
        _, row, _ = scalar_pick(name)
        np.testing.assert_allclose(scalars[row, 0], getattr(reference, name)[0], rtol=1e-9)
    time = out[array_index("time")]
    (_, _, _), (_, _, _), (a, _, last) = value_picks(101)
    assert a == array_index("time") and last == 100
    np.testing.assert_allclose(time[0, last], reference.time[0, -1], rtol=1e-9)
