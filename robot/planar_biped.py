"""A planar point-foot biped loaded from URDF into Pinocchio.

:class:`PlanarBiped` validates that a Pinocchio model is a planar x-z point-foot biped
(planar floating base ``base_x``, ``base_z``, ``base_pitch``, then revolute joints about
``0 -1 0``, two foot frames on disjoint legs) and answers the physics questions of the
stance and impact phases:

* stance phase with foot 1 pinned (Eqs. 1, 3, 17): reduced mass matrix M (CRBA), bias
  forces Q incl. gravity (RNEA), input matrix B, CoM, foot positions/velocities, the
  ground force on foot 1, and the angular momentum L1 about foot 1 (Eq. 11);
* impact of foot 2 with foot 1 lifting (Eqs. 18-29) on the full 5-coordinate model.

Stance coordinates are ``q = (q_J, q_A)`` (actuated joints in the description's order, then
the trunk pitch), in URDF joint angles [rad]. Full coordinates ``q_full`` are Pinocchio's ``q``.
Forces are those of the ground on the robot, in world x (forward) and z (up) [N].
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import os
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO

import numpy as np
import pinocchio as pin

from hzdwalk.robot.biped_description import (
    DEFAULT_BASE_JOINTS,
    DEFAULT_FEET,
    BipedDescription,
    description_from_conventions,
)
from hzdwalk.robot.biped_parameters import STANDARD_GRAVITY
from hzdwalk.robot.catalog import resolve_urdf
from hzdwalk.robot.elastic_coupling import ElasticCoupling, PassiveElements
from hzdwalk.robot.exceptions import (
    InvalidParameterError,
    MissingFrameError,
    NotPlanarBipedError,
    UrdfParseError,
    native_reason,
)
from hzdwalk.robot.input_file import read_input
from hzdwalk.robot.urdf_normalization import NormalizedUrdf, normalize_urdf

_XZ = slice(0, 3, 2)  # world x and z rows of a 3D vector (a view, no index list)
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class StanceTerms:
    """Stance-phase quantities at one state, foot 1 pinned at the origin.

    Attributes:
        M: Mass matrix in stance coordinates, shape (n, n) [kg m^2].
        h: Bias forces (Coriolis, centrifugal, gravity) Q of Eq. 1, shape (n,).
        com: CoM position (x, z) relative to foot 1 [m].
        com_jacobian: d com / d q, shape (2, n).
        com_velocity: CoM velocity [m/s].
        foot_2: Swing-foot position relative to foot 1 [m].
        foot_2_jacobian: d foot_2 / d q, shape (2, n).
        foot_2_velocity: Swing-foot velocity [m/s].
        force_matrix: A in ``F1 = A @ ddq + b``, shape (2, n).
        force_bias: b in ``F1 = A @ ddq + b``, shape (2,) [N].
    """

    M: np.ndarray
    h: np.ndarray
    com: np.ndarray
    com_jacobian: np.ndarray
    com_velocity: np.ndarray
    foot_2: np.ndarray
    foot_2_jacobian: np.ndarray
    foot_2_velocity: np.ndarray
    force_matrix: np.ndarray
    force_bias: np.ndarray


@dataclass(frozen=True)
class ImpactResult:
    """Outcome of the plastic impact of foot 2 (Eqs. 19-29), legs relabeled afterwards.

    Attributes:
        q_plus: Stance coordinates after relabeling, ``R @ q_minus`` (Eq. 28).
        dq_plus: Stance velocities after relabeling (Eq. 29) [rad/s].
        v_full_plus: Full-model velocity just after impact, before relabeling.
        impulse: Ground-on-robot impulse at foot 2, world (x, z) [N s].
        velocity_map: Delta_dq of Eq. 29, ``dq_plus = velocity_map @ dq_minus``.
        impulse_map: Delta_F2 of Eq. 24, ``impulse = impulse_map @ dq_minus``.
    """

    q_plus: np.ndarray
    dq_plus: np.ndarray
    v_full_plus: np.ndarray
    impulse: np.ndarray
    velocity_map: np.ndarray
    impulse_map: np.ndarray


def _joint_axis(joint: pin.JointModel) -> np.ndarray | None:
    """Axis of a 1-DoF revolute/prismatic Pinocchio joint in its frame, or None."""
    short = joint.shortname()
    for kind in ("R", "P"):
        for k, letter in enumerate("XYZ"):
            if short == f"JointModel{kind}{letter}":
                return np.eye(3)[k]
    if short.endswith("Unaligned"):
        return np.asarray(joint.extract().axis, dtype=float)
    return None


def _is_revolute_minus_y(joint: pin.JointModel) -> bool:
    axis = _joint_axis(joint)
    return (
        joint.shortname().startswith("JointModelR")
        and axis is not None
        and bool(np.allclose(axis, [0.0, -1.0, 0.0], atol=1e-9))
    )


def _is_prismatic(joint: pin.JointModel, axis_index: int) -> bool:
    axis = _joint_axis(joint)
    return (
        joint.shortname().startswith("JointModelP")
        and axis is not None
        and bool(np.allclose(axis, np.eye(3)[axis_index], atol=1e-9))
    )


#: Largest mass of one body [kg] and largest CoM offset [m] or inertia entry [kg m^2]:
#: far beyond any walking robot; beyond them the dynamics overflow.
MAX_BODY_MASS = 1e6
MAX_BODY_SIZE = 1e6
#: Deepest element nesting of a URDF (a real one has 3-4 levels).
MAX_URDF_DEPTH = 64
#: A joint limit this wide or wider cannot bind a step: it adds no rows [rad] (a full
#: turn, less a margin for +-pi written with five digits, +-3.14159).
FULL_TURN = 2.0 * np.pi - 1e-3
#: Largest gear ratio of a transmission [-].
MAX_GEAR_RATIO = 1e4


def frame_id(model: pin.Model, name: str) -> int:
    """The frame called ``name``: the link's (body) frame when a fixed joint has the same
    name (as some exporters write a foot), else the only one (Pinocchio alone refuses the
    ambiguity with "Several frames match the filter")."""
    matches = [i for i, frame in enumerate(model.frames) if frame.name == name]
    if len(matches) > 1:
        bodies = [i for i in matches if model.frames[i].type == pin.FrameType.BODY]
        if bodies:
            return bodies[0]
    if not matches:
        return int(model.getFrameId(name))
    return matches[0]


def _check_depth(path: Path, root: ET.Element) -> None:
    """Refuse absurd nesting before anything walks the tree recursively."""
    stack = [(root, 1)]
    while stack:
        element, depth = stack.pop()
        if depth > MAX_URDF_DEPTH:
            raise UrdfParseError(str(path), f"elements nested deeper than {MAX_URDF_DEPTH} levels")
        stack.extend((child, depth + 1) for child in element)


def _check_numbers(path: Path, root: ET.Element) -> None:
    """Refuse non-numeric or non-finite values in the links' and joints' numeric fields."""
    for element in root.iter():
        if element.tag not in ("mass", "inertia", "origin", "axis", "limit"):
            continue
        for key, text in element.attrib.items():
            for token in text.split():
                try:
                    value = float(token)
                except ValueError:
                    raise UrdfParseError(
                        str(path), f"<{element.tag} {key}={text!r}> is not a number"
                    ) from None
                if not np.isfinite(value):
                    owner = next(
                        (
                            e.get("name")
                            for e in root.iter()
                            if element in list(e.iter()) and e.tag in ("link", "joint")
                        ),
                        "?",
                    )
                    raise UrdfParseError(
                        str(path), f"{owner}: <{element.tag} {key}={text!r}> is not finite"
                    )


def _parser_reason(captured: IO[bytes]) -> str:
    """The URDF parser's own error line from its captured stderr ('' when none)."""
    captured.flush()
    captured.seek(0)
    lines = captured.read().decode("utf-8", "replace").splitlines()
    errors = [line.split("Error:", 1)[1].strip() for line in lines if "Error:" in line]
    return errors[0] if errors else ""


