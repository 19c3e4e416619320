"""The full-order closed-loop simulation reproduces the HZD orbit, its stability and energy."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from hzdwalk.hzd import BezierBasis, GaitCase, ModelSettings, symmetric_gait
from hzdwalk.hzd.full_order_simulation import KD, KP, ClosedLoopBiped
from hzdwalk.robot import ElasticCoupling, PowerLawSpring

LEG_SPRING = (ElasticCoupling("leg_leg", PowerLawSpring.symmetric(600.0)),)
TRUNK_SPRINGS = (ElasticCoupling("trunk_leg", PowerLawSpring(200.0, 120.0, 1.0, 1.5, 0.05)),)
CASES = {
    "slow, no spring": (0.15, -0.06, ModelSettings()),
    "medium, leg-leg spring": (0.2, -0.1, ModelSettings(couplings=LEG_SPRING)),
    "fast, trunk-leg springs and damping": (
        0.24,
        -0.14,
        ModelSettings(couplings=TRUNK_SPRINGS, damping=8.0, mu0=1.0),
    ),
}


@pytest.fixture(scope="module", params=list(CASES))
def case_and_run(request, biped):
    half, lean, settings = CASES[request.param]
    case = GaitCase("bauer2015", biped, symmetric_gait(biped, half, lean), settings)
    evaluation = case.evaluate()
    assert evaluation.orbit_exists, evaluation.reasons
    run = case.simulate(steps=2, evaluation=evaluation, samples_per_step=2001)
    return request.param, case, evaluation, run


def test_orbit_reproduced(case_and_run):
    name, _, e, run = case_and_run
    assert run.reason == "", run.reason
    for step in run.steps:
        assert_allclose(step.step_time, e.step_time, rtol=1e-4, err_msg=f"{name}: step time")
        assert_allclose(step.L1_minus, e.L1_minus, rtol=1e-4, err_msg=f"{name}: L1-*")
        assert_allclose(step.step_length, e.step_length, rtol=1e-6, err_msg=f"{name}: step length")
        assert step.max_output_error < 1e-6, f"{name}: output left the manifold"


def test_energies_from_simulated_torques(case_and_run, biped):
    """c_T and the specific energies recomputed from the simulated u, dq and states."""
    name, case, e, run = case_and_run
    step = run.steps[0]
    distance = biped.total_mass * biped.gravity * step.step_length
    assert_allclose(step.energy / distance, e.cost_of_transport, rtol=1e-3, err_msg=name)
    assert_allclose(step.mechanical_positive / distance, e.e_mech_pos, rtol=1e-3, err_msg=name)
    assert_allclose(
        step.mechanical_negative / distance, e.e_mech_neg, rtol=1e-3, atol=1e-6, err_msg=name
    )
    assert_allclose(step.static / distance, e.e_stat, rtol=1e-3, err_msg=name)
    # impact loss from the simulated pre-impact state and the impact map
    states = run.states[0]
    n = biped.n
    q_minus, dq_minus = states[-1, :n], states[-1, n:]
    impact = biped.impact(q_minus, dq_minus)
    kinetic = [
        0.5 * v @ biped.stance_mass_matrix(q) @ v
        for q, v in ((q_minus, dq_minus), (impact.q_plus, impact.dq_plus))
    ]
    assert_allclose((kinetic[0] - kinetic[1]) / distance, e.e_imp, rtol=1e-3, err_msg=name)
    passive = biped.passive_elements(case.settings.couplings, case.settings.damping)
    elastic = passive.spring_energy(states[:, : n - 1])
    assert_allclose(np.ptp(elastic) / distance, e.e_ela, rtol=1e-3, atol=1e-9, err_msg=name)


def test_perturbation_decays_at_the_floquet_rate(case_and_run):
    name, case, e, _ = case_and_run
    run = case.simulate(steps=4, perturbation=0.01, evaluation=e)
    assert run.reason == "", run.reason
    errors = np.array([s.L1_minus - e.L1_minus for s in run.steps])
    ratios = errors[1:] / errors[:-1]
    assert_allclose(ratios, e.floquet_multiplier, rtol=0.02, err_msg=f"{name}: per-step ratio")


def test_contact_violation_is_reported(biped):
    """A fast gait with mu0 = 0.2 slips: the simulation names the violated condition."""
    case = GaitCase("bauer2015", biped, symmetric_gait(biped, 0.2, -0.1), ModelSettings(mu0=0.2))
    evaluation = case.evaluate()
    assert "stiction_stance" in evaluation.violations()
    run = case.simulate(steps=1, evaluation=evaluation)
    assert "stiction_stance" in run.steps[0].violations and not run.success


def test_too_slow_start_stops(biped):
    """Starting far below the orbit's momentum, the robot falls back: reported, not raised."""
    case = GaitCase("bauer2015", biped, symmetric_gait(biped, 0.2, -0.1), ModelSettings())
    run = case.simulate(steps=2, perturbation=-0.8)
    assert not run.success and "dtheta/dt reached 0" in run.reason


