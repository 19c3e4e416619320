"""One topology's spring search as a run: checkpointed, verified, its files written."""

from __future__ import annotations

import sys
from contextlib import nullcontext
from pathlib import Path
from typing import Any

import numpy as np

from hzdwalk.hzd import write_json_atomic
from hzdwalk.hzd.gait_file import gait_file_name
from hzdwalk.hzd.gait_verification import VERIFICATION_STEPS, checks_passed
from hzdwalk.optim.checkpoint import Checkpoint
from hzdwalk.optim.exceptions import ConfigError
from hzdwalk.optim.executors import as_completed, make_executor
from hzdwalk.optim.inner_solve import verify_inner
from hzdwalk.optim.result_files import read_spring_result
from hzdwalk.optim.run_config import RunConfig
from hzdwalk.optim.spring_optimizer import (
    ProgressReporter,
    SpringOptimizationResult,
    optimize_springs,
)

#: Checkpoint settings a resumed run may change: they steer the outer search, no solve.
OUTER_SETTINGS = ("tol_mesh", "min_decrease")


def _better_earlier_result(
    path: Path, identity: dict[str, Any], result: SpringOptimizationResult
) -> dict[str, Any] | None:
    """The folder's earlier result when it is of the same run (settings that change a solve
    alike) and better than ``result``; None otherwise (it is replaced)."""
    if not path.is_file() or not result.success:
        return None
    try:
        earlier = read_spring_result(path)
    except ConfigError:
        return None  # unreadable: replaced
    recorded = earlier.get("settings")
    if not isinstance(recorded, dict) or not earlier.get("success"):
        return None
    same = all(
        recorded.get(k) == identity.get(k)
        for k in set(recorded) | set(identity)
        if k not in OUTER_SETTINGS
    )
    mean = earlier.get("mean_cost_of_transport")
    if same and isinstance(mean, float) and mean < result.mean_cost_of_transport - 1e-12:
        return earlier
    return None


def _remove_stale_gaits(folder: Path, name: str, gaits: dict[str, Any]) -> None:
    """Remove this topology's gait files that the new result does not list (an earlier run
    at other speeds): the folder then holds the result's gaits only."""
    kept = {Path(g["file"]).name for g in gaits.values()}
    for path in folder.glob(f"{name}_v*.json"):
        if path.name not in kept and not path.is_symlink():
            path.unlink(missing_ok=True)


def spring_run(
    config: RunConfig,
    folder: Path,
    no_verify: bool = False,
    executor: Any = None,
    extra_starts: list[list[float]] | None = None,
) -> tuple[SpringOptimizationResult, dict[str, Any]]:
    """Optimize one topology, checkpointed in ``folder``; writes its result and gait files.

    Every gait file is re-evaluated and, unless ``no_verify``, simulated for two steps; gaits
    failing either check are listed under ``unverified_gaits`` and reported on stderr.
    The solves run on ``executor`` when given (shared by concurrent runs), else on one
    made from the config's scheduler or workers for this run. ``extra_starts`` are
    further starts of the global search (part of the checkpoint's identity).

    Returns:
        The result and the record written to ``springs_<topology>.json``.
    """
    topology = config.spring_topology()
    folder.mkdir(parents=True, exist_ok=True)
    identity = {
        "settings": config.settings().to_dict(),
        "topology": topology.name,
        "speeds": list(config.speeds),
        "beta0": config.beta_vector().tolist(),
        "tol_mesh": config.tol_mesh,
        **({"min_decrease": config.min_decrease} if config.min_decrease else {}),
        "mesh": config.mesh,
        **({"speed_continuation": True} if config.speed_continuation else {}),
        **({"search": config.search} if config.search != "pattern" else {}),
        **({"extra_starts": extra_starts} if extra_starts else {}),
    }
    checkpoint_path = folder / f"{topology.name}.checkpoint.jsonl"
    checkpoint: Checkpoint | None = None
    progress = ProgressReporter(f"{topology.name}: inner solves", quiet=config.quiet)
    try:
        shared = nullcontext(executor) if executor is not None else None
        with shared or make_executor(config.scheduler, config.workers) as executor:
            # opened once the workers answer: an unreachable scheduler leaves no file behind
            checkpoint = Checkpoint(checkpoint_path, identity, config.resume, OUTER_SETTINGS)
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
                extra_starts=[np.array(b) for b in extra_starts or []],
                min_decrease=config.min_decrease,
            )
            steps = 0 if no_verify else VERIFICATION_STEPS  # where the solves ran
            solved = {v: g for v, g in sorted(result.gaits.items()) if g.success}
            futures = {
                v: executor.submit(verify_inner, config.settings(), topology.name, g, steps)
                for v, g in solved.items()
            }
            speed_of = {future: v for v, future in futures.items()}
            finished = {
                speed_of[f]: f.result()
                for f in as_completed(list(futures.values()), executor=executor)
            }
            checks_of = dict(sorted(finished.items()))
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
    better = _better_earlier_result(folder / f"springs_{topology.name}.json", identity, result)
    if better is not None:  # a resume with a coarser TolMesh: keep the finer search's files
        aside = folder / f"springs_{topology.name}.coarser.json"
        write_json_atomic(aside, data)
        print(
            f"biped: warning: {topology.name}: the folder's earlier result is better (mean c_T "
            f"{better['mean_cost_of_transport']:.6f} against "
            f"{result.mean_cost_of_transport:.6f}); kept it and its gaits, this run's result "
            f"is in {aside.name}",
            file=sys.stderr,
        )
        return result, better
    gaits, unverified = {}, []
    for v, checks in checks_of.items():
        path = folder / "gaits" / gait_file_name(topology.name, v)
        solved[v].gait_case(config.settings(), topology.name).save(path, checks)
        gaits[f"{v:g}"] = {"file": str(path.relative_to(folder)), "checks": checks}
        if not checks_passed(checks):
            unverified.append(v)
    data["gait_files"] = gaits
    data["unverified_gaits"] = unverified
    _remove_stale_gaits(folder / "gaits", topology.name, gaits)
    if unverified:
        print(
            f"biped: warning: {topology.name}: gaits at {unverified} m/s failed the "
            "re-evaluation or the full-order simulation (see checks in their files)",
            file=sys.stderr,
        )
    write_json_atomic(folder / f"springs_{topology.name}.json", data)
    (folder / f"springs_{topology.name}.partial.json").unlink(missing_ok=True)  # superseded
    return result, data
