"""Which parts of a URDF model play which role in a planar point-foot biped.

A :class:`BipedDescription` names the planar base joints, the actuated joints (in URDF
order), the two foot frames, the leg-swap permutation applied at impact (Eqs. 26/28) and
the phase variable theta as a linear combination of the stance coordinates (Eq. 8).

Stance coordinates are ``q = (q_J, q_A)``: the actuated joint angles in the order of
``actuated_joints``, then the absolute trunk angle ``q_A`` (the base pitch). All values are
URDF joint angles [rad]; for the bundled robot the paper's angles are q_i = hip_i + pi
(joints) and theta_paper = theta + pi.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from hzdwalk.robot.exceptions import NotPlanarBipedError

#: Joint names of the planar floating base, in the required order.
DEFAULT_BASE_JOINTS = ("base_x", "base_z", "base_pitch")
#: Foot frame names of the naming convention.
DEFAULT_FEET = ("foot_1", "foot_2")


@dataclass(frozen=True)
class BipedDescription:
    """Roles of the joints and frames of a planar biped.

    Attributes:
        base_joints: Names of the prismatic-x, prismatic-z and pitch joints of the base.
        actuated_joints: Names of the actuated joints, in the order of the stance coordinates
            (any order of the URDF's non-base joints; the conventions use the URDF's).
        feet: Names of the stance-foot frame (leg 1) and swing-foot frame (leg 2).
        swap: Permutation of the stance coordinates at impact: ``q_plus = q_minus[swap]``.
        theta: Coefficients c_theta with ``theta = theta @ q`` on stance coordinates; empty:
            derived from the kinematics when the robot loads (the stance hip-foot line,
            linearized about the zero pose: :meth:`robot.PlanarBiped.kinematic_theta`).
        hips: The trunk-to-leg joints of leg 1 and leg 2, where leg-leg and trunk-leg
            couplings act; the first actuated joint and its swap partner when empty.
        joint_limits: ``(joint, lower, upper)`` limits along the gait [rad] (e.g. knees).
        foot_clearance: Minimum swing-foot height at mid-step [m]; 0 for robots that
            cannot lift the foot (kneeless), whose scuffing is not modelled.
        couplings: Coupling topologies that make sense for this robot.
        foot_links: Feet given as a point on a link: ``(frame name, link, offset)``, the
            offset [m] in the link's frame; the frames are added to the model on loading.
        transmissions: ``(joint, gear ratio N, rotor inertia J_m [kg m^2])`` per driven
            joint, replacing the URDF's ``<transmission>`` of that joint; the reflected
            inertia N^2 J_m enters the mass matrix.
        custom_couplings: The robot's own couplings ``(name, rows)``: the rows w of
            ``phi = w @ q_J`` (toolkit angles), one (a spring between the legs) or two (a
            mirrored pair); each name is also its tag in topology names (``lin-NAME``).
    """

    base_joints: tuple[str, str, str]
    actuated_joints: tuple[str, ...]
    feet: tuple[str, str]
    swap: tuple[int, ...]
    theta: tuple[float, ...]
    hips: tuple[str, ...] = ()
    joint_limits: tuple[tuple[str, float, float], ...] = ()
    foot_clearance: float = 0.0
    couplings: tuple[str, ...] = ("leg_leg", "trunk_leg")
    foot_links: tuple[tuple[str, str, tuple[float, float, float]], ...] = ()
    transmissions: tuple[tuple[str, float, float], ...] = ()
    custom_couplings: tuple[tuple[str, tuple[tuple[float, ...], ...]], ...] = ()

    def __post_init__(self) -> None:
        n = len(self.actuated_joints) + 1
        if sorted(self.swap) != list(range(n)):
            raise NotPlanarBipedError(
                "leg-swap map", f"{list(self.swap)}", f"a permutation of 0..{n - 1}"
            )
        if self.swap[-1] != n - 1:
            raise NotPlanarBipedError(
                "leg-swap map",
                f"trunk angle moved to index {self.swap[-1]}",
                "the trunk angle (last stance coordinate) mapped to itself",
            )
        if self.theta == ():  # from the kinematics, once the robot is loaded
            pass
        elif len(self.theta) != n or not np.all(np.isfinite(self.theta)):
            raise NotPlanarBipedError(
                "theta coefficients", f"{list(self.theta)}", f"{n} finite numbers"
            )
        elif self.theta[-1] == 0.0:
            raise NotPlanarBipedError(
                "theta coefficients",
                "no trunk-angle component",
                "theta independent of the actuated joints (non-zero last coefficient)",
            )

        if not self.hips:
            first = self.actuated_joints[0]
            object.__setattr__(self, "hips", (first, self.actuated_joints[self.swap[0]]))
        for name, lower, upper in self.joint_limits:
            if name not in self.actuated_joints or not lower < upper:
                raise NotPlanarBipedError(
                    f"joint limit of {name!r}",
                    f"[{lower}, {upper}]",
                    f"an actuated joint ({list(self.actuated_joints)}) with lower < upper",
                )
        unknown = [h for h in self.hips if h not in self.actuated_joints]
        if len(self.hips) != 2 or unknown:
            raise NotPlanarBipedError(
                "hip joints",
                f"{list(self.hips)}",
                f"two of the actuated joints {list(self.actuated_joints)}",
            )

    def folded(self, joints: Sequence[str]) -> BipedDescription:
        """The description in the toolkit's angles of joints whose URDF axis was ``0 1 0``.

        Their angle is minus the URDF's, so their theta coefficient and limits change sign
        (:mod:`robot.urdf_normalization`).
        """
        coordinates = [*self.actuated_joints, self.base_joints[2]]
        pairs = zip(coordinates, self.theta, strict=True) if self.theta else ()
        theta = tuple(-c if name in joints else c for name, c in pairs)
        limits = tuple(
            (name, -hi, -lo) if name in joints else (name, lo, hi)
            for name, lo, hi in self.joint_limits
        )
        signs = [-1.0 if name in joints else 1.0 for name in self.actuated_joints]
        custom = tuple(
            (name, tuple(tuple(s * w for s, w in zip(signs, row, strict=True)) for row in rows))
            for name, rows in self.custom_couplings
        )
        return replace(self, theta=theta, joint_limits=limits, custom_couplings=custom)

    @property
    def hip_indices(self) -> tuple[int, int]:
        """Positions of the two hip joints within q_J."""
        return (self.actuated_joints.index(self.hips[0]), self.actuated_joints.index(self.hips[1]))

    @property
    def n_actuated(self) -> int:
        """Number of actuated joints n_J."""
        return len(self.actuated_joints)

    @property
    def swap_matrix(self) -> np.ndarray:
        """The switching matrix R with ``q_plus = R @ q_minus`` (Eq. 26)."""
        n = len(self.swap)
        matrix = np.zeros((n, n))
        matrix[np.arange(n), self.swap] = 1.0
        return matrix

    @property
    def H(self) -> np.ndarray:
        """Coordinate change ``(q_J, theta) = H q`` (Eq. 9)."""
        n = len(self.swap)
        matrix = np.eye(n)
        matrix[-1] = self.theta
        return matrix


def leg_partner(name: str, names: Sequence[str]) -> str | None:
    """The name with leg index 1 and 2 exchanged (``hip_1`` <-> ``hip_2``), if present."""
    swapped = re.sub(
        r"(?<![0-9])([12])(?![0-9])", lambda m: "2" if m.group(1) == "1" else "1", name
    )
    return swapped if swapped in names and swapped != name else None


def description_from_conventions(
    actuated_joints: Sequence[str],
    leg_1_joints: Sequence[str],
    base_joints: tuple[str, str, str] = DEFAULT_BASE_JOINTS,
    feet: tuple[str, str] = DEFAULT_FEET,
) -> BipedDescription:
    """Derive a description from naming conventions.

    Leg indices are the digits 1 and 2 in joint names (``hip_1``/``hip_2``); the hips are
    the first joints from the trunk to each foot; theta is left to the kinematics (the
    stance hip-foot line, :meth:`robot.PlanarBiped.kinematic_theta`: for a kneeless leg
    the trunk angle plus the hip), so legs with knees need no explicit theta either.

    Args:
        actuated_joints: Actuated joint names in URDF order.
        leg_1_joints: The actuated joints on the chain from the trunk to foot 1.
        base_joints: Base joint names.
        feet: Foot frame names.

    Returns:
        The derived description.

    Raises:
        NotPlanarBipedError: When a joint has no leg-2 partner.
    """
    names = list(actuated_joints)
    swap = []
    for name in names:
        partner = leg_partner(name, names)
        if partner is None:
            raise NotPlanarBipedError(
                f"joint {name!r}",
                "no partner on the other leg",
                "actuated joints named with leg index 1/2 (hip_1 <-> hip_2)",
            )
        swap.append(names.index(partner))
    swap.append(len(names))
    return BipedDescription(
        base_joints=base_joints,
        actuated_joints=tuple(names),
        feet=feet,
        swap=tuple(swap),
        theta=(),  # from the kinematics (the stance hip-foot line) when the robot loads
        hips=(leg_1_joints[0], names[swap[names.index(leg_1_joints[0])]]),
    )
