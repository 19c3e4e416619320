"""The main job of ``make demo`` on the embedded local default (a local process pool).

1. Loads the bundled robot and prints its model with the physics self-check.
2. The paper's headline comparison at reduced but honest scale: the motion optimized at the
   ten speeds 0.4, ..., 2.2 m/s without spring and with a linear leg-leg spring fixed at
   ``DEMO_K_LL`` (the optimum our ``biped springs --topology lin-ll`` found; the paper's is
   940 N m/rad), every gait re-evaluated, the mean c_T of both beside the paper's.
3. Every gait re-evaluated and checked by a two-step full-order simulation.
Outputs (written atomically) go below ``OUT``: robot.json, summary.json, gaits/*.json.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from hzdwalk.biped.report import format_summary, robot_summary
from hzdwalk.hzd import GaitCase, write_json_atomic
from hzdwalk.hzd.gait_file import gait_file_name
from hzdwalk.hzd.gait_verification import VERIFICATION_STEPS
from hzdwalk.optim.executors import make_executor
from hzdwalk.optim.run_settings import PAPER_SPEEDS, RunSettings
from hzdwalk.optim.spring_optimizer import ProgressReporter, SpeedGrid, mean_cost
from hzdwalk.optim.spring_topologies import get_topology
from hzdwalk.viz import orbit_playback
from hzdwalk.viz.figures import make_figures, write_index

#: Leg-leg stiffness used by the demo [N m/rad]: our pattern-search optimum (docs/results.md).
DEMO_K_LL = 928.0


def step(line: str) -> None:
    """A progress line on stderr (the results go to stdout)."""
    print(f"demo: {line} ...", file=sys.stderr, flush=True)


def run_demo(out: str, workers: int | None = None, no_verify: bool = False) -> int:
    """Run the demo and write its outputs below ``out``; returns the exit code."""
    folder = Path(out)
    started = time.perf_counter()
    summary = robot_summary("bauer2015")
    print(format_summary(summary))
    write_json_atomic(folder / "robot.json", summary)

    settings = RunSettings()
    rows = {}
    step(f"optimizing {2 * len(PAPER_SPEEDS)} gaits: {len(PAPER_SPEEDS)} speeds, without "
         f"spring and with k_ll = {DEMO_K_LL:g} N m/rad")  # fmt: skip
    progress = ProgressReporter("demo: gaits")
    try:
        with make_executor(workers=workers) as executor:
            for name, beta in (("none", np.array([])), ("lin-ll", np.array([DEMO_K_LL]))):
                grid = SpeedGrid(
                    get_topology(name), settings, PAPER_SPEEDS, executor, None, progress
                )
                rows[name] = grid.first_gaits(beta)
    finally:
        progress.close()
    print(f"\nspeed [m/s]   c_T w/o spring   c_T lin. l_l (k = {DEMO_K_LL:.0f} N m/rad)")
    for v in PAPER_SPEEDS:
        a, b = rows["none"][v], rows["lin-ll"][v]
        print(f"   {v:4.1f}        {a.cost_of_transport:8.4f}         {b.cost_of_transport:8.4f}")
    mean_without, mean_with = mean_cost(rows["none"]), mean_cost(rows["lin-ll"])
    saving = 1.0 - mean_with / mean_without
    print(f"   mean        {mean_without:8.4f}         {mean_with:8.4f}   saving {saving:.1%}")
    paper_without, paper_with = get_topology("none").paper_cost, get_topology("lin-ll").paper_cost
    print(
        f"   paper       {paper_without:8.4f}         {paper_with:8.4f}   "
        f"saving {1.0 - paper_with / paper_without:.1%}"
    )

    files, simulated = {}, []
    if not no_verify:
        step(f"verifying the {2 * len(PAPER_SPEEDS)} gaits (full-order simulation, two steps)")
    for name, gaits in rows.items():
        for v, result in gaits.items():
            case = result.gait_case(settings, name)
            path = folder / "gaits" / gait_file_name(name, v, decimals=1)
            checks = case.verification(0 if no_verify else VERIFICATION_STEPS)
            case.save(path, checks)
            files[f"{name}@{v:g}"] = str(path)
            if not no_verify:
                simulated.append(checks["simulation"])
    if simulated:
        ok = sum(bool(sim["success"]) for sim in simulated)
        worst = max(sim.get("relative_error_step_time", 0.0) for sim in simulated)
        print(
            f"\nfull-order check (2 steps each): {ok}/{len(simulated)} gaits OK, largest step "
            f"time error against the HZD orbit {worst:.1e}"
        )
    all_ok = all(r.success for g in rows.values() for r in g.values())
    all_ok = all_ok and all(sim["success"] for sim in simulated)
    figures_folder = folder / "figures"
    for name, gaits in rows.items():
        write_json_atomic(
            folder / name / f"springs_{name}.json",
            {
                "topology": name,
                "beta": {"k_ll": DEMO_K_LL} if name == "lin-ll" else {},
                "speeds": [gaits[v].to_dict() for v in PAPER_SPEEDS],
                "settings": {"settings": settings.to_dict()},
            },
        )
    step("drawing the figures and the playbacks")
    figures = make_figures(folder, figures_folder)
    playbacks = []
    for name in rows:
        case = GaitCase.from_file(folder / "gaits" / f"{name}_v1.2.json")
        playbacks.append(
            orbit_playback(case, case.evaluate(), 4, figures_folder / f"playback_{name}_v1.2.html")
        )
    index = write_index(figures_folder, figures, playbacks)
    print(
        f"\nwrote {len(figures)} figures, {len(playbacks)} playbacks and {index} "
        "(open it in a browser; the playbacks need no server)"
    )
    write_json_atomic(
        folder / "summary.json",
        {
            "k_ll": DEMO_K_LL,
            "speeds": list(PAPER_SPEEDS),
            "cost_of_transport": {
                n: [rows[n][v].cost_of_transport for v in PAPER_SPEEDS] for n in rows
            },
            "mean_cost_of_transport": {"none": mean_without, "lin-ll": mean_with},
            "paper": {"none": paper_without, "lin-ll": paper_with},
            "all_verified": all_ok,
            "gait_files": files,
            "wall_time": time.perf_counter() - started,
        },
    )
    print(
        f"wrote {folder}/robot.json, summary.json and {len(files)} gait files "
        f"in {time.perf_counter() - started:.0f} s"
    )
    return 0 if summary["consistency"]["success"] and all_ok else 1
