"""``biped optimize``, ``biped springs`` and ``biped table3``: scripted optimization runs."""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any

from hzd import GaitCase, write_json_atomic
from hzd.gait_evaluator import MU0_BAUER2015
from hzd.gait_file import check_output_path, failed_result_path
from hzd.gait_program import DERIVATIVES
from hzd.gait_verification import VERIFICATION_STEPS, checks_passed
from optim.checkpoint import Checkpoint
from optim.executors import make_executor
from optim.gait_optimizer import optimize_gait
from optim.inner_solve import verify_inner
from optim.run_config import RunConfig, config_from_mapping, load_config
from optim.run_lock import run_lock
from optim.spring_optimizer import (
    SEARCHES,
    ProgressReporter,
    SpringOptimizationResult,
    optimize_springs,
)
from optim.spring_topologies import TOPOLOGIES, TRUNK_LEG_SIDES, embed, get_topology
from robot import C_STAT_BAUER2015


def args_beta(args: argparse.Namespace) -> list[str]:
    """The ``--beta NAME=VALUE`` options given."""
    return list(getattr(args, "beta", None) or [])


def _config(args: argparse.Namespace, **fixed: Any) -> RunConfig:
    """Config file (if any) overridden by the options given on the command line."""
    base = load_config(args.config) if getattr(args, "config", None) else RunConfig()
    given: dict[str, Any] = {}
    for key in (
        "robot",
        "topology",
        "speed",
        "speeds",
        "mu0",
        "c_stat",
        "damping",
        "tol_mesh",
        "mesh",
        "speed_continuation",
        "max_polls",
        "workers",
        "scheduler",
        "out",
        "n_theta",
        "trunk_leg_sides",
        "search",
    ):
        value = getattr(args, key, None)
        if value is not None:
            given[key] = value
    if getattr(args, "resume", False):
        given["resume"] = True
    beta = dict(base.beta)
    for item in args_beta(args):
        name, _, value = item.partition("=")
        try:
            beta[name] = float(value)
        except ValueError:
            from optim.exceptions import ConfigError

            raise ConfigError(f"beta.{name}", value, "NAME=VALUE with a number") from None
    if "topology" in given and given["topology"] != base.topology and not args_beta(args):
        beta = {}  # the config's spring parameters belong to its own topology
    if beta != base.beta:
        given["beta"] = beta
    optimizer = {}
    for key in ("method", "multistart", "derivatives"):
        value = getattr(args, key, None)
        if value is not None:
            optimizer[key] = value
    if optimizer:
        given["optimizer"] = optimizer
    given.update(fixed)
    return config_from_mapping(given, base)


def run_optimize(args: argparse.Namespace) -> int:
    """One speed: optimize, verify, write the gait file."""
    config = _config(args)
    if config.speed is None:
        from optim.exceptions import ConfigError

        raise ConfigError("speed", None, "give --speed V [m/s] (or speed = V in the config)")
    out = check_output_path(config.out or args.out or "gait.json")
    topology = get_topology(config.topology)
    beta = config.beta_vector()
    defaulted = [p for p in topology.parameters if p not in config.beta]
    if defaulted:  # say which spring values the user did not choose
        values = ", ".join(f"{p} = {v:g}" for p, v in zip(topology.parameters, beta, strict=True))
        print(f"{topology.name}: {values} ({', '.join(defaulted)} by default; set with --beta)")
    settings = config.settings()
    couplings = topology.couplings(beta, settings.trunk_leg_sides)
    evaluator = settings.evaluator(couplings)
    result = optimize_gait(evaluator, config.speed, None, config.optimizer)
    biped = evaluator.biped
    case = GaitCase(
        config.robot, biped, result.params, evaluator.settings, config.speed, config.n_theta
    )
    checks = case.verification(0 if args.no_verify else VERIFICATION_STEPS)
    checks["optimizer"] = result.summary()
    good = result.success and checks_passed(checks)
    if not good:  # never replaces a result: it goes beside it
        out = failed_result_path(out)
    case.save(out, checks)
    verdict = "verified feasible" if result.success else "NOT feasible: " + result.message
    print(
        f"speed {config.speed:g} m/s: c_T = {result.cost_of_transport:.5f}, {verdict}; "
        f"{result.iterations} iterations, {result.wall_time:.2f} s -> {out}"
    )
    sim = checks["simulation"]
    if not sim.get("skipped"):
        verdict = "OK" if sim["success"] else "FAILED " + sim["reason"]
        print(
            f"  full-order simulation ({len(sim['steps'])} steps): {verdict}, step time error "
            f"{sim['relative_error_step_time']:.1e}, "
            f"L1- error {sim['relative_error_L1_minus']:.1e}"
        )
    return 0 if good else 1


