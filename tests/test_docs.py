"""The documentation names only what exists."""

from __future__ import annotations

import importlib
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def resolve(dotted: str) -> object:
    """Import the longest module prefix of a dotted name, then get the attributes."""
    parts = dotted.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            target: object = importlib.import_module(".".join(parts[:cut]))
        except ModuleNotFoundError:
            continue
        for name in parts[cut:]:
            target = getattr(target, name)
        return target
    raise ModuleNotFoundError(dotted)


def test_every_function_of_the_equation_index_exists():
    text = (ROOT / "docs" / "equations.md").read_text()
    names = set(re.findall(r"`((?:robot|hzd|optim|viz)\.[\w.]+)`", text))
    assert len(names) >= 25, "the index names the implementing functions"
    missing = []
    for name in sorted(names):
        try:
            resolve(f"hzdwalk.{name}")  # the index names them without the namespace
        except (ModuleNotFoundError, AttributeError):
            missing.append(name)
    assert not missing, f"docs/equations.md names what does not exist: {missing}"


LAYERS = {"robot": set(), "hzd": {"robot"}, "optim": {"robot", "hzd"}}
PACKAGES = ("biped", "robot", "hzd", "optim", "viz", "urdf")


def _imports(path: Path) -> set[str]:
    """The packages of hzdwalk a module imports, and any top-level import of their names."""
    import ast

    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        names = []
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module]
        elif isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        for name in names:
            parts = name.split(".")
            if parts[0] == "hzdwalk" and len(parts) > 1:
                found.add(parts[1])
            elif parts[0] in PACKAGES:
                found.add(f"top-level {parts[0]}")
    return found


def test_one_namespace_and_one_way_layering():
    """Every module imports the toolkit as hzdwalk.*; robot <- hzd <- optim, nothing upward
    (viz and the command line read every layer)."""
    problems = []
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            imported = _imports(path)
            top_level = {i for i in imported if i.startswith("top-level")}
            if top_level:
                problems.append(f"{path.relative_to(ROOT)} imports {sorted(top_level)}")
            allowed = LAYERS.get(package)
            if allowed is not None:
                upward = imported - allowed - {package} - top_level
                if upward:
                    problems.append(f"{path.relative_to(ROOT)} imports upward: {sorted(upward)}")
    assert not problems, problems


def test_make_demo_on_a_fresh_clone_says_what_it_does_before_each_silent_phase(tmp_path):
    """`make demo` without an environment: every quiet install step and the demo itself
    are announced (make -n lists the recipe without running it)."""
    import subprocess

    venv = tmp_path / "venv"
    listed = subprocess.run(
        ["make", "-n", "-C", str(ROOT), "demo", f"VENV={venv}"],
        capture_output=True, text=True, check=True, timeout=60,
    ).stdout.splitlines()  # fmt: skip
    commands = [line for line in listed if not line.startswith("make[")]
    silent = [
        i
        for i, line in enumerate(commands)
        if not line.startswith("echo") and ("--quiet" in line or line.endswith("biped demo"))
    ]
    assert len(silent) == 3, commands
    previous = -1
    for index in silent:
        said = [line for line in commands[previous + 1 : index] if line.startswith("echo")]
        assert any("make:" in line for line in said), (commands[index], said)
        previous = index
