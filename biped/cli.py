"""The ``biped`` command line: ``main(argv=None) -> int``.

Errors caused by the input (a bad URDF, a bad parameter, ...) print one line
``biped: error: ...`` on stderr and return exit code 2, without a traceback unless
``--debug`` is given.
"""

from __future__ import annotations

import argparse
import importlib.metadata
import json
import os
import shlex
import signal
import sys
import textwrap
import threading
import traceback
import typing
from collections.abc import Sequence

from hzdwalk.hzd import HzdError
from hzdwalk.optim.exceptions import OptimError, WorkerLostError
from hzdwalk.robot import RobotError

USER_ERRORS: tuple[type[Exception], ...] = (RobotError, HzdError, OptimError)
#: Set when the process must not wait in interpreter shutdown (a broken worker pool's
#: manager thread can fail there on its closed pipe, printing a traceback after the one
#: line that said what happened).
_LEAVE_AT_ONCE = threading.Event()
#: Optional packages by import name -> the extra of pyproject.toml that installs them.
EXTRAS = {"meshcat": "viz", "umsgpack": "viz", "matplotlib": "viz", "distributed": "dist",
          "dask": "dist", "hypothesis": "dev"}  # fmt: skip


class Terminated(KeyboardInterrupt):
    """SIGTERM, handled as Ctrl-C is: workers stopped, finished work on disk."""


def _terminate(signum: int, frame: object) -> None:
    raise Terminated()


class GuideFormatter(argparse.RawDescriptionHelpFormatter):
    """Help without breaking names at hyphens (``nlin-tl``); descriptions pre-wrapped."""

    def _split_lines(self, text: str, width: int) -> list[str]:
        return textwrap.wrap(" ".join(text.split()), width, break_on_hyphens=False)


class OneLineParser(argparse.ArgumentParser):
    """Argument errors as one line ``biped: error: ...`` with exit code 2 (no usage dump;
    ``--help`` shows it)."""

    def error(self, message: str) -> typing.NoReturn:
        self.exit(2, f"biped: error: {message} (see: {self.prog} --help)\n")


def _version() -> str:
    try:
        return importlib.metadata.version("hzdwalk")
    except importlib.metadata.PackageNotFoundError:  # pragma: no cover - not installed
        return "unknown"


