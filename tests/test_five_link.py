"""The bundled five-link (kneed) biped RABBIT through every layer, and description errors."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from numpy.testing import assert_allclose

from hzdwalk.hzd import GaitCase, GaitEvaluator, ModelSettings, symmetric_gait
from hzdwalk.robot import NotPlanarBipedError, bundled_urdf_path, load_biped
from hzdwalk.robot.consistency_check import check_consistency
from hzdwalk.robot.description_file import load_description


@pytest.fixture(scope="module")
def rabbit():
    return load_biped("rabbit5")


def test_rabbit_parameters(rabbit):
    assert rabbit.n == 5 and rabbit.description.n_actuated == 4
    assert_allclose(rabbit.total_mass, 32.0)
    assert rabbit.leg_joints == (("hip_1", "knee_1"), ("hip_2", "knee_2"))
    foot = rabbit.frame_position(np.zeros(7), rabbit.foot_frame_ids[0])
    assert_allclose(foot, [0.0, -0.8], atol=1e-12)


def _kinetic_energy(biped, q, dq, h=1e-6):
    """sum 1/2 (m |v_c|^2 + I w^2) with CoM velocities by central differences of positions."""
    model, data = biped.model, biped.model.createData()

    def coms(qs):
        q_full = biped.full_configuration(qs)
        pin.forwardKinematics(model, data, q_full)
        return [data.oMi[j].act(model.inertias[j].lever) for j in range(1, model.njoints)]

    ahead, behind = coms(q + h * dq), coms(q - h * dq)
    energy = 0.0
    for j in range(1, model.njoints):
        inertia = model.inertias[j]
        velocity = (ahead[j - 1] - behind[j - 1]) / (2 * h)
        # absolute angular rate: sum of the rates of the revolute joints above the body
        rate, k = 0.0, j
        while k >= model.getJointId("base_pitch"):
            rate += dq[list(biped.stance_index).index(model.joints[k].idx_v)]
            k = model.parents[k]
        energy += 0.5 * inertia.mass * velocity @ velocity + 0.5 * inertia.inertia[1, 1] * rate**2
    return energy


def test_mass_matrix_against_kinetic_energy(rabbit, rng):
    for _ in range(4):
        q = rng.uniform(-0.6, 0.6, 5)
        M = rabbit.stance_mass_matrix(q)
        n = len(q)
        numeric = np.zeros((n, n))
        for i in range(n):
            for j in range(n):
                e_i, e_j = np.eye(n)[i], np.eye(n)[j]
                numeric[i, j] = (
                    _kinetic_energy(rabbit, q, e_i + e_j)
                    - _kinetic_energy(rabbit, q, e_i)
                    - _kinetic_energy(rabbit, q, e_j)
                )
        assert_allclose(M, numeric, rtol=1e-6, atol=1e-6)


def test_energy_conservation_and_impact_momentum(rabbit):
    report = check_consistency(rabbit, duration=2.0, seed=3)
    assert report.energy_drift < 1e-6
    assert report.impact_momentum_residual < 1e-10 and report.impact_foot_velocity < 1e-10


def test_full_order_simulation_reproduces_the_orbit(rabbit):
    case = GaitCase("rabbit5", rabbit, symmetric_gait(rabbit, 0.25, -0.2), ModelSettings())
    evaluation = case.evaluate()
    assert evaluation.orbit_exists, evaluation.reasons
    run = case.simulate(steps=2, evaluation=evaluation)
    for step in run.steps:
        assert_allclose(step.step_time, evaluation.step_time, rtol=1e-4)
        assert_allclose(step.L1_minus, evaluation.L1_minus, rtol=1e-4)


def test_clearance_and_knee_limits_are_constraints(rabbit):
    evaluator = GaitEvaluator(rabbit)
    straight = evaluator.evaluate(symmetric_gait(rabbit, 0.25, -0.2, swing_knee_bend=0.0))
    assert "mid_step_clearance" in straight.violations()
    hyperextended = evaluator.evaluate(symmetric_gait(rabbit, 0.25, -0.2, swing_knee_bend=-0.3))
    assert "joint_limits" in hyperextended.violations()


def _description_with(tmp_path, old, new):
    text = bundled_urdf_path("rabbit5").with_suffix(".toml").read_text()
    assert old in text
    path = tmp_path / "desc.toml"
    path.write_text(text.replace(old, new))
    return load_description(path)


def test_description_errors(tmp_path, rabbit):
    from hzdwalk.robot import PlanarBiped

    with pytest.raises(NotPlanarBipedError, match="foot_3"):
        PlanarBiped(rabbit.model, _description_with(tmp_path, '"foot_2"]', '"foot_3"]'))
    with pytest.raises(NotPlanarBipedError, match="kne_1"):
        _description_with(tmp_path, '["knee_1", "knee_2"]]', '["kne_1", "knee_2"]]')
    with pytest.raises(NotPlanarBipedError, match="theta"):
        _description_with(tmp_path, "base_pitch = 1.0, ", "")
    with pytest.raises(NotPlanarBipedError, match="knee_3"):
        _description_with(
            tmp_path,
            'actuated_joints = ["hip_1", "knee_1", "hip_2", "knee_2"]',
            'actuated_joints = ["hip_1", "knee_1", "hip_2", "knee_3"]',
        )


def test_non_planar_joint_in_a_kneed_robot(tmp_path):
    text = bundled_urdf_path("rabbit5").read_text()
    head, tail = text.split('<joint name="knee_2"')
    path = tmp_path / "rabbit_roll.urdf"
    path.write_text(
        head + '<joint name="knee_2"' + tail.replace('axis xyz="0 -1 0"', 'axis xyz="1 0 0"', 1)
    )
    (tmp_path / "rabbit_roll.toml").write_text(
        bundled_urdf_path("rabbit5").with_suffix(".toml").read_text()
    )
    with pytest.raises(NotPlanarBipedError, match="knee_2"):
        load_biped(str(path))


def test_cli_optimizes_rabbit_with_clearance(tmp_path):
    import json

    from hzdwalk.biped.cli import main

    out = tmp_path / "rabbit.json"
    assert (
        main(
            [
                "optimize",
                "--robot",
                "rabbit5",
                "--speed",
                "0.8",
                "--out",
                str(out),
                "--n-theta",
                "201",
            ]
        )
        == 0
    )
    data = json.loads(out.read_text())
    constraints = data["metrics"]["constraints"]
    assert constraints["mid_step_clearance"] <= 1e-5 and constraints["joint_limits"] <= 1e-5
    assert data["checks"]["simulation"]["success"]
    assert abs(data["metrics"]["speed"] - 0.8) < 1e-6
