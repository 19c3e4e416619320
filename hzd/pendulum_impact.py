"""The impact loss of the compass-gait (inverted pendulum) model, Eq. 88.

A point mass on massless legs of length l that swaps legs with an inter-leg angle psi
loses the specific energy ``e_imp = v_H^2 / (2 g l) sin(psi) cos(psi / 2)`` per step
(v_H: hip speed before impact); the paper compares it with the multibody model's e_imp
(Fig. 11).
"""

from __future__ import annotations

import math

import numpy as np

from hzdwalk.robot import PlanarBiped


def pendulum_impact_loss(biped: PlanarBiped, q_minus: np.ndarray, dq_minus: np.ndarray) -> float:
    """Eq. 88 at the pre-impact stance state of a gait [-].

    Args:
        biped: The robot (leg length l standing, gravity).
        q_minus: Stance coordinates just before impact [rad].
        dq_minus: Stance velocities just before impact [rad/s].
    """
    v_full = biped.full_velocity(q_minus, dq_minus)
    hip_speed = math.hypot(v_full[biped.base_x_index], v_full[biped.base_z_index])
    d = biped.description
    theta = np.asarray(d.theta, dtype=float)
    psi = abs(float(theta @ q_minus) - float(theta @ np.asarray(q_minus)[list(d.swap)]))
    pendulum = hip_speed**2 / (2 * biped.gravity * biped.leg_length)
    return pendulum * math.sin(psi) * math.cos(psi / 2)
