"""Benchmarks of the optimization layer (a script printing figures measured in one run).

* median time of one single-speed optimization from the built-in initial guess (no
  spring, the ten speeds 0.4 ... 2.2 m/s, inline in this process);
* the speed-up of 20 inner solves (both rows of the headline comparison) on a local Dask
  cluster with 2 workers over 1 worker;
* with ``--pattern-search``: the wall time of the lin. l_l pattern search on 2 workers.

Run: ``.venv/bin/python benchmarks/bench_optimization.py [--pattern-search]``. The Table 3
wall time is printed by ``biped table3`` itself.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from optim.executors import make_executor, single_thread
from optim.gait_optimizer import optimize_gait
from optim.run_settings import PAPER_SPEEDS, RunSettings
from optim.spring_optimizer import SpeedGrid, optimize_springs
from optim.spring_topologies import get_topology


def single_speed() -> None:
    evaluator = RunSettings().evaluator()
    times, iterations = [], []
    for v in PAPER_SPEEDS:
        start = time.perf_counter()
        result = optimize_gait(evaluator, v)
        times.append(time.perf_counter() - start)
        iterations.append(result.iterations)
        assert result.success, result.message
    print(
        f"single-speed optimization (built-in guess, 10 speeds): median "
        f"{statistics.median(times):.2f} s, min {min(times):.2f} s, max {max(times):.2f} s, "
        f"median {statistics.median(iterations):.0f} SLSQP iterations"
    )


def dask_speedup() -> None:
    from distributed import LocalCluster

    def run(workers: int) -> float:
        with (
            LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
            ) as cluster,
            make_executor(scheduler=cluster.scheduler_address) as client,
        ):
            client.run(single_thread)
            start = time.perf_counter()
            for name, beta in (("none", []), ("lin-ll", [928.0])):
                grid = SpeedGrid(get_topology(name), RunSettings(), PAPER_SPEEDS, client)
                grid.solve([np.array(beta)], None)
            return time.perf_counter() - start

    one, two = run(1), run(2)
    print(
        f"Dask local cluster, 20 inner solves: 1 worker {one:.1f} s, 2 workers {two:.1f} s, "
        f"speed-up {one / two:.2f}x"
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
    args = parser.parse_args()
    single_thread()
    single_speed()
    dask_speedup()
    if args.pattern_search:
        pattern_search_time()


if __name__ == "__main__":
    main()
