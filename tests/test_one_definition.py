"""Each physical quantity is defined once in the package: the list, and a scan that fails
when a second definition appears.

``DEFINITIONS`` names where each quantity is written. The scan reads every function and
method of the package (its syntax tree): one whose name says it computes one of these
quantities must be the definition, an interface whose body calls the definition, or one
of the independent references (Pinocchio's rigid-body algorithms on the full model, the
geometry's load-time check, the full-order simulation's actuator model), each listed here
with why it may exist.
"""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

#: Quantity -> its one definition, ``module:qualified name``.
DEFINITIONS = {
    "stance kinematics and dynamics": "hzd.orbit_model:OrbitModel.stance",
    "plastic impact and leg relabeling": "hzd.orbit_model:OrbitModel.impact",
    "impact-invariance completion": "hzd.impact_invariance:complete",
    "virtual constraints on a sample": "hzd.orbit_model:OrbitModel.sample_input",
    "running integrals of the zero dynamics": "hzd.orbit_model:OrbitModel.trapezoid_step",
    "periodic orbit of the zero dynamics": "hzd.orbit_model:OrbitModel.orbit_closure",
    "phase rate and L1": "hzd.orbit_model:OrbitModel.phase_rate",
    "torques, ground force and power": "hzd.orbit_model:OrbitModel.sample_forces",
    "electric energy of a step": "hzd.orbit_model:OrbitModel.step_energy",
    "c_T, speed and the optimizer's objective": "hzd.orbit_model:OrbitModel.step_metrics",
    "spring law": "robot.elastic_coupling:power_law_torque",
    "spring potential": "robot.elastic_coupling:power_law_energy",
    "constraint rows": "hzd.constraint_set:constraint_rows",
    "basin of attraction": "hzd.gait_evaluator:GaitEvaluator._basin",
}

#: Function names that say "this computes one of the quantities" -> where such a function
#: may be, with what it must call or read (None: an independent reference, with the
#: reason).
ALLOWED = {
    "impact": {
        "hzd.orbit_model:OrbitModel.impact": "definition",
        "robot.planar_biped:PlanarBiped.impact": None,  # Pinocchio on the full model
    },
    "completion": {"hzd.orbit_model:OrbitModel.completion": "complete"},
    "complete": {"hzd.impact_invariance:complete": "definition"},
    "impact_invariant": {"hzd.gait_parameters:impact_invariant": "complete"},
    "complete_batch": {"hzd.gait_parameters:complete_batch": "complete"},
    "power_law_torque": {"robot.elastic_coupling:power_law_torque": "definition"},
    "power_law_energy": {"robot.elastic_coupling:power_law_energy": "definition"},
    "spring_torque": {
        "hzd.orbit_model:OrbitModel.spring_torque": "power_law_torque",
        "robot.elastic_coupling:PassiveElements.spring_torque": "torque",
    },
    "spring_energy": {
        "hzd.orbit_model:OrbitModel.spring_energy": "power_law_energy",
        "robot.elastic_coupling:PassiveElements.spring_energy": "energy",
    },
    "torque": {
        "robot.elastic_coupling:PowerLawSpring.torque": "power_law_torque",
        "robot.elastic_coupling:PassiveElements.torque": "spring_torque",
    },
    "energy": {"robot.elastic_coupling:PowerLawSpring.energy": "power_law_energy"},
    "stance": {"hzd.orbit_model:OrbitModel.stance": "definition"},
    "stance_terms": {"robot.planar_biped:PlanarBiped.stance_terms": None},  # Pinocchio
    "stance_dynamics": {"robot.planar_biped:PlanarBiped.stance_dynamics": None},  # Pinocchio
    "bias": {"robot.planar_chain:PlanarChain.bias": None},  # the geometry's load check
    "zero_dynamics": {},
    "virtual_constraints": {},
    "sample_input": {"hzd.orbit_model:OrbitModel.sample_input": "definition"},
    "phase_rate": {"hzd.orbit_model:OrbitModel.phase_rate": "definition"},
    "orbit_closure": {"hzd.orbit_model:OrbitModel.orbit_closure": "definition"},
    "trapezoid_step": {"hzd.orbit_model:OrbitModel.trapezoid_step": "definition"},
    "time_step": {"hzd.orbit_model:OrbitModel.time_step": "trapezoid_step"},
    "sample_forces": {"hzd.orbit_model:OrbitModel.sample_forces": "definition"},
    "ground_force": {"robot.planar_biped:PlanarBiped.ground_force": None},  # Pinocchio
    "step_energy": {"hzd.orbit_model:OrbitModel.step_energy": "definition"},
    "energies": {},
    "step_metrics": {"hzd.orbit_model:OrbitModel.step_metrics": "definition"},
    "cost_of_transport": {
        "optim.gait_optimizer:GaitOptimizationResult.cost_of_transport": "reads cost_of_transport",
        "optim.running_optimizer:RunningOptimizationResult.cost_of_transport": "reads values",
    },
    "electric_power": {
        "robot.actuator_model:ActuatorModel.electric_power": None,  # full-order simulation
    },
    "constraint_rows": {"hzd.constraint_set:constraint_rows": "definition"},
}

