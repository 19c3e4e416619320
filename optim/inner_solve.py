"""The unit of parallel work: one gait optimization for given springs and speed."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hzdwalk.hzd import GaitCase, GaitEvaluator, GaitParameters
from hzdwalk.hzd.argument_checks import is_finite_number
from hzdwalk.optim.executors import single_thread
from hzdwalk.optim.gait_optimizer import optimize_gait
from hzdwalk.optim.run_settings import RunSettings, cached_biped
from hzdwalk.optim.spring_topologies import get_topology


@dataclass(frozen=True)
class InnerTask:
    """One inner optimization (picklable).

    Attributes:
        settings: Robot, physics and optimizer settings.
        topology: Topology name.
        beta: Spring parameters.
        speed: Target speed [m/s].
        warm_start: ``(alpha rows, theta_minus, theta_plus)`` of a gait to start from.
        origin: Tells apart solves of the same beta and speed from different starts (e.g.
            ``"r0:0.6"``: continuation round 0 from the 0.6 m/s gait); part of the key.
    """

    settings: RunSettings
    topology: str
    beta: tuple[float, ...]
    speed: float
    warm_start: tuple[tuple[tuple[float, ...], ...], float, float] | None = None
    origin: str = ""

    @property
    def key(self) -> str:
        """Identity of the solve in checkpoints: topology, exact beta, speed (and origin)."""
        beta = ",".join(float(b).hex() for b in self.beta)
        key = f"{self.topology}|{beta}|{float(self.speed).hex()}"
        return f"{key}|{self.origin}" if self.origin else key


@dataclass(frozen=True)
class InnerResult:
    """Outcome of one inner optimization (JSON-able).

    Attributes:
        key: :attr:`InnerTask.key`.
        success: Verified feasible gait found.
        speed: Target speed [m/s].
        beta: Spring parameters.
        cost_of_transport: c_T of the gait (inf when failed).
        alpha: Bezier coefficients [rad]; theta_minus, theta_plus: phase range [rad].
        metrics: Evaluation metrics of the gait.
        message: Solver or verification message.
        wall_time: Seconds.
        beta_gradient: d c_T* / d beta at the gait (envelope theorem), empty when failed.
    """

    key: str
    success: bool
    speed: float
    beta: tuple[float, ...]
    cost_of_transport: float
    alpha: tuple[tuple[float, ...], ...]
    theta_minus: float
    theta_plus: float
    metrics: dict[str, Any] = field(default_factory=dict)
    message: str = ""
    wall_time: float = 0.0
    beta_gradient: tuple[float, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """JSON form (inf written as null)."""
        return {
            "key": self.key,
            "success": self.success,
            "speed": self.speed,
            "beta": list(self.beta),
            "cost_of_transport": self.cost_of_transport if self.success else None,
            "alpha": [list(r) for r in self.alpha],
            "theta_minus": self.theta_minus,
            "theta_plus": self.theta_plus,
            "metrics": self.metrics,
            "message": self.message,
            "wall_time": self.wall_time,
            "beta_gradient": list(self.beta_gradient),
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> InnerResult:
        """Inverse of :meth:`to_dict`."""
        cost = data["cost_of_transport"]
        return cls(
            key=data["key"],
            success=bool(data["success"]),
            speed=float(data["speed"]),
            beta=tuple(data["beta"]),
            cost_of_transport=float(cost) if cost is not None else float("inf"),
            alpha=tuple(tuple(r) for r in data["alpha"]),
            theta_minus=data["theta_minus"],
            theta_plus=data["theta_plus"],
            metrics=data.get("metrics", {}),
            message=data.get("message", ""),
            wall_time=data.get("wall_time", 0.0),
            beta_gradient=tuple(data.get("beta_gradient", ())),
        )

    def params(self) -> GaitParameters:
        """The gait as parameters."""
        return GaitParameters(np.array(self.alpha), self.theta_minus, self.theta_plus)

    def gait_case(self, settings: RunSettings, topology: str) -> GaitCase:
        """This gait with its robot and springs, ready to evaluate, simulate or save."""
        couplings = get_topology(topology).couplings(np.array(self.beta), settings.trunk_leg_sides)
        return GaitCase(
            settings.robot,
            cached_biped(settings.robot),
            self.params(),
            settings.model_settings(couplings),
            self.speed,
            settings.n_theta,
        )

    def warm_start(self) -> tuple[tuple[tuple[float, ...], ...], float, float]:
        """This gait as a warm start of another task."""
        return (self.alpha, self.theta_minus, self.theta_plus)


_METRICS = (
    "cost_of_transport",
    "speed",
    "step_length",
    "step_time",
    "double_step_frequency",
    "swing_leg_eigenfrequency",
    "delta0",
    "floquet_multiplier",
    "L1_minus",
    "basin_relative_size",
    "e_mech_pos",
    "e_mech_neg",
    "e_imp",
    "e_ela",
    "e_stat",
    "mean_com_x",
    "theta_plus",
    "theta_minus",
    "max_abs_torque",
)


def invalid_solve_record(record: Any) -> str:
    """What is wrong with an :meth:`InnerResult.to_dict` record read back from a file
    (a checkpoint line, a result's speeds), '' when nothing: the types
    :meth:`InnerResult.from_dict` relies on, and no success without a finite c_T."""
    if not isinstance(record, dict):
        return "not a JSON object"
    if not isinstance(record.get("key"), str) or not isinstance(record.get("success"), bool):
        return "no key or success"
    speed: Any = record.get("speed")
    cost: Any = record.get("cost_of_transport")
    if not (is_finite_number(speed) and speed > 0):
        return f"speed {speed!r}"
    if record["success"] and not is_finite_number(cost):
        return f"a success with cost of transport {cost!r}"
    beta = record.get("beta")
    if not (isinstance(beta, list) and all(is_finite_number(b) for b in beta)):
        return f"beta {beta!r}"
    if not isinstance(record.get("metrics", {}), dict):
        return "metrics not an object"
    return ""


#: Evaluators a process keeps, one per settings and coupling layout (:func:`task_evaluator`;
#: Table 3 runs its rows side by side, each with two settings: before and after its
#: start sets the give-up cost).
MAX_TEMPLATES = 32
_TEMPLATES: dict[str, GaitEvaluator] = {}


def task_evaluator(settings: RunSettings, couplings: tuple) -> GaitEvaluator:
    """The evaluator of a task's settings and springs: from the process's evaluator of the
    same settings and coupling layout (kinds and weights: :meth:`hzd.GaitEvaluator.
    with_settings` reuses its compiled programs, row maps and problems; springs and speed
    are data), built on the first task of each (at most :data:`MAX_TEMPLATES` kept, the
    least recently used dropped)."""
    layout = [(c.kind, c.weights) for c in couplings]
    key = json.dumps([settings.to_dict(), layout], sort_keys=True, default=str)
    template = _TEMPLATES.pop(key, None)
    if template is None:
        while len(_TEMPLATES) >= MAX_TEMPLATES:
            _TEMPLATES.pop(next(iter(_TEMPLATES)))
        _TEMPLATES[key] = settings.evaluator(couplings)
        return _TEMPLATES[key]
    _TEMPLATES[key] = template  # the most recently used last
    return template.with_settings(settings.model_settings(couplings))


def solve_inner(task: InnerTask) -> InnerResult:
    """Run one inner optimization (the function workers execute)."""
    single_thread()  # once per process: pool, Dask or inline
    start = time.perf_counter()
    topology = get_topology(task.topology)
    couplings = topology.couplings(np.array(task.beta), task.settings.trunk_leg_sides)
    evaluator = task_evaluator(task.settings, couplings)
    initial = None
    if task.warm_start is not None:
        alpha, theta_minus, theta_plus = task.warm_start
        initial = GaitParameters(np.array(alpha), theta_minus, theta_plus)
    result = optimize_gait(evaluator, task.speed, initial, task.settings.optimizer)
    metrics = result.evaluation.metrics()
    kept = {k: metrics[k] for k in _METRICS}
    kept["mean_trunk_angle"] = float(np.mean(result.evaluation.q[:, -1]))
    kept["max_scaled_violation"] = metrics["max_scaled_violation"]
    gradient: tuple[float, ...] = ()
    if result.physics_gradient is not None and len(task.beta):
        jacobian = topology.physics_jacobian(np.array(task.beta), task.settings.trunk_leg_sides)
        gradient = tuple(float(g) for g in result.physics_gradient[:-1] @ jacobian)
    return InnerResult(
        key=task.key,
        success=result.success,
        speed=task.speed,
        beta=tuple(task.beta),
        cost_of_transport=result.cost_of_transport if result.success else float("inf"),
        alpha=tuple(tuple(float(v) for v in row) for row in result.params.alpha),
        theta_minus=result.params.theta_minus,
        theta_plus=result.params.theta_plus,
        metrics=kept,
        message=result.message,
        wall_time=time.perf_counter() - start,
        beta_gradient=gradient,
    )


def verify_inner(
    settings: RunSettings, topology: str, result: InnerResult, steps: int
) -> dict[str, Any]:
    """Verification record of a solved gait (re-evaluation, full-order steps); for workers."""
    return result.gait_case(settings, topology).verification(steps)
