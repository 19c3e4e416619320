"""Gait libraries (optim.gait_library, ``biped library``): a grid of verified gaits over
speeds and slopes in one file, and the gait anywhere inside it by interpolation."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hzdwalk.hzd.gait_parameters import invariance_residual
from hzdwalk.optim.exceptions import ConfigError
from hzdwalk.optim.gait_library import LIBRARY_FORMAT, GaitLibrary, build_library
from hzdwalk.optim.run_settings import RunSettings, cached_biped

SPEEDS = (1.0, 1.05, 1.1)
SLOPES = (-0.02, 0.0, 0.02)


@pytest.fixture(scope="module")
def library():
    settings = RunSettings(n_theta=101)
    return build_library(settings, "none", (), SPEEDS, SLOPES, simulate_steps=0)


def test_every_grid_point_is_a_verified_optimum_on_its_slope(library):
    """Each gait is the optimizer's verified one on its slope; uphill costs more than level
    and level more than downhill at every speed (the work against gravity), and c_T grows
    with speed on level ground, as single solves give."""
    assert library.success.all()
    assert (library.simulated == -1).all()  # not asked to simulate
    cost = library.metrics["cost_of_transport"]
    assert np.all(cost[:, 0] < cost[:, 1]) and np.all(cost[:, 1] < cost[:, 2])
    assert np.all(np.diff(cost[:, 1]) > 0)
    for i, speed in enumerate(SPEEDS):
        for j, slope in enumerate(SLOPES):
            evaluation = library.evaluate(speed, slope)
            assert evaluation.feasible and evaluation.max_violation <= 1e-5
            assert evaluation.speed == pytest.approx(speed, rel=1e-5)
            assert evaluation.cost_of_transport == pytest.approx(cost[i, j], rel=1e-8)


def test_the_file_round_trips_and_is_versioned(library, tmp_path):
    path = library.save(tmp_path / "library.json")
    data = json.loads(path.read_text())
    assert data["format"] == LIBRARY_FORMAT and data["version"] == 1
    again = GaitLibrary.load(path)
    np.testing.assert_array_equal(again.free, library.free)
    np.testing.assert_array_equal(again.success, library.success)
    for name, values in library.metrics.items():
        np.testing.assert_array_equal(again.metrics[name], values)
    data["version"] = 99
    (tmp_path / "newer.json").write_text(json.dumps(data))
    with pytest.raises(ConfigError, match="library version"):
        GaitLibrary.load(tmp_path / "newer.json")
    (tmp_path / "gait.json").write_text(json.dumps({"format": "hzdwalk-gait"}))
    with pytest.raises(ConfigError, match="library"):
        GaitLibrary.load(tmp_path / "gait.json")


def test_an_interpolated_gait_is_impact_invariant_and_its_midpoints_are_reported(library):
    """Between grid points the gait is the bilinear blend of its cell's free parameters,
    completed by impact invariance: at a grid point it is the stored gait, in between an
    HZD gait whose violations the midpoint check reports."""
    biped = cached_biped("bauer2015")
    at_point = library.gait(SPEEDS[1], SLOPES[2])
    np.testing.assert_allclose(at_point.free_vector(), library.free[1, 2], rtol=0, atol=1e-12)
    between = library.gait(1.025, 0.01)
    assert max(abs(r) for r in invariance_residual(biped, between)) < 1e-9
    blend = 0.25 * (
        library.free[0, 1] + library.free[1, 1] + library.free[0, 2] + library.free[1, 2]
    )
    np.testing.assert_allclose(between.free_vector(), blend, atol=1e-12)
    report = library.check_midpoints()
    assert report["checked"] == 4
    assert 0 <= report["within_tolerance"] <= 4
    evaluation = library.evaluate(*report["max_violation_at"])
    rows = evaluation.violations(0.0)
    rows.pop("speed", None)
    assert max(rows.values(), default=0.0) == pytest.approx(report["max_violation"])
    assert report["max_relative_speed_error"] < 0.2
    for outside in ((0.9, 0.0), (1.0, 0.05)):
        with pytest.raises(ConfigError, match="within the grid"):
            library.gait(*outside)


def test_the_command_writes_a_library_and_refuses_bad_grids(tmp_path, capsys):
    from hzdwalk.biped.cli import main

    out = tmp_path / "lib.json"
    code = main(["library", "--speeds", "1.0,1.1", "--slopes", "0", "--n-theta", "101",
                 "--workers", "1", "--quiet", "--out", str(out)])  # fmt: skip
    said = capsys.readouterr().out
    assert code == 0, said
    assert "2 of 2 gaits verified" in said and "2 simulated OK" in said
    assert GaitLibrary.load(out).success.all()
    for bad in (["--speeds", "1.2,1.0"], ["--speeds", "1:2:x"], ["--slopes", "0.5"]):
        assert main(["library", *bad, "--out", str(tmp_path / "x.json")]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "Traceback" not in err[0], err
