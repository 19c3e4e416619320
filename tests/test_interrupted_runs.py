"""Interrupted runs: SIGKILL at random moments and Ctrl-C, then --resume.

A small ``biped springs`` run (two speeds, coarse mesh) runs once uninterrupted; a second
copy is killed with SIGKILL five times at seeded random moments, each after some progress,
and resumed; the final result must equal the uninterrupted one and the checkpoint must hold
every finished inner solve exactly as often as the uninterrupted run computed it.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

CONFIG = """
topology = "lin-ll"
speeds = [0.8, 1.2]
n_theta = 101
tol_mesh = 0.01
mesh = 0.1
search = "pattern"
workers = {workers}
[beta]
k_ll = 600.0
[optimizer]
max_iterations = 80
"""


def _command(tmp_path: Path, out: Path, workers: int = 1) -> list[str]:
    config = tmp_path / f"run_{workers}.toml"
    config.write_text(CONFIG.format(workers=workers))
    run = ["--config", str(config), "--out", str(out), "--no-verify", "--resume"]
    return [sys.executable, "-m", "hzdwalk.biped", "springs", *run]


def _foreground_signals() -> None:
    """In the child: Ctrl-C as for a foreground job (a shell starts background jobs, and so
    possibly this test run, with SIGINT ignored, which the child would inherit)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(command: list[str]) -> subprocess.Popen[bytes]:
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.Popen(
        command,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        env=env,
        start_new_session=True,
        preexec_fn=_foreground_signals,
    )


def _finished_solves(out: Path) -> list[str]:
    path = out / "lin-ll.checkpoint.jsonl"
    if not path.is_file():
        return []
    lines = path.read_bytes().split(b"\n")[1:]
    keys = []
    for line in lines:
        with contextlib.suppress(json.JSONDecodeError, KeyError):  # a line cut by the kill
            keys.append(json.loads(line)["key"])
    return keys


def _wait_for_solves(process: subprocess.Popen[bytes], out: Path, count: int) -> None:
    """Until the run has checkpointed ``count`` solves (failing if it stops or stalls)."""
    deadline = time.monotonic() + 120
    while len(_finished_solves(out)) < count:
        assert process.poll() is None and time.monotonic() < deadline, "no progress"
        time.sleep(0.02)


def _result(out: Path) -> dict:
    data = json.loads((out / "springs_lin-ll.json").read_text())
    return {k: data[k] for k in ("beta", "mean_cost_of_transport", "history", "success")}


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    tmp_path = tmp_path_factory.mktemp("reference")
    out = tmp_path / "out"
    subprocess.run(_command(tmp_path, out), check=True, capture_output=True, timeout=300)
    return _result(out), Counter(_finished_solves(out))


def test_sigkill_at_random_moments_then_resume(tmp_path, reference):
    expected, solves = reference
    out = tmp_path / "out"
    command = _command(tmp_path, out)
    rng = np.random.default_rng(20261214)
    kills = 0
    for _ in range(20):  # five kills, each after at least one new finished solve
        before = len(_finished_solves(out))
        process = _start(command)
        deadline = time.monotonic() + 120
        while len(_finished_solves(out)) <= before and process.poll() is None:
            assert time.monotonic() < deadline, "no progress"
            time.sleep(0.02)
        time.sleep(rng.uniform(0.0, 0.1))  # somewhere within the next solves
        if process.poll() is not None:
            break  # finished before this kill
        os.killpg(process.pid, signal.SIGKILL)
        process.wait(timeout=10)
        kills += 1
        if kills == 5:
            break
    assert kills == 5, f"only {kills} kill points before the run finished"
    finished = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert finished.returncode == 0, finished.stderr
    assert _result(out) == expected, "resumed result differs from the uninterrupted run"
    redone = Counter(_finished_solves(out)) - solves
    assert not redone, f"finished solves redone after a kill: {dict(redone)}"
    assert Counter(_finished_solves(out)) == solves


