"""Single-speed gait optimization: converges to verified, feasible gaits."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from hzdwalk.hzd import GaitEvaluator, ModelSettings
from hzdwalk.hzd.constraint_set import POTENTIAL_MARGIN
from hzdwalk.optim.exceptions import ConfigError, UnreachableSpeedError
from hzdwalk.optim.gait_optimizer import OptimizerOptions, optimize_gait
from hzdwalk.optim.gait_problem import GaitProblem
from hzdwalk.optim.initial_guess import initial_guess
from hzdwalk.robot import ElasticCoupling, PowerLawSpring


@pytest.fixture(scope="module")
def evaluator(biped):
    return GaitEvaluator(biped)


def test_optimization_converges_to_feasible_gait(evaluator):
    result = optimize_gait(evaluator, 1.0)
    assert result.success, result.message
    e = result.evaluation
    assert e.feasible and result.max_violation <= 1e-5
    assert abs(e.speed - 1.0) < 1e-6, f"speed constraint: {e.speed}"
    assert abs(e.constraints["contact_closing"]) < 1e-6
    # better than the built-in starting gait, and plausible (paper Fig. 18: c_T ~ 0.06)
    start = evaluator.evaluate(initial_guess(evaluator, 1.0), 1.0)
    assert result.cost_of_transport < 0.8 * start.cost_of_transport
    assert 0.03 < result.cost_of_transport < 0.1
    # re-evaluating the returned parameters gives the same numbers
    again = evaluator.evaluate(result.params, 1.0)
    assert_allclose(again.cost_of_transport, result.cost_of_transport, rtol=1e-12)


def test_warm_start_with_leg_spring(biped, evaluator):
    spring = ModelSettings(couplings=(ElasticCoupling("leg_leg", PowerLawSpring.symmetric(900)),))
    stiff = GaitEvaluator(biped, spring)
    previous = optimize_gait(stiff, 1.2)
    assert previous.success, previous.message
    warm = optimize_gait(stiff, 1.3, initial=previous.params)
    assert warm.success, warm.message
    assert abs(warm.evaluation.speed - 1.3) < 1e-6
    # the spring lowers the cost of transport at this speed
    assert warm.cost_of_transport < optimize_gait(evaluator, 1.3).cost_of_transport


def test_a_slow_gait_keeps_the_spring_frequency(biped):
    """The orbit must exist (V0(theta-) > 0), no more: at 0.4 m/s with the paper's leg-leg
    spring the optimum steps at the frequency of the faster gaits (0.6 m/s: 2.91 Hz); the
    former margin on V0 (1e-4 scaled) bound there and forced a 2.3 Hz gait of six times
    the c_T (0.0059 against 0.0010)."""
    spring = ModelSettings(couplings=(ElasticCoupling("leg_leg", PowerLawSpring.symmetric(940)),))
    stiff = GaitEvaluator(biped, spring)
    faster = optimize_gait(stiff, 0.6)
    slow = optimize_gait(stiff, 0.4)
    assert faster.success and slow.success, (faster.message, slow.message)
    frequency = slow.evaluation.metrics()["double_step_frequency"]
    assert abs(frequency / faster.evaluation.metrics()["double_step_frequency"] - 1) < 0.02
    assert slow.cost_of_transport < 0.0015, slow.cost_of_transport
    # the orbit exists with the margin the optimizer keeps, and no more is asked
    v0 = -slow.evaluation.constraints["potential_end"] / slow.evaluation.scales["momentum_squared"]
    assert v0 >= POTENTIAL_MARGIN * (1 - 1e-3)


def test_unreachable_speed_is_not_reported_as_success(evaluator):
    result = optimize_gait(evaluator, 2.8, options=OptimizerOptions(max_iterations=15))
    assert not result.success
    assert "no feasible gait" in result.message and "speed" in result.message


def test_speed_beyond_the_walking_limit_is_refused(evaluator):
    limit = math.sqrt(9.81 * 0.892)  # g l_l with the paper's g and leg length (Table 1)
    assert_allclose(evaluator.walking_speed_limit, limit, rtol=1e-12)
    assert 2.3 < limit < 3.2  # above the paper's speed range, below running speeds
    with pytest.raises(UnreachableSpeedError, match=r"4\.5 m/s") as error:
        optimize_gait(evaluator, 4.5)
    assert error.value.limit == evaluator.walking_speed_limit


def test_finite_difference_gradient_matches_central_differences(evaluator):
    problem = GaitProblem(evaluator, 1.0, fd_step=1e-7)
    x = initial_guess(evaluator, 1.0).free_vector()
    gradient, d_eq, _ = problem.derivatives(x)
    for i in (0, 5, len(x) - 1):
        e = np.zeros_like(x)
        e[i] = 1e-5
        central = (problem.value(x + e).objective - problem.value(x - e).objective) / 2e-5
        assert_allclose(gradient[i], central, rtol=1e-3, atol=1e-6)
        speed = (problem.value(x + e).equality[0] - problem.value(x - e).equality[0]) / 2e-5
        assert_allclose(d_eq[0, i], speed, rtol=1e-3, atol=1e-6)


@pytest.mark.parametrize(
    "kwargs", [{"method": "Nelder"}, {"max_iterations": 0}, {"ftol": -1.0}, {"multistart": -2}]
)
def test_bad_options(kwargs):
    with pytest.raises(ConfigError):
        OptimizerOptions(**kwargs)


def test_restricted_problem_leaves_out_only_slack_per_sample_rows(evaluator):
    problem = GaitProblem(evaluator, 1.2)
    x = optimize_gait(evaluator, 1.2).params.free_vector()
    full = problem.value(x).inequality
    restricted = problem.restricted(x, 0.1)
    kept = restricted.value(x).inequality
    # the rows kept, in order: every single-row block, and the per-sample rows within a
    # scaled slack of 0.1; most per-sample rows are left out
    per_sample = problem._per_sample
    assert_allclose(kept, full[~per_sample | (full < 0.1)], rtol=0, atol=0)
    assert restricted.rows_left_out == len(full) - len(kept) > 0.5 * len(full)
    assert_allclose(restricted.value(x).equality, problem.value(x).equality, rtol=0, atol=0)
    assert not restricted.left_out_violated(x)
    assert problem.restricted(x, np.inf).rows_left_out == 0
    # far from x, rows left out are violated, and reported as such
    pushed = x.copy()
    pushed[-1] -= 0.3
    far = problem.value(pushed).inequality
    left_out = per_sample & ~(full < 0.1)
    assert np.any(far[left_out] < 0), "the pushed gait violates a row left out"
    assert restricted.left_out_violated(pushed)


def test_row_screening_gives_the_solve_with_every_row(biped):
    """Warm solves with the slack rows left out end no worse than with every row."""
    from hzdwalk.optim import gait_optimizer

    spring = ModelSettings(couplings=(ElasticCoupling("leg_leg", PowerLawSpring.symmetric(900)),))
    stiff = GaitEvaluator(biped, spring)
    screened, every_row = [], []
    for speed in (1.0, 1.3, 1.6):
        previous = optimize_gait(stiff, speed - 0.1)
        screened.append(optimize_gait(stiff, speed, initial=previous.params).cost_of_transport)
        slack = gait_optimizer.SEARCH_SLACK, gait_optimizer.POLISH_SLACK
        try:
            gait_optimizer.SEARCH_SLACK = gait_optimizer.POLISH_SLACK = np.inf
            result = optimize_gait(stiff, speed, initial=previous.params)
        finally:
            gait_optimizer.SEARCH_SLACK, gait_optimizer.POLISH_SLACK = slack
        assert result.success, speed
        every_row.append(result.cost_of_transport)
    # the two SLSQP paths differ, and SLSQP stops on a small change of the objective, not
    # at the exact optimum: at 1.0 m/s (c_T 0.015) the screened solves from the gaits at
    # 0.85, 0.9, 0.95 m/s stopped 0.2, 1.3, 0.07 % above those with every row, the cold ones
    # 0.03 % (measured; both cold stops 1.2 % above the best warm one): a few 1e-3 of c_T at
    # the faster speeds, less than the differences between springs that decide Table 3
    assert_allclose(screened, every_row, rtol=2e-2)
    assert sum(screened) <= 1.003 * sum(every_row), (screened, every_row)


def test_a_dropped_evaluator_and_its_problems_are_freed(biped):
    """GaitProblem.at_speed kept its problems in a global map by evaluator with weak keys;
    the problems refer to their evaluator, so no entry ever died and a spring-search worker
    grew by ~1.5 MB per inner solve (a rabbit5 Table 3 worker was killed out of memory at
    12 GB). The problems now live on the evaluator and go with it."""
    import gc
    import weakref

    from hzdwalk.hzd import GaitEvaluator, ModelSettings
    from hzdwalk.optim.gait_problem import GaitProblem

    evaluator = GaitEvaluator(biped, ModelSettings(), n_theta=101)
    problem = GaitProblem.at_speed(evaluator, 0.8)
    assert GaitProblem.at_speed(evaluator, 1.0).program is problem.program  # still shared
    gone = weakref.ref(evaluator)
    del evaluator, problem
    gc.collect()
    assert gone() is None
