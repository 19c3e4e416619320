"""Gait parameters: Bezier coefficients and phase range, made invariant under the impact.

The free parameters are ``alpha_2 .. alpha_n`` (one row per actuated joint) and theta_minus
(Eq. 51). alpha_0, alpha_1 and theta_plus follow from the impact (Eqs. 49-50):

* Eq. 49: the configuration after impact and relabeling, ``q+ = R q-`` with
  ``q- = H^-1 [alpha_n; theta-]``, gives ``[alpha_0; theta+] = H q+``.
* Eq. 50 (printed garbled; derived here from its meaning, Westervelt et al. 2007,
  pp. 141-143): the post-impact velocity must be tangent to the constraint surface. With
  ``dq- = H^-1 [h'(theta-); 1] dtheta-`` and ``dq+ = Delta_dq(q-) dq-``,
  ``dq+_J = h'(theta+) dtheta+`` where ``h'(theta+) = n (alpha_1 - alpha_0) / (theta- - theta+)``,
  hence ``alpha_1 = alpha_0 + (theta- - theta+) / n * dq+_J / dtheta+`` (dtheta- cancels).

All angles are URDF joint angles [rad]; theta is the URDF phase (the paper's theta - pi for
the bundled robot).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hzdwalk.hzd.exceptions import InvalidGaitError
from hzdwalk.hzd.impact_invariance import Coordinates, complete, floored
from hzdwalk.hzd.limits import MAX_DEGREE
from hzdwalk.robot import PlanarBiped


@dataclass(frozen=True)
class GaitParameters:
    """Virtual constraints ``q_J = h(theta)`` of one step.

    Attributes:
        alpha: Bezier coefficients, shape (n_J, n_alpha + 1), URDF joint angles [rad].
        theta_minus: Phase at the end of the step (impact) [rad].
        theta_plus: Phase at the start of the step [rad].
    """

    alpha: np.ndarray
    theta_minus: float
    theta_plus: float

    def __post_init__(self) -> None:
        alpha = np.array(self.alpha, dtype=float)
        if alpha.ndim != 2 or not 4 <= alpha.shape[1] <= MAX_DEGREE + 1:
            raise InvalidGaitError(
                "alpha shape",
                alpha.shape,
                f"(n_actuated, n_alpha + 1) with 3 <= n_alpha <= {MAX_DEGREE}",
            )
        if not np.all(np.isfinite(alpha)):
            raise InvalidGaitError("alpha", "non-finite entries", "finite angles [rad]")
        for name in ("theta_minus", "theta_plus"):
            if not np.isfinite(getattr(self, name)):
                raise InvalidGaitError(name, getattr(self, name), "a finite angle [rad]")
        alpha.setflags(write=False)
        object.__setattr__(self, "alpha", alpha)
        object.__setattr__(self, "theta_minus", float(self.theta_minus))
        object.__setattr__(self, "theta_plus", float(self.theta_plus))

    @property
    def degree(self) -> int:
        """n_alpha, the Bezier degree."""
        return self.alpha.shape[1] - 1

    @property
    def free(self) -> np.ndarray:
        """The free coefficients alpha_2 .. alpha_n, shape (n_J, n_alpha - 1)."""
        return self.alpha[:, 2:]

    def free_vector(self) -> np.ndarray:
        """Free parameters as one vector ``[alpha_2..alpha_n (row-major), theta_minus]``."""
        return np.append(self.free.ravel(), self.theta_minus)


def _check_free(biped: PlanarBiped, free: np.ndarray, theta_minus: float) -> np.ndarray:
    free = np.asarray(free, dtype=float)
    n_J = biped.description.n_actuated
    if free.ndim != 2 or free.shape[0] != n_J or free.shape[1] < 2:
        raise InvalidGaitError(
            "free coefficients shape", free.shape, f"({n_J}, n_alpha - 1) with n_alpha >= 3"
        )
    if not np.all(np.isfinite(free)) or not np.isfinite(theta_minus):
        raise InvalidGaitError("free parameters", "non-finite entries", "finite values")
    return free


def impact_invariant(biped: PlanarBiped, free: np.ndarray, theta_minus: float) -> GaitParameters:
    """Complete free parameters with alpha_0, alpha_1, theta_plus from Eqs. 49-50.

    Args:
        biped: The robot (its impact map and leg-swap).
        free: alpha_2 .. alpha_n, shape (n_J, n_alpha - 1) [rad].
        theta_minus: Phase at impact [rad].

    Returns:
        Parameters whose zero-dynamics manifold is invariant under the impact.

    Raises:
        InvalidGaitError: Malformed input, or a degenerate impact (theta_plus equal to
            theta_minus, or no phase velocity after impact).
    """
    free = _check_free(biped, free, theta_minus)
    alpha_0, alpha_1, theta_plus = complete(
        free[:, -1],
        free[:, -2],
        theta_minus,
        free.shape[1] + 1,
        coordinates(biped),
        lambda q, dq: biped.impact(q, dq).dq_plus,
        _nonzero,
    )
    alpha = np.column_stack([alpha_0, alpha_1, free])
    return GaitParameters(alpha=alpha, theta_minus=theta_minus, theta_plus=float(theta_plus))


def coordinates(biped: PlanarBiped) -> Coordinates:
    """The robot's coordinate maps for :func:`hzd.impact_invariance.complete`."""
    d = biped.description
    H = np.asarray(d.H, dtype=float)
    return Coordinates(H, np.linalg.inv(H), tuple(int(i) for i in d.swap), np.asarray(d.theta))


