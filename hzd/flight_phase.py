"""The flight phase of a running gait, in closed form up to one quadrature.

Between takeoff and touchdown no foot touches the ground, so the only external force is
gravity: the centre of mass flies ballistically, ``c(t) = c0 + dc0 t + g t^2 / 2``, and
the angular momentum about it, ``L_c = I(q_J) dp/dt + a(q_J) . dq_J/dt``, is conserved
(``I`` and ``a`` depend on the joint angles only: turning the whole robot or moving its
CoM changes neither). With the actuated joints on flight virtual constraints (known
functions of time, e.g. Bezier polynomials in the normalized flight time), the pitch is
one quadrature, ``p(t) = p0 + int_0^t (L_c - a . dq_J/dt) / I dtau``, and the base follows
from the CoM. Tested against Pinocchio's free-floating dynamics integrated with the
joints prescribed (``tests/test_flight_phase.py``).

Coordinates are the full model's (:class:`robot.PlanarBiped`: base x, z, pitch, joints).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from itertools import pairwise

import numpy as np

from hzdwalk.hzd.bezier import bernstein
from hzdwalk.hzd.exceptions import InvalidGaitError
from hzdwalk.robot import PlanarBiped

#: ``t -> (q_J, dq_J/dt, d2q_J/dt2)`` of the actuated joints in flight [rad, rad/s, rad/s^2].
JointPath = Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]

#: How far the joint path may start from the takeoff state [rad, rad/s].
TAKEOFF_MATCH = 1e-9


def bezier_joint_path(alpha: np.ndarray, duration: float) -> JointPath:
    """Flight virtual constraints: each actuated joint a Bezier polynomial in ``t /
    duration``.

    Args:
        alpha: Coefficients, shape (n_J, degree + 1) [rad].
        duration: Flight time the polynomials span [s] (> 0).
    """
    alpha = np.asarray(alpha, dtype=float)
    degree = alpha.shape[1] - 1
    if degree < 2 or not duration > 0:
        raise InvalidGaitError("flight path", (degree, duration), "degree >= 2, duration > 0")
    first = degree * np.diff(alpha, axis=1)
    second = (degree - 1) * np.diff(first, axis=1)

    def path(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        s = np.array([t / duration])
        return (
            alpha @ bernstein(degree, s)[0],
            first @ bernstein(degree - 1, s)[0] / duration,
            second @ bernstein(degree - 2, s)[0] / duration**2,
        )

    return path


@dataclass(frozen=True)
class BallisticFlight:
    """The robot's motion after takeoff with its actuated joints on ``joints``.

    Args:
        biped: The robot.
        q_full: Configuration at takeoff.
        v_full: Velocity at takeoff.
        joints: The actuated joints' path from takeoff (:data:`JointPath`); it must start
            at the takeoff joint angles and rates.
        gravity: ``(g_x, g_z)`` [m/s^2] (default: level ground, the robot's gravity).

    Raises:
        InvalidGaitError: The path does not start at the takeoff state.
    """

    biped: PlanarBiped
    q_full: np.ndarray
    v_full: np.ndarray
    joints: JointPath
    gravity: tuple[float, float] | None = None
    com0: np.ndarray = field(init=False, repr=False)
    com_velocity0: np.ndarray = field(init=False, repr=False)
    angular_momentum: float = field(init=False)

    def __post_init__(self) -> None:
        b = self.biped
        q, v = np.asarray(self.q_full, float), np.asarray(self.v_full, float)
        q_J, dq_J, _ = self.joints(0.0)
        mismatch = max(
            np.abs(q_J - q[b.actuated_index]).max(), np.abs(dq_J - v[b.actuated_index]).max()
        )
        if not mismatch <= TAKEOFF_MATCH:
            raise InvalidGaitError(
                "flight path at takeoff", f"{mismatch:.3g} off", "the takeoff joint state"
            )
        object.__setattr__(self, "q_full", q)
        object.__setattr__(self, "v_full", v)
        if self.gravity is None:
            object.__setattr__(self, "gravity", (0.0, -b.gravity))
        object.__setattr__(self, "com0", b.center_of_mass(q))
        object.__setattr__(self, "com_velocity0", b.com_jacobian(q) @ v)
        object.__setattr__(self, "angular_momentum", float(b.centroidal_angular_row(q) @ v))

    def com(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """World CoM (x, z) [m] and its velocity [m/s] at time ``t`` after takeoff."""
        g = np.asarray(self.gravity, dtype=float)
        return self.com0 + self.com_velocity0 * t + 0.5 * g * t**2, self.com_velocity0 + g * t

    def _shape(self, t: float, pitch: float) -> tuple[np.ndarray, np.ndarray]:
        """Configuration with the base at the origin, and the velocity without the base
        translation and pitch rate, at ``t`` and ``pitch``."""
        b = self.biped
        q_J, dq_J, _ = self.joints(t)
        q = np.zeros(b.model.nq)
        q[b.actuated_index], q[b.pitch_index] = q_J, pitch
        v = np.zeros(b.model.nv)
        v[b.actuated_index] = dq_J
        return q, v

    def pitch_rate(self, t: float, pitch: float = 0.0) -> float:
        """dp/dt [rad/s] from the conserved angular momentum (independent of ``pitch``)."""
        q, v = self._shape(t, pitch)
        row = self.biped.centroidal_angular_row(q)
        return float((self.angular_momentum - row @ v) / row[self.biped.pitch_index])

    def pitch(self, t: float) -> float:
        """Base pitch [rad] at ``t``: the takeoff pitch plus the quadrature of its rate."""
        from scipy.integrate import quad  # imported on use: 0.4 s

        p0 = float(self.q_full[self.biped.pitch_index])
        if t == 0.0:
            return p0
        change, _ = quad(self.pitch_rate, 0.0, t, epsabs=1e-13, epsrel=1e-13, limit=200)
        return p0 + change

    def state(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """``(q_full, v_full)`` at time ``t`` [s] after takeoff."""
        b = self.biped
        pitch = self.pitch(t)
        q, v = self._shape(t, pitch)
        v[b.pitch_index] = self.pitch_rate(t)
        com, com_velocity = self.com(t)
        base = [b.base_x_index, b.base_z_index]
        q[base] = com - b.center_of_mass(q)  # the base translation moves the CoM one to one
        v[base] = com_velocity - b.com_jacobian(q) @ v
        return q, v

    def foot_height(self, t: float, foot: int = 1) -> float:
        """Height of a foot above the ground [m] at ``t`` (0: the stance foot at takeoff,
        1: the swing foot, which touches down)."""
        q, _ = self.state(t)
        return float(self.biped.frame_position(q, self.biped.foot_frame_ids[foot])[1])

    def touchdown_time(self, t_max: float, foot: int = 1, samples: int = 64) -> float | None:
        """The first time in (0, t_max] [s] at which ``foot`` comes down to the ground, to
        1e-12 s (the first sign change of its height over ``samples`` steps, then Brent's
        method); None if it stays above."""
        times = np.linspace(0.0, t_max, samples + 1)
        return _first_landing(lambda t: self.foot_height(t, foot), times)


def _first_landing(height: Callable[[float], float], times: np.ndarray) -> float | None:
    """The first root of ``height`` where it comes down from above zero between two of
    ``times`` (scanned in order), to 1e-12 by Brent's method; None if there is none."""
    from scipy.optimize import brentq  # imported on use: 0.4 s

    before = height(times[0])
    for t0, t1 in pairwise(times):
        after = height(t1)
        if before > 0.0 >= after:
            return float(brentq(height, t0, t1, xtol=1e-12))
        before = after
    return None


def joined_joint_path(
    takeoff: tuple[np.ndarray, np.ndarray],
    touchdown: tuple[np.ndarray, np.ndarray],
    duration: float,
    degree: int = 5,
) -> JointPath:
    """Flight virtual constraints from the takeoff joint state to a touchdown one: Bezier
    polynomials whose first two and last two coefficients meet the angles and rates at
    both ends, the ones between on the straight line from the second to the last but one.

    Args:
        takeoff: Joint angles [rad] and rates [rad/s] at takeoff.
        touchdown: Joint angles and rates wanted at touchdown.
        duration: Flight time [s].
        degree: Bezier degree (>= 3).
    """
    if degree < 3:
        raise InvalidGaitError("flight path degree", degree, "an integer >= 3")
    q0, dq0 = (np.asarray(x, dtype=float) for x in takeoff)
    q1, dq1 = (np.asarray(x, dtype=float) for x in touchdown)
    start, end = q0 + dq0 * duration / degree, q1 - dq1 * duration / degree
    inner = np.linspace(0.0, 1.0, degree - 1)
    alpha = np.column_stack([q0, *(start + (end - start) * w for w in inner), q1])
    return bezier_joint_path(alpha, duration)


def flight_to_touchdown(
    biped: PlanarBiped,
    q_full: np.ndarray,
    v_full: np.ndarray,
    touchdown: tuple[np.ndarray, np.ndarray],
    longest: float,
    degree: int = 5,
) -> tuple[BallisticFlight, float] | None:
    """The flight that reaches ``touchdown``'s joint state as the swing foot lands.

    The flight time T solves ``foot_height(T) = 0`` with the joints on
    :func:`joined_joint_path` of duration T (the CoM falls ballistically, the pitch follows
    the conserved momentum), found by a scan of (0, ``longest``] and Brent's method to
    1e-12 s; the foot must come down (from above the ground) there. The takeoff foot's
    clearance during the flight is not checked here (a running gait's constraint).

    Returns:
        The flight and T [s], or None when no T up to ``longest`` lands the foot.
    """
    b = biped
    q, v = np.asarray(q_full, float), np.asarray(v_full, float)
    takeoff = (q[b.actuated_index], v[b.actuated_index])

    def flight(duration: float) -> BallisticFlight:
        return BallisticFlight(b, q, v, joined_joint_path(takeoff, touchdown, duration, degree))

    def height(duration: float) -> float:
        return flight(duration).foot_height(duration)

    duration = _first_landing(height, np.linspace(0.0, longest, 65)[1:])  # T > 0
    return None if duration is None else (flight(duration), duration)
