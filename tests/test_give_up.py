"""A solve above its give-up cost ends early as failed; a spring search sets that cost
from its start (optim.gait_optimizer.OptimizerOptions.give_up_cost)."""

from __future__ import annotations

import math

import pytest

from hzdwalk.optim import OptimizerOptions, optimize_gait
from hzdwalk.optim.gait_optimizer import GIVE_UP_AFTER
from hzdwalk.optim.run_settings import RunSettings


@pytest.fixture(scope="module")
def evaluator():
    return RunSettings(n_theta=101).evaluator()


def test_a_solve_above_its_give_up_cost_fails_early(evaluator):
    """bauer2015 at 1.2 m/s optimizes to c_T 0.088; with a give-up cost below every c_T
    it can reach, the search stops after GIVE_UP_AFTER iterations, failed, with the
    reason, and tries no second start."""
    normal = optimize_gait(evaluator, 1.2)
    assert normal.success and normal.cost_of_transport > 0.05
    stopped = optimize_gait(evaluator, 1.2, options=OptimizerOptions(give_up_cost=0.01))
    assert not stopped.success
    assert "gave up: c_T" in stopped.message
    assert stopped.iterations == 2 * GIVE_UP_AFTER
    # a ceiling above the optimum changes nothing
    same = optimize_gait(evaluator, 1.2, options=OptimizerOptions(give_up_cost=1.0))
    assert same.success and same.cost_of_transport == pytest.approx(normal.cost_of_transport)
    assert same.iterations == normal.iterations


def test_a_later_start_giving_up_keeps_the_verified_gait(evaluator, monkeypatch):
    """A multistart that gives up ends the starts, not the gait the warm start verified
    (with the give-up test from the 8th iteration on, the warm start from the optimum
    converges before it and the perturbed starts give up)."""
    from hzdwalk.optim import gait_optimizer

    normal = optimize_gait(evaluator, 1.2)
    monkeypatch.setattr(gait_optimizer, "GIVE_UP_AFTER", 4)
    options = OptimizerOptions(give_up_cost=0.01, multistart=3)
    kept = optimize_gait(evaluator, 1.2, normal.params, options)
    assert kept.success, kept.message
    assert kept.cost_of_transport == pytest.approx(normal.cost_of_transport, rel=1e-3)


def test_a_spring_search_gives_up_at_ten_times_its_start():
    from hzdwalk.optim.inner_solve import InnerResult
    from hzdwalk.optim.spring_optimizer import GIVE_UP_FACTOR, with_give_up

    def result(cost: float, success: bool = True) -> InnerResult:
        return InnerResult("k", success, 1.0, (), cost, ((0.0,),), 0.0, 0.0)

    settings = RunSettings()
    assert math.isinf(settings.optimizer.give_up_cost)
    gaits = {0.4: result(0.1), 1.2: result(0.3), 2.0: result(math.inf, success=False)}
    assert with_give_up(settings, gaits).optimizer.give_up_cost == pytest.approx(
        GIVE_UP_FACTOR * 0.3
    )
    own = RunSettings().with_values(optimizer=OptimizerOptions(give_up_cost=5.0))
    assert with_give_up(own, gaits) is own
    # results without a give-up cost keep their earlier form
    assert "give_up_cost" not in settings.to_dict()["optimizer"]
    assert RunSettings.from_dict(
        with_give_up(settings, gaits).to_dict()
    ).optimizer.give_up_cost == pytest.approx(3.0)


def test_a_give_up_cost_must_be_positive():
    from hzdwalk.optim.exceptions import ConfigError

    with pytest.raises(ConfigError, match="give_up_cost"):
        OptimizerOptions(give_up_cost=0.0)
