"""``biped evaluate`` and ``biped simulate``: a gait file's metrics and its full-order check."""

from __future__ import annotations

import argparse
import json
from typing import Any

from hzdwalk.biped.arguments import integer_in, number_between, positive_number_up_to
from hzdwalk.hzd import GaitCase
from hzdwalk.hzd.full_order_simulation import KD, KP
from hzdwalk.hzd.gait_evaluation import CONSTRAINT_MEANING, EQUALITY_CONSTRAINTS
from hzdwalk.hzd.gait_verification import simulation_report
from hzdwalk.hzd.limits import MAX_KD, MAX_KP, MAX_STEPS

_SHOWN = [
    ("cost_of_transport", "cost of transport c_T (Eq. 75)", "-"),
    ("speed", "speed", "m/s"),
    ("step_length", "step length r2x(theta-)", "m"),
    ("step_time", "step time", "s"),
    ("double_step_frequency", "double-step frequency", "Hz"),
    ("swing_leg_eigenfrequency", "swing-leg eigenfrequency (Eq. 89)", "Hz"),
    ("theta_plus", "theta+ (URDF; paper theta+ - pi)", "rad"),
    ("theta_minus", "theta- (URDF; paper theta- - pi)", "rad"),
    ("delta0", "delta0 (Eq. 67)", "-"),
    ("floquet_multiplier", "Floquet multiplier delta0^2 (Eq. 70)", "-"),
    ("L1_minus", "L1-* fixed point (Eq. 69)", "kg m^2/s"),
    ("basin_relative_size", "basin of attraction s_B (Eq. 71)", "-"),
    ("e_mech_pos", "e+_mech (Eq. 83)", "-"),
    ("e_mech_neg", "e-_mech (Eq. 84)", "-"),
    ("e_imp", "e_imp (Eq. 85)", "-"),
    ("e_ela", "e_ela (Eq. 86)", "-"),
    ("e_stat", "e_stat (Eq. 87)", "-"),
]


def evaluation_report(case: GaitCase) -> dict[str, Any]:
    """Metrics of a gait case as a JSON-ready dict."""
    evaluation = case.evaluate()
    report = evaluation.metrics()
    report["alpha_invariance_deviation"] = case.alpha_deviation
    report["robot"] = case.robot
    return report


def _format(value: Any) -> str:
    return "-" if value is None else f"{value:.6g}" if isinstance(value, float) else str(value)


def run_evaluate(args: argparse.Namespace) -> int:
    """Print all metrics of a gait file."""
    case = GaitCase.from_file(args.gait)
    report = evaluation_report(case)
    if args.json:
        print(json.dumps(report, indent=2))
        return 0 if report["feasible"] else 1
    print(f"gait {args.gait}  robot {case.robot}")
    for key, label, unit in _SHOWN:
        print(f"  {label:<40} {_format(report[key]):>14} {unit}")
    print(f"  {'alpha_0, alpha_1 vs impact invariance':<40} {case.alpha_deviation:>14.3g} rad")
    print("  constraints (satisfied: = 0 for equalities, <= 0 otherwise):")
    for name, value in report["constraints"].items():
        kind = "=" if name in EQUALITY_CONSTRAINTS else "<="
        print(f"    {name:<22} {kind:>2} 0 : {value:>12.5g}   {CONSTRAINT_MEANING[name]}")
    print(f"  feasible: {report['feasible']}")
    for reason in report["reasons"]:
        print(f"    - {reason}")
    return 0 if report["feasible"] else 1


def run_simulate(args: argparse.Namespace) -> int:
    """Simulate a gait file in full order and compare with its HZD orbit."""
    case = GaitCase.from_file(args.gait)
    evaluation = case.evaluate()
    result = case.simulate(args.steps, args.perturb, evaluation, kp=args.kp, kd=args.kd)
    report = simulation_report(result, evaluation, case.biped.total_mass * case.biped.gravity)
    if args.json:
        print(json.dumps(report, indent=2))
        return 0 if result.success else 1
    h = report["hzd"]
    print(f"gait {args.gait}: {args.steps} steps, L1+ perturbed by {args.perturb:+g} (relative)")
    print(
        f"  HZD orbit: step time {h['step_time']:.6g} s, L1-* {h['L1_minus']:.6g} kg m^2/s, "
        f"Floquet multiplier {h['floquet_multiplier']:.4g}"
    )
    print(
        "  step  L1- [kg m^2/s]  step time [s]  step length [m]  max|y| [rad]  min F1z [N]  "
        "max|F1x/F1z| [-]  violations"
    )
    for s in report["steps"]:
        violations = ", ".join(s["violations"]) or "-"
        print(
            f"  {s['index']:>4}  {s['L1_minus']:<15.6g} {s['step_time']:<14.6g} "
            f"{s['step_length']:<16.5g} {s['max_output_error']:<13.2e} "
            f"{s['min_normal_force']:<12.4g} {s['max_friction_ratio']:<17.4g} {violations}"
        )
    print("  (y: output error of the virtual constraints; F1: ground force on the stance foot)")
    verdict = "OK" if result.success else "FAILED: " + (result.reason or "contact violated")
    print(f"  result: {verdict}")
    return 0 if result.success else 1


def add_commands(subparsers: argparse._SubParsersAction) -> None:
    """Register ``evaluate`` and ``simulate``."""
    evaluate = subparsers.add_parser("evaluate", help="print all metrics of a gait file")
    evaluate.add_argument("gait", help="gait file (JSON)")
    evaluate.add_argument("--json", action="store_true", help="print one JSON object")
    evaluate.set_defaults(handler=run_evaluate)
    sim = subparsers.add_parser("simulate", help="full-order closed-loop simulation of a gait")
    sim.add_argument("gait", help="gait file (JSON)")
    sim.add_argument(
        "--steps",
        type=integer_in(1, MAX_STEPS),
        default=5,
        help=f"number of steps, 1..{MAX_STEPS} (default 5)",
    )
    sim.add_argument(
        "--perturb",
        type=number_between(-1.0, 1.0),
        default=0.0,
        help="relative perturbation of L1 at the start, along the zero dynamics",
    )
    sim.add_argument(
        "--kp",
        type=positive_number_up_to(MAX_KP),
        default=KP,
        help=f"K_P of Eq. 55 [1/s^2] ({KP:g}; at most {MAX_KP:g})",
    )
    sim.add_argument(
        "--kd",
        type=positive_number_up_to(MAX_KD),
        default=KD,
        help=f"K_D of Eq. 55 [1/s] ({KD:g}; at most {MAX_KD:g})",
    )
    sim.add_argument("--json", action="store_true", help="print one JSON object")
    sim.set_defaults(handler=run_simulate)
