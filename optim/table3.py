"""Table 3 reproduced: every topology's spring search, nested starts, the comparison."""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hzdwalk.hzd import write_json_atomic
from hzdwalk.optim.executors import make_executor
from hzdwalk.optim.result_files import read_spring_result
from hzdwalk.optim.run_config import RunConfig, config_from_mapping
from hzdwalk.optim.run_settings import PAPER_SPEEDS, cached_biped, comparable_with_paper
from hzdwalk.optim.spring_run import spring_run
from hzdwalk.optim.spring_topologies import (
    TOPOLOGIES,
    Topology,
    embed,
    get_topology,
    robot_rows,
    robot_topology,
)

#: Looks a row's topology up (by default the paper's robot's).
Catalog = Callable[[str], Topology]


def _paper_beta(name: str) -> dict[str, float]:
    beta = dict(get_topology(name).paper_beta)
    if "phi0_tl" in beta:
        beta["phi0_tl"] += math.pi  # show in the paper's convention
    return beta


def table3_rows(
    results: dict[str, dict[str, Any]], paper: bool = True, catalog: Catalog = get_topology
) -> list[dict[str, Any]]:
    """Rows of the comparison with the paper (ours beside theirs, with deviations); without
    ``paper`` (another robot) or for a row the paper has not, the paper's fields are None."""
    reference = results.get("none", {}).get("mean_cost_of_transport")
    rows = []
    for name, data in results.items():
        t = catalog(name)
        ours = data.get("mean_cost_of_transport")
        beta = dict(data.get("beta", {}))
        if "phi0_tl" in beta:
            beta["phi0_tl"] += math.pi
        theirs = t.paper_cost if paper and math.isfinite(t.paper_cost) else None
        rows.append(
            {
                "topology": name,
                "label": t.label,
                "beta": beta,
                "paper_beta": _paper_beta(name) if theirs is not None else {},
                "mean_cost_of_transport": ours,
                "paper_mean_cost_of_transport": theirs,
                "deviation": (ours / theirs - 1) if ours and theirs else None,
                "saving": (1 - ours / reference) if ours and reference else None,
                "paper_saving": (
                    1 - theirs / TOPOLOGIES["none"].paper_cost if theirs is not None else None
                ),
                "success": data.get("success"),
                "wall_time": data.get("wall_time"),
            }
        )
    return rows


def format_robot_table(rows: list[dict[str, Any]], robot: str, speeds: Any) -> str:
    """Markdown table of :func:`table3_rows` for a robot the paper has not (no paper
    columns; rest angles phi_0 in URDF angles)."""
    values = list(speeds)
    lines = [
        f"{robot}: means over {len(values)} speeds ({', '.join(f'{v:g}' for v in values)} m/s).",
        "",
        "| topology | beta | mean c_T | saving | wall time |",
        "|---|---|---|---|---|",
    ]
    for r in rows:
        beta = dict(r["beta"])
        if "phi0_tl" in beta:
            beta["phi0_tl"] -= math.pi  # back to URDF angles, like the other rest angles
        text = ", ".join(f"{k} {v:.3g}" for k, v in beta.items()) or "-"
        cost, saving = r["mean_cost_of_transport"], r["saving"]
        lines.append(
            f"| {r['label']} | {text} | {cost:.4f} | "
            + (f"{saving * 100:.1f} %" if saving is not None else "-")
            + f" | {r['wall_time']:.0f} s |"
            if cost is not None
            else f"| {r['label']} | - | failed | - | - |"
        )
    return "\n".join(lines)


def format_table3(rows: list[dict[str, Any]], speeds: Any = PAPER_SPEEDS) -> str:
    """Markdown table of :func:`table3_rows` (phi_0 in the paper's convention); a run on other
    speeds than the paper's is headed as not comparable and shows no deviation."""
    comparable = comparable_with_paper(speeds)
    head = (
        []
        if comparable
        else [
            f"Reduced run: means over {len(list(speeds))} speeds "
            f"({', '.join(f'{v:g}' for v in speeds)} m/s), not comparable with the paper's means "
            "over 0.4 ... 2.2 m/s (no deviation shown).",
            "",
        ]
    )
    lines = [
        *head,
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
            + (f"{r['deviation'] * 100:+.1f} % | " if comparable else "- | ")
            + (f"{r['saving'] * 100:.1f} %" if r["saving"] is not None else "-")
            + f" | {r['paper_saving'] * 100:.1f} % | {r['wall_time']:.0f} s |"
            if cost is not None
            else f"| {r['label']} | - | {fmt(r['paper_beta'])} | failed | "
            f"{r['paper_mean_cost_of_transport']:.4f} | - | - | - | - |"
        )
    return "\n".join(lines)


