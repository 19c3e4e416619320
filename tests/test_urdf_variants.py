"""URDFs as others write them: each variant of a bundled robot loads and gives its gaits'
cost of transport to 1e-9 (robot.urdf_normalization)."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest

from hzdwalk.hzd import GaitCase, GaitEvaluator, ModelSettings
from hzdwalk.hzd.gait_parameters import impact_invariant
from hzdwalk.optim.initial_guess import initial_guess
from hzdwalk.robot import bundled_urdf_path, load_biped

ROOT = Path(__file__).resolve().parents[1]
GAIT = ROOT / "results" / "table3" / "lin-ll" / "gaits" / "lin-ll_v1.00.json"
BAUER = bundled_urdf_path("bauer2015").read_text()
RABBIT = bundled_urdf_path("rabbit5")


def plus_y(text: str) -> str:
    """Every revolute axis written 0 1 0 (the more common sign)."""
    return text.replace('<axis xyz="0 -1 0"/>', '<axis xyz="0 1 0"/>')


def continuous(text: str) -> str:
    """The hips and the base pitch written as continuous joints."""
    return re.sub(
        r'(<joint name="(?:hip_\d|base_pitch)") type="revolute"', r'\1 type="continuous"', text
    )


def without_base(text: str) -> str:
    """No planar base: the trunk is the root link (as most robot URDFs have it)."""
    text = re.sub(r'\s*<joint name="base_[xz]".*?</joint>', "", text, flags=re.S)
    text = re.sub(r'\s*<joint name="base_pitch".*?</joint>', "", text, flags=re.S)
    return re.sub(r'\s*<link name="(world|base_x_link|base_z_link)"/>', "", text)


def lenient_limits(text: str) -> str:
    """As Drake and yourdfpy accept: prismatic base joints without <limit>, and revolute
    joints with only an effort limit."""
    text = re.sub(r'(<joint name="base_[xz]".*?)\s*<limit[^>]*/>', r"\1", text, flags=re.S)
    return re.sub(
        r'(<joint name="hip_\d".*?)<limit[^>]*/>', r'\1<limit effort="35"/>', text, flags=re.S
    )


def repeated_and_same_named(text: str) -> str:
    """An element written twice identically, and fixed foot joints named like their link."""
    text = text.replace('<axis xyz="0 -1 0"/>', '<axis xyz="0 -1 0"/><axis xyz="0 -1 0"/>', 1)
    return re.sub(r'<joint name="(foot_\d)_joint"', r'<joint name="\1"', text)


def welded_masses(text: str) -> str:
    """Each leg's mass on a link welded to it by a fixed joint (as CAD exports write parts)."""
    for leg in ("leg_1", "leg_2"):
        match = re.search(rf'(<link name="{leg}">)\s*(<inertial>.*?</inertial>)', text, re.S)
        assert match is not None
        text = text.replace(match.group(0), match.group(1))
        text = text.replace(
            "</robot>",
            f'<link name="{leg}_mass">{match.group(2)}</link>'
            f'<joint name="{leg}_weld" type="fixed"><parent link="{leg}"/>'
            f'<child link="{leg}_mass"/><origin xyz="0 0 0"/></joint></robot>',
        )
    return text


def massless_flanges(text: str) -> str:
    """A massless link between each hip joint and its leg, fixed to the leg."""
    for leg in ("leg_1", "leg_2"):
        text = text.replace(f'<child link="{leg}"/>', f'<child link="{leg}_flange"/>', 1)
        text = text.replace(
            "</robot>",
            f'<link name="{leg}_flange"/><joint name="{leg}_flange_joint" type="fixed">'
            f'<parent link="{leg}_flange"/><child link="{leg}"/><origin xyz="0 0 0"/>'
            "</joint></robot>",
        )
    return text


def drake_planar(text: str) -> str:
    """The base as one Drake `planar` joint of the x-z plane (normal 0 1 0)."""
    text = re.sub(r'\s*<joint name="base_[xz]".*?</joint>', "", text, flags=re.S)
    text = re.sub(r'\s*<joint name="base_pitch".*?</joint>', "", text, flags=re.S)
    text = re.sub(r'\s*<link name="(base_x_link|base_z_link)"/>', "", text)
    return text.replace(
        "</robot>",
        '<joint name="planar_base" type="planar"><parent link="world"/>'
        '<child link="trunk"/><origin xyz="0 0 0"/><axis xyz="0 1 0"/></joint></robot>',
    )


def _write(tmp_path: Path, name: str, text: str) -> str:
    path = tmp_path / f"{name}.urdf"
    path.write_text(text)
    return str(path)


