"""Bezier polynomials of the virtual constraints (Eqs. 45-47) on a fixed phase grid."""

from __future__ import annotations

from math import comb

import numpy as np


def bernstein(degree: int, s: np.ndarray) -> np.ndarray:
    """Bernstein basis ``C(n, j) s^j (1 - s)^(n - j)``, shape (len(s), degree + 1)."""
    s = np.asarray(s, dtype=float)[:, None]
    j = np.arange(degree + 1)[None, :]
    coefficients = np.array([comb(degree, k) for k in range(degree + 1)], dtype=float)
    return coefficients * s**j * (1.0 - s) ** (degree - j)


class BezierBasis:
    """Evaluates Bezier curves and their s-derivatives on a fixed grid of phases.

    Args:
        degree: n_alpha, the polynomial degree (>= 2).
        s: Normalized phases in [0, 1], shape (N,).
    """

    def __init__(self, degree: int, s: np.ndarray) -> None:
        if degree < 2:
            raise ValueError(f"Bezier degree {degree} too small: need >= 2")
        self.degree = degree
        self.s = np.asarray(s, dtype=float)
        n = degree
        # h = B0 @ alpha, dh/ds = B1 @ alpha, d2h/ds2 = B2 @ alpha, with difference matrices
        D1 = n * (np.eye(n, n + 1, 1) - np.eye(n, n + 1))
        D2 = (n - 1) * (np.eye(n - 1, n, 1) - np.eye(n - 1, n)) @ D1
        self.B0 = bernstein(n, self.s)
        self.B1 = bernstein(n - 1, self.s) @ D1
        self.B2 = bernstein(n - 2, self.s) @ D2

    def evaluate(self, alpha: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Values and s-derivatives of curves with coefficients alpha (m, n + 1).

        Returns:
            ``(h, dh/ds, d2h/ds2)``, each of shape (N, m).
        """
        alpha_t = np.asarray(alpha, dtype=float).T
        return self.B0 @ alpha_t, self.B1 @ alpha_t, self.B2 @ alpha_t
