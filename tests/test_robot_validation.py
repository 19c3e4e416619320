"""URDFs that are not planar point-foot bipeds are refused with the documented errors."""

from __future__ import annotations

import pytest

from hzdwalk.robot import (
    BipedDescription,
    InvalidParameterError,
    MissingFrameError,
    NotPlanarBipedError,
    UrdfNotFoundError,
    UrdfParseError,
    bundled_urdf_path,
    load_biped,
)
from hzdwalk.robot.catalog import example_robot_data_urdf

BAUER = bundled_urdf_path("bauer2015").read_text()


def _variant(tmp_path, old: str, new: str, count: int = 1):
    assert old in BAUER, old
    path = tmp_path / "variant.urdf"
    path.write_text(BAUER.replace(old, new, count))
    return str(path)


def test_example_robot_data_robot_is_not_planar():
    path = example_robot_data_urdf("ur5")
    assert path is not None and path.is_file()
    with pytest.raises(NotPlanarBipedError) as info:
        load_biped(str(path))
    # a planar base is added above its root link (robot.urdf_normalization); then its first
    # joint, about z, is what makes it no planar biped
    assert info.value.item == "joint 'shoulder_pan_joint'"
    assert "0 -1 0" in info.value.expected


def test_example_robot_data_by_name_resolves():
    with pytest.raises(NotPlanarBipedError, match="joint 'joint1': found JointModelRX"):
        load_biped("double_pendulum")


def test_missing_foot_frame(tmp_path):
    path = tmp_path / "toe.urdf"
    text = BAUER.replace('link name="foot_2"', 'link name="toe_2"')
    path.write_text(text.replace('<child link="foot_2"/>', '<child link="toe_2"/>'))
    with pytest.raises(MissingFrameError) as info:
        load_biped(str(path))
    assert info.value.frame == "foot_2"


def test_non_planar_joint_axis(tmp_path):
    text = BAUER.split('<joint name="hip_1"')
    tail = text[1].replace('axis xyz="0 -1 0"', 'axis xyz="1 0 0"', 1)
    path = tmp_path / "roll.urdf"
    path.write_text(text[0] + '<joint name="hip_1"' + tail)
    with pytest.raises(NotPlanarBipedError, match="hip_1"):
        load_biped(str(path))


def test_continuous_joint_about_x_refused(tmp_path):
    """Continuous joints are read as revolute (tests/test_urdf_variants.py), still planar."""
    text = BAUER.split('<joint name="hip_1"')
    tail = text[1].replace('type="revolute"', 'type="continuous"', 1)
    tail = tail.replace('axis xyz="0 -1 0"', 'axis xyz="1 0 0"', 1)
    path = tmp_path / "continuous.urdf"
    path.write_text(text[0] + '<joint name="hip_1"' + tail)
    with pytest.raises(NotPlanarBipedError, match="hip_1"):
        load_biped(str(path))


def test_negative_mass(tmp_path):
    path = _variant(tmp_path, '<mass value="15.9"/>', '<mass value="-15.9"/>')
    with pytest.raises((InvalidParameterError, UrdfParseError), match=r"mass|-15\.9"):
        load_biped(path)


def test_unknown_robot_and_bad_xml(tmp_path):
    with pytest.raises(UrdfNotFoundError, match="bauer2015"):
        load_biped("no_such_robot")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'>")
    with pytest.raises(UrdfParseError, match=r"bad\.urdf"):
        load_biped(str(bad))


def test_description_naming_unknown_joint(biped):
    wrong = BipedDescription(
        base_joints=("base_x", "base_z", "base_pitch"),
        actuated_joints=("hip_left", "hip_2"),
        feet=("foot_1", "foot_2"),
        swap=(1, 0, 2),
        theta=(1.0, 0.0, 1.0),
        hips=("hip_left", "hip_2"),
    )
    with pytest.raises(NotPlanarBipedError, match="hip_left"):
        load_biped("bauer2015", wrong)


def test_description_theta_must_depend_on_trunk():
    with pytest.raises(NotPlanarBipedError, match="theta"):
        BipedDescription(
            ("base_x", "base_z", "base_pitch"),
            ("hip_1", "hip_2"),
            ("foot_1", "foot_2"),
            (1, 0, 2),
            (1.0, 0.0, 0.0),
        )


def test_robot_descriptions_entries_by_name(tmp_path, monkeypatch):
    """With robot_descriptions installed, `name` or `name_description` finds its URDF."""
    import importlib.machinery
    import sys
    import types

    from hzdwalk.robot.catalog import resolve_urdf

    urdf = tmp_path / "walker.urdf"
    urdf.write_text(BAUER)
    package = types.ModuleType("robot_descriptions")
    package.__path__ = []  # a package
    package.__spec__ = importlib.machinery.ModuleSpec("robot_descriptions", None, is_package=True)
    entry = types.ModuleType("robot_descriptions.walker_description")
    entry.URDF_PATH = str(urdf)  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "robot_descriptions", package)
    monkeypatch.setitem(sys.modules, "robot_descriptions.walker_description", entry)
    assert resolve_urdf("walker") == urdf == resolve_urdf("walker_description")
    assert load_biped("walker").model.nq == 5
    with pytest.raises(UrdfNotFoundError, match="robot_descriptions entry"):
        resolve_urdf("no_such_walker")