def test_ctrl_c_stops_within_two_seconds_and_resumes(tmp_path, reference):
    expected, _ = reference
    out = tmp_path / "out"
    command = _command(tmp_path, out, workers=2)
    process = _start(command)
    _wait_for_solves(process, out, 3)
    sent = time.monotonic()
    os.killpg(process.pid, signal.SIGINT)  # what Ctrl-C sends to the terminal's group
    process.wait(timeout=10)
    stopped = time.monotonic() - sent
    err = process.stderr.read().decode() if process.stderr else ""
    assert stopped < 2.0, f"took {stopped:.2f} s to stop; stderr: {err[-800:]}"
    assert process.returncode == 130, err
    assert "Traceback" not in err, err
    partial = json.loads((out / "springs_lin-ll.partial.json").read_text())
    assert partial["interrupted"] and partial["finished_inner_solves"] >= 3
    finished = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert finished.returncode == 0, finished.stderr
    assert _result(out) == expected


def _children(pid: int) -> list[int]:
    """Live child processes of pid (from /proc)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid and fields[0] != "Z":
                found.append(int(entry.name))
    return found


def test_sigterm_takes_the_workers_with_it(tmp_path):
    out = tmp_path / "out"
    process = _start(_command(tmp_path, out, workers=2))
    _wait_for_solves(process, out, 2)
    workers = _children(process.pid)
    assert workers, "a two-worker run has worker processes"
    process.send_signal(signal.SIGTERM)
    process.wait(timeout=15)
    err = process.stderr.read().decode() if process.stderr else ""
    assert process.returncode == 143, err
    assert "Traceback" not in err, err
    time.sleep(0.5)
    alive = [w for w in workers if Path(f"/proc/{w}").exists() and _state(w) != "Z"]
    assert not alive, f"workers left running after SIGTERM: {alive}"
    assert json.loads((out / "springs_lin-ll.partial.json").read_text())["interrupted"]


def _state(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return "Z"


def test_sigkill_of_the_parent_takes_the_workers_and_frees_the_lock(tmp_path, reference):
    """kill -9 (or the OOM killer) of a two-worker run: its workers end with it (the
    parent-death signal), so --resume takes the folder's lock and finishes the run."""
    expected, _ = reference
    out = tmp_path / "out"
    command = _command(tmp_path, out, workers=2)
    process = _start(command)
    _wait_for_solves(process, out, 2)
    workers = _children(process.pid)
    assert workers, "a two-worker run has worker processes"
    process.kill()  # the parent only, as the OOM killer would
    process.wait(timeout=10)
    deadline = time.monotonic() + 5
    while any(Path(f"/proc/{w}").exists() and _state(w) != "Z" for w in workers):
        assert time.monotonic() < deadline, f"orphaned workers: {workers}"
        time.sleep(0.05)
    finished = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert finished.returncode == 0, finished.stderr
    assert _result(out) == expected


@pytest.mark.parametrize("signal_number", [signal.SIGINT, signal.SIGTERM], ids=["INT", "TERM"])
def test_table3_stops_within_seconds(signal_number, tmp_path):
    """Ctrl-C or SIGTERM of `biped table3` with rows running concurrently: the row threads
    stop with the workers (they waited about 600 s for solves that never came)."""
    out = tmp_path / "t3"
    command = [
        sys.executable, "-m", "hzdwalk.biped", "table3", "--rows", "none,lin-ll",
        "--speeds", "0.8", "1.2", "--workers", "2", "--no-verify", "--search", "pattern",
        "--tol-mesh", "0.01", "--mesh", "0.1", "--out", str(out),
    ]  # fmt: skip
    process = _start(command)
    deadline = time.monotonic() + 120
    checkpoints = lambda: list(out.glob("*/*.checkpoint.jsonl"))  # noqa: E731
    while sum(len(p.read_bytes().splitlines()) for p in checkpoints()) < 3:
        assert process.poll() is None and time.monotonic() < deadline, "no progress"
        time.sleep(0.02)
    sent = time.monotonic()
    os.killpg(process.pid, signal_number)
    process.wait(timeout=30)
    stopped = time.monotonic() - sent
    err = process.stderr.read().decode() if process.stderr else ""
    assert stopped < 3.0, f"took {stopped:.2f} s to stop; stderr: {err[-800:]}"
    assert process.returncode == (130 if signal_number == signal.SIGINT else 143), err
    assert "Traceback" not in err, err
