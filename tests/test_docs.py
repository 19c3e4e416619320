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
            resolve(name)
        except (ModuleNotFoundError, AttributeError):
            missing.append(name)
    assert not missing, f"docs/equations.md names what does not exist: {missing}"
