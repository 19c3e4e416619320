"""Hardening against what an adversarial user does: bounded workers, overlapping runs,
symbolic links, lost workers, unbounded reads, injected markup, colliding names.

Each case ends in one line and exit 2 (1 for an honest failed optimization), no traceback,
nothing lost, in bounded time.
"""

from __future__ import annotations

import fcntl
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hzdwalk.biped.cli import main
from hzdwalk.optim import executors
from hzdwalk.optim.exceptions import ConfigError, RunLockedError
from hzdwalk.optim.run_lock import LOCK_NAME, run_lock


def _expect_error(argv, capsys, *fragments):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("biped: error:") and "Traceback" not in err, err
    assert len(err.splitlines()) == 1, err
    for fragment in fragments:
        assert fragment in err, (fragment, err)


# ------------------------------------------------------------------ workers
@pytest.mark.parametrize("workers", ["40", "10000"])
def test_workers_beyond_the_machine_are_refused(workers, tmp_path, capsys):
    limit = executors.max_workers()
    argv = ["springs", "--check", "--topology", "none", "--out", str(tmp_path / "o")]
    _expect_error([*argv, "--workers", workers], capsys, f"1..{limit}", workers)


def test_workers_in_a_config_are_bounded(tmp_path, capsys):
    config = tmp_path / "run.toml"
    config.write_text('topology = "none"\nworkers = 1e23\n')
    _expect_error(["springs", "--check", "--config", str(config)], capsys, "workers")
    config.write_text('topology = "none"\nworkers = 100000\n')
    _expect_error(["springs", "--check", "--config", str(config)], capsys, "workers", "1..")


def test_make_executor_bounds_workers():
    with pytest.raises(ConfigError, match="workers"), executors.make_executor(workers=10**6):
        pass
    with pytest.raises(ConfigError, match="workers"), executors.make_executor(workers=True):
        pass


def test_a_killed_worker_is_one_line(tmp_path):
    """SIGKILL of a pool worker in the middle of a solve: one line naming it, the finished
    solves kept for --resume, no BrokenProcessPool traceback."""
    out = tmp_path / "out"
    command = [
        sys.executable, "-m", "hzdwalk.biped", "springs", "--topology", "lin-ll",
        "--beta", "k_ll=600", "--speeds", "0.8", "1.2", "--search", "pattern",
        "--mesh", "0.1", "--tol-mesh", "0.01", "--workers", "2", "--no-verify",
        "--out", str(out),
    ]  # fmt: skip
    process = subprocess.Popen(command, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL)
    checkpoint = out / "lin-ll.checkpoint.jsonl"
    deadline = time.monotonic() + 120
    while not checkpoint.is_file() or len(checkpoint.read_bytes().splitlines()) < 3:
        assert process.poll() is None and time.monotonic() < deadline, "no progress"
        time.sleep(0.02)
    workers = [
        int(p.name)
        for p in Path("/proc").iterdir()
        if p.name.isdigit() and _parent(p) == process.pid
    ]
    assert workers
    os.kill(workers[0], 9)
    _, err = process.communicate(timeout=60)
    message = err.decode().strip().splitlines()
    assert process.returncode == 2, message
    assert "Traceback" not in err.decode(), message
    assert message[-1].startswith("biped: error: a worker process ended"), message
    assert "--resume" in message[-1]


def _parent(proc: Path) -> int:
    try:
        return int((proc / "stat").read_text().rsplit(")", 1)[1].split()[1])
    except (OSError, IndexError, ValueError):
        return -1


# ------------------------------------------------------------------ output folders
def _hold_lock_elsewhere(folder: Path) -> subprocess.Popen:
    """Another process holding ``folder``'s run lock (as a live run does)."""
    folder.mkdir(parents=True, exist_ok=True)
    code = (
        "import fcntl, os, sys, time\n"
        f"fd = os.open({str(folder / LOCK_NAME)!r}, os.O_RDWR | os.O_CREAT)\n"
        "fcntl.flock(fd, fcntl.LOCK_EX)\n"
        "os.write(fd, str(os.getpid()).encode())\n"
        "print('locked', flush=True)\n"
        "time.sleep(60)\n"
    )
    holder = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert holder.stdout and holder.stdout.readline().strip() == "locked"
    return holder


def test_a_folder_inside_a_running_folder_is_refused(tmp_path):
    holder = _hold_lock_elsewhere(tmp_path / "T")
    try:
        with pytest.raises(RunLockedError, match="in use by another run"):  # noqa: SIM117
            with run_lock(tmp_path / "T" / "lin-ll"):
                pass
    finally:
        holder.kill()
        holder.wait()
    with run_lock(tmp_path / "T" / "lin-ll"):  # the holder ended: free again
        pass


def test_a_folder_around_a_running_folder_is_refused(tmp_path, capsys):
    holder = _hold_lock_elsewhere(tmp_path / "T" / "lin-ll")
    try:
        _expect_error(
            ["table3", "--out", str(tmp_path / "T"), "--rows", "none", "--no-verify"],
            capsys,
            "in use by another run",
            "lin-ll",
        )
    finally:
        holder.kill()
        holder.wait()


def test_a_run_lock_that_is_a_symbolic_link_is_refused(tmp_path, capsys):
    victim = tmp_path / "precious.txt"
    victim.write_text("keep me")
    folder = tmp_path / "out"
    folder.mkdir()
    (folder / LOCK_NAME).symlink_to(victim)
    _expect_error(
        ["springs", "--topology", "none", "--speeds", "0.8", "--out", str(folder)],
        capsys,
        "symbolic link",
    )
    assert victim.read_text() == "keep me"


def test_forked_children_do_not_keep_the_run_lock(tmp_path):
    """A child forked while the lock is held and left running (an orphan) does not keep
    the folder locked once its parent's run has ended."""
    from hzdwalk.optim.run_lock import release_inherited_locks

    folder = tmp_path / "out"
    ready, told = os.pipe()
    with run_lock(folder):
        pid = os.fork()
        if pid == 0:  # the child: as a pool worker starts
            release_inherited_locks()
            os.write(told, b"1")
            time.sleep(3)
            os._exit(0)
        assert os.read(ready, 1) == b"1"
    try:
        descriptor = os.open(folder / LOCK_NAME, os.O_RDWR)
        fcntl.flock(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)  # raises if still held
        os.close(descriptor)
    finally:
        os.kill(pid, 9)
        os.waitpid(pid, 0)
