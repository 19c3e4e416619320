"""Trapezoidal quadrature helpers on the phase grid (Table 2: n_theta samples)."""

from __future__ import annotations

import numpy as np


def cumulative_trapezoid(values: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Running trapezoidal integral from x[0]; same length as x, starting at 0.

    Args:
        values: Integrand, shape (N,) or (N, k).
        x: Abscissae, shape (N,).
    """
    dx = np.diff(x)
    if values.ndim > 1:
        dx = dx[:, None]
    increments = 0.5 * (values[1:] + values[:-1]) * dx
    out = np.zeros_like(values, dtype=float)
    np.cumsum(increments, axis=0, out=out[1:])
    return out


def positive_part_integral(values: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Integral of max(values, 0) over t with linear interpolation of zero crossings.

    On each interval the integrand is the linear interpolant of the samples; where it
    changes sign only the positive part is integrated, exactly.

    Args:
        values: Samples, shape (N,) or (N, k).
        t: Sample times, increasing, shape (N,).

    Returns:
        The integral, shape () or (k,).
    """
    a, b = values[:-1], values[1:]
    dt = np.diff(t)
    if values.ndim > 1:
        dt = dt[:, None]
    positive_a, positive_b = np.maximum(a, 0.0), np.maximum(b, 0.0)
    same_sign = (a >= 0) == (b >= 0)
    trapezoid = 0.5 * (positive_a + positive_b) * dt
    span = np.abs(a) + np.abs(b)
    crossing = 0.5 * np.maximum(positive_a, positive_b) ** 2 / np.where(span > 0, span, 1.0) * dt
    return np.sum(np.where(same_sign, trapezoid, crossing), axis=0)
