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

    The stance leg sweeps from +half_angle to -half_angle (absolute, URDF phase), the swing
    leg mirrors it, the trunk keeps ``trunk_lean`` (negative: leaning forward); other
    actuated joints (knees) stay at 0. alpha_0, alpha_1 and theta+ are then made impact
    invariant, so the first two coefficients deviate from the straight line.

    Args:
        biped: The robot.
        half_angle: Half the leg opening angle at impact [rad], > 0.
        trunk_lean: Trunk angle q_A [rad].
        degree: Bezier degree n_alpha.

    Returns:
        Impact-invariant gait parameters.
    """
    d = biped.description
    s = np.linspace(0.0, 1.0, degree + 1)
    theta = half_angle * (1.0 - 2.0 * s)
    alpha = np.zeros((d.n_actuated, degree + 1))
    i1, i2 = d.hip_indices
    alpha[i1] = theta - trunk_lean
    alpha[i2] = -theta - trunk_lean
    bump = np.sin(np.pi * s)
    for name in biped.leg_joints[1]:
        if name not in d.hips:
            alpha[d.actuated_joints.index(name)] = -swing_knee_bend * bump
    return impact_invariant(biped, alpha[:, 2:], -half_angle)
