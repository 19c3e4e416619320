"""Helper of several tests: the verification records of written gait files."""

from __future__ import annotations

import json
from pathlib import Path

from hzdwalk.hzd.gait_verification import checks_passed, verified


def _gait_files(folder: Path) -> list[Path]:
    files = []
    for path in sorted(folder.rglob("*.json")):
        data = json.loads(path.read_text())
        if isinstance(data, dict) and "alpha" in data and "theta_minus" in data:
            files.append(path)
    return files


def assert_gaits_verified(folder: Path, simulated: bool) -> int:
    """Every gait file below folder holds a feasible re-evaluation and a simulation record."""
    files = _gait_files(folder)
    assert files, f"no gait files below {folder}"
    for path in files:
        checks = json.loads(path.read_text())["checks"]
        assert checks["reevaluation"]["feasible"], path
        assert (
            checks["reevaluation"]["max_scaled_violation"] <= checks["reevaluation"]["tolerance"]
        ), path
        simulation = checks["simulation"]
        if simulated:
            assert simulation["success"], (path, simulation.get("reason"))
            assert simulation["relative_error_step_time"] < 1e-4, path
        else:
            assert simulation == {"skipped": True, "reason": "--no-verify"}, path
        assert verified(checks) == simulated and checks_passed(checks), path
    return len(files)
