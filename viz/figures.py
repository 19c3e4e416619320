"""The paper's figures regenerated from ``springs``/``table3`` results (matplotlib, PNG).

Inputs are the result files ``springs_<topology>.json`` (per-speed gaits and metrics). The
comparison figures use the rows ``none`` (w/o spring) and ``lin-ll`` (linear leg-leg
spring) when both are present. Stick figures and the inverted-pendulum comparison re-read
the gaits through :mod:`hzd` (forward kinematics of the stored orbit).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from hzdwalk.hzd import write_text_atomic
from hzdwalk.hzd.pendulum_impact import pendulum_impact_loss
from hzdwalk.optim.result_files import read_spring_result, read_table3_summary

LABELS = {"none": "w/o spring", "lin-ll": "lin. l_l spring"}


def new_figure(figsize: tuple[float, float], ncols: int = 1, squeeze: bool = True) -> Any:
    """(figure, axes) drawn off-screen: a matplotlib ``Figure`` without pyplot, so neither
    the process's backend nor pyplot's figure list is touched (saved with ``savefig``)."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=figsize)
    return figure, figure.subplots(1, ncols, squeeze=squeeze)


def load_results(source: str | Path) -> dict[str, dict[str, Any]]:
    """Spring results by topology from a folder (searched recursively) or one result file."""
    source = Path(source)
    files = [source] if source.is_file() else sorted(source.rglob("springs_*.json"))
    results = {}
    for path in files:
        if path.name.endswith(".partial.json"):
            continue
        data = read_spring_result(path)
        if "speeds" in data and "topology" in data:
            data["_folder"] = str(path.parent)
            results[data["topology"]] = data
    return results


def _series(data: dict[str, Any], key: str) -> tuple[np.ndarray, np.ndarray]:
    rows = [s for s in data["speeds"] if s["success"]]
    speeds = np.array([s["speed"] for s in rows])
    values = np.array(
        [np.nan if s["metrics"].get(key) is None else s["metrics"][key] for s in rows]
    )
    return speeds, values


