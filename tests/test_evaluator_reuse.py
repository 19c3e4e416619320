"""An evaluator of other spring values shares its template's programs and gives the
numbers of one built on its own (hzd.GaitEvaluator.with_settings, optim.task_evaluator)."""

from __future__ import annotations

import numpy as np
import pytest

from hzdwalk.hzd import GaitEvaluator, ModelSettings, symmetric_gait
from hzdwalk.robot import ElasticCoupling, PowerLawSpring, load_biped

N_THETA = 101


def _settings(k: float, damping: float = 0.0) -> ModelSettings:
    leg_leg = ElasticCoupling("leg_leg", PowerLawSpring.symmetric(k))
    trunk_leg = ElasticCoupling("trunk_leg", PowerLawSpring(40.0, 900.0, 1.0, 1.3, -2.8))
    return ModelSettings((leg_leg, trunk_leg), damping=damping)


@pytest.fixture(scope="module")
def biped():
    return load_biped("bauer2015")


def test_other_springs_evaluate_as_a_new_evaluator(biped):
    """Values, Jacobians in x and in the physics, and the verdict's metrics of a derived
    evaluator equal those of one built for the same springs (same compiled code, same
    inputs: to rounding), while the compiled programs are the template's."""
    template = GaitEvaluator(biped, _settings(500.0), n_theta=N_THETA)
    params = symmetric_gait(biped, 0.2, -0.1)
    x = params.free_vector()
    template.program().jacobian(x, 1.0)
    template.evaluate(params, 1.0)
    derived = template.with_settings(_settings(700.0))
    fresh = GaitEvaluator(biped, _settings(700.0), n_theta=N_THETA)
    assert derived.template is template and fresh.template is fresh
    ours, theirs = derived.program(), fresh.program()
    assert ours._compiled is template.program()._compiled  # no second library load
    for wrt in ("x", "physics"):
        a, da = ours.flat_jacobian(x, 1.0, wrt)
        b, db = theirs.flat_jacobian(x, 1.0, wrt)
        np.testing.assert_allclose(a, b, rtol=1e-13, atol=1e-12)
        np.testing.assert_allclose(da, db, rtol=1e-12, atol=1e-10)
    # the springs changed the torques: the derived program does not read the template's
    c_template = template.program().values(x, 1.0).cost_of_transport[0]
    assert abs(ours.values(x, 1.0).cost_of_transport[0] - c_template) > 1e-4
    m_ours, m_theirs = (
        derived.evaluate(params, 1.0).metrics(),
        fresh.evaluate(params, 1.0).metrics(),
    )
    for name in ("cost_of_transport", "e_ela", "swing_leg_eigenfrequency", "max_abs_torque"):
        assert m_ours[name] == pytest.approx(m_theirs[name], rel=1e-12, abs=1e-12), name
    assert derived._full is template._full  # built and checked against Pinocchio once


def test_a_layout_change_builds_a_new_evaluator(biped):
    template = GaitEvaluator(biped, _settings(500.0), n_theta=N_THETA)
    for other in (
        _settings(500.0, damping=2.0),
        ModelSettings((ElasticCoupling("leg_leg", PowerLawSpring.symmetric(500.0)),)),
    ):
        derived = template.with_settings(other)
        assert derived.template is derived and derived.settings == other


def test_optimizing_with_a_derived_evaluator_matches_a_new_one(biped):
    """The optimizer's problems are copied from the template's: the optimum is the one a
    fresh evaluator finds (same iterations, same c_T to rounding), verified."""
    from hzdwalk.optim import optimize_gait

    template = GaitEvaluator(biped, _settings(500.0), n_theta=N_THETA)
    first = optimize_gait(template, 1.0)
    assert first.success
    derived = template.with_settings(_settings(650.0))
    ours = optimize_gait(derived, 1.0, first.params)
    theirs = optimize_gait(
        GaitEvaluator(biped, _settings(650.0), n_theta=N_THETA), 1.0, first.params
    )
    assert ours.success and theirs.success
    assert ours.cost_of_transport == pytest.approx(theirs.cost_of_transport, rel=1e-9)
    assert ours.iterations == theirs.iterations
    assert "problems_by_setting" in derived.derived
    assert not derived.derived.get("programs prepared")  # the template's flag serves


def test_a_worker_reuses_its_evaluator_across_spring_values():
    """solve_inner's evaluator for a second spring value comes from the first's
    (task_evaluator), and the result equals a solve in a fresh process state."""
    from hzdwalk.optim import inner_solve
    from hzdwalk.optim.inner_solve import InnerTask, solve_inner, task_evaluator
    from hzdwalk.optim.run_settings import RunSettings

    settings = RunSettings(n_theta=N_THETA)
    inner_solve._TEMPLATES.clear()
    first = solve_inner(InnerTask(settings, "lin-ll", (900.0,), 1.0))
    task = InnerTask(settings, "lin-ll", (905.0,), 1.0, first.warm_start())
    reused = solve_inner(task)
    couplings = (ElasticCoupling("leg_leg", PowerLawSpring.symmetric(905.0)),)
    assert task_evaluator(settings, couplings)._template is not None
    inner_solve._TEMPLATES.clear()
    fresh = solve_inner(task)
    assert reused.success and fresh.success
    assert reused.cost_of_transport == pytest.approx(fresh.cost_of_transport, rel=1e-9)
    assert reused.beta_gradient == pytest.approx(fresh.beta_gradient, rel=1e-7)
    inner_solve._TEMPLATES.clear()
