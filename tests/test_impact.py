"""Impact map (Eqs. 18-31) against the closed-form free model and conservation laws."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_allclose


def _touchdown_state(rng):
    """A pre-impact state with both feet on the ground (symmetric legs), moving forward."""
    half = rng.uniform(0.15, 0.35)
    pitch = rng.uniform(-0.3, 0.2)
    q = np.array([-half - pitch, half - pitch, pitch])  # a1 = -half, a2 = +half
    dq = np.array([rng.uniform(-2, 0), rng.uniform(-2, 2), rng.uniform(-1, 1)])
    return q, dq


def test_impact_matches_closed_form(biped, closed_form, rng):
    for step in range(6):
        q, dq = _touchdown_state(rng)
        q5, v5 = closed_form.pinned_full_state(q, dq)
        M, J2 = closed_form.free_mass_matrix(q5), closed_form.foot_jacobian(q5, 1)
        K = np.block([[M, -J2.T], [J2, np.zeros((2, 2))]])
        solution = np.linalg.solve(K, np.concatenate([M @ v5, np.zeros(2)]))
        result = biped.impact(q, dq)
        assert_allclose(result.v_full_plus, solution[:5], atol=1e-10, err_msg=f"v+, step {step}")
        assert_allclose(result.impulse, solution[5:], atol=1e-9, err_msg=f"F2 hat, step {step}")
        # relabeling (Eq. 28/29): hips swap, pitch stays
        assert_allclose(result.q_plus, q[[1, 0, 2]])
        assert_allclose(result.dq_plus, solution[[4, 3, 2]], atol=1e-10)


def test_swing_foot_at_rest_and_momentum_about_it_conserved(biped, closed_form, rng):
    for step in range(6):
        q, dq = _touchdown_state(rng)
        q5, v5 = closed_form.pinned_full_state(q, dq)
        result = biped.impact(q, dq)
        foot_2 = closed_form.foot(q5, 1)
        assert_allclose(
            closed_form.foot_jacobian(q5, 1) @ result.v_full_plus,
            0.0,
            atol=1e-10,
            err_msg=f"Eq. 21: foot 2 at rest after impact, step {step}",
        )
        before = closed_form.angular_momentum(q5, v5, foot_2)
        after = closed_form.angular_momentum(q5, result.v_full_plus, foot_2)
        assert_allclose(after, before, rtol=1e-10, err_msg=f"Eq. 30, step {step}")


def test_eq31_angular_momentum_map(biped, rng):
    """L1+ = L1- - r2x m d(r_com_z)/dt with the new stance foot (old foot 2) on the ground."""
    for _ in range(5):
        q, dq = _touchdown_state(rng)
        terms = biped.stance_terms(q, dq)
        assert abs(terms.foot_2[1]) < 1e-12
        L_minus = biped.stance_angular_momentum(q, dq)
        result = biped.impact(q, dq)
        L_plus = biped.stance_angular_momentum(result.q_plus, result.dq_plus)
        expected = L_minus - terms.foot_2[0] * biped.total_mass * terms.com_velocity[1]
        assert_allclose(L_plus, expected, rtol=1e-10)


def test_impact_maps_are_linear(biped, rng):
    q, dq = _touchdown_state(rng)
    result = biped.impact(q, dq)
    assert_allclose(result.velocity_map @ dq, result.dq_plus)
    assert_allclose(result.impulse_map @ dq, result.impulse)
    doubled = biped.impact(q, 2 * dq)
    assert_allclose(doubled.impulse, 2 * result.impulse, rtol=1e-12)
