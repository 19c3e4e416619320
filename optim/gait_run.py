"""One speed as a run: optimize, verify, write the gait file (a failure goes beside it)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hzdwalk.hzd import GaitCase
from hzdwalk.hzd.gait_file import check_output_path, failed_result_path
from hzdwalk.hzd.gait_verification import VERIFICATION_STEPS, checks_passed
from hzdwalk.optim.exceptions import ConfigError
from hzdwalk.optim.gait_optimizer import GaitOptimizationResult, optimize_gait
from hzdwalk.optim.run_config import RunConfig


@dataclass(frozen=True)
class GaitRun:
    """What :func:`gait_run` did.

    Attributes:
        result: The optimization (``success`` after re-evaluation).
        checks: The verification record written into the gait file.
        path: The file written: the requested one, or ``NAME.failed.json`` beside it.
        defaulted: Spring parameters the config did not give (their start values used).
        beta: The spring parameters used, by name.
    """

    result: GaitOptimizationResult
    checks: dict[str, Any]
    path: Path
    defaulted: tuple[str, ...]
    beta: dict[str, float]

    @property
    def success(self) -> bool:
        """Optimized, verified and written to the requested path."""
        return self.result.success and checks_passed(self.checks)


def gait_run(config: RunConfig, out: str | Path, no_verify: bool = False) -> GaitRun:
    """Optimize the gait of ``config.speed`` with ``config``'s springs and write it.

    The output location is checked before the work; a gait that failed the optimization or
    its verification never replaces a file: it is written as ``NAME.failed.json``.

    Raises:
        ConfigError: No speed given.
    """
    if config.speed is None:
        raise ConfigError("speed", None, "give --speed V [m/s] (or speed = V in the config)")
    path = check_output_path(out)
    topology = config.spring_topology()
    values = config.beta_vector()
    beta = dict(zip(topology.parameters, values.tolist(), strict=True))
    settings = config.settings()
    evaluator = settings.evaluator(topology.couplings(values, settings.trunk_leg_sides))
    result = optimize_gait(evaluator, config.speed, None, settings.optimizer)
    case = GaitCase(
        settings.robot, evaluator.biped, result.params, evaluator.settings, config.speed,
        settings.n_theta,
    )  # fmt: skip
    checks = case.verification(0 if no_verify else VERIFICATION_STEPS)
    checks["optimizer"] = result.summary()
    defaulted = tuple(p for p in topology.parameters if p not in config.beta)
    good = result.success and checks_passed(checks)  # else it goes beside, never over
    run = GaitRun(result, checks, path if good else failed_result_path(path), defaulted, beta)
    case.save(run.path, checks)
    return run
