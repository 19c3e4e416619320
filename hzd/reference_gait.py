"""A simple symmetric gait: the starting point of optimizations and of the examples."""

from __future__ import annotations

import numpy as np

from hzdwalk.hzd.gait_parameters import GaitParameters, impact_invariant
from hzdwalk.robot import PlanarBiped


def symmetric_gait(
    biped: PlanarBiped,
    half_angle: float = 0.2,
    trunk_lean: float = -0.1,
    degree: int = 11,
    swing_knee_bend: float = 0.4,
) -> GaitParameters:
    """Legs scissoring symmetrically about the vertical with a constant trunk angle.

    Angles are offsets from the standing pose (:meth:`robot.PlanarBiped.standing_pose`,
    each foot below its hip, whatever the URDF's zero pose): the stance leg sweeps from
    +half_angle to -half_angle, the swing leg mirrors it, the trunk keeps ``trunk_lean``
    (negative: leaning forward); the swing leg's other joints (knees) bend by up to
    ``swing_knee_bend`` like a human knee, the stance leg's stay. alpha_0, alpha_1 and
    theta+ are then made impact invariant, so the first two coefficients deviate from the
    straight line.

    Args:
        biped: The robot.
        half_angle: Half the leg opening angle at impact [rad], > 0.
        trunk_lean: Trunk angle q_A [rad].
        degree: Bezier degree n_alpha.
        swing_knee_bend: Largest bend of the swing leg's knees, at mid-step [rad].

    Returns:
        Impact-invariant gait parameters.
    """
    from hzdwalk.robot.standing_pose import knee_bend_sign

    d = biped.description
    standing = biped.standing_pose()
    s = np.linspace(0.0, 1.0, degree + 1)
    leg_angle = half_angle * (1.0 - 2.0 * s)
    alpha = np.repeat(standing[:-1, None], degree + 1, axis=1)
    i1, i2 = d.hip_indices
    alpha[i1] += leg_angle - trunk_lean
    alpha[i2] += -leg_angle - trunk_lean
    bump = np.sin(np.pi * s)
    full = np.zeros(biped.model.nq)
    full[biped.stance_index] = standing
    for name in biped.leg_joints[1]:
        if name not in d.hips:
            sign = knee_bend_sign(biped, name, full)
            alpha[d.actuated_joints.index(name)] += sign * swing_knee_bend * bump
    # theta is the stance leg's angle (the hip-foot line): standing, less half the opening
    theta_standing = float(np.asarray(d.theta) @ standing)
    return impact_invariant(biped, alpha[:, 2:], theta_standing - half_angle)
