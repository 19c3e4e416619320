"""Benchmark this tree side by side with an earlier one, in one run, alternating.

The machine's speed drifts (other work, thermal state), so two benchmarks run at different
times compare different machines. This script checks out the earlier revision in a git
worktree, imports its package through a folder of links (``hzdwalk.robot`` -> its
``robot/`` and so on, ahead of this tree's install on ``PYTHONPATH``), and runs the
evaluation benchmark of each tree in turn, ``--rounds`` times, printing every figure of
both with its median and the ratio.

Run: ``.venv/bin/python benchmarks/bench_against.py 888b337`` (888b337: the last tree with
the hand-written numba kernel).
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


def figures(tree: Path, path: Path | None) -> dict[str, float]:
    """The figures [ms] of one run of ``tree``'s bench_evaluation.py."""
    env = dict(os.environ)
    if path is not None:
        env["PYTHONPATH"] = f"{path}{os.pathsep}{env.get('PYTHONPATH', '')}"
    out = subprocess.run(
        [sys.executable, str(tree / "benchmarks" / "bench_evaluation.py")],
        check=True,
        capture_output=True,
        text=True,
        env=env,
        cwd=tree,
    ).stdout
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
    args = parser.parse_args(argv)
    tree, links = worktree(args.revision)
    earlier: dict[str, list[float]] = {}
    current: dict[str, list[float]] = {}
    for _ in range(args.rounds):
        for store, (where, path) in ((earlier, (tree, links)), (current, (ROOT, None))):
            for label, value in figures(where, path).items():
                store.setdefault(label, []).append(value)
    print(f"bench_evaluation.py, medians of {args.rounds} alternating runs [ms]")
    print(f"  earlier tree {args.revision}:")
    for label, values in earlier.items():
        print(f"    {label:40s} {statistics.median(values):8.3f}")
    print("  this tree:")
    for label, values in current.items():
        print(f"    {label:40s} {statistics.median(values):8.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
