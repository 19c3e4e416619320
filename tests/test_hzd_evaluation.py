"""HZD gait evaluation: Bezier curves, impact invariance, orbit, energies, infeasibility."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from hzdwalk.hzd import (
    BezierBasis,
    GaitEvaluator,
    InvalidGaitError,
    ModelSettings,
    impact_invariant,
    invariance_residual,
    symmetric_gait,
)
from hzdwalk.hzd.quadrature import cumulative_trapezoid, positive_part_integral
from hzdwalk.robot import ElasticCoupling, PowerLawSpring


def test_bezier_derivatives_match_finite_differences(rng):
    s = np.linspace(0.0, 1.0, 51)
    alpha = rng.uniform(-1, 1, (2, 12))
    basis = BezierBasis(11, s)
    h, hs, hss = basis.evaluate(alpha)
    eps = 1e-6
    plus = BezierBasis(11, s + eps).evaluate(alpha)
    minus = BezierBasis(11, s - eps).evaluate(alpha)
    assert_allclose(hs, (plus[0] - minus[0]) / (2 * eps), rtol=1e-6, atol=1e-6)
    assert_allclose(hss, (plus[1] - minus[1]) / (2 * eps), rtol=1e-6, atol=1e-5)
    # end-point properties (Eqs. 46, 47)
    assert_allclose(h[0], alpha[:, 0])
    assert_allclose(h[-1], alpha[:, -1])
    assert_allclose(hs[0], 11 * (alpha[:, 1] - alpha[:, 0]))
    assert_allclose(hs[-1], 11 * (alpha[:, -1] - alpha[:, -2]))


def test_impact_invariance_holds_after_derivation(biped, rng):
    for _ in range(5):
        base = symmetric_gait(biped, rng.uniform(0.12, 0.3), rng.uniform(-0.2, 0.0))
        free = base.free + rng.uniform(-0.05, 0.05, base.free.shape)
        params = impact_invariant(biped, free, base.theta_minus + rng.uniform(-0.02, 0.02))
        position, velocity = invariance_residual(biped, params)
        assert position < 1e-10 and velocity < 1e-10, (position, velocity)
        # and a perturbed alpha_1 is detected
        broken = params.alpha.copy()
        broken[:, 1] += 0.01
        spoiled = type(params)(broken, params.theta_minus, params.theta_plus)
        assert invariance_residual(biped, spoiled)[1] > 1e-3


def test_theta_plus_is_swing_leg_angle(biped):
    params = symmetric_gait(biped, 0.2, -0.1)
    # paper: theta+ = q2- + q3- (absolute angle of the landing leg)
    hip_2_minus, hip_1_minus = params.alpha[1, -1], params.alpha[0, -1]
    pitch_minus = params.theta_minus - hip_1_minus
    assert_allclose(params.theta_plus, hip_2_minus + pitch_minus, atol=1e-14)
    assert_allclose(params.theta_plus, 0.2, atol=1e-12)


def test_quadrature_helpers():
    t = np.linspace(0.0, 2 * np.pi, 2001)
    values = np.sin(t)
    assert_allclose(positive_part_integral(values, t), 2.0, rtol=1e-6)
    assert_allclose(cumulative_trapezoid(values, t)[-1], 0.0, atol=1e-9)
    # a single sign change is integrated exactly for a linear integrand
    line = np.array([-1.0, 3.0])
    assert_allclose(positive_part_integral(line, np.array([0.0, 1.0])), 0.5 * 0.75 * 3.0)


@pytest.fixture(scope="module")
def evaluator(biped):
    return GaitEvaluator(biped)


def test_orbit_is_consistent(biped, evaluator):
    params = symmetric_gait(biped, 0.2, -0.1)
    e = evaluator.evaluate(params)
    assert e.feasible, e.metrics()["reasons"]
    # fixed point of the Poincare map (Eq. 68)
    P = -math.sqrt((e.delta0 * e.L1_minus) ** 2 + 2 * e.V0_minus)
    assert_allclose(P, e.L1_minus, rtol=1e-12)
    # delta0 L1- equals the momentum after the full impact map (feet level at impact)
    impact = biped.impact(e.q[-1], e.dq[-1])
    L1_plus_full = biped.stance_angular_momentum(impact.q_plus, impact.dq_plus)
    assert_allclose(e.L1_plus, L1_plus_full, rtol=1e-9)
    # and the post-impact state is the orbit's start (impact invariance, Eqs. 49-50)
    assert_allclose(impact.q_plus, e.q[0], atol=1e-12)
    assert_allclose(impact.dq_plus, e.dq[0], rtol=1e-7, atol=1e-9)
    # L1 along the orbit equals the momentum computed from the full state
    for k in (0, 100, 400):
        assert_allclose(biped.stance_angular_momentum(e.q[k], e.dq[k]), e.L1[k], rtol=1e-9)
    assert_allclose(e.speed, e.step_length / e.step_time)
    assert e.step_length > 0 and e.step_time > 0 and e.theta_plus > e.theta_minus


def test_torques_and_forces_match_pinocchio_per_sample(biped):
    settings = ModelSettings(
        couplings=(ElasticCoupling("leg_leg", PowerLawSpring.symmetric(940.0)),), damping=8.0
    )
    e = GaitEvaluator(biped, settings).evaluate(symmetric_gait(biped, 0.18, -0.08))
    passive = biped.passive_elements(settings.couplings, settings.damping)
    for k in range(0, 401, 40):
        terms = biped.stance_terms(e.q[k], e.dq[k])
        tau = terms.M @ e.ddq[k] + terms.h
        assert_allclose(tau[-1], 0.0, atol=1e-8, err_msg=f"unactuated row, sample {k}")
        u = tau[:2] - passive.torque(e.q[k, :2], e.dq[k, :2])
        assert_allclose(e.u[k], u, rtol=1e-9, atol=1e-8, err_msg=f"u, sample {k}")
        force = terms.force_matrix @ e.ddq[k] + terms.force_bias
        assert_allclose(e.ground_force[k], force, rtol=1e-9, atol=1e-8)


def test_infeasible_without_forward_lean(biped, evaluator):
    e = evaluator.evaluate(symmetric_gait(biped, 0.2, 0.0))
    assert not e.orbit_exists and not e.feasible
    assert any("potential_end" in r for r in e.reasons)
    assert math.isfinite(e.cost_of_transport)


def test_backward_phase_reported(biped, evaluator):
    params = symmetric_gait(biped, -0.2, -0.1)
    e = evaluator.evaluate(params)
    assert "theta_order" in " ".join(e.reasons)
    assert e.constraints["step_length"] > 0


def test_never_nan_on_random_parameters(biped, evaluator, rng):
    base = symmetric_gait(biped, 0.2, -0.1)
    for _ in range(40):
        free = base.free + rng.normal(0.0, 0.3, base.free.shape)
        try:
            params = impact_invariant(biped, free, base.theta_minus + rng.normal(0, 0.1))
        except InvalidGaitError:
            continue
        e = evaluator.evaluate(params)
        for name, value in e.constraints.items():
            assert math.isfinite(value), name
        for name, value in e.scalars.items():
            assert value is None or math.isfinite(value), name
        assert e.feasible == (e.orbit_exists and not e.violations())
        if not e.orbit_exists:
            assert e.reasons


def test_target_speed_constraint(biped, evaluator):
    params = symmetric_gait(biped, 0.2, -0.1)
    e = evaluator.evaluate(params, target_speed=1.0)
    assert_allclose(e.constraints["speed"], 1.0 - e.speed)
    assert not e.feasible and "speed" in e.violations()


def test_invalid_inputs(biped, evaluator):
    base = symmetric_gait(biped)
    with pytest.raises(InvalidGaitError, match="free"):
        impact_invariant(biped, np.full_like(base.free, np.nan), -0.2)
    with pytest.raises(InvalidGaitError, match="shape"):
        impact_invariant(biped, base.free[:1], -0.2)
    with pytest.raises(InvalidGaitError, match="mu0"):
        ModelSettings(mu0=-1.0)