def _cost(biped, case: GaitCase) -> float:
    params = impact_invariant(biped, case.params.alpha[:, 2:], case.params.theta_minus)
    evaluation = GaitEvaluator(biped, case.settings, case.n_theta).evaluate(params)
    assert evaluation.feasible, evaluation.violations()
    return float(evaluation.cost_of_transport)


@pytest.mark.parametrize(
    "variant",
    [
        plus_y,
        continuous,
        without_base,
        lambda t: without_base(continuous(plus_y(t))),
        lenient_limits,
        repeated_and_same_named,
        welded_masses,
        drake_planar,
        lambda t: drake_planar(welded_masses(plus_y(t))),
    ],
    ids=[
        "plus_y",
        "continuous",
        "without_base",
        "all three",
        "lenient limits",
        "repeated",
        "welded masses",
        "drake planar",
        "planar welded plus_y",
    ],
)
def test_bauer2015_variants_reproduce_the_gait(variant, tmp_path):
    text = variant(BAUER)
    assert text != BAUER
    case = GaitCase.from_file(GAIT)
    biped = load_biped(_write(tmp_path, "variant", text))
    assert biped.model.nq == case.biped.model.nq == 5
    assert biped.urdf_notes, "the changes are reported"
    np.testing.assert_allclose(_cost(biped, case), case.evaluate().cost_of_transport, rtol=1e-9)


def test_massless_links_between_joints_are_merged(tmp_path):
    """A massless link moved by a hip and fixed to the leg: Pinocchio's body of the hip is
    the leg (nothing to report), the gait costs the same."""
    case = GaitCase.from_file(GAIT)
    biped = load_biped(_write(tmp_path, "flanges", massless_flanges(BAUER)))
    np.testing.assert_allclose(_cost(biped, case), case.evaluate().cost_of_transport, rtol=1e-9)


def test_a_planar_joint_out_of_the_walking_plane_is_one_line(tmp_path):
    from hzdwalk.robot import NotPlanarBipedError

    text = drake_planar(BAUER).replace('<axis xyz="0 1 0"/></joint></robot>',
                                       '<axis xyz="0 0 1"/></joint></robot>')  # fmt: skip
    with pytest.raises(NotPlanarBipedError, match="the x-z plane"):
        load_biped(_write(tmp_path, "planar_z", text))


def test_folded_axes_are_reported_and_angles_keep_their_physical_meaning(tmp_path):
    biped = load_biped(_write(tmp_path, "plus_y", plus_y(BAUER)))
    assert any("hip_1" in note and "folded" in note for note in biped.urdf_notes)
    reference = load_biped("bauer2015")
    q = np.array([0.1, 0.9, -0.05, 0.25, -0.2])
    expected = reference.mass_matrix_full(q)
    np.testing.assert_allclose(biped.mass_matrix_full(q), expected, atol=1e-12, err_msg="dynamics")


def test_rabbit5_with_plus_y_axes_and_its_description_in_urdf_angles(tmp_path):
    """A +y URDF's description is written in its own angles: knees bend positive."""
    (tmp_path / "rabbit5.urdf").write_text(plus_y(RABBIT.read_text()))
    toml = RABBIT.with_suffix(".toml").read_text()
    toml = toml.replace("theta = { base_pitch = 1.0, hip_1 = 1.0, knee_1 = 0.5 }",
                        "theta = { base_pitch = -1.0, hip_1 = -1.0, knee_1 = -0.5 }")  # fmt: skip
    toml = toml.replace("[-1.5, 0.0]", "[0.0, 1.5]")
    (tmp_path / "rabbit5.toml").write_text(toml)
    variant, reference = load_biped(str(tmp_path / "rabbit5.urdf")), load_biped("rabbit5")
    assert dataclasses.asdict(variant.description) == dataclasses.asdict(reference.description)
    evaluator = GaitEvaluator(reference, ModelSettings())
    params = initial_guess(evaluator, 0.8)
    expected = evaluator.evaluate(params).cost_of_transport
    got = GaitEvaluator(variant, ModelSettings()).evaluate(params).cost_of_transport
    np.testing.assert_allclose(got, expected, rtol=1e-9)


def test_feet_as_points_on_links(tmp_path):
    """No foot frames in the URDF: the description names a link and an offset."""
    text = re.sub(r'\s*<link name="foot_\d">.*?</link>', "", BAUER, flags=re.S)
    text = re.sub(r'\s*<joint name="foot_\d_joint".*?</joint>', "", text, flags=re.S)
    assert "foot_1" not in text and "foot_2" not in text
    path = _write(tmp_path, "pointfeet", text)
    (tmp_path / "pointfeet.toml").write_text(
        'actuated_joints = ["hip_1", "hip_2"]\n'
        'feet = [{ link = "leg_1", offset = [0.0, 0.0, -0.892] },\n'
        '        { link = "leg_2", offset = [0.0, 0.0, -0.892] }]\n'
        'swap = [["hip_1", "hip_2"]]\n'
        "theta = { base_pitch = 1.0, hip_1 = 1.0 }\n"
    )
    case = GaitCase.from_file(GAIT)
    biped = load_biped(path)
    assert biped.description.feet == ("foot_1", "foot_2")
    np.testing.assert_allclose(_cost(biped, case), case.evaluate().cost_of_transport, rtol=1e-9)


