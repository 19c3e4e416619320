"""The README's Python code runs as printed (each block in a fresh folder)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
RESULTS_DOC = README.parent / "docs" / "results.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.DOTALL)


def test_readme_has_python_blocks():
    assert len(BLOCKS) >= 3


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_python_block_runs(index, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    code = compile(BLOCKS[index], f"README.md python block {index + 1}", "exec")
    exec(code, {"__name__": f"readme_block_{index + 1}"})


def test_results_table3_is_the_committed_run():
    """Every row of the committed ``results/table3/table3.md`` stands in docs/results.md as
    is, and that table is the committed summary's (mean c_T of each row recomputed)."""
    import json

    folder = README.parent / "results" / "table3"
    table = (folder / "table3.md").read_text().strip().splitlines()
    text = RESULTS_DOC.read_text()
    for line in table:
        assert line in text, f"docs/results.md lacks the committed Table 3 line: {line}"
    summary = json.loads((folder / "table3.json").read_text())
    for row in summary["rows"]:
        data = json.loads(
            (folder / row["topology"] / f"springs_{row['topology']}.json").read_text()
        )
        costs = [g["cost_of_transport"] for g in data["speeds"]]
        assert abs(sum(costs) / len(costs) - row["mean_cost_of_transport"]) < 1e-12
        assert f"| {row['mean_cost_of_transport']:.4f} |" in text, row["label"]


@pytest.mark.parametrize("name", ["damping", "friction", "static-power", "inertia"])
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
