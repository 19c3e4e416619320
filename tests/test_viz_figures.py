"""Every figure is produced with sensible axes from a small results fixture."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hzd import write_json_atomic
from optim.gait_optimizer import OptimizerOptions
from optim.run_settings import RunSettings
from optim.spring_optimizer import optimize_springs
from optim.spring_topologies import get_topology
from viz.figures import FIGURES, load_results, make_figures, write_index

SETTINGS = RunSettings(n_theta=101, optimizer=OptimizerOptions(max_iterations=200))


@pytest.fixture(scope="module")
def results_folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("results")
    for name, beta in (("none", []), ("lin-ll", [900.0])):
        result = optimize_springs(
            get_topology(name),
            SETTINGS,
            (0.6, 1.0, 1.4),
            np.array(beta),
            tol_mesh=0.5,
            mesh=0.25,
            search="pattern",
        )
        data = result.to_dict()
        data["settings"] = {"settings": SETTINGS.to_dict()}
        assert all(g.success for g in result.gaits.values()), name
        write_json_atomic(folder / name / f"springs_{name}.json", data)
    rows = [
        {"label": "w/o", "mean_cost_of_transport": 0.11, "paper_mean_cost_of_transport": 0.1173},
        {
            "label": "lin. l_l",
            "mean_cost_of_transport": 0.05,
            "paper_mean_cost_of_transport": 0.0509,
        },
    ]
    (folder / "table3.json").write_text(json.dumps({"rows": rows}))
    return folder


def test_all_figures_written(results_folder, tmp_path):
    import matplotlib.image as image

    written = make_figures(results_folder, tmp_path)
    names = {p.stem for p in written}
    assert names == set(FIGURES) | {"table3_comparison"}
    for path in written:
        pixels = image.imread(path)
        assert pixels.shape[0] > 300 and pixels.shape[1] > 500, path.name
        assert np.std(pixels[..., :3]) > 0.05, f"{path.name} looks blank"
    index = write_index(tmp_path, written, [])
    assert all(p.name in index.read_text() for p in written)


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_figure_axes_are_sensible(results_folder, name):
    import matplotlib.pyplot as plt

    results = load_results(results_folder)
    function, arguments = FIGURES[name]
    fig = function(results, *arguments)
    for ax in fig.axes:
        assert "[" in ax.get_xlabel() and "[" in ax.get_ylabel(), (name, ax.get_xlabel())
        lines = ax.get_lines()
        assert lines, name
        for line in lines:
            x, y = line.get_xdata(), line.get_ydata()
            if len(x) > 2:  # curves over speed: finite and within the speeds of the fixture
                assert np.all(np.isfinite(y)), name
        if "speed" in ax.get_xlabel():
            low, high = ax.get_xlim()
            assert low < 0.6 and high > 1.4
    plt.close(fig)


def test_figures_without_data_are_skipped_without_warnings(tmp_path):
    """Results of one topology (lin. l_l only, as a RABBIT run may be): no empty figure."""
    import shutil
    import warnings
    from pathlib import Path

    source = Path(__file__).resolve().parents[1] / "results" / "table3" / "lin-ll"
    folder = tmp_path / "lin-ll"
    shutil.copytree(source, folder, ignore=shutil.ignore_patterns("*.checkpoint.jsonl"))
    skipped: list[str] = []
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # e.g. matplotlib's "no artists with labels"
        written = make_figures(folder, tmp_path / "figures", skipped)
    assert skipped == ["fig07_motion_without_spring", "fig08_specific_energies"]
    assert {p.stem for p in written} == set(FIGURES) - set(skipped)
