"""The paper's parameter studies (Sec. 4.2-4.3, App. A): sweeps of the structure optimization.

Each study varies one model parameter and, for every value, optimizes the motion without
spring (``none``) and the linear leg-leg spring (``lin-ll``, pattern search over k_ll) over
the speed grid. Results are checkpointed per variant, so a study resumes like any run.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from hzdwalk.optim.exceptions import ConfigError
from hzdwalk.optim.run_config import RunConfig, config_from_mapping
from hzdwalk.optim.run_settings import PAPER_SPEEDS, comparable_with_paper
from hzdwalk.robot import C_STAT_BAUER2015, BipedParameters, write_urdf


@dataclass(frozen=True)
class Variant:
    """One parameter value of a study.

    Attributes:
        label: Shown in tables, e.g. ``d_J = 4``.
        value: The varied parameter's value (for plots).
        changes: RunConfig fields to change (``damping``, ``mu0``, ``c_stat``, ``robot``).
        leg_scaling: ``(com_factor, gyration_factor)`` of App. A.2, or None.
        paper: The paper's numbers for this value (c_T w/o, with spring, saving, ...).
    """

    label: str
    value: float
    changes: dict[str, Any] = field(default_factory=dict)
    leg_scaling: tuple[float, float] | None = None
    paper: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Study:
    """A parameter study.

    Attributes:
        name: CLI name.
        parameter: What is varied (axis label with unit).
        variants: The values.
        figure: Which of the paper's figures it reproduces.
    """

    name: str
    parameter: str
    variants: tuple[Variant, ...]
    figure: str


C_STAT = C_STAT_BAUER2015


def _gyration_keeping_hip_inertia(com_factor: float) -> float:
    """The factor on i_l that keeps the leg's inertia about the hip, m_l (i_l^2 + r_l^2),
    when r_l is scaled by ``com_factor`` (possible only while it stays positive)."""
    leg = BipedParameters()
    i_l, r_l = leg.leg_gyration_radius, leg.leg_com
    return math.sqrt(i_l**2 + r_l**2 - (com_factor * r_l) ** 2) / i_l


STUDIES: dict[str, Study] = {
    s.name: s
    for s in (
        Study(
            "damping",
            "joint damping d_J [N m s/rad]",
            tuple(
                Variant(
                    f"d_J = {d:g}",
                    d,
                    {"damping": float(d)},
                    paper={"without": w, "saving_absolute": a, "saving": r, **e},
                )
                for d, w, a, r, e in (
                    (0, 0.117, 0.0664, 0.566, {"e_stat_saving": 0.769}),
                    (4, 0.135, 0.0622, 0.459, {}),
                    (8, 0.154, 0.0604, 0.393, {"e_stat_saving": 0.680}),
                    (16, 0.192, 0.0581, 0.303, {}),
                )
            ),
            "Figs. 26, 27",
        ),
        Study(
            "friction",
            "coefficient of static friction mu0 [-]",
            tuple(
                Variant(f"mu0 = {m:g}", m, {"mu0": m}, paper=p)
                for m, p in (
                    (0.6, {"with": 0.0509, "saving": 0.566}),
                    (0.8, {}),
                    (1.0, {"with": 0.0407, "saving": 0.653}),
                )
            ),
            "Fig. 28",
        ),
        Study(
            "static-power",
            "c_stat / c_stat* [-]",
            tuple(
                Variant(f"c_stat x {f:g}", f, {"c_stat": C_STAT * f}, paper={"saving": s})
                for f, s in ((0.1, 0.550), (1.0, 0.566), (10.0, 0.720))
            ),
            "Fig. 29",
        ),
        Study(
            "inertia",
            "leg scaling [-]",
            (
                Variant("nominal", 1.0, paper={"change": 0.0, "saving": 0.566}),
                Variant("r_l x 2/3", 2 / 3, leg_scaling=(2 / 3, 1.0), paper={"change": 0.008}),
                Variant("r_l x 3/2", 1.5, leg_scaling=(1.5, 1.0), paper={"change": 0.012}),
                Variant("i_l x 2/3", 2 / 3, leg_scaling=(1.0, 2 / 3), paper={"change": -0.066}),
                Variant(
                    "i_l x 3/2",
                    1.5,
                    leg_scaling=(1.0, 1.5),
                    paper={"change": 0.090, "saving": 0.629},
                ),
            ),
            "Figs. 24, 25",
        ),
        # other readings of App. A.2's r_l variation than "inertia" (J_l about the CoM kept):
        # which of them gives the paper's almost neutral change (+0.8 % / +1.2 %)?
        Study(
            "inertia-readings",
            "leg scaling [-]",
            (
                Variant("nominal", 1.0, paper={"change": 0.0}),
                Variant(
                    "r_l x 2/3, J about the hip kept",
                    2 / 3,
                    leg_scaling=(2 / 3, _gyration_keeping_hip_inertia(2 / 3)),
                    paper={"change": 0.008},
                ),
                Variant(
                    "r_l and i_l x 2/3", 2 / 3, leg_scaling=(2 / 3, 2 / 3), paper={"change": 0.008}
                ),
                Variant("r_l and i_l x 3/2", 1.5, leg_scaling=(1.5, 1.5), paper={"change": 0.012}),
            ),
            "App. A.2",
        ),
    )
}
#: Studies computed from the nominal results rather than a sweep.
ANALYSES = ("stability", "energy")


def get_study(name: str) -> Study | str:
    """A sweep study, or the name of an analysis of the nominal results."""
    if name in STUDIES:
        return STUDIES[name]
    if name in ANALYSES:
        return name
    known = [*STUDIES, *ANALYSES]
    raise ConfigError("study", name, f"one of {known}", known)


def variant_config(base: RunConfig, variant: Variant, folder: Path, topology: str) -> RunConfig:
    """The run configuration of one variant and topology (URDF regenerated for A.2)."""
    changes: dict[str, Any] = dict(variant.changes)
    if variant.leg_scaling is not None:
        params = BipedParameters().scaled_leg(*variant.leg_scaling)
        folder.mkdir(parents=True, exist_ok=True)
        changes["robot"] = str(write_urdf(folder / f"{params.name}.urdf", params))
    return config_from_mapping({"topology": topology, "beta": {}, **changes}, base)


def study_rows(
    study: Study, results: dict[str, dict[str, Any]], speeds: Sequence[float] = PAPER_SPEEDS
) -> list[dict[str, Any]]:
    """Table rows: ours beside the paper's, per variant (results keyed ``label/topology``).

    A reduced run (other speeds than the paper's grid) shows no paper values: its means are
    other quantities.
    """
    comparable = comparable_with_paper(speeds)
    rows = []
    nominal: float | None = None
    for variant in study.variants:
        without = results.get(f"{variant.label}/none", {}).get("mean_cost_of_transport")
        with_spring = results.get(f"{variant.label}/lin-ll", {}).get("mean_cost_of_transport")
        e_stat: dict[str, float] = {}
        for topology in ("none", "lin-ll"):
            gaits = results.get(f"{variant.label}/{topology}", {}).get("speeds", [])
            values = [g["metrics"]["e_stat"] for g in gaits if g.get("success")]
            if values:
                e_stat[topology] = float(np.mean(values))
        if nominal is None:
            nominal = without  # the first variant is the reference of "change"
        row: dict[str, Any] = {
            "variant": variant.label,
            "value": variant.value,
            "without": without,
            "with": with_spring,
            "k_ll": results.get(f"{variant.label}/lin-ll", {}).get("beta", {}).get("k_ll"),
            "saving_absolute": None,
            "saving": None,
            "e_stat_saving": None,
            "change": None,
            "paper": variant.paper if comparable else {},
        }
        if without is not None and with_spring is not None:
            row["saving_absolute"] = without - with_spring
            row["saving"] = 1 - with_spring / without
        if len(e_stat) == 2:
            row["e_stat_saving"] = 1 - e_stat["lin-ll"] / e_stat["none"]
        if without is not None and nominal is not None:
            row["change"] = without / nominal - 1
        deviations = {}
        for key, paper_value in row["paper"].items():
            ours = row.get(key)
            if ours is not None and paper_value:
                deviations[key] = ours / paper_value - 1 if key != "change" else ours - paper_value
        row["deviation"] = deviations
        rows.append(row)
    return rows


_PERCENTAGES = ("saving", "e_stat_saving", "change")


def deviation_text(row: dict[str, Any]) -> str:
    """Ours minus the paper's: relative for costs, in percentage points for percentages."""
    parts = []
    for key, paper_value in row["paper"].items():
        ours = row.get(key)
        if ours is None or paper_value is None:
            continue
        if key in _PERCENTAGES:
            parts.append(f"{key} {100 * (ours - paper_value):+.1f} pp")
        elif paper_value:
            parts.append(f"{key} {100 * (ours / paper_value - 1):+.1f} %")
    return ", ".join(parts) or "-"


def format_study(
    study: Study, rows: list[dict[str, Any]], speeds: Sequence[float] = PAPER_SPEEDS
) -> str:
    """Markdown table of a study (ours / paper), headed by the speeds of its means."""

    def cell(value: Any, percent: bool = False) -> str:
        if value is None or (isinstance(value, float) and not math.isfinite(value)):
            return "-"
        return f"{100 * value:.1f} %" if percent else f"{value:.4g}"

    grid = ", ".join(f"{v:g}" for v in speeds)
    if comparable_with_paper(speeds):
        head = f"Means over the paper's {len(speeds)} speeds ({grid} m/s); paper in brackets."
    else:
        head = (
            f"Reduced run: means over {len(speeds)} speeds ({grid} m/s), not comparable with "
            "the paper's means over 0.4 ... 2.2 m/s (no paper values shown)."
        )
    lines = [
        head,
        "",
        f"| {study.parameter} | mean c_T w/o (paper) | with lin. l_l (paper) | k_ll | "
        "Δc_T (paper) | saving (paper) | e_stat saving (paper) | c_T w/o change (paper) | "
        "deviation from the paper |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        p = r["paper"]
        lines.append(
            f"| {r['variant']} | {cell(r['without'])} ({cell(p.get('without'))}) | "
            f"{cell(r['with'])} ({cell(p.get('with'))}) | {cell(r['k_ll'])} | "
            f"{cell(r['saving_absolute'])} ({cell(p.get('saving_absolute'))}) | "
            f"{cell(r['saving'], True)} ({cell(p.get('saving'), True)}) | "
            f"{cell(r['e_stat_saving'], True)} ({cell(p.get('e_stat_saving'), True)}) | "
            f"{cell(r['change'], True)} "
            f"({cell(p.get('change'), True)}) | {deviation_text(r)} |"
        )
    return "\n".join(lines)


def tiny(base: RunConfig) -> RunConfig:
    """A quick configuration for tests: two speeds, coarse grid, loose tolerances and the
    local pattern search only."""
    optimizer = replace(base.optimizer, max_iterations=80)
    return replace(
        base,
        speeds=(0.8, 1.2),
        tol_mesh=0.1,
        mesh=0.1,
        search="pattern",
        inner=base.inner.with_values(n_theta=101, optimizer=optimizer),
    )


Runner = Callable[[RunConfig, Path], dict[str, Any]]
