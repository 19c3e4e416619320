"""Figures of the parameter studies (Figs. 19, 20, 24-29) from ``biped study`` reports."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hzdwalk.viz.figures import FIGURES, new_figure


def study_figures(report: dict[str, Any], folder: str | Path) -> list[Path]:
    """Write the study's figure(s) into ``folder``; returns the files."""
    folder = Path(folder)
    written = []
    if "parameter" in report:
        rows = report["rows"]
        fig, (left, right) = new_figure((10, 4), 2)
        x = [r["value"] for r in rows]
        for key, label in (("without", "w/o spring"), ("with", "lin. l_l spring")):
            left.plot(x, [r[key] for r in rows], "-o", label=f"{label} (ours)")
            paper = [r["paper"].get(key) for r in rows]
            if any(p is not None for p in paper):
                left.plot(x, paper, "x", ms=8, label=f"{label} (paper)")
        left.set_xlabel(report["parameter"])
        left.set_ylabel("mean cost of transport [-]")
        right.plot(x, [100 * (r["saving"] or 0) for r in rows], "-o", label="ours")
        paper = [r["paper"].get("saving") for r in rows]
        if any(p is not None for p in paper):  # a reduced run has no paper values
            right.plot(
                x,
                [100 * p if p is not None else float("nan") for p in paper],
                "x",
                ms=8,
                label="paper",
            )
        right.set_xlabel(report["parameter"])
        right.set_ylabel("relative saving by the spring [%]")
        for ax in (left, right):
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        fig.suptitle(f"{report['study']} study ({report['figure']})")
        fig.tight_layout()
        path = folder / f"{report['study']}.png"
        fig.savefig(path, dpi=110)
        written.append(path)
    else:
        names = {
            "stability": ("fig19_floquet", "fig20_basin"),
            "energy": (
                "fig08_specific_energies",
                "fig11_impact_loss",
                "fig13_frequencies",
                "fig17_energy_losses",
                "fig18_energy_efforts",
            ),
        }[report["study"]]
        results = report["nominal"]
        for name in names:
            function, arguments = FIGURES[name]
            fig = function(results, *arguments)
            if fig is None:  # no data for it in these results
                continue
            path = folder / f"{name}.png"
            fig.savefig(path, dpi=110)
            written.append(path)
    return written
