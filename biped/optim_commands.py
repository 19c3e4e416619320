"""``biped optimize``, ``biped springs`` and ``biped table3``: scripted optimization runs."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from hzdwalk.biped.run_options import add_model_options, add_run_options, config_from_args
from hzdwalk.hzd.gait_file import check_output_path
from hzdwalk.optim.exceptions import ConfigError
from hzdwalk.optim.gait_run import gait_run
from hzdwalk.optim.run_config import RunConfig
from hzdwalk.optim.run_lock import output_lock, run_lock
from hzdwalk.optim.run_settings import cached_biped
from hzdwalk.optim.spring_run import spring_run
from hzdwalk.optim.spring_topologies import TOPOLOGIES, robot_rows, robot_topology
from hzdwalk.optim.table3 import reproduce_table3


def run_optimize(args: argparse.Namespace) -> int:
    """One speed: optimize, verify, write the gait file."""
    config = config_from_args(args)
    out = config.out or args.out or "gait.json"
    check_output_path(out, inputs=[getattr(args, "config", None), config.robot])
    if args.gait == "run":
        return run_running(config, out, args.no_verify)
    with output_lock(out):  # a second run into the same file is refused, not lost
        run = gait_run(config, out, args.no_verify)
    if run.defaulted:  # say which spring values the user did not choose
        values = ", ".join(f"{p} = {v:g}" for p, v in run.beta.items())
        print(f"{config.topology}: {values} ({', '.join(run.defaulted)} by default; --beta)")
    result, checks = run.result, run.checks
    verdict = "verified feasible" if result.success else "NOT feasible: " + result.message
    print(
        f"speed {config.speed:g} m/s: c_T = {result.cost_of_transport:.5f}, {verdict}; "
        f"{result.iterations} iterations, {result.wall_time:.2f} s -> {run.path}"
    )
    sim = checks["simulation"]
    if not sim.get("skipped") and "steps" not in sim:  # nothing simulated: say why
        print(f"  full-order simulation: not run ({sim.get('reason', 'no reason given')})")
    elif not sim.get("skipped"):
        verdict = "OK" if sim["success"] else "FAILED " + sim["reason"]
        print(
            f"  full-order simulation ({len(sim['steps'])} steps): {verdict}, step time error "
            f"{sim['relative_error_step_time']:.1e}, "
            f"L1- error {sim['relative_error_L1_minus']:.1e}"
        )
    return 0 if run.success else 1


def run_running(config: RunConfig, out: str, no_verify: bool) -> int:
    """One speed of a running gait: optimize, verify, write (a failure beside the file)."""
    from hzdwalk.hzd.gait_file import failed_result_path, write_json_atomic
    from hzdwalk.optim.running_optimizer import (
        RunningOptions,
        optimize_running,
        running_gait_file,
    )

    if config.speed is None:
        raise ConfigError("speed", None, "give --speed V [m/s] (or speed = V in the config)")
    settings = config.settings()
    topology = config.spring_topology()
    evaluator = settings.evaluator(
        topology.couplings(config.beta_vector(), settings.trunk_leg_sides)
    )
    with output_lock(out):
        result = optimize_running(
            evaluator, config.speed, options=RunningOptions(strides=0 if no_verify else 12)
        )
        good = result.success  # with --no-verify: the re-evaluation only, as for walking
        path = Path(out) if good else failed_result_path(out)
        write_json_atomic(path, running_gait_file(result, config.robot, evaluator, path.parent))
    if not good:
        verdict = "NOT verified: " + result.message
    else:
        verdict = "feasible, not simulated (--no-verify)" if no_verify else "verified"
    v = result.values
    print(
        f"running at {config.speed:g} m/s: c_T = {result.cost_of_transport:.5f}, flight "
        f"{result.gait.flight_time:.3f} s, stance {float(v['stance_time']):.3f} s, step "
        f"{float(v['step_length']):.3f} m, {verdict}; {result.iterations} iterations, "
        f"{result.wall_time:.1f} s -> {path}"
    )
    if result.simulation is not None and result.simulation.strides:
        deviation = [stride.deviation for stride in result.simulation.strides]
        print(
            f"  full-order simulation ({len(deviation)} strides from 1 % off the orbit): "
            f"deviation {deviation[0]:.2g} -> {deviation[-1]:.2g}"
            + (
                f", x {result.contraction:.3f} per stride"
                if result.contraction == result.contraction
                else ""
            )
        )
    return 0 if good else 1


def run_springs(args: argparse.Namespace) -> int:
    """One topology: pattern search over beta, result file with per-speed gaits."""
    config = config_from_args(args)
    folder = Path(config.out or "out/springs")
    if args.check:  # validated (config, robot, speeds, beta, folder): say what would run
        config.settings().evaluator()
        check_output_path(folder / f"springs_{config.topology}.json")
        names = config.spring_topology().parameters
        beta = {n: round(float(v), 6) for n, v in zip(names, config.beta_vector(), strict=True)}
        print(
            f"ok: {config.topology} on {config.robot}, speeds {list(config.speeds)}, "
            f"start beta {json.dumps(beta)}, search {config.search}, into {folder}"
        )
        return 0
    with run_lock(folder):
        result, written = spring_run(config, folder, args.no_verify)
    cost = result.mean_cost_of_transport
    print(
        f"{config.topology}: beta = {json.dumps({k: round(v, 4) for k, v in result.beta.items()})}"
        f", mean c_T = {cost:.5f}, {result.inner_solves} inner solves"
        + (f" ({result.resumed_solves} from an earlier run)" if result.resumed_solves else "")
        + f", {result.wall_time:.1f} s: {result.message}"
    )
    print(f"wrote {folder / f'springs_{config.topology}.json'}")
    return 0 if result.success and not written["unverified_gaits"] else 1


#: The topologies in the help: the paper's rows, and the pattern of any other.
TOPOLOGY_HELP = (
    f"{', '.join(TOPOLOGIES)}, or LAW-TAG[+TAG...] for a robot's other couplings "
    "(LAW lin, nlin, 2lin, 2nlin; TAG ll, tl, kn knee, ts trunk-shank, ss shank-shank)"
)


def run_table3(args: argparse.Namespace) -> int:
    """All (or selected) rows of Table 3, printed beside the paper's values and saved."""
    base = config_from_args(args)
    folder = Path(base.out or "out/table3")
    description = cached_biped(base.robot).description
    offered = robot_rows(description.couplings, description.custom_couplings)
    names = offered if args.rows is None else [n.strip() for n in args.rows.split(",")]
    if not all(names):
        raise ConfigError("rows", args.rows, f"a comma-separated list of {offered}")
    for name in names:
        robot_topology(name, base.robot)
    with run_lock(folder):
        outcome = reproduce_table3(base, folder, names, args.no_verify)
    print(outcome.table)
    wrote = [folder / "table3.json"]
    if any(r["paper_mean_cost_of_transport"] is None for r in outcome.rows):
        from hzdwalk.optim.result_files import read_table3_summary
        from hzdwalk.viz.figures import savings_figure  # matplotlib: the viz extra

        figure = folder / "table3_savings.png"
        savings_figure(read_table3_summary(wrote[0]), base.robot).savefig(figure, dpi=110)
        wrote.append(figure)
    print(f"total wall time {outcome.wall_time:.0f} s; wrote {', '.join(map(str, wrote))}")
    return 0 if outcome.success else 1


