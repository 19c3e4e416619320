"""``biped replay`` and ``biped show``: standalone meshcat HTML of gaits and robots."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from hzdwalk.biped.arguments import integer_in, number_between
from hzdwalk.hzd import GaitCase, InvalidGaitError
from hzdwalk.hzd.gait_file import check_output_path
from hzdwalk.hzd.limits import MAX_STEPS
from hzdwalk.robot import PlanarBiped, RobotError
from hzdwalk.viz import orbit_playback, show_html, simulation_playback


def run_replay(args: argparse.Namespace) -> int:
    """Animate a gait file: the ideal orbit, or the full-order simulation of a perturbed start."""
    if args.html is None:  # beside nothing the user did not name: GAIT.html here
        args.html = Path(args.gait).with_suffix(".html").name
    check_output_path(args.html, inputs=[args.gait])  # before the work
    if _is_running(args.gait):
        return _replay_running(args)
    case = GaitCase.from_file(args.gait)
    evaluation = case.evaluate()
    if not evaluation.orbit_exists:
        raise InvalidGaitError(args.gait, "no periodic orbit", "; ".join(evaluation.reasons))
    if args.from_simulation:
        run = case.simulate(args.steps, args.perturb, evaluation)
        path = simulation_playback(case, run, args.html, trace=not args.no_trace)
        note = f"full-order simulation, L1+ perturbed {args.perturb:+g}: " + (
            "OK" if run.success else run.reason or "contact violated"
        )
    else:
        path = orbit_playback(
            case,
            evaluation,
            args.steps,
            args.html,
            trace=not args.no_trace,
            name=Path(args.gait).name,
        )
        note = "periodic orbit"
    print(
        f"wrote {Path(path).resolve()} ({args.steps} steps, {note}); open it in a browser, "
        "no server needed"
    )
    return 0


def _is_running(path: str) -> bool:
    """Whether ``path`` is a running gait file (``biped optimize --gait run``)."""
    import json

    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return False  # the walking loader says what is wrong
    return isinstance(data, dict) and data.get("kind") == "running_gait"


def _replay_running(args: argparse.Namespace) -> int:
    """Animate a running gait file: its full-order simulation, flight visible."""
    import json

    from hzdwalk.hzd.gait_evaluator import ModelSettings
    from hzdwalk.hzd.gait_file import coupling_from_dict
    from hzdwalk.hzd.running_gait import RunningGait
    from hzdwalk.hzd.running_simulation import simulate_running
    from hzdwalk.optim.run_settings import cached_biped
    from hzdwalk.viz.running_playback import running_playback

    data = json.loads(Path(args.gait).read_text())
    robot = data["robot"]
    if robot.endswith(".urdf") and not Path(robot).is_absolute():
        robot = str(Path(args.gait).parent / robot)
    biped = cached_biped(robot)
    gait = RunningGait.from_dict(data["gait"])
    couplings = tuple(coupling_from_dict(c, args.gait) for c in data.get("couplings", []))
    settings = ModelSettings(couplings=couplings, **data.get("settings", {}))
    run = simulate_running(biped, gait, settings, args.steps)
    result = data.get("result", {})
    caption = (
        f"{Path(robot).stem}: running at {result.get('speed', float('nan')):g} m/s, c_T "
        f"{result.get('cost_of_transport', float('nan')):.4f}, flight "
        f"{gait.flight_time:.3f} s, {len(run.strides)} strides (full-order simulation)"
    )
    path = running_playback(biped, robot, run, args.html, caption, trace=not args.no_trace)
    verdict = "OK" if run.success else run.reason or "contact violated"
    print(
        f"wrote {Path(path).resolve()} ({len(run.strides)} strides of the full-order "
        f"simulation: {verdict}); open it in a browser, no server needed"
    )
    return 0 if run.success else 1


def run_show(args: argparse.Namespace) -> int:
    """Render any robot; say whether it can be used for gaits."""
    q = np.array(args.q, dtype=float) if args.q else None
    if args.html is None:
        args.html = f"{Path(args.robot).stem}.html"
    check_output_path(args.html, inputs=[args.robot])
    path = show_html(args.robot, args.html, q)
    try:
        PlanarBiped.from_urdf(args.robot)
        verdict = "a planar point-foot biped: usable for gaits"
    except RobotError as error:
        verdict = f"shown, but not usable for gaits: {error}"
    print(f"wrote {path}; {verdict}")
    return 0


def add_commands(subparsers: argparse._SubParsersAction) -> None:
    """Register ``replay`` and ``show``."""
    replay = subparsers.add_parser("replay", help="animate a gait to a standalone HTML file")
    replay.add_argument("gait", help="gait file (JSON)")
    replay.add_argument(
        "--steps",
        type=integer_in(1, MAX_STEPS),
        default=4,
        help=f"consecutive steps, 1..{MAX_STEPS} (default 4)",
    )
    replay.add_argument("--html", help="output HTML file (default: GAIT's name, .html, here)")
    replay.add_argument(
        "--from-simulation",
        action="store_true",
        help="replay the full-order simulation instead of the ideal orbit",
    )
    replay.add_argument(
        "--perturb",
        type=number_between(-1.0, 1.0),
        default=0.0,
        help="relative L1 perturbation of the simulated start",
    )
    replay.add_argument("--no-trace", action="store_true", help="no hip and feet traces")
    replay.set_defaults(handler=run_replay)
    show = subparsers.add_parser("show", help="render a robot (any URDF) to HTML")
    show.add_argument("robot", help="bundled name, URDF path or example-robot-data name")
    show.add_argument("--html", help="output HTML file (default: ROBOT's name, .html, here)")
    show.add_argument(
        "--q",
        type=float,
        nargs="+",
        help="configuration: one value per joint coordinate in the URDF's joint order, "
        "base joints first (a wrong count lists them; default: neutral)",
    )
    show.set_defaults(handler=run_show)
    add_figure_command(subparsers)


def run_figures(args: argparse.Namespace) -> int:
    """The paper's figures from ``springs``/``table3`` results, with an index.html."""
    from hzdwalk.viz.figures import load_results, make_figures, write_index

    if not load_results(args.results):
        where = "does not exist" if not Path(args.results).exists() else "holds no springs_*.json"
        raise InvalidGaitError(
            "results",
            f"{args.results!r} ({where})",
            "a folder written by `biped table3 --out DIR` or `biped springs --out DIR` (run "
            "one first), or the committed results/table3",
        )
    skipped: list[str] = []
    figures = make_figures(args.results, args.out, skipped)
    if skipped:
        print(f"skipped (no data in these results): {', '.join(skipped)}")
    playbacks = sorted(Path(args.out).glob("*.html"))
    playbacks = [p for p in playbacks if p.name != "index.html"]
    index = write_index(args.out, figures, playbacks)
    print(f"wrote {len(figures)} figures and {index}")
    return 0


def add_figure_command(subparsers: argparse._SubParsersAction) -> None:
    """Register ``figures``."""
    figures = subparsers.add_parser("figures", help="regenerate the paper's figures as PNG")
    figures.add_argument("results", help="table3/springs output folder or result file")
    figures.add_argument("--out", default="out/figures", help="output folder")
    figures.set_defaults(handler=run_figures)
