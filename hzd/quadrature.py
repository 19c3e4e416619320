"""Trapezoidal quadrature on the phase grid (Table 2: n_theta samples).

The batched functions work along axis 1 of arrays with a leading gait axis (the hot path of
the evaluator); the plain ones are the same computation for one sequence.
"""

from __future__ import annotations

import numpy as np


def cumulative_trapezoid_batch(values: np.ndarray, dx: np.ndarray) -> np.ndarray:
    """Running trapezoidal integrals from the first sample, along axis 1.

    Args:
        values: Shape (G, N).
        dx: Interval lengths, shape (G, N - 1).

    Returns:
        Shape (G, N), starting at 0.
    """
    out = np.zeros_like(values, dtype=float)
    np.cumsum(0.5 * (values[:, 1:] + values[:, :-1]) * dx, axis=1, out=out[:, 1:])
    return out


def positive_part_integral_batch(values: np.ndarray, dt: np.ndarray) -> np.ndarray:
    """Integrals of max(values, 0) along axis 1, zero crossings interpolated linearly.

    On each interval the integrand is the linear interpolant of the samples; where it
    changes sign only its positive part is integrated, exactly.

    Args:
        values: Shape (G, N, k).
        dt: Interval lengths, shape (G, N - 1).

    Returns:
        Shape (G, k).
    """
    positive = np.maximum(values, 0.0)
    total = np.einsum("gn,gnk->gk", dt, 0.5 * (positive[:, 1:] + positive[:, :-1]))
    a, b = values[:, :-1], values[:, 1:]
    g, n, k = np.nonzero(a * b < 0.0)  # sign changes are few: correct them one by one
    if g.size:
        a_c, b_c, dt_c = a[g, n, k], b[g, n, k], dt[g, n]
        high = np.maximum(a_c, b_c)
        # the trapezoid of the positive parts gave high/2 dt; the interpolant's part is less
        excess = 0.5 * high * dt_c * (1.0 - high / (np.abs(a_c) + np.abs(b_c)))
        np.subtract.at(total, (g, k), excess)
    return total


def cumulative_trapezoid(values: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Running trapezoidal integral of samples (N,) or (N, k) over abscissae x (N,)."""
    values = np.asarray(values, dtype=float)
    columns = values.reshape(len(values), -1).T  # (k, N)
    dx = np.broadcast_to(np.diff(x), (columns.shape[0], len(x) - 1))
    return cumulative_trapezoid_batch(columns, dx).T.reshape(values.shape)


def positive_part_integral(values: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Integral of max(values, 0) over t for samples (N,) or (N, k); shape () or (k,)."""
    values = np.asarray(values, dtype=float)
    result = positive_part_integral_batch(values.reshape(1, len(values), -1), np.diff(t)[None])
    return result[0] if values.ndim > 1 else result[0, 0]