@pytest.mark.parametrize("axes", [lambda t: t, plus_y], ids=["0 -1 0", "0 1 0"])
def test_a_kneed_robot_without_theta_gets_it_from_the_kinematics(axes, tmp_path):
    """RABBIT's TOML without `theta`: the stance hip-foot line linearized about the zero
    pose is pitch + hip + knee/2 (equal thigh and shank), the TOML's own theta, in the
    toolkit's angles whatever the URDF's axis signs; the robot optimizes to the same c_T."""
    from hzdwalk.optim.gait_optimizer import optimize_gait

    (tmp_path / "rabbit5.urdf").write_text(axes(RABBIT.read_text()))
    toml = RABBIT.with_suffix(".toml").read_text()
    toml = "\n".join(line for line in toml.splitlines() if not line.startswith("theta"))
    toml = toml.replace("[-1.5, 0.0]", "[0.0, 1.5]") if axes is plus_y else toml
    (tmp_path / "rabbit5.toml").write_text(toml)
    variant, reference = load_biped(str(tmp_path / "rabbit5.urdf")), load_biped("rabbit5")
    np.testing.assert_allclose(variant.description.theta, reference.description.theta, atol=1e-9)
    evaluator = GaitEvaluator(variant, ModelSettings(), n_theta=101)
    result = optimize_gait(evaluator, 0.8)
    assert result.success, result.message
    expected = optimize_gait(GaitEvaluator(reference, ModelSettings(), n_theta=101), 0.8)
    np.testing.assert_allclose(result.cost_of_transport, expected.cost_of_transport, rtol=1e-6)


def test_actuated_joints_in_any_order(tmp_path):
    """A description may list the actuated joints in any order (a user thinks in the file's,
    Pinocchio orders them its own way): the stance coordinates follow the description, and
    the same gait with its rows in that order costs the same."""
    from hzdwalk.hzd import GaitParameters
    from hzdwalk.optim.initial_guess import initial_guess

    order = ["hip_2", "knee_2", "hip_1", "knee_1"]
    (tmp_path / "rabbit5.urdf").write_text(RABBIT.read_text())
    toml = (
        RABBIT.with_suffix(".toml")
        .read_text()
        .replace(
            'actuated_joints = ["hip_1", "knee_1", "hip_2", "knee_2"]',
            f"actuated_joints = {order}",
        )
        .replace("'", '"')
    )
    (tmp_path / "rabbit5.toml").write_text(toml)
    variant, reference = load_biped(str(tmp_path / "rabbit5.urdf")), load_biped("rabbit5")
    assert list(variant.description.actuated_joints) == order
    evaluator = GaitEvaluator(reference, ModelSettings())
    params = initial_guess(evaluator, 0.8)
    rows = [list(reference.description.actuated_joints).index(name) for name in order]
    permuted = GaitParameters(params.alpha[rows], params.theta_minus, params.theta_plus)
    expected = evaluator.evaluate(params).cost_of_transport
    got = GaitEvaluator(variant, ModelSettings()).evaluate(permuted).cost_of_transport
    np.testing.assert_allclose(got, expected, rtol=1e-9)


def test_a_description_without_actuated_joints_actuates_all_others(tmp_path):
    """Without `actuated_joints` every joint that is neither fixed nor a base joint is
    actuated, in the file's order: RABBIT's TOML without it is RABBIT's description."""
    (tmp_path / "rabbit5.urdf").write_text(RABBIT.read_text())
    toml = RABBIT.with_suffix(".toml").read_text()
    toml = "\n".join(line for line in toml.splitlines() if not line.startswith("actuated"))
    (tmp_path / "rabbit5.toml").write_text(toml)
    variant, reference = load_biped(str(tmp_path / "rabbit5.urdf")), load_biped("rabbit5")
    assert variant.description.actuated_joints == ("hip_1", "knee_1", "hip_2", "knee_2")
    assert dataclasses.asdict(variant.description) == dataclasses.asdict(reference.description)


