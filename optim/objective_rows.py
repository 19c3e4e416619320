"""The optimizer's objective and speed row from one compiled call's rows (numba).

:meth:`optim.gait_problem.GaitProblem.value` and ``derivatives`` read one candidate's rows
off the generated program's call; three of those rows are picks (consumed energy, step
length, step time), from which c_T, the guarded objective and the speed row follow. They are not
affine in the orbit arrays, so they are finished here, in place, for the value and every
derivative direction at once (a dozen numpy calls per candidate before).
"""

from __future__ import annotations

import math

from hzdwalk.hzd.compiled_cache import compiled
from hzdwalk.hzd.gait_program import LARGEST  # what numpy.nan_to_num puts for an infinity


@compiled
def _finite(value):  # pragma: no cover - compiled
    """``numpy.nan_to_num`` of one number."""
    if math.isnan(value):
        return 0.0
    if math.isinf(value):
        return LARGEST if value > 0.0 else -LARGEST
    return value


@compiled
def _sign(value):  # pragma: no cover - compiled
    """``numpy.sign`` of one number (0 for NaN, whose products the guards zero anyway)."""
    return 1.0 if value > 0.0 else (-1.0 if value < 0.0 else 0.0)


@compiled
def finish_rows(
    out, picks, speed_row, factor, target_speed, weight, tiny, floor, nonfinite, d_objective
):  # pragma: no cover - compiled
    """The speed row of ``out`` (rows, 1 + directions) in place, and the objective.

    Args:
        out: The rows; ``picks`` is the index of the consumed energy [J], followed by the
            step length [m] and the step time [s].
        speed_row: Row of ``factor * (target_speed - step / time)``, guarded: a NaN or
            positive non-finite value becomes ``nonfinite[0]``, a negative one its negative.
        weight: m g [N]; tiny: the step floor of c_T; floor: the objective's step floor [m].
        nonfinite: (constraint stand-in, objective stand-in).
        d_objective: (directions,), written: the derivatives of the objective.

    Returns:
        The objective ``|consumed| / (m g max(step, floor))`` (its stand-in where not finite).
    """
    consumed, step, step_time = out[picks, 0], out[picks + 1, 0], out[picks + 2, 0]
    speed = factor * (target_speed - step / (step_time if abs(step_time) > 1e-9 else 1e-9))
    if not math.isfinite(speed):
        speed = nonfinite[0] if (math.isnan(speed) or speed > 0.0) else -nonfinite[0]
    out[speed_row, 0] = speed
    c_T = consumed / (weight * (step if abs(step) > tiny else tiny))
    objective = abs(c_T * step) / (floor if floor > step else step)
    if not math.isfinite(objective):
        objective = nonfinite[1]
    for t in range(1, out.shape[1]):
        d_consumed, d_step, d_time = out[picks, t], out[picks + 1, t], out[picks + 2, t]
        d_speed = (d_step * step_time - step * d_time) / step_time**2
        out[speed_row, t] = _finite(-d_speed * factor)
        d_c_T = (d_consumed * step - consumed * d_step) / (weight * step**2)
        if step > floor:
            d = _sign(c_T) * d_c_T
        else:  # |consumed| / (m g floor): c_T step / floor
            d = _sign(c_T * step) * (d_c_T * step + c_T * d_step) / floor
        d_objective[t - 1] = _finite(d)
    return objective