PACKAGE_FOLDERS = ("robot", "hzd", "optim", "viz", "biped", "urdf")


def _functions() -> list[tuple[str, str, ast.AST]]:
    """(module, qualified name, node) of every function and method of the package."""
    root = Path(__file__).resolve().parents[1]  # the repository: one folder per layer
    found = []
    for folder in PACKAGE_FOLDERS:
        for path in sorted((root / folder).rglob("*.py")):
            module = ".".join(path.relative_to(root).with_suffix("").parts)
            tree = ast.parse(path.read_text(encoding="utf-8"))
            for node in tree.body:
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    found.append((module, node.name, node))
                elif isinstance(node, ast.ClassDef):
                    for item in node.body:
                        if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef)):
                            found.append((module, f"{node.name}.{item.name}", item))
    return found


def _calls(node: ast.AST) -> set[str]:
    """Names of what a function's body calls (plain and attribute calls)."""
    names = set()
    for sub in ast.walk(node):
        if isinstance(sub, ast.Call):
            target = sub.func
            if isinstance(target, ast.Name):
                names.add(target.id)
            elif isinstance(target, ast.Attribute):
                names.add(target.attr)
    return names


@pytest.mark.parametrize("quantity", sorted(DEFINITIONS))
def test_each_quantity_has_its_definition(quantity):
    module, name = DEFINITIONS[quantity].split(":")
    value = importlib.import_module(f"hzdwalk.{module}")
    for part in name.split("."):
        value = getattr(value, part)
    assert callable(value), f"{quantity}: {DEFINITIONS[quantity]} is not a function"


def test_no_second_definition_in_the_package():
    """A function named for a quantity is its definition, an interface that calls the
    definition, or a listed reference; anything else is a second definition."""
    seen: dict[str, set[str]] = {name: set() for name in ALLOWED}
    problems = []
    for module, qualified, node in _functions():
        name = qualified.split(".")[-1]
        if name not in ALLOWED:
            continue
        where = f"{module}:{qualified}"
        seen[name].add(where)
        if where not in ALLOWED[name]:
            problems.append(f"{where}: a second definition of {name!r}?")
            continue
        must = ALLOWED[name][where]
        if must and must.startswith("reads "):
            read = {a.attr for a in ast.walk(node) if isinstance(a, ast.Attribute)}
            if must.split()[1] not in read:
                problems.append(f"{where} does not read {must.split()[1]!r}: written again?")
        elif must not in (None, "definition") and must not in _calls(node):
            problems.append(f"{where} does not call {must!r}: written again?")
    assert not problems, "\n".join(problems)
    for name, places in ALLOWED.items():
        missing = set(places) - seen[name]
        assert not missing, f"listed but gone (update the list): {sorted(missing)}"


def test_the_definitions_are_the_listed_places():
    """Every definition of DEFINITIONS is also the 'definition' entry of the scan."""
    definitions = {
        w for places in ALLOWED.values() for w, k in places.items() if k == "definition"
    }
    for quantity, where in DEFINITIONS.items():
        if where.split(":")[1].split(".")[-1] in ALLOWED:
            assert where in definitions, f"{quantity}: {where} not marked as the definition"
