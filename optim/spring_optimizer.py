"""Structure optimization (Sec. 3.2): springs beta by pattern search over the mean c_T.

For each candidate beta the motion is optimized separately at every speed of the grid
(warm-started from the current best beta's gaits); the objective is the mean c_T (Eq. 81).
All inner solves of a poll run through an executor (inline, process pool, Dask) and each
finished one is checkpointed, so a killed run resumes without redoing work, and the result
does not depend on which executor ran it.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from hzdwalk.optim.checkpoint import Checkpoint
from hzdwalk.optim.exceptions import ConfigError, UnreachableSpeedError
from hzdwalk.optim.executors import InlineExecutor, as_completed
from hzdwalk.optim.global_search import (
    GlobalSearchOptions,
    global_search,
    unused_coupling_probes,
)
from hzdwalk.optim.inner_solve import InnerResult, InnerTask, solve_inner
from hzdwalk.optim.pattern_search import pattern_search
from hzdwalk.optim.run_settings import PAPER_SPEEDS, RunSettings
from hzdwalk.optim.spring_topologies import Topology, spring_vector

SpeedResults = dict[float, InnerResult]


@dataclass(frozen=True)
class SpringOptimizationResult:
    """Outcome of :func:`optimize_springs`.

    Attributes:
        topology: Topology name.
        beta: Best spring parameters (named).
        mean_cost_of_transport: Mean c_T over the speeds at beta (inf if any speed failed).
        gaits: The verified gait of each speed at beta.
        success: Pattern search converged and every speed has a verified gait.
        message: How it ended.
        history: Accepted centers ``(beta, mean c_T, mesh)``.
        inner_solves: Inner optimizations run (excluding those loaded from a checkpoint).
        resumed_solves: Inner results taken from a checkpoint.
        wall_time: Seconds.
    """

    topology: str
    beta: dict[str, float]
    mean_cost_of_transport: float
    gaits: SpeedResults = field(repr=False)
    success: bool
    message: str
    history: list[tuple[list[float], float, float]] = field(default_factory=list)
    inner_solves: int = 0
    resumed_solves: int = 0
    wall_time: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        finite = np.isfinite(self.mean_cost_of_transport)
        return {
            "topology": self.topology,
            "beta": self.beta,
            "mean_cost_of_transport": self.mean_cost_of_transport if finite else None,
            "success": self.success,
            "message": self.message,
            "history": [
                {"beta": b, "mean_cost_of_transport": v if np.isfinite(v) else None, "mesh": m}
                for b, v, m in self.history
            ],
            "inner_solves": self.inner_solves,
            "resumed_solves": self.resumed_solves,
            "wall_time": self.wall_time,
            "speeds": [self.gaits[v].to_dict() for v in sorted(self.gaits)],
        }


class SpeedGrid:
    """Solves the motion at every speed for batches of spring parameters.

    Args:
        topology: The spring topology.
        settings: Robot, physics and optimizer settings.
        speeds: Target speeds [m/s].
        executor: Where inner solves run (``submit`` returning futures).
        checkpoint: Store of finished solves.
        progress: Called with a one-line status after each finished solve.
        origin: Prefix of the origin of its solves (:attr:`optim.inner_solve.InnerTask.
            origin`): tells the solves of a grid with other settings (the global search's
            on the search grid) apart from the others in one checkpoint.
    """

    def __init__(
        self,
        topology: Topology,
        settings: RunSettings,
        speeds: Sequence[float],
        executor: Any = None,
        checkpoint: Checkpoint | None = None,
        progress: Callable[[str], None] | None = None,
        origin: str = "",
    ) -> None:
        self.topology = topology
        self.settings = settings
        self.speeds = tuple(float(v) for v in speeds)
        self.executor = executor or InlineExecutor()
        self.checkpoint = checkpoint or Checkpoint(None, {})
        self.progress = progress
        self.origin = origin
        self.solved = 0
        self.resumed = 0

    def like(
        self,
        settings: RunSettings | None = None,
        speeds: Sequence[float] | None = None,
        origin: str | None = None,
    ) -> SpeedGrid:
        """A grid with this one's topology, executor, checkpoint and progress, and these
        settings, speeds and origin (this one's where not given); its own counts."""
        return SpeedGrid(
            self.topology,
            self.settings if settings is None else settings,
            self.speeds if speeds is None else speeds,
            self.executor,
            self.checkpoint,
            self.progress,
            self.origin if origin is None else origin,
        )

    def _origin(self, what: str) -> str:
        """The origin of a solve of this grid (a continuation round's, a pool start's)."""
        return f"{self.origin}/{what}" if self.origin else what

    def run(self, tasks: Sequence[InnerTask]) -> dict[str, InnerResult]:
        """Results of tasks by key: from the checkpoint, or solved on the executor."""
        results: dict[str, InnerResult] = {}
        pending: dict[str, InnerTask] = {}
        for task in tasks:
            done = self.checkpoint.get(task.key)
            if done is not None:
                results[task.key] = done
                # an earlier run's solve; a solve repeated within this run is not "resumed"
                self.resumed += task.key in getattr(self.checkpoint, "loaded_keys", ())
            else:
                pending.setdefault(task.key, task)
        futures = {self.executor.submit(solve_inner, t): t for t in pending.values()}
        expect = getattr(self.progress, "expect", None)
        if expect is not None and futures:
            expect(len(futures))
        for future in as_completed(list(futures), executor=self.executor):
            result = future.result()
            self.checkpoint.add(result)
            results[result.key] = result
            self.solved += 1
            if self.progress is not None:
                self.progress(
                    f"{self.topology.name}: solve {self.solved} done "
                    f"(v = {result.speed:g} m/s, c_T = {result.cost_of_transport:.4f}, "
                    f"{'ok' if result.success else 'failed'})"
                )
        return results

    def solve(self, betas: Sequence[np.ndarray], warm: SpeedResults | None) -> list[SpeedResults]:
        """Inner results at every speed for each beta (checkpointed, in parallel)."""
        tasks = []
        name, origin = self.topology.name, self.origin
        for beta in betas:
            b = tuple(float(x) for x in beta)
            for v in self.speeds:
                start = warm[v].warm_start() if warm and v in warm and warm[v].success else None
                tasks.append(InnerTask(self.settings, name, b, v, start, origin))
        results = self.run(tasks)
        out = []
        for index in range(len(betas)):
            chunk = tasks[index * len(self.speeds) : (index + 1) * len(self.speeds)]
            out.append({t.speed: results[t.key] for t in chunk})
        return out

    def continue_over_speeds(self, beta: np.ndarray, gaits: SpeedResults) -> SpeedResults:
        """Re-solve each speed warm-started from its neighbours' gaits; keep what is better.

        Different speeds can settle in different local minima of the motion optimization
        (e.g. a trunk-leg end stop engaged above some speed only); continuation carries a
        better one over to the neighbours, one speed per round, until no speed improves by
        more than 0.1 % (the spread of repeated solves). All solves of a round run in
        parallel; a round starts only from the gaits the round before changed (a solve from
        an unchanged neighbour repeats one already done, and a gait only gets better).
        """
        speeds = sorted(gaits)
        gaits = dict(gaits)
        b = tuple(float(x) for x in beta)
        changed = set(speeds)
        for round_index in range(len(speeds) - 1):
            tasks = []
            for i, v in enumerate(speeds):
                for j in (i - 1, i + 1):
                    if 0 <= j < len(speeds) and speeds[j] in changed and gaits[speeds[j]].success:
                        origin = self._origin(f"r{round_index}:{speeds[j]:g}")
                        start = gaits[speeds[j]].warm_start()
                        tasks.append(
                            InnerTask(self.settings, self.topology.name, b, v, start, origin)
                        )
            changed = self._keep_better(gaits, tasks)
            if not changed:
                break
        return gaits

    def _keep_better(self, gaits: SpeedResults, tasks: Sequence[InnerTask]) -> set[float]:
        """Solve ``tasks`` and put each result into ``gaits`` where it is better than the
        gait there by more than 0.1 % (the spread of repeated solves), or where that gait
        failed; the speeds whose gait changed."""
        results = self.run(tasks)
        changed = set()
        for task in tasks:
            candidate, current = results[task.key], gaits[task.speed]
            better = candidate.cost_of_transport < current.cost_of_transport * (1 - 1e-3)
            if candidate.success and (better or not current.success):
                gaits[task.speed] = candidate
                changed.add(task.speed)
        return changed

    def restart_from_pool(
        self, beta: np.ndarray, gaits: SpeedResults, pool: Sequence[SpeedResults], count: int = 3
    ) -> SpeedResults:
        """Re-solve each speed from the best motions other betas found there; keep what is
        better (by more than 0.1 %, as :meth:`continue_over_speeds`).

        The motion optimization has several local minima per speed; a search visits many
        betas, and a motion found at one is a start at another. Per speed the ``count``
        lowest-c_T gaits of ``pool`` (other than the current one) are the starts.
        """
        gaits = dict(gaits)
        b = tuple(float(x) for x in beta)
        tasks = []
        for v, current in gaits.items():
            seen = {current.alpha}
            candidates = sorted(
                (g[v] for g in pool if v in g and g[v].success), key=lambda r: r.cost_of_transport
            )
            for candidate in candidates:
                if len(seen) > count:
                    break
                if candidate.alpha not in seen:
                    seen.add(candidate.alpha)
                    origin = self._origin(f"pool{len(seen) - 1}")
                    start = candidate.warm_start()
                    tasks.append(InnerTask(self.settings, self.topology.name, b, v, start, origin))
        self._keep_better(gaits, tasks)
        return gaits

    def first_gaits(self, beta: np.ndarray) -> SpeedResults:
        """Gaits at the starting beta: built-in guesses, then neighbours for failed speeds."""
        gaits = self.solve([beta], None)[0]
        for _ in range(len(self.speeds)):
            failed = [v for v in self.speeds if not gaits[v].success]
            good = [v for v in self.speeds if gaits[v].success]
            if not failed or not good:
                break
            v = failed[0]
            nearest = min(good, key=lambda g: abs(g - v))
            task = InnerTask(
                self.settings,
                self.topology.name,
                tuple(float(b) for b in beta),
                v,
                gaits[nearest].warm_start(),
            )
            task = replace(task, origin=self.origin)
            retry = solve_inner(task)
            if retry.success:
                self.checkpoint.add(retry)
                gaits[v] = retry
            else:
                break
        return gaits


def with_give_up(settings: RunSettings, gaits: SpeedResults) -> RunSettings:
    """The settings of a search's solves after its start: a solve gives up (fails) above
    :data:`GIVE_UP_FACTOR` times the start's highest c_T over the speeds, unless the
    settings set a give-up cost of their own (hopeless springs cost the most time of a
    search otherwise: RABBIT's table spent a fifth of its solving on gaits above c_T 1)."""
    costs = [r.cost_of_transport for r in gaits.values() if r.success]
    if math.isfinite(settings.optimizer.give_up_cost) or not costs:
        return settings
    optimizer = replace(settings.optimizer, give_up_cost=GIVE_UP_FACTOR * max(costs))
    return replace(settings, optimizer=optimizer)


def mean_cost(gaits: SpeedResults) -> float:
    """Mean c_T over the speeds (Eq. 81); inf when any speed has no verified gait."""
    costs = [r.cost_of_transport if r.success else np.inf for r in gaits.values()]
    return float(np.mean(costs))


def mean_cost_and_gradient(gaits: SpeedResults) -> tuple[float, np.ndarray | None]:
    """Mean c_T and its exact derivative in beta (None when a speed failed)."""
    value = mean_cost(gaits)
    gradients = [r.beta_gradient for r in gaits.values()]
    if not np.isfinite(value) or any(len(g) == 0 for g in gradients):
        return value, None
    return value, np.mean(np.array(gradients, dtype=float), axis=0)


def walked_with(
    topology: Topology, settings: RunSettings, gaits: SpeedResults
) -> Callable[[list[np.ndarray]], list[float]]:
    """``betas -> mean c_T of these gaits walked with each beta's springs``.

    Springs change no constraint (only the torques), so gaits feasible at one beta are
    feasible at every beta, and this mean bounds the optimal mean c_T at beta from above:
    a screening that needs no inner solve.
    """
    solved = [g for g in gaits.values() if g.success]
    if not solved or len(solved) < len(gaits):
        return lambda betas: [np.inf] * len(betas)
    sides = settings.trunk_leg_sides
    program = settings.evaluator(topology.couplings(topology.start(), sides)).program()
    free = [g.params().free_vector() for g in solved]

    def bound(betas: list[np.ndarray]) -> list[float]:
        out = []
        for beta in betas:
            springs = spring_vector(topology.couplings(np.asarray(beta), sides))
            walking = program.with_springs(springs)
            out.append(float(np.mean([walking.values(x).cost_of_transport[0] for x in free])))
        return out

    return bound


#: Outer searches: global (space-filling starts + gradient polish, default) or the paper's
#: pattern search.
SEARCHES = ("global", "pattern")
#: The pattern search's sufficient decrease of the mean c_T (0: the paper's rule, any
#: decrease). In Table 3 most accepted polls gained less than 1e-6 (the noise of the inner
#: solves), together about 1e-5 per row; with it the table takes 20,000 solves, not 37,000,
#: every row within 0.25 % of the run without (docs/results.md).
MIN_DECREASE = 1e-6
#: The global search's pattern search skips, on meshes at or below this (scaled units),
#: the poll points the exact slope predicts no decrease above ``min_decrease`` for
#: (:func:`optim.pattern_search.pattern_search`).
PRUNE_MESH = 1.0 / 64
#: A search's solves give up above this many times the start's highest c_T
#: (:func:`with_give_up`).
GIVE_UP_FACTOR = 10.0
#: The global search screens its starts on every third speed of the grid.
SCREEN_EVERY = 3
#: Origin prefix of the global search's solves on the search grid.
SEARCH_GRID_ORIGIN = "coarse"
#: Constraint tolerance and ftol of the screening's solves (:func:`screening_settings`).
SCREENING_TOLERANCE = 1e-4


#: The screening solves every start on half of its speeds, then this fraction of them, the
#: best, on the other half (:class:`StagedScreening`).
SCREEN_PROMOTED = 0.25


class StagedScreening:
    """The global search's screening in two stages: every start on half of the screening
    speeds (every second, from the second: 1.0 and 2.2 m/s of 0.4, 1.0, 1.6, 2.2), then
    the best :data:`SCREEN_PROMOTED` of them on the others; a start not promoted has no
    mean (inf: failed stand-ins at the other speeds), so only promoted starts are chosen.

    In Table 3 (every row, the screening on all four speeds) the three best starts by the
    mean over the four were always among the best quarter by 1.0 and 2.2 m/s; the
    screening costs 5/8 of its solves.

    Args:
        first: The grid of the first stage's speeds.
        rest: The grid of the second's.
    """

    def __init__(self, first: SpeedGrid, rest: SpeedGrid) -> None:
        self.first, self.rest = first, rest

    @classmethod
    def on(cls, grid: SpeedGrid, speeds: Sequence[float]) -> StagedScreening:
        """The two stages of ``speeds`` with the settings, checkpoint and origin of
        ``grid`` (one stage, every start at every speed, for a single speed)."""
        speeds = tuple(speeds)
        first, rest = (speeds[1::2], speeds[::2]) if len(speeds) > 1 else (speeds, ())
        return cls(grid.like(speeds=first), grid.like(speeds=rest))

    @property
    def solved(self) -> int:
        """Solves run by both stages."""
        return self.first.solved + self.rest.solved

    @property
    def resumed(self) -> int:
        """Solves both stages took from a checkpoint."""
        return self.first.resumed + self.rest.resumed

    def __call__(
        self, betas: Sequence[np.ndarray], warm: SpeedResults | None
    ) -> list[SpeedResults]:
        """Gaits of each beta at every screening speed (promoted) or at the first stage's
        with failed stand-ins at the rest."""
        out = [dict(g) for g in self.first.solve(betas, warm)]
        count = math.ceil(len(out) * SCREEN_PROMOTED) if out else 0
        promoted = sorted(range(len(out)), key=lambda i: mean_cost(out[i]))[:count]
        more = self.rest.solve([betas[i] for i in promoted], warm)
        for i, gaits in zip(promoted, more, strict=True):
            out[i].update(gaits)
        for i in set(range(len(out))) - set(promoted):
            beta = tuple(float(b) for b in betas[i])
            for v in self.rest.speeds:
                out[i][v] = InnerResult("", False, v, beta, math.inf, (), 0.0, 0.0, {}, _BELOW)
        return out


_BELOW = "not promoted by the screening's first stage"


def screening_settings(settings: RunSettings) -> RunSettings:
    """The settings of the global search's screening solves: ``settings`` (the search
    grid's) with constraint tolerance and ftol :data:`SCREENING_TOLERANCE`. The screening
    only ranks starts, whose mean c_T differ by far more (nlin. t_l, 24 starts on the
    screening speeds, warm from the row's optimum: the same order, 23 % fewer SLSQP
    iterations than at 1e-5); its gaits serve nothing else."""
    options = settings.optimizer
    loose = replace(
        options,
        tol_con=max(options.tol_con, SCREENING_TOLERANCE),
        ftol=max(options.ftol, SCREENING_TOLERANCE),
    )
    return replace(settings, optimizer=loose)


def search_grid_settings(settings: RunSettings) -> RunSettings:
    """The settings of the global search's solves: on the optimizer's search grid
    (``search_n_theta`` samples) alone, without the polish on the full grid that costs
    half of a solve and more (the mean c_T of the two grids differ by their quadrature
    error, smooth in beta; the best beta's gaits are solved and verified on the full grid
    at the end)."""
    coarse = settings.optimizer.search_n_theta
    return settings.with_values(n_theta=coarse) if 0 < coarse < settings.n_theta else settings


def optimize_springs(
    topology: Topology,
    settings: RunSettings | None = None,
    speeds: Sequence[float] = PAPER_SPEEDS,
    beta0: np.ndarray | None = None,
    tol_mesh: float = 1e-5,
    mesh: float = 0.25,
    max_polls: int = 500,
    executor: Any = None,
    checkpoint: Checkpoint | None = None,
    progress: Callable[[str], None] | None = None,
    speed_continuation: bool = True,
    search: str = "global",
    global_options: GlobalSearchOptions | None = None,
    extra_starts: Sequence[np.ndarray] = (),
    min_decrease: float = MIN_DECREASE,
) -> SpringOptimizationResult:
    """Optimize the spring parameters of a topology for the mean c_T over speeds.

    Args:
        topology: Which springs (Table 3 row).
        settings: Robot, physics and optimizer settings.
        speeds: Speeds of the mean (default: 0.4, 0.6, ..., 2.2 m/s).
        beta0: Starting parameters (default: generic values of the topology).
        tol_mesh: Pattern search stops below this mesh (scaled units; Table 2: 1e-5).
        mesh: Initial mesh (scaled units, parameters scaled to [0, 1] over their bounds).
        max_polls: Limit on pattern-search polls.
        executor: Where inner solves run (default: inline).
        checkpoint: Store of finished solves (default: in memory).
        progress: Status callback.
        speed_continuation: Improve the gaits of the starting beta and of the best beta by
            continuation over neighbouring speeds (:meth:`SpeedGrid.continue_over_speeds`).
        search: ``"global"`` (:func:`optim.global_search.global_search`, then the pattern
            search from its best point) or ``"pattern"`` (the paper's pattern search from
            beta0 only).
        global_options: Starts, polishes and evaluation limit of the global search.
        extra_starts: Further starts the global search solves at every speed (Table 3:
            combinations of smaller rows' optima, :func:`optim.table3.combined_starts`).
        min_decrease: The pattern search moves only for a mean c_T lower by more than
            this (0: any decrease, the paper's rule).

    Returns:
        The best beta, its gaits and mean c_T; ``success`` only when every speed's gait
        was verified feasible.

    Raises:
        UnreachableSpeedError: A speed is at or above the robot's walking limit.
    """
    start = time.perf_counter()
    settings = settings or RunSettings()
    evaluator = settings.evaluator()
    for speed in speeds:
        if not speed < evaluator.walking_speed_limit:
            raise UnreachableSpeedError(speed, evaluator.walking_speed_limit, evaluator.leg_length)
    if search not in SEARCHES:
        raise ConfigError("search", search, f"one of {SEARCHES}", SEARCHES)
    final = SpeedGrid(topology, settings, speeds, executor, checkpoint, progress)
    # the global search runs on the search grid; the paper's pattern search on the full one
    on_search_grid = search_grid_settings(settings)
    coarse = search == "global" and on_search_grid != settings
    grid = final.like(on_search_grid, origin=SEARCH_GRID_ORIGIN) if coarse else final
    beta = topology.validate(topology.start() if beta0 is None else beta0)
    centers: dict[tuple[float, ...], SpeedResults] = {}

    def key(x: np.ndarray) -> tuple[float, ...]:
        return tuple(np.round(np.asarray(x, float), 9).tolist())

    first = grid.first_gaits(beta)
    if speed_continuation:
        first = grid.continue_over_speeds(beta, first)
    grid.settings = with_give_up(grid.settings, first)
    final.settings = with_give_up(settings, first)
    current: dict[str, Any] = {"gaits": first}
    centers[key(beta)] = current["gaits"]

    def objective(points: Sequence[np.ndarray]) -> list[float]:
        todo = [p for p in points if key(p) not in centers]
        if todo:
            for p, r in zip(todo, grid.solve(todo, current["gaits"]), strict=True):
                centers[key(p)] = r
        return [mean_cost(centers[key(p)]) for p in points]

    def accept(x: np.ndarray, value: float, step: float) -> None:
        if key(x) in centers:
            current["gaits"] = centers[key(x)]
        if progress is not None:
            progress(
                f"{topology.name}: center {np.round(x, 4).tolist()} mean c_T {value:.5f} "
                f"mesh {step:.2e}"
            )

    prefix = ""
    if len(beta) and search == "global":
        screening = tuple(sorted(speeds))[::SCREEN_EVERY]
        screen_grid = grid.like(screening_settings(grid.settings), origin="screen")
        screen = StagedScreening.on(screen_grid, screening)
        found, seen = global_search(
            topology, grid.solve, screen, mean_cost_and_gradient,
            grid.continue_over_speeds, beta, current["gaits"], global_options, progress,
            walked_with(topology, grid.settings, current["gaits"]),
            [topology.validate(np.asarray(b, float)) for b in extra_starts],
        )  # fmt: skip
        grid.solved += screen.solved
        grid.resumed += screen.resumed
        centers.update(seen)
        beta = found.beta
        current["gaits"] = centers[key(beta)]
        prefix = found.message + "; then "
        # a coupling unused at the start of the local search gives it no direction
        options = global_options or GlobalSearchOptions()
        weak = (
            _second_look(topology, beta, current["gaits"], objective)
            if options.weak_probes
            else None
        )
        if weak is not None:
            prefix += (
                f"a weak unused coupling ({mean_cost(current['gaits']):.5f} -> "
                f"{mean_cost(centers[key(weak)]):.5f}); then "
            )
            beta = weak
            current["gaits"] = centers[key(beta)]
    if len(beta):
        # the global search's local stage polls in the order of the exact slope of the
        # mean c_T at the center; the paper's search polls completely
        slope = None
        if search == "global":

            def slope(x: np.ndarray) -> np.ndarray | None:
                gaits = centers.get(key(x))
                return None if gaits is None else mean_cost_and_gradient(gaits)[1]

        pattern = pattern_search(
            objective, beta, topology.lower, topology.upper, mesh, tol_mesh, max_polls, accept,
            slope, min_decrease=min_decrease, prune_mesh=PRUNE_MESH if search == "global" else 0.0,
            prune_ascent=search == "global",
        )  # fmt: skip
        best, history, converged, message = (
            pattern.x,
            pattern.history,
            pattern.success,
            prefix + "pattern search: " + pattern.message,
        )
    else:
        best, converged, message = beta, True, "no spring parameters: speeds solved once"
        history = [([], mean_cost(current["gaits"]), 0.0)]
    gaits = centers[key(best)]
    if coarse:  # the best beta's gaits on the full grid, from the search grid's
        searched = mean_cost(gaits)
        gaits = final.solve([best], gaits)[0]
        message += (
            f"; searched on {grid.settings.n_theta} samples ({searched:.5f}), at the best beta "
            f"on {settings.n_theta}: {mean_cost(gaits):.5f}"
        )
    if speed_continuation:
        searched = mean_cost(gaits)
        if len(beta):  # the motions other betas found, then continuation over the speeds
            gaits = final.restart_from_pool(best, gaits, list(centers.values()))
        gaits = final.continue_over_speeds(best, gaits)
        if mean_cost(gaits) < searched:
            message += f"; motion pool and speed continuation at the best beta: {searched:.5f}"
            message += f" -> {mean_cost(gaits):.5f}"
    value = mean_cost(gaits)
    all_ok = all(r.success for r in gaits.values())
    if not all_ok:
        failed = [v for v, r in gaits.items() if not r.success]
        message += f"; no verified gait at {failed} m/s"
    return SpringOptimizationResult(
        topology=topology.name,
        beta=dict(zip(topology.parameters, np.asarray(best, float).tolist(), strict=True)),
        mean_cost_of_transport=value,
        gaits=gaits,
        success=bool(converged and all_ok),
        message=message,
        history=history,
        inner_solves=grid.solved + (final.solved if coarse else 0),
        resumed_solves=grid.resumed + (final.resumed if coarse else 0),
        wall_time=time.perf_counter() - start,
    )


def _second_look(
    topology: Topology,
    best: np.ndarray,
    gaits: SpeedResults,
    objective: Callable[[Sequence[np.ndarray]], list[float]],
) -> np.ndarray | None:
    """A start beside ``best`` (the global search's) with a coupling unused there switched
    on weakly (:func:`optim.global_search.unused_coupling_probes`, each solved at every
    speed warm from ``gaits``, best's), if one is better; else None."""
    probes = list(unused_coupling_probes(topology, best))
    if not probes:
        return None
    values = objective(probes)
    i = int(np.argmin(values))
    return probes[i] if values[i] < mean_cost(gaits) else None


class ProgressReporter:
    """Progress of long runs: a tqdm bar on a terminal, a status line every few seconds
    otherwise (a log), nothing when quiet.

    Call it with one status line per finished inner solve, or a line naming an accepted
    ``center`` (always shown). :meth:`expect` announces a batch of solves, so the bar and
    the log lines give a total and an estimated time to the batch's end.

    Args:
        description: What is counted (``"lin-ll: inner solves"``).
        quiet: Print nothing (the command's summary still prints).
        interval: Seconds between two log lines [s] (terminal: the bar updates itself).
    """

    def __init__(
        self, description: str = "inner solves", quiet: bool = False, interval: float = 10.0
    ) -> None:
        self.description = description
        self.quiet = quiet
        self.interval = interval
        self.done = 0
        self.expected = 0
        self._started = time.monotonic()
        self._printed = -math.inf
        self._bar = None
        if sys.stderr.isatty() and not quiet:
            from tqdm import tqdm

            self._bar = tqdm(desc=description, unit="solve", file=sys.stderr, total=0)

    def expect(self, count: int) -> None:
        """``count`` more solves are on their way (a poll, a screening, a round)."""
        self.expected += int(count)
        if self._bar is not None:
            self._bar.total = self.expected
            self._bar.refresh()

    def _eta(self) -> str:
        elapsed = time.monotonic() - self._started
        left = self.expected - self.done
        if self.done == 0 or left <= 0:
            return ""
        return f", about {left * elapsed / self.done:.0f} s to the end of this batch"

    def __call__(self, line: str) -> None:
        if self.quiet:
            return
        is_center = "center" in line
        if not is_center:
            self.done += 1
        if self._bar is not None:
            if is_center:
                self._bar.set_postfix_str(line.split(": ", 1)[-1])
            else:
                self._bar.update(1)
            return
        now = time.monotonic()
        if is_center or now - self._printed >= self.interval:
            self._printed = now
            total = f" of {self.expected}" if self.expected >= self.done else ""
            print(
                f"{self.description}: {self.done}{total} done in {now - self._started:.0f} s"
                f"{self._eta()}; {line}",
                file=sys.stderr,
                flush=True,
            )

    def close(self) -> None:
        """Finish the bar (if any)."""
        if self._bar is not None:
            self._bar.close()
