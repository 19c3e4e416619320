"""The elastic-coupling topologies of Table 3 with their parameters and bounds.

Parameters (beta) are physical and speed independent; angles are URDF joint angles (the
paper's trunk-leg rest angle phi_0 is ``phi0_tl + pi``). Stiffnesses are N m / rad^nu.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hzdwalk.optim.exceptions import ConfigError
from hzdwalk.robot import ElasticCoupling, PowerLawSpring

#: Bounds that keep springs physical: stiffness >= 0, exponent > 0, rest angle near straight.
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

    @property
    def lower(self) -> np.ndarray:
        """Lower bounds of beta."""
        return np.array([PARAMETER_BOUNDS[p][0] for p in self.parameters])

    @property
    def upper(self) -> np.ndarray:
        """Upper bounds of beta."""
        return np.array([PARAMETER_BOUNDS[p][1] for p in self.parameters])

    @property
    def coupling_tags(self) -> list[str]:
        """The coupling each parameter belongs to: ``ll`` (leg-leg) or ``tl`` (trunk-leg)."""
        return [name.split("_", 1)[1].split("_")[0] for name in self.parameters]

    def start(self) -> np.ndarray:
        """Generic starting beta."""
        return np.array([PARAMETER_START[p] for p in self.parameters])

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
        if "k_ll" in b:
            nu = b.get("nu_ll", 1.0)
            out.append(ElasticCoupling("leg_leg", PowerLawSpring.symmetric(b["k_ll"], nu)))
        if "phi0_tl" in b:
            k_plus = b.get("k_tl_plus", b.get("k_tl", 0.0))
            k_minus = b.get("k_tl_minus", b.get("k_tl", 0.0))
            nu_plus = b.get("nu_tl_plus", b.get("nu_tl", 1.0))
            nu_minus = b.get("nu_tl_minus", b.get("nu_tl", 1.0))
            if trunk_leg_sides == "swapped":
                k_plus, k_minus, nu_plus, nu_minus = k_minus, k_plus, nu_minus, nu_plus
            spring = PowerLawSpring(k_plus, k_minus, nu_plus, nu_minus, b["phi0_tl"])
            out.append(ElasticCoupling("trunk_leg", spring))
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
    out = {"leg_leg": np.zeros_like(phi), "trunk_leg": np.zeros_like(phi)}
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
        if name in b:
            value = b[name]
        elif name in ("k_tl_plus", "k_tl_minus") and "k_tl" in b:
            value = b["k_tl"]
        elif name in ("nu_tl_plus", "nu_tl_minus"):
            value = b.get("nu_tl", 1.0)
        elif name.startswith("nu_"):
            value = 1.0
        elif name.startswith("k_"):
            value = 0.0
        else:
            value = PARAMETER_START[name]
        lo, hi = PARAMETER_BOUNDS[name]
        if not lo <= value <= hi:
            return None
        values.append(float(value))
    beta = np.array(values)
    phi = np.linspace(-1.5, 1.5, 61)
    before = _torques(parent, np.array([b[p] for p in parent.parameters]), phi)
    after = _torques(child, beta, phi)
    same = all(np.allclose(before[k], after[k], rtol=1e-12, atol=1e-12) for k in before)
    return beta if same else None


def get_topology(name: str) -> Topology:
    """Look up a topology by CLI name (clear error with a suggestion otherwise)."""
    if name not in TOPOLOGIES:
        raise ConfigError("topology", name, f"one of {list(TOPOLOGIES)}", TOPOLOGIES)
    return TOPOLOGIES[name]
