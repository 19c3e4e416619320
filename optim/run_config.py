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

from hzdwalk.optim.config_types import check_flag, check_integer, check_number, check_text
from hzdwalk.optim.exceptions import ConfigError
from hzdwalk.optim.executors import max_workers
from hzdwalk.optim.gait_optimizer import OptimizerOptions
from hzdwalk.optim.run_settings import (
    PAPER_SPEEDS,
    SETTINGS_KEYS,
    RunSettings,
    validate_speeds,
)
from hzdwalk.optim.spring_optimizer import MIN_DECREASE, SEARCHES
from hzdwalk.optim.spring_topologies import Topology, robot_topology
from hzdwalk.robot.input_file import read_input_text

_OPTIMIZER_KEYS = {f.name for f in fields(OptimizerOptions)}


@dataclass(frozen=True)
class RunConfig:
    """A scripted optimization run (one speed, a spring topology, or Table 3).

    The physics, grid and optimizer of the inner solves are one :class:`RunSettings`
    (``inner``); its fields are read here by their own names (``config.robot``, ...) and
    written flat in a TOML file (``robot = ...``, ``[optimizer]``).

    Attributes:
        topology: Spring topology name (Table 3 row).
        beta: Spring parameters by name (start of the search, or fixed for ``optimize``).
        speed: Single target speed for ``optimize`` [m/s].
        speeds: Speeds of the mean c_T [m/s].
        tol_mesh: Pattern-search TolMesh (scaled parameters).
        min_decrease: The pattern search moves only for a mean c_T lower by more than
            this [-] (0: the paper's rule, any decrease).
        mesh: Initial pattern-search mesh (scaled parameters).
        speed_continuation: Improve the gaits of the start and the best beta by
            continuation over neighbouring speeds.
        max_polls: Limit on pattern-search polls.
        workers: Local worker processes (None: all cores).
        scheduler: Dask scheduler address, or None for local.
        out: Output path (file for ``optimize``, folder otherwise).
        resume: Continue from the checkpoint in ``out``.
        quiet: No progress lines (the summary still prints; for logs).
        search: Outer search over the springs, ``"global"`` or ``"pattern"``
            (:func:`optim.spring_optimizer.optimize_springs`).
        inner: Robot, physics, grid and optimizer of the inner solves.
    """

    topology: str = "none"
    beta: dict[str, float] = field(default_factory=dict)
    speed: float | None = None
    speeds: tuple[float, ...] = PAPER_SPEEDS
    tol_mesh: float = 1e-5
    min_decrease: float = MIN_DECREASE
    mesh: float = 0.25
    speed_continuation: bool = True
    max_polls: int = 500
    workers: int | None = None
    scheduler: str | None = None
    out: str | None = None
    resume: bool = False
    quiet: bool = False
    search: str = "global"
    inner: RunSettings = field(default_factory=RunSettings)

    def __post_init__(self) -> None:
        for name in ("topology", "search"):
            check_text(name, getattr(self, name))
        for name in ("scheduler", "out"):
            check_text(name, getattr(self, name), optional=True)
        for name in ("speed_continuation", "resume", "quiet"):
            check_flag(name, getattr(self, name))
        check_integer("max_polls", self.max_polls, 1)
        check_integer("workers", self.workers, 1, optional=True, high=max_workers())
        for name in ("tol_mesh", "mesh"):
            check_number(name, getattr(self, name), 0.0, strict=True)
        check_number("min_decrease", self.min_decrease, 0.0)
        if self.speed is not None:
            check_number("speed", self.speed, 0.0, strict=True)
        topology = self.spring_topology()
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
        if not (0 < self.mesh <= 1):
            raise ConfigError("mesh", self.mesh, "a number in (0, 1] (scaled parameters)")

    # the inner settings by their flat names (read only; change them with config_from_mapping)
    robot = property(lambda self: self.inner.robot, doc="Bundled robot name or URDF path.")
    mu0 = property(lambda self: self.inner.mu0, doc="Coefficient of static friction [-].")
    c_stat = property(lambda self: self.inner.c_stat, doc="Static power [W/(N m)^2].")
    damping = property(lambda self: self.inner.damping, doc="Joint damping [N m s/rad].")
    n_theta = property(lambda self: self.inner.n_theta, doc="Quadrature samples.")
    degree = property(lambda self: self.inner.degree, doc="Bezier degree n_alpha.")
    optimizer = property(lambda self: self.inner.optimizer, doc="Single-speed optimizer options.")
    trunk_leg_sides = property(
        lambda self: self.inner.trunk_leg_sides, doc="Reading of the one-sided t_l parameters."
    )

    def settings(self) -> RunSettings:
        """The picklable settings of the inner solves (:attr:`inner`)."""
        return self.inner

    def spring_topology(self) -> Topology:
        """The topology for this config's robot: its stiffness bounds scaled to the robot
        (:func:`optim.spring_topologies.stiffness_scale`), its kinds offered by it."""
        return robot_topology(self.topology, self.robot)

    def beta_vector(self) -> np.ndarray:
        """Starting beta: given values, generic defaults for the rest."""
        topology = self.spring_topology()
        start = dict(zip(topology.parameters, topology.start().tolist(), strict=True))
        start.update(self.beta)
        return np.array([start[p] for p in topology.parameters])


