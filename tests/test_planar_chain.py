"""The vectorized planar chain against the Pinocchio path, sample by sample."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from hzdwalk.robot import bundled_urdf_path, load_biped
from hzdwalk.robot.planar_chain import PlanarChain


def _states(rng, count=25):
    q = np.column_stack(
        [
            rng.uniform(-0.8, 0.8, count),
            rng.uniform(-0.8, 0.8, count),
            rng.uniform(-0.5, 0.5, count),
        ]
    )
    return q, rng.uniform(-3, 3, (count, 3)), rng.uniform(-20, 20, (count, 3))


def _compare(biped, rng):
    chain = PlanarChain(biped)
    q, dq, _ = _states(rng)
    samples = chain.samples(q)
    bias = chain.bias(samples, dq)
    for k in range(len(q)):
        ref = biped.stance_terms(q[k], dq[k])
        assert_allclose(samples.M[k], ref.M, atol=1e-10, err_msg=f"M, sample {k}")
        assert_allclose(bias[k], ref.h, atol=1e-9, err_msg=f"Q, sample {k}")
        assert_allclose(samples.com[k], ref.com, atol=1e-12)
        assert_allclose(samples.com_jacobian[k], ref.com_jacobian, atol=1e-12)
        assert_allclose(samples.foot_2[k], ref.foot_2, atol=1e-12)
        assert_allclose(samples.foot_2_jacobian[k], ref.foot_2_jacobian, atol=1e-12)


def test_chain_matches_pinocchio_bundled(biped, rng):
    _compare(biped, rng)


def test_chain_matches_pinocchio_with_offset_joints(tmp_path, rng):
    """Joint origins with translations and pitch offsets, CoM off the body axis."""
    text = bundled_urdf_path("bauer2015").read_text()
    head, tail = text.split('<joint name="hip_2"')
    tail = tail.replace(
        '<origin xyz="0 0 0" rpy="0 0 0"/>', '<origin xyz="0.05 0 -0.03" rpy="0 0.2 0"/>', 1
    )
    text = head + '<joint name="hip_2"' + tail
    text = text.replace(
        '<origin xyz="0 0 -0.335" rpy="0 0 0"/>', '<origin xyz="0.02 0 -0.335" rpy="0 0 0"/>', 1
    )
    text = text.replace(
        '<origin xyz="0 0 -0.892" rpy="0 0 0"/>', '<origin xyz="0.01 0 -0.892" rpy="0 0 0"/>', 1
    )
    assert text.count('xyz="0.05 0 -0.03"') == 1 and text.count('xyz="0.02 0 -0.335"') == 1
    assert text.count('xyz="0.01 0 -0.892"') == 1
    path = tmp_path / "offsets.urdf"
    path.write_text(text)
    _compare(load_biped(str(path)), rng)


def test_mass_matrix_optional(biped, rng):
    chain = PlanarChain(biped)
    q, _, _ = _states(rng, 5)
    assert chain.samples(q, mass_matrix=False).M is None


@pytest.mark.parametrize("count", [1, 401])
def test_swing_foot_drift_is_the_second_derivative_of_its_position(biped, rng, count):
    """J_dot dq of the swing foot against central differences of its position along
    q(t) = q + t dq (where q_ddot = 0, the acceleration is exactly J_dot dq), for one
    sample and a whole grid."""
    chain = PlanarChain(biped)
    q, dq, _ = _states(rng, count)
    drift = chain.drift(chain.samples(q), dq)[:, -1].T  # foot 2, (N, 2)
    h = 1e-4
    plus, minus = chain.samples(q + h * dq).foot_2, chain.samples(q - h * dq).foot_2
    second = (plus - 2.0 * chain.samples(q).foot_2 + minus) / h**2
    assert drift.shape == (count, 2)
    assert_allclose(drift, second, atol=1e-5, err_msg="swing-foot J_dot dq")
