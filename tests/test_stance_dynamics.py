"""Stance-phase dynamics of the Pinocchio path against the closed-form Lagrangian."""

from __future__ import annotations

import numpy as np
from conftest import random_states
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from hzdwalk.robot import ElasticCoupling, PowerLawSpring


def test_mass_matrix_and_bias_match_closed_form(biped, closed_form, rng):
    for step, (q, dq) in enumerate(random_states(rng, 10)):
        terms = biped.stance_terms(q, dq)
        assert_allclose(
            terms.M,
            closed_form.pinned_mass_matrix(q),
            rtol=1e-10,
            atol=1e-10,
            err_msg=f"stance M, sample {step}",
        )
        assert_allclose(
            terms.h,
            closed_form.pinned_bias(q, dq),
            rtol=1e-10,
            atol=1e-9,
            err_msg=f"stance Q, sample {step}",
        )


def test_mass_matrix_symmetric_positive_definite(biped, rng):
    for q, _ in random_states(rng, 10):
        M = biped.stance_mass_matrix(q)
        assert_allclose(M, M.T, atol=1e-12)
        assert np.linalg.eigvalsh(M)[0] > 1e-3


def test_full_model_matches_closed_form(biped, closed_form, rng):
    for _ in range(8):
        q5, v5 = rng.uniform(-1, 1, 5), rng.uniform(-3, 3, 5)
        assert_allclose(biped.mass_matrix_full(q5), closed_form.free_mass_matrix(q5), atol=1e-10)
        assert_allclose(biped.bias_full(q5, v5), closed_form.free_bias(q5, v5), atol=1e-9)
        for i in (0, 1):
            fid = biped.foot_frame_ids[i]
            assert_allclose(biped.frame_position(q5, fid), closed_form.foot(q5, i), atol=1e-12)
            assert_allclose(
                biped.frame_jacobian(q5, fid),
                closed_form.foot_jacobian(q5, i),
                atol=1e-12,
                err_msg=f"foot {i + 1} Jacobian",
            )


def test_pinned_kinematics(biped, closed_form, rng):
    for q, dq in random_states(rng, 6):
        q5, v5 = closed_form.pinned_full_state(q, dq)
        assert_allclose(biped.full_configuration(q), q5, atol=1e-12)
        assert_allclose(biped.full_velocity(q, dq), v5, atol=1e-12)
        terms = biped.stance_terms(q, dq)
        assert_allclose(terms.com, closed_form.com(q5), atol=1e-12)
        assert_allclose(terms.foot_2, closed_form.foot(q5, 1), atol=1e-12)
        assert_allclose(terms.foot_2_velocity, closed_form.foot_jacobian(q5, 1) @ v5, atol=1e-12)


def test_angular_momentum_about_stance_foot(biped, closed_form, rng):
    for q, dq in random_states(rng, 6):
        q5, v5 = closed_form.pinned_full_state(q, dq)
        expected = closed_form.angular_momentum(q5, v5, np.zeros(2))
        assert_allclose(biped.stance_angular_momentum(q, dq), expected, rtol=1e-10)
        assert_allclose(biped.angular_momentum(q5, v5, (0.0, 0.0)), expected, rtol=1e-10)
        # L1 is the momentum conjugate to theta: last row of the transformed mass matrix
        Mt = biped.tilde_mass_matrix(q)
        assert_allclose((Mt @ (biped.description.H @ dq))[-1], expected, rtol=1e-10)


def test_ground_force_is_newton_on_the_com(biped, closed_form, rng):
    """F1 = m (c_ddot + g e_z): CoM acceleration by finite differences of the closed form."""
    m, g = closed_form.m, closed_form.g
    for step, (q, dq) in enumerate(random_states(rng, 5)):
        u = rng.uniform(-50, 50, 2)
        ddq = biped.stance_accelerations(q, dq, u)
        force = biped.ground_force(q, dq, ddq)
        h = 1e-4
        coms = []
        for t in (-h, 0.0, h):
            qt = q + dq * t + 0.5 * ddq * t**2
            coms.append(closed_form.com(closed_form.pinned_full_state(qt, dq)[0]))
        com_acc = (coms[0] - 2 * coms[1] + coms[2]) / h**2
        expected = m * com_acc + np.array([0.0, m * g])
        assert_allclose(force, expected, rtol=1e-5, atol=1e-3, err_msg=f"F1, sample {step}")


def test_forward_dynamics_matches_closed_form(biped, closed_form, rng):
    for q, dq in random_states(rng, 5):
        u = rng.uniform(-80, 80, 2)
        expected = np.linalg.solve(
            closed_form.pinned_mass_matrix(q),
            np.append(u, 0.0) - closed_form.pinned_bias(q, dq),
        )
        assert_allclose(biped.stance_accelerations(q, dq, u), expected, rtol=1e-9, atol=1e-9)


def test_energy_conserved_unactuated_with_springs(biped):
    """Kinetic + gravity + spring energy over 2 s of unactuated, undamped stance motion."""
    passive = biped.passive_elements(
        [
            ElasticCoupling("leg_leg", PowerLawSpring.symmetric(940.0)),
            ElasticCoupling("trunk_leg", PowerLawSpring(120.0, 60.0, 1.5, 2.0, 0.2784)),
        ]
    )

    def rhs(_t, x):
        q, dq = x[:3], x[3:]
        return np.concatenate(
            [dq, biped.stance_accelerations(q, dq, passive.torque(q[:2], dq[:2]))]
        )

    def energy(x):
        q, dq = x[:3], x[3:]
        terms = biped.stance_terms(q, dq)
        kinetic = 0.5 * dq @ terms.M @ dq
        return (
            kinetic
            + biped.total_mass * biped.gravity * terms.com[1]
            + passive.spring_energy(q[:2])
        )

    x0 = np.array([0.25, -0.3, 0.05, 0.4, -1.2, 0.3])
    sol = solve_ivp(
        rhs,
        (0.0, 2.0),
        x0,
        method="DOP853",
        rtol=1e-11,
        atol=1e-11,
        dense_output=False,
        t_eval=np.linspace(0, 2.0, 21),
    )
    assert sol.success
    energies = np.array([energy(x) for x in sol.y.T])
    scale = np.max(np.abs(energies - energies.min())) + abs(energies[0])
    drift = np.max(np.abs(energies - energies[0])) / scale
    assert drift < 1e-6, f"relative energy drift {drift:.2e} over 2 s"
    # the motion is not trivial: the legs swing through a sizeable range
    assert np.ptp(sol.y[1]) > 0.3