def checkpoint_start(
    path: Path, name: str, resume: bool, catalog: Catalog = get_topology
) -> dict[str, Any] | None:
    """Start beta and speed continuation recorded in an existing checkpoint (resuming)."""
    if not resume or not path.is_file():
        return None
    try:
        with open(path) as handle:
            identity = json.loads(handle.readline())["identity"]
        beta = dict(zip(catalog(name).parameters, identity["beta0"], strict=True))
        return {"beta": beta, "speed_continuation": identity.get("speed_continuation", False)}
    except (json.JSONDecodeError, KeyError, TypeError, ValueError):
        return None  # the checkpoint itself reports what is wrong with it


def nested_start(
    name: str, finished: dict[str, dict[str, Any]], catalog: Catalog = get_topology
) -> tuple[str | None, dict[str, float]]:
    """Start of a row's search: the best finished row it contains as a special case.

    Returns:
        The parent row's name (None: the generic start) and the starting beta by name.
    """
    child = catalog(name)
    best: tuple[float, str | None, dict[str, float]] = (math.inf, None, {})
    for parent_name, data in finished.items():
        cost = data.get("mean_cost_of_transport")
        if parent_name in (name, "none") or not data.get("success") or cost is None:
            continue  # (no springs at all is a worse start than the generic one)
        beta = embed(catalog(parent_name), data["beta"], child)
        if beta is not None and cost < best[0]:
            best = (cost, parent_name, dict(zip(child.parameters, beta.tolist(), strict=True)))
    return best[1], best[2]


def combined_starts(
    name: str, finished: dict[str, dict[str, Any]], catalog: Catalog = get_topology
) -> list[list[float]]:
    """Starts of row ``name`` that combine two finished rows' optima, one per coupling.

    A row with a leg-leg and a trunk-leg coupling contains the rows with only one of
    them; its optimum often combines their optima (the couplings act on different
    joints). For each pair of verified rows that embed (:func:`optim.spring_topologies.
    embed`) with disjoint couplings covering the row's, the start takes each coupling's
    parameters from the row that has it.
    """
    child = catalog(name)
    tags = child.coupling_tags
    embedded: dict[str, tuple[set[str], Any]] = {}
    for other, data in finished.items():
        if other in (name, "none") or not data.get("success"):
            continue
        beta = embed(catalog(other), data["beta"], child)
        if beta is not None:
            embedded[other] = (set(catalog(other).coupling_tags), beta)
    starts: list[list[float]] = []
    for a, (tags_a, beta_a) in embedded.items():
        for b, (tags_b, beta_b) in embedded.items():
            if a < b and not tags_a & tags_b and tags_a | tags_b == set(tags):
                merged = [
                    float(beta_a[i] if tag in tags_a else beta_b[i]) for i, tag in enumerate(tags)
                ]
                if merged not in starts:
                    starts.append(merged)
    return starts


@dataclass(frozen=True)
class Table3Result:
    """The rows of Table 3 run, with the comparison to the paper.

    Attributes:
        results: Spring result (``SpringOptimizationResult.to_dict``) by topology.
        rows: :func:`table3_rows` of every finished topology.
        table: :func:`format_table3` of the rows (Markdown).
        wall_time: Seconds of this run.
    """

    results: dict[str, dict[str, Any]]
    rows: list[dict[str, Any]]
    table: str
    wall_time: float

    @property
    def success(self) -> bool:
        """Every row's search converged with a verified gait at every speed."""
        return all(r.get("success") for r in self.results.values())


