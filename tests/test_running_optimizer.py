"""Running gaits of rabbit5: SQP on the one definition, verified by the full-order model."""

from __future__ import annotations

import numpy as np
import pytest

from hzdwalk.hzd import GaitEvaluator
from hzdwalk.hzd.running_program import MIN_FLIGHT_TIME, RunningGrid
from hzdwalk.hzd.running_simulation import simulate_running
from hzdwalk.optim.run_settings import cached_biped
from hzdwalk.optim.running_optimizer import RunningOptions, optimize_running

OPTIONS = RunningOptions(grid=RunningGrid(stance_samples=41, flight_samples=11), strides=8)


@pytest.fixture(scope="module")
def solved():
    evaluator = GaitEvaluator(cached_biped("rabbit5"))
    return evaluator, optimize_running(evaluator, 1.2, options=OPTIONS)


def test_a_running_gait_is_found_and_verified(solved):
    evaluator, result = solved
    assert result.success, result.message
    summary = result.summary()
    assert summary["speed"] == 1.2
    assert result.max_violation <= OPTIONS.tol_con
    assert result.gait.flight_time >= MIN_FLIGHT_TIME - 1e-9  # a flight, not a double support
    assert float(result.values["speed"]) == pytest.approx(1.2, abs=1e-6)
    # the full-order strides from 1 % off the orbit's speed come back to it
    deviation = summary["simulation"]["deviation"]
    assert deviation[-1] < 0.7 * deviation[0]
    assert result.contraction < 1.0
    # and a stride from the orbit's start reproduces the step (independent quadrature)
    stride = simulate_running(evaluator.biped, result.gait, evaluator.settings, 1).strides[0]
    assert stride.step_length == pytest.approx(summary["step_length"], rel=1e-3)
    assert stride.flight_time == pytest.approx(summary["flight_time"], rel=1e-3)
    assert stride.energy == pytest.approx(summary["energy"], rel=2e-2)
    assert stride.min_foot_height > 0.0 and stride.min_normal_force > 0.0


def test_an_unfinished_solve_is_not_reported_as_success(solved):
    evaluator, result = solved
    options = RunningOptions(grid=OPTIONS.grid, max_iterations=1, strides=0)
    start = result.x.copy()
    start[-1] *= 3.0  # a longer flight: the orbit no longer closes
    rushed = optimize_running(evaluator, 1.2, initial=start, options=options)
    assert not rushed.success
    assert "violated" in rushed.message
    assert np.isfinite(rushed.max_violation) and rushed.max_violation > options.tol_con


def test_a_running_gait_file_replays_with_its_flight(solved, tmp_path):
    from hzdwalk.biped.cli import main
    from hzdwalk.hzd.gait_file import write_json_atomic
    from hzdwalk.optim.running_optimizer import running_gait_file

    evaluator, result = solved
    gait_file = write_json_atomic(
        tmp_path / "run.json", running_gait_file(result, "rabbit5", evaluator, tmp_path)
    )
    html = tmp_path / "run.html"
    assert main(["replay", str(gait_file), "--steps", "2", "--html", str(html)]) == 0
    text = html.read_text()
    assert "running at 1.2 m/s" in text and "2 strides" in text


def test_the_running_spring_search_improves_on_no_spring(solved):
    from hzdwalk.optim.running_springs import optimize_running_springs
    from hzdwalk.optim.spring_topologies import robot_topology

    evaluator, result = solved
    topology = robot_topology("lin-ll", "rabbit5")
    options = RunningOptions(grid=OPTIONS.grid, strides=OPTIONS.strides)
    search = optimize_running_springs(
        evaluator, topology, [1.2], options=options, mesh=0.0625, tol_mesh=0.03,
        starts={1.2: result.x},
    )  # fmt: skip
    assert search.success, search.message
    assert 0.0 < search.beta["k_ll"] <= topology.upper[0]
    assert search.mean_cost_of_transport < 0.95 * result.cost_of_transport
    assert all(g.success for g in search.gaits)
    assert search.gaits[0].cost_of_transport == pytest.approx(search.mean_cost_of_transport)


