"""The main job of ``make demo`` on the embedded local default.

Loads the bundled robot and prints its model with the physics self-check, then evaluates a
simple symmetric gait by HZD quadrature and confirms it with the full-order simulation.
Outputs (atomically written) go below ``OUT``.
"""

from __future__ import annotations

from pathlib import Path

from biped.gait_commands import simulation_report
from biped.report import format_summary, robot_summary
from hzd import GaitCase, ModelSettings, symmetric_gait, write_json_atomic
from robot import load_biped


def run_demo(out: str) -> int:
    """Run the demo and write its outputs below ``out``; returns the exit code."""
    folder = Path(out)
    summary = robot_summary("bauer2015")
    print(format_summary(summary))
    write_json_atomic(folder / "robot.json", summary)

    biped = load_biped("bauer2015")
    case = GaitCase("bauer2015", biped, symmetric_gait(biped, 0.2, -0.1), ModelSettings())
    evaluation = case.evaluate()
    run = case.simulate(steps=3, evaluation=evaluation)
    report = simulation_report(case, run, evaluation.metrics())
    case.save(folder / "reference_gait.json", evaluation, checks={"simulation": report})
    print(
        f"\nreference gait (symmetric, not optimized): speed {evaluation.speed:.3f} m/s, "
        f"c_T {evaluation.cost_of_transport:.4f}, Floquet multiplier "
        f"{evaluation.floquet_multiplier:.3f}, feasible {evaluation.feasible}"
    )
    last = run.steps[-1]
    print(
        f"full-order simulation, {len(run.steps)} steps: step time {last.step_time:.6f} s "
        f"(HZD {evaluation.step_time:.6f}), L1- {last.L1_minus:.5f} "
        f"(HZD {evaluation.L1_minus:.5f}), {'OK' if run.success else run.reason}"
    )
    print(f"wrote {folder / 'robot.json'} and {folder / 'reference_gait.json'}")
    ok = summary["consistency"]["success"] and evaluation.feasible and run.success
    return 0 if ok else 1
