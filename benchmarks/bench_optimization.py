"""Benchmarks of the optimization layer (a script printing figures measured in one run).

* single-speed optimizations, median of 5 runs each, with exact derivatives (the default:
  search on 101 samples, polish and verify on 401) beside the finite-difference path
  searching on 401 samples (``derivatives="fd", search_n_theta=0``, the earlier method):
  bauer2015 at 1.3 m/s from the built-in guess and warm from the 1.2 m/s optimum, rabbit5
  at 0.8 m/s from the built-in guess and warm from the 0.75 m/s optimum;
* the median over the ten speeds 0.4 ... 2.2 m/s from the built-in guess;
* an inner solve end to end as a Table 3 worker runs it (``solve_inner`` of a task: the
  process's evaluator of the layout reused, the gait verified, the beta gradient): lin.
  l_l polls at k = 900 +- 0.5, 5, 50 N m/rad warm from the k = 900 gait, at each of the ten
  speeds;
* the speed-up of 20 inner solves on a local Dask cluster with 2 workers over 1 worker;
* with ``--pattern-search``: the wall time of the lin. l_l pattern search on 2 workers;
* with ``--dask-row``: the lin. l_l row on a local Dask cluster of 1 and of 2 workers.

Run: ``.venv/bin/python benchmarks/bench_optimization.py [--pattern-search]``. The Table 3
wall time is printed by ``biped table3`` itself.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np

from hzdwalk.optim.executors import make_executor, single_thread
from hzdwalk.optim.gait_optimizer import OptimizerOptions, optimize_gait
from hzdwalk.optim.run_settings import PAPER_SPEEDS, RunSettings
from hzdwalk.optim.spring_optimizer import SpeedGrid, optimize_springs
from hzdwalk.optim.spring_topologies import get_topology

EXACT = OptimizerOptions()
FINITE_DIFFERENCES = OptimizerOptions(derivatives="fd", search_n_theta=0)


def timed(function, repeats: int = 5):
    """(median wall time [s], last result)."""
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def single_speed(robot: str, speed: float, warm_speed: float) -> None:
    evaluator = RunSettings(robot=robot).evaluator()
    for label, options in (("exact", EXACT), ("fd", FINITE_DIFFERENCES)):
        optimize_gait(evaluator, speed, options=options)  # compile / warm caches
        cold, result = timed(lambda o=options: optimize_gait(evaluator, speed, options=o))
        assert result.success, result.message
        start = optimize_gait(evaluator, warm_speed, options=options)
        warm, again = timed(
            lambda o=options, s=start: optimize_gait(evaluator, speed, s.params, options=o)
        )
        assert again.success, again.message
        print(
            f"  {robot} {speed} m/s, {label:5s}: built-in guess {cold:6.3f} s "
            f"(c_T {result.cost_of_transport:.5f}, {result.iterations} it.), from the "
            f"{warm_speed} m/s gait {warm * 1e3:6.0f} ms (c_T {again.cost_of_transport:.5f})"
        )


def ten_speeds() -> None:
    evaluator = RunSettings().evaluator()
    for label, options in (("exact", EXACT), ("fd", FINITE_DIFFERENCES)):
        times, iterations = [], []
        for v in PAPER_SPEEDS:
            start = time.perf_counter()
            result = optimize_gait(evaluator, v, options=options)
            times.append(time.perf_counter() - start)
            iterations.append(result.iterations)
            assert result.success, result.message
        print(
            f"  ten speeds 0.4-2.2 m/s, {label:5s}: median {statistics.median(times):.3f} s, "
            f"min {min(times):.3f} s, max {max(times):.3f} s, "
            f"median {statistics.median(iterations):.0f} SLSQP iterations"
        )


def inner_solves() -> None:
    from hzdwalk.optim.inner_solve import InnerTask, solve_inner

    settings, times, failed = RunSettings(), [], 0
    for v in PAPER_SPEEDS:
        center = solve_inner(InnerTask(settings, "lin-ll", (900.0,), v))
        for step in (0.5, -0.5, 5.0, -5.0, 50.0, -50.0):
            task = InnerTask(settings, "lin-ll", (900.0 + step,), v, center.warm_start())
            start = time.perf_counter()
            failed += not solve_inner(task).success
            times.append(time.perf_counter() - start)
    print(
        f"inner solve end to end (solve_inner, warm, as a Table 3 worker; {len(times)} polls):"
        f" median {statistics.median(times) * 1e3:.1f} ms, mean "
        f"{statistics.mean(times) * 1e3:.1f} ms, {failed} failed"
    )


@contextmanager
def local_dask(workers: int) -> Iterator[Any]:
    """A client of a local Dask cluster of single-threaded worker processes."""
    from distributed import LocalCluster

    with (
        LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        make_executor(scheduler=cluster.scheduler_address) as client,
    ):
        client.run(single_thread)  # on every worker, once it is up
        yield client


def dask_speedup() -> None:
    def run(workers: int) -> float:
        with local_dask(workers) as client:
            start = time.perf_counter()
            for name, beta in (("none", []), ("lin-ll", [928.0])):
                grid = SpeedGrid(get_topology(name), RunSettings(), PAPER_SPEEDS, client)
                grid.solve([np.array(beta)], None)
            return time.perf_counter() - start

    run(1)  # workers load the compiled kernel once
    one, two = run(1), run(2)
    print(
        f"Dask local cluster, 20 inner solves: 1 worker {one:.1f} s, 2 workers {two:.1f} s, "
        f"speed-up {one / two:.2f}x"
    )


def dask_row() -> None:
    """The lin. l_l row (global search, speed continuation) on 1 and on 2 Dask workers."""

    def run(workers: int) -> tuple[float, float]:
        with local_dask(workers) as client:
            start = time.perf_counter()
            result = optimize_springs(get_topology("lin-ll"), RunSettings(), executor=client)
            return time.perf_counter() - start, result.mean_cost_of_transport

    (one, c_one), (two, c_two) = run(1), run(2)
    print(
        f"Dask local cluster, lin. l_l row: 1 worker {one:.0f} s, 2 workers {two:.0f} s, "
        f"speed-up {one / two:.2f}x (efficiency {one / two / 2:.0%}); mean c_T "
        f"{c_one:.5f} / {c_two:.5f}"
    )


def pattern_search_time() -> None:
    start = time.perf_counter()
    with make_executor(workers=2) as executor:
        result = optimize_springs(get_topology("lin-ll"), RunSettings(), executor=executor)
    print(
        f"lin. l_l pattern search (2 workers): {time.perf_counter() - start:.0f} s, "
        f"{result.inner_solves} inner solves, k_ll = {result.beta['k_ll']:.1f} N m/rad, "
        f"mean c_T = {result.mean_cost_of_transport:.5f}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pattern-search", action="store_true", help="also time lin. l_l")
    parser.add_argument(
        "--dask-row", action="store_true", help="time the lin. l_l row on 1 and 2 Dask workers"
    )
    args = parser.parse_args()
    single_thread()
    print("single-speed optimization (median of 5 runs; exact: 101-sample search + polish)")
    single_speed("bauer2015", 1.3, 1.2)
    single_speed("rabbit5", 0.8, 0.75)
    ten_speeds()
    inner_solves()
    dask_speedup()
    if args.pattern_search:
        pattern_search_time()
    if args.dask_row:
        dask_row()


if __name__ == "__main__":
    main()
