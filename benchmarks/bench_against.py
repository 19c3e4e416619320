"""Benchmark this tree side by side with an earlier one, in one run, alternating.

The machine's speed drifts (other work, thermal state), so two benchmarks run at different
times compare different machines. This script checks out the earlier revision in a git
worktree, imports its package through a folder of links (``hzdwalk.robot`` -> its
``robot/`` and so on, ahead of this tree's install on ``PYTHONPATH``), and runs the
evaluation benchmark of each tree in turn, ``--rounds`` times, printing every figure of
both with its median and the ratio.

With ``--together`` the two trees run at the same time, each pinned to its own core (the
cores swapped every round), so both see the same moment of the machine.

Run: ``.venv/bin/python benchmarks/bench_against.py 888b337 --together`` (888b337: the
last tree with the hand-written numba kernel).
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("biped", "robot", "hzd", "optim", "viz", "urdf")
#: A figure line of bench_evaluation.py: its label and its first number in ms.
FIGURE = re.compile(r"^\s{2}(?P<label>.+?)\s+(?P<value>[0-9.]+) ms")


def worktree(revision: str) -> tuple[Path, Path]:
    """(the revision's worktree, a folder whose hzdwalk/ links to its packages)."""
    base = Path(tempfile.gettempdir()) / f"hzdwalk-bench-{revision}"
    tree, links = base / "tree", base / "import"
    if not tree.exists():
        subprocess.run(
            ["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), revision],
            check=True,
            capture_output=True,
        )
    package = links / "hzdwalk"
    package.mkdir(parents=True, exist_ok=True)
    for name in PACKAGES:
        link = package / name
        if not link.exists():
            link.symlink_to(tree / name)
    return tree, links


def start(tree: Path, path: Path | None, core: int | None = None) -> subprocess.Popen:
    """A run of ``tree``'s bench_evaluation.py (on one ``core`` when given)."""
    env = dict(os.environ)
    if path is not None:
        env["PYTHONPATH"] = f"{path}{os.pathsep}{env.get('PYTHONPATH', '')}"
    pin = None if core is None else (lambda: os.sched_setaffinity(0, {core}))
    return subprocess.Popen(
        [sys.executable, str(tree / "benchmarks" / "bench_evaluation.py")],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
        env=env,
        cwd=tree,
        preexec_fn=pin,
    )


def figures(tree: Path, path: Path | None) -> dict[str, float]:
    """The figures [ms] of one run of ``tree``'s bench_evaluation.py."""
    return parse(start(tree, path))


def parse(process: subprocess.Popen) -> dict[str, float]:
    """The figures [ms] a finished run printed."""
    out, _ = process.communicate()
    if process.returncode:
        raise RuntimeError(f"bench_evaluation.py failed ({process.returncode})")
    found = {}
    for line in out.splitlines():
        match = FIGURE.match(line)
        if match:
            found[match["label"]] = float(match["value"])
    return found


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("revision", help="the earlier tree (a commit, tag or branch)")
    parser.add_argument("--rounds", type=int, default=3, help="runs of each tree (3)")
    parser.add_argument(
        "--together",
        action="store_true",
        help="run the two trees at the same time, each on its own core (swapped every "
        "round): both see the same moment of the machine",
    )
    args = parser.parse_args(argv)
    tree, links = worktree(args.revision)
    earlier: dict[str, list[float]] = {}
    current: dict[str, list[float]] = {}
    runs = ((earlier, (tree, links)), (current, (ROOT, None)))
    for round_ in range(args.rounds):
        if args.together:
            started = [
                (store, start(where, path, (k + round_) % 2))
                for k, (store, (where, path)) in enumerate(runs)
            ]
            results = [(store, parse(process)) for store, process in started]
        else:
            results = [(store, figures(where, path)) for store, (where, path) in runs]
        for store, found in results:
            for label, value in found.items():
                store.setdefault(label, []).append(value)
    how = "simultaneous, one core each" if args.together else "alternating"
    print(f"bench_evaluation.py, medians of {args.rounds} {how} runs [ms]")
    print(f"  earlier tree {args.revision}:")
    for label, values in earlier.items():
        print(f"    {label:40s} {statistics.median(values):8.3f}")
    print("  this tree:")
    for label, values in current.items():
        print(f"    {label:40s} {statistics.median(values):8.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
