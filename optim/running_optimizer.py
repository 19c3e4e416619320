"""Running gaits per speed: SQP on the one definition, verified by the full-order model.

:func:`optimize_running` minimizes a running step's cost of transport at a target speed
subject to the rows of :data:`hzd.running_program.RUNNING_BLOCKS` (the periodic orbit as
equalities, contact, flight and limits as inequalities) with SciPy's SLSQP and the exact
derivatives CasADi generates from :mod:`hzd.running_model`. A result is ``success`` only
after (1) its re-evaluation meets every row within ``tol_con`` and (2) the full-order
simulation with contact switching (:func:`hzd.running_simulation.simulate_running`)
runs three strides from the orbit's start meeting every contact condition, the first
reproducing the step's times, length and energy, and, with the event-based takeoff gain
of :func:`hzd.running_simulation.stabilizing_gain` (stored in the gait), comes back to
the orbit from 1 % off its speed: every stride lands and the stride-to-stride change
shrinks.

Without a start, the walking gait at the speed (or at ``walking_speed`` when the speed is
beyond walking) is the first guess: its stance constraints refitted to the running degree,
takeoff shortly before its impact, a short flight; from there a continuation in speed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from hzdwalk.hzd import GaitEvaluator
from hzdwalk.hzd.bezier import bernstein
from hzdwalk.hzd.exceptions import InvalidGaitError
from hzdwalk.hzd.running_gait import RunningGait
from hzdwalk.hzd.running_program import RUNNING_BLOCKS, RunningGrid, RunningProgram
from hzdwalk.hzd.running_simulation import (
    RunningSimulation,
    simulate_running,
    stabilizing_gain,
)

#: Relative change of the orbit's post-touchdown rates the verification starts from.
PERTURBATION = 0.01
#: The first simulated stride from the orbit's own start must reproduce the step's stance
#: time, flight time, step length and energy within this, relative [-] (the orbit is
#: computed on the stance grid, the simulation is exact: 61 samples give about 2e-3).
REPRODUCTION_TOLERANCE = 1e-2
#: Strides simulated from the orbit's own start, each meeting every contact condition
#: (the strides from 1 % off it must converge; where a contact condition is active on the
#: orbit, as the friction cone before takeoff often is, a perturbed stride may cross it
#: by a little, which :attr:`RunningOptimizationResult.summary` reports).
REPRODUCTION_STRIDES = 3


@dataclass(frozen=True)
class RunningOptions:
    """Solver settings of :func:`optimize_running`.

    Attributes:
        grid: Samples and degrees of the step.
        max_iterations: SLSQP iterations per solve.
        ftol: SLSQP's objective tolerance.
        tol_con: Every row within this of holding (units of the rows) [-].
        strides: Full-order strides of the verification (0: none).
        walking_speed: Speed of the walking gait the guess starts from when the target is
            faster [m/s].
        speed_step: Largest speed change of one continuation step [m/s].
    """

    grid: RunningGrid = field(default_factory=RunningGrid)
    max_iterations: int = 500
    ftol: float = 1e-9
    tol_con: float = 1e-6
    strides: int = 12
    walking_speed: float = 1.2
    speed_step: float = 0.3


@dataclass(frozen=True)
class RunningOptimizationResult:
    """Outcome of :func:`optimize_running`; ``success`` only after both checks.

    Attributes:
        success: Re-evaluated within ``tol_con`` and the simulation converged to the orbit.
        message: The solver's message, or what failed.
        speed: Target speed [m/s]; gait: the best running step found; x: its variables.
        values: Its re-evaluation (:meth:`hzd.running_program.RunningProgram.evaluate`).
        max_violation: Largest row violation of the re-evaluation.
        iterations: SLSQP iterations (all solves); wall_time: seconds.
        simulation: The full-order verification (None: not run).
        grid: The grid it was solved on.
        contraction: Stride-to-stride change of the state, last over first, per stride
            (< 1: the strides converge): the full-order estimate of the stride map's
            dominant Floquet multiplier [-].
    """

    success: bool
    message: str
    speed: float
    gait: RunningGait
    x: np.ndarray = field(repr=False)
    values: dict[str, Any] = field(repr=False)
    max_violation: float
    iterations: int
    wall_time: float
    simulation: RunningSimulation | None = field(default=None, repr=False)
    contraction: float = float("nan")
    grid: RunningGrid = field(default_factory=RunningGrid, repr=False)

    @property
    def cost_of_transport(self) -> float:
        """c_T of the step [-]."""
        return float(self.values["cost_of_transport"])

    def spring_gradient(self, evaluator: GaitEvaluator) -> np.ndarray:
        """d c_T* / d (each coupling's k+, k-, nu+, nu-, phi_0) of this optimum, shape
        (5 C,): the envelope theorem with constraints that do not depend on the springs.

        Args:
            evaluator: The evaluator it was solved with (its program and springs).
        """
        program = running_program(evaluator, self.grid)
        return program.spring_gradient(self.x, _parameters(evaluator, program, self.speed))

    def summary(self) -> dict[str, Any]:
        """JSON-ready figures of the result (a figure that is not finite is None)."""
        return json_ready(self._summary())

    def _summary(self) -> dict[str, Any]:
        v = self.values
        out = {
            "success": self.success, "message": self.message, "speed": self.speed,
            "cost_of_transport": self.cost_of_transport,
            "step_length": float(v["step_length"]), "stance_time": float(v["stance_time"]),
            "flight_time": self.gait.flight_time, "energy": float(v["energy"]),
            "energy_stance": float(v["energy_stance"]),
            "energy_flight": float(v["energy_flight"]),
            "mechanical_positive": float(v["mechanical_positive"]),
            "mechanical_negative": float(v["mechanical_negative"]),
            "max_violation": self.max_violation, "iterations": self.iterations,
            "wall_time": round(self.wall_time, 3), "contraction": self.contraction,
            "takeoff_gain": self.gait.takeoff_gain,
        }  # fmt: skip
        if self.simulation is not None:
            out["simulation"] = {
                "success": self.simulation.success,
                "reason": self.simulation.reason,
                "strides": len(self.simulation.strides),
                "deviation": [s.deviation for s in self.simulation.strides],
                "step_length": [s.step_length for s in self.simulation.strides],
                "flight_time": [s.flight_time for s in self.simulation.strides],
                "energy": [s.energy for s in self.simulation.strides],
                "perturbed_contacts": sorted(
                    {v for s in self.simulation.strides for v in s.violations}
                ),
            }
        return out


def json_ready(value: Any) -> Any:
    """``value`` with numpy scalars as Python numbers and every non-finite float as None
    (JSON has neither)."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, dict):
        return {k: json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def running_program(evaluator: GaitEvaluator, grid: RunningGrid) -> RunningProgram:
    """The running program of ``evaluator``'s robot and coupling layout on ``grid``, built
    once per layout and grid (about 15 s for rabbit5 on the default grid) and shared by the
    evaluators of other spring values (:meth:`hzd.GaitEvaluator.with_settings`): the
    springs, damping, c_stat and mu0 are its parameters."""
    key, shared = ("running", grid), evaluator.template.derived
    if key not in shared:
        running = GaitEvaluator(evaluator.biped, evaluator.settings, grid.stance_samples,
                                grid.stance_degree)  # fmt: skip
        shared[key] = RunningProgram(running.constants(), grid)
    return shared[key]


def _parameters(evaluator: GaitEvaluator, program: RunningProgram, speed: float) -> np.ndarray:
    physics = evaluator.physics()
    return program.parameters(physics.springs, physics.damping, physics.c_stat,
                              physics.mu0, speed)  # fmt: skip


def walking_guess(evaluator: GaitEvaluator, program: RunningProgram, speed: float) -> np.ndarray:
    """A first running step from the walking gait at ``speed``: the stance constraints
    refitted to the running degree, takeoff at 85 % of the step, a 0.05 s flight."""
    from hzdwalk.optim.gait_optimizer import optimize_gait

    walk = optimize_gait(evaluator, speed).params
    s = np.linspace(0.0, 1.0, 201)
    h = bernstein(walk.degree, s) @ walk.alpha.T
    alpha = np.linalg.lstsq(bernstein(program.grid.stance_degree, s), h, rcond=None)[0].T
    arrays = evaluator.orbit_arrays(walk.alpha[None], np.array([walk.theta_minus]),
                                    np.array([walk.theta_plus]))  # fmt: skip
    L1_plus = float(arrays["L1_plus"][0])
    theta_takeoff = walk.theta_plus + 0.85 * (walk.theta_minus - walk.theta_plus)
    F = program.grid.flight_degree
    layout = program.layout
    x = layout.join(alpha, walk.theta_plus, theta_takeoff, L1_plus,
                    np.zeros((layout.n_J, F - 2)), 0.05)  # fmt: skip
    beta = program.evaluate(x, _parameters(evaluator, program, speed))["beta"]
    inner = np.array([beta[:, 1] + (beta[:, -1] - beta[:, 1]) * w
                      for w in np.linspace(0.0, 1.0, F)[1:-1]]).T  # fmt: skip
    return layout.join(alpha, walk.theta_plus, theta_takeoff, L1_plus, inner, 0.05)


def _violation(program: RunningProgram, values: dict[str, Any]) -> float:
    equality = np.abs(np.atleast_1d(values["equalities"]))
    inequality = -np.atleast_1d(values["inequalities"])
    return float(max(equality.max(initial=0.0), inequality.max(initial=0.0)))


def _solve(program: RunningProgram, x0: np.ndarray, p: np.ndarray,
           options: RunningOptions) -> tuple[Any, int]:  # fmt: skip
    from scipy.optimize import minimize

    n_eq = int(program.function.size1_out("equalities"))
    cache: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}

    def rows(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        key = x.tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = program.rows_and_jacobian(x, p)
        return cache[key]

    result = minimize(
        lambda x: rows(x)[0][0], x0, jac=lambda x: rows(x)[1][0], method="SLSQP",
        constraints=[
            {"type": "eq", "fun": lambda x: rows(x)[0][1 : 1 + n_eq],
             "jac": lambda x: rows(x)[1][1 : 1 + n_eq]},
            {"type": "ineq", "fun": lambda x: rows(x)[0][1 + n_eq :],
             "jac": lambda x: rows(x)[1][1 + n_eq :]},
        ],
        options={"maxiter": options.max_iterations, "ftol": options.ftol},
    )  # fmt: skip
    return result, int(result.nit)


def _valid(program: RunningProgram, x: np.ndarray) -> bool:
    """Finite variables with a positive flight time."""
    return bool(np.all(np.isfinite(x)) and program.layout.split(x)["flight_time"] > 0)


def _gait(program: RunningProgram, x: np.ndarray, values: dict[str, Any]) -> RunningGait:
    v = program.layout.split(x)
    return RunningGait(v["alpha"], float(v["theta_plus"]), float(v["theta_takeoff"]),
                       values["beta"], float(v["flight_time"]), values["stance_q"][0],
                       values["stance_dq"][0])  # fmt: skip


def contraction(simulation: RunningSimulation) -> float:
    """Per-stride ratio of the stride-to-stride state change, last over first (NaN with
    fewer than three strides)."""
    states = simulation.states
    if len(states) < 3:
        return float("nan")
    changes = np.abs(np.diff(states, axis=0)).max(axis=1)
    return float((changes[-1] / max(changes[0], 1e-300)) ** (1.0 / (len(changes) - 1)))


def optimize_running(
    evaluator: GaitEvaluator,
    speed: float,
    initial: np.ndarray | None = None,
    options: RunningOptions | None = None,
) -> RunningOptimizationResult:
    """Minimize a running step's cost of transport at one speed.

    Args:
        evaluator: Robot and settings (springs, damping, c_stat, mu0).
        speed: Target speed [m/s].
        initial: Start variables (e.g. ``x`` of a neighbouring speed's result); None: the
            walking guess and a continuation in speed.
        options: Solver settings.
    """
    options = options or RunningOptions()
    start = time.perf_counter()
    program = running_program(evaluator, options.grid)
    iterations = 0
    if initial is None:
        first = min(speed, options.walking_speed)
        x = walking_guess(evaluator, program, first)
        count = int(np.ceil(abs(speed - first) / options.speed_step)) + 1
        speeds = list(np.linspace(first, speed, count))
        for step_speed in speeds[:-1]:
            solved, n = _solve(program, x, _parameters(evaluator, program, step_speed), options)
            x = solved.x if _valid(program, solved.x) else x
            iterations += n
    else:
        x = np.asarray(initial, dtype=float)
    p = _parameters(evaluator, program, speed)
    solved, n = _solve(program, x, p, options)
    iterations += n
    final, message = solved.x, str(solved.message)
    if not _valid(program, final):  # a diverged step: report the start, as failed
        final, message = x, f"{message}; the solver left the valid region (the start returned)"
    values = program.evaluate(final, p)
    violation = _violation(program, values)
    gait = _gait(program, final, values)
    success = bool(violation <= options.tol_con) and _valid(program, solved.x)
    if not success and violation > options.tol_con:
        worst = _worst_block(program, values)
        message = f"{message}; re-evaluation: {worst} violated by {violation:.2g}"
    simulation, ratio = None, float("nan")
    if success and options.strides:
        failed = _reproduction_error(evaluator, gait, values)
        if not failed:
            try:
                gain = stabilizing_gain(evaluator.biped, gait, evaluator.settings)
                gait = replace(gait, takeoff_gain=gain)
            except InvalidGaitError as error:
                failed = f"full-order simulation: {error}"
        perturbed = (gait.q_plus, gait.dq_plus * (1 + PERTURBATION))
        simulation = simulate_running(
            evaluator.biped, gait, evaluator.settings, options.strides, start=perturbed
        )
        ratio = contraction(simulation)
        deviation = [s.deviation for s in simulation.strides]
        if failed:
            success, message = False, failed
        elif simulation.reason or not all(s.completed for s in simulation.strides):
            success, message = False, f"full-order simulation: {_simulation_failure(simulation)}"
        elif not (ratio < 1.0 and deviation[-1] < deviation[0]):
            success = False
            message = (f"the full-order simulation does not converge to the orbit (stride-to-"
                       f"stride change x {ratio:.3g} per stride, deviation {deviation[0]:.2g} -> "
                       f"{deviation[-1]:.2g})")  # fmt: skip
    return RunningOptimizationResult(
        success, message, float(speed), gait, final, values, violation, iterations,
        time.perf_counter() - start, simulation, ratio, options.grid,
    )  # fmt: skip


def _simulation_failure(simulation: RunningSimulation) -> str:
    """Why a simulation failed: its reason, or the first stride's violated contacts."""
    if simulation.reason:
        return simulation.reason
    bad = next(
        (s for s in simulation.strides if s.violations or not s.completed), simulation.strides[0]
    )
    return f"stride {bad.index}: {', '.join(bad.violations) or 'not completed'}"


def _reproduction_error(
    evaluator: GaitEvaluator, gait: RunningGait, values: dict[str, Any]
) -> str:
    """What the simulated strides from the orbit's start do not reproduce ("" if all):
    every contact condition in each of :data:`REPRODUCTION_STRIDES`, the first one's
    figures within :data:`REPRODUCTION_TOLERANCE`."""
    run = simulate_running(evaluator.biped, gait, evaluator.settings, REPRODUCTION_STRIDES)
    if not run.success:
        return f"full-order simulation from the orbit: {_simulation_failure(run)}"
    s = run.strides[0]
    pairs = {"stance time": (s.stance_time, values["stance_time"]),
             "flight time": (s.flight_time, gait.flight_time),
             "step length": (s.step_length, values["step_length"]),
             "energy": (s.energy, values["energy"])}  # fmt: skip
    for name, (simulated, model) in pairs.items():
        error = abs(simulated - model) / max(abs(model), 1e-12)
        if not error <= REPRODUCTION_TOLERANCE:
            return f"full-order simulation: {name} {simulated:.5g} against the orbit's {model:.5g}"
    return ""


def _worst_block(program: RunningProgram, values: dict[str, Any]) -> str:
    worst, name = -np.inf, ""
    for block in RUNNING_BLOCKS:
        rows = np.atleast_1d(values["equalities" if block.equality else "inequalities"])
        part = rows[program.slices[block.name]]
        if not part.size:
            continue
        bad = np.abs(part).max() if block.equality else -part.min()
        if bad > worst:
            worst, name = bad, block.name
    return name


def running_gait_file(
    result: RunningOptimizationResult, robot: str, evaluator: GaitEvaluator, folder: Any
) -> dict[str, Any]:
    """The JSON of a running gait file: the robot, its settings and couplings, the gait and
    the result's figures (the verification included)."""
    from hzdwalk.hzd.gait_file import coupling_to_dict, robot_reference

    s = evaluator.settings
    return {
        "kind": "running_gait",
        "robot": robot_reference(robot, folder),
        "settings": {"damping": s.damping, "c_stat": s.c_stat, "mu0": s.mu0},
        "couplings": [coupling_to_dict(c) for c in s.couplings],
        "gait": result.gait.to_dict(),
        "result": result.summary(),
    }