def spring_run(
    config: RunConfig, folder: Path, no_verify: bool = False
) -> tuple[SpringOptimizationResult, dict[str, Any]]:
    """Optimize one topology, checkpointed in ``folder``; writes its result and gait files.

    Every gait file is re-evaluated and, unless ``no_verify``, simulated for two steps; gaits
    failing either check are listed under ``unverified_gaits`` and reported on stderr.

    Returns:
        The result and the record written to ``springs_<topology>.json``.
    """
    topology = get_topology(config.topology)
    folder.mkdir(parents=True, exist_ok=True)
    identity = {
        "settings": config.settings().to_dict(),
        "topology": topology.name,
        "speeds": list(config.speeds),
        "beta0": config.beta_vector().tolist(),
        "tol_mesh": config.tol_mesh,
        "mesh": config.mesh,
        **({"speed_continuation": True} if config.speed_continuation else {}),
        **({"search": config.search} if config.search != "pattern" else {}),
    }
    checkpoint_path = folder / f"{topology.name}.checkpoint.jsonl"
    checkpoint: Checkpoint | None = None
    progress = ProgressReporter(f"{topology.name}: inner solves")
    try:
        with make_executor(config.scheduler, config.workers) as executor:
            # opened once the workers answer: an unreachable scheduler leaves no file behind
            checkpoint = Checkpoint(checkpoint_path, identity, config.resume, ("tol_mesh",))
            result = optimize_springs(
                topology,
                config.settings(),
                config.speeds,
                config.beta_vector(),
                config.tol_mesh,
                config.mesh,
                config.max_polls,
                executor,
                checkpoint,
                progress,
                config.speed_continuation,
                config.search,
            )
            steps = 0 if no_verify else VERIFICATION_STEPS  # where the solves ran
            solved = {v: g for v, g in sorted(result.gaits.items()) if g.success}
            futures = {
                v: executor.submit(verify_inner, config.settings(), topology.name, g, steps)
                for v, g in solved.items()
            }
            checks_of = {v: future.result() for v, future in futures.items()}
    except KeyboardInterrupt:
        write_json_atomic(
            folder / f"springs_{topology.name}.partial.json",
            {
                "topology": topology.name,
                "interrupted": True,
                "finished_inner_solves": len(checkpoint.results) if checkpoint else 0,
                "checkpoint": str(checkpoint_path),
                "resume": "run the same command again with --resume",
            },
        )
        raise
    finally:
        progress.close()
    data = result.to_dict()
    data["settings"] = identity
    gaits, unverified = {}, []
    for v, checks in checks_of.items():
        path = folder / "gaits" / f"{topology.name}_v{v:.2f}.json"
        solved[v].gait_case(config.settings(), topology.name).save(path, checks)
        gaits[f"{v:g}"] = {"file": str(path.relative_to(folder)), "checks": checks}
        if not checks_passed(checks):
            unverified.append(v)
    data["gait_files"] = gaits
    data["unverified_gaits"] = unverified
    if unverified:
        print(
            f"biped: warning: {topology.name}: gaits at {unverified} m/s failed the "
            "re-evaluation or the full-order simulation (see checks in their files)",
            file=sys.stderr,
        )
    write_json_atomic(folder / f"springs_{topology.name}.json", data)
    (folder / f"springs_{topology.name}.partial.json").unlink(missing_ok=True)  # superseded
    return result, data


def run_springs(args: argparse.Namespace) -> int:
    """One topology: pattern search over beta, result file with per-speed gaits."""
    config = _config(args)
    folder = Path(config.out or "out/springs")
    if args.check:  # validated (config, robot, speeds, beta, folder): say what would run
        config.settings().evaluator()
        check_output_path(folder / f"springs_{config.topology}.json")
        names = get_topology(config.topology).parameters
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
        f", mean c_T = {cost:.5f}, {result.inner_solves} inner solves "
        f"({result.resumed_solves} from checkpoint), {result.wall_time:.1f} s: {result.message}"
    )
    print(f"wrote {folder / f'springs_{config.topology}.json'}")
    return 0 if result.success and not written["unverified_gaits"] else 1


def _paper_beta(name: str) -> dict[str, float]:
    beta = dict(TOPOLOGIES[name].paper_beta)
    if "phi0_tl" in beta:
        beta["phi0_tl"] += math.pi  # show in the paper's convention
    return beta


