"""Built-in initial guesses: a symmetric gait tuned to the target speed."""

from __future__ import annotations

import math

from hzdwalk.hzd import GaitEvaluator, GaitParameters, symmetric_gait


def step_length_guess(speed: float) -> float:
    """A human-like step length for a walking speed [m] (rises with speed)."""
    return min(max(0.3 + 0.25 * speed, 0.2), 1.1)


def initial_guess(evaluator: GaitEvaluator, speed: float, iterations: int = 30) -> GaitParameters:
    """Symmetric gait walking at ``speed`` with the cheapest of a few step lengths.

    For each candidate step length (around :func:`step_length_guess`, shorter ones too,
    which suit stiff leg springs), the trunk lean is bisected until the gait walks at
    ``speed``: leaning forward moves the CoM ahead of the stance foot and speeds the gait
    up. The feasible candidate of lowest c_T is returned, else the one closest in speed.

    Args:
        evaluator: Robot, settings and grid.
        speed: Target speed [m/s].
        iterations: Bisection steps per step length.
    """
    candidates = []
    for factor in (1.0, 0.7, 0.45, 0.25):
        params = _tuned_lean(evaluator, speed, step_length_guess(speed) * factor, iterations)
        values = evaluator.program().values(params.free_vector(), speed)
        _, feasible = values.verdict(evaluator.constraint_scales, evaluator.tolerance)
        c_T, reached = float(values.cost_of_transport[0]), float(values.speed[0])
        key = (not feasible[0], c_T if feasible[0] else abs(reached - speed))
        candidates.append((key, params))
    return min(candidates, key=lambda c: c[0])[1]


def _tuned_lean(
    evaluator: GaitEvaluator, speed: float, step_length: float, iterations: int
) -> GaitParameters:
    leg = evaluator.leg_length
    half = math.asin(min(step_length / (2.0 * leg), 0.9))
    degree = evaluator.degree

    program = evaluator.program()

    def speed_of(lean: float) -> tuple[float, GaitParameters]:
        params = symmetric_gait(evaluator.biped, half, lean, degree)
        values = program.values(params.free_vector())
        exists, _ = values.verdict(evaluator.constraint_scales, evaluator.tolerance)
        return (float(values.speed[0]) if exists[0] else 0.0), params

    fast, slow = -0.9, 0.2  # lean [rad]: forward (fast) ... backward (no orbit)
    best = speed_of(fast)
    for _ in range(iterations):
        middle = 0.5 * (fast + slow)
        v, params = speed_of(middle)
        if abs(v - speed) < abs(best[0] - speed):
            best = (v, params)
        if v > speed:
            fast = middle
        else:
            slow = middle
        if abs(v - speed) < 1e-6:
            break
    return best[1]
