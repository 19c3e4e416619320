"""The runs of the parameter studies and of the stability and energy analyses."""

from __future__ import annotations

import re
import time
from pathlib import Path
from typing import Any

from hzdwalk.optim.executors import make_executor
from hzdwalk.optim.inner_solve import InnerResult
from hzdwalk.optim.run_config import RunConfig, config_from_mapping
from hzdwalk.optim.spring_run import spring_run
from hzdwalk.optim.studies import Study, format_study, study_rows, variant_config


def _slug(label: str) -> str:
    return re.sub(r"[^a-z0-9]+", "_", label.lower()).strip("_")


def _nominal(base: RunConfig, folder: Path, no_verify: bool) -> dict[str, dict[str, Any]]:
    out = {}
    with make_executor(base.scheduler, base.workers) as executor:
        for topology in ("none", "lin-ll"):
            config = config_from_mapping({"topology": topology, "beta": {}}, base)
            run = spring_run(config, folder / "nominal" / topology, no_verify, executor)
            out[topology] = run[0].to_dict()
    return out


def run_sweep(study: Study, base: RunConfig, folder: Path, no_verify: bool) -> dict[str, Any]:
    """Both topologies for every variant; table beside the paper's values."""
    results: dict[str, dict[str, Any]] = {}
    started = time.perf_counter()
    with make_executor(base.scheduler, base.workers) as executor:  # one pool for all runs
        for variant in study.variants:
            for topology in ("none", "lin-ll"):
                where = folder / _slug(variant.label)
                config = variant_config(base, variant, where, topology)
                result, _ = spring_run(config, where / topology, no_verify, executor)
                results[f"{variant.label}/{topology}"] = result.to_dict()
    rows = study_rows(study, results, base.speeds)
    return {
        "study": study.name,
        "parameter": study.parameter,
        "figure": study.figure,
        "rows": rows,
        "speeds": list(base.speeds),
        "all_solved": all(g["success"] for r in results.values() for g in r["speeds"]),
        "table": format_study(study, rows, base.speeds),
        "wall_time": time.perf_counter() - started,
    }


def run_stability(base: RunConfig, folder: Path, no_verify: bool) -> dict[str, Any]:
    """Floquet multiplier and basin size vs speed, each point confirmed in full order."""
    started = time.perf_counter()
    nominal = _nominal(base, folder, no_verify)
    rows = []
    for topology, data in nominal.items():
        for gait in (g for g in data["speeds"] if g["success"]):
            case = InnerResult.from_dict(gait).gait_case(base.settings(), topology)
            e = case.evaluate()
            row = {
                "topology": topology,
                "speed": gait["speed"],
                "floquet_multiplier": e.floquet_multiplier,
                "basin_relative_size": e.basin_relative_size,
            }
            # inside the basin: L1- halfway from the orbit to the slow bound converges
            inside = 0.5 * (e.basin_L1_max - e.L1_minus) / e.L1_minus
            run = case.simulate(steps=4, perturbation=inside, evaluation=e)
            errors = [abs(s.L1_minus - e.L1_minus) for s in run.steps]
            row["inside_converges"] = bool(run.reason == "" and errors[-1] < errors[0])
            # outside: slower than the bound, the robot falls back before the impact
            outside = 1.2 * (e.basin_L1_max - e.L1_minus) / e.L1_minus - 0.05
            fall = case.simulate(steps=2, perturbation=outside, evaluation=e)
            row["outside_fails"] = not fall.success
            rows.append(row)
    return {
        "study": "stability",
        "all_solved": all(g["success"] for r in nominal.values() for g in r["speeds"]),
        "rows": rows,
        "nominal": nominal,
        "wall_time": time.perf_counter() - started,
    }


def run_energy(base: RunConfig, folder: Path, no_verify: bool) -> dict[str, Any]:
    """Specific energies, impact loss vs pendulum and resonance from the nominal results."""
    started = time.perf_counter()
    nominal = _nominal(base, folder, no_verify)
    rows, resonance = [], []
    for topology, data in nominal.items():
        for gait in (g for g in data["speeds"] if g["success"]):
            m = gait["metrics"]
            rows.append(
                {
                    "topology": topology,
                    "speed": gait["speed"],
                    **{
                        k: m[k]
                        for k in (
                            "cost_of_transport",
                            "e_mech_pos",
                            "e_mech_neg",
                            "e_imp",
                            "e_ela",
                            "e_stat",
                        )
                    },
                }
            )
            if topology == "lin-ll" and 0.6 - 1e-9 <= gait["speed"] <= 2.0 + 1e-9:
                ratio = m["double_step_frequency"] / m["swing_leg_eigenfrequency"]
                resonance.append({"speed": gait["speed"], "ratio": ratio})
    within = [abs(r["ratio"] - 1) <= 0.015 for r in resonance]
    return {
        "study": "energy",
        "all_solved": all(g["success"] for r in nominal.values() for g in r["speeds"]),
        "rows": rows,
        "resonance": resonance,
        "resonance_within_1.5_percent": f"{sum(within)}/{len(within)} speeds",
        "nominal": nominal,
        "wall_time": time.perf_counter() - started,
    }