def read_urdf(
    path: Path, foot_links: tuple[tuple[str, str, tuple[float, float, float]], ...] = ()
) -> NormalizedUrdf:
    """Read, check and normalize a URDF (:mod:`robot.urdf_normalization`).

    Args:
        path: The URDF file.
        foot_links: Feet given as points on links (:attr:`BipedDescription.foot_links`).

    Raises:
        UrdfParseError: Not readable XML, not a ``<robot>``, or a non-finite number.
    """
    try:
        root = ET.fromstring(read_input(path))
    except OSError as error:
        raise UrdfParseError(str(path), f"cannot read ({error.strerror or error})") from None
    except ET.ParseError as error:
        raise UrdfParseError(str(path), f"not readable XML ({error})") from None
    if root.tag != "robot":
        raise UrdfParseError(str(path), f"root element is <{root.tag}>, expected <robot>")
    _check_depth(path, root)
    _check_numbers(path, root)
    return normalize_urdf(root, foot_links)


def _build_model(path: Path, urdf: NormalizedUrdf) -> pin.Model:
    """Parse a URDF with Pinocchio; parser chatter on stderr goes into the error instead."""
    with tempfile.TemporaryFile(mode="w+b") as captured:
        sys.stderr.flush()
        saved = os.dup(2)
        os.dup2(captured.fileno(), 2)
        try:
            model = pin.buildModelFromXML(urdf.xml)
        except (RuntimeError, ValueError) as error:
            message = native_reason(error)
            reason = _parser_reason(captured)
            message = message.replace("The XML stream", f"The file {path.name}")
            detail = f"{reason} ({message})" if reason else message
            raise UrdfParseError(str(path), detail) from None
        finally:
            os.dup2(saved, 2)
            os.close(saved)
    return model


