"""Run configurations: TOML files and command-line options, validated with clear errors.

Example ``run.toml``::

    robot = "bauer2015"
    topology = "lin-ll"
    speeds = [0.4, 0.6, 0.8]
    mu0 = 0.6
    tol_mesh = 1e-5
    workers = 2
    out = "out/springs"

    [beta]
    k_ll = 800.0

    [optimizer]
    method = "SLSQP"
    max_iterations = 300
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from hzdwalk.hzd.gait_evaluator import MU0_BAUER2015
from hzdwalk.hzd.limits import MAX_DEGREE, MAX_N_THETA
from hzdwalk.optim.config_types import check_flag, check_integer, check_number, check_text
from hzdwalk.optim.exceptions import ConfigError
from hzdwalk.optim.gait_optimizer import OptimizerOptions
from hzdwalk.optim.run_settings import PAPER_SPEEDS, RunSettings, validate_speeds
from hzdwalk.optim.spring_optimizer import SEARCHES
from hzdwalk.optim.spring_topologies import TRUNK_LEG_SIDES, get_topology
from hzdwalk.robot import C_STAT_BAUER2015

_OPTIMIZER_KEYS = {f.name for f in fields(OptimizerOptions)}


@dataclass(frozen=True)
class RunConfig:
    """A scripted optimization run (one speed, a spring topology, or Table 3).

    Attributes:
        robot: Bundled robot name or URDF path.
        topology: Spring topology name (Table 3 row).
        beta: Spring parameters by name (start of the search, or fixed for ``optimize``).
        speed: Single target speed for ``optimize`` [m/s].
        speeds: Speeds of the mean c_T [m/s].
        mu0, c_stat, damping, n_theta, degree: Physics and grid, see :class:`RunSettings`.
        tol_mesh: Pattern-search TolMesh (scaled parameters).
        mesh: Initial pattern-search mesh (scaled parameters).
        speed_continuation: Improve the gaits of the start and the best beta by
            continuation over neighbouring speeds.
        max_polls: Limit on pattern-search polls.
        workers: Local worker processes (None: all cores).
        scheduler: Dask scheduler address, or None for local.
        out: Output path (file for ``optimize``, folder otherwise).
        resume: Continue from the checkpoint in ``out``.
        optimizer: Single-speed optimizer options.
        trunk_leg_sides: Reading of the one-sided trunk-leg parameters, see
            :class:`RunSettings`.
        search: Outer search over the springs, ``"global"`` or ``"pattern"``
            (:func:`optim.spring_optimizer.optimize_springs`).
    """

    robot: str = "bauer2015"
    topology: str = "none"
    beta: dict[str, float] = field(default_factory=dict)
    speed: float | None = None
    speeds: tuple[float, ...] = PAPER_SPEEDS
    mu0: float = MU0_BAUER2015
    c_stat: float = C_STAT_BAUER2015
    damping: float = 0.0
    n_theta: int = 401
    degree: int = 11
    tol_mesh: float = 1e-5
    mesh: float = 0.25
    speed_continuation: bool = True
    max_polls: int = 500
    workers: int | None = None
    scheduler: str | None = None
    out: str | None = None
    resume: bool = False
    optimizer: OptimizerOptions = field(default_factory=OptimizerOptions)
    trunk_leg_sides: str = TRUNK_LEG_SIDES[0]
    search: str = "global"

    def __post_init__(self) -> None:
        for name in ("robot", "topology", "search", "trunk_leg_sides"):
            check_text(name, getattr(self, name))
        for name in ("scheduler", "out"):
            check_text(name, getattr(self, name), optional=True)
        for name in ("speed_continuation", "resume"):
            check_flag(name, getattr(self, name))
        check_integer("max_polls", self.max_polls, 1)
        check_integer("workers", self.workers, 1, optional=True)
        check_integer("n_theta", self.n_theta, 11, high=MAX_N_THETA)
        check_integer("degree", self.degree, 3, high=MAX_DEGREE)
        for name in ("mu0", "tol_mesh", "mesh"):
            check_number(name, getattr(self, name), 0.0, strict=True)
        for name in ("c_stat", "damping"):
            check_number(name, getattr(self, name), 0.0)
        if self.speed is not None:
            check_number("speed", self.speed, 0.0, strict=True)
        topology = get_topology(self.topology)
        if self.search not in SEARCHES:
            raise ConfigError("search", self.search, f"one of {SEARCHES}", SEARCHES)
        unknown = sorted(set(self.beta) - set(topology.parameters))
        if unknown:
            raise ConfigError(
                f"beta.{unknown[0]}",
                self.beta[unknown[0]],
                f"a parameter of {topology.name}: {list(topology.parameters)}",
                topology.parameters,
            )
        for name, value in self.beta.items():
            lo, hi = (
                topology.lower[topology.parameters.index(name)],
                topology.upper[topology.parameters.index(name)],
            )
            if not (
                isinstance(value, (int, float))
                and not isinstance(value, bool)
                and math.isfinite(value)
                and lo <= value <= hi
            ):
                raise ConfigError(f"beta.{name}", value, f"a value in [{lo:g}, {hi:g}]")
        object.__setattr__(self, "speeds", validate_speeds(self.speeds))
        if self.speed is not None:
            validate_speeds([self.speed])
        if not (
            isinstance(self.tol_mesh, (int, float))
            and math.isfinite(self.tol_mesh)
            and self.tol_mesh > 0
        ):
            raise ConfigError("tol_mesh", self.tol_mesh, "a finite number > 0")
        if not (0 < self.mesh <= 1):
            raise ConfigError("mesh", self.mesh, "a number in (0, 1] (scaled parameters)")
        if not isinstance(self.speed_continuation, bool):
            raise ConfigError("speed_continuation", self.speed_continuation, "true or false")
        if self.workers is not None and (not isinstance(self.workers, int) or self.workers < 1):
            raise ConfigError("workers", self.workers, "an integer >= 1")
        self.settings()  # validates the physics

    def settings(self) -> RunSettings:
        """The picklable settings of the inner solves."""
        return RunSettings(
            self.robot,
            self.damping,
            self.c_stat,
            self.mu0,
            self.n_theta,
            self.degree,
            self.optimizer,
            self.trunk_leg_sides,
        )

    def beta_vector(self) -> np.ndarray:
        """Starting beta: given values, generic defaults for the rest."""
        topology = get_topology(self.topology)
        start = dict(zip(topology.parameters, topology.start().tolist(), strict=True))
        start.update(self.beta)
        return np.array([start[p] for p in topology.parameters])


def _known_keys() -> set[str]:
    return {f.name for f in fields(RunConfig)}


def config_from_mapping(data: dict[str, Any], base: RunConfig | None = None) -> RunConfig:
    """Build a config from a mapping (parsed TOML or CLI options); unknown keys are errors."""
    known = _known_keys()
    values: dict[str, Any] = {}
    for key, value in data.items():
        if key not in known:
            raise ConfigError(key, value, "not a configuration key", known)
        values[key] = value
    optimizer = base.optimizer if base else OptimizerOptions()
    if "optimizer" in values:
        table = values.pop("optimizer")
        if not isinstance(table, dict):
            raise ConfigError("optimizer", table, "a table of optimizer options")
        for key in table:
            if key not in _OPTIMIZER_KEYS:
                raise ConfigError(
                    f"optimizer.{key}", table[key], "not an optimizer option", _OPTIMIZER_KEYS
                )
        try:
            optimizer = replace(optimizer, **table)
        except TypeError as error:
            raise ConfigError("optimizer", table, str(error)) from None
    if "beta" in values and not isinstance(values["beta"], dict):
        raise ConfigError("beta", values["beta"], "a table of spring parameters by name")
    if "speeds" in values:
        values["speeds"] = validate_speeds(values["speeds"])
    try:
        return replace(base or RunConfig(), optimizer=optimizer, **values)
    except TypeError as error:
        raise ConfigError("config", data, str(error)) from None


def load_config(path: str | Path) -> RunConfig:
    """Read a TOML run configuration.

    Raises:
        ConfigError: Unreadable or malformed TOML, unknown keys, invalid values.
    """
    try:
        data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except UnicodeDecodeError as error:
        raise ConfigError("config", str(path), f"not UTF-8 text ({error.reason})") from None
    except OSError as error:
        raise ConfigError("config", str(path), f"cannot read ({error.strerror})") from None
    except tomllib.TOMLDecodeError as error:
        raise ConfigError("config", str(path), f"malformed TOML ({error})") from None
    base = RunConfig()
    if "out" in data and isinstance(data["out"], str) and not Path(data["out"]).is_absolute():
        data["out"] = str(Path(path).parent / data["out"])
    return config_from_mapping(data, base)
