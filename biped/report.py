"""Human-readable and JSON summaries of a loaded robot."""

from __future__ import annotations

import math
from typing import Any

from hzdwalk.robot import load_biped
from hzdwalk.robot.consistency_check import check_consistency


def robot_summary(robot: str) -> dict[str, Any]:
    """Model facts and the physics self-check of a robot, as plain data.

    Args:
        robot: Bundled name, example-robot-data name, or URDF path.
    """
    biped = load_biped(robot)
    model, d = biped.model, biped.description
    bodies = []
    for j in range(1, model.njoints):
        inertia = model.inertias[j]
        if inertia.mass > 0:
            bodies.append(
                {
                    "joint": model.names[j],
                    "mass": inertia.mass,
                    "com_from_joint": [inertia.lever[0], inertia.lever[2]],
                    "pitch_inertia_about_com": inertia.inertia[1, 1],
                }
            )
    report = check_consistency(biped)
    return {
        "robot": biped.name,
        "urdf": str(biped.urdf_path),
        "total_mass": biped.total_mass,
        "base_joints": list(d.base_joints),
        "actuated_joints": list(d.actuated_joints),
        "feet": list(d.feet),
        "urdf_changes": list(biped.urdf_notes),
        "stance_coordinates": [*d.actuated_joints, d.base_joints[2]],
        "leg_swap": list(d.swap),
        "theta_coefficients": list(d.theta),
        "folded_joints": list(biped.folded_joints),
        "transmissions": {
            joint: {
                "gear_ratio": ratio,
                "rotor_inertia": inertia,
                "reflected_inertia": ratio**2 * inertia,
            }
            for joint, (ratio, inertia) in biped.transmissions.items()
        },
        "bodies": bodies,
        "consistency": {
            "min_mass_eigenvalue": report.min_mass_eigenvalue,
            "energy_drift": report.energy_drift,
            "duration": report.duration,
            "impact_momentum_residual": report.impact_momentum_residual,
            "impact_foot_velocity": report.impact_foot_velocity,
            "success": report.success(),
        },
    }


def format_summary(summary: dict[str, Any]) -> str:
    """Text rendering of :func:`robot_summary`."""
    c = summary["consistency"]
    folded = set(summary.get("folded_joints", ()))  # toolkit angle = -URDF angle
    theta = " + ".join(
        f"{-coef if name in folded else coef:g}*{name}"
        for coef, name in zip(
            summary["theta_coefficients"], summary["stance_coordinates"], strict=True
        )
        if coef
    ).replace("+ -", "- ")
    lines = [
        f"robot {summary['robot']}  ({summary['urdf']})",
        f"  total mass            {summary['total_mass']:.4f} kg",
        f"  planar base           {', '.join(summary['base_joints'])}",
        f"  actuated joints       {', '.join(summary['actuated_joints'])}",
        f"  feet                  {summary['feet'][0]} (stance), {summary['feet'][1]} (swing)",
        f"  stance coordinates q  ({', '.join(summary['stance_coordinates'])})  URDF angles [rad]",
        f"  theta (URDF)          {theta}   (paper: theta + pi)",
        f"  leg swap at impact    q+ = q-[{summary['leg_swap']}]",
        *(f"  URDF read as          {note}" for note in summary["urdf_changes"]),
        *(
            f"  transmission          {joint}: N = {t['gear_ratio']:g}, rotor "
            f"{t['rotor_inertia']:g} kg m^2 -> reflected N^2 J_m = "
            f"{t['reflected_inertia']:.4g} kg m^2"
            for joint, t in summary["transmissions"].items()
        ),
        "  bodies:",
    ]
    for body in summary["bodies"]:
        lines.append(
            f"    {body['joint']:<12} m = {body['mass']:7.3f} kg   "
            f"CoM (x, z) = ({body['com_from_joint'][0]:+.3f}, {body['com_from_joint'][1]:+.3f}) m"
            f"   J = {body['pitch_inertia_about_com']:.3f} kg m^2"
        )
    verdict = "OK" if c["success"] else "FAILED"
    lines += [
        f"  physics self-check    {verdict}",
        f"    mass matrix min eigenvalue      {c['min_mass_eigenvalue']:.4g} kg m^2",
        f"    energy drift, {c['duration']:g} s passive     {c['energy_drift']:.2e} (relative)",
        f"    impact: L about foot 2 change   {c['impact_momentum_residual']:.2e} (relative)",
        f"    impact: foot 2 speed after      {c['impact_foot_velocity']:.2e} m/s",
    ]
    if not math.isfinite(c["energy_drift"]):
        lines.append("    (passive integration failed)")
    return "\n".join(lines)
