"""Robots whose zero pose is not standing (legs up along +z, as some toolchains draw RABBIT):
the standing pose is found from the kinematics, and the guess, the bounds and theta start
from it (robot.standing_pose). Before, such a walker ended "no feasible gait found"."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from hzdwalk.hzd import GaitEvaluator, GaitParameters, ModelSettings, symmetric_gait
from hzdwalk.hzd.gait_verification import verified
from hzdwalk.optim.gait_optimizer import OptimizerOptions, optimize_gait
from hzdwalk.robot import bundled_urdf_path, load_biped


def legs_up(text: str) -> str:
    """Every link origin below its joint moved above it: the legs point up at q = 0."""
    return text.replace('xyz="0 0 -', 'xyz="0 0 ')


def _write(tmp_path, name: str, with_description: bool = False) -> str:
    source = bundled_urdf_path(name)
    path = tmp_path / f"{name}_up.urdf"
    path.write_text(legs_up(source.read_text()))
    if with_description:
        path.with_suffix(".toml").write_text(source.with_suffix(".toml").read_text())
    return str(path)


def _hips_turned(biped, params: GaitParameters, turn: float) -> GaitParameters:
    """The same motion in a URDF whose hips are turned by ``turn`` [rad]."""
    alpha = params.alpha.copy()
    alpha[list(biped.description.hip_indices)] += turn
    return GaitParameters(alpha, params.theta_minus + turn, params.theta_plus + turn)


def test_the_standing_pose_puts_each_foot_below_its_hip(tmp_path):
    """Bundled robots stand at q = 0; their legs-up twins at hip = pi, knees at zero."""
    cases = {
        "bauer2015": (load_biped("bauer2015"), [0.0, 0.0, 0.0]),
        "rabbit5": (load_biped("rabbit5"), [0.0] * 5),
        "bauer2015 up": (load_biped(_write(tmp_path, "bauer2015")), [math.pi, math.pi, 0.0]),
        "rabbit5 up": (
            load_biped(_write(tmp_path, "rabbit5", True)),
            [math.pi, 0.0, math.pi, 0.0, 0.0],
        ),
    }
    for label, (biped, expected) in cases.items():
        standing = biped.standing_pose()
        np.testing.assert_allclose(np.abs(standing), expected, atol=1e-12, err_msg=label)
        q = np.zeros(biped.model.nq)
        q[biped.stance_index] = standing
        data = biped.model.createData()
        pin.framesForwardKinematics(biped.model, data, q)
        for hip, foot in zip(biped.description.hips, biped.foot_frame_ids, strict=True):
            r = data.oMf[foot].translation - data.oMi[biped.model.getJointId(hip)].translation
            assert abs(r[0]) < 1e-12 and r[2] < 0, (label, r)
    up = cases["rabbit5 up"][0]
    assert up.description.theta == cases["rabbit5"][0].description.theta
    assert abs(up.leg_length - cases["rabbit5"][0].leg_length) < 1e-12


def test_a_legs_up_walker_walks_like_the_bundled_one(tmp_path):
    """bauer2015 drawn with its legs up: the built-in guess and bounds start standing, and
    the optimum is the bundled robot's (the same motion, hips offset by pi), verified by the
    full-order simulation."""
    up = load_biped(_write(tmp_path, "bauer2015"))
    plain = load_biped("bauer2015")
    turn = float(up.standing_pose()[0])
    evaluator = GaitEvaluator(up, ModelSettings(), n_theta=101)
    result = optimize_gait(evaluator, 0.8)
    assert result.success, result.message
    assert verified(result.case.verification(2)), "full-order simulation"
    expected = optimize_gait(GaitEvaluator(plain, ModelSettings(), n_theta=101), 0.8)
    # two solves of the same physics in other rounding: SLSQP stops when an iteration
    # changes c_T by less than ftol (1e-5), so they agree to that, not to the last digits
    ftol = OptimizerOptions().ftol
    np.testing.assert_allclose(result.cost_of_transport, expected.cost_of_transport, atol=ftol)
    back = _hips_turned(up, result.params, -turn)
    again = GaitEvaluator(plain, ModelSettings(), n_theta=101).evaluate(back)
    np.testing.assert_allclose(again.cost_of_transport, result.cost_of_transport, rtol=1e-9)


def test_a_legs_up_rabbit_walks(tmp_path):
    """RABBIT with legs and knees drawn up: the same motion costs the same (1e-9), and it
    optimizes from its own guess to a verified gait (within 1e-3 of the bundled robot's
    cold optimum: SLSQP's path differs with the offset angles' rounding)."""
    up = load_biped(_write(tmp_path, "rabbit5", True))
    plain = load_biped("rabbit5")
    settings = ModelSettings()
    gait = symmetric_gait(plain)
    expected = GaitEvaluator(plain, settings).evaluate(gait).cost_of_transport
    got = GaitEvaluator(up, settings).evaluate(_hips_turned(up, gait, math.pi))
    np.testing.assert_allclose(got.cost_of_transport, expected, rtol=1e-9)
    np.testing.assert_allclose(
        symmetric_gait(up).alpha, _hips_turned(up, gait, math.pi).alpha, atol=1e-12
    )
    result = optimize_gait(GaitEvaluator(up, settings, n_theta=101), 0.8)
    assert result.success, result.message
    assert verified(result.case.verification(2)), "full-order simulation"
    reference = optimize_gait(GaitEvaluator(plain, settings, n_theta=101), 0.8)
    np.testing.assert_allclose(result.cost_of_transport, reference.cost_of_transport, rtol=1e-3)