class PlanarBiped:
    """A validated planar point-foot biped backed by a Pinocchio model.

    Args:
        model: Pinocchio model with the planar base and revolute joints about -y.
        description: Roles of joints and frames; derived from naming conventions when None.
        name: Display name (the bundled name or the URDF path).
        urdf_path: The URDF the model came from, if any.
        gravity: Standard gravity g [m/s^2], pointing along -z.

    Raises:
        NotPlanarBipedError: The model is not a planar x-z point-foot biped.
        MissingFrameError: A foot frame is absent.
        InvalidParameterError: A body has a non-finite or negative mass or inertia.
    """

    def __init__(
        self,
        model: pin.Model,
        description: BipedDescription | None = None,
        name: str = "",
        urdf_path: Path | None = None,
        gravity: float = STANDARD_GRAVITY,
        folded: Sequence[str] = (),
        transmissions: Sequence[tuple[str, float, float]] = (),
    ) -> None:
        self.model = model
        #: Joints whose URDF axis was 0 1 0 (toolkit angle = -URDF angle).
        self.folded_joints = tuple(folded)
        self.name = name or model.name
        #: What :mod:`robot.urdf_normalization` changed in the URDF (for ``biped info``).
        self.urdf_notes: tuple[str, ...] = ()
        self.urdf_path = urdf_path
        self.gravity = float(gravity)
        model.gravity.linear = np.array([0.0, 0.0, -self.gravity])
        self.data = model.createData()
        self._validate_inertias()
        self.description = self._validate_structure(description)
        self._validate_bodies()
        self.description = d = self._with_urdf_limits(self.description)
        #: Per driven joint ``(gear ratio N, rotor inertia J_m [kg m^2])``: the reflected
        #: inertia N^2 J_m is Pinocchio's armature of the joint (on M's diagonal).
        self.transmissions = self._apply_transmissions(transmissions)
        self.n = d.n_actuated + 1
        idx = {model.names[j]: model.joints[j].idx_v for j in range(1, model.njoints)}
        self.base_x_index, self.base_z_index, self.pitch_index = (idx[j] for j in d.base_joints)
        self.actuated_index = np.array([idx[j] for j in d.actuated_joints])
        #: Full-coordinate index of each stance coordinate (q_J..., q_A).
        self.stance_index = np.append(self.actuated_index, self.pitch_index)
        self.foot_frame_ids = tuple(frame_id(model, f) for f in d.feet)
        self._standing: np.ndarray | None = None
        self._validate_geometry()  # before theta is read off the kinematics
        if not d.theta:  # the description leaves theta to the kinematics
            # replace() runs the description's own checks on the derived theta
            self.description = d = dataclasses.replace(d, theta=self.kinematic_theta())
        theta_given = bool(description is not None and description.theta)
        self.total_mass = float(sum(inertia.mass for inertia in model.inertias))
        self.B = np.vstack([np.eye(d.n_actuated), np.zeros((1, d.n_actuated))])
        self._lower = np.tril_indices(model.nv, -1)
        self._base_rows = np.array([self.base_x_index, self.base_z_index])
        #: T of :meth:`stance_embedding` without its base rows (which depend on q).
        self._embedding = np.zeros((model.nv, self.n))
        self._embedding[self.stance_index, np.arange(self.n)] = 1.0
        self._check_mass_matrix()
        self._validate_swap()
        if theta_given:
            self._check_theta()

    # ------------------------------------------------------------------ loading
    @classmethod
    def from_urdf(
        cls, robot: str | Path, description: BipedDescription | None = None
    ) -> PlanarBiped:
        """Load a biped from a bundled name, an example-robot-data name or a URDF path.

        Args:
            robot: ``bauer2015``, a URDF path, or an example-robot-data robot name.
            description: Roles of joints/frames; derived from naming conventions when None.

        Returns:
            The validated biped.
        """
        path = resolve_urdf(robot)
        beside = path.with_suffix(".toml")
        urdf = read_urdf(path)
        if description is None and os.path.lexists(beside):  # a FIFO or folder is refused
            from hzdwalk.robot.description_file import load_description

            description = load_description(beside, urdf.movable_joints)
        if description is not None and description.foot_links:
            urdf = read_urdf(path, description.foot_links)
        if description is not None and urdf.folded:
            description = description.folded(urdf.folded)
        model = _build_model(path, urdf)
        biped = cls(
            model,
            description,
            name=str(robot),
            urdf_path=path,
            folded=urdf.folded,
            transmissions=urdf.transmissions,
        )
        biped.urdf_notes = urdf.notes
        return biped

    def _apply_transmissions(
        self, from_urdf: Sequence[tuple[str, float, float]]
    ) -> dict[str, tuple[float, float]]:
        """The URDF's transmissions, replaced joint by joint by the description's, checked
        and entered as Pinocchio's armature ``N^2 J_m`` of each joint."""
        d = self.description
        merged = {joint: (ratio, inertia) for joint, ratio, inertia in from_urdf}
        merged.update({joint: (ratio, inertia) for joint, ratio, inertia in d.transmissions})
        for joint, (ratio, inertia) in merged.items():
            where = f"transmission of joint {joint!r}"
            if joint not in d.actuated_joints:
                raise NotPlanarBipedError(where, "not an actuated joint",
                                          f"one of {list(d.actuated_joints)}")  # fmt: skip
            if not (math.isfinite(ratio) and 0.0 < abs(ratio) <= MAX_GEAR_RATIO):
                raise InvalidParameterError(
                    f"gear ratio of the {where}", ratio, f"0 < |N| <= {MAX_GEAR_RATIO:g}"
                )
            if not (math.isfinite(inertia) and 0.0 <= inertia <= MAX_BODY_SIZE):
                raise InvalidParameterError(
                    f"rotor inertia of the {where}", inertia, f"in [0, {MAX_BODY_SIZE:g}] kg m^2"
                )
            self.model.armature[self.model.joints[self.model.getJointId(joint)].idx_v] = (
                ratio**2 * inertia
            )
        return merged

    def _with_urdf_limits(self, description: BipedDescription) -> BipedDescription:
        """The description with the URDF's ``<limit>`` of every actuated joint it gives none.

        A limit spanning a full turn or more (``upper - lower >= 2 pi``: the bundled robots'
        hips, a continuous joint, a limit the file left out) cannot bind a step and adds no
        rows; the description's own ``joint_limits`` take precedence joint by joint.
        """
        given = {name for name, _, _ in description.joint_limits}
        added = []
        for name in description.actuated_joints:
            index = self.model.joints[self.model.getJointId(name)].idx_q
            lower = float(self.model.lowerPositionLimit[index])
            upper = float(self.model.upperPositionLimit[index])
            if name not in given and lower < upper and upper - lower < FULL_TURN:
                added.append((name, lower, upper))
        if not added:
            return description
        return dataclasses.replace(
            description, joint_limits=description.joint_limits + tuple(added)
        )

    def standing_pose(self) -> np.ndarray:
        """Stance coordinates (q_J, pitch) of the standing pose: each foot straight below
        its hip, the other joints at zero (:mod:`robot.standing_pose`) [rad]."""
        if self._standing is None:
            from hzdwalk.robot.standing_pose import standing_configuration

            self._standing = standing_configuration(self)[self.stance_index]
        return self._standing.copy()

    def _check_theta(self) -> None:
        """A given theta must decrease over a step as the stance hip-foot line does: rise
        with the trunk's pitch and with the stance hip, with the signs of
        :meth:`kinematic_theta`'s coefficients on them (else theta+ < theta- is impossible
        and every optimization fails). The error suggests the kinematic coefficients."""
        d = self.description
        expected = self.kinematic_theta()
        stance_hip = d.hip_indices[0]
        wrong = [
            name
            for index, name in ((stance_hip, d.hips[0]), (self.n - 1, d.base_joints[2]))
            if not d.theta[index] * expected[index] > 0.0
        ]
        if not wrong:
            return
        coordinates = [*d.actuated_joints, d.base_joints[2]]
        urdf_sign = [-1.0 if name in self.folded_joints else 1.0 for name in coordinates]

        def table(values: Sequence[float]) -> str:
            pairs = zip(coordinates, urdf_sign, values, strict=True)
            terms = [f"{name} = {sign * value:g}" for name, sign, value in pairs if value]
            return "{ " + ", ".join(terms) + " }"

        raise NotPlanarBipedError(
            f"theta {table(d.theta)} (URDF angles)",
            f"rising over a step (its {wrong[0]!r} coefficient has the wrong sign)",
            "a phase that falls over a step like the stance hip-foot line, suggested "
            f"theta = {table(expected)}",
        )

    @property
    def leg_indices(self) -> tuple[tuple[int, ...], tuple[int, ...]]:
        """Per leg (1, 2), the positions within q_J of its joints from the trunk (the hip,
        then the knee, ...)."""
        names = self.description.actuated_joints
        first, second = (tuple(names.index(j) for j in leg) for leg in self.leg_joints)
        return first, second

    @property
    def leg_length(self) -> float:
        """Hip-to-foot distance l of leg 1 in the standing pose [m]."""
        q = np.zeros(self.model.nq)
        q[self.stance_index] = self.standing_pose()
        data = pin.Model.createData(self.model)
        pin.framesForwardKinematics(self.model, data, q)
        hip = data.oMi[self.model.getJointId(self.description.hips[0])].translation
        return float(np.linalg.norm((data.oMf[self.foot_frame_ids[0]].translation - hip)[_XZ]))

    def kinematic_theta(self) -> tuple[float, ...]:
        """theta as the stance hip-foot line's angle from the vertical (Eq. 8), linearized
        about the standing pose: the coefficients on the stance coordinates (q_J, pitch).

        The angle is ``atan2(-(x_hip - x_foot), z_hip - z_foot)``, counterclockwise
        positive like the joints; its gradient is taken by central differences of
        Pinocchio's forward kinematics. For a kneeless leg it is ``pitch + hip``; for
        equal thigh and shank ``pitch + hip + knee/2``.
        """
        model, data = self.model, pin.Model.createData(self.model)
        hip = model.getJointId(self.description.hips[0])
        foot = self.foot_frame_ids[0]

        def angle(q: np.ndarray) -> float:
            pin.framesForwardKinematics(model, data, q)
            r = data.oMi[hip].translation - data.oMf[foot].translation
            return float(np.arctan2(-r[0], r[2]))

        standing = np.zeros(model.nq)
        standing[self.stance_index] = self.standing_pose()
        step, coefficients = 1e-6, []
        for index in self.stance_index:
            e = np.zeros(model.nq)
            e[index] = step
            coefficients.append((angle(standing + e) - angle(standing - e)) / (2 * step))
        return tuple(round(c, 9) + 0.0 for c in coefficients)

    # --------------------------------------------------------------- validation
    def _validate_inertias(self) -> None:
        for j in range(1, self.model.njoints):
            inertia = self.model.inertias[j]
            where = f"body of joint {self.model.names[j]!r}"
            if not np.isfinite(inertia.mass) or not 0 <= inertia.mass <= MAX_BODY_MASS:
                raise InvalidParameterError(
                    f"mass of {where}", inertia.mass, f"in [0, {MAX_BODY_MASS:g}] kg"
                )
            values = np.concatenate([inertia.lever, inertia.inertia.ravel()])
            if not np.all(np.isfinite(values)) or np.max(np.abs(values)) > MAX_BODY_SIZE:
                raise InvalidParameterError(
                    f"inertia of {where}",
                    "non-finite or huge",
                    f"finite values, CoM within {MAX_BODY_SIZE:g} m and inertia within "
                    f"{MAX_BODY_SIZE:g} kg m^2",
                )
            if np.min(np.linalg.eigvalsh(inertia.inertia)) < -1e-9:
                raise InvalidParameterError(
                    f"rotational inertia of {where}",
                    np.round(np.linalg.eigvalsh(inertia.inertia), 6).tolist(),
                    "a positive semi-definite tensor",
                )
        if sum(i.mass for i in self.model.inertias) <= 0:
            raise InvalidParameterError("total mass", 0.0, "> 0")

    def _validate_bodies(self) -> None:
        """Every rigid body (trunk on the pitch joint, each leg segment) has mass and inertia.

        Only the moment about the walking plane's normal (y) enters planar dynamics; a point
        mass has none, so it must be given a small positive value.
        """
        for name in self.description.base_joints[2:] + self.description.actuated_joints:
            inertia = self.model.inertias[self.model.getJointId(name)]
            where = f"body moved by joint {name!r}"
            if inertia.mass <= 0:
                raise InvalidParameterError(f"mass of {where}", inertia.mass, "> 0 [kg]")
            if inertia.inertia[1, 1] <= 0:
                raise InvalidParameterError(
                    f"moment of inertia about y (iyy) of {where}",
                    float(inertia.inertia[1, 1]),
                    "> 0 [kg m^2] (give a point mass a small positive value)",
                )

    def _validate_swap(self) -> None:
        """The leg relabeling exchanges every actuated joint with one of the other leg (a
        joint mapped onto itself would make the impact a no-op: theta+ = theta-)."""
        d = self.description
        for i, name in enumerate(d.actuated_joints):
            if d.swap[i] == i:
                raise NotPlanarBipedError(
                    f"leg swap of joint {name!r}",
                    "no partner on the other leg",
                    "swap = [[joint, joint], ...] in the description, or joints named with "
                    "leg index 1/2 (hip_1 <-> hip_2)",
                )

    def _validate_geometry(self) -> None:
        """Each foot is away from its hip: a leg of zero length has no step and no impact
        geometry."""
        zero = np.zeros(self.model.nq)
        pin.forwardKinematics(self.model, self.data, zero)
        pin.updateFramePlacements(self.model, self.data)
        d = self.description
        for hip, foot, frame in zip(d.hips, d.feet, self.foot_frame_ids, strict=True):
            hip_position = self.data.oMi[self.model.getJointId(hip)].translation[[0, 2]]
            foot_position = self.data.oMf[frame].translation[[0, 2]]
            length = float(np.hypot(*(foot_position - hip_position)))
            if not length > 1e-3:
                raise NotPlanarBipedError(
                    f"leg of {hip!r} (hip to {foot!r})",
                    f"length {length:.3g} m at the zero pose",
                    "a leg longer than 1 mm (the foot away from its hip)",
                )

    def _validate_structure(self, description: BipedDescription | None) -> BipedDescription:
        model = self.model
        names = [model.names[j] for j in range(1, model.njoints)]
        base = description.base_joints if description else DEFAULT_BASE_JOINTS
        feet = description.feet if description else DEFAULT_FEET
        kinds = (
            "prismatic along x (axis 1 0 0)",
            "prismatic along z (axis 0 0 1)",
            "revolute about 0 -1 0 (pitch, counterclockwise)",
        )
        for k, (expected_name, kind) in enumerate(zip(base, kinds, strict=True)):
            j = k + 1
            if j >= model.njoints:
                raise NotPlanarBipedError(f"joint {j}", "nothing", f"{expected_name!r}, {kind}")
            joint = model.joints[j]
            found = f"{model.names[j]!r} ({joint.shortname()})"
            ok_type = (
                _is_prismatic(joint, 0 if k == 0 else 2) if k < 2 else _is_revolute_minus_y(joint)
            )
            if model.names[j] != expected_name or not ok_type or model.parents[j] != j - 1:
                raise NotPlanarBipedError(f"joint {j}", found, f"{expected_name!r}, {kind}")
        for j in range(1, model.njoints):
            joint = model.joints[j]
            if joint.nq != 1 or joint.nv != 1:
                raise NotPlanarBipedError(
                    f"joint {model.names[j]!r}",
                    f"{joint.shortname()} with nq={joint.nq}, nv={joint.nv}",
                    "1-DoF joints only (revolute with limits, not continuous or floating)",
                )
            if j > 3 and not _is_revolute_minus_y(joint):
                axis = _joint_axis(joint)
                found = joint.shortname() + (
                    f" axis {np.round(axis, 3).tolist()}" if axis is not None else ""
                )
                raise NotPlanarBipedError(
                    f"joint {model.names[j]!r}", found, "revolute about axis 0 -1 0"
                )
            placement = model.jointPlacements[j]
            planar = abs(placement.translation[1]) < 1e-9 and np.allclose(
                placement.rotation[1], [0.0, 1.0, 0.0], atol=1e-9
            )
            if not planar:
                raise NotPlanarBipedError(
                    f"origin of joint {model.names[j]!r}",
                    f"xyz {np.round(placement.translation, 4).tolist()} with a rotation "
                    "out of the x-z plane",
                    "y = 0 and rotation about y only",
                )
        frame_names = tuple(f.name for f in model.frames)
        for foot in feet:
            if not model.existFrame(foot):
                raise MissingFrameError(foot, frame_names)
        chains = []
        for foot in feet:
            j = model.frames[frame_id(model, foot)].parentJoint
            chain = []
            while j > 3:
                chain.append(model.names[j])
                j = model.parents[j]
            if j != 3:
                raise NotPlanarBipedError(
                    f"frame {foot!r}", "not below the trunk (base_pitch)", "a foot on a leg"
                )
            if not chain:
                raise NotPlanarBipedError(
                    f"frame {foot!r}", "attached to the trunk", "a foot at the end of a leg"
                )
            chains.append(chain[::-1])
        if set(chains[0]) & set(chains[1]):
            raise NotPlanarBipedError(
                "legs",
                f"feet share joints {sorted(set(chains[0]) & set(chains[1]))}",
                "two disjoint legs from the trunk to the feet",
            )
        actuated = tuple(names[3:])
        #: Actuated joints of leg 1 and leg 2, from the trunk to the foot.
        self.leg_joints = (tuple(chains[0]), tuple(chains[1]))
        if description is None:
            return description_from_conventions(actuated, chains[0], base, feet)
        if sorted(description.actuated_joints) != sorted(actuated):  # any order is fine
            unknown = [j for j in description.actuated_joints if j not in names]
            raise NotPlanarBipedError(
                "actuated joints",
                f"{list(description.actuated_joints)}"
                + (f" (unknown: {unknown})" if unknown else ""),
                f"all non-base joints, in any order: {list(actuated)}",
            )
        return description

    def _check_mass_matrix(self) -> None:
        q = pin.neutral(self.model)
        M = pin.crba(self.model, self.data, q)
        eig = np.linalg.eigvalsh(0.5 * (M + M.T))
        if eig[0] <= 1e-12:
            raise NotPlanarBipedError(
                "mass matrix",
                f"smallest eigenvalue {eig[0]:.3g} at the zero pose",
                "positive definite (every joint moves some mass)",
            )

    # --------------------------------------------------------- full coordinates
    def full_configuration(
        self, q: np.ndarray, foot_position: Sequence[float] | np.ndarray = (0.0, 0.0)
    ) -> np.ndarray:
        """Full Pinocchio configuration with foot 1 at ``foot_position``.

        Args:
            q: Stance coordinates (q_J, q_A) [rad].
            foot_position: World (x, z) of foot 1 [m].

        Returns:
            Full configuration ``q_full`` (base x, z, pitch, joints).
        """
        q_full = np.zeros(self.model.nq)
        q_full[self.stance_index] = q
        pin.framesForwardKinematics(self.model, self.data, q_full)
        foot = self.data.oMf[self.foot_frame_ids[0]].translation
        q_full[self.base_x_index] = foot_position[0] - foot[0]
        q_full[self.base_z_index] = foot_position[1] - foot[2]
        return q_full

    def stance_embedding(self, q_full: np.ndarray) -> np.ndarray:
        """T = d q_full / d q with foot 1 pinned, shape (nv, n); ``v_full = T @ dq``."""
        return self._embedding_with(self.frame_jacobian(q_full, self.foot_frame_ids[0]))

    def _embedding_with(self, J1: np.ndarray) -> np.ndarray:
        """T of :meth:`stance_embedding` from foot 1's Jacobian J1 (2, nv)."""
        T = self._embedding.copy()
        T[self._base_rows] = -J1[:, self.stance_index]
        return T

    def full_velocity(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Full velocity with foot 1 at rest, for stance coordinates q and rates dq."""
        return self.stance_embedding(self.full_configuration(q)) @ dq

    def frame_position(self, q_full: np.ndarray, frame_id: int) -> np.ndarray:
        """World (x, z) of a frame [m]."""
        pin.framesForwardKinematics(self.model, self.data, q_full)
        return self.data.oMf[frame_id].translation[_XZ].copy()

    def frame_jacobian(self, q_full: np.ndarray, frame_id: int) -> np.ndarray:
        """Translational Jacobian (world x, z rows) of a frame origin, shape (2, nv)."""
        J = pin.computeFrameJacobian(self.model, self.data, q_full, frame_id, _LWA)
        return J[_XZ].copy()

    def center_of_mass(self, q_full: np.ndarray) -> np.ndarray:
        """World (x, z) of the CoM [m]."""
        return pin.centerOfMass(self.model, self.data, q_full)[_XZ].copy()

    def angular_momentum(
        self, q_full: np.ndarray, v_full: np.ndarray, point: Sequence[float] | np.ndarray
    ) -> float:
        """Angular momentum about a world point, counterclockwise positive [kg m^2/s].

        Computed from Pinocchio's centroidal momentum (independent of the mass matrix).
        """
        pin.computeCentroidalMomentum(self.model, self.data, q_full, v_full)
        hg = self.data.hg
        com = self.data.com[0]
        linear = hg.linear
        lever = com - np.array([point[0], 0.0, point[1]])
        about_point = hg.angular + np.cross(lever, linear)
        return float(-about_point[1])  # ccw in the x-z plane is rotation about -y

    def centroidal_angular_row(self, q_full: np.ndarray) -> np.ndarray:
        """Row A of the angular momentum about the CoM, ``L_c = A @ v_full`` (counterclockwise
        positive, as :meth:`angular_momentum`) [kg m^2 per unit rate], shape (nv,).

        Pinocchio's centroidal momentum map; its base-translation entries are zero (the
        momentum about the CoM does not depend on how the CoM moves).
        """
        Ag = pin.computeCentroidalMap(self.model, self.data, q_full)
        return -np.array(Ag[4])  # ccw in the x-z plane is rotation about -y

    def com_jacobian(self, q_full: np.ndarray) -> np.ndarray:
        """d CoM (world x, z) / d q_full, shape (2, nv)."""
        return np.array(pin.jacobianCenterOfMass(self.model, self.data, q_full))[_XZ]

    def mass_matrix_full(self, q_full: np.ndarray) -> np.ndarray:
        """Full-model mass matrix (CRBA), symmetric, shape (nv, nv)."""
        M = np.array(pin.crba(self.model, self.data, q_full))
        M[self._lower] = M.T[self._lower]  # older Pinocchio fills the upper triangle only
        return M

    def bias_full(self, q_full: np.ndarray, v_full: np.ndarray) -> np.ndarray:
        """Full-model bias forces C v + g (RNEA with zero acceleration), shape (nv,)."""
        return pin.rnea(self.model, self.data, q_full, v_full, np.zeros(self.model.nv)).copy()

    # -------------------------------------------------------------- stance phase
    @contextlib.contextmanager
    def gravity_in_ground_frame(self, g_x: float, g_z: float) -> Iterator[None]:
        """Pinocchio's gravity set to ``(g_x, g_z)`` [m/s^2] in the ground frame (x along
        the ground: a slope turns gravity), restored on exit."""
        level = self.model.gravity.linear.copy()
        self.model.gravity.linear = np.array([g_x, 0.0, g_z])
        try:
            yield
        finally:
            self.model.gravity.linear = level

    def _stance_core(
        self, q: np.ndarray, dq: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """q_full, the embedding T, the full mass matrix and the full drift forces."""
        model, data = self.model, self.data
        q_full = self.full_configuration(q)
        T = self.stance_embedding(q_full)
        v_full = T @ dq
        zero = np.zeros(model.nv)
        pin.forwardKinematics(model, data, q_full, v_full, zero)
        foot_drift = pin.getFrameClassicalAcceleration(
            model, data, self.foot_frame_ids[0], _LWA
        ).linear[_XZ]
        a_drift = zero.copy()
        a_drift[self._base_rows] = -foot_drift
        tau_drift = pin.rnea(model, data, q_full, v_full, a_drift)
        return q_full, T, self.mass_matrix_full(q_full), tau_drift

    def stance_dynamics(self, q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """M and Q of Eq. 1 only: the part of :meth:`stance_terms` an integrator needs.

        Returns:
            ``(M, h)`` as in :class:`StanceTerms`.
        """
        _, T, M_full, tau_drift = self._stance_core(q, dq)
        return T.T @ M_full @ T, T.T @ tau_drift

    def stance_terms(self, q: np.ndarray, dq: np.ndarray) -> StanceTerms:
        """All stance-phase quantities at (q, dq) with foot 1 pinned at the origin.

        Args:
            q: Stance coordinates (q_J, q_A) [rad].
            dq: Stance velocities [rad/s].

        Returns:
            The quantities of :class:`StanceTerms`.
        """
        model, data = self.model, self.data
        q_full, T, M_full, tau_drift = self._stance_core(q, dq)
        base_rows = self._base_rows
        com = pin.centerOfMass(model, data, q_full)[_XZ].copy()
        Jc = pin.jacobianCenterOfMass(model, data, q_full)[_XZ] @ T
        J2 = self.frame_jacobian(q_full, self.foot_frame_ids[1]) @ T
        foot_2 = data.oMf[self.foot_frame_ids[1]].translation[_XZ].copy()
        return StanceTerms(
            M=T.T @ M_full @ T,
            h=T.T @ tau_drift,
            com=com,
            com_jacobian=Jc,
            com_velocity=Jc @ dq,
            foot_2=foot_2,
            foot_2_jacobian=J2,
            foot_2_velocity=J2 @ dq,
            force_matrix=(M_full @ T)[base_rows],
            force_bias=tau_drift[base_rows].copy(),
        )

    def stance_mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Reduced mass matrix M(q) of Eq. 1 in stance coordinates."""
        q_full = self.full_configuration(q)
        T = self.stance_embedding(q_full)
        return T.T @ self.mass_matrix_full(q_full) @ T

    def stance_accelerations(
        self, q: np.ndarray, dq: np.ndarray, joint_torque: np.ndarray
    ) -> np.ndarray:
        """Forward dynamics ``ddq = M^-1 (B tau - Q)`` in stance coordinates.

        Args:
            q: Stance coordinates [rad].
            dq: Stance velocities [rad/s].
            joint_torque: Total torque on the actuated joints (motor + springs + dampers)
                [N m].

        Returns:
            Stance accelerations [rad/s^2].
        """
        terms = self.stance_terms(q, dq)
        return np.linalg.solve(terms.M, self.B @ joint_torque - terms.h)

    def ground_force(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """Ground-on-robot force at foot 1, world (x, z) [N] (Eq. 17; z > 0 is pushing up)."""
        terms = self.stance_terms(q, dq)
        return terms.force_matrix @ ddq + terms.force_bias

    def tilde_mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Mass matrix in coordinates (q_J, theta): ``H^-T M H^-1`` (Eq. 10)."""
        H_inv = np.linalg.inv(self.description.H)
        return H_inv.T @ self.stance_mass_matrix(q) @ H_inv

    def stance_angular_momentum(self, q: np.ndarray, dq: np.ndarray) -> float:
        """L1, the angular momentum about foot 1 conjugate to theta (Eq. 11) [kg m^2/s]."""
        H_inv = np.linalg.inv(self.description.H)
        return float((H_inv.T @ self.stance_mass_matrix(q) @ dq)[-1])

    def theta(self, q: np.ndarray) -> float:
        """Phase variable theta = c_theta q (Eq. 8), URDF convention [rad]."""
        return float(np.dot(self.description.theta, q))

    # -------------------------------------------------------------------- impact
    def impact(self, q: np.ndarray, dq: np.ndarray) -> ImpactResult:
        """Plastic impact of foot 2 with foot 1 lifting, then leg relabeling.

        Solves ``M (v+ - v-) = J2^T F2_hat``, ``J2 v+ = 0`` on the full model (Eqs. 19-25)
        with ``v-`` the stance velocity (foot 1 at rest), and relabels with R (Eqs. 26-29).

        Args:
            q: Stance coordinates just before impact [rad].
            dq: Stance velocities just before impact [rad/s].

        Returns:
            The post-impact state, the impulse and the linear maps.
        """
        # Jacobians and M do not depend on the base translation: evaluate with the base at 0.
        q_full = np.zeros(self.model.nq)
        q_full[self.stance_index] = q
        J1, J2, M = self._impact_terms(q_full)
        maps = self._foot2_impact(q, J2, M, self._embedding_with(J1))
        return dataclasses.replace(
            maps,
            dq_plus=maps.velocity_map @ dq,
            v_full_plus=maps.v_full_plus @ dq,
            impulse=maps.impulse_map @ dq,
        )

    def touchdown_impact(self, q_full: np.ndarray, v_full: np.ndarray) -> ImpactResult:
        """Plastic impact of foot 2 on a robot in flight (no foot on the ground before),
        then leg relabeling: a running gait's touchdown.

        The same equations as :meth:`impact` with ``v-`` the free-flying velocity; the
        maps of the result act on ``v_full`` (``dq_plus = velocity_map @ v_full``).

        Args:
            q_full: Full configuration just before touchdown.
            v_full: Full velocity just before touchdown.
        """
        q_full = np.asarray(q_full, dtype=float)
        _, J2, M = self._impact_terms(q_full)
        stance = q_full[self.stance_index]
        result = self._foot2_impact(stance, J2, M, np.eye(self.model.nv))
        v = np.asarray(v_full, dtype=float)
        return dataclasses.replace(
            result,
            dq_plus=result.velocity_map @ v,
            v_full_plus=result.v_full_plus @ v,
            impulse=result.impulse_map @ v,
        )

    def _impact_terms(self, q_full: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The feet's Jacobians (world x, z rows) and the full mass matrix."""
        model, data = self.model, self.data
        pin.computeJointJacobians(model, data, q_full)
        J1, J2 = (
            pin.getFrameJacobian(model, data, frame, _LWA)[_XZ] for frame in self.foot_frame_ids
        )
        return J1, J2, self.mass_matrix_full(q_full)

    def _foot2_impact(
        self, q: np.ndarray, J2: np.ndarray, M: np.ndarray, T: np.ndarray
    ) -> ImpactResult:
        """Solve ``M (v+ - v-) = J2^T F2_hat``, ``J2 v+ = 0`` for ``v- = T @ w``, as maps of
        w, and relabel (``v_full_plus`` and ``impulse`` hold the maps; the caller applies
        them)."""
        nv = self.model.nv
        K = np.zeros((nv + 2, nv + 2))
        K[:nv, :nv] = M
        K[:nv, nv:] = -J2.T
        K[nv:, :nv] = J2
        rhs = np.zeros((nv + 2, T.shape[1]))
        rhs[:nv] = M @ T
        solution = np.linalg.solve(K, rhs)
        v_map, impulse_map = solution[:nv], solution[nv:]
        R = self.description.swap_matrix
        velocity_map = R @ v_map[self.stance_index]
        return ImpactResult(
            q_plus=R @ q,
            dq_plus=velocity_map,
            v_full_plus=v_map,
            impulse=impulse_map,
            velocity_map=velocity_map,
            impulse_map=impulse_map,
        )

    def passive_elements(
        self, couplings: Sequence[ElasticCoupling] = (), damping: float = 0.0
    ) -> PassiveElements:
        """Springs and joint damping acting on this robot's actuated joints.

        Args:
            couplings: Elastic couplings (leg-leg and/or trunk-leg).
            damping: Viscous joint damping d_J [N m s/rad].
        """
        return PassiveElements(
            couplings=tuple(couplings),
            damping=damping,
            hip_indices=self.description.hip_indices,
            n_actuated=self.description.n_actuated,
            legs=self.leg_indices,
        )

    def __repr__(self) -> str:
        d = self.description
        return (
            f"PlanarBiped({self.name!r}, mass={self.total_mass:.3f} kg, "
            f"actuated={list(d.actuated_joints)}, feet={list(d.feet)})"
        )