def test_urdf_limits_are_read_unless_the_description_gives_its_own(tmp_path):
    """A URDF `<limit>` narrower than a full turn becomes a joint limit of the gait (in the
    toolkit's angles when the axis is folded); the TOML's entry replaces it; a limit of a
    full turn or more (the bundled hips' +-2 pi) adds none."""
    text = RABBIT.read_text()
    hip = re.search(r'<joint name="hip_1".*?</joint>', text, flags=re.S)
    assert hip is not None
    narrowed = hip.group(0).replace(
        'lower="-6.283185307179586" upper="6.283185307179586"', 'lower="-0.5" upper="3.5"'
    )
    (tmp_path / "rabbit5.urdf").write_text(text.replace(hip.group(0), narrowed))
    (tmp_path / "rabbit5.toml").write_text(RABBIT.with_suffix(".toml").read_text())
    limits = {name: (lo, hi) for name, lo, hi in load_biped(str(tmp_path / "rabbit5.urdf"))
              .description.joint_limits}  # fmt: skip
    assert limits == {"knee_1": (-1.5, 0.0), "knee_2": (-1.5, 0.0), "hip_1": (-0.5, 3.5)}
    (tmp_path / "rabbit5.urdf").write_text(plus_y(text.replace(hip.group(0), narrowed)))
    toml = RABBIT.with_suffix(".toml").read_text().replace("[-1.5, 0.0]", "[0.0, 1.5]")
    toml = toml.replace("theta = { base_pitch = 1.0, hip_1 = 1.0, knee_1 = 0.5 }",
                        "theta = { base_pitch = -1.0, hip_1 = -1.0, knee_1 = -0.5 }")  # fmt: skip
    (tmp_path / "rabbit5.toml").write_text(toml)
    folded = load_biped(str(tmp_path / "rabbit5.urdf")).description.joint_limits
    assert dict((n, (lo, hi)) for n, lo, hi in folded)["hip_1"] == (-3.5, 0.5)
    assert load_biped("bauer2015").description.joint_limits == ()


def test_a_theta_of_the_wrong_sign_is_one_line_with_the_suggested_coefficients(tmp_path):
    """The natural pitch + hip + knee/2 written for axes 0 1 0 is a phase that rises over a
    step (the optimizer failed silently): refused, with the coefficients in the URDF's own
    angles that work (those of the stance hip-foot line)."""
    from hzdwalk.robot import NotPlanarBipedError

    (tmp_path / "rabbit5.urdf").write_text(plus_y(RABBIT.read_text()))
    toml = RABBIT.with_suffix(".toml").read_text().replace("[-1.5, 0.0]", "[0.0, 1.5]")
    (tmp_path / "rabbit5.toml").write_text(toml)
    with pytest.raises(NotPlanarBipedError) as error:
        load_biped(str(tmp_path / "rabbit5.urdf"))
    message = str(error.value)
    assert "\n" not in message and "rising over a step" in message, message
    assert "theta = { hip_1 = -1, knee_1 = -0.5, base_pitch = -1 }" in message, message
    suggested = "theta = { base_pitch = -1.0, hip_1 = -1.0, knee_1 = -0.5 }"
    (tmp_path / "rabbit5.toml").write_text(
        toml.replace("theta = { base_pitch = 1.0, hip_1 = 1.0, knee_1 = 0.5 }", suggested)
    )
    assert load_biped(str(tmp_path / "rabbit5.urdf")).description.theta == (
        load_biped("rabbit5").description.theta
    )


def test_a_kneed_robot_without_a_description_follows_the_conventions(tmp_path):
    """RABBIT's URDF alone (no TOML): legs by the joints' leg index, theta from the
    kinematics (was refused: 'one hip joint per leg for the automatic theta'), the knees'
    URDF limits as joint limits; a gait costs what it costs on the bundled robot."""
    (tmp_path / "walker.urdf").write_text(RABBIT.read_text())
    variant, reference = load_biped(str(tmp_path / "walker.urdf")), load_biped("rabbit5")
    d = variant.description
    assert d.actuated_joints == reference.description.actuated_joints
    assert d.swap == reference.description.swap and d.hips == ("hip_1", "hip_2")
    np.testing.assert_allclose(d.theta, reference.description.theta, atol=1e-9)
    assert {name: (lo, hi) for name, lo, hi in d.joint_limits} == {
        "knee_1": (-3.14159, 0.0),
        "knee_2": (-3.14159, 0.0),
    }
    params = initial_guess(GaitEvaluator(reference, ModelSettings()), 0.8)
    expected = GaitEvaluator(reference, ModelSettings()).evaluate(params).cost_of_transport
    got = GaitEvaluator(variant, ModelSettings()).evaluate(params).cost_of_transport
    np.testing.assert_allclose(got, expected, rtol=1e-9)
