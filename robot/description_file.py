"""Robot descriptions in TOML, beside the URDF (``robot.urdf`` -> ``robot.toml``).

Example (the bundled five-link robot, ``urdf/rabbit5.toml``)::

    base_joints = ["base_x", "base_z", "base_pitch"]
    actuated_joints = ["hip_1", "knee_1", "hip_2", "knee_2"]
    feet = ["foot_1", "foot_2"]
    hips = ["hip_1", "hip_2"]
    swap = [["hip_1", "hip_2"], ["knee_1", "knee_2"]]
    theta = { base_pitch = 1.0, hip_1 = 1.0, knee_1 = 0.5 }
    joint_limits = { knee_1 = [-1.5, 0.0], knee_2 = [-1.5, 0.0] }
    foot_clearance = 0.03
    couplings = ["leg_leg", "trunk_leg"]
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

from robot.biped_description import DEFAULT_BASE_JOINTS, DEFAULT_FEET, BipedDescription
from robot.exceptions import NotPlanarBipedError, UrdfParseError

KEYS = {"base_joints", "actuated_joints", "feet", "hips", "swap", "theta", "joint_limits",
        "foot_clearance", "couplings"}  # fmt: skip


def load_description(path: str | Path) -> BipedDescription:
    """Read and validate a TOML robot description.

    Raises:
        UrdfParseError: The file is not readable TOML.
        NotPlanarBipedError: A field names an unknown joint or is malformed.
    """
    try:
        data: dict[str, Any] = tomllib.loads(Path(path).read_text())
    except (OSError, tomllib.TOMLDecodeError) as error:
        raise UrdfParseError(str(path), f"robot description: {error}") from None
    unknown = sorted(set(data) - KEYS)
    if unknown:
        raise NotPlanarBipedError(f"description key {unknown[0]!r}", "unknown key",
                                  f"one of {sorted(KEYS)}")  # fmt: skip
    actuated = tuple(data.get("actuated_joints", ()))
    if not actuated:
        raise NotPlanarBipedError(
            "actuated_joints", "missing", "the actuated joints in URDF order"
        )
    base = tuple(data.get("base_joints", DEFAULT_BASE_JOINTS))
    coordinates = [*actuated, base[2] if len(base) == 3 else "base_pitch"]
    swap = list(range(len(coordinates)))
    for pair in data.get("swap", []):
        if len(pair) != 2 or any(j not in actuated for j in pair):
            raise NotPlanarBipedError(f"swap pair {pair}", "unknown joints",
                                      f"pairs of actuated joints {list(actuated)}")  # fmt: skip
        a, b = (actuated.index(j) for j in pair)
        swap[a], swap[b] = b, a
    theta_map = data.get("theta", {})
    for name, value in theta_map.items():
        if (
            name not in coordinates
            or not isinstance(value, (int, float))
            or not math.isfinite(value)
        ):
            raise NotPlanarBipedError(f"theta coefficient {name!r}", repr(value),
                                      f"finite numbers on {coordinates}")  # fmt: skip
    theta = tuple(float(theta_map.get(name, 0.0)) for name in coordinates)
    limits = tuple(
        (name, float(bounds[0]), float(bounds[1]))
        for name, bounds in data.get("joint_limits", {}).items()
    )
    if len(base) != 3:
        raise NotPlanarBipedError("base_joints", str(list(base)), "three names: x, z, pitch")
    return BipedDescription(
        base_joints=(base[0], base[1], base[2]),
        actuated_joints=actuated,
        feet=tuple(data.get("feet", DEFAULT_FEET)),
        swap=tuple(swap),
        theta=theta,
        hips=tuple(data.get("hips", ())),
        joint_limits=limits,
        foot_clearance=float(data.get("foot_clearance", 0.0)),
        couplings=tuple(data.get("couplings", ("leg_leg", "trunk_leg"))),
    )
