"""Distributed faults: a Dask worker killed mid-sweep loses and duplicates nothing."""

from __future__ import annotations

import json
import os
import signal
from collections import Counter

import numpy as np
import pytest

from hzdwalk.optim.checkpoint import Checkpoint
from hzdwalk.optim.executors import make_executor
from hzdwalk.optim.gait_optimizer import OptimizerOptions
from hzdwalk.optim.run_settings import RunSettings
from hzdwalk.optim.spring_optimizer import optimize_springs
from hzdwalk.optim.spring_topologies import get_topology

FAST = RunSettings(n_theta=101, optimizer=OptimizerOptions(max_iterations=80))
SPEEDS = (0.8, 1.2)
SEARCH = {"tol_mesh": 0.03, "mesh": 0.1}


def _keys(path) -> Counter[str]:
    lines = path.read_text().splitlines()[1:]
    return Counter(json.loads(line)["key"] for line in lines)


def test_worker_killed_mid_sweep(tmp_path):
    distributed = pytest.importorskip("distributed")
    topology = get_topology("lin-ll")
    start = np.array([600.0])
    reference_path = tmp_path / "inline.jsonl"
    reference = optimize_springs(
        topology,
        FAST,
        SPEEDS,
        start,
        checkpoint=Checkpoint(reference_path, {}),
        **SEARCH,
        search="pattern",
    )
    path = tmp_path / "dask.jsonl"
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        make_executor(scheduler=cluster.scheduler_address) as client,
    ):
        pids = client.run(os.getpid)
        killed: list[int] = []

        done = [0]

        def kill_one_worker(line: str) -> None:
            if " done " not in line:
                return
            done[0] += 1
            if done[0] >= 3 and not killed:  # from the third finished solve on, the first
                # moment a solve is in flight (on a loaded machine the queue may be empty)
                busy = [addr for addr, keys in client.processing().items() if keys]
                if busy:
                    os.kill(pids[busy[0]], signal.SIGKILL)  # a worker in mid-solve
                    killed.append(pids[busy[0]])

        result = optimize_springs(
            topology,
            FAST,
            SPEEDS,
            start,
            executor=client,
            checkpoint=Checkpoint(path, {}),
            progress=kill_one_worker,
            **SEARCH,
            search="pattern",
        )
        restarted = sorted(client.run(os.getpid).values())
    assert killed, "the worker was never killed"
    assert killed[0] not in restarted  # the nanny replaced it
    assert result.success, result.message
    assert result.beta == reference.beta
    assert result.mean_cost_of_transport == reference.mean_cost_of_transport
    assert result.history == reference.history
    assert _keys(path) == _keys(reference_path), "results lost or duplicated"
