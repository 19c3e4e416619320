"""Picklable settings of optimization runs (sent to local or Dask workers)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

from hzdwalk.hzd import GaitEvaluator, ModelSettings
from hzdwalk.hzd.gait_evaluator import MU0_BAUER2015
from hzdwalk.hzd.limits import MAX_DEGREE, MAX_N_THETA
from hzdwalk.optim.config_types import check_integer, check_number, check_text
from hzdwalk.optim.exceptions import ConfigError
from hzdwalk.optim.gait_optimizer import OptimizerOptions
from hzdwalk.optim.spring_topologies import TRUNK_LEG_SIDES
from hzdwalk.robot import C_STAT_BAUER2015, ElasticCoupling, load_biped

#: Midpoints of the 10 subintervals of [0.3, 2.3] m/s (Sec. 3.2).
PAPER_SPEEDS = tuple(round(0.4 + 0.2 * i, 10) for i in range(10))
MAX_SPEED = 5.0


@dataclass(frozen=True)
class RunSettings:
    """Everything an inner solve needs besides the springs and the speed.

    Attributes:
        robot: Bundled robot name or URDF path.
        damping: Joint damping d_J [N m s/rad].
        c_stat: Coefficient of static electric power [W/(N m)^2].
        mu0: Coefficient of static friction [-].
        n_theta: Quadrature samples.
        degree: Bezier degree n_alpha.
        optimizer: Single-speed optimizer options.
        trunk_leg_sides: Which side of phi_0 the paper's k+/nu+ of a trunk-leg coupling
            act on (:data:`optim.spring_topologies.TRUNK_LEG_SIDES`).
    """

    robot: str = "bauer2015"
    damping: float = 0.0
    c_stat: float = C_STAT_BAUER2015
    mu0: float = MU0_BAUER2015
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
        for name in ("damping", "c_stat"):
            check_number(name, getattr(self, name), 0.0)
        check_number("mu0", self.mu0, 0.0, strict=True)
        check_integer("n_theta", self.n_theta, 11, high=MAX_N_THETA)
        check_integer("degree", self.degree, 3, high=MAX_DEGREE)

    def model_settings(self, couplings: tuple[ElasticCoupling, ...] = ()) -> ModelSettings:
        """The HZD settings with the given springs."""
        return ModelSettings(couplings, self.damping, self.c_stat, self.mu0)

    def evaluator(self, couplings: tuple[ElasticCoupling, ...] = ()) -> GaitEvaluator:
        """A gait evaluator for these settings and springs (robot loaded once per process)."""
        return GaitEvaluator(
            cached_biped(self.robot), self.model_settings(couplings), self.n_theta, self.degree
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON form (recorded in results and checkpoints)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RunSettings:
        """Inverse of :meth:`to_dict`; missing fields take their defaults."""
        values = dict(data)
        if isinstance(values.get("optimizer"), dict):
            values["optimizer"] = OptimizerOptions(**values["optimizer"])
        return cls(**values)


_BIPEDS: dict[str, Any] = {}


def cached_biped(robot: str):
    if robot not in _BIPEDS:
        _BIPEDS[robot] = load_biped(robot)
    return _BIPEDS[robot]


def validate_speeds(speeds: Any) -> tuple[float, ...]:
    """Speeds as a tuple of floats in (0, 5) m/s, non-empty (clear error otherwise)."""
    if isinstance(speeds, (int, float)):
        speeds = [speeds]
    try:
        values = tuple(float(v) for v in speeds)
    except (TypeError, ValueError):
        raise ConfigError("speeds", speeds, "a list of numbers [m/s]") from None
    if not values:
        raise ConfigError("speeds", [], "at least one speed [m/s]")
    for v in values:
        if not (math.isfinite(v) and 0.0 < v < MAX_SPEED):
            raise ConfigError("speed", v, f"a walking speed in (0, {MAX_SPEED:g}) m/s")
    return values
