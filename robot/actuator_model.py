"""Electric actuator model: DC motors with cable-pulley transmission (Sec. 2.2)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hzdwalk.robot.exceptions import InvalidParameterError

#: Coefficient of static electric power of the paper's actuators, Table 1 [W/(N m)^2].
C_STAT_BAUER2015 = 1.81e-3


@dataclass(frozen=True)
class ActuatorModel:
    """Electric power of the hip actuators (Eqs. 42-44).

    Attributes:
        c_stat: Coefficient of static electric power ``R_A / (k_T i_T)^2`` [W/(N m)^2].
    """

    c_stat: float = C_STAT_BAUER2015

    def __post_init__(self) -> None:
        if not (math.isfinite(self.c_stat) and self.c_stat >= 0):
            raise InvalidParameterError("c_stat", self.c_stat, "finite and >= 0 [W/(N m)^2]")

    def electric_power(self, u: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Electric power input ``c_stat u^2 + u dq`` of each actuator (Eq. 43) [W].

        Args:
            u: Motor torque at the joint [N m].
            dq: Joint angular velocity [rad/s].
        """
        u = np.asarray(u, dtype=float)
        return self.c_stat * u**2 + u * np.asarray(dq, dtype=float)

    def consumed_power(self, u: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """Positive part of the electric power; no recuperation (integrand of Eq. 44) [W]."""
        return np.maximum(self.electric_power(u, dq), 0.0)