def add_commands(subparsers: argparse._SubParsersAction) -> None:
    """Register ``optimize``, ``springs`` and ``table3``."""
    opt = subparsers.add_parser("optimize", help="optimize the gait at one speed")
    opt.add_argument("--speed", type=float, help="target speed [m/s]")
    opt.add_argument("--out", help="gait file to write (default gait.json)")
    opt.add_argument(
        "--topology",
        metavar="TOPOLOGY",
        help=f"spring topology: {TOPOLOGY_HELP} (default none; without --beta its "
        "generic start values, printed)",
    )
    opt.add_argument(
        "--beta",
        action="append",
        metavar="NAME=VALUE",
        help="spring parameter, e.g. k_ll=940 (repeatable)",
    )
    opt.add_argument(
        "--gait",
        choices=("walk", "run"),
        default="walk",
        help="walk (default) or run: single support, flight, touchdown (rabbit5 or any "
        "robot with knees)",
    )
    opt.add_argument("--no-verify", action="store_true", help="skip the full-order simulation")
    add_model_options(opt)
    opt.set_defaults(handler=run_optimize)

    springs = subparsers.add_parser("springs", help="optimize the springs of one topology")
    springs.add_argument(
        "--topology",
        metavar="TOPOLOGY",
        help=f"spring topology: {TOPOLOGY_HELP} (default none)",
    )
    springs.add_argument(
        "--beta",
        action="append",
        metavar="NAME=VALUE",
        help="start value of a spring parameter, e.g. k_ll=500 (repeatable; others: the "
        "topology's generic start)",
    )
    springs.add_argument("--out", help="output folder (default out/springs)")
    springs.add_argument(
        "--check",
        action="store_true",
        help="validate the config, robot, speeds and output folder, solve nothing",
    )
    add_model_options(springs)
    add_run_options(springs)
    springs.set_defaults(handler=run_springs)

    table = subparsers.add_parser("table3", help="reproduce Table 3 (all topologies)")
    table.add_argument("--rows", help="comma-separated topologies (default: all)")
    table.add_argument("--out", help="output folder (default out/table3)")
    add_model_options(table)
    add_run_options(table)
    table.set_defaults(handler=run_table3)
