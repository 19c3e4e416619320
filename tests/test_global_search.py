"""The global spring search, its space-filling starts, the exact beta-derivative of the
optimal c_T (envelope theorem) and the trunk-leg side reading."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from hzdwalk.hzd import GaitEvaluator, ModelSettings
from hzdwalk.optim.gait_optimizer import OptimizerOptions, optimize_gait
from hzdwalk.optim.gait_problem import GaitProblem
from hzdwalk.optim.global_search import GlobalSearchOptions, space_filling_starts
from hzdwalk.optim.inner_solve import InnerTask, solve_inner
from hzdwalk.optim.run_settings import RunSettings
from hzdwalk.optim.spring_optimizer import optimize_springs
from hzdwalk.optim.spring_topologies import get_topology
from hzdwalk.robot import ElasticCoupling, PowerLawSpring

FAST = RunSettings(n_theta=101, optimizer=OptimizerOptions(max_iterations=120))
SPEEDS = (0.8, 1.2, 1.6)


def test_space_filling_starts_fill_the_box_and_are_seeded():
    topology = get_topology("2nlin-ll+tl")
    points = space_filling_starts(topology, 32, seed=4)
    assert points.shape == (32, len(topology.parameters))
    assert np.all(points >= topology.lower) and np.all(points <= topology.upper)
    assert_allclose(points, space_filling_starts(topology, 32, seed=4))
    assert not np.allclose(points, space_filling_starts(topology, 32, seed=5))
    k = points[:, topology.parameters.index("k_tl_minus")]
    # log-uniform stiffness: about a quarter of the points below 15 N m/rad of 5e4
    assert 0.1 < np.mean(k < 15.0) < 0.4, "stiffnesses spread over the decades"


def test_springs_and_damping_leave_every_constraint_unchanged(biped):
    """The premise of the envelope formula: only the torques depend on them."""
    couplings = (
        ElasticCoupling("leg_leg", PowerLawSpring.symmetric(700.0, 1.1)),
        ElasticCoupling("trunk_leg", PowerLawSpring(40.0, 900.0, 1.3, 3.0, 0.3)),
    )
    evaluator = GaitEvaluator(biped, ModelSettings(couplings, damping=1.5))
    result = optimize_gait(evaluator, 1.0)
    _, jac = evaluator.program().jacobian(result.params.free_vector(), 1.0, "physics")
    for name, rows in jac.rows.items():
        assert np.abs(rows).max() == 0.0, f"{name} depends on the springs or damping"
    assert np.abs(jac.cost_of_transport).max() > 0.0


def test_beta_gradient_is_the_partial_derivative_of_c_t_at_the_gait():
    topology = get_topology("lin-tl")
    beta = np.array([0.25, 150.0])
    task = InnerTask(FAST, topology.name, tuple(beta), 1.2)
    result = solve_inner(task)
    assert result.success, result.message
    gradient = np.array(result.beta_gradient)
    x = result.params().free_vector()
    h = 1e-7
    for i in range(len(beta)):
        values = []
        for sign in (1.0, -1.0):
            b = beta.copy()
            b[i] += sign * h * max(1.0, abs(beta[i]))
            evaluator = FAST.evaluator(topology.couplings(b))
            values.append(GaitProblem(evaluator, 1.2).program.values(x, 1.2).cost_of_transport)
        step = 2 * h * max(1.0, abs(beta[i]))
        assert_allclose(gradient[i], (values[0] - values[1])[0] / step, rtol=1e-5, atol=1e-12)


def test_global_search_is_no_worse_than_the_pattern_search_from_the_start():
    topology = get_topology("lin-ll")
    common = dict(speeds=SPEEDS, beta0=np.array([150.0]), tol_mesh=0.02, mesh=0.1)
    pattern = optimize_springs(topology, FAST, search="pattern", **common)
    found = optimize_springs(
        topology,
        FAST,
        search="global",
        global_options=GlobalSearchOptions(starts=4, local_starts=2, continued=2),
        **common,
    )
    assert found.success, found.message
    assert "6 space-filling starts screened (2 around the start)" in found.message
    assert found.mean_cost_of_transport <= pattern.mean_cost_of_transport * (1 + 1e-3)


def test_trunk_leg_sides_reading():
    topology = get_topology("2lin-tl")
    beta = np.array([topology.paper_beta[p] for p in topology.parameters])
    (swapped,) = topology.couplings(beta)  # default: the paper's k- acts above phi_0
    (printed,) = topology.couplings(beta, "printed")
    assert swapped.spring.k_plus == printed.spring.k_minus == 1820.0
    assert swapped.spring.k_minus == printed.spring.k_plus == 61.8
    with pytest.raises(Exception, match="trunk_leg_sides"):
        topology.couplings(beta, "sideways")


def test_unused_coupling_probes_switch_on_a_weak_spring():
    """An unused or weak coupling is probed over its rest angle (the middle included) with
    weak stiffnesses, all of them and each alone; a used one is not; the rest stays."""
    from hzdwalk.optim.global_search import PROBE_ANGLES, unused_coupling_probes

    row = get_topology("lin-ll+tl")  # k_ll, phi0_tl, k_tl
    probes = unused_coupling_probes(row, np.array([900.0, 0.5, 0.0]))
    assert probes.shape == (PROBE_ANGLES, 3)
    assert np.all(probes[:, 0] == 900.0)
    assert np.allclose(probes[:, 1], np.linspace(-1.0, 1.0, PROBE_ANGLES))
    assert 0.0 in probes[:, 1]
    assert np.allclose(probes[:, 2], 3e-3 * 5000.0)
    assert unused_coupling_probes(row, np.array([900.0, 0.5, 200.0])).shape == (0, 3)
    weak = unused_coupling_probes(row, np.array([900.0, -0.97, 2.4]))  # 0.05 % of its bound
    assert weak.shape == (PROBE_ANGLES, 3) and np.allclose(weak[:, 2], 3e-3 * 5000.0)
    two_sided = get_topology("2lin-tl")  # phi0_tl, k_tl_plus, k_tl_minus
    probes = unused_coupling_probes(two_sided, np.array([0.5, 0.0, 0.0]))
    assert probes.shape == (3 * PROBE_ANGLES, 3)  # both stiffnesses, then each alone
    assert {tuple(p[1:] > 0) for p in probes} == {(True, True), (True, False), (False, True)}


def test_a_weak_coupling_counts_as_unused_for_the_starts_in_it():
    """A nested row's start with a weak trunk-leg spring (lin. l_l + t_l's optimum) gets
    the starts in that coupling's parameters as a zero spring does; a used one does not."""
    from hzdwalk.optim.global_search import WEAK_COUPLING, unused_couplings

    row = get_topology("2lin-ll+tl")  # k_ll, phi0_tl, k_tl_plus, k_tl_minus
    weak = np.array([867.0, -0.12, 15.4, 15.4])  # 15.4 = 0.3 % of k_tl_plus's bound
    assert unused_couplings(row, weak).tolist() == [False] * 4
    assert unused_couplings(row, weak, WEAK_COUPLING).tolist() == [False, True, True, True]
    used = np.array([887.0, 0.82, 0.5, 6470.0])  # one side weak, the other not
    assert unused_couplings(row, used, WEAK_COUPLING).tolist() == [False] * 4