def table3_rows(results: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """Rows of the comparison with the paper (ours beside theirs, with deviations)."""
    reference = results.get("none", {}).get("mean_cost_of_transport")
    rows = []
    for name, data in results.items():
        t = TOPOLOGIES[name]
        ours = data.get("mean_cost_of_transport")
        beta = dict(data.get("beta", {}))
        if "phi0_tl" in beta:
            beta["phi0_tl"] += math.pi
        rows.append(
            {
                "topology": name,
                "label": t.label,
                "beta": beta,
                "paper_beta": _paper_beta(name),
                "mean_cost_of_transport": ours,
                "paper_mean_cost_of_transport": t.paper_cost,
                "deviation": (ours / t.paper_cost - 1) if ours else None,
                "saving": (1 - ours / reference) if ours and reference else None,
                "paper_saving": 1 - t.paper_cost / TOPOLOGIES["none"].paper_cost,
                "success": data.get("success"),
                "wall_time": data.get("wall_time"),
            }
        )
    return rows


def format_table3(rows: list[dict[str, Any]]) -> str:
    """Markdown table of :func:`table3_rows` (phi_0 in the paper's convention)."""
    lines = [
        "| topology | beta (ours) | beta (paper) | mean c_T ours | paper | deviation | saving ours"
        " | saving paper | wall time |",
        "|---|---|---|---|---|---|---|---|---|",
    ]

    def fmt(beta: dict[str, float]) -> str:
        return ", ".join(f"{k} {v:.3g}" for k, v in beta.items()) or "-"

    for r in rows:
        cost = r["mean_cost_of_transport"]
        lines.append(
            f"| {r['label']} | {fmt(r['beta'])} | {fmt(r['paper_beta'])} | "
            f"{cost:.4f} | {r['paper_mean_cost_of_transport']:.4f} | "
            f"{r['deviation'] * 100:+.1f} % | "
            + (f"{r['saving'] * 100:.1f} %" if r["saving"] is not None else "-")
            + f" | {r['paper_saving'] * 100:.1f} % | {r['wall_time']:.0f} s |"
            if cost is not None
            else f"| {r['label']} | - | {fmt(r['paper_beta'])} | failed | "
            f"{r['paper_mean_cost_of_transport']:.4f} | - | - | - | - |"
        )
    return "\n".join(lines)


def _checkpoint_start(path: Path, name: str, resume: bool) -> dict[str, Any] | None:
    """Start beta and speed continuation recorded in an existing checkpoint (resuming)."""
    if not resume or not path.is_file():
        return None
    try:
        with open(path) as handle:
            identity = json.loads(handle.readline())["identity"]
        beta = dict(zip(TOPOLOGIES[name].parameters, identity["beta0"], strict=True))
        return {"beta": beta, "speed_continuation": identity.get("speed_continuation", False)}
    except (json.JSONDecodeError, KeyError, TypeError, ValueError):
        return None  # the checkpoint itself reports what is wrong with it


def nested_start(
    name: str, finished: dict[str, dict[str, Any]]
) -> tuple[str | None, dict[str, float]]:
    """Start of a row's search: the best finished row it contains as a special case.

    Returns:
        The parent row's name (None: the generic start) and the starting beta by name.
    """
    child = TOPOLOGIES[name]
    best: tuple[float, str | None, dict[str, float]] = (math.inf, None, {})
    for parent_name, data in finished.items():
        cost = data.get("mean_cost_of_transport")
        if parent_name in (name, "none") or not data.get("success") or cost is None:
            continue  # (no springs at all is a worse start than the generic one)
        beta = embed(TOPOLOGIES[parent_name], data["beta"], child)
        if beta is not None and cost < best[0]:
            best = (cost, parent_name, dict(zip(child.parameters, beta.tolist(), strict=True)))
    return best[1], best[2]


def run_table3(args: argparse.Namespace) -> int:
    """All (or selected) rows of Table 3, printed beside the paper's values and saved."""
    base = _config(args)
    folder = Path(base.out or "out/table3")
    names = args.rows.split(",") if args.rows else list(TOPOLOGIES)
    for name in names:
        get_topology(name)
    with run_lock(folder):
        return _table3_rows(args, base, folder, names)


def _table3_rows(args: argparse.Namespace, base: RunConfig, folder: Path, names: list[str]) -> int:
    """The rows of :func:`run_table3`, in the folder it holds the lock of."""
    started = time.perf_counter()
    results: dict[str, dict[str, Any]] = {}
    for name in TOPOLOGIES:  # rows finished by earlier runs stay in the summary
        earlier = folder / name / f"springs_{name}.json"
        if earlier.is_file() and name not in names:
            results[name] = json.loads(earlier.read_text())
    summary_path = folder / "table3.json"
    for name in names:
        parent, beta0 = nested_start(name, results)
        start: dict[str, Any] = {"beta": beta0}
        recorded = _checkpoint_start(folder / name / f"{name}.checkpoint.jsonl", name, base.resume)
        if recorded is not None:  # --resume continues the run as it was started
            parent, start = "checkpoint", recorded
        config = config_from_mapping({"topology": name, **start}, base)
        result, _ = spring_run(config, folder / name, args.no_verify)
        results[name] = result.to_dict()
        results[name]["started_from"] = parent
        rows = table3_rows({n: results[n] for n in TOPOLOGIES if n in results})
        write_json_atomic(summary_path, {"rows": rows, "wall_time": time.perf_counter() - started})
    table = format_table3(rows)
    (folder / "table3.md").write_text(table + "\n")
    print(table)
    print(f"total wall time {time.perf_counter() - started:.0f} s; wrote {summary_path}")
    return 0 if all(r["success"] for r in results.values()) else 1


def _common(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", help="TOML run configuration (options below override it)")
    parser.add_argument("--robot", help="bundled robot name or URDF path (default bauer2015)")
    parser.add_argument(
        "--mu0", type=float, help=f"coefficient of static friction ({MU0_BAUER2015:g})"
    )
    parser.add_argument(
        "--c-stat", dest="c_stat", type=float, help=f"W/(N m)^2 ({C_STAT_BAUER2015:g})"
    )
    parser.add_argument("--damping", type=float, help="joint damping d_J [N m s/rad] (0)")
    parser.add_argument("--n-theta", dest="n_theta", type=int, help="quadrature samples (401)")
    parser.add_argument("--method", help="scipy method: SLSQP (default) or trust-constr")
    parser.add_argument("--multistart", type=int, help="extra perturbed starts per speed")
    parser.add_argument(
        "--trunk-leg-sides",
        dest="trunk_leg_sides",
        choices=TRUNK_LEG_SIDES,
        help="side of phi_0 the paper's k+/nu+ of a trunk-leg spring act on: swapped "
        "(default: below phi_0, the reading that reproduces Table 3) or printed (Eq. 37)",
    )
    parser.add_argument(
        "--derivatives",
        choices=DERIVATIVES,
        help="exact (compiled forward mode, default) or fd (finite differences, to compare)",
    )


def _parallel(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--speeds", type=float, nargs="+", help="speeds of the mean [m/s]")
    parser.add_argument(
        "--search",
        choices=SEARCHES,
        help="outer search over the springs: global (space-filling starts, speed "
        "continuation, then pattern search; default) or pattern (the paper's, from the start)",
    )
    parser.add_argument("--tol-mesh", dest="tol_mesh", type=float, help="TolMesh (1e-5)")
    parser.add_argument("--mesh", type=float, help="initial mesh, scaled parameters (0.25)")
    parser.add_argument(
        "--no-speed-continuation",
        dest="speed_continuation",
        action="store_false",
        default=None,
        help="skip the continuation of gaits over neighbouring speeds",
    )
    parser.add_argument("--max-polls", dest="max_polls", type=int, help="poll limit (500)")
    parser.add_argument("--workers", type=int, help="local worker processes (all cores)")
    parser.add_argument("--scheduler", help="Dask scheduler address tcp://HOST:PORT")
    parser.add_argument("--resume", action="store_true", help="continue from the checkpoint")
    parser.add_argument("--no-verify", action="store_true", help="skip gait simulations")


def add_commands(subparsers: argparse._SubParsersAction) -> None:
    """Register ``optimize``, ``springs`` and ``table3``."""
    opt = subparsers.add_parser("optimize", help="optimize the gait at one speed")
    opt.add_argument("--speed", type=float, help="target speed [m/s]")
    opt.add_argument("--out", help="gait file to write (default gait.json)")
    opt.add_argument(
        "--topology",
        choices=list(TOPOLOGIES),
        metavar="TOPOLOGY",
        help=f"spring topology: {', '.join(TOPOLOGIES)} (default none; without --beta its "
        "generic start values, printed)",
    )
    opt.add_argument(
        "--beta",
        action="append",
        metavar="NAME=VALUE",
        help="spring parameter, e.g. k_ll=940 (repeatable)",
    )
    opt.add_argument("--no-verify", action="store_true", help="skip the full-order simulation")
    _common(opt)
    opt.set_defaults(handler=run_optimize)

    springs = subparsers.add_parser("springs", help="optimize the springs of one topology")
    springs.add_argument(
        "--topology",
        choices=list(TOPOLOGIES),
        metavar="TOPOLOGY",
        help=f"spring topology: {', '.join(TOPOLOGIES)} (default none)",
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
    _common(springs)
    _parallel(springs)
    springs.set_defaults(handler=run_springs)

    table = subparsers.add_parser("table3", help="reproduce Table 3 (all topologies)")
    table.add_argument("--rows", help="comma-separated topologies (default: all)")
    table.add_argument("--out", help="output folder (default out/table3)")
    _common(table)
    _parallel(table)
    table.set_defaults(handler=run_table3)
