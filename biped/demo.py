"""The main job of ``make demo`` on the embedded local default.

Until the optimizer exists this loads the bundled robot, prints its model and the physics
self-check, and writes the summary to ``OUT/robot.json`` (atomically).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from biped.report import format_summary, robot_summary


def write_json_atomic(path: Path, data: object) -> None:
    """Write JSON via a temporary file and rename, so a crash never leaves half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(data, indent=2) + "\n")
    tmp.replace(path)


def run_demo(out: str) -> int:
    """Run the demo and write its outputs below ``out``; returns the exit code."""
    summary = robot_summary("bauer2015")
    print(format_summary(summary))
    target = Path(out) / "robot.json"
    write_json_atomic(target, summary)
    print(f"wrote {target}")
    return 0 if summary["consistency"]["success"] else 1
