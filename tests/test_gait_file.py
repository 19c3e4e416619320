"""Gait files: round trip, validation with clear errors, and the evaluate/simulate CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from hzdwalk.biped.cli import main
from hzdwalk.hzd import GaitCase, GaitFileError, ModelSettings, load_gait, symmetric_gait
from hzdwalk.robot import ElasticCoupling, PowerLawSpring

REQUIRED_KEYS = {
    "cost_of_transport",
    "speed",
    "step_length",
    "step_time",
    "theta_plus",
    "theta_minus",
    "delta0",
    "floquet_multiplier",
    "L1_minus",
    "basin_relative_size",
    "e_mech_pos",
    "e_mech_neg",
    "e_imp",
    "e_ela",
    "e_stat",
    "feasible",
    "constraints",
}


@pytest.fixture
def gait_path(tmp_path, biped):
    settings = ModelSettings(
        couplings=(ElasticCoupling("leg_leg", PowerLawSpring.symmetric(300.0)),), mu0=0.8
    )
    case = GaitCase("bauer2015", biped, symmetric_gait(biped, 0.2, -0.1), settings, 0.85)
    return case.save(tmp_path / "gait.json")


def test_round_trip(gait_path):
    case = GaitCase.from_file(gait_path)
    assert case.alpha_deviation < 1e-12
    assert case.settings.mu0 == 0.8 and case.target_speed == 0.85
    assert case.settings.couplings[0].spring.k_plus == 300.0
    stored = json.loads(gait_path.read_text())["metrics"]
    assert_allclose(case.evaluate().cost_of_transport, stored["cost_of_transport"], rtol=1e-12)


def test_evaluate_reports_alpha_deviation(gait_path, capsys):
    data = json.loads(gait_path.read_text())
    data["alpha"][0][1] += 0.01
    gait_path.write_text(json.dumps(data))
    code = main(["evaluate", str(gait_path), "--json"])
    report = json.loads(capsys.readouterr().out)
    assert set(report) >= REQUIRED_KEYS
    assert code == (0 if report["feasible"] else 1)  # the exit code follows the verdict
    assert_allclose(report["alpha_invariance_deviation"], 0.01, rtol=1e-9)
    assert set(report["constraints"]) >= {"speed", "contact_closing", "unilateral_stance"}


def _broken(path, **changes):
    data = json.loads(path.read_text())
    for key, value in changes.items():
        if value is None:
            data.pop(key)
        else:
            data[key] = value
    path.write_text(json.dumps(data))
    return path


@pytest.mark.parametrize(
    "changes,field",
    [
        ({"version": 7}, "version"),
        ({"format": "other"}, "format"),
        ({"alpha": [[0.1, 0.2]]}, "alpha"),
        ({"theta_minus": "x"}, "theta_minus"),
        ({"couplings": [{"kind": "elbow", "k": 1}]}, "couplings"),
        ({"couplings": [{"kind": "leg_leg", "k": -5}]}, "couplings"),
        ({"couplings": [{"kind": "leg_leg", "k": 5, "nu": 0}]}, "couplings"),
        ({"extra_field": 1}, "extra_field"),
        ({"robot": None}, "robot"),
    ],
)
def test_invalid_files(gait_path, changes, field):
    with pytest.raises(GaitFileError) as info:
        load_gait(_broken(gait_path, **changes))
    assert info.value.field == field


def test_nan_and_not_json(gait_path, tmp_path):
    text = gait_path.read_text().replace('"theta_minus": -0.2', '"theta_minus": NaN', 1)
    gait_path.write_text(text)
    with pytest.raises(GaitFileError, match="theta_minus"):
        load_gait(gait_path)
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(GaitFileError, match="not JSON"):
        load_gait(bad)


def test_cli_errors_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text("[]")
    assert main(["evaluate", str(bad)]) == 2
    assert "top level" in capsys.readouterr().err
    assert main(["evaluate", str(tmp_path / "missing.json")]) == 2


def test_cli_simulate_json(gait_path, capsys):
    assert main(["simulate", str(gait_path), "--steps", "2", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["success"] and len(report["steps"]) == 2
    assert_allclose(report["steps"][1]["L1_minus"], report["hzd"]["L1_minus"], rtol=1e-4)
    assert np.isfinite(report["steps"][0]["cost_of_transport"])


def test_a_knee_coupling_on_a_kneeless_robot_is_a_file_error(gait_path):
    """A knee kind is known, but bauer2015 has no knees: one error naming the couplings."""
    from hzdwalk.hzd import GaitCase

    with pytest.raises(GaitFileError, match="knee on each leg") as info:
        GaitCase.from_file(_broken(gait_path, couplings=[{"kind": "knee", "k": 1}]))
    assert info.value.field == "couplings"


def test_a_gait_keeps_the_grid_it_was_optimized_on(tmp_path, capsys):
    """`optimize --n-theta 101` wrote no n_theta, so `evaluate` re-evaluated the gait on
    401 samples and called it infeasible (speed off by 9e-5); now the grid is stored."""
    import json

    from hzdwalk.biped.cli import main

    gait = tmp_path / "g.json"
    assert main(["optimize", "--speed", "0.8", "--n-theta", "101", "--out", str(gait)]) == 0
    assert json.loads(gait.read_text())["n_theta"] == 101
    capsys.readouterr()
    assert main(["evaluate", str(gait), "--json"]) == 0
    written = json.loads(gait.read_text())["metrics"]["cost_of_transport"]
    assert abs(json.loads(capsys.readouterr().out)["cost_of_transport"] - written) < 1e-15
