"""The README's Python code runs as printed (each block in a fresh folder)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
DOCS = README.parent / "docs"
RESULTS_DOC = DOCS / "results.md"
OPTIMIZATION_DOC = DOCS / "optimization.md"
PAGES = [README, *sorted(DOCS.glob("*.md"))]
BLOCKS = [
    (page.relative_to(README.parent), index, block)
    for page in PAGES
    for index, block in enumerate(
        re.findall(r"```python\n(.*?)```", page.read_text(), flags=re.DOTALL), start=1
    )
]


def test_readme_has_python_blocks():
    assert sum(1 for page, _, _ in BLOCKS if page.name == "README.md") >= 3


@pytest.mark.parametrize(
    ("page", "index", "block"), BLOCKS, ids=[f"{p}:{i}" for p, i, _ in BLOCKS]
)
def test_documented_python_block_runs(page, index, block, tmp_path, monkeypatch, capsys):
    """Every Python block of the README and of docs/ runs as printed, in a fresh folder."""
    monkeypatch.chdir(tmp_path)
    code = compile(block, f"{page} python block {index}", "exec")
    exec(code, {"__name__": f"doc_block_{index}"})


def test_documentation_links_resolve():
    """Every relative link of the README and docs/ names a file of the tree."""
    for page in PAGES:
        for target in re.findall(r"\]\(([^)#:]+)(?:#[^)]*)?\)", page.read_text()):
            assert (page.parent / target).exists(), f"{page.name} links a missing {target}"


def test_results_table3_is_the_committed_run():
    """Every row of the committed ``results/table3/table3.md`` stands in docs/results.md and
    the README as is, with its wall time, and that table is the committed summary's (mean
    c_T of each row recomputed)."""
    import json

    folder = README.parent / "results" / "table3"
    table = (folder / "table3.md").read_text().strip().splitlines()
    for doc in (RESULTS_DOC, README):
        text = doc.read_text()
        for line in table:
            assert line in text, f"{doc.name} lacks the committed Table 3 line: {line}"
    wall = json.loads((folder / "table3.json").read_text())["wall_time"]
    assert f"{wall:.0f} s ({wall / 60:.1f} min)" in README.read_text()
    summary = json.loads((folder / "table3.json").read_text())
    for row in summary["rows"]:
        data = json.loads(
            (folder / row["topology"] / f"springs_{row['topology']}.json").read_text()
        )
        costs = [g["cost_of_transport"] for g in data["speeds"]]
        assert abs(sum(costs) / len(costs) - row["mean_cost_of_transport"]) < 1e-12
        assert f"| {row['mean_cost_of_transport']:.4f} |" in text, row["label"]


@pytest.mark.parametrize(
    "name", ["damping", "friction", "static-power", "inertia", "inertia-readings"]
)
def test_results_study_tables_are_recomputed_from_the_committed_reports(name):
    """Each study table in docs/results.md, regenerated from its committed report."""
    import json

    from hzdwalk.optim.run_settings import PAPER_SPEEDS
    from hzdwalk.optim.studies import STUDIES, format_study

    report = json.loads(
        (README.parent / "results" / "studies" / name / f"{name}.json").read_text()
    )
    study = STUDIES[name]
    # our numbers from the report, the paper's from their one home (optim.studies)
    rows = [dict(r, paper=v.paper) for r, v in zip(report["rows"], study.variants, strict=True)]
    assert [r["variant"] for r in rows] == [v.label for v in study.variants]
    table = format_study(study, rows, report.get("speeds", PAPER_SPEEDS))
    text = RESULTS_DOC.read_text()
    for line in table.splitlines():
        if line.startswith("| ") and not line.startswith(f"| {study.parameter} |"):
            assert line in text, f"docs/results.md lacks the {name} row: {line}"


def test_readme_links_the_results():
    assert "docs/results.md" in README.read_text()


def test_study_findings_are_the_committed_reports():
    """The inertia and friction numbers docs/optimization.md quotes, recomputed from the
    reports."""
    import json

    def rows(name):
        path = README.parent / "results" / "studies" / name / f"{name}.json"
        return {r["variant"]: r for r in json.loads(path.read_text())["rows"]}

    def pct(x):
        return f"{100 * x:+.1f} %".replace("-", "−")

    inertia, readings, friction = rows("inertia"), rows("inertia-readings"), rows("friction")
    nominal = inertia["nominal"]["with"]
    quoted = [
        f"{pct(inertia['r_l x 2/3']['change'])} / {pct(inertia['r_l x 3/2']['change'])}",
        f"r_l × 2/3 gives {pct(readings['r_l x 2/3, J about the hip kept']['change'])}",
        f"{pct(readings['r_l and i_l x 2/3']['change'])} / "
        f"{pct(readings['r_l and i_l x 3/2']['change'])}",
        f"{pct(inertia['i_l x 2/3']['change'])} / {pct(inertia['i_l x 3/2']['change'])}",
        f"{pct(inertia['i_l x 2/3']['with'] / nominal - 1)} / "
        f"{pct(inertia['i_l x 3/2']['with'] / nominal - 1)}",
        f"({100 * inertia['i_l x 3/2']['saving']:.1f} % against 62.9 %)",
        f"{friction['mu0 = 1']['with']:.5f}",
        f"{pct(friction['mu0 = 1']['with'] / 0.0407 - 1)}, k_ll {friction['mu0 = 1']['k_ll']:.0f}",
    ]
    text = " ".join(OPTIMIZATION_DOC.read_text().split())  # line breaks as spaces
    for number in quoted:
        assert number in text, f"docs/optimization.md lacks the committed value {number}"


def test_results_rabbit5_table3_is_the_committed_run():
    """RABBIT's Table 3 (beyond the paper) in docs/results.md is the committed run's
    table3.md, line by line, and each row's mean c_T is the mean of its verified gaits."""
    import json

    folder = README.parent / "results" / "rabbit5_table3"
    text = RESULTS_DOC.read_text()
    for line in (folder / "table3.md").read_text().strip().splitlines():
        assert line in text, f"results.md lacks the committed RABBIT line: {line}"
    summary = json.loads((folder / "table3.json").read_text())
    assert summary["robot"] == "rabbit5" and len(summary["speeds"]) == 10
    for row in summary["rows"]:
        data = json.loads(
            (folder / row["topology"] / f"springs_{row['topology']}.json").read_text()
        )
        assert data["success"], row["topology"]
        costs = [g["cost_of_transport"] for g in data["speeds"]]
        assert abs(sum(costs) / len(costs) - row["mean_cost_of_transport"]) < 1e-12
    assert (README.parent / "docs" / "rabbit5_savings.png").is_file()
    saving = {row["topology"]: row["saving"] for row in summary["rows"]}
    readme = README.read_text()
    assert f"({saving['lin-tl'] * 100:.0f} %\nlinear, {saving['nlin-tl'] * 100:.0f} %" in readme
    assert max(saving[f"{law}-kn"] for law in ("lin", "2lin", "2nlin")) < 0.02
    assert f"({saving['nlin-kn'] * 100:.1f} %)" in readme  # the knee stop


