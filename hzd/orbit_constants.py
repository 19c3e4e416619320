"""The constant arrays of one robot on one phase grid, and the orbit quantities the rows read.

:class:`OrbitConstants` is what the one definition of the physics (:mod:`hzd.orbit_model`)
and the rows (:mod:`hzd.constraint_set`) are built from; :class:`PhysicsParameters` the
continuous settings they are differentiated with respect to; :class:`ConstraintInputs` the
orbit arrays the cost and the constraints read (from the generated program,
:mod:`hzd.generated_orbit`).

Stance kinematics follow :class:`robot.planar_chain.PlanarChain`: every tracked point
(body CoMs, then foot 2) is ``r_p = sum_u R(phi_u) D[p, u]`` with link angles
``phi = A q + b``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

#: Floor of divisors that vanish only where no orbit exists (keeps values finite).
TINY = 1e-12
#: Floor of |theta- - theta+| in the impact-invariance completion [rad].
MIN_SPAN = 1e-9
#: Floor of |step time| in the speed (keeps values finite where no orbit exists) [s].
MIN_STEP_TIME = 1e-9
#: Floor of the step length in the optimizer's objective, where no orbit exists [m].
OBJECTIVE_STEP_FLOOR = 0.01

Arrays = dict[str, Any]


@dataclass(frozen=True, eq=False)
class OrbitConstants:
    """Everything fixed about one robot on one phase grid (numpy arrays, read only).

    Attributes:
        n: Stance coordinates; n_J: actuated joints (coordinate n_J is unactuated).
        H, H_inv: ``(q_J, theta) = H q`` (Eq. 9) and its inverse.
        swap: Leg relabeling ``q+ = q-[swap]`` (Eq. 26).
        theta_row: c_theta of ``theta = c_theta q`` (Eq. 8).
        momentum_row: ``L1 = momentum_row . (M dq)`` (Eq. 11).
        angle_rows, angle_offsets: Link angles ``phi = A q + b``, shapes (U, n), (U,).
        Dx, Dz: Point vectors ``D[p, u]`` (bodies, then foot 2), shapes (P, U) [m].
        masses: Body masses (B,) [kg]; rotational_mass: ``sum_b I_b A_b^T A_b`` (n, n).
        gravity [m/s^2], mass [kg], weight [N].
        B0, B1, B2: Bernstein bases of h, dh/ds, d2h/ds2 on the grid, (N, n_alpha + 1).
        s: Normalized phases (N,).
        spring_weights: Per coupling, the rows w of ``phi = w q_J`` (S, n_J).
        swing_window: Mid-swing sample indices; mid_index: the mid-step sample.
        limit_columns, limit_lower, limit_upper: Joint limits on q_J columns [rad].
        foot_clearance: Required mid-step swing-foot height [m] (0: no clearance rows).
    """

    n: int
    n_J: int
    H: np.ndarray
    H_inv: np.ndarray
    swap: np.ndarray
    theta_row: np.ndarray
    momentum_row: np.ndarray
    angle_rows: np.ndarray
    angle_offsets: np.ndarray
    Dx: np.ndarray
    Dz: np.ndarray
    masses: np.ndarray
    rotational_mass: np.ndarray
    gravity: float
    mass: float
    weight: float
    B0: np.ndarray
    B1: np.ndarray
    B2: np.ndarray
    s: np.ndarray
    spring_weights: tuple[np.ndarray, ...]
    swing_window: np.ndarray
    mid_index: int
    limit_columns: np.ndarray
    limit_lower: np.ndarray
    limit_upper: np.ndarray
    foot_clearance: float

    @property
    def degree(self) -> int:
        """n_alpha, the Bezier degree."""
        return self.B0.shape[1] - 1

    @property
    def n_theta(self) -> int:
        """Number of phase samples."""
        return self.B0.shape[0]


@dataclass(frozen=True)
class PhysicsParameters:
    """The continuous settings an evaluation is differentiated with respect to.

    Attributes:
        springs: Per coupling ``(k+, k-, nu+, nu-, phi_0)``, shape (C, 5) (Eq. 37).
        damping: Viscous joint damping d_J [N m s/rad].
        c_stat: Coefficient of static electric power [W/(N m)^2].
        mu0: Coefficient of static friction [-].
        slope: Ground slope gamma [rad], uphill > 0 (gravity turned by gamma in the ground
            frame, :func:`gravity_components`).
    """

    springs: Any
    damping: Any
    c_stat: Any
    mu0: Any
    slope: Any = 0.0


def gravity_components(gravity: float, slope: float) -> tuple[float, float]:
    """``(g_x, g_z)`` in the ground frame (x along the ground, walking direction) for a
    slope of ``slope`` rad, uphill > 0 [m/s^2]; level ground is ``(0, -g)``."""
    return -gravity * math.sin(slope), -gravity * math.cos(slope)


@dataclass(frozen=True)
class ConstraintInputs:
    """The orbit quantities the cost and the constraints read, for G gaits.

    Read from the generated program (:mod:`hzd.generated_orbit`, values and derivatives
    alike; :func:`constraint_inputs` of the named arrays of the verdict). Shapes:
    (G,) for scalars, (G, N, ...) along the step.

    Attributes:
        q: Stance coordinates (G, N, n) [rad].
        time: t(theta) (Eq. 65), (G, N) [s].
        ground_force: F1 ground-on-robot (x, z) (Eq. 17), (G, N, 2) [N].
        swing_foot: Foot 2 relative to foot 1 (x, z), (G, N, 2) [m].
        swing_velocity: Its velocity, (G, N, 2) [m/s].
        L1_squared: (L1)^2 along the step (Eq. 63), (G, N) [kg^2 m^4/s^2].
        momentum_gain: (M sigma)_theta, ``L1 = gain dtheta/dt``, (G, N) [kg m^2].
        impulse: Impact impulse at foot 2, ground-on-robot (Eq. 24), (G, 2) [N s].
        span: theta- - theta+ [rad]; floquet: delta0^2 (Eq. 70); V0_minus: V0(theta-)
            (Eq. 64); delta0: Eq. 67; consumed: electric energy per step (Eq. 75) [J];
            step_length: r2x(theta-) [m]; cost_of_transport: c_T (Eq. 75) [-]; speed:
            step length / step time (Eq. 76) [m/s]; objective: the optimizer's guarded
            c_T (:meth:`hzd.orbit_model.OrbitModel.step_metrics`) [-].
    """

    q: Any
    time: Any
    ground_force: Any
    swing_foot: Any
    swing_velocity: Any
    L1_squared: Any
    momentum_gain: Any
    impulse: Any
    span: Any
    floquet: Any
    V0_minus: Any
    delta0: Any
    consumed: Any
    step_length: Any
    cost_of_transport: Any
    speed: Any
    objective: Any

    @classmethod
    def zeros(cls, G: int, N: int, n: int) -> ConstraintInputs:
        """Zero arrays of the shapes above (for what depends on the shapes only, such as
        the number of rows of each constraint block)."""
        shapes = {"q": (G, N, n), "time": (G, N), "L1_squared": (G, N)}
        shapes.update({"momentum_gain": (G, N), "impulse": (G, 2)})
        shapes.update({k: (G, N, 2) for k in ("ground_force", "swing_foot", "swing_velocity")})
        return cls(**{f.name: np.zeros(shapes.get(f.name, (G,))) for f in fields(cls)})


def constraint_inputs(a: Arrays) -> ConstraintInputs:
    """The :class:`ConstraintInputs` part of named orbit arrays
    (:meth:`hzd.GaitEvaluator.orbit_arrays`, the tests' reference)."""
    return ConstraintInputs(**{f.name: a[f.name] for f in fields(ConstraintInputs)})
