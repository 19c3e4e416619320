"""Planar biped URDFs as others write them, rewritten to the form the toolkit reads.

Rewrites of the XML before Pinocchio parses it (Pinocchio itself adds a root joint
on request; here the planar base is added the same way), each reported in a note:

* a revolute or continuous joint about ``0 1 0`` is folded to ``0 -1 0`` with its limits
  negated: the toolkit's angle of that joint is minus its URDF angle (the physical motion,
  and so every result, is the same);
* a ``continuous`` joint becomes ``revolute`` with limits of +-1000 rad (one coordinate,
  no wrap-around; Pinocchio would give it two, cos and sin);
* a revolute or prismatic joint without ``<limit>``, or without its bounds, effort or
  velocity (which Drake and yourdfpy accept), gets them: unbounded, no effort or velocity
  limit;
* a child element repeated identically (an ``<axis>`` twice) is read once;
* a ``planar`` joint of the x-z plane (Drake's planar base) becomes the three base joints;
* a link with mass welded to another by a fixed joint is reported: Pinocchio merges its
  inertia into the body it is fixed to, as it does for massless links between joints;
* a root link without base joints (the trunk, as most robot URDFs have it) gets the planar
  base of :data:`robot.biped_description.DEFAULT_BASE_JOINTS` added above it: prismatic x,
  prismatic z, then pitch about ``0 -1 0`` at the root link's origin.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from hzdwalk.robot.biped_description import DEFAULT_BASE_JOINTS
from hzdwalk.robot.exceptions import NotPlanarBipedError

#: Limits given to a continuous joint [rad] (effectively none; no wrap-around).
CONTINUOUS_LIMIT = 1000.0
_AXIS_PLUS_Y = np.array([0.0, 1.0, 0.0])


@dataclass(frozen=True)
class NormalizedUrdf:
    """The rewritten URDF text and what was changed.

    Attributes:
        xml: URDF text for Pinocchio.
        folded: Joints whose axis was folded from ``0 1 0`` (toolkit angle = -URDF angle).
        notes: One line per change, for ``biped info``.
        movable_joints: The joints that are not fixed, in the file's order.
        transmissions: ``(joint, gear ratio, rotor inertia [kg m^2])`` of each joint a
            ``<transmission>`` drives (ROS ``mechanicalReduction``, Drake
            ``drake:gear_ratio`` and ``drake:rotor_inertia``; ratio 1, inertia 0 if absent).
    """

    xml: str
    folded: tuple[str, ...]
    notes: tuple[str, ...]
    movable_joints: tuple[str, ...] = ()
    transmissions: tuple[tuple[str, float, float], ...] = ()


def _axis(joint: ET.Element) -> np.ndarray:
    element = joint.find("axis")
    text = element.get("xyz", "1 0 0") if element is not None else "1 0 0"  # URDF default
    try:
        return np.array([float(v) for v in text.split()], dtype=float)
    except ValueError:
        return np.full(3, np.nan)  # reported by the validation of the parsed model


def _fold_axis(joint: ET.Element) -> None:
    """Axis 0 1 0 -> 0 -1 0; limits [lo, hi] -> [-hi, -lo]."""
    axis = joint.find("axis")
    assert axis is not None
    axis.set("xyz", "0 -1 0")
    limit = joint.find("limit")
    if limit is not None and "lower" in limit.attrib and "upper" in limit.attrib:
        lower, upper = float(limit.get("lower", "0")), float(limit.get("upper", "0"))
        limit.set("lower", repr(-upper))
        limit.set("upper", repr(-lower))


def _unbounded_revolute(joint: ET.Element) -> None:
    joint.set("type", "revolute")
    limit = joint.find("limit")
    if limit is None:
        limit = ET.SubElement(joint, "limit", effort="0", velocity="0")
    limit.set("lower", repr(-CONTINUOUS_LIMIT))
    limit.set("upper", repr(CONTINUOUS_LIMIT))
    limit.attrib.setdefault("effort", "0")
    limit.attrib.setdefault("velocity", "0")


def _complete_limit(joint: ET.Element) -> list[str]:
    """A revolute or prismatic joint's ``<limit>`` completed as Drake and yourdfpy read it:
    a missing element or bound means unbounded (+-:data:`CONTINUOUS_LIMIT`), a missing
    effort or velocity no limit (0, as for a continuous joint). Returns what was added."""
    limit = joint.find("limit")
    added = []
    if limit is None:
        limit = ET.SubElement(joint, "limit")
        added.append("<limit>")
    for key, value in (
        ("lower", -CONTINUOUS_LIMIT),
        ("upper", CONTINUOUS_LIMIT),
        ("effort", 0.0),
        ("velocity", 0.0),
    ):
        if key not in limit.attrib:
            limit.set(key, repr(value))
            if added != ["<limit>"]:
                added.append(key)
    return added


def _drop_identical_duplicates(element: ET.Element) -> list[str]:
    """Remove children that repeat an earlier child exactly (tag, attributes, content), as
    lenient parsers ignore them; returns the tags removed."""
    seen: set[bytes] = set()
    removed = []
    for child in list(element):
        tail, child.tail = child.tail, None  # the whitespace after it is not its content
        key = ET.tostring(child)
        child.tail = tail
        if key in seen:
            element.remove(child)
            removed.append(child.tag)
        seen.add(key)
    return removed


def _add_planar_base(root: ET.Element, top: str) -> str:
    """world -> prismatic x -> prismatic z -> pitch (0 -1 0) -> ``top``; the new root's name."""
    links = {link.get("name") for link in root.findall("link")}
    world = next(n for n in ("world", "hzd_world", "hzd_base_world") if n not in links)
    x_name, z_name, pitch_name = DEFAULT_BASE_JOINTS
    chain = [
        (x_name, "prismatic", "1 0 0", world, f"{x_name}_link"),
        (z_name, "prismatic", "0 0 1", f"{x_name}_link", f"{z_name}_link"),
        (pitch_name, "revolute", "0 -1 0", f"{z_name}_link", top),
    ]
    for name in (world, f"{x_name}_link", f"{z_name}_link"):
        root.insert(0, ET.Element("link", name=name))
    for name, kind, axis, parent, child in chain:
        joint = ET.SubElement(root, "joint", name=name, type=kind)
        ET.SubElement(joint, "parent", link=parent)
        ET.SubElement(joint, "child", link=child)
        ET.SubElement(joint, "origin", xyz="0 0 0", rpy="0 0 0")
        ET.SubElement(joint, "axis", xyz=axis)
        bound = repr(CONTINUOUS_LIMIT)
        ET.SubElement(joint, "limit", effort="0", velocity="0", lower="-" + bound, upper=bound)
    return world