@pytest.mark.parametrize("name", list(CASES))
def test_controller_obeys_the_output_dynamics_and_the_equations_of_motion(name, biped):
    """At random states (seeded): y'' = -K_D y' - K_P y (Eq. 55) and M ddq + Q = B (u + tau_p)
    (Eq. 1 from Pinocchio's stance terms), and the batch of all states equals one at a time."""
    half, lean, settings = CASES[name]
    params = symmetric_gait(biped, half, lean)
    loop = ClosedLoopBiped(biped, params, settings)
    rng = np.random.default_rng(7)
    Q = rng.uniform(-0.4, 0.4, (6, biped.n))
    dQ = rng.uniform(-2.0, 2.0, (6, biped.n))
    terms = [biped.stance_terms(q, dq) for q, dq in zip(Q, dQ, strict=True)]
    M, h = np.array([t.M for t in terms]), np.array([t.h for t in terms])
    u, ddq = loop.accelerations(Q, dQ, M, h)
    n_J = loop.n_J
    # the controller's Bezier reference is the evaluation's basis (Eqs. 45-47) in theta
    span = params.theta_minus - params.theta_plus
    s = (Q @ loop.c_theta - params.theta_plus) / span
    for mine, basis, power in zip(
        loop.reference(Q @ loop.c_theta),
        BezierBasis(params.degree, s).evaluate(params.alpha),
        (0, 1, 2),
        strict=True,
    ):
        assert_allclose(mine, basis / span**power, rtol=1e-12, atol=1e-12, err_msg=f"{name}: h")
    for k, (q, dq) in enumerate(zip(Q, dQ, strict=True)):
        M_k, h_k = biped.stance_dynamics(q, dq)
        assert_allclose(M_k, M[k], rtol=1e-14, atol=1e-12, err_msg=f"{name}: M at state {k}")
        assert_allclose(h_k, h[k], rtol=1e-14, atol=1e-12, err_msg=f"{name}: Q at state {k}")
        u_k, ddq_k, _ = loop.control(q, dq)
        assert_allclose(u_k, u[k], rtol=1e-12, atol=1e-9, err_msg=f"{name}: batch u, {k}")
        assert_allclose(ddq_k, ddq[k], rtol=1e-12, atol=1e-9, err_msg=f"{name}: batch ddq, {k}")
        tau_p = loop.passive.torque(q[:n_J], dq[:n_J])
        assert_allclose(
            M[k] @ ddq[k] + h[k], biped.B @ (u[k] + tau_p), atol=1e-8, err_msg=f"{name}: Eq. 1"
        )
        theta, theta_dot = loop.c_theta @ q, loop.c_theta @ dq
        h0, h1, h2 = loop.reference(theta)
        y, y_dot = h0 - q[:n_J], h1 * theta_dot - dq[:n_J]
        y_ddot = h2 * theta_dot**2 + h1 * (loop.c_theta @ ddq[k]) - ddq[k][:n_J]
        assert_allclose(y_ddot, -KD * y_dot - KP * y, atol=1e-8, err_msg=f"{name}: Eq. 55, {k}")


def test_every_contact_condition_holds_within_the_same_tolerance():
    """A normal force that touches zero between samples (-1.7e-4 N, as an optimized gait's
    active unilateral row does at 2 m/s with c_stat x 10) is within the contact tolerance,
    as a friction ratio just past mu0 is; a lift-off or slip beyond it is reported."""
    from hzdwalk.hzd.full_order_simulation import contact_violations

    tol_f, tol_i, mu0 = 0.785, 0.08, 0.6  # 1e-3 m g and 1e-3 m x 1 m/s for 80 kg
    force = np.array([[10.0, 800.0], [0.0, -1.7e-4], [-300.0, 500.0]])
    impulse = np.array([-36.7, 80.2])
    assert contact_violations(force, impulse, mu0, tol_f, tol_i) == []
    lifted = force.copy()
    lifted[1, 1] = -1.0
    assert contact_violations(lifted, impulse, mu0, tol_f, tol_i) == ["unilateral_stance"]
    slipping = force.copy()
    slipping[2, 0] = -302.0  # |F_x| - mu0 F_z = 2 N
    assert contact_violations(slipping, impulse, mu0, tol_f, tol_i) == ["stiction_stance"]
    assert contact_violations(force, np.array([0.0, -0.1]), mu0, tol_f, tol_i) == [
        "unilateral_impact"
    ]
    assert contact_violations(force, np.array([-50.0, 80.0]), mu0, tol_f, tol_i) == [
        "stiction_impact"
    ]
