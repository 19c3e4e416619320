"""Walking against running of rabbit5, without spring and with the best leg-leg spring of each.

Writes ``walk_run.json`` (every gait's c_T and verdict), ``walk_run.md`` (the table) and
``walk_run.png`` (c_T over speed) into ``--out``::

    python examples/walk_run_comparison.py --out results/walk_run

Walking: :func:`optim.optimize_gait` at each speed without spring; the linear leg-leg
spring's k_ll by :func:`optim.optimize_springs` over the same speeds (the walking spring
search of Table 3). Running: :func:`optim.running_optimizer.optimize_running` at each
speed, continued from its neighbour; k_ll by
:func:`optim.running_springs.optimize_running_springs` over the same speeds. Every gait is
verified by the full-order simulation (running: with contact switching).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from hzdwalk.hzd.gait_file import write_json_atomic, write_text_atomic
from hzdwalk.optim import RunSettings, get_topology, optimize_gait, optimize_springs
from hzdwalk.optim.running_optimizer import json_ready, optimize_running
from hzdwalk.optim.running_springs import optimize_running_springs
from hzdwalk.optim.spring_topologies import robot_topology


def _evaluator(settings: RunSettings, k_ll: float | None) -> Any:
    if k_ll is None:
        return settings.evaluator()
    couplings = get_topology("lin-ll").couplings(np.array([k_ll]), settings.trunk_leg_sides)
    return settings.evaluator(couplings)


def walking(settings: RunSettings, speeds: list[float], k_ll: float | None) -> list[dict]:
    """Verified walking gaits at ``speeds``, each from its neighbour."""
    evaluator, rows, previous = _evaluator(settings, k_ll), [], None
    for speed in speeds:
        result = optimize_gait(evaluator, speed, previous)
        previous = result.params if result.success else previous
        cost = result.cost_of_transport if result.success else None
        rows.append({"speed": speed, "success": result.success, "cost_of_transport": cost})
    return rows


def _running_row(result: Any) -> dict:
    s = result.summary()
    return {
        "speed": result.speed,
        "success": result.success,
        "message": result.message,
        "cost_of_transport": result.cost_of_transport if result.success else None,
        "flight_time": s["flight_time"],
        "stance_time": s["stance_time"],
        "step_length": s["step_length"],
        "contraction": result.contraction,
    }


def running(settings: RunSettings, speeds: list[float]) -> tuple[list[dict], dict]:
    """Verified running gaits without spring at ``speeds`` (ascending), continued from the
    first; the rows and each speed's variables."""
    evaluator, rows, x, solved = _evaluator(settings, None), [], None, {}
    for speed in speeds:
        result = optimize_running(evaluator, speed, x)
        if result.max_violation <= 1e-6:
            x, solved[speed] = result.x, result.x
        rows.append(_running_row(result))
        print(f"  run {speed:.2f} m/s: {result.success}, c_T {result.cost_of_transport:.4f}")
    return rows, solved


def _mean(rows: list[dict]) -> float | None:
    values = [r["cost_of_transport"] for r in rows]
    return None if any(v is None for v in values) else float(np.mean(values))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/walk_run", help="output folder")
    parser.add_argument(
        "--speeds",
        type=float,
        nargs="+",
        default=[0.8, 1.1, 1.4, 1.7, 2.0, 2.3, 2.6],
        help="speeds [m/s]",
    )
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    speeds = sorted(args.speeds)
    settings = RunSettings(robot="rabbit5")
    topology = robot_topology("lin-ll", "rabbit5")
    began = time.perf_counter()
    walk_springs = optimize_springs(topology, settings, speeds)
    walk_k = float(walk_springs.beta["k_ll"])
    print(f"walking k_ll {walk_k:.1f}: mean c_T {walk_springs.mean_cost_of_transport:.5f}")
    walk = {"none": walking(settings, speeds, None), "lin-ll": walking(settings, speeds, walk_k)}
    run_none, starts = running(settings, speeds)
    run_springs = optimize_running_springs(
        settings.evaluator(), topology, speeds, starts=starts, progress=print
    )
    run_k = float(run_springs.beta["k_ll"])
    print(
        f"running k_ll {run_k:.1f}: mean c_T {run_springs.mean_cost_of_transport:.5f}, "
        f"{run_springs.message}"
    )
    result = {
        "command": "python examples/walk_run_comparison.py " + " ".join(argv or sys.argv[1:]),
        "speeds": speeds,
        "walk": {"none": walk["none"], "lin-ll": walk["lin-ll"], "k_ll": walk_k},
        "run": {
            "none": run_none,
            "lin-ll": [_running_row(g) for g in run_springs.gaits],
            "k_ll": run_k,
            "search": {
                "success": bool(run_springs.success),
                "message": run_springs.message,
                "evaluations": run_springs.evaluations,
                "inner_solves": run_springs.inner_solves,
            },
        },
        "wall_time": round(time.perf_counter() - began, 1),
    }
    result = json_ready(result)
    write_json_atomic(out / "walk_run.json", result)
    write_text_atomic(out / "walk_run.md", markdown(result))
    figure(result).savefig(out / "walk_run.png", dpi=110)
    print(markdown(result))
    return 0


