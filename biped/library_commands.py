"""``biped library``: a gait library over a grid of speeds and ground slopes."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from hzdwalk.biped.optim_commands import TOPOLOGY_HELP
from hzdwalk.biped.run_options import config_from_args
from hzdwalk.hzd.gait_file import check_output_path
from hzdwalk.optim.exceptions import ConfigError
from hzdwalk.optim.run_lock import output_lock

#: The grid of ``biped library`` by default: RABBIT's walking speeds, +-0.05 rad.
DEFAULT_SPEEDS = "0.3:1.5:121"
DEFAULT_SLOPES = "-0.05:0.05:11"


def grid_values(text: str, name: str) -> np.ndarray:
    """``START:STOP:COUNT`` (evenly spaced, both ends included) or comma-separated values.

    Raises:
        ConfigError: Not such a list, not increasing, or a count below 1.
    """
    try:
        if ":" in text:
            start, stop, count = text.split(":")
            n = int(count)
            if n < 1 or (n == 1 and float(start) != float(stop)):
                raise ValueError
            values = np.linspace(float(start), float(stop), n)
        else:
            values = np.array([float(v) for v in text.split(",")])
    except ValueError:
        raise ConfigError(name, text, "START:STOP:COUNT or comma-separated numbers") from None
    if not np.all(np.isfinite(values)) or np.any(np.diff(values) <= 0):
        raise ConfigError(name, text, "finite, increasing values")
    return np.round(values, 12)


def run_library(args: argparse.Namespace) -> int:
    """Solve the grid, write the library file, report the interpolated midpoints."""
    from hzdwalk.optim.executors import make_executor
    from hzdwalk.optim.gait_library import build_library
    from hzdwalk.optim.spring_run import ProgressReporter

    config = config_from_args(args)
    speeds = grid_values(args.grid_speeds or DEFAULT_SPEEDS, "speeds")
    slopes = grid_values(args.grid_slopes or DEFAULT_SLOPES, "slopes")
    out = Path(args.out or "gait_library.json")
    check_output_path(out, inputs=[getattr(args, "config", None), config.robot])
    if np.abs(slopes).max() > 0.3:
        raise ConfigError("slopes", args.grid_slopes, "within +-0.3 rad")
    topology = config.spring_topology()
    beta = [float(b) for b in config.beta_vector()] if topology.parameters else []
    progress = ProgressReporter("library", quiet=config.quiet)
    with output_lock(out), make_executor(config.scheduler, config.workers) as executor:
        library = build_library(
            config.settings(), topology.name, beta, speeds.tolist(), slopes.tolist(), executor,
            simulate_steps=0 if args.no_verify else 1, simulate_every=args.simulate_every,
            progress=progress,
        )  # fmt: skip
        progress.close()
        library.save(out)
    solved, size = int(library.success.sum()), library.success.size
    simulated = library.simulated
    print(
        f"{config.robot}: {solved} of {size} gaits verified ({len(speeds)} speeds "
        f"{speeds[0]:g}-{speeds[-1]:g} m/s x {len(slopes)} slopes {slopes[0]:g}-"
        f"{slopes[-1]:g} rad), {int((simulated == 1).sum())} simulated OK, "
        f"{int((simulated == 0).sum())} simulation failures; {library.wall_time:.0f} s"
    )
    if solved < size:
        missing = [
            (float(speeds[i]), float(slopes[j]))
            for i, j in zip(*np.nonzero(~library.success), strict=True)
        ]
        print(
            f"  no verified gait at (speed, slope): {missing[:10]}"
            + (" ..." if len(missing) > 10 else "")
        )
    if not args.no_midpoints:
        report = library.check_midpoints()
        print(f"  interpolated cell centres: {json.dumps(report)}")
    print(f"wrote {out}")
    return 0 if solved == size and not (simulated == 0).any() else 1


def add_commands(subparsers: argparse._SubParsersAction) -> None:
    """Register ``library``."""
    from hzdwalk.biped.run_options import add_executor_options, add_model_options

    parser = subparsers.add_parser(
        "library", help="gaits over a grid of speeds and slopes, one interpolating file"
    )
    parser.add_argument(
        "--speeds",
        dest="grid_speeds",
        help=f"START:STOP:COUNT or comma-separated [m/s] (default {DEFAULT_SPEEDS})",
    )
    parser.add_argument(
        "--slopes",
        dest="grid_slopes",
        help=f"START:STOP:COUNT or comma-separated [rad] (default {DEFAULT_SLOPES})",
    )
    parser.add_argument(
        "--topology", metavar="TOPOLOGY", help=f"spring topology: {TOPOLOGY_HELP} (default none)"
    )
    parser.add_argument(
        "--beta", action="append", metavar="NAME=VALUE", help="spring value (repeatable)"
    )
    parser.add_argument("--out", help="library file to write (default gait_library.json)")
    add_executor_options(parser)
    parser.add_argument(
        "--no-verify", action="store_true", help="skip the full-order simulation of each gait"
    )
    parser.add_argument(
        "--simulate-every",
        dest="simulate_every",
        type=int,
        default=10,
        help="simulate one full-order step of every N-th speed's gaits, and the last (10)",
    )
    parser.add_argument(
        "--no-midpoints", action="store_true", help="skip re-evaluating the cell centres"
    )
    add_model_options(parser)
    parser.set_defaults(handler=run_library)
