"""Every study runs on a tiny configuration and writes its table and figure."""

from __future__ import annotations

import json

import pytest

from hzdwalk.biped.cli import main
from hzdwalk.optim.exceptions import ConfigError
from hzdwalk.optim.studies import STUDIES, get_study


@pytest.mark.parametrize("name", [*STUDIES, "stability", "energy"])
def test_study_tiny(name, tmp_path, capsys):
    out = tmp_path / name
    assert main(["study", name, "--tiny", "--workers", "2", "--out", str(out)]) == 0
    report = json.loads((out / f"{name}.json").read_text())
    assert report["study"] == name
    pngs = list(out.glob("*.png"))
    assert pngs and all(p.stat().st_size > 10_000 for p in pngs)
    if name in STUDIES:
        rows = report["rows"]
        assert [r["variant"] for r in rows] == [v.label for v in STUDIES[name].variants]
        for r in rows:
            assert r["without"] is not None and r["with"] is not None, r
            assert 0 < r["with"] < r["without"]  # the spring saves energy
        table = (out / f"{name}.md").read_text()
        assert table.count("\n") == len(rows) + 4  # head, blank, header, separator
        # two speeds: its means are no paper quantity, so no paper value is compared
        assert table.startswith("Reduced run: means over 2 speeds (0.8, 1.2 m/s)"), table
        assert all(r["paper"] == {} and r["deviation"] == {} for r in rows)
    elif name == "stability":
        assert all(0 < r["floquet_multiplier"] < 1 for r in report["rows"])
        assert all(r["inside_converges"] for r in report["rows"])
        # a start beyond the basin's slow bound falls back before the impact
        assert all(r["outside_fails"] for r in report["rows"]), report["rows"]
    else:
        assert {r["topology"] for r in report["rows"]} == {"none", "lin-ll"}


def test_unknown_study():
    with pytest.raises(ConfigError, match="did you mean 'damping'"):
        get_study("dampin")
