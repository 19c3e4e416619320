"""Independent closed-form Lagrangian model of the three-link biped (no Pinocchio).

Hand-derived from the kinetic and potential energy of trunk and legs, with absolute body
angles ``a = (a_t, a_1, a_2)`` counterclockwise from the vertical (trunk pointing up, legs
down) and the hip at ``p = (x, z)``. The model's coordinates are mapped by constant
matrices, so no extra Coriolis terms arise:

* free model  ``q5 = (x, z, pitch, hip_1, hip_2)``, ``a_t = pitch``, ``a_i = pitch + hip_i``;
* pinned model (foot 1 at the origin), stance coordinates ``q = (hip_1, hip_2, pitch)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ThreeLink:
    m_t: float = 48.2
    J_t: float = 3.09
    r_t: float = 0.289
    m_l: float = 15.9
    J_l: float = 1.29
    r_l: float = 0.335
    l: float = 0.892  # noqa: E741 (the paper's symbol)
    g: float = 9.81

    @property
    def m(self) -> float:
        return self.m_t + 2 * self.m_l

    # ------------------------------------------------------------- free model
    # w = (x, z, a_t, a_1, a_2) = S5 q5
    S5 = np.array(
        [
            [1, 0, 0, 0, 0],
            [0, 1, 0, 0, 0],
            [0, 0, 1, 0, 0],
            [0, 0, 1, 1, 0],
            [0, 0, 1, 0, 1],
        ],
        dtype=float,
    )

    def free_mass_matrix(self, q5: np.ndarray) -> np.ndarray:
        at, a1, a2 = self.S5[2:] @ q5
        Mw = np.zeros((5, 5))
        Mw[0, 0] = Mw[1, 1] = self.m
        Mw[0, 2] = Mw[2, 0] = -self.m_t * self.r_t * np.cos(at)
        Mw[1, 2] = Mw[2, 1] = -self.m_t * self.r_t * np.sin(at)
        for k, a in ((3, a1), (4, a2)):
            Mw[0, k] = Mw[k, 0] = self.m_l * self.r_l * np.cos(a)
            Mw[1, k] = Mw[k, 1] = self.m_l * self.r_l * np.sin(a)
            Mw[k, k] = self.J_l + self.m_l * self.r_l**2
        Mw[2, 2] = self.J_t + self.m_t * self.r_t**2
        return self.S5.T @ Mw @ self.S5

    def free_bias(self, q5: np.ndarray, v5: np.ndarray) -> np.ndarray:
        at, a1, a2 = self.S5[2:] @ q5
        _, _, wt, w1, w2 = self.S5 @ v5
        hw = np.zeros(5)
        hw[0] = self.m_t * self.r_t * np.sin(at) * wt**2 - self.m_l * self.r_l * (
            np.sin(a1) * w1**2 + np.sin(a2) * w2**2
        )
        hw[1] = (
            -self.m_t * self.r_t * np.cos(at) * wt**2
            + self.m_l * self.r_l * (np.cos(a1) * w1**2 + np.cos(a2) * w2**2)
            + self.m * self.g
        )
        hw[2] = -self.g * self.m_t * self.r_t * np.sin(at)
        hw[3] = self.g * self.m_l * self.r_l * np.sin(a1)
        hw[4] = self.g * self.m_l * self.r_l * np.sin(a2)
        return self.S5.T @ hw

    def foot(self, q5: np.ndarray, i: int) -> np.ndarray:
        x, z = q5[0], q5[1]
        a = (self.S5 @ q5)[3 + i]
        return np.array([x + self.l * np.sin(a), z - self.l * np.cos(a)])

    def foot_jacobian(self, q5: np.ndarray, i: int) -> np.ndarray:
        a = (self.S5 @ q5)[3 + i]
        Jw = np.zeros((2, 5))
        Jw[0, 0] = Jw[1, 1] = 1.0
        Jw[0, 3 + i] = self.l * np.cos(a)
        Jw[1, 3 + i] = self.l * np.sin(a)
        return Jw @ self.S5

    def bodies(self, q5: np.ndarray, v5: np.ndarray):
        """(mass, inertia, CoM position, CoM velocity, angle rate) of trunk, leg 1, leg 2."""
        x, z, at, a1, a2 = self.S5 @ q5
        dx, dz, wt, w1, w2 = self.S5 @ v5
        out = [
            (
                self.m_t,
                self.J_t,
                np.array([x - self.r_t * np.sin(at), z + self.r_t * np.cos(at)]),
                np.array([dx - self.r_t * np.cos(at) * wt, dz - self.r_t * np.sin(at) * wt]),
                wt,
            )
        ]
        for a, w in ((a1, w1), (a2, w2)):
            out.append(
                (
                    self.m_l,
                    self.J_l,
                    np.array([x + self.r_l * np.sin(a), z - self.r_l * np.cos(a)]),
                    np.array([dx + self.r_l * np.cos(a) * w, dz + self.r_l * np.sin(a) * w]),
                    w,
                )
            )
        return out

    def angular_momentum(self, q5: np.ndarray, v5: np.ndarray, point: np.ndarray) -> float:
        """Counterclockwise angular momentum about a point (sum over bodies)."""
        total = 0.0
        for m, J, r, v, w in self.bodies(q5, v5):
            d = r - point
            total += J * w + m * (d[0] * v[1] - d[1] * v[0])
        return total

    def com(self, q5: np.ndarray) -> np.ndarray:
        zero = np.zeros(5)
        return sum(m * r for m, _, r, _, _ in self.bodies(q5, zero)) / self.m

    # ----------------------------------------------------------- pinned model
    # a = (a_1, a_2, a_t) = Sp q with q = (hip_1, hip_2, pitch)
    Sp = np.array([[1, 0, 1], [0, 1, 1], [0, 0, 1]], dtype=float)

    def pinned_mass_matrix(self, q: np.ndarray) -> np.ndarray:
        a1, a2, at = self.Sp @ q
        c12 = self.m_l * self.l * self.r_l
        c13 = self.m_t * self.l * self.r_t
        Ma = np.zeros((3, 3))
        Ma[0, 0] = (
            self.J_l + self.m_l * (self.l - self.r_l) ** 2 + (self.m_l + self.m_t) * self.l**2
        )
        Ma[0, 1] = Ma[1, 0] = -c12 * np.cos(a1 - a2)
        Ma[0, 2] = Ma[2, 0] = c13 * np.cos(a1 - at)
        Ma[1, 1] = self.J_l + self.m_l * self.r_l**2
        Ma[2, 2] = self.J_t + self.m_t * self.r_t**2
        return self.Sp.T @ Ma @ self.Sp

    def pinned_bias(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        a1, a2, at = self.Sp @ q
        w1, w2, wt = self.Sp @ dq
        c12 = self.m_l * self.l * self.r_l
        c13 = self.m_t * self.l * self.r_t
        ha = np.array(
            [
                -c12 * np.sin(a1 - a2) * w2**2 + c13 * np.sin(a1 - at) * wt**2,
                c12 * np.sin(a1 - a2) * w1**2,
                -c13 * np.sin(a1 - at) * w1**2,
            ]
        )
        ha += np.array(
            [
                -self.g
                * np.sin(a1)
                * (self.m_l * (self.l - self.r_l) + (self.m_l + self.m_t) * self.l),
                self.g * self.m_l * self.r_l * np.sin(a2),
                -self.g * self.m_t * self.r_t * np.sin(at),
            ]
        )
        return self.Sp.T @ ha

    def pinned_full_state(self, q: np.ndarray, dq: np.ndarray):
        """Free-model (q5, v5) of a pinned state: hip from foot 1 at the origin."""
        a1 = q[0] + q[2]
        w1 = dq[0] + dq[2]
        q5 = np.array([-self.l * np.sin(a1), self.l * np.cos(a1), q[2], q[0], q[1]])
        v5 = np.array([-self.l * np.cos(a1) * w1, -self.l * np.sin(a1) * w1, dq[2], dq[0], dq[1]])
        return q5, v5
