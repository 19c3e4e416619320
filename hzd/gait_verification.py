"""Verification records of a gait: re-evaluation and a short full-order simulation.

Every gait file a command writes carries both records under ``checks``: the re-evaluation
of the stored gait (feasible, largest scaled violation, tolerance) and the closed-loop
simulation of a few steps (contact conditions, step time and L1- against the HZD orbit),
or, with ``--no-verify``, a record saying the simulation was skipped.
"""

from __future__ import annotations

from typing import Any

from hzdwalk.hzd.full_order_simulation import SimulationResult
from hzdwalk.hzd.gait_evaluation import GaitEvaluation

SKIPPED = {"skipped": True, "reason": "--no-verify"}
#: Full-order steps simulated to verify every gait file a command writes.
VERIFICATION_STEPS = 2


def simulation_report(
    result: SimulationResult, evaluation: GaitEvaluation, weight: float
) -> dict[str, Any]:
    """JSON-ready summary of a full-order simulation beside the HZD prediction.

    Args:
        result: The simulation.
        evaluation: The HZD evaluation of the simulated gait.
        weight: The robot's weight m g [N] (for each step's cost of transport).
    """
    hzd = evaluation.metrics()
    steps = []
    for s in result.steps:
        distance = weight * s.step_length if s.step_length else float("nan")
        steps.append(
            {
                "index": s.index,
                "completed": s.completed,
                "L1_minus": s.L1_minus,
                "step_time": s.step_time,
                "step_length": s.step_length,
                "max_output_error": s.max_output_error,
                "min_normal_force": s.min_normal_force,
                "max_friction_ratio": s.max_friction_ratio,
                "impulse": list(s.impulse),
                "swing_foot_height_at_impact": s.swing_foot_height,
                "cost_of_transport": s.energy / distance,
                "violations": list(s.violations),
            }
        )
    return {
        "success": result.success,
        "reason": result.reason,
        "hzd": {
            k: hzd[k] for k in ("step_time", "L1_minus", "floquet_multiplier", "cost_of_transport")
        },
        "steps": steps,
    }


def verification_record(
    evaluation: GaitEvaluation, run: SimulationResult | None, weight: float
) -> dict[str, Any]:
    """The checks of a gait as a JSON record: a pure function of its evaluation and run.

    Args:
        evaluation: A fresh evaluation of the gait.
        run: Its full-order simulation (:meth:`hzd.GaitCase.verification` runs it), or None
            when it was skipped on request or there is no orbit to simulate.
        weight: The robot's weight m g [N].

    Returns:
        ``{"reevaluation": {...}, "simulation": {...}}``; the simulation record has
        ``success`` and the relative errors of step time and L1- against the orbit.
    """
    checks: dict[str, Any] = {
        "reevaluation": {
            "feasible": evaluation.feasible,
            "max_scaled_violation": evaluation.max_violation,
            "tolerance": evaluation.tolerance,
        }
    }
    if not evaluation.orbit_exists:
        checks["simulation"] = {"success": False, "reason": "no periodic orbit to simulate"}
    elif run is None:
        checks["simulation"] = dict(SKIPPED)
    else:
        report = simulation_report(run, evaluation, weight)
        last = run.steps[-1]
        report["relative_error_step_time"] = abs(last.step_time / evaluation.step_time - 1)
        report["relative_error_L1_minus"] = abs(last.L1_minus / evaluation.L1_minus - 1)
        checks["simulation"] = report
    return checks


def verified(checks: dict[str, Any]) -> bool:
    """True when a record shows a feasible re-evaluation and a successful simulation."""
    simulation = checks.get("simulation", {})
    return (
        bool(checks.get("reevaluation", {}).get("feasible")) and simulation.get("success") is True
    )


def checks_passed(checks: dict[str, Any]) -> bool:
    """:func:`verified`, or feasible with the simulation skipped on request (``--no-verify``)."""
    simulation = checks.get("simulation", {})
    feasible = bool(checks.get("reevaluation", {}).get("feasible"))
    return verified(checks) or (feasible and simulation.get("skipped") is True)
