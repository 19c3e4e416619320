"""The gait evaluation equals an independent closed-form implementation of the paper."""

from __future__ import annotations

import pytest
from closed_form_3link import ThreeLink
from closed_form_hzd import ClosedFormGait
from numpy.testing import assert_allclose

from hzdwalk.hzd import GaitEvaluator, ModelSettings, impact_invariant, symmetric_gait
from hzdwalk.robot import ElasticCoupling, PowerLawSpring

KEYS = [
    "cost_of_transport",
    "e_mech_pos",
    "e_mech_neg",
    "e_stat",
    "speed",
    "step_time",
    "step_length",
    "delta0",
    "L1_minus",
]


@pytest.mark.parametrize("k_leg_leg", [0.0, 940.0])
def test_random_gaits_match_closed_form(biped, rng, k_leg_leg):
    couplings = (ElasticCoupling("leg_leg", PowerLawSpring.symmetric(k_leg_leg)),)
    evaluator = GaitEvaluator(biped, ModelSettings(couplings=couplings if k_leg_leg else ()))
    reference = ClosedFormGait(ThreeLink(), k_leg_leg=k_leg_leg)
    checked = 0
    for _ in range(12):
        base = symmetric_gait(biped, rng.uniform(0.12, 0.3), rng.uniform(-0.25, -0.05))
        params = impact_invariant(
            biped, base.free + rng.normal(0, 0.03, base.free.shape), base.theta_minus
        )
        ours = evaluator.evaluate(params)
        if not ours.orbit_exists:
            continue
        theirs = reference.evaluate(params.alpha, params.theta_minus, params.theta_plus)
        for key in KEYS:
            assert_allclose(ours.scalars[key], theirs[key], rtol=1e-7, atol=1e-10, err_msg=key)
        scale = float(abs(theirs["u"]).max())
        assert_allclose(ours.u, theirs["u"], rtol=1e-7, atol=1e-7 * scale)
        checked += 1
    assert checked >= 6
