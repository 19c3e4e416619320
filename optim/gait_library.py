"""Gait libraries: optimal gaits over a grid of speeds and ground slopes, in one file.

A controller on hardware does not optimize online: it interpolates a library of gaits
solved ahead (C-FROST built 1,331 Cassie gaits this way). :func:`build_library` solves
the optimal gait of every (speed, slope) of a grid for one robot, topology and spring
values, by continuation with warm starts:

1. the level-ground gait at the middle speed, from the built-in guess;
2. the middle speed's slopes outward from it, each warm from its neighbour (two chains);
3. at every slope the speeds outward from the middle speed (two chains per slope, run side
   by side on the executor): along the speed, the direction a controller moves in, each
   gait is its neighbour's continuation.

A point whose solve fails is solved again from the built-in guess; the chain goes on from
the last verified gait. Every gait is verified by re-evaluation with every constraint row
(the optimizer's ``success``); the gaits of every ``simulate_every``-th speed (and the
last) at every slope are also simulated for ``simulate_steps`` full-order steps on
Pinocchio.

:class:`GaitLibrary` holds the grid (free Bezier coefficients and theta- of every gait,
their metrics and Floquet multipliers), writes and reads one versioned JSON file, and
returns the gait at any (speed, slope) inside the grid by bilinear interpolation of its
cell's four gaits' free parameters (completed by impact invariance, so an interpolated
gait is a valid HZD gait); :meth:`GaitLibrary.check_midpoints` re-evaluates the
interpolated gaits at the cells' centres and reports the largest constraint violation.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hzdwalk.hzd import GaitEvaluation, GaitParameters
from hzdwalk.hzd.gait_file import write_json_atomic
from hzdwalk.hzd.gait_parameters import from_free_vector
from hzdwalk.optim.exceptions import ConfigError, UnreachableSpeedError
from hzdwalk.optim.executors import InlineExecutor, as_completed
from hzdwalk.optim.inner_solve import InnerResult, InnerTask, solve_inner, verify_inner
from hzdwalk.optim.run_settings import RunSettings, cached_biped
from hzdwalk.optim.spring_topologies import get_topology

#: What a library file says it is, and the version of its layout.
LIBRARY_FORMAT = "hzdwalk-gait-library"
LIBRARY_VERSION = 1
#: The metrics kept of every gait (of :class:`optim.inner_solve.InnerResult`).
LIBRARY_METRICS = (
    "cost_of_transport",
    "floquet_multiplier",
    "step_length",
    "step_time",
    "max_abs_torque",
    "max_scaled_violation",
)


@dataclass(frozen=True)
class LibraryChain:
    """Points solved one after the other, each warm from the last verified gait (picklable).

    Attributes:
        settings: Robot, physics (level) and optimizer settings.
        topology: Topology name; beta: its spring values.
        points: ``(speed index, slope index, speed [m/s], slope [rad])`` in order.
        warm_start: The gait the first point starts from (None: the built-in guess).
        simulate_steps: Full-order steps simulated of a verified gait (0: none).
        simulate: Per point, whether its gait is simulated.
    """

    settings: RunSettings
    topology: str
    beta: tuple[float, ...]
    points: tuple[tuple[int, int, float, float], ...]
    warm_start: tuple[tuple[tuple[float, ...], ...], float, float] | None
    simulate_steps: int = 0
    simulate: tuple[bool, ...] = ()


@dataclass(frozen=True)
class LibraryPoint:
    """The outcome of one grid point (picklable)."""

    index: tuple[int, int]
    result: InnerResult
    simulated: bool | None  # None: not simulated


def solve_chain(chain: LibraryChain) -> list[LibraryPoint]:
    """Solve a chain's points in order (what a worker runs)."""
    out, warm = [], chain.warm_start
    simulate = chain.simulate or (True,) * len(chain.points)
    for (i, j, speed, slope), simulated_here in zip(chain.points, simulate, strict=True):
        settings = chain.settings.with_values(slope=float(slope))
        task = InnerTask(settings, chain.topology, chain.beta, float(speed), warm, "library")
        result = solve_inner(task)
        if not result.success and warm is not None:  # again from the built-in guess
            result = solve_inner(InnerTask(settings, chain.topology, chain.beta, float(speed)))
        simulated = None
        if result.success:
            warm = result.warm_start()
            if chain.simulate_steps and simulated_here:
                record = verify_inner(settings, chain.topology, result, chain.simulate_steps)
                simulated = bool(record["simulation"].get("success"))
        out.append(LibraryPoint((i, j), result, simulated))
    return out


