"""Values and derivatives of the orbit, generated from its one definition and compiled.

:mod:`hzd.orbit_model` defines the physics once as CasADi expressions. This module
composes them into one program per robot, grid and spring layout and lets CasADi generate
every derivative:

1. the completion (alpha_0, alpha_1, theta+) and its Jacobian in the free parameters;
2. pass 1 per sample (mapped over the grid), values only: q, the swing foot, the gain and
   dV0/dtheta;
3. the zero dynamics' values: V0 and t as folds (``mapaccum``) of one trapezoid step, the
   orbit's closure, the phase rate;
4. pass 2 per sample: torques, springs, ground force and power, and the tangents of what
   the rows read, from their *local* Jacobian in the sample's few inputs (theta, h,
   dh/dtheta, d2h/dtheta2 of each joint) times those inputs' seed tangents (a free Bezier
   coefficient's seeds are constants, so CasADi's sparsity drops the zero products);
   dtheta/dt's partials come out on their own, combined once its tangents are known;
5. the zero dynamics' tangents, each stage's generated local derivatives times its inputs'
   tangents; the step's energy by its reverse-mode gradient.

A variant returns the orbit arrays of :mod:`hzd.kernel_layout` flattened (``array,
component, sample``, :class:`ElementLayout`) and, with seeds, the tangents of the
elements the rows read (:meth:`_Builder.tangent_elements`). CasADi emits it as C; the
system's C compiler builds it into a shared library, cached on disk under a key of the
code (both modules, CasADi, the flags) and of every constant of the robot and grid.
Without a compiler the program runs in CasADi's virtual machine (slower, same numbers).
"""

from __future__ import annotations

import contextlib
import ctypes
import fcntl
import functools
import hashlib
import os
import shutil
import subprocess
import tempfile
import weakref
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import casadi as ca
import numpy as np

from hzdwalk.hzd import orbit_model
from hzdwalk.hzd.compiled_cache import announce_build
from hzdwalk.hzd.kernel_layout import SCALARS, array_index, array_shapes
from hzdwalk.hzd.orbit_constants import OrbitConstants
from hzdwalk.hzd.orbit_model import OrbitModel, stance_for_forces

#: Seed directions of each variant: none (values), the free gait parameters, the physics
#: vector (springs row-major, then damping); ``"full"``: every orbit array of given
#: alpha and theta+ (the verdict, :meth:`hzd.GaitEvaluator.orbit_arrays`), values only.
VARIANTS = (None, "x", "physics", "full")
#: Flags of the C compiler (no fast-math; GCC's default FMA contraction is on, so the bits
#: agree on one CPU type: -ffp-contract=off would make them agree across types, at other
#: last digits than the committed results were computed with).
COMPILER_FLAGS = ("-O3", "-march=native", "-fPIC", "-shared")
#: Where compiled programs are kept (``HZDWALK_CACHE`` overrides).
CACHE_FOLDER = Path(os.environ.get("HZDWALK_CACHE", Path.home() / ".cache" / "hzdwalk" / "orbits"))


@dataclass(frozen=True)
class ElementLayout:
    """Where each orbit array sits in the program's rows.

    Attributes:
        shapes: Per array of :data:`hzd.kernel_layout.ARRAYS`: (components, samples).
        starts: First row of each array; element ``(a, i, j)`` is row
            ``starts[a] + i * shapes[a][1] + j``.
    """

    shapes: tuple[tuple[int, int], ...]
    starts: tuple[int, ...]

    @classmethod
    def of(cls, n: int, N: int) -> ElementLayout:
        """The layout for n stance coordinates on N samples
        (:func:`hzd.kernel_layout.array_shapes`)."""
        shapes = array_shapes(n, N)
        sizes = [A * B for A, B in shapes]
        return cls(shapes, tuple(int(v) for v in np.cumsum([0, *sizes[:-1]])))

    @property
    def n_elements(self) -> int:
        A, B = self.shapes[-1]
        return self.starts[-1] + A * B

    def index(self, array: np.ndarray, component: np.ndarray, sample: np.ndarray) -> np.ndarray:
        """Rows of elements ``(array, component, sample)``."""
        starts = np.asarray(self.starts)[array]
        samples = np.asarray([B for _, B in self.shapes])[array]
        return starts + component * samples + sample


def spring_rows(c: OrbitConstants) -> int:
    """S: the most rows w of any coupling (the weights input is (C, S n_J), zero-padded)."""
    return max((np.atleast_2d(w).shape[0] for w in c.spring_weights), default=1)


def padded_weights(c: OrbitConstants) -> np.ndarray:
    """The couplings' rows as the program's weights input, (C, S n_J) row-major."""
    S, n_J = spring_rows(c), c.n_J
    weights = np.zeros((len(c.spring_weights), S * n_J))
    for j, w in enumerate(c.spring_weights):
        rows = np.atleast_2d(w)
        weights[j, : rows.size] = rows.reshape(-1)
    return weights


def n_free(c: OrbitConstants) -> int:
    """The free gait parameters x: alpha_2 .. alpha_n of each joint, then theta-."""
    return c.n_J * (c.degree - 1) + 1


def n_directions(c: OrbitConstants, wrt: str | None) -> int:
    """Seed directions of a variant."""
    return {None: 0, "x": n_free(c), "physics": 5 * len(c.spring_weights) + 1, "full": 0}[wrt]


def n_head(c: OrbitConstants, wrt: str | None) -> int:
    """The first input's size: x, or (variant ``"full"``) ``[vec(alpha), theta+, theta-]``
    with alpha column-major."""
    return c.n_J * (c.degree + 1) + 2 if wrt == "full" else n_free(c)


def full_arrays(n: int, n_J: int) -> tuple[tuple[str, int, bool], ...]:
    """``(name, components, along the step)`` of the ``"full"`` variant's arrays in output
    order: per sample (N, components) (a single component: (N,)), else a value of the
    step (components 1: a scalar)."""
    along = [("theta", 1), ("q", n), ("sigma", n), ("M_sigma", n), ("K", n)]
    along += [("G_force", n), ("com", 2), ("swing_foot", 2), ("body_velocity", 2)]
    along += [("body_curvature", 2), ("swing_rate", 2), ("momentum_gain", 1), ("f_L1", 1)]
    along += [("V0", 1), ("L1_squared", 1), ("L1", 1), ("f_theta", 1), ("theta_dot", 1)]
    along += [("time", 1), ("dq", n), ("ddq", n), ("u", n_J), ("passive", n_J)]
    along += [("ground_force", 2), ("swing_velocity", 2), ("kinetic", 1), ("elastic", 1)]
    step = [("impulse", 2)] + [(name, 1) for name in FULL_SCALARS]
    return tuple((a, k, True) for a, k in along) + tuple((a, k, False) for a, k in step)


