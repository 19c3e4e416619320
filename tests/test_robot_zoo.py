"""The zoo: planar walkers written by us in the styles of other toolchains (tests/zoo/:
Drake, a ROS/CAD export, a FROST-era RABBIT), each the physics of a bundled robot. Each is
loaded, optimized at one speed, verified by the full-order simulation, and costs what its
bundled twin costs (the same optimum to 1e-6)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hzdwalk.hzd import GaitEvaluator, ModelSettings
from hzdwalk.hzd.gait_verification import verified
from hzdwalk.optim.gait_optimizer import optimize_gait
from hzdwalk.robot import load_biped

ZOO = Path(__file__).resolve().parent / "zoo"
TWINS = {"drake_walker": "bauer2015", "ros_walker": "bauer2015", "frost_rabbit": "rabbit5"}
SPEED = 0.8  # m/s


def _optimum(robot: str):
    result = optimize_gait(GaitEvaluator(load_biped(robot), ModelSettings(), n_theta=101), SPEED)
    assert result.success, (robot, result.message)
    return result


@pytest.fixture(scope="module")
def twins() -> dict[str, float]:
    return {name: _optimum(name).cost_of_transport for name in set(TWINS.values())}


@pytest.mark.parametrize("robot", sorted(TWINS))
def test_a_zoo_robot_walks_like_its_bundled_twin(robot, twins):
    path = str(ZOO / f"{robot}.urdf")
    biped = load_biped(path)
    twin = load_biped(TWINS[robot])
    assert biped.urdf_notes, "what was read differently is listed"
    assert abs(biped.total_mass - twin.total_mass) < 1e-12
    np.testing.assert_allclose(biped.description.theta, twin.description.theta, atol=1e-9)
    result = _optimum(path)
    assert verified(result.case.verification(2)), f"{robot}: full-order simulation"
    np.testing.assert_allclose(result.cost_of_transport, twins[TWINS[robot]], rtol=1e-6)


def test_info_shows_theta_in_the_files_own_angles(capsys):
    """frost_rabbit's axes are 0 1 0 (toolkit angle = -URDF angle): `biped info` prints its
    theta as the coefficients a user would write in its TOML (was the toolkit's, signs
    flipped, under the heading 'URDF')."""
    from hzdwalk.biped.cli import main

    assert main(["info", str(ZOO / "frost_rabbit.urdf")]) == 0
    line = next(x for x in capsys.readouterr().out.splitlines() if "theta (URDF)" in x)
    assert "-1*LeftHip - 0.5*LeftKnee - 1*BaseRotY" in line, line