def _nonzero(name: str, value: float, floor: float) -> float:
    """The guard of :func:`impact_invariant`: a vanishing divisor is an error."""
    if not abs(value) > floor:
        if name == "theta_minus - theta_plus":
            allowed = "non-zero (the step must sweep a phase range)"
            raise InvalidGaitError("theta_plus - theta_minus", -value, allowed)
        raise InvalidGaitError(name, value, "non-zero")
    return value


def from_free_vector(biped: PlanarBiped, vector: np.ndarray, degree: int) -> GaitParameters:
    """Inverse of :meth:`GaitParameters.free_vector` (then made impact invariant)."""
    n_J = biped.description.n_actuated
    vector = np.asarray(vector, dtype=float)
    expected = n_J * (degree - 1) + 1
    if vector.shape != (expected,):
        raise InvalidGaitError("free vector length", vector.shape, f"({expected},)")
    return impact_invariant(biped, vector[:-1].reshape(n_J, degree - 1), float(vector[-1]))


def invariance_residual(biped: PlanarBiped, params: GaitParameters) -> tuple[float, float]:
    """How far parameters are from impact invariance.

    Returns:
        ``(position, velocity)``: max deviation of ``H R q-`` from ``[alpha_0; theta+]``
        [rad], and of the post-impact joint velocity from the tangent ``h'(theta+)
        dtheta+``, per unit of dtheta+ [rad].
    """
    d = biped.description
    H, H_inv = d.H, np.linalg.inv(d.H)
    alpha, n = params.alpha, params.degree
    span = params.theta_minus - params.theta_plus
    q_minus = H_inv @ np.append(alpha[:, -1], params.theta_minus)
    start = H @ (d.swap_matrix @ q_minus)
    position = float(np.max(np.abs(start - np.append(alpha[:, 0], params.theta_plus))))
    direction_minus = H_inv @ np.append(n * (alpha[:, -1] - alpha[:, -2]) / span, 1.0)
    dq_plus = biped.impact(q_minus, direction_minus).dq_plus
    theta_rate_plus = float(d.theta @ dq_plus)
    slope_plus = n * (alpha[:, 1] - alpha[:, 0]) / span
    velocity = float(np.max(np.abs(dq_plus[:-1] / theta_rate_plus - slope_plus)))
    return position, velocity


def complete_batch(
    biped: PlanarBiped,
    impact: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]],
    free: np.ndarray,
    theta_minus: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Vectorized :func:`impact_invariant` for G gaits (used by the optimizers).

    Args:
        biped: The robot (coordinates, leg swap, theta).
        impact: Batched impact map ``(q-, dq-) -> (dq+ relabeled, impulse)``, e.g.
            :func:`pinocchio_impacts`.
        free: alpha_2 .. alpha_n, shape (G, n_J, n_alpha - 1) [rad].
        theta_minus: Shape (G,) [rad].

    Returns:
        ``(alpha, theta_plus)`` of shapes (G, n_J, n_alpha + 1) and (G,). Degenerate
        gaits (no phase range, no phase rate after impact) get finite placeholder values;
        their evaluation reports them infeasible.
    """
    n = free.shape[2] + 1
    alpha_0, alpha_1, theta_plus = complete(
        free[:, :, -1],
        free[:, :, -2],
        np.asarray(theta_minus, dtype=float),
        n,
        coordinates(biped),
        lambda q, dq: impact(q, dq)[0],
        floored,
    )
    alpha = np.concatenate([alpha_0[:, :, None], alpha_1[:, :, None], free], axis=2)
    return alpha, theta_plus


def pinocchio_impacts(biped: PlanarBiped) -> Callable[[np.ndarray, np.ndarray], tuple]:
    """The batched impact map of :func:`complete_batch` from Pinocchio's
    (:meth:`robot.PlanarBiped.impact`), one state at a time."""

    def impacts(q: np.ndarray, dq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        results = [biped.impact(a, b) for a, b in zip(q, dq, strict=True)]
        return np.array([r.dq_plus for r in results]), np.array([r.impulse for r in results])

    return impacts