#: The ``"full"`` variant's values of the step.
FULL_SCALARS = (
    "theta_plus",
    "theta_minus",
    "span",
    "step_length",
    "delta0",
    "floquet",
    "V0_minus",
    "L1_minus",
    "L1_plus",
    "consumed",
    "mech_pos",
    "mech_neg",
    "static",
    "cost_of_transport",
    "speed",
    "objective",
)


def split_full(values: np.ndarray, n: int, n_J: int, N: int) -> dict[str, np.ndarray]:
    """The named arrays of the ``"full"`` variant's flat output (copies)."""
    arrays, start = {}, 0
    for name, k, along in full_arrays(n, n_J):
        size = k * N if along else k
        part = np.array(values[start : start + size])
        arrays[name] = (part.reshape(N, k) if k > 1 else part) if along else part
        if not along and k == 1:
            arrays[name] = part[0]
        start += size
    return arrays


class _Builder:
    """Composes the program of one variant from :class:`hzd.orbit_model.OrbitModel`."""

    def __init__(self, c: OrbitConstants, wrt: str | None) -> None:
        self.c, self.wrt = c, wrt
        self.model = OrbitModel(c)
        self.T = n_directions(c, wrt)
        self.n_x = n_free(c)
        self.n_couplings = len(c.spring_weights)
        self.n_springs = 5 * self.n_couplings
        self.n_weights = self.n_couplings * spring_rows(c) * c.n_J
        self.n_alpha = c.n_J * (c.degree + 1)

    @functools.cached_property
    def _completion(self) -> tuple[ca.Function, ca.Sparsity]:
        """The completion of the free parameters x (:meth:`OrbitModel.completion`) as a
        function ``x -> (vec(alpha), theta+, d[alpha_0; alpha_1; theta+]/dx)``, and that
        Jacobian's structure (each end coefficient depends on a few parameters: the seeds
        keep its structural zeros, and CasADi drops their products)."""
        c = self.c
        xs = ca.SX.sym("x", self.n_x)
        alpha, theta_plus = self.model.completion(
            ca.reshape(xs[:-1], c.degree - 1, c.n_J).T, xs[-1]
        )
        head = ca.vertcat(alpha[:, 0], alpha[:, 1], theta_plus)
        jacobian = ca.jacobian(head, xs)
        function = ca.Function("completion", [xs], [ca.vec(alpha), theta_plus, jacobian])
        return function, jacobian.sparsity()

    def _seed_sparsity(self) -> ca.Sparsity:
        """The structure of the completion's tangents the local functions take (none but
        for the free gait parameters)."""
        if self.wrt == "x":
            return self._completion[1]
        return ca.Sparsity(2 * self.c.n_J + 1, self.T)

    # ------------------------------------------------------------ seeds
    def _parameter_seeds(self, dense: Any) -> Any:
        """Tangents of ``[vec(alpha), theta+, theta-]`` from the completion's dense part
        ``[alpha_0; alpha_1 rows; theta+]`` (SX, (2 n_J + 1, T)); the free coefficients'
        and theta-'s tangents are constants (SX zeros and ones)."""
        c, T, n_J = self.c, self.T, self.c.n_J
        rows: list[Any] = [None] * (self.n_alpha + 2)
        for j in range(n_J):
            rows[j] = dense[j, :]  # alpha_0 (vec: column-major, index j + n_J k)
            rows[j + n_J] = dense[n_J + j, :]
        constant = np.zeros((self.n_alpha + 2, T))
        if self.wrt == "x":
            n_free = c.degree - 1
            for j in range(n_J):
                for k in range(n_free):
                    constant[j + n_J * (k + 2), j * n_free + k] = 1.0
            constant[-1, self.n_x - 1] = 1.0
        for r in range(self.n_alpha + 2):
            if rows[r] is None:
                rows[r] = ca.SX(ca.sparsify(ca.DM(constant[r : r + 1, :])))
        rows[self.n_alpha] = dense[2 * n_J, :]
        if self.wrt != "x":
            rows = [ca.SX(1, T) for _ in rows]
        return ca.vertcat(*rows)

    def _local_function(
        self, name: str, outputs: Any, theta_dot_partials: bool = False, extra: int = 0
    ) -> ca.Function:
        """A function of one sample: its values and the tangents of some of them.

        ``outputs(q, sigma, sigma_prime, theta_dot, physics)`` returns ``(values,
        differentiated)``, lists of SX scalars; the tangents of ``differentiated`` follow
        from their local Jacobian in the sample's inputs u = (theta, h, h', h''), in
        dtheta/dt and (variant ``"physics"``) in the springs and damping, times the seeds.
        Every such function has the same inputs (unused ones are ignored). With
        ``theta_dot_partials`` the tangents leave out dtheta/dt (for a sample evaluated
        before dtheta/dt's tangents are known) and each differentiated row is its own
        outputs: its tangents (T, 1), then, after all rows, its partial derivative in
        dtheta/dt (1, 1); mapped over the grid each is a (T, N) or (1, N) block, with no
        copy to take it apart. ``extra`` > 0 adds a last input of that size, per sample, given to
        ``outputs`` as ``physics["stance"]`` (values only: pass 1's stance quantities).
        """
        c, model, T, n_J = self.c, self.model, self.T, self.c.n_J
        n_b = c.degree + 1
        s, bases = ca.SX.sym("s"), ca.SX.sym("b", 3 * n_b)
        alpha_vec, ends = ca.SX.sym("alpha", self.n_alpha), ca.SX.sym("ends", 2)
        dense = ca.SX.sym("dense", self._seed_sparsity())
        gravity = ca.SX.sym("g", 2)
        theta_dot, d_theta_dot = ca.SX.sym("td"), ca.SX.sym("dtd", 1, T)
        springs = ca.SX.sym("springs", self.n_springs)
        weights = ca.SX.sym("weights", self.n_weights)
        damping, c_stat = ca.SX.sym("d"), ca.SX.sym("c_stat")
        inputs = [s, bases, alpha_vec, ends, dense, gravity, theta_dot, d_theta_dot]
        inputs += [springs, weights, damping, c_stat]
        stance_in = ca.SX.sym("stance", extra)
        if extra:
            inputs.append(stance_in)
        alpha = ca.reshape(alpha_vec, n_J, n_b)
        split = (bases[:n_b], bases[n_b : 2 * n_b], bases[2 * n_b :])
        theta, _, _, _ = model.sample_input(s, split, alpha, ends[0], ends[1])
        span = ends[1] - ends[0]
        u_expr = ca.vertcat(
            theta,
            ca.mtimes(alpha, split[0]),
            ca.mtimes(alpha, split[1]) / span,
            ca.mtimes(alpha, split[2]) / span**2,
        )
        u_tangent = ca.mtimes(
            ca.jacobian(u_expr, ca.vertcat(alpha_vec, ends)), self._parameter_seeds(dense)
        )
        local = ca.SX.sym("u", 1 + 3 * n_J)
        H_inv = ca.DM(c.H_inv)
        h, h_s, h_ss = local[1 : 1 + n_J], local[1 + n_J : 1 + 2 * n_J], local[1 + 2 * n_J :]
        q = ca.mtimes(H_inv, ca.vertcat(h, local[0]))
        sigma = ca.mtimes(H_inv, ca.vertcat(h_s, 1.0))
        sigma_prime = ca.mtimes(H_inv, ca.vertcat(h_ss, 0.0))
        physics = {
            "springs": ca.reshape(springs, 5, -1).T,
            "weights": (
                ca.reshape(weights, -1, self.n_couplings).T if self.n_couplings else ca.SX(0, 0)
            ),
            "damping": damping,
            "c_stat": c_stat,
            "gravity": gravity,
            "stance": stance_in,
        }
        values, differentiated = outputs(q, sigma, sigma_prime, theta_dot, physics)
        values, differentiated = ca.vertcat(*values), ca.vertcat(*differentiated)
        tangent = ca.mtimes(ca.jacobian(differentiated, local), u_tangent)
        by_theta_dot = ca.jacobian(differentiated, theta_dot)
        if not theta_dot_partials:
            tangent = tangent + ca.mtimes(by_theta_dot, d_theta_dot)
        if self.wrt == "physics":
            tangent = tangent + ca.jacobian(differentiated, ca.vertcat(springs, damping))
        results = [values, tangent]
        if theta_dot_partials:
            m = differentiated.shape[0]
            results = [values, *(tangent[r, :].T for r in range(m))]
            results += [by_theta_dot[r] for r in range(m)]
        out = ca.substitute(results, [local], [u_expr])
        return ca.Function(name, inputs, [ca.densify(v) for v in out], {"cse": True})

    @staticmethod
    def _pass_one(q: Any, st: dict[str, Any]) -> list[Any]:
        """Pass 1's values of a sample's stance ``st``: q, the swing foot, the gain and
        dV0/dtheta."""
        return [*ca.vertsplit(q), *st["swing_foot"], st["momentum_gain"], st["potential_rate"]]

    def _stance(self, q: Any, sigma: Any, sigma_prime: Any, _: Any, physics: dict) -> tuple:
        """Pass 1, values only (:meth:`_pass_one`)."""
        st = self.model.stance(q, sigma, sigma_prime, physics["gravity"])
        return self._pass_one(q, st), []

    def _stance_with_forces(
        self, q: Any, sigma: Any, sigma_prime: Any, _: Any, physics: dict
    ) -> tuple:
        """Pass 1 of the values variant: :meth:`_stance`, then the stance quantities the
        forces read (:func:`hzd.orbit_model.stance_for_forces`), so that pass 2 does not
        evaluate the geometry again."""
        st = self.model.stance(q, sigma, sigma_prime, physics["gravity"])
        flat, _ = self._named([(k, st[k]) for k, _ in stance_for_forces(self.c.n)])
        return [*self._pass_one(q, st), *flat], []

    def _given_stance(self, flat: Any) -> dict[str, Any]:
        """The stance quantities of :func:`hzd.orbit_model.stance_for_forces` from one
        vector (as :meth:`hzd.orbit_model.OrbitModel.stance` gives them)."""
        given, start = {}, 0
        for key, size in stance_for_forces(self.c.n):
            part = flat[start : start + size]
            given[key] = part if size == self.c.n else ca.vertsplit(part)
            start += size
        return given

    def _sample_values(
        self, q: Any, sigma: Any, sigma_prime: Any, theta_dot: Any, physics: dict
    ) -> tuple:
        """Pass 2 of the values variant: the forces and power from pass 1's stance."""
        given = self._given_stance(physics["stance"])
        f = self.model.sample_forces(q, sigma, sigma_prime, theta_dot, physics, given)
        ground, electric = ca.vertsplit(f["ground_force"]), ca.vertsplit(f["electric"])
        return [*ground, *ca.vertsplit(f["swing_velocity"]), *electric], []

    def _sample(
        self, q: Any, sigma: Any, sigma_prime: Any, theta_dot: Any, physics: dict
    ) -> tuple:
        """Pass 2: the forces and power, and the tangents of everything the rows read."""
        st = self.model.stance(q, sigma, sigma_prime, physics["gravity"])
        f = self.model.sample_forces(q, sigma, sigma_prime, theta_dot, physics)
        ground, electric = ca.vertsplit(f["ground_force"]), ca.vertsplit(f["electric"])
        values = [*ground, *ca.vertsplit(f["swing_velocity"]), *electric]
        differentiated = [st["momentum_gain"], st["potential_rate"]]
        if self.c.foot_clearance > 0:
            differentiated.append(st["swing_foot"][1])
        differentiated += [q[int(i)] for i in np.unique(self.c.limit_columns)]
        return values, [*differentiated, *ground, *electric]

    def _theta_minus(self, q: Any, sigma: Any, sigma_prime: Any, _: Any, physics: dict) -> tuple:
        st = self.model.stance(q, sigma, sigma_prime, physics["gravity"])
        ends = [*st["swing_foot"], st["com_rate"][1]]
        return ends, ends

    def _swing_start(
        self, q: Any, sigma: Any, sigma_prime: Any, theta_dot: Any, physics: dict
    ) -> tuple:
        f = self.model.sample_forces(q, sigma, sigma_prime, theta_dot, physics)
        velocity = ca.vertsplit(f["swing_velocity"])
        return velocity, velocity

    def _impulse(
        self, q: Any, sigma: Any, sigma_prime: Any, theta_dot: Any, physics: dict
    ) -> tuple:
        _, impulse = self.model.impact(q, sigma * theta_dot)
        return ca.vertsplit(impulse), ca.vertsplit(impulse)

    # ------------------------------------------------------------ the verdict's arrays
    @staticmethod
    def _named(parts: list[tuple[str, Any]]) -> tuple[list[Any], dict[str, slice]]:
        """Flatten named SX parts (vectors or lists of scalars) into one list, with each
        part's rows."""
        flat: list[Any] = []
        rows: dict[str, slice] = {}
        for name, value in parts:
            items = ca.vertsplit(ca.vertcat(*value) if isinstance(value, list) else value)
            rows[name] = slice(len(flat), len(flat) + len(items))
            flat += items
        return flat, rows

    def _full_stance_parts(
        self, q: Any, sigma: Any, sigma_prime: Any, physics: dict
    ) -> list[tuple[str, Any]]:
        st = self.model.stance(q, sigma, sigma_prime, physics["gravity"])
        theta = ca.dot(ca.DM(self.c.theta_row), q)
        names = ("M_sigma", "K", "G_force", "com", "swing_foot", "body_velocity")
        parts = [("theta", theta), ("q", q), ("sigma", sigma)]
        parts += [(k, st[k]) for k in names]
        parts += [(k, st[k]) for k in ("body_curvature", "swing_rate", "momentum_gain")]
        parts += [("f_L1", st["gravity_moment"]), ("com_rate_z", st["com_rate"][1])]
        return [*parts, ("rate", st["potential_rate"])]

    def _full_sample_parts(
        self, q: Any, sigma: Any, sigma_prime: Any, theta_dot: Any, physics: dict
    ) -> list[tuple[str, Any]]:
        f = self.model.sample_forces(
            q, sigma, sigma_prime, theta_dot, physics, self._given_stance(physics["stance"])
        )
        names: tuple[str, ...] = ("dq", "ddq", "u", "passive", "ground_force", "swing_velocity")
        names += ("kinetic",)
        names += ("elastic", "electric", "mechanical", "static")
        return [(k, f[k]) for k in names]

    def _full_function(
        self, name: str, parts: Any, extra: int = 0
    ) -> tuple[ca.Function, dict[str, slice]]:
        """A local function (:meth:`_local_function`) of the named ``parts``, and the rows
        of each part in its output."""
        rows: dict[str, slice] = {}

        def outputs(q: Any, sigma: Any, sigma_prime: Any, theta_dot: Any, physics: dict) -> tuple:
            flat, found = self._named(parts(q, sigma, sigma_prime, theta_dot, physics))
            rows.update(found)
            return flat, []

        return self._local_function(name, outputs, extra=extra), rows

    def build_full(self) -> ca.Function:
        """Every orbit array of given ``[vec(alpha), theta+, theta-]`` (:func:`full_arrays`)."""
        c, N, n_J = self.c, len(self.c.s), self.c.n_J
        head = ca.MX.sym("head", n_head(c, "full"))
        springs = ca.MX.sym("springs", self.n_springs)
        weights = ca.MX.sym("weights", self.n_weights)
        damping, c_stat = ca.MX.sym("damping"), ca.MX.sym("c_stat")
        gravity = ca.MX.sym("gravity", 2)
        alpha_vec, ends = head[: self.n_alpha], head[self.n_alpha :]
        theta_plus, theta_minus = ends[0], ends[1]
        span = theta_minus - theta_plus
        physics = [springs, weights, damping, c_stat]
        s_row, bases = ca.DM(c.s).T, ca.DM(np.hstack([c.B0, c.B1, c.B2]).T)
        common = (alpha_vec, ends, ca.MX(2 * n_J + 1, 0), gravity)
        model = self.model
        # pass 1 per sample: the stance quantities
        function, rows1 = self._full_function(
            "full_stance", lambda q, s, sp, _, ph: self._full_stance_parts(q, s, sp, ph)
        )
        V1, _ = _mapped(function, N, per_sample=2)(
            s_row, bases, *common, ca.MX(0.0), ca.MX(1, 0), *physics
        )
        one = {k: V1[r, :] for k, r in rows1.items()}  # (components, N)
        # the zero dynamics
        ds = ca.DM(np.diff(c.s)).T
        V0 = self._running(model.trapezoid_step, one["rate"], None, ds, span, None)
        swing = one["swing_foot"]
        closure = model.orbit_closure(
            V0[N - 1], one["momentum_gain"][N - 1], swing[0, N - 1], one["com_rate_z"][N - 1]
        )
        phase = model.phase_rate(one["momentum_gain"], V0, closure["L1_plus"])
        theta_dot = phase["theta_dot"]
        time = self._running(model.time_step, theta_dot, None, ds, span, None)
        # pass 2 per sample: forces, power and energies, from pass 1's stance quantities
        given = ca.vertcat(*(one[k] for k, _ in stance_for_forces(c.n)))
        function, rows2 = self._full_function(
            "full_sample", self._full_sample_parts, extra=given.shape[0]
        )
        V2, _ = _mapped(function, N, per_sample=4)(
            s_row, bases, *common, theta_dot, ca.MX(1, 0), *physics, given
        )
        two = {k: V2[r, :] for k, r in rows2.items()}
        impulse_function = self._local_function("impulse", self._impulse)
        impulse, _ = impulse_function(
            ca.DM(c.s[N - 1]), bases[:, N - 1], *common, theta_dot[N - 1], ca.MX(1, 0), *physics
        )
        # the step's energies: the positive part of each power row (Eq. 75)
        w = ca.MX.sym("w", n_J * N + N)
        energy = ca.Function(
            "energy",
            [w],
            [model.step_energy(ca.reshape(w[: n_J * N], N, n_J).T, w[n_J * N :])],
        )
        power = {k: two[k] for k in ("electric", "mechanical", "static")}
        power["negative"] = -power["mechanical"]

        def integral(key: str) -> Any:
            return energy(ca.vertcat(ca.vec(power[key].T), time.T))

        arrays = {**one, **two, "V0": V0, "time": time, "impulse": impulse}
        arrays.update({k: phase[k] for k in ("L1_squared", "L1", "f_theta", "theta_dot")})
        scalars = {"theta_plus": theta_plus, "theta_minus": theta_minus, "span": span}
        scalars.update(
            step_length=swing[0, N - 1], V0_minus=V0[N - 1], consumed=integral("electric")
        )
        scalars.update({k: closure[k] for k in ("delta0", "floquet", "L1_minus", "L1_plus")})
        scalars.update(
            mech_pos=integral("mechanical"),
            mech_neg=integral("negative"),
            static=integral("static"),
        )
        metrics = model.step_metrics(scalars["consumed"], swing[0, N - 1], time[N - 1])
        scalars.update(metrics)
        arrays.update(scalars)
        column = [ca.vec(arrays[name]) for name, _, _ in full_arrays(c.n, n_J)]
        arguments = [head, springs, weights, damping, c_stat, gravity]
        return ca.Function(self.name, arguments, [ca.densify(ca.vertcat(*column))])

    # ------------------------------------------------------------ the program
    def tangent_elements(self) -> np.ndarray:
        """Rows of :class:`ElementLayout` whose tangents the program returns: what the
        constraint rows and c_T read (q on limited joints, time, ground force, the swing
        foot at theta- and, with a clearance, over the step, its velocity at theta+, L1^2,
        the gain, the impulse, the scalars)."""
        c, N = self.c, len(self.c.s)
        layout = ElementLayout.of(c.n, N)
        rows = [
            layout.index(np.full(len(j), array_index(a)), np.full(len(j), i), j)
            for a, i, j in self.tangent_picks()
        ]
        elements = np.concatenate(rows)
        assert np.all(np.diff(elements) > 0), "tangent_picks out of the layout's order"
        return elements

    def tangent_picks(self) -> list[tuple[str, int, np.ndarray]]:
        """``(array, component, samples)`` whose tangents the program returns, in the
        layout's order (:meth:`tangent_elements`; :meth:`build` orders its tangents by
        these names)."""
        c, N = self.c, len(self.c.s)
        every, first, last = np.arange(N), np.array([0]), np.array([N - 1])
        picks = [("q", int(i), every) for i in np.unique(c.limit_columns)]
        picks += [("time", 0, every), ("ground_force", 0, every), ("ground_force", 1, every)]
        picks += [("swing_foot", 0, last)]
        picks += [("swing_foot", 1, every if c.foot_clearance > 0 else last)]
        picks += [("swing_velocity", 0, first), ("swing_velocity", 1, first)]
        picks += [("L1_squared", 0, every), ("momentum_gain", 0, every)]
        picks += [("impulse", 0, first), ("impulse", 1, first)]
        return picks + [("scalars", k, first) for k in range(len(SCALARS))]

    def build(self) -> ca.Function:
        """The program of this variant (:data:`VARIANTS`)."""
        if self.wrt == "full":
            return self.build_full()
        c, T, N = self.c, self.T, len(self.c.s)
        n_J, n = c.n_J, c.n
        x = ca.MX.sym("x", self.n_x)
        springs = ca.MX.sym("springs", self.n_springs)
        weights = ca.MX.sym("weights", self.n_weights)
        damping, c_stat = ca.MX.sym("damping"), ca.MX.sym("c_stat")
        gravity = ca.MX.sym("gravity", 2)
        # 1. completion and its Jacobian
        alpha_vec, theta_plus, head_jacobian = self._completion[0](x)
        theta_minus = x[-1]
        ends = ca.vertcat(theta_plus, theta_minus)
        dense = head_jacobian if self.wrt == "x" else ca.MX(self._seed_sparsity())
        s_row = ca.DM(c.s).T
        bases = ca.DM(np.hstack([c.B0, c.B1, c.B2]).T)
        span = theta_minus - theta_plus
        d_span = ca.densify(
            ca.DM(np.eye(self.n_x)[-1:]) - head_jacobian[2 * n_J, :]
            if self.wrt == "x"
            else ca.MX(1, T)
        )
        physics = [springs, weights, damping, c_stat]
        zero, zeros = ca.MX(0.0), ca.MX(1, T)

        def at(name: str, outputs: Any, k: int, td: Any, d_td: Any) -> Any:
            function = self._local_function(name, outputs)
            return function(
                ca.DM(c.s[k]), bases[:, k], alpha_vec, ends, dense, gravity, td, d_td, *physics
            )

        # 2. pass 1 per sample, values: q, the swing foot, the gain and dV0/dtheta;
        #    at theta-: the swing foot and the CoM rate with their tangents
        pass_1 = self._stance if T else self._stance_with_forces
        stance = _mapped(self._local_function("stance", pass_1), N, per_sample=2)
        V1, _ = stance(s_row, bases, alpha_vec, ends, dense, gravity, zero, zeros, *physics)
        end, d_end = at("theta_minus", self._theta_minus, N - 1, zero, zeros)
        gain_value, rate_value = V1[n + 2, :].T, V1[n + 3, :].T
        # 3. the zero dynamics over the grid, values
        ds = ca.DM(np.diff(c.s)).T  # (1, N - 1)
        model = self.model
        V0 = self._running(model.trapezoid_step, rate_value.T, None, ds, span, None)
        closure = model.orbit_closure(V0[N - 1], gain_value[N - 1], end[0], end[2])
        rate_of_phase = model.phase_rate(gain_value.T, V0, closure["L1_plus"])
        theta_dot = rate_of_phase["theta_dot"].T
        time = self._running(model.time_step, theta_dot.T, None, ds, span, None).T
        # 4. pass 2 per sample: forces and power, the tangents of what the rows read (without
        #    dtheta/dt's part, whose partials come out on their own)
        if T:
            sample = _mapped(
                self._local_function("sample", self._sample, theta_dot_partials=True),
                N,
                per_sample=4,
            )
            V2, *rows_2 = sample(
                s_row, bases, alpha_vec, ends, dense, gravity, theta_dot.T, ca.MX(1, T), *physics
            )
            D2, P2 = rows_2[: len(rows_2) // 2], rows_2[len(rows_2) // 2 :]
        else:  # values: the forces from pass 1's stance quantities
            extra = sum(size for _, size in stance_for_forces(n))
            forces = self._local_function("sample", self._sample_values, extra=extra)
            V2, _ = _mapped(forces, N, per_sample=4)(
                s_row, bases, alpha_vec, ends, dense, gravity, theta_dot.T, ca.MX(1, 0),
                *physics, V1[n + 4 : n + 4 + extra, :],
            )  # fmt: skip
        # 5. the zero dynamics' tangents, each stage's local derivatives times its inputs'
        #    tangents, in (T, N) layout (a column per sample)
        # pass 2's differentiated rows (_sample): gain, rate, [swing height], limited
        # joints, then the ground force and the power
        first_limit = 3 if c.foot_clearance > 0 else 2
        k = first_limit + len(np.unique(c.limit_columns))
        if T:
            d_gain, d_rate = D2[0], D2[1]
            d_steps = ca.repmat(d_span.T, 1, N - 1)  # each step's width's tangents (T, N - 1)
            d_V0 = self._running(model.trapezoid_step, rate_value.T, d_rate, ds, span, d_steps)
            closure_fn = self._closure_function()
            d_closure = closure_fn(
                V0[N - 1],
                gain_value[N - 1],
                end[0],
                end[2],
                ca.horzcat(d_V0[:, N - 1], d_gain[:, N - 1], d_end[0, :].T, d_end[2, :].T).T,
            )
            phase_fn = self._phase_function().map(
                N, [False, False, True, False, False, True], [False, False]
            )
            d_L1_squared, d_theta_dot = phase_fn(
                gain_value.T, V0, closure["L1_plus"], d_gain, d_V0, d_closure[2, :].T
            )
            d_time = self._running(model.time_step, theta_dot.T, d_theta_dot, ds, span, d_steps)
        else:
            d_theta_dot = d_time = d_L1_squared = ca.MX(0, N)

        def full(r: int) -> Any:  # tangents (T, N) of pass 2's row r with dtheta/dt's part
            return self._with_rate_part().map(N)(D2[r], P2[r], d_theta_dot)

        _, d_start = at("swing_start", self._swing_start, 0, theta_dot[0], d_theta_dot[:, 0].T)
        impulse, d_impulse = at(
            "impulse", self._impulse, N - 1, theta_dot[N - 1], d_theta_dot[:, N - 1].T
        )
        # 6. the energy of the step
        w = ca.MX.sym("w", n_J * N + N)
        consumed_expr = self.model.step_energy(ca.reshape(w[: n_J * N], N, n_J).T, w[n_J * N :])
        w_value = ca.vertcat(*[V2[4 + j, :].T for j in range(n_J)], time)
        consumed = ca.Function("energy", [w], [consumed_expr])(w_value)
        if T:  # a scalar: its gradient (reverse mode) times the tangents of its inputs
            gradient = ca.Function(
                "energy_gradient", [w], [ca.densify(ca.gradient(consumed_expr, w))]
            )(w_value)
            d_consumed = ca.mtimes(d_time, gradient[n_J * N :])
            for j in range(n_J):
                d_consumed += ca.mtimes(full(k + 2 + j), gradient[j * N : (j + 1) * N])
            d_consumed = d_consumed.T
        Z_L1 = rate_of_phase["L1_squared"].T
        # c_T, the speed and the objective of the step, with their tangents
        metrics_fn = self._metrics_function()
        metrics = metrics_fn(consumed, end[0], time[N - 1], ca.MX(3, T))
        if T:
            seeds = ca.horzcat(d_consumed.T, d_end[0, :].T, d_time[:, N - 1]).T
            metrics = metrics_fn(consumed, end[0], time[N - 1], seeds)
        # the arrays of kernel_layout, flattened
        scalars = [span, closure["floquet"], V0[N - 1], closure["delta0"], consumed, end[0]]
        scalars += [metrics[0][k] for k in range(3)]
        column = ca.vertcat(
            ca.vec(V1[:n, :].T),
            time,
            ca.vec(V2[0:2, :].T),
            ca.vec(V1[n : n + 2, :].T),
            ca.vec(V2[2:4, :].T),
            Z_L1,
            gain_value,
            impulse,
            *scalars,
        )
        arguments = [x, springs, weights, damping, c_stat, gravity]
        if not T:
            return ca.Function(self.name, arguments, [ca.densify(column)])
        # the tangents by name, then in the order of tangent_picks, (T, elements)
        limited = [int(i) for i in np.unique(c.limit_columns)]
        named = {("q", i): D2[first_limit + r] for r, i in enumerate(limited)}
        named.update({("time", 0): d_time, ("ground_force", 0): full(k)})
        named.update({("ground_force", 1): full(k + 1), ("swing_foot", 0): d_end[0, :].T})
        named[("swing_foot", 1)] = D2[2] if c.foot_clearance > 0 else d_end[1, :].T
        named.update({("swing_velocity", 0): d_start[0, :].T})
        named.update({("swing_velocity", 1): d_start[1, :].T, ("L1_squared", 0): d_L1_squared})
        named.update({("momentum_gain", 0): d_gain})
        named.update({("impulse", 0): d_impulse[0, :].T, ("impulse", 1): d_impulse[1, :].T})
        scalar_tangents = {
            "span": d_span.T,
            "floquet": d_closure[1, :].T,
            "V0_minus": d_V0[:, N - 1],
            "delta0": d_closure[0, :].T,
            "consumed": d_consumed.T,
            "step_length": d_end[0, :].T,
        }
        for r, name in enumerate(("cost_of_transport", "speed", "objective")):
            scalar_tangents[name] = metrics[1][r, :].T
        named.update(
            {("scalars", SCALARS.index(s)): ca.densify(v) for s, v in scalar_tangents.items()}
        )
        parts = [named[(a, i)] for a, i, _ in self.tangent_picks()]  # each dense: one copy
        return ca.Function(self.name, arguments, [ca.densify(column), ca.horzcat(*parts)])

    def _running(
        self, step_rule: Any, values: Any, d_values: Any, ds: Any, span: Any, d_steps: Any
    ) -> Any:
        """A running integral over the grid by ``step_rule(total, left, right, step)``
        (:meth:`hzd.orbit_model.OrbitModel.trapezoid_step` or ``time_step``) of ``values``
        (1, N) with steps ``ds * span``: its values (1, N) when ``d_values`` is None, else
        its tangents (T, N) from the rule's generated local derivatives, of ``d_values``
        (T, N) and the span's tangents at each step ``d_steps`` (T, N - 1)."""
        T, N = self.T, values.shape[1]
        total, left, right, step_s, width = (ca.SX.sym(n) for n in ("V", "a", "b", "s", "w"))
        out = step_rule(total, left, right, step_s * width)
        if d_values is None:
            step = ca.Function("running_step", [total, left, right, step_s, width], [out])
            run = step.mapaccum("running", N - 1, 1)
            totals = run(0.0, values[:, : N - 1], values[:, 1:], ds, ca.repmat(span, 1, N - 1))
            return ca.horzcat(ca.MX(1, 1), totals)
        d_total, d_left, d_right, d_width = (ca.SX.sym(n, T, 1) for n in ("dV", "da", "db", "dw"))
        tangent = sum(
            ca.jacobian(out, v) * dv
            for v, dv in ((total, d_total), (left, d_left), (right, d_right), (width, d_width))
        )
        step = ca.Function(
            "running_tangent",
            [total, d_total, left, right, d_left, d_right, step_s, width, d_width],
            [out, ca.densify(tangent)],
        )
        run = step.mapaccum("running_tangents", N - 1, 2)
        _, d_run = run(
            0.0,
            ca.MX.zeros(T, 1),
            values[:, : N - 1],
            values[:, 1:],
            d_values[:, : N - 1],
            d_values[:, 1:],
            ds,
            ca.repmat(span, 1, N - 1),
            d_steps,
        )
        return ca.horzcat(ca.MX.zeros(T, 1), d_run)

    def _metrics_function(self) -> ca.Function:
        """c_T, the speed and the objective (:meth:`hzd.orbit_model.OrbitModel.step_metrics`)
        with their tangents from (consumed, step length, step time)'s."""
        inputs = [ca.SX.sym(n) for n in ("consumed", "step", "time")]
        seeds = ca.SX.sym("seeds", 3, self.T)
        out = self.model.step_metrics(*inputs)
        values = ca.vertcat(*(out[k] for k in ("cost_of_transport", "speed", "objective")))
        tangent = ca.mtimes(ca.jacobian(values, ca.vertcat(*inputs)), seeds)
        return ca.Function("metrics", [*inputs, seeds], [values, ca.densify(tangent)])

    def _closure_function(self) -> ca.Function:
        """delta0, floquet, L1+ with their tangents from (V0-, gain-, step, com rate)'s."""
        inputs = [ca.SX.sym(n) for n in ("V0", "gain", "step", "rate")]
        seeds = ca.SX.sym("seeds", 4, self.T)
        out = self.model.orbit_closure(*inputs)
        values = ca.vertcat(out["delta0"], out["floquet"], out["L1_plus"])
        tangent = ca.mtimes(ca.jacobian(values, ca.vertcat(*inputs)), seeds)
        return ca.Function("closure", [*inputs, seeds], [ca.densify(tangent)])

    def _phase_function(self) -> ca.Function:
        """L1^2's and dtheta/dt's tangents (T, 1) on one sample from (gain, V0, L1+)'s."""
        gain, V0, L1_plus = (ca.SX.sym(n) for n in ("gain", "V0", "L1p"))
        d_gain, d_V0, d_L1_plus = (ca.SX.sym(n, self.T, 1) for n in ("dg", "dV", "dL"))
        out = self.model.phase_rate(gain, V0, L1_plus)
        tangents = [
            ca.densify(
                sum(
                    ca.jacobian(out[key], v) * dv
                    for v, dv in ((gain, d_gain), (V0, d_V0), (L1_plus, d_L1_plus))
                )
            )
            for key in ("L1_squared", "theta_dot")
        ]
        return ca.Function("phase", [gain, V0, L1_plus, d_gain, d_V0, d_L1_plus], tangents)

    def _with_rate_part(self) -> ca.Function:
        """A sample's tangents (T, 1) of a row plus its dtheta/dt partial times dtheta/dt's
        tangents (the part pass 2 leaves out)."""
        tangent, partial, d_theta_dot = (
            ca.SX.sym("d", self.T),
            ca.SX.sym("p"),
            ca.SX.sym("dtd", self.T),
        )
        return ca.Function(
            "with_rate", [tangent, partial, d_theta_dot], [tangent + partial * d_theta_dot]
        )

    @property
    def name(self) -> str:
        return f"orbit_{self.wrt}"


def _mapped(function: ca.Function, N: int, per_sample: int) -> ca.Function:
    """``function`` over N samples: the inputs (s, bases[, theta_dot, its tangents]) per
    sample, the others shared (passed once, not repeated)."""
    sample_inputs = {0, 1} if per_sample == 2 else {0, 1, 6, 7, 12}
    shared = [i not in sample_inputs for i in range(function.n_in())]
    return function.map(N, shared, [False] * function.n_out())


def sparse_rows(rows: Any, orbit: CompiledOrbit) -> tuple[Any, Any]:
    """An affine row map (:class:`hzd.affine_rows.AffineRows`) as sparse matrices on the
    program's values (rows, elements) and on its tangents (rows, tangent elements).

    Raises:
        ValueError: A row reads an element whose tangent the program does not compute.
    """
    from scipy.sparse import csr_matrix

    elements = orbit.layout.index(rows.source, rows.component, rows.sample)
    shape = (rows.n_rows, orbit.layout.n_elements)
    on_values = csr_matrix((rows.coefficient, elements, rows.pointer), shape=shape)
    position = np.searchsorted(orbit.tangent_elements, elements)
    position = np.minimum(position, max(len(orbit.tangent_elements) - 1, 0))
    if orbit.T and not np.array_equal(orbit.tangent_elements[position], elements):
        raise ValueError("a constraint row reads an orbit element without its derivative")
    shape = (rows.n_rows, len(orbit.tangent_elements))
    on_tangents = csr_matrix((rows.coefficient, position, rows.pointer), shape=shape)
    return on_values, on_tangents


# ---------------------------------------------------------------- compiling and loading
@functools.cache
def code_digest() -> str:
    """The key of the code a program is generated by: both modules' source, CasADi's
    version and the compiler's flags (a library of other code is stale); read once per
    process."""
    h = hashlib.sha256()
    for file in (orbit_model.__file__, __file__):
        h.update(Path(str(file)).read_bytes())
    h.update(str((getattr(ca, "__version__", ""), COMPILER_FLAGS)).encode())
    return h.hexdigest()[:12]


def _digest(c: OrbitConstants, wrt: str | None) -> str:
    """The cache key of a program: :func:`code_digest`, the variant and every constant
    the program is built from (:func:`_constants_digest`)."""
    key = str((code_digest(), wrt, _constants_digest(c))).encode()
    return hashlib.sha256(key).hexdigest()[:24]


#: Digests of constants already hashed (an evaluator's constants are hashed once).
_CONSTANTS_DIGESTS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _constants_digest(c: OrbitConstants) -> str:
    """The digest of every field of ``c`` (of the couplings' rows, an input, only their
    count and shape); cached per constants object."""
    cached = _CONSTANTS_DIGESTS.get(c)
    if cached is not None:
        return cached
    h = hashlib.sha256()
    for field in fields(c):
        value = getattr(c, field.name)
        h.update(field.name.encode())
        if field.name == "spring_weights":
            h.update(str((len(value), spring_rows(c))).encode())
        elif isinstance(value, np.ndarray):
            h.update(
                str((value.dtype, value.shape)).encode() + np.ascontiguousarray(value).tobytes()
            )
        else:
            h.update(repr(value).encode())
    _CONSTANTS_DIGESTS[c] = digest = h.hexdigest()
    return digest


def _prune(code: str) -> None:
    """Remove the libraries (and their locks) of other code than ``code``: the cache holds
    the current code's programs only."""
    for stale in CACHE_FOLDER.glob("orbit_*"):
        parts = stale.stem.split("-")
        if len(parts) != 3 or parts[1] != code:
            with contextlib.suppress(OSError):  # another process removed it already
                stale.unlink()


def _compiler() -> str | None:
    return shutil.which(os.environ.get("CC", "cc")) or shutil.which("gcc")


def library_path(c: OrbitConstants, wrt: str | None) -> Path:
    """Where the library of variant ``wrt`` of ``c``'s program is cached."""
    return CACHE_FOLDER / f"orbit_{wrt}-{code_digest()}-{_digest(c, wrt)}.so"


def build_libraries(c: OrbitConstants, variants: tuple[str | None, ...]) -> None:
    """:func:`build_programs` of one robot and grid."""
    build_programs([(c, variants)])


def build_programs(requests: list[tuple[OrbitConstants, tuple[str | None, ...]]]) -> None:
    """Build the missing libraries of each ``(constants, variants)``, their compilers
    running at once (one process each: a machine's cores share the first use's wait).

    Each library is built under its file lock (taken in one order, so processes that build
    overlapping sets wait for each other instead of deadlocking) and written atomically; a
    library another process built meanwhile is not built again. Without a compiler nothing
    is built (the programs then run in CasADi's virtual machine).
    """
    compiler = _compiler()
    paths = {library_path(c, wrt): (c, wrt) for c, variants in requests for wrt in variants}
    missing = sorted(path for path in paths if not path.exists())
    if compiler is None or not missing:
        return
    CACHE_FOLDER.mkdir(parents=True, exist_ok=True)
    with contextlib.ExitStack() as stack:
        for path in missing:  # one process builds, others wait
            lock = stack.enter_context(open(path.with_suffix(".lock"), "w"))
            fcntl.flock(lock, fcntl.LOCK_EX)
        todo = [path for path in missing if not path.exists()]
        if not todo:
            return
        _prune(code_digest())
        announce_build(str(CACHE_FOLDER))
        with tempfile.TemporaryDirectory(dir=CACHE_FOLDER) as folder:
            jobs = []
            for k, path in enumerate(todo):
                c, wrt = paths[path]
                source = Path(folder) / f"orbit_{wrt}_{k}.c"
                generator = ca.CodeGenerator(source.name, {"with_header": False})
                generator.add(_Builder(c, wrt).build())
                generator.generate(folder + os.sep)
                built = Path(folder) / path.name
                command = [compiler, *COMPILER_FLAGS, str(source), "-o", str(built), "-lm"]
                process = subprocess.Popen(
                    command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
                )
                jobs.append((process, command, built, path))
            for process, command, built, path in jobs:
                _, errors = process.communicate()
                if process.returncode:
                    raise subprocess.CalledProcessError(process.returncode, command, stderr=errors)
                os.replace(built, path)  # atomic: a concurrent reader sees all or nothing


class CompiledOrbit:
    """One variant of the program, compiled (or in CasADi's virtual machine).

    Args:
        c: The robot's constants and grid.
        wrt: None (values), ``"x"`` or ``"physics"`` (:data:`VARIANTS`).
    """

    def __init__(self, c: OrbitConstants, wrt: str | None) -> None:
        self.wrt = wrt
        self.T = n_directions(c, wrt)
        self.layout = ElementLayout.of(c.n, len(c.s))
        self.name = f"orbit_{wrt}"
        self.n_springs = 5 * len(c.spring_weights)
        self.tangent_elements = (
            _Builder(c, wrt).tangent_elements() if self.T else np.zeros(0, dtype=int)
        )
        self._values = np.zeros(self.n_values(c, wrt))
        self._tangents = np.zeros((len(self.tangent_elements), self.T))
        self._weights = padded_weights(c).reshape(-1)
        sizes = (n_head(c, wrt), self.n_springs, len(self._weights), 1, 1, 2)
        self._inputs = [np.zeros(k) for k in sizes]
        self._inputs[2][:] = self._weights
        library = self._library(c)
        if library is None:
            self._function: ca.Function | None = _Builder(c, wrt).build()
            self._call: Any = None
        else:
            self._function = None
            self._bind(library)

    def n_values(self, c: OrbitConstants, wrt: str | None) -> int:
        """Size of the flat values: :class:`ElementLayout`'s, or :func:`full_arrays`'."""
        if wrt != "full":
            return self.layout.n_elements
        N = len(c.s)
        return sum(k * N if along else k for _, k, along in full_arrays(c.n, c.n_J))

    def _library(self, c: OrbitConstants) -> Path | None:
        """This variant's library (built when missing); None without a compiler."""
        build_libraries(c, (self.wrt,))
        path = library_path(c, self.wrt)
        return path if path.exists() else None

    def _bind(self, path: Path) -> None:
        library = ctypes.CDLL(str(path))
        function = getattr(library, self.name)
        work = getattr(library, f"{self.name}_work")
        sizes = [ctypes.c_longlong() for _ in range(4)]
        work(*[ctypes.byref(v) for v in sizes])
        n_arg, n_res, n_iw, n_w = (max(int(v.value), 1) for v in sizes)
        self._iw = np.zeros(n_iw, dtype=np.int64)
        self._w = np.zeros(n_w)
        self._arg = (ctypes.c_void_p * max(n_arg, 6))(*[a.ctypes.data for a in self._inputs])
        outputs = [self._values.ctypes.data, self._tangents.ctypes.data]
        self._res = (ctypes.c_void_p * max(n_res, 2))(*outputs)
        function.restype = ctypes.c_int
        self._library_handle = library
        iw, w = self._iw.ctypes.data_as(ctypes.c_void_p), self._w.ctypes.data_as(ctypes.c_void_p)
        self._call = lambda: function(self._arg, self._res, iw, w, 0)

    def __call__(
        self,
        x: np.ndarray,
        springs: np.ndarray,
        damping: float,
        c_stat: float,
        gravity: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """The flat arrays (elements,) and the tangents of :attr:`tangent_elements`
        (elements, T): views, overwritten by the next call."""
        if self._call is not None:  # the weights are constants: copied once
            inputs = self._inputs
            inputs[0][:] = x
            inputs[1][:] = np.ravel(springs)
            inputs[3][0], inputs[4][0] = damping, c_stat
            inputs[5][:] = gravity
            self._call()
            return self._values, self._tangents
        values = (x, np.ravel(springs), self._weights, damping, c_stat, gravity)
        assert self._function is not None  # CasADi's virtual machine (no compiler)
        out = self._function(*[np.ravel(np.asarray(v, dtype=float)) for v in values])
        parts = out if isinstance(out, (list, tuple)) else [out]
        tangents = np.asarray(parts[1]).T if len(parts) > 1 else self._tangents
        return np.asarray(parts[0], dtype=float).ravel(), tangents
