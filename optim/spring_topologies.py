"""The elastic-coupling topologies of Table 3 with their parameters and bounds.

Parameters (beta) are physical and speed independent; angles are URDF joint angles (the
paper's trunk-leg rest angle phi_0 is ``phi0_tl + pi``). Stiffnesses are N m / rad^nu.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace

import numpy as np

from hzdwalk.optim.exceptions import ConfigError
from hzdwalk.robot import ElasticCoupling, PowerLawSpring
from hzdwalk.robot.elastic_coupling import BETWEEN_LEGS, COUPLING_KINDS

#: Coupling kind of each parameter tag, and its label in tables.
KIND_OF_TAG: dict[str, str] = {
    "ll": "leg_leg",
    "tl": "trunk_leg",
    "kn": "knee",
    "ts": "trunk_shank",
    "ss": "shank_shank",
}
TAG_LABELS = {"ll": "l_l", "tl": "t_l", "kn": "kn", "ts": "t_sh", "ss": "sh_sh"}
#: Spring laws (Eq. 37): linear, power law, and their one-sided (two-sided) versions.
LAWS = ("lin", "nlin", "2lin", "2nlin")
#: Rest-angle bounds of the pair kinds [rad] (URDF angles: hip 0 = leg straight down,
#: knee 0 = straight, bending negative).
REST_BOUNDS = {"tl": (-1.0, 1.0), "kn": (-1.5, 0.5), "ts": (-1.5, 1.0)}
REST_START = {"tl": 0.2, "kn": -0.3, "ts": -0.1}
#: The robot whose stiffness bounds these are: bauer2015's m l [kg m]; another robot's
#: bounds and starts scale with its m l (RABBIT's thigh spring is 68 N m/rad against 915).
REFERENCE_MASS_LENGTH = 80.0 * 0.892
_NAME = re.compile(r"^(k|nu|phi0)_([a-z][a-z0-9]*?)(?:_(plus|minus))?$")
#: Rows of a robot's own couplings by tag (one row: a spring between the legs; two: a pair).
CustomRows = tuple[tuple[str, tuple[tuple[float, ...], ...]], ...]

#: Bounds that keep springs physical (bauer2015's scale): stiffness >= 0, exponent > 0,
#: rest angle near straight. Every name of the pattern ``(k|nu|phi0)_TAG[_plus|_minus]``
#: has bounds (:func:`parameter_bounds`); these are the paper's rows' parameters.
PARAMETER_BOUNDS: dict[str, tuple[float, float]] = {
    "k_ll": (0.0, 5000.0),
    "nu_ll": (0.5, 3.0),
    "phi0_tl": (-1.0, 1.0),
    "k_tl": (0.0, 5000.0),
    "k_tl_plus": (0.0, 5000.0),
    "k_tl_minus": (0.0, 50000.0),
    "nu_tl": (0.5, 12.0),
    "nu_tl_plus": (0.5, 12.0),
    "nu_tl_minus": (0.5, 12.0),
}
#: Readings of the sides of the paper's one-sided trunk-leg parameters (see
#: :meth:`Topology.couplings`); the first is the default.
TRUNK_LEG_SIDES = ("swapped", "printed")

#: Generic starting values of the structure optimization (not the paper's optima).
PARAMETER_START: dict[str, float] = {
    "k_ll": 500.0,
    "nu_ll": 1.0,
    "phi0_tl": 0.2,
    "k_tl": 100.0,
    "k_tl_plus": 100.0,
    "k_tl_minus": 100.0,
    "nu_tl": 1.0,
    "nu_tl_plus": 1.0,
    "nu_tl_minus": 1.0,
}


def _parts(name: str) -> tuple[str, str, str]:
    """(quantity, tag, side) of a parameter name, e.g. ``k_tl_minus`` -> (k, tl, minus)."""
    match = _NAME.match(name)
    if match is None:
        raise ConfigError("spring parameter", name, "(k|nu|phi0)_TAG[_plus|_minus]")
    return match.group(1), match.group(2), match.group(3) or ""


def _between_legs(tag: str, custom: CustomRows = ()) -> bool:
    """Whether the coupling of ``tag`` is one spring between the legs."""
    rows = dict(custom).get(tag)
    return len(rows) == 1 if rows is not None else KIND_OF_TAG.get(tag) in BETWEEN_LEGS


def parameter_bounds(
    name: str, stiffness_scale: float = 1.0, custom: CustomRows = ()
) -> tuple[float, float]:
    """Bounds of a spring parameter; stiffnesses scaled by ``stiffness_scale`` (``custom``:
    the robot's own couplings, whose rest angles may lie within +-1.5 rad)."""
    quantity, tag, side = _parts(name)
    if name in PARAMETER_BOUNDS:
        lo, hi = PARAMETER_BOUNDS[name]
    elif quantity == "phi0":
        lo, hi = REST_BOUNDS.get(tag, (-1.5, 1.5))
    elif quantity == "nu":
        lo, hi = (0.5, 3.0) if _between_legs(tag, custom) else (0.5, 12.0)
    else:
        lo, hi = 0.0, 50000.0 if side == "minus" else 5000.0
    return (lo * stiffness_scale, hi * stiffness_scale) if quantity == "k" else (lo, hi)


def parameter_start(name: str, stiffness_scale: float = 1.0, custom: CustomRows = ()) -> float:
    """Generic start of a spring parameter (not an optimum); stiffness scaled."""
    quantity, tag, _ = _parts(name)
    if name in PARAMETER_START:
        value = PARAMETER_START[name]
    elif quantity == "phi0":
        value = REST_START.get(tag, 0.0)
    elif quantity == "nu":
        value = 1.0
    else:
        value = 500.0 if _between_legs(tag, custom) else 100.0
    return value * stiffness_scale if quantity == "k" else value


def stiffness_scale(mass: float, leg_length: float) -> float:
    """A robot's stiffness scale: its m l over bauer2015's, to three digits (1 for it)."""
    return float(f"{mass * leg_length / REFERENCE_MASS_LENGTH:.3g}")


@dataclass(frozen=True)
class Topology:
    """One row of Table 3.

    Attributes:
        name: CLI name, e.g. ``lin-ll``.
        label: The paper's label, e.g. ``lin. l_l``.
        parameters: Names of the optimized parameters beta.
        paper_beta: The paper's optimal beta (paper conventions: phi_0 in paper angles).
        paper_cost: The paper's mean cost of transport.
    """

    name: str
    label: str
    parameters: tuple[str, ...]
    paper_beta: dict[str, float] = field(default_factory=dict)
    paper_cost: float = math.nan
    stiffness_scale: float = 1.0
    custom: CustomRows = ()

    @property
    def lower(self) -> np.ndarray:
        """Lower bounds of beta."""
        return np.array([self.bounds(p)[0] for p in self.parameters])

    @property
    def upper(self) -> np.ndarray:
        """Upper bounds of beta."""
        return np.array([self.bounds(p)[1] for p in self.parameters])

    def bounds(self, name: str) -> tuple[float, float]:
        """Bounds of one of its parameters (:func:`parameter_bounds`)."""
        return parameter_bounds(name, self.stiffness_scale, self.custom)

    @property
    def coupling_tags(self) -> list[str]:
        """The coupling each parameter belongs to (``ll``, ``tl``, ``kn``, ``ts``, ``ss``)."""
        return [_parts(name)[1] for name in self.parameters]

    @property
    def kinds(self) -> tuple[str, ...]:
        """The coupling kinds of this topology, in parameter order."""
        return tuple(dict.fromkeys(KIND_OF_TAG.get(tag, tag) for tag in self.coupling_tags))

    def start(self) -> np.ndarray:
        """Generic starting beta."""
        return np.array(
            [parameter_start(p, self.stiffness_scale, self.custom) for p in self.parameters]
        )

    def validate(self, beta: np.ndarray) -> np.ndarray:
        """Check a beta vector against the bounds (clear error otherwise)."""
        beta = np.asarray(beta, dtype=float)
        if beta.shape != (len(self.parameters),):
            raise ConfigError(
                f"{self.name}.beta",
                beta.tolist(),
                f"{len(self.parameters)} values for {list(self.parameters)}",
            )
        for name, value, lo, hi in zip(self.parameters, beta, self.lower, self.upper, strict=True):
            if not (np.isfinite(value) and lo <= value <= hi):
                raise ConfigError(name, float(value), f"a value in [{lo:g}, {hi:g}]")
        return beta

    def couplings(
        self, beta: np.ndarray, trunk_leg_sides: str = "swapped"
    ) -> tuple[ElasticCoupling, ...]:
        """The elastic couplings of this topology for parameters beta.

        Args:
            beta: Parameters in the order of :attr:`parameters`.
            trunk_leg_sides: ``"swapped"`` (default): the paper's k+/nu+ of a trunk-leg
                coupling act below its rest angle and k-/nu- above it, the reading that
                reproduces the paper's one-sided rows (docs/results.md, Table 3); ``"printed"``:
                Eq. 37 as printed, k+/nu+ for phi >= phi_0.
        """
        if trunk_leg_sides not in TRUNK_LEG_SIDES:
            raise ConfigError(
                "trunk_leg_sides", trunk_leg_sides, f"one of {TRUNK_LEG_SIDES}", TRUNK_LEG_SIDES
            )
        b = dict(zip(self.parameters, np.asarray(beta, dtype=float).tolist(), strict=True))
        out: list[ElasticCoupling] = []
        own = dict(self.custom)
        for tag in dict.fromkeys(self.coupling_tags):
            kind, rows = KIND_OF_TAG.get(tag, tag), own.get(tag, ())
            if _between_legs(tag, self.custom):
                spring = PowerLawSpring.symmetric(b[f"k_{tag}"], b.get(f"nu_{tag}", 1.0))
                out.append(ElasticCoupling(kind, spring, rows))
                continue
            k_plus = b.get(f"k_{tag}_plus", b.get(f"k_{tag}", 0.0))
            k_minus = b.get(f"k_{tag}_minus", b.get(f"k_{tag}", 0.0))
            nu_plus = b.get(f"nu_{tag}_plus", b.get(f"nu_{tag}", 1.0))
            nu_minus = b.get(f"nu_{tag}_minus", b.get(f"nu_{tag}", 1.0))
            if tag == "tl" and trunk_leg_sides == "swapped":
                k_plus, k_minus, nu_plus, nu_minus = k_minus, k_plus, nu_minus, nu_plus
            spring = PowerLawSpring(k_plus, k_minus, nu_plus, nu_minus, b[f"phi0_{tag}"])
            out.append(ElasticCoupling(kind, spring, rows))
        return tuple(out)

    def physics_jacobian(self, beta: np.ndarray, trunk_leg_sides: str = "swapped") -> np.ndarray:
        """d (springs' k+, k-, nu+, nu-, phi_0 per coupling) / d beta, shape (5 C, len(beta)).

        The map from beta to the spring laws is linear (a selection, with the side reading
        fixed), so differences of unit steps are exact.
        """
        beta = np.asarray(beta, dtype=float)
        base = spring_vector(self.couplings(beta, trunk_leg_sides))
        columns = []
        for i in range(len(beta)):
            step = beta.copy()
            step[i] += 1.0
            columns.append(spring_vector(self.couplings(step, trunk_leg_sides)) - base)
        return np.array(columns).T.reshape(len(base), len(beta))


def spring_vector(couplings: tuple[ElasticCoupling, ...]) -> np.ndarray:
    """Each coupling's (k+, k-, nu+, nu-, phi_0), concatenated."""
    return np.array(
        [
            value
            for c in couplings
            for value in (
                c.spring.k_plus,
                c.spring.k_minus,
                c.spring.nu_plus,
                c.spring.nu_minus,
                c.spring.rest_angle,
            )
        ],
        dtype=float,
    )


def _tl(phi0: float) -> float:
    return phi0 - math.pi


TOPOLOGIES: dict[str, Topology] = {
    t.name: t
    for t in [
        Topology("none", "w/o", (), {}, 0.1173),
        Topology("lin-ll", "lin. l_l", ("k_ll",), {"k_ll": 940.0}, 0.0509),
        Topology(
            "nlin-ll", "nlin. l_l", ("k_ll", "nu_ll"), {"k_ll": 864.0, "nu_ll": 0.93}, 0.0509
        ),
        Topology(
            "lin-tl",
            "lin. t_l",
            ("phi0_tl", "k_tl"),
            {"phi0_tl": _tl(3.42), "k_tl": 201.0},
            0.1051,
        ),
        Topology(
            "nlin-tl",
            "nlin. t_l",
            ("phi0_tl", "k_tl", "nu_tl"),
            {"phi0_tl": _tl(3.40), "k_tl": 3390.0, "nu_tl": 7.20},
            0.0696,
        ),
        Topology(
            "2lin-tl",
            "2lin. t_l",
            ("phi0_tl", "k_tl_plus", "k_tl_minus"),
            {"phi0_tl": _tl(3.81), "k_tl_plus": 61.8, "k_tl_minus": 1820.0},
            0.0769,
        ),
        Topology(
            "2nlin-tl",
            "2nlin. t_l",
            ("phi0_tl", "k_tl_plus", "k_tl_minus", "nu_tl_plus", "nu_tl_minus"),
            {
                "phi0_tl": _tl(3.40),
                "k_tl_plus": 3590.0,
                "k_tl_minus": 3390.0,
                "nu_tl_plus": 7.20,
                "nu_tl_minus": 8.64,
            },
            0.0691,
        ),
        Topology(
            "lin-ll+tl",
            "lin. l_l + t_l",
            ("k_ll", "phi0_tl", "k_tl"),
            {"k_ll": 883.0, "phi0_tl": _tl(3.15), "k_tl": 26.9},
            0.0506,
        ),
        Topology(
            "nlin-ll+tl",
            "nlin. l_l + t_l",
            ("k_ll", "nu_ll", "phi0_tl", "k_tl", "nu_tl"),
            {"k_ll": 883.0, "nu_ll": 0.99, "phi0_tl": _tl(3.13), "k_tl": 37.0, "nu_tl": 1.85},
            0.0506,
        ),
        Topology(
            "2lin-ll+tl",
            "2lin. l_l + t_l",
            ("k_ll", "phi0_tl", "k_tl_plus", "k_tl_minus"),
            {"k_ll": 814.0, "phi0_tl": _tl(3.86), "k_tl_plus": 1.37, "k_tl_minus": 1520.0},
            0.0498,
        ),
        Topology(
            "2nlin-ll+tl",
            "2nlin. l_l + t_l",
            ("k_ll", "nu_ll", "phi0_tl", "k_tl_plus", "k_tl_minus", "nu_tl_plus", "nu_tl_minus"),
            {
                "k_ll": 814.0,
                "nu_ll": 0.98,
                "phi0_tl": _tl(3.86),
                "k_tl_plus": 14.9,
                "k_tl_minus": 37800.0,
                "nu_tl_plus": 11.6,
                "nu_tl_minus": 2.31,
            },
            0.0490,
        ),
    ]
}


def _torques(topology: Topology, beta: np.ndarray, phi: np.ndarray) -> dict[str, np.ndarray]:
    """Torque of each coupling kind at the angles phi (absent kinds give zero)."""
    out = {kind: np.zeros_like(phi) for kind in (*COUPLING_KINDS, *dict(topology.custom))}
    for coupling in topology.couplings(beta):
        out[coupling.kind] = coupling.spring.torque(phi)
    return out


def embed(parent: Topology, parent_beta: dict[str, float], child: Topology) -> np.ndarray | None:
    """The child's parameters that reproduce the parent's springs exactly, if any.

    A row nests another when its springs include the other's as a special case (an exponent
    of 1, equal stiffnesses on both sides, a zero stiffness). Starting the structure
    optimization of the larger row there makes its result at least as good as the smaller's.

    Args:
        parent: The smaller topology.
        parent_beta: Its parameters by name.
        child: The larger topology.

    Returns:
        The child's beta, or None when the parent is not a special case of the child.
    """
    b = dict(parent_beta)
    values = []
    for name in child.parameters:
        quantity, tag, side = _parts(name)
        both_sides = f"{quantity}_{tag}"  # the symmetric parameter a one-sided one extends
        if name in b:
            value = b[name]
        elif quantity == "k" and side and both_sides in b:
            value = b[both_sides]
        elif quantity == "nu":
            value = b.get(both_sides, 1.0) if side else 1.0
        elif quantity == "k":
            value = 0.0
        else:
            value = parameter_start(name, child.stiffness_scale, child.custom)
        lo, hi = child.bounds(name)
        if not lo <= value <= hi:
            return None
        values.append(float(value))
    beta = np.array(values)
    phi = np.linspace(-1.5, 1.5, 61)
    before = _torques(parent, np.array([b[p] for p in parent.parameters]), phi)
    after = _torques(child, beta, phi)
    kinds = set(before) | set(after)
    zero = np.zeros_like(phi)
    same = all(
        np.allclose(before.get(k, zero), after.get(k, zero), rtol=1e-12, atol=1e-12) for k in kinds
    )
    return beta if same else None


def topology_from_name(name: str, custom: CustomRows = ()) -> Topology:
    """The topology ``LAW-TAG[+TAG...]`` (``2nlin-kn``, ``lin-ll+ts``): the law applies to
    each pair kind; a kind between the legs takes its symmetric part (lin for lin/2lin,
    nlin for nlin/2nlin), and a row of such kinds only allows lin and nlin. ``custom``: a
    robot's own couplings, whose names are tags too."""
    law, _, tags_text = name.partition("-")
    tags = tags_text.split("+") if tags_text else []
    known = [*KIND_OF_TAG, *dict(custom)]
    allowed = f"none, or LAW-TAG[+TAG...] with LAW in {LAWS} and TAG in {known}"
    if law not in LAWS or not tags or any(t not in known for t in tags):
        raise ConfigError("topology", name, allowed, TOPOLOGIES)
    if len(set(tags)) != len(tags) or (
        law.startswith("2") and all(_between_legs(t, custom) for t in tags)
    ):
        raise ConfigError("topology", name, allowed + " (one-sided laws need a pair kind)")
    parameters: list[str] = []
    for tag in tags:
        if _between_legs(tag, custom):
            parameters += [f"k_{tag}"] + ([f"nu_{tag}"] if "nlin" in law else [])
        elif law == "lin":
            parameters += [f"phi0_{tag}", f"k_{tag}"]
        elif law == "nlin":
            parameters += [f"phi0_{tag}", f"k_{tag}", f"nu_{tag}"]
        elif law == "2lin":
            parameters += [f"phi0_{tag}", f"k_{tag}_plus", f"k_{tag}_minus"]
        else:
            parameters += [f"phi0_{tag}", f"k_{tag}_plus", f"k_{tag}_minus"]
            parameters += [f"nu_{tag}_plus", f"nu_{tag}_minus"]
    label = f"{law}. " + " + ".join(TAG_LABELS.get(t, t) for t in tags)
    own = tuple((tag, rows) for tag, rows in custom if tag in tags)
    return Topology(name, label, tuple(parameters), custom=own)


def robot_rows(kinds: tuple[str, ...], custom: CustomRows = ()) -> list[str]:
    """The rows of a Table 3 for a robot offering coupling ``kinds`` (and its own
    ``custom`` ones): w/o, every single kind in each of its laws, and the paper's
    l_l + t_l combinations when both are there (for bauer2015: exactly the paper's rows)."""
    rows = ["none"]
    tags = {**{kind: tag for tag, kind in KIND_OF_TAG.items()}, **{t: t for t, _ in custom}}
    for kind, tag in tags.items():
        if kind in kinds:
            laws = LAWS[:2] if _between_legs(tag, custom) else LAWS
            rows += [f"{law}-{tag}" for law in laws]
    if "leg_leg" in kinds and "trunk_leg" in kinds:
        rows += [f"{law}-ll+tl" for law in LAWS]
    return rows


def get_topology(name: str, scale: float = 1.0, custom: CustomRows = ()) -> Topology:
    """Look up a topology by CLI name: the paper's rows (with their optima) or any
    ``LAW-TAG[+TAG...]`` (clear error with a suggestion otherwise).

    Args:
        name: The topology's name.
        scale: The robot's :func:`stiffness_scale` (1: bauer2015's bounds).
        custom: The robot's own couplings (tag, rows of phi = w @ q_J).
    """
    topology = TOPOLOGIES[name] if name in TOPOLOGIES else topology_from_name(name, custom)
    return topology if scale == 1.0 else replace(topology, stiffness_scale=scale)


def robot_topology(name: str, robot: str) -> Topology:
    """:func:`get_topology` for a robot: stiffnesses scaled to it, and its coupling kinds
    among those the robot offers (its description's ``couplings``)."""
    from hzdwalk.optim.run_settings import cached_biped

    biped = cached_biped(robot)
    scale = stiffness_scale(biped.total_mass, biped.leg_length)
    custom = biped.description.custom_couplings
    topology = get_topology(name, scale, custom)
    offered = biped.description.couplings
    missing = [kind for kind in topology.kinds if kind not in offered]
    if missing:
        rows = robot_rows(offered, custom)
        raise ConfigError(
            "topology",
            name,
            f"a topology of the couplings {robot} offers ({list(offered)}; it lacks "
            f"{missing}): one of {rows}",
            rows,
        )
    return topology
