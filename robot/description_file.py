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
import re
import tomllib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from hzdwalk.robot.biped_description import (
    DEFAULT_BASE_JOINTS,
    DEFAULT_FEET,
    BipedDescription,
    leg_partner,
)
from hzdwalk.robot.elastic_coupling import COUPLING_KINDS
from hzdwalk.robot.exceptions import NotPlanarBipedError, UrdfParseError
from hzdwalk.robot.input_file import read_input_text

KEYS = {"base_joints", "actuated_joints", "feet", "hips", "swap", "theta", "joint_limits",
        "foot_clearance", "couplings", "transmissions", "custom_couplings"}  # fmt: skip


def _bad(key: str, value: Any, allowed: str) -> NotPlanarBipedError:
    return NotPlanarBipedError(f"description key {key!r}", repr(value), allowed)


def _names(
    data: dict[str, Any],
    key: str,
    default: Any,
    count: int | None = None,
    what: str = "joint or frame names",
) -> tuple:
    """A list of different non-empty strings (of ``count`` entries when given)."""
    value = data.get(key, default)
    if (
        not isinstance(value, (list, tuple))
        or not all(isinstance(v, str) and v for v in value)
        or (count is not None and len(value) != count)
    ):
        size = f"{count} " if count is not None else ""
        raise _bad(key, value, f"a list of {size}{what} (strings)")
    repeated = sorted({v for v in value if list(value).count(v) > 1})
    if repeated:
        raise _bad(key, value, f"a list of different {what} ({repeated[0]!r} appears twice)")
    return tuple(value)


def _conventional_pairs(actuated: tuple[str, ...]) -> list[list[str]]:
    """The leg swap by the naming convention (``hip_1`` <-> ``hip_2``) when a description
    gives no ``swap``. A joint without a partner stays unpaired; the loaded robot refuses
    it (:meth:`robot.PlanarBiped._validate_swap`) once the joint names are checked."""
    pairs: list[list[str]] = []
    for name in actuated:
        partner = leg_partner(name, actuated)
        if partner is not None and [partner, name] not in pairs:
            pairs.append([name, partner])
    return pairs


def _feet(value: Any) -> tuple[tuple[str, str], tuple[tuple[str, str, Any], ...]]:
    """Two feet, each a frame name or ``{ link = "...", offset = [x, y, z], name = "..." }``."""
    allowed = (
        "a list of 2 feet, each a frame name or { link = NAME, offset = [x, y, z] } "
        "(offset [m] in the link's frame; optional name)"
    )
    if not isinstance(value, list) or len(value) != 2:
        raise _bad("feet", value, allowed)
    names: list[str] = []
    links: list[tuple[str, str, Any]] = []
    for index, foot in enumerate(value):
        if isinstance(foot, str) and foot:
            names.append(foot)
            continue
        if not isinstance(foot, dict) or set(foot) - {"link", "offset", "name"}:
            raise _bad("feet", value, allowed)
        link, offset = foot.get("link"), foot.get("offset", [0.0, 0.0, 0.0])
        name = foot.get("name", f"foot_{index + 1}")
        if not (isinstance(link, str) and link and isinstance(name, str) and name):
            raise _bad("feet", value, allowed)
        if not (isinstance(offset, list) and len(offset) == 3 and all(map(_finite, offset))):
            raise _bad("feet", value, allowed)
        names.append(name)
        links.append((name, link, tuple(float(v) for v in offset)))
    return (names[0], names[1]), tuple(links)


