"""The constraints of a gait, defined once (Eqs. 76-80, orbit existence, clearance, limits).

Each :class:`ConstraintBlock` is a named set of rows: one per sample for the conditions
that hold along the step, one or two for the conditions at the impact. A row holds when
its value is ``<= 0`` (``== 0`` for equalities). :func:`constraint_rows` computes the rows
of G gaits with numpy or JAX from the orbit arrays of :mod:`hzd.orbit_program`; the
feasibility verdict (:class:`hzd.GaitEvaluation`) reads the maximum of each block, the
optimizer every row (divided by the block's scale), so both read one definition.

Scales make values dimensionless: forces by the weight m g, impulses by m x 1 m/s, lengths
by 1 m, speeds by 1 m/s, L1^2 by (m sqrt(g l) l)^2, the phase-momentum gain by
m sqrt(g l) l / (10 1/s) (l: the leg length). Margins are the optimizer's safety distance
inside the orbit-existence region (a scaled row must stay ``<= -margin`` there); the
verdict uses none.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from hzdwalk.hzd.orbit_constants import ConstraintInputs, OrbitConstants, PhysicsParameters


@dataclass(frozen=True)
class ConstraintBlock:
    """One named constraint with its rows.

    Attributes:
        name: Key in the verdict and the gait files.
        meaning: What its value is, with units (its maximum over the rows).
        scale: Key of the scale that makes it dimensionless.
        equality: Holds when zero rather than when non-positive.
        orbit: Strict condition for a periodic orbit to exist (``< 0``, any tolerance).
        margin: The optimizer keeps ``value / scale <= -margin`` [-].
    """

    name: str
    meaning: str
    scale: str
    equality: bool = False
    orbit: bool = False
    margin: float = 0.0


#: The optimizer's margin on V0(theta-) > 0 [-, scaled] (bauer2015: 0.045 kg^2 m^4/s^2).
#: The paper requires the orbit to exist, no more; a margin of 1e-4 (4.5 kg^2 m^4/s^2) bound
#: at low speeds and forced slow gaits into a costlier, lower-frequency motion (0.4 m/s,
#: mu0 = 1, k_ll 1300: c_T 0.0216 instead of 0.0008), which cost the friction study +6 %
#: against the paper's mean and lin. l_l +0.5 % in Table 3 (docs/results.md).
POTENTIAL_MARGIN = 1e-6

#: Every block, in the optimizer's row order; a robot without clearance or joint limits
#: and an evaluation without a target speed leave those blocks out.
CONSTRAINT_BLOCKS: tuple[ConstraintBlock, ...] = (
    ConstraintBlock(
        "speed", "target speed - step length / step time (Eq. 76) [m/s]", "speed", True
    ),
    ConstraintBlock("contact_closing", "swing-foot height at theta- (Eq. 77) [m]", "length", True),
    ConstraintBlock(
        "unilateral_stance", "max over the step of -F1z, ground-on-robot (Eq. 78) [N]", "force"
    ),
    ConstraintBlock(
        "stiction_stance", "max over the step of |F1x| - mu0 F1z (Eq. 79) [N]", "force"
    ),
    ConstraintBlock(
        "unilateral_impact",
        "-F2z of the impact impulse, ground-on-robot (Eq. 78) [N s]",
        "impulse",
    ),
    ConstraintBlock("stiction_impact", "|F2x| - mu0 F2z of the impulse (Eq. 79) [N s]", "impulse"),
    ConstraintBlock(
        "contact_opening", "-(swing-foot vertical velocity at theta+) (Eq. 80) [m/s]", "speed"
    ),
    ConstraintBlock("step_length", "-(step length r2x(theta-)) [m]", "length", margin=0.02),
    ConstraintBlock(
        "theta_order",
        "theta- - theta+ (theta must decrease) [rad]",
        "angle",
        orbit=True,
        margin=0.02,
    ),
    ConstraintBlock("floquet", "delta0^2 - 1 (Eq. 70)", "unit", orbit=True, margin=1e-3),
    ConstraintBlock(
        "potential_end",
        "-V0(theta-) (Eq. 69 needs V0(theta-) > 0) [kg^2 m^4/s^2]",
        "momentum_squared",
        orbit=True,
        margin=POTENTIAL_MARGIN,
    ),
    ConstraintBlock(
        "impact_momentum_sign",
        "-delta0 (L1 keeps its sign over the impact)",
        "unit",
        orbit=True,
        margin=1e-2,
    ),
    ConstraintBlock(
        "momentum_squared",
        "-min over the step of L1^2 (Eq. 63) [kg^2 m^4/s^2]",
        "momentum_squared",
        orbit=True,
        margin=1e-4,
    ),
    ConstraintBlock(
        "theta_dot",
        "max over the step of -(M sigma)_theta = -L1 / (dtheta/dt): dtheta/dt < 0 needs it "
        "< 0 [kg m^2]",
        "momentum_gain",
        orbit=True,
        margin=1e-4,
    ),
    ConstraintBlock(
        "foot_clearance", "max over mid-swing (5-95 %) of -(swing-foot height) [m]", "length"
    ),
    ConstraintBlock(
        "mid_step_clearance", "required clearance - swing-foot height at mid-step [m]", "length"
    ),
    ConstraintBlock(
        "joint_limits", "max over the step of the excess over the joint limits [rad]", "angle"
    ),
)
BLOCKS_BY_NAME = {block.name: block for block in CONSTRAINT_BLOCKS}


def constraint_scales(c: OrbitConstants, leg_length: float) -> dict[str, float]:
    """The scales of the blocks for one robot (see the module docstring)."""
    momentum = c.mass * c.gravity**0.5 * leg_length**1.5  # m sqrt(g l) l
    return {
        "speed": 1.0,
        "length": 1.0,
        "angle": 1.0,
        "unit": 1.0,
        "force": c.weight,
        "impulse": c.mass * 1.0,
        "momentum_squared": momentum**2,
        "momentum_gain": momentum / 10.0,
    }


def constraint_rows(
    xp: Any,
    c: OrbitConstants,
    physics: PhysicsParameters,
    a: ConstraintInputs,
    target_speed: Any = None,
) -> dict[str, Any]:
    """The rows of every block for G gaits, in physical units, each of shape (G, m).

    Args:
        xp: Array namespace (numpy or jax.numpy).
        c: Constants of the robot and grid.
        physics: Friction coefficient (and the rest) of the evaluation.
        a: The orbit quantities the constraints read.
        target_speed: Desired speed (Eq. 76) [m/s]; None leaves the speed block out.
    """
    mu0 = physics.mu0
    force, impulse = a.ground_force, a.impulse
    height = a.swing_foot[..., 1]

    def column(value: Any) -> Any:
        return value[:, None]

    rows: dict[str, Any] = {}
    if target_speed is not None:
        rows["speed"] = column(target_speed - a.speed)
    rows["contact_closing"] = column(height[:, -1])
    rows["unilateral_stance"] = -force[..., 1]
    rows["stiction_stance"] = xp.concatenate(
        [force[..., 0] - mu0 * force[..., 1], -force[..., 0] - mu0 * force[..., 1]], axis=1
    )
    rows["unilateral_impact"] = column(-impulse[:, 1])
    rows["stiction_impact"] = xp.stack(
        [impulse[:, 0] - mu0 * impulse[:, 1], -impulse[:, 0] - mu0 * impulse[:, 1]], axis=1
    )
    rows["contact_opening"] = column(-a.swing_velocity[:, 0, 1])
    rows["step_length"] = column(-a.step_length)
    rows["theta_order"] = column(a.span)
    rows["floquet"] = column(a.floquet - 1.0)
    rows["potential_end"] = column(-a.V0_minus)
    rows["impact_momentum_sign"] = column(-a.delta0)
    rows["momentum_squared"] = -a.L1_squared
    rows["theta_dot"] = -a.momentum_gain
    if c.foot_clearance > 0:
        rows["foot_clearance"] = -height[:, c.swing_window]
        rows["mid_step_clearance"] = column(c.foot_clearance - height[:, c.mid_index])
    if len(c.limit_columns):
        angles = a.q[..., c.limit_columns]  # (G, N, L)
        G = angles.shape[0]
        rows["joint_limits"] = xp.concatenate(
            [(c.limit_lower - angles).reshape(G, -1), (angles - c.limit_upper).reshape(G, -1)],
            axis=1,
        )
    return rows


def block_values(rows: dict[str, Any]) -> dict[str, Any]:
    """The verdict's value of each block: the maximum of its rows, shape (G,).

    Equalities have one row, so their value keeps its sign.
    """
    return {name: value.max(axis=1) for name, value in rows.items()}


def scaled_violation(name: str, value: float, scales: dict[str, float]) -> float:
    """Violation of one block's value divided by its scale (0 when satisfied)."""
    block = BLOCKS_BY_NAME[name]
    scaled = value / scales.get(block.scale, 1.0)
    return abs(scaled) if block.equality else max(scaled, 0.0)


def violations(
    values: dict[str, float], scales: dict[str, float], tolerance: float
) -> dict[str, float]:
    """Blocks violated beyond ``tolerance`` after scaling; orbit conditions strictly
    (``value < 0`` whatever the tolerance)."""
    out = {}
    for name, value in values.items():
        if BLOCKS_BY_NAME[name].orbit:
            bad = not value < 0.0
        else:
            bad = not scaled_violation(name, value, scales) <= tolerance
        if bad:
            out[name] = value
    return out
