"""The bundled URDF matches Table 1, and the yourdfpy generator reproduces it exactly."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest
from numpy.testing import assert_allclose

from hzdwalk.robot import BipedParameters, bundled_urdf_path, load_biped, write_urdf


def test_model_structure(biped):
    model = biped.model
    assert model.nq == 5 and model.nv == 5
    assert [model.names[j] for j in range(1, model.njoints)] == [
        "base_x",
        "base_z",
        "base_pitch",
        "hip_1",
        "hip_2",
    ]
    assert biped.description.feet == ("foot_1", "foot_2")
    assert biped.description.swap == (1, 0, 2)
    assert biped.description.theta == (1.0, 0.0, 1.0)


def test_total_mass_is_80_kg(biped):
    assert_allclose(biped.total_mass, 80.0, rtol=1e-12, err_msg="Table 1: m = 80 kg")


def test_table1_inertias(biped):
    model = biped.model
    trunk = model.inertias[model.getJointId("base_pitch")]
    leg = model.inertias[model.getJointId("hip_1")]
    assert_allclose([trunk.mass, trunk.lever[2], trunk.inertia[1, 1]], [48.2, 0.289, 3.09])
    assert_allclose([leg.mass, leg.lever[2], leg.inertia[1, 1]], [15.9, -0.335, 1.29])
    foot = model.frames[model.getFrameId("foot_1")].placement.translation
    assert_allclose(foot, [0, 0, -0.892])


def test_inertias_complete_in_xml():
    root = ET.parse(bundled_urdf_path("bauer2015")).getroot()
    for link in root.findall("link"):
        inertial = link.find("inertial")
        if link.get("name") in ("world", "base_x_link", "base_z_link", "foot_1", "foot_2"):
            assert inertial is None, f"{link.get('name')} is a massless virtual link"
            continue
        inertia = inertial.find("inertia")
        diagonal = [float(inertia.get(k)) for k in ("ixx", "iyy", "izz")]
        assert min(diagonal) > 0, f"{link.get('name')}: {diagonal}"
        ixx, iyy, izz = diagonal
        assert ixx + iyy >= izz and iyy + izz >= ixx and izz + ixx >= iyy


def test_zero_pose_and_ccw_convention(biped):
    q_full = np.zeros(5)
    assert_allclose(biped.frame_position(q_full, biped.foot_frame_ids[0]), [0, -0.892], atol=1e-12)
    # positive pitch + hip rotates the leg counterclockwise: the foot moves to +x
    q_full[3] = 0.3
    foot = biped.frame_position(q_full, biped.foot_frame_ids[0])
    assert_allclose(foot, [0.892 * math.sin(0.3), -0.892 * math.cos(0.3)], atol=1e-12)
    q_full[:] = 0.0
    q_full[2] = 0.2  # trunk pitched ccw: its CoM moves to -x
    com_trunk = pin.centerOfMass(biped.model, biped.data, q_full)
    assert com_trunk[0] < 0


def _compare_models(a: pin.Model, b: pin.Model) -> None:
    assert a.nq == b.nq and list(a.names) == list(b.names)
    for j in range(a.njoints):
        assert_allclose(
            a.inertias[j].toDynamicParameters(),
            b.inertias[j].toDynamicParameters(),
            atol=1e-12,
            err_msg=f"inertia of joint {a.names[j]}",
        )
        assert_allclose(
            a.jointPlacements[j].homogeneous, b.jointPlacements[j].homogeneous, atol=1e-12
        )
        assert a.joints[j].shortname() == b.joints[j].shortname()
    for name in ("foot_1", "foot_2"):
        assert_allclose(
            a.frames[a.getFrameId(name)].placement.homogeneous,
            b.frames[b.getFrameId(name)].placement.homogeneous,
            atol=1e-12,
        )
    rng = np.random.default_rng(3)
    da, db = a.createData(), b.createData()
    for _ in range(5):
        q, v = rng.uniform(-1, 1, 5), rng.uniform(-2, 2, 5)
        assert_allclose(pin.crba(a, da, q), pin.crba(b, db, q), atol=1e-12)
        assert_allclose(pin.rnea(a, da, q, v, v), pin.rnea(b, db, q, v, v), atol=1e-10)


def test_generated_urdf_reloads_identically(tmp_path):
    path = write_urdf(tmp_path / "generated.urdf", BipedParameters())
    generated = pin.buildModelFromUrdf(str(path))
    bundled = pin.buildModelFromUrdf(str(bundled_urdf_path("bauer2015")))
    _compare_models(generated, bundled)


def test_scaled_leg_parameters(tmp_path):
    params = BipedParameters().scaled_leg(com_factor=2 / 3, gyration_factor=1.5)
    assert_allclose(params.leg_com, 0.335 * 2 / 3)
    assert_allclose(params.leg_gyration_radius, 1.5 * math.sqrt(1.29 / 15.9))
    biped = load_biped(str(write_urdf(tmp_path / "scaled.urdf", params)))
    leg = biped.model.inertias[biped.model.getJointId("hip_2")]
    assert_allclose([leg.lever[2], leg.inertia[1, 1]], [-0.335 * 2 / 3, 1.29 * 2.25])
    assert_allclose(biped.total_mass, 80.0)


@pytest.mark.parametrize(
    "field,value", [("leg_mass", -1.0), ("trunk_inertia", float("nan")), ("leg_com", 1.0)]
)
def test_invalid_parameters_raise(field, value):
    from hzdwalk.robot import InvalidParameterError

    with pytest.raises(InvalidParameterError, match=field):
        BipedParameters(**{field: value})


def test_example_robot_data_names_come_from_the_installed_files():
    from hzdwalk.robot.catalog import example_robot_data_dir, example_robot_data_robots

    root = example_robot_data_dir()
    robots = example_robot_data_robots()
    assert root is not None and robots, "example-robot-data is a dependency"
    assert all(path.is_file() for path in robots.values())
    stems = {p.stem for p in root.glob("*/*/*.urdf")}
    assert stems <= set(robots), "every installed URDF is found by its file name"
    if (root / "hyq_description" / "robots" / "hyq_no_sensors.urdf").is_file():
        assert robots["hyq"].name == "hyq_no_sensors.urdf"
    if not list((root / "cassie_description").glob("*/*.urdf")):
        assert "cassie" not in robots, "a package without a URDF is not listed"
