"""A running step's cost, speed and constraint rows with exact derivatives.

:class:`RunningProgram` composes the one definition (:class:`hzd.running_model.RunningModel`,
whose stance is the walking model's) into one CasADi function of the running gait's
variables ``x`` (:class:`RunningLayout`) and the physics ``p`` (springs, damping, c_stat,
mu0, the target speed), and lets CasADi differentiate it:

1. stance from theta+ to the takeoff phase on ``stance_samples`` samples: the virtual
   constraints, V0 and t by trapezoids (Eqs. 63-65) from the post-touchdown momentum
   ``L1+`` (a variable), forces and power (Eqs. 17, 37-38, 75);
2. flight on ``flight_samples`` samples of ``t / T``: the joints on a Bezier polynomial
   whose first two coefficients continue the takeoff state and whose last is the
   touchdown pose (the next stance's start, relabeled back), the pitch by Simpson's rule
   of its rate (rate at the samples and the midpoints), the CoM ballistic;
3. touchdown: the impact with the flying foot's velocity, relabeling.

The periodic orbit is imposed by equality rows (the post-touchdown velocity is the stance's
start ``sigma(theta+) dtheta+``, the pitch reaches the touchdown pose, foot 2 is on the
ground at T), not solved for: the optimizer finds gait and orbit together. Row order and
meaning: :data:`RUNNING_BLOCKS`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from hzdwalk.hzd.bezier import bernstein
from hzdwalk.hzd.exceptions import InvalidGaitError
from hzdwalk.hzd.generated_orbit import padded_weights
from hzdwalk.hzd.orbit_constants import OrbitConstants
from hzdwalk.hzd.running_model import RunningModel

#: Shortest flight of a running gait [s] (a flight of zero time is a walking gait's
#: double-support instant).
MIN_FLIGHT_TIME = 0.02
#: Shortest stance [s].
MIN_STANCE_TIME = 0.05
#: The swing foot's least height in stance and the feet's in flight [m].
MIN_FOOT_HEIGHT = 0.0
#: The trailing foot's least height at touchdown [m] (it leaves the ground at takeoff and
#: must not be back on it when the other foot lands).
MIN_TRAILING_HEIGHT = 0.01
#: The least downward speed of foot 2 at touchdown [m/s].
MIN_TOUCHDOWN_SPEED = 0.01
#: The step's scalar outputs besides the objective and the rows.
SCALAR_OUTPUTS = ("cost_of_transport", "speed", "step_length", "stance_time", "energy",
                  "energy_stance", "energy_flight", "mechanical_positive",
                  "mechanical_negative", "theta_dot_plus")  # fmt: skip
#: Least L1^2 along the stance (dtheta/dt keeps its sign) [kg^2 m^4/s^2].
MIN_L1_SQUARED = 1e-2


@dataclass(frozen=True)
class RunningBlock:
    """One named set of rows: ``equality`` rows hold at zero, the others at ``>= 0``.

    Attributes:
        name: Key in the reports; meaning: what a row is, with its units; scale: what a
            row is divided by for the optimizer [its unit]; equality: kind.
    """

    name: str
    meaning: str
    equality: bool = False


#: The rows in order (values in the units of ``meaning``; ``>= 0`` or ``== 0`` holds).
RUNNING_BLOCKS: tuple[RunningBlock, ...] = (
    RunningBlock("speed", "step length / step time - target speed [m/s]", True),
    RunningBlock("periodic_velocity", "dq+ - sigma(theta+) dtheta+ after touchdown [rad/s]", True),
    RunningBlock("periodic_pitch", "pitch at touchdown - the next stance's [rad]", True),
    RunningBlock("touchdown_height", "foot 2 height at the end of the flight [m]", True),
    RunningBlock("unilateral_stance", "F1z / (m g) along the stance [-]"),
    RunningBlock("stiction_stance", "(mu0 F1z -+ F1x) / (m g) along the stance [-]"),
    RunningBlock("orbit_exists", "L1^2 - MIN_L1_SQUARED along the stance [kg^2 m^4/s^2]"),
    RunningBlock("stance_time", "stance time - MIN_STANCE_TIME [s]"),
    RunningBlock("swing_height", "swing-foot height along the stance [m]"),
    RunningBlock("clearance", "swing-foot height at mid-stance - the robot's clearance [m]"),
    RunningBlock("trailing_height", "foot 1 height at touchdown - MIN_TRAILING_HEIGHT [m]"),
    RunningBlock("flight_time", "T - MIN_FLIGHT_TIME [s]"),
    RunningBlock("takeoff_foot_height", "foot 1 height in flight after takeoff [m]"),
    RunningBlock("flight_foot_height", "foot 2 height in flight before touchdown [m]"),
    RunningBlock("touchdown_velocity", "-(foot 2 vertical velocity) - MIN_TOUCHDOWN_SPEED [m/s]"),
    RunningBlock("unilateral_impact", "touchdown impulse z / (m x 1 m/s) [-]"),
    RunningBlock("stiction_impact", "(mu0 I_z -+ I_x) / (m x 1 m/s) [-]"),
    RunningBlock("joint_limits", "distance of limited joints from their limits [rad]"),
)


@dataclass(frozen=True)
class RunningGrid:
    """Samples and degrees of a running step.

    Attributes:
        stance_samples: Phase samples of the stance (trapezoids of V0 and t).
        flight_samples: Time samples of the flight (Simpson's rule of the pitch).
        stance_degree: Bezier degree of the stance virtual constraints.
        flight_degree: Bezier degree of the flight's joint paths (>= 4).
    """

    stance_samples: int = 61
    flight_samples: int = 21
    stance_degree: int = 6
    flight_degree: int = 5

    def __post_init__(self) -> None:
        for name, low, high in (("stance_samples", 11, 2001), ("flight_samples", 5, 501),
                                ("stance_degree", 4, 20), ("flight_degree", 4, 20)):  # fmt: skip
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
                raise InvalidGaitError(name, repr(value), f"an integer in {low}..{high}")


@dataclass(frozen=True)
class RunningLayout:
    """Where each variable of a running gait sits in ``x``.

    ``x = [vec(alpha) (row-major, n_J x (M + 1)), theta+, theta_takeoff, L1+,
    vec(beta_2 .. beta_{F-1}) (row-major, n_J x (F - 2)), T]``.
    """

    n_J: int
    stance_degree: int
    flight_degree: int

    @property
    def size(self) -> int:
        """Number of variables."""
        return self.n_J * (self.stance_degree + 1) + 3 + self.n_J * (self.flight_degree - 2) + 1

    def split(self, x: Any) -> dict[str, Any]:
        """The named parts of ``x`` (numpy or CasADi), matrices row-major."""
        n_J, M, F = self.n_J, self.stance_degree, self.flight_degree
        a = n_J * (M + 1)
        b = a + 3 + n_J * (F - 2)

        def matrix(part: Any, columns: int) -> Any:
            if isinstance(part, np.ndarray):
                return part.reshape(n_J, columns)
            return ca.reshape(part, columns, n_J).T

        return {
            "alpha": matrix(x[:a], M + 1),
            "theta_plus": x[a],
            "theta_takeoff": x[a + 1],
            "L1_plus": x[a + 2],
            "beta": matrix(x[a + 3 : b], F - 2),
            "flight_time": x[b],
        }

    def join(self, alpha: np.ndarray, theta_plus: float, theta_takeoff: float,
             L1_plus: float, beta: np.ndarray, flight_time: float) -> np.ndarray:  # fmt: skip
        """``x`` from its parts (inverse of :meth:`split`)."""
        return np.concatenate(
            [np.ravel(alpha), [theta_plus, theta_takeoff, L1_plus], np.ravel(beta), [flight_time]]
        )


def _stacked(value: Any) -> Any:
    return ca.vertcat(*value) if isinstance(value, list) else value


class _Wrapped:
    """A model method of dict output as one CasADi function of symbols of ``shapes``: the
    program calls it per sample, and CasADi builds the expression graph in C++ rather
    than Python repeating the method's scalar arithmetic (12 s -> about 1 s for rabbit5)."""

    def __init__(self, name: str, method: Any, shapes: list[tuple[int, int]]) -> None:
        symbols = [ca.SX.sym(f"{name}_{i}", *shape) for i, shape in enumerate(shapes)]
        out = method(*symbols)
        self.names = list(out)
        self.lists = {k: isinstance(out[k], list) for k in self.names}
        self.function = ca.Function(name, symbols, [_stacked(out[k]) for k in self.names])

    def __call__(self, *args: Any) -> dict[str, Any]:
        values = self.function(*args)
        values = values if isinstance(values, (list, tuple)) else [values]
        return {
            k: [v[i] for i in range(v.shape[0])] if self.lists[k] else v
            for k, v in zip(self.names, values, strict=True)
        }


class _SampleFunctions:
    """The model's per-sample methods, each wrapped once (:class:`_Wrapped`); physics
    inputs are ``springs`` (C, 5), ``damping``, ``c_stat`` (the couplings' weights and
    level gravity are constants)."""

    def __init__(self, model: RunningModel, weights: Any, gravity: Any) -> None:
        n, A, C = model.n, model.n_J, len(model.c.spring_weights)
        self.model, self.weights, self.gravity = model, weights, gravity

        def physics(springs: Any, damping: Any, c_stat: Any) -> dict[str, Any]:
            return {"springs": springs, "weights": weights, "damping": damping,
                    "c_stat": c_stat, "gravity": gravity}  # fmt: skip

        vector = [(n, 1)] * 3
        self._stance = _Wrapped("stance", lambda q, s, sp: model.stance(q, s, sp, gravity), vector)
        self._forces = _Wrapped(
            "forces",
            lambda q, s, sp, td, k, d, cs: model.sample_forces(q, s, sp, td, physics(k, d, cs)),
            [*vector, (1, 1), (C, 5), (1, 1), (1, 1)],
        )
        self._relative = _Wrapped("relative", model.relative, [(n, 1), (n, 1)])
        self._pitch = _Wrapped(
            "pitch_rate", lambda q, dq, L: {"rate": model.pitch_rate(q, dq, L)},
            [(A, 1), (A, 1), (1, 1)],
        )  # fmt: skip
        self._flight = _Wrapped(
            "flight_forces",
            lambda q, dq, a, k, d, cs: model.flight_forces(q, dq, a, physics(k, d, cs)),
            [(n, 1), (n, 1), (A, 1), (C, 5), (1, 1), (1, 1)],
        )

    def stance_at(self, q: Any, sigma: Any, sigma_prime: Any) -> dict[str, Any]:
        """:meth:`OrbitModel.stance` on level ground."""
        return self._stance(q, sigma, sigma_prime)

    def forces_at(self, q: Any, sigma: Any, sigma_prime: Any, theta_dot: Any,
                  physics: dict[str, Any]) -> dict[str, Any]:  # fmt: skip
        """:meth:`OrbitModel.sample_forces`."""
        return self._forces(q, sigma, sigma_prime, theta_dot, physics["springs"],
                            physics["damping"], physics["c_stat"])  # fmt: skip

    def relative(self, q: Any, dq: Any) -> dict[str, Any]:
        """:meth:`RunningModel.relative`."""
        return self._relative(q, dq)

    def pitch_rate(self, q_J: Any, dq_J: Any, momentum: Any) -> Any:
        """:meth:`RunningModel.pitch_rate`."""
        return self._pitch(q_J, dq_J, momentum)["rate"]

    def flight_forces(self, q: Any, dq: Any, ddq_J: Any, physics: dict[str, Any]) -> dict:
        """:meth:`RunningModel.flight_forces`."""
        return self._flight(q, dq, ddq_J, physics["springs"], physics["damping"],
                            physics["c_stat"])  # fmt: skip

    def __getattr__(self, name: str) -> Any:  # the cheap ones: the model's own
        return getattr(self.model, name)


def _bases(degree: int, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bernstein rows of a curve, its first and its second s-derivative, (len(s), d + 1)."""
    n = degree
    D1 = n * (np.eye(n, n + 1, 1) - np.eye(n, n + 1))
    D2 = (n - 1) * (np.eye(n - 1, n, 1) - np.eye(n - 1, n)) @ D1
    return bernstein(n, s), bernstein(n - 1, s) @ D1, bernstein(n - 2, s) @ D2


class RunningProgram:
    """Values and exact derivatives of running steps of one robot on one grid.

    Args:
        constants: The robot's constant arrays on the stance grid (``n_theta`` =
            ``grid.stance_samples``, ``degree`` = ``grid.stance_degree``:
            :meth:`hzd.GaitEvaluator.constants` of such an evaluator).
        grid: The samples and degrees.
    """

    def __init__(self, constants: OrbitConstants, grid: RunningGrid) -> None:
        c = constants
        if c.n_theta != grid.stance_samples or c.degree != grid.stance_degree:
            raise InvalidGaitError(
                "running constants", (c.n_theta, c.degree), "the grid's stance samples, degree"
            )
        self.c, self.grid = c, grid
        self.model = RunningModel(c)
        self.n_couplings = len(c.spring_weights)
        weights = ca.DM(padded_weights(c)) if self.n_couplings else ca.SX(0, 0)
        self.samples = _SampleFunctions(self.model, weights, ca.DM([0.0, -c.gravity]))
        self.layout = RunningLayout(c.n_J, grid.stance_degree, grid.flight_degree)
        self.n_parameters = 5 * self.n_couplings + 4
        x = ca.SX.sym("x", self.layout.size)
        p = ca.SX.sym("p", self.n_parameters)
        outputs, self.slices = self._build(x, p)
        names = list(outputs)
        self.names = names
        self.function = ca.Function(
            "running", [x, p], [outputs[k] for k in names], ["x", "p"], names
        )
        #: d c_T / d p at fixed x: no row depends on the springs, damping or c_stat, so at an
        #: optimum this is d c_T* / d p (the envelope theorem) for those parameters.
        self.cost_gradient = ca.Function(
            "running_cost_gradient", [x, p], [ca.gradient(outputs["objective"], p)], ["x", "p"],
            ["gradient"],
        )  # fmt: skip
        rows = ca.vertcat(outputs["objective"], outputs["equalities"], outputs["inequalities"])
        self.derivatives = ca.Function(
            "running_jacobian", [x, p], [rows, ca.jacobian(rows, x)], ["x", "p"], ["rows", "jac"]
        )

    # ------------------------------------------------------------ parameters
    def parameters(self, springs: np.ndarray, damping: float, c_stat: float, mu0: float,
                   speed: float) -> np.ndarray:  # fmt: skip
        """``p`` from the couplings' rows (C, 5), damping [N m s/rad], c_stat [W/(N m)^2],
        mu0 [-] and the target speed [m/s]."""
        springs = np.asarray(springs, dtype=float).reshape(self.n_couplings, 5)
        return np.concatenate([springs.ravel(), [damping, c_stat, mu0, speed]])

    def _physics(self, p: Any) -> dict[str, Any]:
        C = self.n_couplings
        springs = ca.reshape(p[: 5 * C], 5, C).T if C else ca.SX(0, 5)
        return {
            "springs": springs,
            "weights": ca.DM(padded_weights(self.c)) if C else ca.SX(0, 0),
            "damping": p[5 * C],
            "c_stat": p[5 * C + 1],
            "mu0": p[5 * C + 2],
            "speed": p[5 * C + 3],
            "gravity": ca.DM([0.0, -self.c.gravity]),
        }

    # ------------------------------------------------------------ the step
    def _stance(self, v: dict[str, Any], physics: dict[str, Any]) -> dict[str, Any]:
        """Stance samples from theta+ to the takeoff phase."""
        c, m, N = self.c, self.samples, self.c.n_theta
        span = v["theta_takeoff"] - v["theta_plus"]
        dtheta = span / (N - 1)
        samples = []
        for k in range(N):
            bases = (ca.DM(c.B0[k]), ca.DM(c.B1[k]), ca.DM(c.B2[k]))
            _, q, sigma, sigma_prime = m.sample_input(
                float(c.s[k]), bases, v["alpha"], v["theta_plus"], v["theta_takeoff"]
            )
            samples.append((q, sigma, sigma_prime, m.stance_at(q, sigma, sigma_prime)))
        V0, time = [ca.SX(0.0)], [ca.SX(0.0)]
        for k in range(1, N):
            left, right = samples[k - 1][3]["potential_rate"], samples[k][3]["potential_rate"]
            V0.append(m.trapezoid_step(V0[-1], left, right, dtheta))
        rates: list[dict[str, Any]] = []
        forces: list[dict[str, Any]] = []
        for k in range(N):
            q, sigma, sigma_prime, st = samples[k]
            rate = m.phase_rate(st["momentum_gain"], V0[k], v["L1_plus"])
            rates.append(rate)
            forces.append(m.forces_at(q, sigma, sigma_prime, rate["theta_dot"], physics))
        for k in range(1, N):
            time.append(
                m.time_step(time[-1], rates[k - 1]["theta_dot"], rates[k]["theta_dot"], dtheta)
            )
        return {"samples": samples, "rates": rates, "forces": forces, "time": time}

    def _flight(self, v: dict[str, Any], takeoff: tuple[Any, Any], physics: dict) -> dict:
        """Flight samples from takeoff (q, dq) to the touchdown pose."""
        c, m, g = self.c, self.samples, self.grid
        n_J, F, T = c.n_J, g.flight_degree, v["flight_time"]
        q0, dq0 = takeoff
        start = m.relative(q0, dq0)
        q_touchdown = self._touchdown_pose(v)
        beta = ca.horzcat(q0[:n_J], q0[:n_J] + dq0[:n_J] * T / F, v["beta"], q_touchdown[:n_J])
        K = g.flight_samples
        s = np.linspace(0.0, 1.0, K)
        mid = 0.5 * (s[1:] + s[:-1])
        B = _bases(F, s)
        Bm = _bases(F, mid)

        def joints(bases: tuple[np.ndarray, ...], k: int) -> tuple[Any, Any, Any]:
            return (
                ca.mtimes(beta, ca.DM(bases[0][k])),
                ca.mtimes(beta, ca.DM(bases[1][k])) / T,
                ca.mtimes(beta, ca.DM(bases[2][k])) / T**2,
            )

        L_c = start["momentum"]
        at = [joints(B, k) for k in range(K)]
        omega = [m.pitch_rate(q_J, dq_J, L_c) for q_J, dq_J, _ in at]
        omega_mid = [m.pitch_rate(*joints(Bm, k)[:2], L_c) for k in range(K - 1)]
        h = T / (K - 1)
        pitch = [q0[n_J]]
        for k in range(K - 1):
            pitch.append(pitch[-1] + h / 6.0 * (omega[k] + 4.0 * omega_mid[k] + omega[k + 1]))
        gravity = physics["gravity"]
        samples = []
        for k in range(K):
            t = float(s[k]) * T
            q_J, dq_J, ddq_J = at[k]
            q, dq = ca.vertcat(q_J, pitch[k]), ca.vertcat(dq_J, omega[k])
            rel = m.relative(q, dq)
            com = start["com"] + start["com_rate"] * t + 0.5 * gravity * t**2
            com_rate = start["com_rate"] + gravity * t
            foot_1 = com - rel["com"]  # where foot 1 is (foot 1 was at the origin at takeoff)
            foot_1_rate = com_rate - rel["com_rate"]
            forces = m.flight_forces(q, dq, ddq_J, physics)
            samples.append({
                "t": t, "q": q, "dq": dq, "foot_1": foot_1, "foot_1_rate": foot_1_rate,
                "foot_2": foot_1 + rel["foot"], "foot_2_rate": foot_1_rate + rel["foot_rate"],
                **forces,
            })  # fmt: skip
        return {"samples": samples, "pose": q_touchdown, "beta": beta}

    def _touchdown_pose(self, v: dict[str, Any]) -> Any:
        """The configuration at touchdown in the flight's labels: the next stance's start
        ``H^-1 [alpha_0; theta+]`` relabeled back."""
        c = self.c
        q_plus = ca.mtimes(ca.DM(c.H_inv), ca.vertcat(v["alpha"][:, 0], v["theta_plus"]))
        back = np.argsort(np.asarray(c.swap, dtype=int))
        return q_plus[[int(i) for i in back]]

    def _build(self, x: Any, p: Any) -> tuple[dict[str, Any], dict[str, slice]]:
        """Every output of the step as expressions of x and p, and the rows' slices."""
        v = self.layout.split(x)
        physics = self._physics(p)
        step = self._step(v, physics)
        equalities, inequalities, slices = self._stacked_rows(self._blocks(v, physics, step))
        outputs = {
            "objective": step["cost_of_transport"],
            "equalities": equalities,
            "inequalities": inequalities,
            **{k: step[k] for k in SCALAR_OUTPUTS},
            **self._arrays(step),
        }
        return outputs, slices

    def _step(self, v: dict[str, Any], physics: dict[str, Any]) -> dict[str, Any]:
        """Stance, flight, touchdown and the step's figures."""
        c, m = self.c, self.model
        st = self._stance(v, physics)
        q_to, sigma_to, _, _ = st["samples"][-1]
        fl = self._flight(v, (q_to, sigma_to * st["rates"][-1]["theta_dot"]), physics)
        end = fl["samples"][-1]
        dq_plus, impulse = m.impact(end["q"], end["dq"], end["foot_1_rate"])
        step_length, stance_time = end["foot_2"][0], st["time"][-1]
        times = (ca.vertcat(*st["time"]), ca.vertcat(*[s["t"] for s in fl["samples"]]))

        def integral(key: str, factor: float = 1.0) -> tuple[Any, Any]:
            rows = (ca.horzcat(*[f[key] for f in st["forces"]]),
                    ca.horzcat(*[s[key] for s in fl["samples"]]))  # fmt: skip
            return tuple(m.step_energy(factor * r, t) for r, t in zip(rows, times, strict=True))

        energy_stance, energy_flight = integral("electric")
        energy = energy_stance + energy_flight
        return {
            "st": st, "fl": fl, "end": end, "dq_plus": dq_plus, "impulse": impulse,
            "flight_times": times[1],
            "cost_of_transport": energy / (c.weight * step_length),
            "speed": step_length / (stance_time + v["flight_time"]),
            "step_length": step_length, "stance_time": stance_time, "energy": energy,
            "energy_stance": energy_stance, "energy_flight": energy_flight,
            "mechanical_positive": sum(integral("mechanical")),
            "mechanical_negative": sum(integral("mechanical", -1.0)),
            "theta_dot_plus": st["rates"][0]["theta_dot"],
        }  # fmt: skip

    def _joint_limit_rows(self, st: dict[str, Any], fl: dict[str, Any]) -> Any:
        c, rows = self.c, []
        configurations = [smp[0] for smp in st["samples"]] + [s["q"] for s in fl["samples"]]
        for col, low, high in zip(c.limit_columns, c.limit_lower, c.limit_upper, strict=True):
            for q in configurations:
                rows += [q[int(col)] - low, high - q[int(col)]]
        return ca.vertcat(*rows) if rows else ca.SX(0, 1)

    def _blocks(self, v: dict[str, Any], physics: dict[str, Any], step: dict) -> dict:
        """The rows of each block of :data:`RUNNING_BLOCKS`."""
        c, st, fl, end, impulse = self.c, step["st"], step["fl"], step["end"], step["impulse"]
        W, mu0 = c.weight, physics["mu0"]
        force = [f["ground_force"] for f in st["forces"]]
        swing_z = [smp[3]["swing_foot"][1] for smp in st["samples"]]
        flight = fl["samples"]
        return {
            "speed": step["speed"] - physics["speed"],
            "periodic_velocity": step["dq_plus"] - st["samples"][0][1] * step["theta_dot_plus"],
            "periodic_pitch": end["q"][c.n_J] - fl["pose"][c.n_J],
            "touchdown_height": end["foot_2"][1],
            "unilateral_stance": ca.vertcat(*[f[1] / W for f in force]),
            "stiction_stance": ca.vertcat(*[(mu0 * f[1] - f[0]) / W for f in force],
                                          *[(mu0 * f[1] + f[0]) / W for f in force]),
            "orbit_exists": ca.vertcat(*[r["L1_squared"] - MIN_L1_SQUARED for r in st["rates"]]),
            "stance_time": step["stance_time"] - MIN_STANCE_TIME,
            "swing_height": ca.vertcat(*swing_z) - MIN_FOOT_HEIGHT,
            "clearance": swing_z[c.mid_index] - c.foot_clearance,
            "trailing_height": end["foot_1"][1] - MIN_TRAILING_HEIGHT,
            "flight_time": v["flight_time"] - MIN_FLIGHT_TIME,
            "takeoff_foot_height": ca.vertcat(*[s["foot_1"][1] for s in flight[1:]])
            - MIN_FOOT_HEIGHT,
            "flight_foot_height": ca.vertcat(*[s["foot_2"][1] for s in flight[:-1]])
            - MIN_FOOT_HEIGHT,
            "touchdown_velocity": -end["foot_2_rate"][1] - MIN_TOUCHDOWN_SPEED,
            "unilateral_impact": impulse[1] / c.mass,
            "stiction_impact": ca.vertcat(mu0 * impulse[1] - impulse[0],
                                          mu0 * impulse[1] + impulse[0]) / c.mass,
            "joint_limits": self._joint_limit_rows(st, fl),
        }  # fmt: skip

    @staticmethod
    def _stacked_rows(blocks: dict[str, Any]) -> tuple[Any, Any, dict[str, slice]]:
        """(equalities, inequalities, block -> slice) in :data:`RUNNING_BLOCKS` order."""
        slices: dict[str, slice] = {}
        stacks: dict[bool, list[Any]] = {True: [], False: []}
        at = {True: 0, False: 0}
        for block in RUNNING_BLOCKS:
            rows = ca.vec(blocks[block.name])
            start = at[block.equality]
            at[block.equality] += rows.shape[0]
            slices[block.name] = slice(start, at[block.equality])
            stacks[block.equality].append(rows)
        return ca.vertcat(*stacks[True]), ca.vertcat(*stacks[False]), slices

    @staticmethod
    def _arrays(step: dict[str, Any]) -> dict[str, Any]:
        """The step's samples as (samples, components) arrays."""
        st, flight = step["st"], step["fl"]["samples"]

        def rows(items: list[Any]) -> Any:
            return ca.horzcat(*items).T

        return {
            "impulse": step["impulse"],
            "dq_plus": step["dq_plus"],
            "beta": step["fl"]["beta"],
            "stance_q": rows([smp[0] for smp in st["samples"]]),
            "stance_dq": rows([smp[1] * r["theta_dot"]
                               for smp, r in zip(st["samples"], st["rates"], strict=True)]),
            "stance_time_samples": ca.vertcat(*st["time"]),
            "ground_force": rows([f["ground_force"] for f in st["forces"]]),
            "swing_foot": rows([ca.vertcat(*smp[3]["swing_foot"]) for smp in st["samples"]]),
            "stance_u": rows([f["u"] for f in st["forces"]]),
            "flight_time_samples": step["flight_times"],
            **{f"flight_{key}": rows([s[key] for s in flight])
               for key in ("q", "dq", "foot_1", "foot_2", "u")},
            "flight_ddq_u": ca.vertcat(*[s["ddq_u"] for s in flight]),
        }  # fmt: skip

    # ------------------------------------------------------------ evaluation
    def evaluate(self, x: np.ndarray, p: np.ndarray) -> dict[str, Any]:
        """Every output of the step at ``x`` and ``p``: numpy arrays, floats for scalars."""
        out = self.function(x=ca.DM(x), p=ca.DM(p))
        return {k: np.array(out[k]).squeeze() if out[k].numel() != 1 else float(out[k])
                for k in self.names}  # fmt: skip

    def spring_gradient(self, x: np.ndarray, p: np.ndarray) -> np.ndarray:
        """d c_T / d (each coupling's k+, k-, nu+, nu-, phi_0) at fixed x, shape (5 C,)."""
        gradient = np.array(self.cost_gradient(x=ca.DM(x), p=ca.DM(p))["gradient"]).ravel()
        return gradient[: 5 * self.n_couplings]

    def rows_and_jacobian(self, x: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``[objective, equalities, inequalities]`` and their Jacobian in x."""
        out = self.derivatives(x=ca.DM(x), p=ca.DM(p))
        return np.array(out["rows"]).ravel(), np.array(out["jac"])