#: Every key of a run configuration (TOML and ``config_from_mapping``).
CONFIG_KEYS = tuple(f.name for f in fields(RunConfig) if f.name != "inner") + SETTINGS_KEYS


def config_from_mapping(data: dict[str, Any], base: RunConfig | None = None) -> RunConfig:
    """Build a config from a mapping (parsed TOML or CLI options); unknown keys are errors.

    Args:
        data: Flat keys of :data:`CONFIG_KEYS`; ``optimizer`` and ``beta`` are tables.
        base: The config the keys override (the defaults when None).
    """
    base = base or RunConfig()
    known = set(CONFIG_KEYS)
    run: dict[str, Any] = {}
    inner: dict[str, Any] = {}
    for key, value in data.items():
        if key not in known:
            raise ConfigError(key, value, "not a configuration key", known)
        (inner if key in SETTINGS_KEYS else run)[key] = value
    if "optimizer" in inner:
        table = inner.pop("optimizer")
        if not isinstance(table, dict):
            raise ConfigError("optimizer", table, "a table of optimizer options")
        for key in table:
            if key not in _OPTIMIZER_KEYS:
                raise ConfigError(
                    f"optimizer.{key}", table[key], "not an optimizer option", _OPTIMIZER_KEYS
                )
        try:
            inner["optimizer"] = replace(base.optimizer, **table)
        except TypeError as error:
            raise ConfigError("optimizer", table, str(error)) from None
    if "beta" in run and not isinstance(run["beta"], dict):
        raise ConfigError("beta", run["beta"], "a table of spring parameters by name")
    if "speeds" in run:
        run["speeds"] = validate_speeds(run["speeds"])
    try:
        return replace(base, inner=base.inner.with_values(**inner), **run)
    except TypeError as error:
        raise ConfigError("config", data, str(error)) from None


def load_config(path: str | Path) -> RunConfig:
    """Read a TOML run configuration.

    Raises:
        ConfigError: Unreadable or malformed TOML, unknown keys, invalid values.
    """
    try:
        data = tomllib.loads(read_input_text(path))
    except UnicodeDecodeError as error:
        raise ConfigError("config", str(path), f"not UTF-8 text ({error.reason})") from None
    except OSError as error:
        raise ConfigError("config", str(path), f"cannot read ({error.strerror})") from None
    except tomllib.TOMLDecodeError as error:
        raise ConfigError("config", str(path), f"malformed TOML ({error})") from None
    except RecursionError:
        raise ConfigError("config", str(path), "malformed TOML (nested too deeply)") from None
    except ValueError as error:  # a number tomllib cannot convert (a 5001-digit integer)
        raise ConfigError("config", str(path), f"malformed TOML ({error})") from None
    base = RunConfig()
    if "out" in data and isinstance(data["out"], str) and not Path(data["out"]).is_absolute():
        data["out"] = str(Path(path).parent / data["out"])
    return config_from_mapping(data, base)
