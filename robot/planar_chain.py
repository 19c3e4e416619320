"""The planar geometry of a biped: the constants the one definition of the physics reads.

:class:`PlanarChain` reads the kinematic tree and inertias from the Pinocchio model of a
:class:`~robot.planar_biped.PlanarBiped` and writes every point of interest (body CoMs,
foot 2) relative to the pinned foot 1 as a signed sum of rotated constant vectors,

    r = sum_t R(a_t . q + b_t) d_t,

with ``a_t`` a 0/1 row over the stance coordinates (the joints whose rotation turns the
vector) and ``R`` the counterclockwise rotation in the x-z plane: the rows ``A``, offsets
``b``, vectors ``D``, masses and rotational mass that :mod:`hzd.orbit_model` (the one
definition of the stance dynamics, impact and everything after) is built from.

On construction the geometry is checked against Pinocchio: the mass matrix and the bias
forces it implies (Kane's equations for a planar chain,
``M = sum_b m_b J_b^T J_b + I_b A_b^T A_b``, ``Q = sum_b m_b J_b^T (drift_b + g e_z)``,
numpy over a leading sample axis), the CoM and foot 2, at a random state; a URDF the
planar model cannot reproduce is refused there. The generated program is checked against
Pinocchio again on its first use (:meth:`hzd.GaitEvaluator.orbit_arrays`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hzdwalk.robot.exceptions import NotPlanarBipedError
from hzdwalk.robot.planar_biped import PlanarBiped


@dataclass(frozen=True)
class ChainSamples:
    """Stance quantities at N samples, foot 1 pinned at the origin.

    Attributes:
        M: Mass matrices, shape (N, n, n), or None when not requested.
        com: CoM positions (x, z), shape (N, 2) [m].
        com_jacobian: Shape (N, 2, n).
        foot_2: Swing-foot positions, shape (N, 2) [m].
        foot_2_jacobian: Shape (N, 2, n).
        jacobians: Jacobians of all points (body CoMs, then foot 2), shape (2, n, P, N),
            samples last.
        cos: cos of the distinct link angles, shape (U, N).
        sin: sin of the distinct link angles, shape (U, N).
    """

    M: np.ndarray | None
    com: np.ndarray
    com_jacobian: np.ndarray
    foot_2: np.ndarray
    foot_2_jacobian: np.ndarray
    jacobians: np.ndarray
    cos: np.ndarray
    sin: np.ndarray


def _planar_angle(rotation: np.ndarray) -> float:
    """Counterclockwise (about -y) angle of a rotation about the y axis."""
    return float(np.arctan2(-rotation[0, 2], rotation[0, 0]))


class PlanarChain:
    """Vectorized stance dynamics of a planar biped (see the module docstring).

    Args:
        biped: The validated biped whose Pinocchio model defines the chain.
        check: Compare against the Pinocchio path at a random state and raise on mismatch.
    """

    def __init__(self, biped: PlanarBiped, check: bool = True) -> None:
        model = biped.model
        self.biped = biped
        self.n = n = biped.n
        self.gravity = biped.gravity
        stance_of_v = {int(v): i for i, v in enumerate(biped.stance_index)}
        pitch_joint = model.getJointId(biped.description.base_joints[2])

        def chain(joint: int) -> list[int]:
            joints = []
            while joint >= pitch_joint:
                joints.append(joint)
                joint = model.parents[joint]
            return joints[::-1]

        def rows(joint: int) -> tuple[np.ndarray, float]:
            a, b = np.zeros(n), 0.0
            for k in chain(joint):
                a[stance_of_v[model.joints[k].idx_v]] += 1.0
                b += _planar_angle(model.jointPlacements[k].rotation)
            return a, b

        def point_terms(joint: int, offset: np.ndarray, sign: float) -> list[tuple]:
            links = chain(joint)
            terms = []
            for position, k in enumerate(links):
                if position + 1 < len(links):
                    d = model.jointPlacements[links[position + 1]].translation[[0, 2]]
                else:
                    d = offset
                a, b = rows(k)
                terms.append((a, b, sign * np.asarray(d, dtype=float)))
            return terms

        foot_frames = [model.frames[f] for f in biped.foot_frame_ids]
        foot_1_terms = point_terms(
            foot_frames[0].parentJoint, foot_frames[0].placement.translation[[0, 2]], -1.0
        )
        points: list[list[tuple]] = []
        masses, inertias, angle_rows = [], [], []
        for j in range(1, model.njoints):
            inertia = model.inertias[j]
            if inertia.mass <= 0.0:
                continue
            if j < pitch_joint:
                raise NotPlanarBipedError(
                    f"body of joint {model.names[j]!r}",
                    f"mass {inertia.mass}",
                    "massless virtual links for the planar base",
                )
            masses.append(inertia.mass)
            inertias.append(inertia.inertia[1, 1])
            angle_rows.append(rows(j)[0])
            points.append(point_terms(j, inertia.lever[[0, 2]], 1.0) + foot_1_terms)
        points.append(
            point_terms(
                foot_frames[1].parentJoint, foot_frames[1].placement.translation[[0, 2]], 1.0
            )
            + foot_1_terms
        )
        # Merge terms that turn with the same angle: r_p = sum_u R(phi_u) D[p, u].
        keys: list[tuple] = []
        for terms in points:
            for a, b, _ in terms:
                key = (*a.tolist(), round(b, 12))
                if key not in keys:
                    keys.append(key)
        D = np.zeros((len(points), len(keys), 2))
        for p, terms in enumerate(points):
            for a, b, d in terms:
                D[p, keys.index((*a.tolist(), round(b, 12)))] += d
        self._A = np.array([k[:n] for k in keys])  # (U, n) angle rows
        self._b = np.array([k[n] for k in keys])  # (U,) angle offsets
        self._Dx, self._Dz = D[..., 0], D[..., 1]  # (P, U)
        # Jacobian factors, stacked over the coordinate i: rows i * P + p
        self._Gx = np.concatenate([self._Dx * self._A[:, i] for i in range(n)])
        self._Gz = np.concatenate([self._Dz * self._A[:, i] for i in range(n)])
        self.masses = np.array(masses)
        self.body_inertias = np.array(inertias)
        self.total_mass = float(self.masses.sum())
        self.angle_rows = np.array(angle_rows)  # (B, n)
        self.rotational_mass = np.einsum(
            "b,bi,bj->ij", self.body_inertias, self.angle_rows, self.angle_rows
        )
        # reflected rotor inertias N^2 J_m (Pinocchio's armature) of the actuated joints
        joints = np.arange(n - 1)
        self.rotational_mass[joints, joints] += model.armature[biped.actuated_index]
        self._sqrt_masses = np.sqrt(self.masses)
        self._mass_fractions = self.masses / self.total_mass
        if check:
            self._check_against_pinocchio()

    @property
    def n_points(self) -> int:
        """Number of tracked points: the massive bodies' CoMs, then foot 2."""
        return self._Dx.shape[0]

    def samples(self, q: np.ndarray, mass_matrix: bool = True) -> ChainSamples:
        """Positions, Jacobians and (optionally) mass matrices at N configurations.

        Args:
            q: Stance coordinates, shape (N, n) [rad].
            mass_matrix: Also form the (N, n, n) mass matrices.
        """
        N, n, P = q.shape[0], self.n, self.n_points
        phi = self._A @ q.T + self._b[:, None]  # (U, N)
        c, s = np.cos(phi), np.sin(phi)
        x = self._Dx @ c - self._Dz @ s  # (P, N)
        z = self._Dx @ s + self._Dz @ c
        # Omega R d = (-(R d)_z, (R d)_x): d x / d q_i and d z / d q_i
        jx = -(self._Gx @ s + self._Gz @ c)  # (n P, N)
        jz = self._Gx @ c - self._Gz @ s
        jac = np.empty((2, n, P, N))
        jac[0], jac[1] = jx.reshape(n, P, N), jz.reshape(n, P, N)
        bodies = jac[:, :, :-1]
        M = None
        if mass_matrix:
            weighted = bodies * self._sqrt_masses[None, None, :, None]
            flat = weighted.transpose(1, 0, 2, 3).reshape(n, -1, N)
            M = np.einsum("iaN,jaN->Nij", flat, flat) + self.rotational_mass
        fractions = self._mass_fractions
        com, foot_2 = np.empty((N, 2)), np.empty((N, 2))
        com[:, 0], com[:, 1] = fractions @ x[:-1], fractions @ z[:-1]
        foot_2[:, 0], foot_2[:, 1] = x[-1], z[-1]
        return ChainSamples(
            M=M,
            com=com,
            com_jacobian=(bodies * fractions[:, None]).sum(axis=2).transpose(2, 0, 1),
            foot_2=foot_2,
            foot_2_jacobian=jac[:, :, -1].transpose(2, 0, 1),
            jacobians=jac,
            cos=c,
            sin=s,
        )

    def drift(self, samples: ChainSamples, dq: np.ndarray) -> np.ndarray:
        """Velocity-product accelerations ``J_dot dq`` of all points, shape (2, P, N).

        Points are the massive bodies' CoMs, then foot 2 (last).
        """
        rates = (self._A @ dq.T) ** 2  # (U, N)
        rc, rs = rates * samples.cos, rates * samples.sin
        return -np.stack([self._Dx @ rc - self._Dz @ rs, self._Dx @ rs + self._Dz @ rc])

    def generalized_force(self, samples: ChainSamples, accelerations: np.ndarray) -> np.ndarray:
        """``sum_b m_b J_b^T a_b`` for body-CoM accelerations a of shape (2, B, N) -> (N, n)."""
        weighted = accelerations * self.masses[None, :, None]  # (2, B, N)
        bodies = samples.jacobians[:, :, :-1]  # (2, n, B, N)
        return (bodies * weighted[:, None]).sum(axis=(0, 2)).T

    def bias(self, samples: ChainSamples, dq: np.ndarray) -> np.ndarray:
        """Coriolis, centrifugal and gravity forces Q(q, dq), shape (N, n)."""
        drift = self.drift(samples, dq)[:, :-1]
        drift[1] += self.gravity
        return self.generalized_force(samples, drift)

    def _check_against_pinocchio(self) -> None:
        rng = np.random.default_rng(7)
        q = rng.uniform(-0.6, 0.6, self.n)
        dq = rng.uniform(-2.0, 2.0, self.n)
        reference = self.biped.stance_terms(q, dq)
        samples = self.samples(q[None])
        errors = {
            "mass matrix": np.abs(np.asarray(samples.M)[0] - reference.M).max(),
            "bias forces": np.abs(self.bias(samples, dq[None])[0] - reference.h).max(),
            "CoM": np.abs(samples.com[0] - reference.com).max(),
            "foot 2": np.abs(samples.foot_2[0] - reference.foot_2).max(),
        }
        scale = 1.0 + np.abs(reference.M).max() + np.abs(reference.h).max()
        for name, error in errors.items():
            if error > 1e-9 * scale:
                raise NotPlanarBipedError(
                    f"planar chain {name}",
                    f"deviation {error:.3g} from Pinocchio",
                    "a tree of x-z joints that the planar model reproduces",
                )
