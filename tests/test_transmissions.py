"""Transmissions: a gear ratio N and rotor inertia J_m per joint, from the URDF's
<transmission> (ROS or Drake style) or the description TOML, add the reflected inertia
N^2 J_m to the mass matrix (Pinocchio's armature); none where the file has none."""

from __future__ import annotations

import numpy as np
import pytest

from hzdwalk.hzd import GaitEvaluator, ModelSettings
from hzdwalk.hzd.gait_verification import verified
from hzdwalk.optim.gait_optimizer import optimize_gait
from hzdwalk.robot import InvalidParameterError, bundled_urdf_path, load_biped

BAUER = bundled_urdf_path("bauer2015").read_text()
ROS = """<transmission name="hip_1_trans">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="hip_1"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="hip_1_motor"><mechanicalReduction>50</mechanicalReduction></actuator>
  </transmission>"""
DRAKE = """<transmission type="SimpleTransmission" name="hip_2_trans">
    <actuator name="hip_2_motor"><drake:gear_ratio value="40"/>
      <drake:rotor_inertia value="2.5e-4"/></actuator>
    <joint name="hip_2"/>
  </transmission>"""


def _write(tmp_path, *transmissions: str, toml: str = "") -> str:
    drake = '<robot name="bauer2015" xmlns:drake="http://drake.mit.edu">'
    text = BAUER.replace('<robot name="bauer2015">', drake)
    text = text.replace("</robot>", "\n".join(transmissions) + "\n</robot>")
    path = tmp_path / "geared.urdf"
    path.write_text(text)
    if toml:
        path.with_suffix(".toml").write_text(toml)
    return str(path)


def test_reflected_inertia_is_added_to_the_mass_matrix_diagonal(tmp_path):
    """M with transmissions minus M without = diag(N^2 J_m) on the driven joints, at a
    random pose (closed form); a ratio without rotor inertia changes nothing."""
    plain = load_biped("bauer2015")
    geared = load_biped(_write(tmp_path, ROS, DRAKE))
    assert geared.transmissions == {"hip_1": (50.0, 0.0), "hip_2": (40.0, 2.5e-4)}
    q = np.random.default_rng(7).uniform(-0.5, 0.5, 3)
    difference = geared.stance_mass_matrix(q) - plain.stance_mass_matrix(q)
    np.testing.assert_allclose(difference, np.diag([0.0, 40.0**2 * 2.5e-4, 0.0]), atol=1e-12)
    assert load_biped("bauer2015").transmissions == {}


def test_the_description_replaces_the_urdf_transmission_and_values_are_checked(tmp_path):
    toml = "transmissions = { hip_1 = { gear_ratio = 10.0, rotor_inertia = 1.0e-3 } }\n"
    geared = load_biped(_write(tmp_path, ROS, DRAKE, toml=toml))
    assert geared.transmissions["hip_1"] == (10.0, 1e-3)
    np.testing.assert_allclose(geared.model.armature[geared.actuated_index], [0.1, 0.4])
    bad = "transmissions = { hip_1 = { gear_ratio = 0.0 } }\n"
    with pytest.raises(InvalidParameterError, match="gear ratio"):
        load_biped(_write(tmp_path, toml=bad))


def test_a_geared_walker_optimizes_and_its_gait_survives_the_full_order_simulation(tmp_path):
    """The rotor inertia reaches the compiled kernel (through the chain, checked against
    Pinocchio at load) and the full-order simulation (Pinocchio's armature): the optimum
    at 0.8 m/s is verified and costs more than without the rotors (0.0401)."""
    toml = (
        "transmissions = { hip_1 = { gear_ratio = 50.0, rotor_inertia = 2.0e-4 },"
        " hip_2 = { gear_ratio = 50.0, rotor_inertia = 2.0e-4 } }\n"
    )
    geared = load_biped(_write(tmp_path, toml=toml))
    result = optimize_gait(GaitEvaluator(geared, ModelSettings(), n_theta=101), 0.8)
    assert result.success, result.message
    assert verified(result.case.verification(2)), "full-order simulation"
    plain = optimize_gait(
        GaitEvaluator(load_biped("bauer2015"), ModelSettings(), n_theta=101), 0.8
    )
    assert result.cost_of_transport > plain.cost_of_transport * 1.05