def _line_figure(
    results,
    keys: list[tuple[str, str]],
    ylabel: str,
    title: str,
    rows: tuple[str, ...] = ("none", "lin-ll"),
    scale: float = 1.0,
):
    present = [
        row
        for row in rows
        if row in results and any(np.isfinite(_series(results[row], k)[1]).any() for k, _ in keys)
    ]
    if not present:
        return None  # no data for this figure: skipped
    fig, ax = new_figure((6, 4))
    for row in present:
        style = "-" if row == "none" else "--"
        for key, label in keys:
            v, y = _series(results[row], key)
            name = f"{label}, {LABELS.get(row, row)}" if len(keys) > 1 else LABELS.get(row, row)
            ax.plot(v, scale * y, style, marker="o", ms=3, label=name)
    ax.set_xlabel("speed [m/s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def _case(data: dict[str, Any], gait: dict[str, Any]):
    """The gait of one speed of a springs result, with its robot and springs."""
    from hzdwalk.optim.inner_solve import InnerResult
    from hzdwalk.optim.run_settings import RunSettings

    settings = RunSettings.from_dict(data.get("settings", {}).get("settings", {}))
    return InnerResult.from_dict(gait).gait_case(settings, data["topology"])


def stick_figure(results, row: str, title: str):
    """Figs. 7 and 14: the robot at five equidistant instants of a step, three speeds."""
    data = results[row]
    gaits = [g for g in data["speeds"] if g["success"]]
    chosen = [gaits[0], gaits[len(gaits) // 2], gaits[-1]] if len(gaits) >= 3 else gaits
    fig, axes = new_figure((3.2 * len(chosen), 3.6), len(chosen), squeeze=False)
    for ax, gait in zip(axes[0], chosen, strict=True):
        case = _case(data, gait)
        e = case.evaluate()
        biped = case.biped
        model, kin = biped.model, biped.model.createData()
        pitch_joint = model.getJointId(biped.description.base_joints[2])
        trunk_com = model.inertias[pitch_joint].lever
        for k, t in enumerate(np.linspace(0.0, e.step_time, 5)):
            q = np.array([np.interp(t, e.time, e.q[:, i]) for i in range(biped.n)])
            q_full = biped.full_configuration(q)
            pin.forwardKinematics(model, kin, q_full)
            pin.updateFramePlacements(model, kin)
            hip = kin.oMi[pitch_joint].translation[[0, 2]]
            top = kin.oMi[pitch_joint].act(2.0 * trunk_com)[[0, 2]]
            shade = 0.25 + 0.15 * k
            ax.plot([hip[0], top[0]], [hip[1], top[1]], color=(shade, shade, shade), lw=3)
            for leg, color in zip(biped.leg_joints, ("tab:blue", "tab:orange"), strict=True):
                points = [hip] + [
                    kin.oMi[model.getJointId(j)].translation[[0, 2]] for j in leg[1:]
                ]
                foot = biped.foot_frame_ids[0 if color == "tab:blue" else 1]
                points.append(kin.oMf[foot].translation[[0, 2]])
                xs, zs = zip(*points, strict=True)
                ax.plot(xs, zs, color=color, alpha=shade)
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_aspect("equal")
        ax.set_xlim(-0.8, 1.0)
        ax.set_ylim(-0.05, 1.6)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("z [m]")
        ax.set_title(f"{gait['speed']:.1f} m/s")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def impact_figure(results):
    """Fig. 11: impact loss of the multibody model vs the inverted pendulum (Eq. 88)."""
    if not any(row in results for row in ("none", "lin-ll")):
        return None  # no data: skipped
    fig, ax = new_figure((6, 4))
    for row in ("none", "lin-ll"):
        if row not in results:
            continue
        data = results[row]
        speeds, multibody, pendulum = [], [], []
        for gait in (g for g in data["speeds"] if g["success"]):
            case = _case(data, gait)
            e = case.evaluate()
            speeds.append(gait["speed"])
            multibody.append(e.e_imp)
            pendulum.append(pendulum_impact_loss(case.biped, e.q[-1], e.dq[-1]))
        ax.plot(speeds, multibody, "-o", ms=3, label=f"multibody, {LABELS[row]}")
        ax.plot(
            speeds,
            pendulum,
            ":",
            marker="s",
            ms=3,
            label=f"inverted pendulum (Eq. 88), {LABELS[row]}",
        )
    ax.set_xlabel("speed [m/s]")
    ax.set_ylabel("specific impact loss e_imp [-]")
    ax.set_title("Fig. 11: impact loss vs inverted pendulum")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def table3_figure(table: dict[str, Any]):
    """Table 3 comparison: mean c_T of every topology, ours beside the paper's."""
    rows = [r for r in table["rows"] if r.get("mean_cost_of_transport") is not None]
    fig, ax = new_figure((7, 4))
    x = np.arange(len(rows))
    ax.bar(x - 0.2, [r["mean_cost_of_transport"] for r in rows], 0.4, label="ours")
    ax.bar(x + 0.2, [r["paper_mean_cost_of_transport"] for r in rows], 0.4, label="paper")
    ax.set_xticks(x, [r["label"] for r in rows], rotation=40, ha="right", fontsize=7)
    ax.set_ylabel("mean cost of transport [-]")
    ax.set_title("Table 3: mean c_T on 0.4 ... 2.2 m/s")
    ax.legend()
    fig.tight_layout()
    return fig


#: Bar colours of the coupling families in the savings figure (by the row's first tag).
FAMILY_COLORS = {"ll": "#3a6fc4", "tl": "#e08a1e", "kn": "#3b9a4a", "ts": "#9b4fc0",
                 "ss": "#c4403a", "none": "#888888"}  # fmt: skip


def savings_figure(table: dict[str, Any], robot: str):
    """A robot's Table 3 at a glance: the saving of each topology against no spring
    (sorted, best on top; colour by coupling kind)."""
    rows = [r for r in table["rows"] if r.get("saving") is not None and r["topology"] != "none"]
    rows.sort(key=lambda r: r["saving"])
    fig, ax = new_figure((7, 0.28 * len(rows) + 1.4))
    y = np.arange(len(rows))
    tags = [r["topology"].split("-", 1)[1].split("+")[0] for r in rows]
    percent = [100 * r["saving"] for r in rows]
    ax.barh(y, percent, color=[FAMILY_COLORS[t] for t in tags])
    for i, value in enumerate(percent):
        ax.text(value + 0.5, i, f"{value:.1f} %", va="center", fontsize=7)
    ax.set_yticks(y, [r["label"] for r in rows], fontsize=7)
    ax.set_xlim(min([0.0, *percent]) * 1.1, max([1.0, *percent]) * 1.18)
    ax.set_xlabel("saving of mean c_T against no spring [%]")
    ax.set_title(f"{robot}: which spring saves how much")
    ax.axvline(0.0, color="black", linewidth=0.6)
    fig.tight_layout()
    return fig


FIGURES: dict[str, tuple[Callable[..., Any], tuple]] = {
    "fig07_motion_without_spring": (stick_figure, ("none", "Fig. 7: motion w/o spring")),
    "fig14_motion_with_spring": (stick_figure, ("lin-ll", "Fig. 14: motion with lin. l_l")),
    "fig08_specific_energies": (
        _line_figure,
        (
            [
                ("cost_of_transport", "c_T"),
                ("e_mech_pos", "e+_mech"),
                ("e_mech_neg", "e-_mech"),
                ("e_imp", "e_imp"),
                ("e_stat", "e_stat"),
            ],
            "specific energy [-]",
            "Fig. 8: specific energies w/o spring",
            ("none",),
        ),
    ),
    "fig11_impact_loss": (impact_figure, ()),
    "fig12_mean_com": (
        _line_figure,
        ([("mean_com_x", "mean r_CoMx")], "mean horizontal CoM position [m]", "Fig. 12: mean CoM"),
    ),
    "fig13_frequencies": (
        _line_figure,
        (
            [("double_step_frequency", "f_DS"), ("swing_leg_eigenfrequency", "f_SM0 (Eq. 89)")],
            "frequency [Hz]",
            "Fig. 13: double-step vs swing-leg frequency",
        ),
    ),
    "fig15_step_length": (
        _line_figure,
        ([("step_length", "r2x")], "step length [m]", "Fig. 15: step length"),
    ),
    "fig16_trunk_angle": (
        _line_figure,
        (
            [("mean_trunk_angle", "q3")],
            "mean trunk angle q3 [rad] (<0: forward)",
            "Fig. 16: trunk inclination",
        ),
    ),
    "fig17_energy_losses": (
        _line_figure,
        (
            [("e_mech_neg", "e-_mech"), ("e_imp", "e_imp")],
            "specific energy loss [-]",
            "Fig. 17: energy losses",
        ),
    ),
    "fig18_energy_efforts": (
        _line_figure,
        (
            [("cost_of_transport", "c_T"), ("e_stat", "e_stat")],
            "specific energy effort [-]",
            "Fig. 18: energy efforts",
        ),
    ),
    "fig19_floquet": (
        _line_figure,
        (
            [("floquet_multiplier", "delta0^2")],
            "Floquet multiplier delta0^2 [-]",
            "Fig. 19: stability",
        ),
    ),
    "fig20_basin": (
        _line_figure,
        (
            [("basin_relative_size", "s_B")],
            "relative basin size s_B [-]",
            "Fig. 20: basin of attraction",
        ),
    ),
}


def make_figures(
    source: str | Path, out: str | Path, skipped: list[str] | None = None
) -> list[Path]:
    """Write every figure the results allow into ``out``; returns the files written.

    Args:
        source: A results folder (searched for ``springs_*.json``) or one result file.
        out: Folder of the PNG files.
        skipped: If given, receives the names of the figures without data.
    """
    results = load_results(source)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, (function, arguments) in FIGURES.items():
        if not results:
            break
        fig = None
        if function is not stick_figure or arguments[0] in results:
            fig = function(results, *arguments)
        if fig is None:
            if skipped is not None:
                skipped.append(name)
            continue
        path = out / f"{name}.png"
        fig.savefig(path, dpi=110)
        written.append(path)
    table = Path(source) / "table3.json" if Path(source).is_dir() else None
    if table is not None and table.is_file():
        summary = read_table3_summary(table)
        paper = all(r.get("paper_mean_cost_of_transport") is not None for r in summary["rows"])
        robot = summary.get("robot", Path(source).name)
        fig = table3_figure(summary) if paper else savings_figure(summary, robot)
        path = out / ("table3_comparison.png" if paper else "table3_savings.png")
        fig.savefig(path, dpi=110)
        written.append(path)
    return written


def write_index(out: str | Path, figures: list[Path], playbacks: list[Path]) -> Path:
    """An index.html showing the figures and linking the playbacks."""
    from html import escape
    from urllib.parse import quote

    out = Path(out)
    items = "\n".join(
        f'<figure><img src="{escape(quote(p.name))}" width="600">'
        f"<figcaption>{escape(p.stem)}</figcaption></figure>"
        for p in figures
    )
    links = "\n".join(
        f'<li><a href="{escape(quote(p.name))}">{escape(p.stem)}</a></li>' for p in playbacks
    )
    html = (
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>hzdwalk results</title>"
        "</head><body><h1>hzdwalk results</h1>"
        + (f"<h2>Gait playbacks</h2><ul>{links}</ul>" if links else "")
        + f"<h2>Figures</h2>{items}</body></html>\n"
    )
    return write_text_atomic(out / "index.html", html)
