"""A running gait: the stance and flight virtual constraints and the orbit's start.

What the optimizer returns and the full-order simulation, playback and the gait files read:
the stance constraints ``q_J = h(theta)`` (Bezier in ``(theta - theta+) / (theta_takeoff -
theta+)``), the flight's joint paths (Bezier in ``t / T``) and the orbit's state after
touchdown.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from hzdwalk.hzd.exceptions import InvalidGaitError
from hzdwalk.hzd.gait_parameters import GaitParameters


@dataclass(frozen=True)
class RunningGait:
    """One running step.

    Attributes:
        alpha: Stance Bezier coefficients, (n_J, M + 1) [rad].
        theta_plus: Phase after touchdown [rad]; theta_takeoff: phase at takeoff [rad].
        beta: Flight Bezier coefficients of the joints, (n_J, F + 1) [rad].
        flight_time: T [s].
        q_plus, dq_plus: The orbit's stance state after touchdown [rad, rad/s].
        takeoff_gain: The event-based controller's gain [s]: a stride takes off at
            ``theta_takeoff + gain (dtheta+ - dtheta+*)`` (its post-touchdown phase
            rate's error; :func:`hzd.running_simulation.stabilizing_gain`); on the orbit
            the correction is zero.
    """

    alpha: np.ndarray
    theta_plus: float
    theta_takeoff: float
    beta: np.ndarray
    flight_time: float
    q_plus: np.ndarray
    dq_plus: np.ndarray
    takeoff_gain: float = 0.0

    def __post_init__(self) -> None:
        for name in ("alpha", "beta", "q_plus", "dq_plus"):
            value = np.array(getattr(self, name), dtype=float)
            if not np.all(np.isfinite(value)):
                raise InvalidGaitError(name, "non-finite entries", "finite numbers")
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        if not self.flight_time > 0:
            raise InvalidGaitError("flight_time", self.flight_time, "a positive time [s]")

    @property
    def stance_constraints(self) -> GaitParameters:
        """The stance constraints as walking parameters (theta- the takeoff phase)."""
        return GaitParameters(self.alpha, self.theta_takeoff, self.theta_plus)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return {
            "alpha": self.alpha.tolist(),
            "theta_plus": self.theta_plus,
            "theta_takeoff": self.theta_takeoff,
            "beta": self.beta.tolist(),
            "flight_time": self.flight_time,
            "q_plus": self.q_plus.tolist(),
            "dq_plus": self.dq_plus.tolist(),
            "takeoff_gain": self.takeoff_gain,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RunningGait:
        """The inverse of :meth:`to_dict`."""
        try:
            fields = {k: data[k] for k in cls.__dataclass_fields__ if k != "takeoff_gain"}
            return cls(**fields, takeoff_gain=float(data.get("takeoff_gain", 0.0)))
        except KeyError as missing:
            raise InvalidGaitError("running gait", f"no {missing}", "every field") from None