def _split_planar(root: ET.Element, joint: ET.Element) -> None:
    """A ``planar`` joint of the x-z plane (normal ``0 +-1 0``, as Drake writes a planar
    base) replaced by the three base joints: prismatic x, prismatic z, pitch (0 -1 0)."""
    name = joint.get("name", "?")
    axis = _axis(joint) if joint.find("axis") is not None else np.array([1.0, 0.0, 0.0])
    if not np.allclose(np.abs(axis), [0.0, 1.0, 0.0], atol=1e-9):
        raise NotPlanarBipedError(
            f"planar joint {name!r}",
            f"normal {np.round(axis, 3).tolist()}",
            "the x-z plane (axis 0 1 0 or 0 -1 0)",
        )
    parent, child = joint.find("parent"), joint.find("child")
    if parent is None or child is None:
        raise NotPlanarBipedError(f"planar joint {name!r}", "no parent or child", "both")
    origin = joint.find("origin")
    x_name, z_name, pitch_name = DEFAULT_BASE_JOINTS
    chain = [
        (x_name, "prismatic", "1 0 0", parent.get("link"), f"{x_name}_link"),
        (z_name, "prismatic", "0 0 1", f"{x_name}_link", f"{z_name}_link"),
        (pitch_name, "revolute", "0 -1 0", f"{z_name}_link", child.get("link")),
    ]
    root.remove(joint)
    for link in (f"{x_name}_link", f"{z_name}_link"):
        root.append(ET.Element("link", name=link))
    for index, (joint_name, kind, joint_axis, parent_link, child_link) in enumerate(chain):
        base = ET.SubElement(root, "joint", name=joint_name, type=kind)
        ET.SubElement(base, "parent", link=str(parent_link))
        ET.SubElement(base, "child", link=str(child_link))
        if index == 0 and origin is not None:
            base.append(origin)
        else:
            ET.SubElement(base, "origin", xyz="0 0 0", rpy="0 0 0")
        ET.SubElement(base, "axis", xyz=joint_axis)
        bound = repr(CONTINUOUS_LIMIT)
        ET.SubElement(base, "limit", effort="0", velocity="0", lower="-" + bound, upper=bound)


