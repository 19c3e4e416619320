"""The springs of a running gait: pattern search over the mean c_T of running speeds.

As the walking spring search (Sec. 3.2, :func:`optim.pattern_search.pattern_search`), with
the inner solves :func:`optim.running_optimizer.optimize_running`: each speed's gait of a
poll point starts from the gait of the nearest point already solved at that speed, and
where that start fails, from a continuation in the spring parameters (``CONTINUATION``
steps from that point). The search reads the re-evaluated gaits (``strides = 0``); the
best parameters' gaits are solved again with the full-order verification at the end, and
only a result whose every gait is verified is ``success``.

No row of a running step depends on the springs (they change the torques the motors
give, not the motion), so the slope of each gait's optimal c_T in the spring parameters is
the program's partial derivative at the optimum (the envelope theorem); the search orders
and prunes its polls by the mean slope as the walking search does (Custodio and Vicente
2007).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from hzdwalk.hzd import GaitEvaluator, ModelSettings
from hzdwalk.optim.pattern_search import pattern_search
from hzdwalk.optim.running_optimizer import (
    RunningOptimizationResult,
    RunningOptions,
    optimize_running,
)
from hzdwalk.optim.spring_topologies import Topology

#: Intermediate spring parameters of the continuation when a direct start fails.
CONTINUATION = 4
#: A poll point improves only if it lowers the mean c_T by more than this [-] (as the
#: walking search's :data:`optim.spring_optimizer.MIN_DECREASE`).
MIN_DECREASE = 1e-6
#: Meshes at or below this poll only where the slope predicts a decrease (scaled units).
PRUNE_MESH = 1.0 / 64


@dataclass(frozen=True)
class RunningSpringResult:
    """Outcome of :func:`optimize_running_springs`.

    Attributes:
        success: Every gait of the best parameters verified (full-order simulation).
        message: How the search ended, or which gait failed.
        beta: The best parameters, by name; mean_cost_of_transport: their mean c_T [-].
        gaits: The best parameters' verified solves, one per speed.
        evaluations: Parameter points evaluated; inner_solves: running solves.
        history: ``(beta, mean c_T, mesh)`` of each accepted center.
        wall_time: Seconds.
    """

    success: bool
    message: str
    beta: dict[str, float]
    mean_cost_of_transport: float
    gaits: tuple[RunningOptimizationResult, ...] = field(repr=False)
    evaluations: int = 0
    inner_solves: int = 0
    history: list[Any] = field(default_factory=list, repr=False)
    wall_time: float = 0.0


class _Solves:
    """Running solves of one topology, remembered per parameter point and speed."""

    def __init__(self, base: GaitEvaluator, topology: Topology, speeds: Sequence[float],
                 options: RunningOptions) -> None:  # fmt: skip
        self.base, self.topology, self.speeds = base, topology, list(speeds)
        self.options = replace(options, strides=0)
        self.solved: dict[tuple[float, ...], list[RunningOptimizationResult | None]] = {}
        self.inner_solves = 0

    def evaluator(self, beta: np.ndarray) -> GaitEvaluator:
        couplings = self.topology.couplings(np.asarray(beta, dtype=float))
        settings = self.base.settings
        return self.base.with_settings(ModelSettings(couplings, settings.damping,
                                                     settings.c_stat, settings.mu0))  # fmt: skip

    def _nearest(self, beta: np.ndarray, index: int) -> tuple[np.ndarray, np.ndarray] | None:
        span = self.topology.upper - self.topology.lower
        best, where = None, np.inf
        for key, results in self.solved.items():
            result = results[index]
            distance = float(np.abs((np.array(key) - beta) / span).max())
            if (
                result is not None
                and result.max_violation <= self.options.tol_con
                and distance < where
            ):
                best, where = (np.array(key), result.x), distance
        return best

    def solve(
        self, beta: np.ndarray, index: int, options: RunningOptions
    ) -> RunningOptimizationResult:
        """The gait at ``beta`` and ``speeds[index]``: from the nearest solved point, else
        by a continuation from it."""
        speed = self.speeds[index]
        near = self._nearest(beta, index)
        start = None if near is None else near[1]
        result = optimize_running(self.evaluator(beta), speed, start, options)
        self.inner_solves += 1
        if result.max_violation <= options.tol_con or near is None:
            return result
        x = near[1]
        for w in np.linspace(0.0, 1.0, CONTINUATION + 2)[1:]:
            step = near[0] + w * (beta - near[0])
            result = optimize_running(self.evaluator(step), speed, x, options)
            self.inner_solves += 1
            if result.max_violation > options.tol_con:
                break
            x = result.x
        return result

    def slope(self, beta: np.ndarray) -> np.ndarray | None:
        """d mean c_T* / d beta at a solved point (None where a speed failed): each gait's
        spring gradient (the envelope theorem) times d springs / d beta."""
        results = self.solved.get(tuple(float(b) for b in beta))
        if results is None or any(r is None for r in results):
            return None
        evaluator = self.evaluator(beta)
        jacobian = self.topology.physics_jacobian(np.asarray(beta, dtype=float))
        gradients = [r.spring_gradient(evaluator) @ jacobian for r in results if r is not None]
        return np.mean(gradients, axis=0)

    def mean(self, beta: np.ndarray) -> float:
        """Mean c_T over the speeds (inf when a speed has no feasible gait)."""
        key = tuple(float(b) for b in beta)
        if key not in self.solved:
            results: list[RunningOptimizationResult | None] = []
            for index in range(len(self.speeds)):
                result = self.solve(np.array(key), index, self.options)
                results.append(result if result.max_violation <= self.options.tol_con else None)
                if results[-1] is None:
                    results += [None] * (len(self.speeds) - index - 1)
                    break
            self.solved[key] = results
        results = self.solved[key]
        if any(r is None for r in results):
            return float("inf")
        return float(np.mean([r.cost_of_transport for r in results if r is not None]))


def optimize_running_springs(
    base: GaitEvaluator,
    topology: Topology,
    speeds: Sequence[float],
    beta0: np.ndarray | None = None,
    options: RunningOptions | None = None,
    mesh: float = 0.0625,
    tol_mesh: float = 1e-3,
    starts: dict[float, np.ndarray] | None = None,
    progress: Callable[[str], None] | None = None,
) -> RunningSpringResult:
    """Pattern search of ``topology``'s parameters over the mean running c_T.

    Args:
        base: Robot and settings without springs (the couplings come from ``topology``).
        topology: The couplings (stiffnesses scaled to the robot:
            :func:`optim.spring_topologies.robot_topology`).
        speeds: Running speeds of the mean [m/s], ascending.
        beta0: Start parameters (default: the topology's lower bounds, springs off).
        options: The running solves' settings.
        mesh, tol_mesh: Initial and final mesh of the search (scaled units).
        starts: Per speed, the variables of a running gait at ``beta0`` to start from
            (e.g. the gaits without spring); otherwise the walking guess.
        progress: Called with a status line after each poll.
    """
    options = options or RunningOptions()
    began = time.perf_counter()
    beta0 = topology.lower.copy() if beta0 is None else np.asarray(beta0, dtype=float)
    solves = _Solves(base, topology, speeds, options)
    if starts:
        key = tuple(float(b) for b in beta0)
        seeded = [optimize_running(solves.evaluator(beta0), v, starts.get(v), solves.options)
                  for v in solves.speeds]  # fmt: skip
        solves.inner_solves += len(seeded)
        solves.solved[key] = [r if r.max_violation <= options.tol_con else None for r in seeded]

    def report(x: np.ndarray, value: float, size: float) -> None:
        if progress is not None:
            progress(f"{topology.name}: center {np.round(x, 3).tolist()} mean c_T {value:.5f} "
                     f"mesh {size:.3g}, {solves.inner_solves} running solves")  # fmt: skip

    search = pattern_search(
        lambda points: [solves.mean(p) for p in points],
        beta0, topology.lower, topology.upper, mesh=mesh, tol_mesh=tol_mesh, callback=report,
        slope=solves.slope, min_decrease=MIN_DECREASE, prune_mesh=PRUNE_MESH, prune_ascent=True,
    )  # fmt: skip
    best = search.x
    gaits, failed = [], ""
    for index, speed in enumerate(solves.speeds):
        result = solves.solve(best, index, options)  # with the full-order verification
        gaits.append(result)
        if not result.success and not failed:
            failed = f"{speed:g} m/s: {result.message}"
    costs = [g.cost_of_transport for g in gaits]
    return RunningSpringResult(
        success=bool(not failed and search.success),
        message=failed or search.message,
        beta=dict(zip(topology.parameters, best.tolist(), strict=True)),
        mean_cost_of_transport=float(np.mean(costs)),
        gaits=tuple(gaits),
        evaluations=search.evaluations,
        inner_solves=solves.inner_solves,
        history=search.history,
        wall_time=time.perf_counter() - began,
    )
