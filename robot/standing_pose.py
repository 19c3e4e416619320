"""The standing pose of a biped, found from its kinematics (whatever its zero pose is).

A URDF's zero pose need not be standing: some toolchains draw RABBIT with its legs up along
+z (standing is hip = pi). The initial guess, the bounds of the gait search and the
linearization of theta start from the pose this module finds instead: every joint at zero
(or at the middle of its limits when zero is outside them), the trunk as drawn, and
each hip turned so that its foot is straight below it.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

if TYPE_CHECKING:
    from hzdwalk.robot.planar_biped import PlanarBiped


def _limits(biped: PlanarBiped) -> dict[str, tuple[float, float]]:
    """The joint limits of the gait (the description's, which include the URDF's narrower
    than a full turn) [rad]."""
    return {name: (lower, upper) for name, lower, upper in biped.description.joint_limits}


def _in_limits(lower: float, upper: float) -> float:
    """0 if the joint may be at zero, else the middle of its limits [rad]."""
    return 0.0 if lower <= 0.0 <= upper else 0.5 * (lower + upper)


def _wrapped(angle: float) -> float:
    """The angle in (-pi, pi] [rad]."""
    return math.pi - (math.pi - angle) % (2.0 * math.pi)


def standing_configuration(biped: PlanarBiped) -> np.ndarray:
    """The full configuration (base at the origin, pitch 0) of the standing pose.

    The hip of each leg (``description.hips``) is turned by minus the angle of its
    hip-foot line from the downward vertical (joint angles are counterclockwise, +x the
    walking direction), so that each foot is below its hip.
    """
    model, data = biped.model, pin.Model.createData(biped.model)
    q = np.zeros(model.nq)
    for name, (lower, upper) in _limits(biped).items():
        q[model.joints[model.getJointId(name)].idx_q] = _in_limits(lower, upper)
    hips = biped.description.hips
    for hip, foot in zip(hips, biped.foot_frame_ids, strict=True):
        joint = model.getJointId(hip)
        pin.framesForwardKinematics(model, data, q)
        r = data.oMf[foot].translation - data.oMi[joint].translation
        q[model.joints[joint].idx_q] = _wrapped(
            q[model.joints[joint].idx_q] - math.atan2(r[0], -r[2])
        )
    return q


def knee_bend_sign(biped: PlanarBiped, joint: str, q_full: np.ndarray) -> float:
    """+1 or -1: the way ``joint`` bends like a human knee (the foot moves back, -x) from
    ``q_full``, where the gait's joint limits allow; the other way when only that one is."""
    model, data = biped.model, pin.Model.createData(biped.model)
    index = model.joints[model.getJointId(joint)].idx_q
    leg = 0 if joint in biped.leg_joints[0] else 1
    foot = biped.foot_frame_ids[leg]

    def foot_x(delta: float) -> float:
        q = q_full.copy()
        q[index] += delta
        pin.framesForwardKinematics(model, data, q)
        return float(data.oMf[foot].translation[0])

    sign = -1.0 if foot_x(1e-4) > foot_x(-1e-4) else 1.0
    lower, upper = _limits(biped).get(joint, (-np.inf, np.inf))
    room_up, room_down = upper - q_full[index], q_full[index] - lower
    if (sign > 0 and room_up <= 0.0) or (sign < 0 and room_down <= 0.0):
        sign = -sign
    return sign