def test_the_event_based_takeoff_gain_speeds_up_convergence(solved):
    from hzdwalk.optim.running_optimizer import contraction

    evaluator, result = solved
    gait = result.gait
    assert gait.takeoff_gain < 0.0  # a faster stride takes off earlier
    start = (gait.q_plus, gait.dq_plus * 1.01)
    runs = [
        simulate_running(evaluator.biped, gait, evaluator.settings, 8, start=start,
                         takeoff_gain=gain)
        for gain in (0.0, gait.takeoff_gain)
    ]  # fmt: skip
    without, with_gain = (contraction(run) for run in runs)
    assert with_gain < 0.8 < without < 1.0


def test_a_periodic_stride_spends_on_the_touchdown_what_the_motors_do(solved):
    """Energy balance of the orbit (no damping, no spring): the motors' net work over a
    stride is the kinetic energy the touchdown impact takes, computed with Pinocchio from
    the program's flight end (the CoM velocity ballistic from takeoff). On the default
    grid; the trapezoids of the power converge to it (measured at 1.2 m/s: 13 %, 1.7 %,
    0.35 %, 0.08 % off on 41/11, 61/21, 121/41, 241/81 stance/flight samples)."""
    evaluator, coarse = solved
    options = RunningOptions(strides=0)
    result = optimize_running(evaluator, 1.2, initial=coarse.x, options=options)
    assert result.success, result.message
    b, v = evaluator.biped, result.values
    summary = result.summary()
    assert summary["energy"] == pytest.approx(summary["energy_stance"] + summary["energy_flight"])
    net = summary["mechanical_positive"] - summary["mechanical_negative"]
    q_to, dq_to = v["stance_q"][-1], v["stance_dq"][-1]
    com_rate = b.com_jacobian(b.full_configuration(q_to)) @ b.full_velocity(q_to, dq_to)
    com_rate = com_rate + np.array([0.0, -b.gravity]) * result.gait.flight_time
    q_td, dq_td = v["flight_q"][-1], v["flight_dq"][-1]
    q_full = b.full_configuration(q_td, v["flight_foot_1"][-1])
    v_full = b.full_velocity(q_td, dq_td)
    v_full[[b.base_x_index, b.base_z_index]] += com_rate - b.com_jacobian(q_full) @ v_full
    M = b.mass_matrix_full(q_full)
    after = b.touchdown_impact(q_full, v_full).v_full_plus
    loss = 0.5 * v_full @ M @ v_full - 0.5 * after @ M @ after
    assert loss > 1.0  # joules: a real impact
    assert net == pytest.approx(loss, rel=2.5e-2)


def test_an_unverified_run_goes_beside_the_file(tmp_path, capsys):
    """bauer2015 has no knees: an orbit is found, its full-order strides fail; the CLI says
    so in one line, exits 1 and writes NAME.failed.json, never NAME."""
    import json

    from hzdwalk.biped.cli import main

    out = tmp_path / "run.json"
    code = main(["optimize", "--gait", "run", "--speed", "1.5", "--out", str(out)])
    printed = capsys.readouterr()
    assert code == 1 and not out.exists()
    failed = json.loads((tmp_path / "run.failed.json").read_text())
    assert failed["kind"] == "running_gait" and failed["result"]["success"] is False
    assert "NOT verified" in printed.out and "Traceback" not in printed.err


def test_the_spring_gradient_is_the_slope_of_the_optimal_cost(solved):
    """Envelope theorem (no row depends on the springs): d c_T* / d k_ll from the program
    at the optimum equals central differences of re-optimized c_T."""
    from hzdwalk.hzd import ModelSettings
    from hzdwalk.optim.spring_topologies import robot_topology

    evaluator, result = solved
    topology = robot_topology("lin-ll", "rabbit5")
    options = RunningOptions(grid=OPTIONS.grid, strides=0, ftol=1e-12)

    def solve(k):
        settings = ModelSettings(couplings=topology.couplings(np.array([k])))
        spring = evaluator.with_settings(settings)
        return spring, optimize_running(spring, 1.2, initial=result.x, options=options)

    spring, center = solve(100.0)
    jacobian = topology.physics_jacobian(np.array([100.0]))
    slope = float(center.spring_gradient(spring) @ jacobian[:, 0])
    step = 5.0
    (_, up), (_, down) = solve(100.0 + step), solve(100.0 - step)
    assert center.success and up.success and down.success
    difference = (up.cost_of_transport - down.cost_of_transport) / (2 * step)
    assert abs(slope) > 1e-5  # the spring matters at this stiffness
    assert slope == pytest.approx(difference, rel=2e-2)