def test_inertia_reading_numbers_are_the_models():
    """The hip-inertia and Eq. 89 eigenfrequency changes docs/optimization.md quotes for the
    four leg variations, recomputed from the model's leg (Table 1)."""
    import math

    from hzdwalk.robot import BipedParameters

    leg = BipedParameters()
    m, r, i = leg.leg_mass, leg.leg_com, leg.leg_gyration_radius
    assert abs(i - 0.285) < 5e-4 and abs(r - 0.335) < 1e-9

    def hip(rf, i_f):
        return m * ((i_f * i) ** 2 + (rf * r) ** 2) / (m * (i**2 + r**2)) - 1

    def frequency(rf, i_f):
        f = math.sqrt(rf * r / ((i_f * i) ** 2 + (rf * r) ** 2))
        return f / math.sqrt(r / (i**2 + r**2)) - 1

    def pct(x, digits=0):
        return f"{100 * x:+.{digits}f} %".replace("-", "−")

    variations = [(2 / 3, 1.0), (1.5, 1.0), (1.0, 2 / 3), (1.0, 1.5)]
    inertia = [pct(hip(*v)) for v in variations]
    eigen = [pct(frequency(*v), 1) for v in variations]
    text = " ".join(OPTIMIZATION_DOC.read_text().split())
    assert f"by {inertia[0]} / {inertia[1]} (r_l) and {inertia[2]} / {inertia[3]} (i_l)" in text
    assert f"by {eigen[0]} / {eigen[1]} (r_l:" in text
    assert f"{eigen[2]} / {eigen[3]} (i_l)" in text


def test_walk_run_comparison_is_the_committed_run():
    """docs/running.md quotes results/walk_run/walk_run.md line by line, that table is the
    example's rendering of the committed walk_run.json, and every c_T in it is of a
    verified gait."""
    import importlib.util
    import json

    folder = README.parent / "results" / "walk_run"
    spec = importlib.util.spec_from_file_location(
        "walk_run_comparison", README.parent / "examples" / "walk_run_comparison.py"
    )
    assert spec is not None and spec.loader is not None
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    data = json.loads((folder / "walk_run.json").read_text())
    table = (folder / "walk_run.md").read_text()
    assert example.markdown(data) == table
    text = (DOCS / "running.md").read_text()
    for line in table.strip().splitlines():
        assert line in text, f"running.md lacks the committed line: {line}"
    readme = README.read_text()
    for line in table.splitlines():
        if line.startswith(("Walk-run transition", "Mean c_T saved")):
            assert line in readme, f"the README lacks the committed line: {line}"
    for gait in ("walk", "run"):
        for key in ("none", "lin-ll"):
            for row in data[gait][key]:
                assert (row["cost_of_transport"] is not None) == row["success"]
