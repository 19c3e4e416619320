"""Walking up and down a slope: gravity turned by gamma in the ground frame of the one
definition (hzd/orbit_model.py), checked by the energy balance of a step and by Pinocchio's
full-order simulation with gravity turned the same way."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hzdwalk.hzd import GaitEvaluator, ModelSettings
from hzdwalk.hzd.exceptions import InvalidGaitError
from hzdwalk.optim.gait_optimizer import optimize_gait
from hzdwalk.robot import load_biped

SLOPES = (-0.05, 0.0, 0.05)  # rad
SPEED = 1.0  # m/s


@pytest.fixture(scope="module")
def optima():
    """slope -> verified optimum of bauer2015 at 1 m/s on that ground."""
    biped = load_biped("bauer2015")
    results = {}
    for slope in SLOPES:
        result = optimize_gait(GaitEvaluator(biped, ModelSettings(slope=slope)), SPEED)
        assert result.success, (slope, result.message)
        results[slope] = result
    return results


def test_uphill_costs_more_and_downhill_less(optima):
    c_T = {slope: result.cost_of_transport for slope, result in optima.items()}
    assert c_T[0.05] > 1.5 * c_T[0.0] and c_T[-0.05] < 0.5 * c_T[0.0], c_T


def _balance(biped, result, slope: float, n_theta: int) -> float:
    """(mechanical work of the actuators + work of gravity - impact loss) / (m g d) of one
    step of the orbit on n_theta samples (no springs, no damping: nothing else does work;
    over a periodic step the CoM advances by the step length along the ground)."""
    evaluator = GaitEvaluator(biped, ModelSettings(slope=slope), n_theta=n_theta)
    m = evaluator.evaluate(result.params, SPEED).metrics()
    return m["e_mech_pos"] - m["e_mech_neg"] - math.sin(slope) - m["e_imp"]


@pytest.mark.parametrize("slope", SLOPES)
def test_energy_balance_of_a_step(optima, slope):
    """The trapezoid integrals of the power converge as h^2 (quartering h divides the
    residual by 16); their Richardson extrapolation balances to 1e-8 of m g d."""
    biped = load_biped("bauer2015")
    coarse, fine = (_balance(biped, optima[slope], slope, n) for n in (201, 801))
    assert abs(fine) < 1e-5
    assert abs((16.0 * fine - coarse) / 15.0) < 1e-8, (coarse, fine)


@pytest.mark.parametrize("slope", [-0.05, 0.05])
def test_full_order_simulation_on_the_slope_converges_to_the_orbit(optima, slope):
    simulation = optima[slope].case.verification(2)["simulation"]
    assert simulation["success"], simulation["reason"]
    assert simulation["relative_error_step_time"] < 1e-4
    assert simulation["relative_error_L1_minus"] < 1e-4


def test_the_simulation_restores_level_gravity(optima):
    biped = optima[0.05].case.biped
    optima[0.05].case.verification(1)
    np.testing.assert_allclose(biped.model.gravity.linear, [0.0, 0.0, -biped.gravity])


def test_a_slope_beyond_the_limit_is_one_line():
    with pytest.raises(InvalidGaitError, match="slope"):
        ModelSettings(slope=1.0)


def test_the_command_line_walks_up_a_slope_and_stores_it(tmp_path, capsys):
    from hzdwalk.biped.cli import main
    from hzdwalk.hzd.gait_file import load_gait

    out = tmp_path / "up.json"
    assert main(["optimize", "--slope", "0.05", "--speed", "1.0", "--out", str(out)]) == 0
    assert "verified feasible" in capsys.readouterr().out
    assert load_gait(out).settings.slope == 0.05
    assert main(["optimize", "--slope", "2", "--speed", "1.0", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "slope" in err and "Traceback" not in err