def _welded_masses(root: ET.Element, joints: list[ET.Element]) -> list[str]:
    """Notes on links with mass welded to another by a fixed joint: Pinocchio merges their
    inertia into the moving body they are fixed to (as Drake welds them)."""
    massive = set()
    for link in root.findall("link"):
        mass = link.find("inertial/mass")
        try:
            if mass is not None and float(mass.get("value", "0")) > 0.0:
                massive.add(link.get("name"))
        except ValueError:  # reported by the parser
            continue
    notes = []
    for joint in joints:
        child, parent = joint.find("child"), joint.find("parent")
        if joint.get("type") != "fixed" or child is None or parent is None:
            continue
        if child.get("link") in massive:
            notes.append(
                f"link {child.get('link')!r}: welded to {parent.get('link')!r} by fixed "
                f"joint {joint.get('name', '?')!r}, its mass merged into that body"
            )
    return notes


def _local(tag: str) -> str:
    """An element's name without its XML namespace (``{http://drake.mit.edu}gear_ratio``)."""
    return tag.rsplit("}", 1)[-1].split(":")[-1]


def _transmission_value(element: ET.Element, names: tuple[str, ...]) -> str | None:
    """The value of the first descendant named one of ``names`` (text or ``value``)."""
    for child in element.iter():
        if _local(child.tag) in names:
            return child.get("value", (child.text or "").strip())
    return None


def _transmissions(root: ET.Element) -> list[tuple[str, float, float]]:
    """``(joint, gear ratio, rotor inertia)`` of each ``<transmission>`` of one joint."""
    out = []
    for element in root.findall("transmission"):
        joints = [j.get("name") for j in element.findall("joint")]
        name = element.get("name", "?")
        if len(joints) != 1 or not joints[0]:
            raise NotPlanarBipedError(
                f"transmission {name!r}", f"joints {joints}", "one named joint (simple)"
            )
        values = []
        for key, names, default in (
            ("gear ratio", ("mechanicalReduction", "mechanical_reduction", "gear_ratio"), 1.0),
            ("rotor inertia", ("rotor_inertia",), 0.0),
        ):
            text = _transmission_value(element, names)
            try:
                values.append(default if text is None else float(text))
            except ValueError:
                raise NotPlanarBipedError(
                    f"{key} of transmission {name!r}", repr(text), "a number"
                ) from None
        out.append((str(joints[0]), values[0], values[1]))
    return out


def _add_foot(root: ET.Element, name: str, link: str, offset: tuple[float, ...]) -> None:
    """A foot frame as a massless link fixed to ``link`` at ``offset`` [m]."""
    links = {element.get("name") for element in root.findall("link")}
    if link not in links:
        raise NotPlanarBipedError(
            f"foot {name!r}", f"link {link!r} not in the URDF", "a link of the model"
        )
    if name in links:
        raise NotPlanarBipedError(
            f"foot {name!r}", "a link of that name exists", "a new frame name (key 'name')"
        )
    root.append(ET.Element("link", name=name))
    joint = ET.SubElement(root, "joint", name=f"{name}_joint", type="fixed")
    ET.SubElement(joint, "parent", link=link)
    ET.SubElement(joint, "child", link=name)
    ET.SubElement(joint, "origin", xyz=" ".join(repr(float(v)) for v in offset), rpy="0 0 0")


