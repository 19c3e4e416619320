"""Verified results: every written gait carries its checks; the evaluation never returns NaN.

The property test draws free Bezier parameters and theta- around a reference gait (from
tiny to large perturbations) and checks the evaluation against independent facts: no NaN
anywhere, the feasibility verdict consistent with the constraint values, a swing foot off
the ground at theta- (Pinocchio forward kinematics, not the evaluator's kernel) always
marked infeasible, and every gait marked feasible walking one full-order step.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from gait_checks import assert_gaits_verified
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from hzdwalk.biped.cli import main
from hzdwalk.hzd import GaitCase, GaitEvaluator, InvalidGaitError, ModelSettings, symmetric_gait
from hzdwalk.hzd.gait_parameters import impact_invariant

N_THETA = 101


@pytest.mark.parametrize("no_verify", [False, True], ids=["verified", "no-verify"])
def test_optimize_records_both_checks(tmp_path, capsys, no_verify):
    out = tmp_path / "gait.json"
    argv = ["optimize", "--speed", "1.0", "--out", str(out), "--n-theta", "201"]
    assert main(argv + (["--no-verify"] if no_verify else [])) == 0
    assert assert_gaits_verified(tmp_path, simulated=not no_verify) == 1
    assert json.loads(out.read_text())["checks"]["optimizer"]["success"] is True


def test_springs_gait_files_are_verified(tmp_path, capsys):
    argv = ["springs", "--topology", "none", "--speeds", "0.8", "1.2", "--n-theta", "151"]
    assert main([*argv, "--workers", "1", "--out", str(tmp_path)]) == 0
    assert assert_gaits_verified(tmp_path, simulated=True) == 2
    result = json.loads((tmp_path / "springs_none.json").read_text())
    assert result["unverified_gaits"] == []


def test_gait_case_save_always_reevaluates(tmp_path, biped):
    case = GaitCase("bauer2015", biped, symmetric_gait(biped), ModelSettings())
    path = case.save(tmp_path / "gait.json", {"note": "from a script"})
    checks = json.loads(path.read_text())["checks"]
    assert checks["note"] == "from a script"
    assert checks["reevaluation"]["feasible"] is True
    assert checks["simulation"]["skipped"] is True


# ------------------------------------------------------------------ property test
@pytest.fixture(scope="module")
def reference(biped):
    gait = symmetric_gait(biped)
    return gait.alpha[:, 2:], gait.theta_minus, GaitEvaluator(biped, ModelSettings(), N_THETA)


def _swing_foot_height(biped, params) -> float:
    """Swing-foot height at theta- by Pinocchio forward kinematics [m]."""
    q_minus = np.linalg.solve(
        biped.description.H, np.append(params.alpha[:, -1], params.theta_minus)
    )
    q_full = biped.full_configuration(q_minus)
    return float(biped.frame_position(q_full, biped.foot_frame_ids[1])[1])


def _no_nan(value, where="metrics"):
    if isinstance(value, dict):
        for key, item in value.items():
            _no_nan(item, f"{where}.{key}")
    elif isinstance(value, list | tuple):
        for index, item in enumerate(value):
            _no_nan(item, f"{where}[{index}]")
    elif isinstance(value, float):
        assert not math.isnan(value), f"NaN in {where}"


@settings(
    max_examples=60,
    deadline=None,
    derandomize=True,  # seeded: the same examples on every run
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(
    scale=st.sampled_from([0.0, 1e-3, 0.03, 0.3, 2.0]),
    seed=st.integers(0, 2**31 - 1),
    theta_shift=st.floats(-0.6, 0.6),
    target_speed=st.one_of(st.none(), st.floats(0.1, 2.9)),
)
def test_evaluation_never_nan_and_flags_infeasible(
    biped, reference, scale, seed, theta_shift, target_speed
):
    free0, theta0, evaluator = reference
    rng = np.random.default_rng(seed)
    free = free0 + scale * rng.standard_normal(free0.shape)
    theta_minus = theta0 + theta_shift
    try:
        params = impact_invariant(biped, free, theta_minus)
    except InvalidGaitError as error:  # a degenerate impact is a clear error, not a crash
        assert "theta_plus" in str(error) or "phase rate" in str(error)
        return
    evaluation = evaluator.evaluate(params, target_speed)
    event(f"feasible={evaluation.feasible}, orbit={evaluation.orbit_exists}")
    metrics = evaluation.metrics()
    _no_nan(metrics)
    for name, value in evaluation.constraints.items():
        assert math.isfinite(value), f"constraint {name} = {value}"
    assert evaluation.feasible == (evaluation.orbit_exists and not evaluation.violations())
    if evaluation.feasible:
        assert evaluation.max_violation <= evaluation.tolerance
        if target_speed is not None:
            assert abs(evaluation.speed - target_speed) <= 1e-5
    if abs(_swing_foot_height(biped, params)) > 1e-3:
        assert not evaluation.feasible, "swing foot off the ground at touchdown, yet feasible"
    if evaluation.feasible and target_speed is None:
        case = GaitCase("bauer2015", biped, params, ModelSettings(), n_theta=N_THETA)
        run = case.simulate(steps=1, evaluation=evaluation)
        assert run.success, f"marked feasible but the full-order step failed: {run.reason}"
