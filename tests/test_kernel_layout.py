"""The orbit arrays' layout is named once (hzd.kernel_layout) and the generated program
returns it."""

from __future__ import annotations

from dataclasses import fields

import numpy as np
from reference_orbit import reference_inputs

from hzdwalk.hzd import GaitEvaluator, ModelSettings, symmetric_gait
from hzdwalk.hzd.kernel_layout import ARRAYS, SCALARS, array_index, scalar_pick, value_picks
from hzdwalk.hzd.orbit_constants import ConstraintInputs


def test_the_layout_names_every_constraint_input_once():
    named = [*ARRAYS[:-1], *SCALARS]
    assert sorted(named) == sorted(f.name for f in fields(ConstraintInputs))
    assert len(set(named)) == len(named)


def test_the_generated_program_returns_the_named_layout(biped):
    from hzdwalk.hzd.generated_orbit import ElementLayout

    evaluator = GaitEvaluator(biped, ModelSettings(), n_theta=101)
    program = evaluator.program("exact")
    x = symmetric_gait(biped).free_vector()
    values, _ = program._generated_call(x, None)
    layout = ElementLayout.of(program.constants.n, 101)
    assert len(layout.shapes) == len(ARRAYS) and values.shape == (layout.n_elements,)
    reference = reference_inputs(program.constants, program.physics, x[None])
    for name in SCALARS:
        a, row, sample = scalar_pick(name)
        index = layout.index(np.array([a]), np.array([row]), np.array([sample]))[0]
        np.testing.assert_allclose(values[index], getattr(reference, name)[0], rtol=1e-9)
    assert value_picks() == [scalar_pick("cost_of_transport"), scalar_pick("speed")]
    index = layout.index(np.array([array_index("time")]), np.array([0]), np.array([100]))[0]
    np.testing.assert_allclose(values[index], reference.time[0, -1], rtol=1e-9)