def _finite(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def load_description(path: str | Path, urdf_joints: Sequence[str] = ()) -> BipedDescription:
    """Read and validate a TOML robot description (types, then the names it refers to).

    Args:
        path: The TOML file.
        urdf_joints: The URDF's joints that are not fixed, in the file's order: without
            ``actuated_joints`` every one of them but the base joints is actuated.

    Raises:
        UrdfParseError: The file is not readable UTF-8 TOML.
        NotPlanarBipedError: A key is unknown or malformed, or names an unknown joint.
    """
    try:
        data: dict[str, Any] = tomllib.loads(read_input_text(path))
    except OSError as error:
        reason = error.strerror or str(error)
        raise UrdfParseError(str(path), f"robot description: {reason}") from None
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as error:
        raise UrdfParseError(str(path), f"robot description: {error}") from None
    except RecursionError:
        raise UrdfParseError(str(path), "robot description: nested too deeply") from None
    except ValueError as error:  # a number tomllib cannot convert (a 5001-digit integer)
        raise UrdfParseError(str(path), f"robot description: {error}") from None
    unknown = sorted(set(data) - KEYS)
    if unknown:
        raise NotPlanarBipedError(f"description key {unknown[0]!r}", "unknown key",
                                  f"one of {sorted(KEYS)}")  # fmt: skip
    wanted = "the actuated joints (any order: the stance coordinates follow it)"
    base = _names(data, "base_joints", DEFAULT_BASE_JOINTS, 3)
    default = [j for j in urdf_joints if j not in base]  # all other joints, the file's order
    if "actuated_joints" not in data and not default:
        raise NotPlanarBipedError("actuated_joints", "missing", wanted)
    actuated = _names(data, "actuated_joints", default)
    if not actuated:
        raise _bad("actuated_joints", [], wanted)
    feet, foot_links = _feet(data.get("feet", list(DEFAULT_FEET)))
    hips = _names(data, "hips", ())
    overlap = sorted(set(base) & set(actuated))
    if overlap:
        allowed = f"joints other than the base joints ({overlap[0]!r} is a base joint)"
        raise _bad("actuated_joints", list(actuated), allowed)
    coordinates = [*actuated, base[2]]
    swap = list(range(len(coordinates)))
    pairs = data.get("swap", _conventional_pairs(actuated))
    if not isinstance(pairs, list):
        raise _bad("swap", pairs, "a list of [joint, joint] pairs")
    for pair in pairs:
        if not isinstance(pair, list) or len(pair) != 2 or any(j not in actuated for j in pair):
            raise NotPlanarBipedError(f"swap pair {pair}", "unknown joints",
                                      f"pairs of actuated joints {list(actuated)}")  # fmt: skip
        a, b = (actuated.index(j) for j in pair)
        swap[a], swap[b] = b, a
    custom = _custom_couplings(data.get("custom_couplings", {}), actuated, swap)
    kinds = [*COUPLING_KINDS, *(name for name, _ in custom)]
    couplings = _names(data, "couplings", COUPLING_KINDS, what="coupling kinds")
    if "couplings" not in data:  # the default offers the robot's own couplings too
        couplings = (*couplings, *(name for name, _ in custom))
    unknown_kinds = [c for c in couplings if c not in kinds]
    if unknown_kinds:
        raise _bad("couplings", list(couplings), f"coupling kinds out of {kinds}")
    theta_map = data.get("theta", {})
    if not isinstance(theta_map, dict):
        raise _bad("theta", theta_map, f"a table of coefficients on {coordinates}")
    for name, value in theta_map.items():
        if name not in coordinates or not _finite(value):
            raise NotPlanarBipedError(f"theta coefficient {name!r}", repr(value),
                                      f"finite numbers on {coordinates}")  # fmt: skip
    theta = tuple(float(theta_map.get(name, 0.0)) for name in coordinates) if theta_map else ()
    limit_map = data.get("joint_limits", {})
    if not isinstance(limit_map, dict):
        raise _bad("joint_limits", limit_map, "a table joint = [lower, upper] [rad]")
    for name, bounds in limit_map.items():
        if not (isinstance(bounds, list) and len(bounds) == 2 and all(map(_finite, bounds))):
            raise NotPlanarBipedError(f"joint limit of {name!r}", repr(bounds),
                                      "[lower, upper], two finite angles [rad]")  # fmt: skip
    limits = tuple((name, float(lo), float(hi)) for name, (lo, hi) in limit_map.items())
    transmissions = _transmissions(data.get("transmissions", {}))
    clearance = data.get("foot_clearance", 0.0)
    if not _finite(clearance) or clearance < 0.0:
        raise _bad("foot_clearance", clearance, "a finite height >= 0 [m]")
    return BipedDescription(
        base_joints=(base[0], base[1], base[2]),
        actuated_joints=actuated,
        feet=feet,
        swap=tuple(swap),
        theta=theta,
        hips=hips,
        joint_limits=limits,
        foot_clearance=float(clearance),
        couplings=couplings,
        foot_links=foot_links,
        transmissions=transmissions,
        custom_couplings=custom,
    )


#: A custom coupling's name: its tag in topology names (``lin-NAME``), not a built-in tag.
_TAG = re.compile(r"^[a-z][a-z0-9]{1,7}$")
_BUILT_IN_TAGS = ("ll", "tl", "kn", "ts", "ss")


def _custom_couplings(
    table: Any, actuated: tuple[str, ...], swap: list[int]
) -> tuple[tuple[str, tuple[tuple[float, ...], ...]], ...]:
    """``NAME = { weights = { joint = w, ... }, between_legs = false }``: phi = sum w q of
    the joints named (leg 1's; a pair mirrored onto leg 2 by the leg swap ``swap``, the
    permutation of the stance coordinates), or with ``between_legs = true`` one spring on
    phi as given."""
    wanted = ("a table NAME = { weights = { joint = w }, between_legs = false } (NAME 2-8 "
              "lowercase letters or digits, not ll, tl, kn, ts, ss)")  # fmt: skip
    if not isinstance(table, dict):
        raise _bad("custom_couplings", table, wanted)
    out = []
    for name, entry in table.items():
        where = f"custom coupling {name!r}"
        if not _TAG.match(name) or name in _BUILT_IN_TAGS or not isinstance(entry, dict):
            raise NotPlanarBipedError(where, repr(entry), wanted)
        weights, between = entry.get("weights"), entry.get("between_legs", False)
        if (
            set(entry) - {"weights", "between_legs"}
            or not isinstance(weights, dict)
            or not weights
            or not isinstance(between, bool)
            or any(j not in actuated or not _finite(w) for j, w in weights.items())
        ):
            allowed = f"weights on the actuated joints {list(actuated)}"
            raise NotPlanarBipedError(where, repr(entry), allowed)
        row = tuple(float(weights.get(j, 0.0)) for j in actuated)
        mirrored = tuple(row[swap[i]] for i in range(len(actuated)))
        out.append((name, (row,) if between else (row, mirrored)))
    return tuple(out)


def _transmissions(table: Any) -> tuple[tuple[str, float, float], ...]:
    """``joint = { gear_ratio = N, rotor_inertia = J_m }`` entries (either key optional:
    ratio 1, inertia 0)."""
    wanted = "a table joint = { gear_ratio = N, rotor_inertia = J_m [kg m^2] }"
    if not isinstance(table, dict):
        raise _bad("transmissions", table, wanted)
    out = []
    for joint, entry in table.items():
        if not isinstance(entry, dict) or set(entry) - {"gear_ratio", "rotor_inertia"}:
            raise NotPlanarBipedError(f"transmission of {joint!r}", repr(entry), wanted)
        ratio, inertia = entry.get("gear_ratio", 1.0), entry.get("rotor_inertia", 0.0)
        if not (_finite(ratio) and _finite(inertia)):
            raise NotPlanarBipedError(f"transmission of {joint!r}", repr(entry),
                                      "finite numbers")  # fmt: skip
        out.append((joint, float(ratio), float(inertia)))
    return tuple(out)
