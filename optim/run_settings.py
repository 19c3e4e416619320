"""Picklable settings of optimization runs (sent to local or Dask workers)."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from hzdwalk.hzd import GaitEvaluator, ModelSettings
from hzdwalk.hzd.argument_checks import is_number
from hzdwalk.hzd.limits import MAX_DEGREE, MAX_N_THETA
from hzdwalk.optim.config_types import check_integer, check_text
from hzdwalk.optim.exceptions import ConfigError
from hzdwalk.optim.gait_optimizer import OptimizerOptions
from hzdwalk.optim.spring_topologies import TRUNK_LEG_SIDES
from hzdwalk.robot import ElasticCoupling, load_biped

#: Midpoints of the 10 subintervals of [0.3, 2.3] m/s (Sec. 3.2).
PAPER_SPEEDS = tuple(round(0.4 + 0.2 * i, 10) for i in range(10))
MAX_SPEED = 5.0


#: The physics of a run, held by :class:`hzd.ModelSettings` (validated there): set flat.
PHYSICS_KEYS = ("damping", "c_stat", "mu0", "slope")


@dataclass(frozen=True)
class RunSettings:
    """Everything an inner solve needs besides the springs and the speed.

    The physics (damping, c_stat, mu0) is one :class:`hzd.ModelSettings` without springs
    (``physics``), read here by its own names; :meth:`to_dict` and :meth:`with_values` use
    the flat names of the TOML files, results and checkpoints.

    Attributes:
        robot: Bundled robot name or URDF path.
        physics: Damping d_J [N m s/rad], c_stat [W/(N m)^2] and mu0 [-].
        n_theta: Quadrature samples.
        degree: Bezier degree n_alpha.
        optimizer: Single-speed optimizer options.
        trunk_leg_sides: Which side of phi_0 the paper's k+/nu+ of a trunk-leg coupling
            act on (:data:`optim.spring_topologies.TRUNK_LEG_SIDES`).
    """

    robot: str = "bauer2015"
    physics: ModelSettings = field(default_factory=ModelSettings)
    n_theta: int = 401
    degree: int = 11
    optimizer: OptimizerOptions = field(default_factory=OptimizerOptions)
    trunk_leg_sides: str = TRUNK_LEG_SIDES[0]

    def __post_init__(self) -> None:
        if self.trunk_leg_sides not in TRUNK_LEG_SIDES:
            raise ConfigError(
                "trunk_leg_sides",
                self.trunk_leg_sides,
                f"one of {TRUNK_LEG_SIDES}",
                TRUNK_LEG_SIDES,
            )
        check_text("robot", self.robot)
        check_integer("n_theta", self.n_theta, 11, high=MAX_N_THETA)
        check_integer("degree", self.degree, 3, high=MAX_DEGREE)
        if self.physics.couplings:
            raise ConfigError("physics", self.physics, "settings without springs")

    damping = property(lambda self: self.physics.damping, doc="Joint damping [N m s/rad].")
    c_stat = property(lambda self: self.physics.c_stat, doc="Static power [W/(N m)^2].")
    mu0 = property(lambda self: self.physics.mu0, doc="Coefficient of static friction [-].")
    slope = property(lambda self: self.physics.slope, doc="Ground slope [rad], uphill > 0.")

    def with_values(self, **values: Any) -> RunSettings:
        """These settings with flat keys changed (``damping=8.0``, ``n_theta=101``, ...)."""
        physics = {k: values.pop(k) for k in PHYSICS_KEYS if k in values}
        return replace(self, physics=replace(self.physics, **physics), **values)

    def model_settings(self, couplings: tuple[ElasticCoupling, ...] = ()) -> ModelSettings:
        """The HZD settings with the given springs."""
        return replace(self.physics, couplings=tuple(couplings))

    def evaluator(self, couplings: tuple[ElasticCoupling, ...] = ()) -> GaitEvaluator:
        """A gait evaluator for these settings and springs (robot loaded once per process)."""
        return GaitEvaluator(
            cached_biped(self.robot), self.model_settings(couplings), self.n_theta, self.degree
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON form (recorded in results and checkpoints), with the flat names."""
        physics = {k: getattr(self.physics, k) for k in PHYSICS_KEYS}
        if not physics["slope"]:  # level ground: the form of results before slopes
            del physics["slope"]
        return {
            "robot": self.robot,
            **physics,
            "n_theta": self.n_theta,
            "degree": self.degree,
            "optimizer": {  # never giving up: the form of results before give_up_cost
                k: v
                for k, v in asdict(self.optimizer).items()
                if k != "give_up_cost" or math.isfinite(v)
            },
            "trunk_leg_sides": self.trunk_leg_sides,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RunSettings:
        """Inverse of :meth:`to_dict`; missing fields take their defaults."""
        values = dict(data)
        if isinstance(values.get("optimizer"), dict):
            values["optimizer"] = OptimizerOptions(**values["optimizer"])
        return cls().with_values(**values)


#: The flat keys of :meth:`RunSettings.to_dict` (TOML keys of the inner settings).
SETTINGS_KEYS = (*RunSettings().to_dict(), "slope")


_BIPEDS: dict[str, Any] = {}


def cached_biped(robot: str):
    if robot not in _BIPEDS:
        _BIPEDS[robot] = load_biped(robot)
    return _BIPEDS[robot]


def comparable_with_paper(speeds: Any) -> bool:
    """The paper's means are over 0.4, 0.6, ..., 2.2 m/s: only a run on them compares."""
    speeds = list(speeds)
    return len(speeds) == len(PAPER_SPEEDS) and bool(np.allclose(speeds, PAPER_SPEEDS))


def validate_speeds(speeds: Any) -> tuple[float, ...]:
    """Speeds as a tuple of floats in (0, 5) m/s, non-empty (clear error otherwise)."""
    if is_number(speeds):
        speeds = [speeds]
    text = isinstance(speeds, (str, bytes))
    listed = list(speeds) if isinstance(speeds, Iterable) and not text else None
    if listed is None or not all(is_number(v) for v in listed):
        raise ConfigError("speeds", speeds, "a list of numbers [m/s] (not booleans or strings)")
    values = tuple(float(v) for v in listed)
    if not values:
        raise ConfigError("speeds", [], "at least one speed [m/s]")
    for v in values:
        if not (math.isfinite(v) and 0.0 < v < MAX_SPEED):
            raise ConfigError("speed", v, f"a walking speed in (0, {MAX_SPEED:g}) m/s")
    return values
