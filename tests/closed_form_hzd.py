"""Independent closed-form numpy evaluation of a three-link gait (paper Secs. 2.3.2, 3.1).

Written from the paper's equations with the hand-derived Lagrangian of
``closed_form_3link`` (no Pinocchio, no code of the ``hzd`` package): used by the tests as
a second implementation and by ``benchmarks/`` as the speed reference.
URDF conventions: q = (hip_1, hip_2, pitch), theta = hip_1 + pitch.
"""

from __future__ import annotations

from math import comb

import numpy as np
from closed_form_3link import ThreeLink


def _basis(n: int, s: np.ndarray) -> np.ndarray:
    return np.array([comb(n, j) * s**j * (1 - s) ** (n - j) for j in range(n + 1)]).T


def _trapz_cumulative(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    out = np.zeros_like(y)
    dx = np.diff(x) if y.ndim == 1 else np.diff(x)[:, None]
    out[1:] = np.cumsum(0.5 * (y[1:] + y[:-1]) * dx, axis=0)
    return out


def _positive_integral(p: np.ndarray, t: np.ndarray) -> float:
    total = 0.0
    for k in range(p.shape[1]):
        a, b, dt = p[:-1, k], p[1:, k], np.diff(t)
        both = (a >= 0) & (b >= 0)
        total += np.sum(0.5 * (a + b)[both] * dt[both])
        cross = (a >= 0) != (b >= 0)
        hi = np.maximum(a, b)[cross]
        total += np.sum(hi**2 / (np.abs(a) + np.abs(b))[cross] * 0.5 * dt[cross])
    return float(total)


class ClosedFormGait:
    """Vectorized closed-form HZD evaluation of the three-link robot.

    Args:
        robot: Closed-form parameters.
        n_theta: Quadrature samples.
        k_leg_leg: Linear leg-leg spring stiffness [N m/rad].
        c_stat: Coefficient of static electric power [W/(N m)^2].
    """

    def __init__(
        self, robot: ThreeLink, n_theta: int = 401, k_leg_leg: float = 0.0, c_stat: float = 1.81e-3
    ) -> None:
        self.r, self.N, self.k, self.c_stat = robot, n_theta, k_leg_leg, c_stat
        self.s = np.linspace(0, 1, n_theta)

    def _pinned(self, a1, a2, at):
        r = self.r
        c12, c13 = r.m_l * r.l * r.r_l, r.m_t * r.l * r.r_t
        m11 = r.J_l + r.m_l * (r.l - r.r_l) ** 2 + (r.m_l + r.m_t) * r.l**2
        m22, m33 = r.J_l + r.m_l * r.r_l**2, r.J_t + r.m_t * r.r_t**2
        return c12, c13, m11, m22, m33, -c12 * np.cos(a1 - a2), c13 * np.cos(a1 - at)

    def _forces(self, q, dq, ddq):
        """M(q) ddq + h(q, dq) in stance coordinates, vectorized (N, 3)."""
        r = self.r
        a1, a2, at = q[:, 0] + q[:, 2], q[:, 1] + q[:, 2], q[:, 2]
        w = np.column_stack([dq[:, 0] + dq[:, 2], dq[:, 1] + dq[:, 2], dq[:, 2]])
        b = np.column_stack([ddq[:, 0] + ddq[:, 2], ddq[:, 1] + ddq[:, 2], ddq[:, 2]])
        c12, c13, m11, m22, m33, m12, m13 = self._pinned(a1, a2, at)
        fa = np.column_stack(
            [
                m11 * b[:, 0]
                + m12 * b[:, 1]
                + m13 * b[:, 2]
                - c12 * np.sin(a1 - a2) * w[:, 1] ** 2
                + c13 * np.sin(a1 - at) * w[:, 2] ** 2
                - r.g * np.sin(a1) * (r.m_l * (r.l - r.r_l) + (r.m_l + r.m_t) * r.l),
                m12 * b[:, 0]
                + m22 * b[:, 1]
                + c12 * np.sin(a1 - a2) * w[:, 0] ** 2
                + r.g * r.m_l * r.r_l * np.sin(a2),
                m13 * b[:, 0]
                + m33 * b[:, 2]
                - c13 * np.sin(a1 - at) * w[:, 0] ** 2
                - r.g * r.m_t * r.r_t * np.sin(at),
            ]
        )
        # generalized forces in q = (hip_1, hip_2, pitch): S^T f_a with a = S q
        return np.column_stack([fa[:, 0], fa[:, 1], fa.sum(axis=1)])

    def _com(self, a1, a2, at):
        r = self.r
        hip = np.stack([-r.l * np.sin(a1), r.l * np.cos(a1)])
        stance = (r.l - r.r_l) * np.stack([-np.sin(a1), np.cos(a1)])
        swing = hip + r.r_l * np.stack([np.sin(a2), -np.cos(a2)])
        trunk = hip + r.r_t * np.stack([-np.sin(at), np.cos(at)])
        return (r.m_l * (stance + swing) + r.m_t * trunk) / r.m, hip

    def evaluate(self, alpha: np.ndarray, theta_minus: float, theta_plus: float) -> dict:
        r = self.r
        n = alpha.shape[1] - 1
        span = theta_minus - theta_plus
        theta = theta_plus + self.s * span
        B = _basis(n, self.s)
        dB = n * (_basis(n - 1, self.s) @ (np.eye(n, n + 1, 1) - np.eye(n, n + 1)))
        ddB = (
            n
            * (n - 1)
            * (
                _basis(n - 2, self.s)
                @ (np.eye(n - 1, n + 1, 2) - 2 * np.eye(n - 1, n + 1, 1) + np.eye(n - 1, n + 1))
            )
        )
        h, h1, h2 = B @ alpha.T, dB @ alpha.T / span, ddB @ alpha.T / span**2
        q = np.column_stack([h[:, 0], h[:, 1], theta - h[:, 0]])
        sigma = np.column_stack([h1[:, 0], h1[:, 1], 1 - h1[:, 0]])
        sigma2 = np.column_stack([h2[:, 0], h2[:, 1], -h2[:, 0]])
        zero = np.zeros_like(q)
        gravity = self._forces(q, zero, zero)
        M_sigma = self._forces(q, zero, sigma) - gravity
        K = self._forces(q, sigma, sigma2) - gravity
        L1_gain = M_sigma[:, 2]  # L1 = generalized momentum of the pitch = (M sigma)_3 dtheta/dt
        a1, a2, at = theta, q[:, 1] + q[:, 2], q[:, 2]
        com, _ = self._com(a1, a2, at)
        V0 = _trapz_cumulative(-r.m * r.g * com[0] * L1_gain, theta)
        # delta0 (Eq. 67): total derivative of the CoM height along the constraints
        eps = 1e-7
        rates = np.array([sigma[-1, 0] + sigma[-1, 2], sigma[-1, 1] + sigma[-1, 2], sigma[-1, 2]])
        ends = np.array([a1[-1], a2[-1], at[-1]])
        com_p, _ = self._com(*(ends + eps * rates))
        com_m, _ = self._com(*(ends - eps * rates))
        dcz = (com_p[1] - com_m[1]) / (2 * eps)
        step = r.l * (np.sin(a2[-1]) - np.sin(a1[-1]))
        delta0 = 1 - step * r.m * dcz / L1_gain[-1]
        L_minus = -np.sqrt(2 * V0[-1] / (1 - delta0**2))
        L1 = -np.sqrt((delta0 * L_minus) ** 2 + 2 * V0)
        theta_dot = L1 / L1_gain
        t = _trapz_cumulative(1 / theta_dot, theta)
        theta_ddot = -(K[:, 2] * theta_dot**2 + gravity[:, 2]) / M_sigma[:, 2]
        tau = M_sigma * theta_ddot[:, None] + K * theta_dot[:, None] ** 2 + gravity
        dq = sigma * theta_dot[:, None]
        spring = self.k * (q[:, 1] - q[:, 0])
        u = tau[:, :2] - np.column_stack([spring, -spring])
        distance = r.m * r.g * step
        power = self.c_stat * u**2 + u * dq[:, :2]
        return {
            "cost_of_transport": _positive_integral(power, t) / distance,
            "e_mech_pos": _positive_integral(u * dq[:, :2], t) / distance,
            "e_mech_neg": _positive_integral(-u * dq[:, :2], t) / distance,
            "e_stat": float(np.sum(_trapz_cumulative(self.c_stat * u**2, t)[-1])) / distance,
            "speed": step / t[-1],
            "step_time": t[-1],
            "step_length": step,
            "delta0": delta0,
            "L1_minus": L_minus,
            "u": u,
        }
