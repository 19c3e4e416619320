"""The running step's one definition against Pinocchio's free-floating dynamics."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from test_flight_phase import _free_floating

from hzdwalk.hzd import GaitEvaluator
from hzdwalk.hzd.flight_phase import bezier_joint_path
from hzdwalk.hzd.running_program import RunningGrid, RunningProgram
from hzdwalk.optim.run_settings import cached_biped

GRID = RunningGrid(stance_samples=21, flight_samples=21, stance_degree=5, flight_degree=5)


@pytest.fixture(scope="module")
def step():
    """rabbit5's program on a small grid at a seeded step about the standing pose."""
    biped = cached_biped("rabbit5")
    evaluator = GaitEvaluator(biped, n_theta=GRID.stance_samples, degree=GRID.stance_degree)
    program = RunningProgram(evaluator.constants(), GRID)
    rng = np.random.default_rng(3)
    standing = biped.standing_pose()
    n_J, theta = program.c.n_J, biped.theta(standing)
    alpha = standing[:n_J, None] + rng.normal(0.0, 0.1, (n_J, GRID.stance_degree + 1))
    beta = standing[:n_J, None] + rng.normal(0.0, 0.2, (n_J, GRID.flight_degree - 2))
    x = program.layout.join(alpha, theta + 0.2, theta - 0.2, -25.0, beta, 0.12)
    p = program.parameters(np.zeros((0, 5)), 0.0, 0.5, 0.6, 1.0)
    return biped, program, program.evaluate(x, p)


def _reference(biped, values):
    """Pinocchio's flight from the program's takeoff state on the program's joint path."""
    q_to, dq_to = values["stance_q"][-1], values["stance_dq"][-1]
    q0, v0 = biped.full_configuration(q_to), biped.full_velocity(q_to, dq_to)
    times = values["flight_time_samples"]
    path = bezier_joint_path(values["beta"], float(times[-1]))
    return path, _free_floating(biped, q0, v0, path, times)


def test_flight_matches_pinocchio_free_floating(step):
    biped, program, values = step
    _, states = _reference(biped, values)
    feet = biped.foot_frame_ids
    pitch = np.array([q[biped.pitch_index] for q, _ in states])
    foot_1 = np.array([biped.frame_position(q, feet[0]) for q, _ in states])
    foot_2 = np.array([biped.frame_position(q, feet[1]) for q, _ in states])
    assert np.ptp(pitch) > 0.05  # the robot turns in flight: the check is not trivial
    # the program's pitch is Simpson's rule of the closed-form rate on 20 intervals of 6 ms
    # (measured 1.1e-7 rad); the closed form itself is checked to 1e-8 in test_flight_phase
    assert_allclose(values["flight_q"][:, program.c.n_J], pitch, atol=3e-7)
    assert_allclose(values["flight_foot_1"], foot_1, atol=3e-7)
    assert_allclose(values["flight_foot_2"], foot_2, atol=3e-7)


def test_flight_torques_and_touchdown_match_pinocchio(step):
    biped, _, values = step
    path, states = _reference(biped, values)
    base = [biped.base_x_index, biped.base_z_index, biped.pitch_index]
    J = biped.actuated_index
    for k in (0, 7, len(states) - 1):
        q, v = states[k]
        M, h = biped.mass_matrix_full(q), biped.bias_full(q, v)
        a = np.zeros(len(v))
        a[J] = path(float(values["flight_time_samples"][k]))[2]
        a[base] = np.linalg.solve(M[np.ix_(base, base)], -h[base] - M[np.ix_(base, J)] @ a[J])
        torque = M @ a + h  # no springs, no damping: the motors' torque
        assert_allclose(torque[base], 0.0, atol=1e-9)
        assert_allclose(values["flight_u"][k], torque[J], rtol=1e-6, atol=1e-6)
        assert values["flight_ddq_u"][k] == pytest.approx(a[biped.pitch_index], rel=1e-6, abs=1e-6)
    impact = biped.touchdown_impact(*states[-1])
    assert_allclose(values["dq_plus"], impact.dq_plus, rtol=1e-6, atol=1e-6)
    assert_allclose(values["impulse"], impact.impulse, rtol=1e-6, atol=1e-6)


def test_flight_torques_with_a_spring_are_the_motors_share():
    """With a leg-leg spring and damping, u = (free-floating torque) - spring - damper,
    the spring by the robot's own passive elements (Pinocchio path)."""
    from hzdwalk.hzd import ModelSettings
    from hzdwalk.optim import get_topology

    biped = cached_biped("rabbit5")
    couplings = get_topology("lin-ll").couplings(np.array([120.0]))
    settings = ModelSettings(couplings=couplings, damping=0.7)
    evaluator = GaitEvaluator(biped, settings, GRID.stance_samples, GRID.stance_degree)
    program = RunningProgram(evaluator.constants(), GRID)
    rng = np.random.default_rng(5)
    standing, n_J = biped.standing_pose(), program.c.n_J
    theta = biped.theta(standing)
    alpha = standing[:n_J, None] + rng.normal(0.0, 0.1, (n_J, GRID.stance_degree + 1))
    beta = standing[:n_J, None] + rng.normal(0.0, 0.2, (n_J, GRID.flight_degree - 2))
    x = program.layout.join(alpha, theta + 0.2, theta - 0.2, -25.0, beta, 0.1)
    springs = evaluator.physics().springs
    values = program.evaluate(x, program.parameters(springs, 0.7, 0.5, 0.6, 1.0))
    path, states = _reference(biped, values)
    passive = biped.passive_elements(couplings, 0.7)
    base, J = [biped.base_x_index, biped.base_z_index, biped.pitch_index], biped.actuated_index
    for k in (3, 12):
        q, v = states[k]
        M, h = biped.mass_matrix_full(q), biped.bias_full(q, v)
        a = np.zeros(len(v))
        a[J] = path(float(values["flight_time_samples"][k]))[2]
        a[base] = np.linalg.solve(M[np.ix_(base, base)], -h[base] - M[np.ix_(base, J)] @ a[J])
        motor = (M @ a + h)[J] - passive.torque(q[J], v[J])
        assert np.abs(passive.torque(q[J], v[J])).max() > 1.0  # the spring acts
        assert_allclose(values["flight_u"][k], motor, rtol=1e-6, atol=1e-5)
