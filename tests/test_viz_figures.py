"""Every figure is produced with sensible axes from a small results fixture."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from hzdwalk.hzd import write_json_atomic
from hzdwalk.optim.gait_optimizer import OptimizerOptions
from hzdwalk.optim.run_settings import RunSettings
from hzdwalk.optim.spring_optimizer import optimize_springs
from hzdwalk.optim.spring_topologies import get_topology
from hzdwalk.viz.figures import (
    FIGURES,
    _line_figure,
    _series,
    load_results,
    make_figures,
    table3_figure,
    write_index,
)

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
    table = Path(__file__).resolve().parents[1] / "results" / "table3" / "table3.json"
    (folder / "table3.json").write_text(table.read_text())  # the committed Table 3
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
    if function is _line_figure:  # the curves are the results' metrics, in plotting order
        keys, rows = arguments[0], arguments[3] if len(arguments) > 3 else ("none", "lin-ll")
        scale = arguments[4] if len(arguments) > 4 else 1.0
        expected = [_series(results[r], k) for r in rows if r in results for k, _ in keys]
        plotted = fig.axes[0].get_lines()
        assert len(plotted) == len(expected), name
        for line, (speeds, values) in zip(plotted, expected, strict=True):
            assert_allclose(line.get_xdata(), speeds, err_msg=name)
            assert_allclose(
                line.get_ydata(), scale * values, err_msg=f"{name}: {line.get_label()}"
            )


def test_table3_figure_shows_the_committed_numbers(results_folder):
    table = json.loads((results_folder / "table3.json").read_text())
    fig = table3_figure(table)
    bars = fig.axes[0].patches
    rows = [r for r in table["rows"] if r.get("mean_cost_of_transport") is not None]
    assert len(rows) == 11 and len(bars) == 2 * len(rows)
    ours = [b.get_height() for b in bars[: len(rows)]]
    paper = [b.get_height() for b in bars[len(rows) :]]
    assert_allclose(ours, [r["mean_cost_of_transport"] for r in rows])
    assert_allclose(paper, [r["paper_mean_cost_of_transport"] for r in rows])
    labels = [t.get_text() for t in fig.axes[0].get_xticklabels()]
    assert labels == [r["label"] for r in rows]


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
