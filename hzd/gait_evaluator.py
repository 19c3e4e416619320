"""Gait evaluation by quadrature of the hybrid zero dynamics (Secs. 2.3.2 and 3.1).

For impact-invariant virtual constraints ``q_J = h(theta)`` the periodic orbit follows
without iteration: on n_theta phase samples from theta+ to theta-,

* ``f_theta = 1 / (H^-T M sigma)_theta`` with ``sigma = dq/dtheta``, ``f_L1 = -m g r_CoMx``
  (Eq. 61), ``V0 = int f_L1 / f_theta dtheta`` by the trapezoidal rule (Eq. 64);
* ``delta0 = 1 - r2x m (d r_CoMz / d theta) f_theta`` at theta- (Eq. 67), with the total
  derivative along the constraints;
* the fixed point ``L1-* = -sqrt(2 V0(theta-) / (1 - delta0^2))`` (Eq. 69), the Floquet
  multiplier delta0^2 (Eq. 70), ``L1(theta)`` (Eq. 63), ``t(theta)`` (Eq. 65);
* the full state, accelerations (Eqs. 58-60, 4), torques (Eq. 5), ground force (Eq. 17),
  impact impulse (Eq. 24), cost of transport (Eq. 75) and specific energies (Eqs. 82-87),
  the basin of attraction (Eqs. 71-74) and the constraints (Eqs. 76-80).

Everything is vectorized over the samples (:class:`robot.planar_chain.PlanarChain`); the
impact uses the Pinocchio model once per evaluation.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from hzdwalk.hzd.argument_checks import optional_number, require, require_number
from hzdwalk.hzd.bezier import BezierBasis
from hzdwalk.hzd.constraint_set import block_values, constraint_rows, constraint_scales
from hzdwalk.hzd.exceptions import InvalidGaitError
from hzdwalk.hzd.gait_evaluation import ORBIT_CONSTRAINTS, GaitEvaluation
from hzdwalk.hzd.gait_parameters import GaitParameters
from hzdwalk.hzd.gait_program import PROGRAMS, GaitProgram
from hzdwalk.hzd.limits import (
    MAX_C_STAT,
    MAX_DAMPING,
    MAX_DEGREE,
    MAX_MU0,
    MAX_N_THETA,
    MAX_SLOPE,
)
from hzdwalk.hzd.orbit_constants import OrbitConstants, PhysicsParameters, constraint_inputs
from hzdwalk.hzd.reference_gait import symmetric_gait
from hzdwalk.robot import C_STAT_BAUER2015, ElasticCoupling, PlanarBiped
from hzdwalk.robot.planar_chain import PlanarChain

_TINY = 1e-12


#: Coefficient of static friction of the paper's robot and ground (Table 2).
MU0_BAUER2015 = 0.6


def _integer_in(value: object, low: int, high: int) -> bool:
    """An int (not bool) in low..high."""
    return isinstance(value, int) and not isinstance(value, bool) and low <= value <= high


@dataclass(frozen=True)
class ModelSettings:
    """Physical settings of a gait evaluation besides the robot itself.

    Attributes:
        couplings: Elastic couplings (Eqs. 37-41), rest angles in URDF joint angles.
        damping: Viscous joint damping d_J [N m s/rad] (the paper neglects it, d_J = 0,
            except in Sec. 4.2 where Table 1's 8.0 is used).
        c_stat: Coefficient of static electric power [W/(N m)^2].
        mu0: Coefficient of static friction [-].
        slope: Ground slope gamma [rad], uphill > 0; the speed is along the ground.
    """

    couplings: tuple[ElasticCoupling, ...] = ()
    damping: float = 0.0
    c_stat: float = C_STAT_BAUER2015
    mu0: float = MU0_BAUER2015
    slope: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "couplings", tuple(self.couplings))
        bounds = (("damping", False, MAX_DAMPING), ("c_stat", False, MAX_C_STAT),
                  ("mu0", True, MAX_MU0))  # fmt: skip
        for name, strict, high in bounds:
            value = getattr(self, name)
            number = isinstance(value, (int, float)) and not isinstance(value, bool)
            valid = number and math.isfinite(value) and (value > 0 if strict else value >= 0)
            if not valid or value > high:
                low = "> 0" if strict else ">= 0"
                raise InvalidGaitError(name, repr(value), f"a finite number {low} and <= {high:g}")
        slope = self.slope
        number = isinstance(slope, (int, float)) and not isinstance(slope, bool)
        if not number or not math.isfinite(slope) or abs(slope) > MAX_SLOPE:
            raise InvalidGaitError(
                "slope", repr(slope), f"a finite angle within +-{MAX_SLOPE} rad"
            )


def _swing_leg_pendulum(biped: PlanarBiped) -> tuple[float, float, float]:
    """(mass, hip-to-CoM distance, inertia about the hip) of leg 2 at the zero pose."""
    model, data = biped.model, biped.data
    pin.crba(model, data, pin.neutral(model))
    subtree = data.Ycrb[model.getJointId(biped.description.hips[1])]
    lever = float(np.hypot(subtree.lever[0], subtree.lever[2]))
    inertia_hip = float(subtree.inertia[1, 1] + subtree.mass * lever**2)
    return float(subtree.mass), lever, inertia_hip


class GaitEvaluator:
    """Evaluates gaits of one robot with fixed settings on a fixed phase grid.

    Args:
        biped: The robot.
        settings: Springs, damping, actuator and friction.
        n_theta: Number of quadrature samples (Table 2: 401).
        degree: Bezier degree n_alpha (Table 1: 11).
        tolerance: Constraint tolerance for feasibility (Table 2: TolCon = 1e-5).
    """

    def __init__(
        self,
        biped: PlanarBiped,
        settings: ModelSettings | None = None,
        n_theta: int = 401,
        degree: int = 11,
        tolerance: float = 1e-5,
    ) -> None:
        require("biped", biped, PlanarBiped, "a robot.PlanarBiped (robot.load_biped(name))")
        if settings is not None:
            require("settings", settings, ModelSettings, "an hzd.ModelSettings or None")
        require_number("tolerance", tolerance, positive=True)
        for name, value, high in (
            ("n_theta", n_theta, MAX_N_THETA),
            ("degree", degree, MAX_DEGREE),
        ):
            if not _integer_in(value, 3, high):
                raise InvalidGaitError(name, value, f"an integer in 3..{high}")
        self.biped = biped
        self.settings = settings or ModelSettings()
        self.n_theta = n_theta
        self.degree = degree
        self.tolerance = tolerance
        self.chain = PlanarChain(biped)
        self._constants: OrbitConstants | None = None
        self._physics: PhysicsParameters | None = None
        self._programs: dict[tuple[str, float], GaitProgram] = {}
        #: What the layers above build from this evaluator (the optimizer's problems), kept
        #: here so that it is dropped with the evaluator.
        self.derived: dict[Any, Any] = {}
        self._grids: dict[int, GaitEvaluator] = {}
        self._full: Any = None
        self._template: GaitEvaluator | None = None
        self.s = np.linspace(0.0, 1.0, n_theta)
        self._swing_window = (self.s >= 0.05) & (self.s <= 0.95)  # mid-swing samples
        self.basis = BezierBasis(degree, self.s)
        self.passive = biped.passive_elements(self.settings.couplings, self.settings.damping)
        d = biped.description
        self.n_J = d.n_actuated
        self._H_inv = np.linalg.inv(d.H)
        self._momentum_row = self._H_inv.T[-1]  # L1 = row . (M dq)  (Eq. 11)
        self.mass = self.chain.total_mass
        self.weight = self.mass * biped.gravity
        #: Scales that make constraint values dimensionless (see :mod:`hzd.constraint_set`).
        self.constraint_scales = constraint_scales(self.constants(), self.leg_length)
        self.swing_leg_eigenfrequency = self._swing_leg_eigenfrequency()

    def _swing_leg_eigenfrequency(self) -> float:
        """The swing leg's pendulum eigenfrequency with the linear leg-leg springs [Hz]."""
        leg_mass, leg_lever, leg_inertia = _swing_leg_pendulum(self.biped)
        k_leg_leg = sum(
            c.spring.k_plus
            for c in self.settings.couplings
            if c.kind == "leg_leg"
            and c.spring.nu_plus == 1.0
            and c.spring.k_plus == c.spring.k_minus
        )
        stiffness = leg_mass * self.biped.gravity * leg_lever + k_leg_leg
        return math.sqrt(stiffness / leg_inertia) / (2 * math.pi)

    @property
    def template(self) -> GaitEvaluator:
        """The evaluator this one shares its programs with (:meth:`with_settings`; itself
        when built on its own). What the layers above build for one spring layout belongs
        in the template's :attr:`derived`."""
        return self if self._template is None else self._template

    def with_settings(self, settings: ModelSettings) -> GaitEvaluator:
        """This evaluator with other settings, sharing what does not depend on the spring
        values when only they differ (the same couplings by kind and joint weights, the
        same damping, c_stat, mu0 and slope): the robot's constants, the compiled programs
        with their row maps and checks, and the other grids' evaluators. A solve at new
        springs then rebuilds nothing; any other change gives a new evaluator.

        Args:
            settings: The new settings.
        """
        require("settings", settings, ModelSettings, "an hzd.ModelSettings")
        if not self._same_layout(settings):
            return GaitEvaluator(self.biped, settings, self.n_theta, self.degree, self.tolerance)
        template = self.template
        other = copy.copy(template)
        other._template = template
        other.settings = settings
        other.passive = self.biped.passive_elements(settings.couplings, settings.damping)
        other.swing_leg_eigenfrequency = other._swing_leg_eigenfrequency()
        other._physics = None
        other._programs, other._grids, other.derived = {}, {}, {}
        return other

    def _same_layout(self, settings: ModelSettings) -> bool:
        """Whether ``settings`` differ from this evaluator's in spring values only."""
        mine = self.settings
        if (mine.damping, mine.c_stat, mine.mu0, mine.slope) != (
            settings.damping, settings.c_stat, settings.mu0, settings.slope
        ):  # fmt: skip
            return False
        weights, other = self.constants().spring_weights, self._spring_weights(settings)
        return len(other) == len(weights) and all(
            np.array_equal(a, b) for a, b in zip(other, weights, strict=True)
        )

    def _spring_weights(self, settings: ModelSettings) -> tuple[np.ndarray, ...]:
        """Each coupling's rows w of ``phi = w @ q_J`` on this robot."""
        d = self.biped.description
        return tuple(
            c.angle_weights(d.hip_indices, self.n_J, self.biped.leg_indices)
            for c in settings.couplings
        )

    def constants(self) -> OrbitConstants:
        """The constant arrays of this robot and grid
        (:class:`hzd.orbit_constants.OrbitConstants`)."""
        if self._constants is None:
            self._constants = self._build_constants()
        return self._constants

    def physics(self) -> PhysicsParameters:
        """Springs, damping, c_stat, mu0 and slope
        (:class:`hzd.orbit_constants.PhysicsParameters`)."""
        if self._physics is None:
            self._physics = self._build_physics()
        return self._physics

    def program(self, derivatives: str = "exact", fd_step: float = 1e-7) -> GaitProgram:
        """The c_T and constraint rows of free parameters with derivatives (cached).

        The robot's constants were checked against Pinocchio when the evaluator was made
        (:class:`robot.planar_chain.PlanarChain`); the generated program is, on the
        verdict's first use (:meth:`_check_against_pinocchio`).
        """
        key = (derivatives, fd_step)
        if key not in self._programs:
            if derivatives not in PROGRAMS:
                raise InvalidGaitError("derivatives", derivatives, f"one of {tuple(PROGRAMS)}")
            shared = self.template._programs.get(key)  # never this evaluator's own here
            if shared is not None:  # the template's compiled code and row maps
                self._programs[key] = shared.with_springs(self.physics().springs)
            else:
                program = PROGRAMS[derivatives]
                self._programs[key] = program(self.constants(), self.physics(), fd_step)
        return self._programs[key]

    def on_grid(self, n_theta: int) -> GaitEvaluator:
        """The same robot and settings on another phase grid (cached)."""
        if n_theta == self.n_theta:
            return self
        if n_theta not in self._grids:
            shared = self.template._grids.get(n_theta)  # never this evaluator's own here
            self._grids[n_theta] = (
                shared.with_settings(self.settings)
                if shared is not None
                else GaitEvaluator(self.biped, self.settings, n_theta, self.degree, self.tolerance)
            )
        return self._grids[n_theta]

    def _build_constants(self) -> OrbitConstants:
        chain, d = self.chain, self.biped.description
        limits = d.joint_limits
        return OrbitConstants(
            n=chain.n,
            n_J=self.n_J,
            H=np.asarray(d.H, dtype=float),
            H_inv=self._H_inv,
            swap=np.asarray(d.swap, dtype=int),
            theta_row=np.asarray(d.theta, dtype=float),
            momentum_row=self._momentum_row,
            angle_rows=chain._A,
            angle_offsets=chain._b,
            Dx=chain._Dx,
            Dz=chain._Dz,
            masses=chain.masses,
            rotational_mass=chain.rotational_mass,
            gravity=float(chain.gravity),
            mass=float(self.mass),
            weight=float(self.weight),
            B0=self.basis.B0,
            B1=self.basis.B1,
            B2=self.basis.B2,
            s=self.s,
            spring_weights=self._spring_weights(self.settings),
            swing_window=np.nonzero(self._swing_window)[0],
            mid_index=self.n_theta // 2,
            limit_columns=np.array([d.actuated_joints.index(n) for n, _, _ in limits], dtype=int),
            limit_lower=np.array([lower for _, lower, _ in limits], dtype=float),
            limit_upper=np.array([upper for _, _, upper in limits], dtype=float),
            foot_clearance=float(d.foot_clearance),
        )

    def _build_physics(self) -> PhysicsParameters:
        s = self.settings
        springs = np.array(
            [
                [
                    c.spring.k_plus,
                    c.spring.k_minus,
                    c.spring.nu_plus,
                    c.spring.nu_minus,
                    c.spring.rest_angle,
                ]
                for c in s.couplings
            ],
            dtype=float,
        ).reshape(len(s.couplings), 5)
        return PhysicsParameters(
            springs, float(s.damping), float(s.c_stat), float(s.mu0), float(s.slope)
        )

    @property
    def walking_speed_limit(self) -> float:
        """sqrt(g l) [m/s]: at Froude number 1 the hip's arc over the stance foot needs more
        than gravity to hold it down, so no walking gait reaches this speed."""
        return math.sqrt(self.biped.gravity * self.leg_length)

    @property
    def leg_length(self) -> float:
        """Hip-to-foot distance l of leg 1 standing [m] (floored at 0.1 m)."""
        return max(self.biped.leg_length, 0.1)

    # --------------------------------------------------------------- evaluation
    def evaluate(
        self, params: GaitParameters, target_speed: float | None = None
    ) -> GaitEvaluation:
        """Evaluate one gait.

        Args:
            params: Impact-invariant parameters (see :func:`hzd.gait_parameters.impact_invariant`).
            target_speed: When given, the speed constraint (Eq. 76) is reported [m/s].

        Returns:
            The orbit, metrics and constraints; infeasible gaits carry their reasons.
        """
        return self.evaluate_batch([params], target_speed)[0]

    def evaluate_batch(
        self, gaits: Sequence[GaitParameters], target_speed: float | None = None
    ) -> list[GaitEvaluation]:
        """Evaluate several gaits in one vectorized pass (same results as one by one)."""
        target_speed = optional_number("target_speed", target_speed, positive=True)
        for params in gaits:
            require("params", params, GaitParameters, "an hzd.GaitParameters")
            if params.alpha.shape != (self.n_J, self.degree + 1):
                raise InvalidGaitError(
                    "alpha shape", params.alpha.shape, f"({self.n_J}, {self.degree + 1})"
                )
        alpha = np.array([g.alpha for g in gaits])
        theta_minus = np.array([g.theta_minus for g in gaits])
        theta_plus = np.array([g.theta_plus for g in gaits])
        arrays = self.orbit_arrays(alpha, theta_minus, theta_plus)
        constraints = self.constraint_values(arrays, target_speed)
        return [self._result(arrays, constraints, k) for k in range(len(gaits))]

    def orbit_arrays(
        self, alpha: np.ndarray, theta_minus: np.ndarray, theta_plus: np.ndarray
    ) -> dict[str, np.ndarray]:
        """The orbit of G gaits as named arrays with a leading gait axis.

        The generated program's ``"full"`` variant (:mod:`hzd.generated_orbit`, from the
        one definition :mod:`hzd.orbit_model`), then the basin of attraction (Eqs. 71-74).

        Args:
            alpha: Shape (G, n_J, n_alpha + 1) [rad].
            theta_minus: Shape (G,) [rad].
            theta_plus: Shape (G,) [rad].

        Returns:
            Named arrays (:func:`hzd.generated_orbit.full_arrays`): per-sample quantities
            of shape (G, N, ...) and scalars of shape (G,).
        """
        gaits = [
            self._full_arrays(*gait) for gait in zip(alpha, theta_minus, theta_plus, strict=True)
        ]
        a = {name: np.array([gait[name] for gait in gaits]) for name in gaits[0]}
        with np.errstate(all="ignore"):
            a["L1_basin_max"], a["L1_basin_min"] = self._basin(a)
        return a

    def _full_arrays(
        self, alpha: np.ndarray, theta_minus: float, theta_plus: float
    ) -> dict[str, np.ndarray]:
        """The ``"full"`` program's arrays of one gait (built and checked against
        Pinocchio on first use)."""
        from hzdwalk.hzd.generated_orbit import CompiledOrbit, split_full

        c, p = self.constants(), self.physics()
        if self._full is None:  # built and checked once per template
            self._full = self.template._full
        first = self._full is None
        if first:
            self._full = self.template._full = CompiledOrbit(c, "full")
        head = np.concatenate([np.ravel(alpha, order="F"), [theta_plus, theta_minus]])
        values, _ = self._full(head, p.springs, p.damping, p.c_stat, self.gravity_components)
        arrays = split_full(values, c.n, c.n_J, len(c.s))
        if first:
            self._check_against_pinocchio()
        return arrays

    @property
    def gravity_components(self) -> np.ndarray:
        """``(g_x, g_z)`` in the ground frame of this evaluation's slope [m/s^2]."""
        from hzdwalk.hzd.orbit_model import gravity_vector

        return gravity_vector(self.biped.gravity, float(self.settings.slope))

    def _check_against_pinocchio(self) -> None:
        """Compare the generated program with Pinocchio (CRBA, RNEA, Jacobians and the
        impact on the full model) on three samples of the symmetric gait.

        Raises:
            InvalidGaitError: A quantity deviates by more than 1e-9 of its scale.
        """
        gait = symmetric_gait(self.biped, degree=self.degree)
        a = self._full_arrays(gait.alpha, gait.theta_minus, gait.theta_plus)
        biped, N = self.biped, self.n_theta
        checks: list[tuple[str, np.ndarray, np.ndarray]] = []
        with biped.gravity_in_ground_frame(*self.gravity_components):
            for k in (0, N // 2, N - 1):
                q, dq, ddq = a["q"][k], a["dq"][k], a["ddq"][k]
                terms = biped.stance_terms(q, dq)
                joint_torque = a["u"][k] + a["passive"][k]
                checks += [
                    ("M dq/dtheta", terms.M @ a["sigma"][k], a["M_sigma"][k]),
                    ("generalized forces", terms.M @ ddq + terms.h, biped.B @ joint_torque),
                    (
                        "ground force",
                        terms.force_matrix @ ddq + terms.force_bias,
                        a["ground_force"][k],
                    ),
                    ("centre of mass", terms.com, a["com"][k]),
                    ("swing foot", terms.foot_2, a["swing_foot"][k]),
                    ("swing-foot velocity", terms.foot_2_velocity, a["swing_velocity"][k]),
                    ("L1", np.array([biped.stance_angular_momentum(q, dq)]), a["L1"][k : k + 1]),
                ]
        impact = biped.impact(a["q"][-1], a["dq"][-1])
        checks.append(("impact impulse", impact.impulse, a["impulse"]))
        for name, reference, generated in checks:
            error = float(np.abs(generated - reference).max())
            scale = 1.0 + float(np.abs(reference).max())
            if not error <= 1e-9 * scale:
                raise InvalidGaitError(
                    f"generated orbit {name}",
                    f"deviation {error:.3g} from Pinocchio",
                    "agreement to 1e-9 (report this robot as a bug)",
                )

    def _basin(self, a: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """Bounds on L1- of the basin of attraction (Eqs. 71-74).

        F1 is affine in lambda = (L1-)^2: unilateral contact, then stiction on both sides,
        each ``a + c lambda <= 0``, bound lambda from above; L1 must not vanish on the way.
        """
        A, mu0 = self.n_J, self.settings.mu0
        M_sigma, K, G_force = a["M_sigma"], a["K"], a["G_force"]
        f_theta, V0, floquet = a["f_theta"], a["V0"], a["floquet"]
        body_velocity, body_curvature = a["body_velocity"], a["body_curvature"]
        ratio_K = (K[..., A] / M_sigma[..., A])[..., None]
        quadratic = (body_curvature - ratio_K * body_velocity) * f_theta[..., None] ** 2
        constant = -(G_force[..., A] / M_sigma[..., A])[..., None] * body_velocity
        constant[..., 1] += self.weight
        P = constant + quadratic * 2.0 * V0[..., None]
        Q = quadratic * floquet[:, None, None]
        lambda_max = np.full(len(floquet), np.inf)
        for low, slope in (
            (-P[..., 1], -Q[..., 1]),
            (P[..., 0] - mu0 * P[..., 1], Q[..., 0] - mu0 * Q[..., 1]),
            (-P[..., 0] - mu0 * P[..., 1], -Q[..., 0] - mu0 * Q[..., 1]),
        ):
            bound = np.where(slope > _TINY, -low / np.where(slope > _TINY, slope, 1.0), np.inf)
            lambda_max = np.minimum(lambda_max, bound.min(axis=1))
        L1_max = -np.sqrt(np.maximum(-2.0 * V0.min(axis=1), 0.0) / np.maximum(floquet, _TINY))
        L1_min = np.where(lambda_max >= 0, -np.sqrt(np.abs(lambda_max)), np.nan)
        return L1_max, L1_min

    def constraint_values(
        self, arrays: dict[str, np.ndarray], target_speed: float | None = None
    ) -> dict[str, np.ndarray]:
        """The value of each block of :mod:`hzd.constraint_set` per gait, shape (G,)."""
        with np.errstate(all="ignore"):
            inputs = constraint_inputs(arrays)
            rows = constraint_rows(np, self.constants(), self.physics(), inputs, target_speed)
        values = block_values(rows)
        return {k: np.where(np.isfinite(v), v, 1e12) for k, v in values.items()}

    def limit_excess(self, q: np.ndarray) -> np.ndarray:
        """Excess over the description's joint limits, shape (G, N, 2 x limits) [rad]."""
        d = self.biped.description
        columns = []
        for name, lower, upper in d.joint_limits:
            angle = q[..., d.actuated_joints.index(name)]
            columns += [lower - angle, angle - upper]
        return np.stack(columns, axis=-1)

    def _result(
        self, arrays: dict[str, np.ndarray], constraint_arrays: dict[str, np.ndarray], k: int
    ) -> GaitEvaluation:
        """The :class:`GaitEvaluation` of gait k of a batch."""
        constraints = {name: float(v[k]) for name, v in constraint_arrays.items()}
        reasons = tuple(
            f"no periodic orbit: {name} = {constraints[name]:.6g} must be < 0"
            for name in ORBIT_CONSTRAINTS
            if not constraints[name] < 0.0
        )
        a = {name: value[k] for name, value in arrays.items()}
        step_length, step_time = float(a["step_length"]), float(a["time"][-1])
        distance = self.weight * step_length
        denominator = distance if abs(distance) > _TINY else _TINY
        dt = np.diff(a["time"])
        positive_time = step_time > _TINY
        L1_min = float(a["L1_basin_min"])
        basin = (float(a["L1_basin_max"]) - L1_min) / abs(float(a["L1_minus"]))
        scalars: dict[str, float | None] = {
            "cost_of_transport": float(a["consumed"]) / denominator,
            "speed": step_length / step_time if abs(step_time) > _TINY else 0.0,
            "step_length": step_length,
            "step_time": step_time,
            "step_frequency": 1.0 / step_time if positive_time else 0.0,
            "double_step_frequency": 0.5 / step_time if positive_time else 0.0,
            "swing_leg_eigenfrequency": self.swing_leg_eigenfrequency,
            "theta_plus": float(a["theta_plus"]),
            "theta_minus": float(a["theta_minus"]),
            "delta0": float(a["delta0"]),
            "floquet_multiplier": float(a["floquet"]),
            "L1_minus": float(a["L1_minus"]),
            "L1_plus": float(a["L1_plus"]),
            "V0_minus": float(a["V0_minus"]),
            "basin_L1_max": float(a["L1_basin_max"]),
            "basin_L1_min": L1_min,
            "basin_relative_size": basin,
            "e_mech_pos": float(a["mech_pos"]) / denominator,
            "e_mech_neg": float(a["mech_neg"]) / denominator,
            "e_imp": -float(a["kinetic"][0] - a["kinetic"][-1]) / denominator,
            "e_ela": float(np.ptp(a["elastic"])) / denominator,
            "e_stat": float(a["static"]) / denominator,
            "energy_per_step": float(a["consumed"]),
            "mean_com_x": float(dt @ (0.5 * (a["com"][1:, 0] + a["com"][:-1, 0])) / step_time)
            if positive_time
            else 0.0,
            "max_abs_torque": float(np.max(np.abs(a["u"]))),
        }
        scalars = {
            name: (value if value is not None and math.isfinite(value) else None)
            for name, value in scalars.items()
        }
        return GaitEvaluation(
            theta=a["theta"],
            time=a["time"],
            q=a["q"],
            dq=a["dq"],
            ddq=a["ddq"],
            u=a["u"],
            passive_torque=a["passive"],
            ground_force=a["ground_force"],
            swing_foot=a["swing_foot"],
            swing_foot_velocity=a["swing_velocity"],
            L1=a["L1"],
            V0=a["V0"],
            f_theta=a["f_theta"],
            f_L1=a["f_L1"],
            impulse=a["impulse"],
            scalars=scalars,
            constraints=constraints,
            orbit_exists=not reasons,
            tolerance=self.tolerance,
            reasons=reasons,
            scales=self.constraint_scales,
        )
