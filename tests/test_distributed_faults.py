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


def test_a_killed_scheduler_ends_the_run_in_one_line(tmp_path):
    """kill -9 of the Dask scheduler mid-run: exit 2 with one line naming the scheduler and
    the resume (was a FuturesCancelledError traceback after a page of distributed's log),
    the finished solves checkpointed."""
    import socket
    import subprocess
    import sys
    import time
    from pathlib import Path

    pytest.importorskip("distributed")
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    dask = str(Path(sys.executable).with_name("dask"))
    address = f"tcp://127.0.0.1:{port}"
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    scheduler = subprocess.Popen(
        [dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"], **quiet
    )
    worker = subprocess.Popen(
        [dask, "worker", address, "--nworkers", "1", "--nthreads", "1", "--no-dashboard"], **quiet
    )
    out = tmp_path / "out"
    try:
        run = subprocess.Popen(
            [sys.executable, "-m", "hzdwalk.biped", "springs", "--topology", "lin-ll",
             "--beta", "k_ll=600", "--speeds", "0.8", "1.2", "--search", "pattern",
             "--mesh", "0.1", "--tol-mesh", "0.001", "--no-verify", "--quiet",
             "--scheduler", address, "--out", str(out)],
            stderr=subprocess.PIPE, stdout=subprocess.DEVNULL,
        )  # fmt: skip
        checkpoint = out / "lin-ll.checkpoint.jsonl"
        deadline = time.monotonic() + 120
        while not checkpoint.is_file() or len(checkpoint.read_bytes().splitlines()) < 3:
            assert run.poll() is None and time.monotonic() < deadline, "no progress"
            time.sleep(0.05)
        scheduler.kill()
        _, err = run.communicate(timeout=90)
    finally:
        for process in (scheduler, worker):
            process.kill()
            process.wait(timeout=30)
    lines = err.decode().strip().splitlines()
    assert run.returncode == 2, lines
    assert len(lines) == 1 and "Traceback" not in err.decode(), lines
    assert lines[0].startswith(f"biped: error: the Dask scheduler {address} was lost")
    assert len(checkpoint.read_bytes().splitlines()) >= 3  # nothing finished is lost