def _add_info(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "info", help="load a robot, print its model and a physics self-check"
    )
    parser.add_argument(
        "robot",
        nargs="?",
        default="bauer2015",
        help="bundled name (bauer2015), example-robot-data name, or URDF path",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.set_defaults(handler=_run_info)


def _run_info(args: argparse.Namespace) -> int:
    from hzdwalk.biped.report import robot_summary

    summary = robot_summary(args.robot)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        from hzdwalk.biped.report import format_summary

        print(format_summary(summary))
    return 0 if summary["consistency"]["success"] else 1


def _add_demo(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("demo", help="the main job on the local default (make demo)")
    parser.add_argument("--out", default="out/demo", help="output directory")
    parser.add_argument("--workers", type=int, help="local worker processes (all cores)")
    parser.add_argument("--no-verify", action="store_true", help="skip gait simulations")
    parser.set_defaults(handler=_run_demo)


def _run_demo(args: argparse.Namespace) -> int:
    from hzdwalk.biped.demo import run_demo

    return run_demo(args.out, args.workers, args.no_verify)


#: Per subcommand: what it does (beyond the one-line help) and examples, shown by --help.
GUIDE: dict[str, tuple[str, tuple[str, ...]]] = {
    "info": (
        "Load a robot (bundled name, URDF path or example-robot-data name), print its model "
        "(base, actuated joints, feet, leg swap, theta, bodies) and a physics self-check; "
        "exit 1 if the check fails, 2 if it is no planar point-foot biped.",
        ("biped info bauer2015", "biped info path/to/my.urdf --json"),
    ),
    "demo": (
        "The main job on the local default: optimal gaits without spring and with the "
        "paper's linear leg-leg spring at 0.4 ... 2.2 m/s, verified, with playbacks.",
        ("biped demo", "biped demo --out out/demo --workers 2"),
    ),
    "evaluate": (
        "Re-evaluate a gait file: cost of transport, energies, every constraint with its "
        "equation; exit 1 if infeasible.",
        ("biped evaluate out/demo/gaits/none_v1.2.json", "biped evaluate gait.json --json"),
    ),
    "simulate": (
        "Integrate the full-order closed-loop dynamics (Pinocchio) over several steps and "
        "compare with the HZD orbit; exit 1 if a contact condition or the orbit fails.",
        ("biped simulate gait.json --steps 10", "biped simulate gait.json --kp 400 --kd 40"),
    ),
    "optimize": (
        "Minimize the cost of transport at one speed by SQP (Sec. 3.1), verify the gait "
        "and write it; a failed gait goes to NAME.failed.json, never over NAME.",
        (
            "biped optimize --speed 1.2 --out gait.json",
            "biped optimize --speed 1.2 --topology lin-ll --beta k_ll=928",
            "biped optimize --robot rabbit5 --gait run --speed 1.6 --out run.json",
        ),
    ),
    "springs": (
        "Optimize the spring parameters of one topology for the mean cost of transport "
        "over the speed grid (global search, then the paper's pattern search); "
        "checkpointed, --resume continues.",
        (
            "biped springs --topology lin-ll --out out/lin-ll --workers 2",
            "biped springs --config run.toml --check",
            "biped springs --topology nlin-tl --scheduler tcp://HOST:8786",
        ),
    ),
    "table3": (
        "Reproduce Table 3: every topology's spring search, with the comparison to the "
        "paper written to table3.md and table3.json.",
        ("biped table3 --out out/table3 --workers 2", "biped table3 --rows none,lin-ll"),
    ),
    "library": (
        "Gaits over a grid of speeds and ground slopes, solved by continuation and verified, "
        "in one versioned file that interpolates the gait at any point inside the grid "
        "(optim.gait_library.GaitLibrary).",
        (
            "biped library --robot rabbit5 --out rabbit5_library.json",
            "biped library --speeds 0.6:1.4:9 --slopes=-0.04:0.04:5 --topology lin-ll "
            "--beta k_ll=915",
        ),
    ),
    "replay": (
        "Animate a gait (full-order simulation, or the periodic orbit) to a standalone "
        "HTML file that opens in any browser, no server needed.",
        ("biped replay gait.json --steps 8 --html walk.html",),
    ),
    "show": (
        "Render any robot (URDF, bundled or example-robot-data) to a standalone HTML file "
        "and say whether it is usable for gaits.",
        ("biped show bauer2015 --html robot.html", "biped show talos"),
    ),
    "figures": (
        "Regenerate the paper's figures (PNG, with an index.html) from the results of "
        "`biped table3` or `biped springs`; figures without data are skipped.",
        ("biped figures results/table3 --out out/figures",),
    ),
    "study": (
        "A parameter study of the paper (Sec. 4, App. A): each value's spring search or "
        "gaits, with the paper's numbers beside ours where the paper has them.",
        ("biped study damping --tiny", "biped study stability --out out/stability"),
    ),
}


def _add_guides(subparsers: argparse._SubParsersAction) -> None:
    """Description and examples on every subcommand's --help."""
    for name, parser in subparsers.choices.items():
        description, examples = GUIDE[name]
        parser.description = textwrap.fill(description, 79)
        parser.epilog = "examples:\n" + "\n".join(f"  {e}" for e in examples)
        parser.formatter_class = GuideFormatter


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of all subcommands."""
    parser = OneLineParser(
        prog="biped",
        description="Energy-efficient walking gaits of underactuated planar bipeds (HZD).",
    )
    parser.add_argument("--version", action="version", version=f"biped (hzdwalk) {_version()}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    from hzdwalk.biped import (
        gait_commands,
        library_commands,
        optim_commands,
        study_commands,
        viz_commands,
    )

    for add in (
        _add_info,
        _add_demo,
        gait_commands.add_commands,
        optim_commands.add_commands,
        library_commands.add_commands,
        viz_commands.add_commands,
        study_commands.add_commands,
    ):
        add(subparsers)
    _add_guides(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line.

    Args:
        argv: Arguments without the program name; ``sys.argv[1:]`` when None.

    Returns:
        Exit code: 0 success, 1 a check failed, 2 bad input, 130 interrupted (Ctrl-C),
        143 terminated (SIGTERM); both stop the workers and keep what is finished; 141
        the output pipe was closed by its reader (quietly, as ``head`` expects).
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    from hzdwalk.hzd.compiled_cache import announce_compilation
    from hzdwalk.optim.executors import single_thread

    single_thread()  # small matrices: threaded BLAS is slower (optim.executors)
    announce_compilation(_compiling)
    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        return _dispatch(args)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _compiling(cache_folder: str) -> None:
    """The first compilation on this machine, said before its silent seconds."""
    print(
        "biped: compiling the toolkit's code for this machine, once (seconds to a minute; "
        f"cached in {cache_folder})",
        file=sys.stderr,
        flush=True,
    )


def _resume_hint(args: argparse.Namespace) -> str:
    """How to continue a checkpointed command that was stopped (empty for the others)."""
    if not hasattr(args, "resume"):
        return ""
    command = " ".join(shlex.quote(a) for a in sys.argv[1:] if a != "--resume")
    return f"; finished solves are checkpointed, continue with: biped {command} --resume"


def _dispatch(args: argparse.Namespace) -> int:
    """Run the chosen command; errors and interruptions become exit codes."""
    try:
        return int(args.handler(args))
    except USER_ERRORS as error:
        if args.debug:  # the traceback too, but the same exit code
            traceback.print_exc()
        print(f"biped: error: {error}", file=sys.stderr)
        if isinstance(error, WorkerLostError):  # the broken pool's threads: leave at once
            _LEAVE_AT_ONCE.set()
        return 2
    except ModuleNotFoundError as error:
        package = (error.name or "").split(".")[0]
        if args.debug or package not in EXTRAS:
            raise
        print(
            f"biped: error: {args.command} needs the optional package {package!r}: "
            f"pip install 'hzdwalk[{EXTRAS[package]}]'",
            file=sys.stderr,
        )
        return 2
    except BrokenPipeError:  # the reader left (`biped evaluate G | head -2`): stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # nothing more to flush at exit
        return 141  # 128 + SIGPIPE, as a tool killed by the closed pipe reports
    except OSError as error:
        if args.debug:
            traceback.print_exc()
        target = f" {error.filename!r}" if error.filename else ""
        print(f"biped: error: cannot access{target}: {error.strerror or error}", file=sys.stderr)
        return 2
    except Terminated:
        print(f"biped: terminated{_resume_hint(args)}", file=sys.stderr)
        return 143
    except KeyboardInterrupt:
        print(f"biped: interrupted{_resume_hint(args)}", file=sys.stderr)
        return 130


def entry() -> None:
    """The ``biped`` program: :func:`main`, then exit with its code.

    After Ctrl-C or a lost worker everything finished is already on disk (checkpoint
    fsynced, partial result written atomically), so the process leaves at once instead of
    waiting in interpreter shutdown for the worker pool's threads and queues.
    """
    code = main()
    if code in (130, 143) or _LEAVE_AT_ONCE.is_set():
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    sys.exit(code)
