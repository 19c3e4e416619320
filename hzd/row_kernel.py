"""The orbit and the optimizer's rows in one compiled call (numba).

:func:`orbit_rows` runs :func:`hzd.orbit_kernel.orbit_duals` and applies an
:class:`hzd.affine_rows.AffineRows` map to its arrays, for the value and every derivative
direction at once, with the optimizer's guards against non-finite values. A module of its
own; its cache entry holds the orbit kernel it was compiled with and is retired when
either file changes (:mod:`hzd.compiled_cache` keys it by both files' contents).
"""

from __future__ import annotations

import math

import numpy as np

from hzdwalk.hzd.compiled_cache import compiled
from hzdwalk.hzd.orbit_kernel import orbit_duals

#: The largest float: what ``numpy.nan_to_num`` puts for an infinite derivative.
LARGEST = 1.7976931348623157e308


@compiled
def orbit_rows(
    arguments,
    pointer,
    source,
    component,
    sample,
    coefficient,
    offset,
    n_guarded,
    nan_value,
    bound,
):  # pragma: no cover - compiled
    """Rows of one gait with their derivatives, shape (m, T).

    Args:
        arguments: The arguments of ``orbit_duals`` (a tuple).
        pointer, source, component, sample, coefficient, offset: The map
            (:class:`hzd.affine_rows.AffineRows`).
        n_guarded: The first rows get the guards: a NaN value becomes ``nan_value[r]``,
            an infinite one ``+-bound``; a NaN derivative 0, an infinite one +-LARGEST.
        nan_value: (n_guarded,); bound: a positive number.
    """
    q, time, force, foot, velocity, l1, gain, impulse, scalars = orbit_duals(*arguments)
    _, T, N = q.shape
    arrays = (
        np.ascontiguousarray(q),
        np.ascontiguousarray(time).reshape((1, T, N)),
        np.ascontiguousarray(force),
        np.ascontiguousarray(foot),
        np.ascontiguousarray(velocity),
        np.ascontiguousarray(l1).reshape((1, T, N)),
        np.ascontiguousarray(gain).reshape((1, T, N)),
        np.ascontiguousarray(impulse).reshape((2, T, 1)),
        np.ascontiguousarray(scalars).reshape((6, T, 1)),
    )
    m = len(offset)
    out = np.zeros((m, T))
    for r in range(m):
        out[r, 0] = offset[r]
        for e in range(pointer[r], pointer[r + 1]):
            array = arrays[source[e]]
            i, j, w = component[e], sample[e], coefficient[e]
            for t in range(T):
                out[r, t] += w * array[i, t, j]
    for r in range(n_guarded):
        v = out[r, 0]
        if math.isnan(v):
            out[r, 0] = nan_value[r]
        elif math.isinf(v):
            out[r, 0] = bound if v > 0.0 else -bound
        for t in range(1, T):
            d = out[r, t]
            if math.isnan(d):
                out[r, t] = 0.0
            elif math.isinf(d):
                out[r, t] = LARGEST if d > 0.0 else -LARGEST
    return out