def contained_rows(
    name: str, rows: list[str] | None = None, catalog: Catalog = get_topology
) -> list[str]:
    """The smaller rows (other than w/o; of ``rows``, default the paper's) whose springs
    are a special case of ``name``'s: the rows :func:`nested_start` may start it from."""
    child = catalog(name)
    candidates = {other: catalog(other) for other in (rows or list(TOPOLOGIES))}
    return [
        other
        for other, t in candidates.items()
        if other not in (name, "none")
        and len(t.parameters) < len(child.parameters)
        and embed(t, dict(zip(t.parameters, t.start().tolist(), strict=True)), child) is not None
    ]


def reproduce_table3(
    base: RunConfig, folder: Path, names: list[str] | None = None, no_verify: bool = False
) -> Table3Result:
    """Run the rows ``names`` (default: all) of Table 3 into ``folder`` (one subfolder each).

    Each row starts from the best finished row it contains (:func:`nested_start`; rows
    finished by earlier runs in ``folder`` count), or, resuming, as its checkpoint was
    started. The rows run concurrently on one executor: a row starts once every row it
    contains (:func:`contained_rows`) among ``names`` has finished, so each gets the same
    start as in a row-by-row run, and the workers stay busy while a row waits for its
    slowest solve or continues over the speeds one by one. ``table3.json`` is rewritten
    after every row, ``table3.md`` at the end. The caller holds the folder's run lock
    (:func:`optim.run_lock.run_lock`).
    """
    description = cached_biped(base.robot).description
    every = robot_rows(description.couplings, description.custom_couplings)
    names = every if names is None else names
    every += [name for name in names if name not in every]

    def catalog(name: str) -> Topology:
        return robot_topology(name, base.robot)

    paper = base.robot == "bauer2015" and all(name in TOPOLOGIES for name in every)
    started = time.perf_counter()
    results: dict[str, dict[str, Any]] = {}
    for name in every:  # rows finished by earlier runs stay in the summary
        earlier = folder / name / f"springs_{name}.json"
        if earlier.is_file() and name not in names:
            results[name] = read_spring_result(earlier)
    summary_path = folder / "table3.json"
    rows: list[dict[str, Any]] = []

    def run_row(name: str, executor: Any) -> dict[str, Any]:
        parent, beta0 = nested_start(name, results, catalog)
        start: dict[str, Any] = {"beta": beta0}
        checkpoint = folder / name / f"{name}.checkpoint.jsonl"
        recorded = checkpoint_start(checkpoint, name, base.resume, catalog)
        if recorded is not None:  # --resume continues the run as it was started
            parent, start = "checkpoint", recorded
        config = config_from_mapping({"topology": name, **start}, base)
        extra = combined_starts(name, results, catalog) if config.search == "global" else []
        result, _ = spring_run(config, folder / name, no_verify, executor, extra)
        return {**result.to_dict(), "started_from": parent}

    waiting = {name: set(contained_rows(name, every, catalog)) & set(names) for name in names}
    # the threads outlive the executor: an interrupt stops the workers first, which ends
    # the rows' waits
    with (
        ThreadPoolExecutor(max_workers=max(1, len(names))) as threads,
        make_executor(base.scheduler, base.workers) as executor,
    ):
        running: dict[Future[dict[str, Any]], str] = {}
        while waiting or running:
            for name in [n for n, before in waiting.items() if not before]:
                del waiting[name]
                running[threads.submit(run_row, name, executor)] = name
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in done:
                name = running.pop(future)
                results[name] = future.result()
                for before in waiting.values():
                    before.discard(name)
                finished = {n: results[n] for n in every if n in results}
                rows = table3_rows(finished, paper, catalog)
                elapsed = time.perf_counter() - started
                write_json_atomic(
                    summary_path,
                    {
                        "rows": rows,
                        "wall_time": elapsed,
                        "robot": base.robot,
                        "speeds": list(base.speeds),
                    },
                )
    table = (
        format_table3(rows, base.speeds)
        if paper
        else format_robot_table(rows, base.robot, base.speeds)
    )
    (folder / "table3.md").write_text(table + "\n")
    return Table3Result(results, rows, table, time.perf_counter() - started)