def normalize_urdf(
    root: ET.Element, foot_links: tuple[tuple[str, str, tuple[float, float, float]], ...] = ()
) -> NormalizedUrdf:
    """Rewrite a parsed URDF (``<robot>`` element, modified in place) for the toolkit.

    Args:
        root: The URDF's ``<robot>`` element.
        foot_links: Feet given as ``(frame name, link, offset [m])`` to add as frames.

    Raises:
        NotPlanarBipedError: A foot's link does not exist or its name is taken; a joint
            mimics another.
    """
    notes: list[str] = []
    transmissions = _transmissions(root)
    for element in root.findall("transmission"):  # Pinocchio reads none of it
        root.remove(element)
    for name, link, offset in foot_links:
        _add_foot(root, name, link, offset)
        notes.append(f"foot {name!r}: point {list(offset)} m on link {link!r}")
    folded: list[str] = []
    for element in [*root.findall("link"), *root.findall("joint")]:
        for tag in _drop_identical_duplicates(element):
            notes.append(
                f"{element.tag} {element.get('name', '?')!r}: a repeated identical <{tag}> ignored"
            )
    for joint in [j for j in root.findall("joint") if j.get("type") == "planar"]:
        _split_planar(root, joint)
        notes.append(
            f"joint {joint.get('name', '?')!r}: planar (x-z), read as "
            f"{', '.join(DEFAULT_BASE_JOINTS)}"
        )
    joints = list(root.findall("joint"))
    for joint in joints:
        name, kind = joint.get("name", "?"), joint.get("type", "")
        mimic = joint.find("mimic")
        if mimic is not None:  # Pinocchio would read it as an independent joint
            raise NotPlanarBipedError(
                f"joint {name!r}",
                f"<mimic joint={mimic.get('joint')!r}> (it follows another joint)",
                "independent joints: every joint but the base is actuated on its own",
            )
        if kind in ("revolute", "prismatic"):
            added = _complete_limit(joint)
            if added:
                what = (
                    "no <limit>" if added == ["<limit>"] else f"<limit> without {', '.join(added)}"
                )
                notes.append(
                    f"joint {name!r}: {what}, read as unbounded (no effort or velocity limit)"
                )
        if kind not in ("revolute", "continuous"):
            continue
        if kind == "continuous":
            _unbounded_revolute(joint)
            notes.append(f"joint {name!r}: continuous, read as revolute without limits")
        if np.allclose(_axis(joint), _AXIS_PLUS_Y, atol=1e-9):
            _fold_axis(joint)
            folded.append(name)
            notes.append(f"joint {name!r}: axis 0 1 0 folded to 0 -1 0 (its angle is -URDF's)")
    notes += _welded_masses(root, joints)
    names = {joint.get("name") for joint in joints}
    children = {c.get("link") for joint in joints for c in joint.findall("child")}
    roots = [link.get("name") for link in root.findall("link") if link.get("name") not in children]
    has_base = any(joint.get("type") in ("prismatic", "planar") for joint in joints)
    if not has_base and len(roots) == 1 and not names & set(DEFAULT_BASE_JOINTS):
        top = str(roots[0])
        _add_planar_base(root, top)
        notes.append(f"root link {top!r} without base joints: planar base x, z, pitch added")
    movable = tuple(str(j.get("name")) for j in root.findall("joint") if j.get("type") != "fixed")
    return NormalizedUrdf(
        ET.tostring(root, encoding="unicode"),
        tuple(folded),
        tuple(notes),
        movable,
        tuple(transmissions),
    )
