"""The impact-invariance completion of a gait's parameters (Eqs. 49-50), written once.

Given the free Bezier coefficients alpha_2 .. alpha_n and theta-, impact invariance fixes
the rest: the configuration at theta- relabeled is the start of the next step
(``[alpha_0; theta+] = H R q-``), and the post-impact velocity along the constraints is
the tangent of the next step's start (alpha_1). One function serves numpy (one gait or a
batch, with a leading gait axis) and CasADi expressions (:mod:`hzd.orbit_model`): the
array operations it needs are an :class:`CompletionOps`, the impact map and the guard of
vanishing divisors are arguments.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from hzdwalk.hzd.orbit_constants import MIN_SPAN, TINY


@dataclass(frozen=True)
class CompletionOps:
    """The vector operations of the completion in one array library.

    Attributes:
        matvec: ``matvec(M, v)``: M times the vector(s) v.
        append: ``append(v, s)``: v with the scalar(s) s as a last entry.
        take: ``take(v, index)``: the entries ``index`` of v.
        head: ``head(v)``: v without its last entry; last: its last entry.
        dot: ``dot(v, row)``: the product with a constant row.
        scale: ``scale(s, v)``: v times the scalar(s) s; divide: ``divide(v, s)``: v
            over the scalar(s) s.
    """

    matvec: Callable[[Any, Any], Any]
    append: Callable[[Any, Any], Any]
    take: Callable[[Any, Any], Any]
    head: Callable[[Any], Any]
    last: Callable[[Any], Any]
    dot: Callable[[Any, Any], Any]
    scale: Callable[[Any, Any], Any]
    divide: Callable[[Any, Any], Any]


#: numpy, for vectors (k,) or batches (G, k).
NUMPY_OPS = CompletionOps(
    matvec=lambda M, v: v @ np.asarray(M).T,
    append=lambda v, s: np.concatenate([v, np.asarray(s)[..., None] + 0.0 * v[..., :1]], axis=-1),
    take=lambda v, index: v[..., list(index)],
    head=lambda v: v[..., :-1],
    last=lambda v: v[..., -1],
    dot=lambda v, row: v @ np.asarray(row),
    scale=lambda s, v: np.asarray(s)[..., None] * v,
    divide=lambda v, s: v / np.asarray(s)[..., None],
)


@dataclass(frozen=True)
class Coordinates:
    """What the completion needs of a robot's coordinates.

    Attributes:
        H, H_inv: ``(q_J, theta) = H q`` (Eq. 9) and its inverse.
        swap: Leg relabeling ``q+ = q-[swap]`` (Eq. 26).
        theta_row: c_theta of ``theta = c_theta q`` (Eq. 8).
    """

    H: np.ndarray
    H_inv: np.ndarray
    swap: tuple[int, ...]
    theta_row: np.ndarray


def complete(
    alpha_n: Any,
    alpha_n1: Any,
    theta_minus: Any,
    degree: int,
    coordinates: Coordinates,
    impact: Callable[[Any, Any], Any],
    guard: Callable[[str, Any, float], Any],
    ops: CompletionOps = NUMPY_OPS,
) -> tuple[Any, Any, Any]:
    """alpha_0, alpha_1 and theta+ of an impact-invariant gait (Eqs. 49-50).

    Args:
        alpha_n, alpha_n1: The last two Bezier coefficients of each joint [rad].
        theta_minus: theta at the end of the step [rad].
        degree: n_alpha, the Bezier degree.
        coordinates: The robot's coordinate maps.
        impact: ``impact(q-, dq-) -> dq+`` (relabeled), linear in dq-.
        guard: ``guard(name, divisor, floor)``: the divisor where ``|divisor| > floor``;
            else a floor (keeps values finite) or an error.
        ops: The array operations (:data:`NUMPY_OPS` by default).

    Returns:
        ``(alpha_0, alpha_1, theta_plus)`` [rad].
    """
    c = coordinates
    q_minus = ops.matvec(c.H_inv, ops.append(alpha_n, theta_minus))
    start = ops.matvec(c.H, ops.take(q_minus, c.swap))
    alpha_0, theta_plus = ops.head(start), ops.last(start)
    span = guard("theta_minus - theta_plus", theta_minus - theta_plus, MIN_SPAN)
    slope = ops.divide(degree * (alpha_n - alpha_n1), span)
    direction = ops.matvec(c.H_inv, ops.append(slope, 1.0))
    dq_plus = impact(q_minus, direction)
    rate = guard("phase rate after impact", ops.dot(dq_plus, c.theta_row), TINY)
    alpha_1 = alpha_0 + ops.scale(span / degree / rate, ops.head(dq_plus))
    return alpha_0, alpha_1, theta_plus


def floored(_: str, value: Any, floor: float) -> Any:
    """A numpy guard: ``value`` where ``|value| > floor``, else ``floor``."""
    return np.where(np.abs(value) > floor, value, floor)