@dataclass(frozen=True)
class GaitLibrary:
    """Optimal gaits on a grid of speeds x slopes.

    Attributes:
        robot: Robot name or URDF path.
        settings: :meth:`optim.run_settings.RunSettings.to_dict` of the level ground.
        topology: Spring topology; beta: its values by name.
        speeds: Grid speeds [m/s], increasing, shape (S,).
        slopes: Grid slopes [rad] (uphill > 0), increasing, shape (L,).
        free: Free gait parameters ``[alpha_2..alpha_n (row-major), theta-]`` [rad] of
            every gait, shape (S, L, n); NaN where no gait was verified.
        success: Verified by re-evaluation, shape (S, L).
        simulated: Full-order simulation: 1 passed, 0 failed, -1 not run, shape (S, L).
        metrics: Name -> shape (S, L) (:data:`LIBRARY_METRICS`).
        wall_time: Seconds the build took.
    """

    robot: str
    settings: dict[str, Any]
    topology: str
    beta: dict[str, float]
    speeds: np.ndarray
    slopes: np.ndarray
    free: np.ndarray = field(repr=False)
    success: np.ndarray = field(repr=False)
    simulated: np.ndarray = field(repr=False)
    metrics: dict[str, np.ndarray] = field(repr=False)
    wall_time: float = 0.0

    @property
    def run_settings(self) -> RunSettings:
        return RunSettings.from_dict(self.settings)

    def _locate(self, values: np.ndarray, value: float, name: str) -> tuple[int, float]:
        """The cell ``[k, k + 1]`` of ``values`` holding ``value`` and the weight of k+1."""
        if len(values) == 1:
            if value != values[0]:
                raise ConfigError(name, value, f"{values[0]:g} (the grid's only value)")
            return 0, 0.0
        if not values[0] <= value <= values[-1]:
            raise ConfigError(name, value, f"within the grid, {values[0]:g}..{values[-1]:g}")
        k = min(int(np.searchsorted(values, value, side="right")) - 1, len(values) - 2)
        return k, float((value - values[k]) / (values[k + 1] - values[k]))

    def gait(self, speed: float, slope: float = 0.0) -> GaitParameters:
        """The gait at (speed [m/s], slope [rad]) inside the grid: bilinear interpolation of
        its cell's free parameters, completed by impact invariance.

        Raises:
            ConfigError: The point lies outside the grid, or a gait of its cell is missing.
        """
        i, a = self._locate(self.speeds, float(speed), "speed")
        j, b = self._locate(self.slopes, float(slope), "slope")
        corners = [(i, j, (1 - a) * (1 - b)), (i + 1, j, a * (1 - b))]
        corners += [(i, j + 1, (1 - a) * b), (i + 1, j + 1, a * b)]
        vector = np.zeros(self.free.shape[-1])
        for p, q, weight in corners:
            if weight == 0.0:
                continue
            if not self.success[p, q]:
                raise ConfigError(
                    "gait", (float(speed), float(slope)),
                    f"a point whose cell has verified gaits (none at {self.speeds[p]:g} m/s, "
                    f"{self.slopes[q]:g} rad)",
                )  # fmt: skip
            vector += weight * self.free[p, q]
        return from_free_vector(cached_biped(self.robot), vector, self.run_settings.degree)

    def evaluate(self, speed: float, slope: float = 0.0) -> GaitEvaluation:
        """The interpolated gait at (speed, slope) re-evaluated with every row on that
        slope (its speed row against ``speed``)."""
        return self._evaluator(float(slope)).evaluate(self.gait(speed, slope), float(speed))

    def _evaluator(self, slope: float) -> Any:
        """The evaluator of this library's robot and springs on ``slope`` (kept)."""
        kept = self.__dict__.setdefault("_evaluators", {})
        if slope not in kept:
            settings = self.run_settings.with_values(slope=slope)
            couplings = get_topology(self.topology).couplings(
                np.array(list(self.beta.values()), dtype=float), settings.trunk_leg_sides
            )
            kept[slope] = settings.evaluator(couplings)
        return kept[slope]

    def check_midpoints(self) -> dict[str, Any]:
        """Re-evaluate the interpolated gait at the centre of every cell whose gaits are
        verified: the largest scaled violation of the rows other than the speed's, the
        largest relative speed error (an interpolated gait walks at about, not exactly,
        the centre's speed), their points, and how many centres hold every other row within
        the constraints' tolerance."""
        Point = tuple[float, float] | None
        worst: tuple[float, Point] = (0.0, None)
        speed_error: tuple[float, Point] = (0.0, None)
        checked = within = 0
        for i in range(max(len(self.speeds) - 1, 1)):
            for j in range(max(len(self.slopes) - 1, 1)):
                ii, jj = min(i + 1, len(self.speeds) - 1), min(j + 1, len(self.slopes) - 1)
                if not self.success[i : ii + 1, j : jj + 1].all():
                    continue
                speed = 0.5 * (self.speeds[i] + self.speeds[ii])
                slope = 0.5 * (self.slopes[j] + self.slopes[jj])
                evaluation = self.evaluate(speed, slope)
                rows = evaluation.violations(0.0)
                rows.pop("speed", None)
                other = max(rows.values(), default=0.0)
                error = abs(evaluation.speed - speed) / speed
                checked += 1
                within += other <= evaluation.tolerance
                if other >= worst[0]:
                    worst = (float(other), (float(speed), float(slope)))
                if error >= speed_error[0]:
                    speed_error = (float(error), (float(speed), float(slope)))
        return {
            "checked": checked,
            "within_tolerance": within,
            "max_violation": worst[0],
            "max_violation_at": worst[1],
            "max_relative_speed_error": speed_error[0],
            "max_relative_speed_error_at": speed_error[1],
        }

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (:data:`LIBRARY_FORMAT`, :data:`LIBRARY_VERSION`)."""

        def listed(array: np.ndarray) -> Any:
            return (
                [listed(a) for a in array]
                if array.ndim > 1
                else [float(v) if np.isfinite(v) else None for v in array]
            )

        return {
            "format": LIBRARY_FORMAT,
            "version": LIBRARY_VERSION,
            "robot": self.robot,
            "settings": self.settings,
            "topology": self.topology,
            "beta": self.beta,
            "speeds": self.speeds.tolist(),
            "slopes": self.slopes.tolist(),
            "free": listed(self.free),
            "success": self.success.tolist(),
            "simulated": self.simulated.tolist(),
            "metrics": {k: listed(v) for k, v in self.metrics.items()},
            "wall_time": self.wall_time,
        }

    def save(self, path: str | Path) -> Path:
        """Write the library file (atomically)."""
        return write_json_atomic(path, self.to_dict())

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> GaitLibrary:
        """Inverse of :meth:`to_dict`.

        Raises:
            ConfigError: Not a library file, or of a newer version.
        """
        if not isinstance(data, dict) or data.get("format") != LIBRARY_FORMAT:
            raise ConfigError("library", "this file", f"a {LIBRARY_FORMAT} file")
        if data.get("version") != LIBRARY_VERSION:
            raise ConfigError("library version", data.get("version"), f"{LIBRARY_VERSION}")

        def array(value: Any) -> np.ndarray:
            return np.array(value, dtype=float)  # None -> nan

        return cls(
            robot=data["robot"],
            settings=data["settings"],
            topology=data["topology"],
            beta={k: float(v) for k, v in data["beta"].items()},
            speeds=array(data["speeds"]),
            slopes=array(data["slopes"]),
            free=array(data["free"]),
            success=np.array(data["success"], dtype=bool),
            simulated=np.array(data["simulated"], dtype=int),
            metrics={k: array(v) for k, v in data["metrics"].items()},
            wall_time=float(data.get("wall_time", 0.0)),
        )

    @classmethod
    def load(cls, path: str | Path) -> GaitLibrary:
        """Read a library file."""
        import json

        return cls.from_dict(json.loads(Path(path).read_text()))


def _chains(
    n_speeds: int, n_slopes: int, level: int, centre: int
) -> tuple[list[list[tuple[int, int]]], list[list[tuple[int, int]]]]:
    """Grid indices in the order of the continuation: first the middle speed's two chains
    of slopes outward from level ground, then at every slope the two chains of speeds
    outward from the middle speed (along the speed, the direction a controller moves in,
    each gait is its neighbour's continuation)."""
    column = [[(centre, j) for j in range(level + 1, n_slopes)]]
    column.append([(centre, j) for j in range(level - 1, -1, -1)])
    rows = []
    for j in range(n_slopes):
        rows.append([(i, j) for i in range(centre + 1, n_speeds)])
        rows.append([(i, j) for i in range(centre - 1, -1, -1)])
    return [c for c in column if c], [r for r in rows if r]


def build_library(
    settings: RunSettings,
    topology: str,
    beta: Sequence[float],
    speeds: Sequence[float],
    slopes: Sequence[float],
    executor: Any = None,
    simulate_steps: int = 1,
    simulate_every: int = 10,
    progress: Callable[[str], None] | None = None,
) -> GaitLibrary:
    """Solve the optimal gait of every (speed, slope) of a grid (module docstring).

    Args:
        settings: Robot and optimizer settings (their slope is replaced by the grid's).
        topology: Spring topology name; beta: its parameter values.
        speeds: Grid speeds [m/s], increasing; slopes: grid slopes [rad], increasing.
        executor: Where the chains run (default inline).
        simulate_steps: Full-order steps simulated of a verified gait (0: none).
        simulate_every: Simulate the gaits of every this-many-th speed (and the last) at
            every slope (a step of RABBIT's full-order simulation takes about 0.15 s,
            five solves of the grid; every gait is verified by re-evaluation anyway).
        progress: Called with a status line after each chain.
    """
    start = time.perf_counter()
    speeds_a, slopes_a = np.asarray(speeds, dtype=float), np.asarray(slopes, dtype=float)
    for name, values in (("speeds", speeds_a), ("slopes", slopes_a)):
        if values.ndim != 1 or not len(values) or np.any(np.diff(values) <= 0):
            raise ConfigError(name, values.tolist(), "an increasing list of numbers")
    if not speeds_a[0] > 0:
        raise ConfigError("speeds", speeds_a.tolist(), "speeds > 0 m/s")
    if not (isinstance(simulate_every, int) and simulate_every >= 1):
        raise ConfigError("simulate_every", simulate_every, "an integer >= 1")
    for slope in slopes_a:  # each slope's settings, checked before any solve
        settings.with_values(slope=float(slope))
    level_ground = settings.evaluator()
    if not speeds_a[-1] < level_ground.walking_speed_limit:
        raise UnreachableSpeedError(
            float(speeds_a[-1]), level_ground.walking_speed_limit, level_ground.leg_length
        )
    topo = get_topology(topology)
    beta_t = tuple(float(b) for b in topo.validate(np.asarray(beta, dtype=float)))
    executor = executor or InlineExecutor()
    level = int(np.argmin(np.abs(slopes_a)))
    centre = len(speeds_a) // 2
    S, L = len(speeds_a), len(slopes_a)
    results: dict[tuple[int, int], LibraryPoint] = {}

    def chain(indices: list[tuple[int, int]], warm: Any) -> LibraryChain:
        points = tuple((i, j, float(speeds_a[i]), float(slopes_a[j])) for i, j in indices)
        simulate = tuple(i % simulate_every == 0 or i == S - 1 for i, _ in indices)
        return LibraryChain(settings, topology, beta_t, points, warm, simulate_steps, simulate)

    def run(chains: list[LibraryChain]) -> None:
        futures = [executor.submit(solve_chain, c) for c in chains]
        for future in as_completed(futures, executor=executor):
            for point in future.result():
                results[point.index] = point
            if progress is not None:
                done = sum(p.result.success for p in results.values())
                progress(f"library: {len(results)} of {S * L} gaits solved, {done} verified")

    def warm_of(index: tuple[int, int]) -> Any:
        point = results.get(index)
        return point.result.warm_start() if point and point.result.success else None

    run([chain([(centre, level)], None)])
    column, rows = _chains(S, L, level, centre)
    run([chain(c, warm_of((centre, level))) for c in column])
    run([chain(r, warm_of((centre, r[0][1]))) for r in rows])
    n_free = cached_biped(settings.robot).description.n_actuated * (settings.degree - 1) + 1
    free = np.full((S, L, n_free), np.nan)
    success = np.zeros((S, L), dtype=bool)
    simulated = np.full((S, L), -1, dtype=int)
    metrics = {k: np.full((S, L), np.nan) for k in LIBRARY_METRICS}
    for (i, j), point in results.items():
        r = point.result
        if r.success:
            free[i, j] = r.params().free_vector()
            success[i, j] = True
            for k in LIBRARY_METRICS:
                metrics[k][i, j] = float(r.metrics.get(k, np.nan))
        if point.simulated is not None:
            simulated[i, j] = int(point.simulated)
    return GaitLibrary(
        robot=settings.robot,
        settings=settings.with_values(slope=0.0).to_dict(),
        topology=topology,
        beta=dict(zip(topo.parameters, beta_t, strict=True)),
        speeds=speeds_a,
        slopes=slopes_a,
        free=free,
        success=success,
        simulated=simulated,
        metrics=metrics,
        wall_time=time.perf_counter() - start,
    )