def _cell(row: dict) -> str:
    return "-" if row["cost_of_transport"] is None else f"{row['cost_of_transport']:.4f}"


def transition(walk: list[dict], run: list[dict]) -> float | None:
    """The first speed at which running's c_T is below walking's (None: none)."""
    for w, r in zip(walk, run, strict=True):
        walk_cost, run_cost = w["cost_of_transport"], r["cost_of_transport"]
        if None not in (walk_cost, run_cost) and run_cost < walk_cost:
            return float(w["speed"])
    return None


def markdown(result: dict) -> str:
    """The comparison as a markdown table, its means and the transition speeds."""
    w, r = result["walk"], result["run"]
    columns = [w["none"], w["lin-ll"], r["none"], r["lin-ll"]]
    lines = [
        f"| speed [m/s] | walk | walk, k_ll = {w['k_ll']:.0f} | run | run, k_ll = {r['k_ll']:.0f}"
        " | flight [s] | flight, k_ll [s] |",
        "|---|---|---|---|---|---|---|",
    ]
    for i, speed in enumerate(result["speeds"]):
        cells = " | ".join(_cell(column[i]) for column in columns)
        lines.append(
            f"| {speed:.1f} | {cells} | {r['none'][i]['flight_time']:.3f} | "
            f"{r['lin-ll'][i]['flight_time']:.3f} |"
        )
    means = [_mean(column) for column in columns]
    lines.append(
        "| mean | " + " | ".join("-" if m is None else f"{m:.4f}" for m in means) + " | | |"
    )
    lines.append("")
    for gait, (plain, sprung) in (("walking", means[:2]), ("running", means[2:])):
        saving = (
            f"{100 * (1 - sprung / plain):.1f} %"
            if plain is not None and sprung is not None
            else "-"
        )
        lines.append(f"Mean c_T saved by the leg-leg spring, {gait}: {saving}")
    for label, walk_rows, run_rows in (
        ("without spring", w["none"], r["none"]),
        ("with springs", w["lin-ll"], r["lin-ll"]),
    ):
        speed = transition(walk_rows, run_rows)
        lines.append("")
        lines.append(
            f"Walk-run transition {label}: "
            + (f"{speed:.1f} m/s" if speed else "none in this speed range")
        )
    return "\n".join(lines) + "\n"


def figure(result: dict) -> Any:
    """c_T over speed, walking and running, with and without the spring."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for gait, style in (("walk", "-o"), ("run", "--s")):
        for key, label in (("none", "no spring"), ("lin-ll", "leg-leg spring")):
            rows = result[gait][key]
            x = [row["speed"] for row in rows if row["cost_of_transport"] is not None]
            y = [row["cost_of_transport"] for row in rows if row["cost_of_transport"] is not None]
            k = result[gait]["k_ll"]
            name = f"{gait}, {label}" + (f" (k_ll {k:.0f})" if key != "none" else "")
            ax.plot(x, y, style, label=name)
    ax.set_xlabel("speed [m/s]")
    ax.set_ylabel("cost of transport c_T [-]")
    ax.set_title("rabbit5: walking and running")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


if __name__ == "__main__":
    sys.exit(main())
