"""The generated program and its exact derivatives, against the numpy program and central
differences, at random feasible gaits of bauer2015 and rabbit5 with every coupling kind
and damping."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from reference_orbit import (
    assembled_flat,
    assembled_tangents,
    program_assembly,
    reference_flat,
)

from hzdwalk.hzd import GaitEvaluator, ModelSettings
from hzdwalk.hzd.gait_program import GaitProgram
from hzdwalk.hzd.kernel_layout import scalar_pick
from hzdwalk.optim.gait_optimizer import optimize_gait
from hzdwalk.robot import ElasticCoupling, PowerLawSpring, load_biped

#: Every coupling kind: a nonlinear leg-leg spring and a two-sided nonlinear trunk-leg stop.
COUPLINGS = (
    ElasticCoupling("leg_leg", PowerLawSpring.symmetric(400.0, 1.2)),
    ElasticCoupling("trunk_leg", PowerLawSpring(30.0, 60.0, 1.5, 2.5, 0.15)),
)
CASES = {"bauer2015": 1.1, "rabbit5": 0.8}


@pytest.fixture(scope="module", params=sorted(CASES))
def feasible(request):
    """(evaluator, speed, random feasible gaits near a verified optimum) of one robot."""
    robot, speed = request.param, CASES[request.param]
    evaluator = GaitEvaluator(load_biped(robot), ModelSettings(COUPLINGS, damping=2.0))
    result = optimize_gait(evaluator, speed)
    assert result.success, result.message
    rng = np.random.default_rng(12)
    x0 = result.params.free_vector()
    gaits = [x0] + [x0 + rng.normal(0.0, 2e-3, x0.shape) for _ in range(2)]
    return evaluator, speed, gaits


def central_differences(program: GaitProgram, x, speed, h, wrt="x"):
    """(central differences at h, their uncertainty), each (outputs, n).

    The uncertainty is the larger of the one-sided slopes' difference (a kink within h
    makes it the jump) and the change of the central difference from h to 2 h (about three
    times its truncation error; large where a kink's steep curvature lies within 2 h),
    the latter weighted so that :func:`check_block` keeps an entry only if that change is
    at most 1e-6 of the block's scale.
    """
    central, kink = _central_differences(program, x, speed, h, wrt)
    coarse, _ = _central_differences(program, x, speed, 2 * h, wrt)
    return central, np.maximum(np.abs(kink), np.abs(coarse - central) / 1e-6 * 0.05)


def _central_differences(program: GaitProgram, x, speed, h, wrt):
    centre = reference_flat(program, x[None], speed)[0]
    if wrt == "x":
        points = np.vstack([x + h * np.eye(len(x)), x - h * np.eye(len(x))])
        flat = reference_flat(program, points, speed)
        plus, minus = flat[: len(x)], flat[len(x) :]
    else:
        vector = program.physics_vec
        steps = h * np.eye(len(vector))

        def at(v):
            other = program.with_physics(v)
            return reference_flat(other, x[None], speed)[0]

        plus = np.array([at(vector + step) for step in steps])
        minus = np.array([at(vector - step) for step in steps])
    forward, backward = (plus - centre) / h, (centre - minus) / h
    return ((plus - minus) / (2 * h)).T, (forward - backward).T


def flat_jacobian(program: GaitProgram, x, speed, wrt):
    _, jac = program.jacobian(x, speed, wrt)
    rows = [jac.cost_of_transport[None], jac.speed[None]] + [
        jac.rows[name] for name, _ in program.layout(speed)
    ]
    return np.vstack(rows)


def check_block(name, exact, central, kink, tolerance=1e-6):
    """Entries away from kinks agree to ``tolerance`` relative to the block's scale."""
    scale = np.abs(central).max() + 1e-12
    smooth = np.abs(kink) <= 0.05 * scale  # one-sided slopes agree: no kink within h
    assert smooth.mean() > 0.8, f"{name}: too few smooth entries ({smooth.mean():.2f})"
    error = np.abs(exact - central)[smooth] / scale
    assert error.max(initial=0.0) <= tolerance, (
        f"{name}: exact Jacobian deviates by {error.max():.3g} (relative) from central differences"
    )


def test_generated_values_equal_the_numpy_reference(feasible):
    evaluator, speed, gaits = feasible
    exact = evaluator.program("exact")
    for x in gaits:
        a = exact.values(x, speed)
        b = exact._split(reference_flat(exact, x[None], speed), speed)
        assert_allclose(a.cost_of_transport, b.cost_of_transport, rtol=1e-11)
        assert_allclose(a.speed, b.speed, rtol=1e-11)
        for name, rows in b.rows.items():
            scale = 1.0 + np.abs(rows).max()
            assert_allclose(a.rows[name], rows, atol=1e-10 * scale, err_msg=name)


def test_program_values_from_the_fused_map_equal_the_assembly(feasible):
    """GaitProgram.values reads the rows off the kernel's own call (the affine map plus
    c_T and speed from three picks); the numpy assembly of the same arrays agrees, also
    where no orbit exists (the same NaN and inf, no guards)."""
    evaluator, speed, gaits = feasible
    program = evaluator.program("exact")
    rng = np.random.default_rng(8)
    far = [gaits[0] + rng.normal(0.0, 1.0, gaits[0].shape) for _ in range(3)]
    X = np.vstack([*gaits, *far])
    for target in (None, speed):
        fused = program.flat_values(X, target)
        assembled = program_assembly(program, X, target)
        assert fused.shape == assembled.shape
        assert np.array_equal(np.isnan(fused), np.isnan(assembled)), f"target {target}"
        finite = np.isfinite(assembled)
        assert np.array_equal(finite, np.isfinite(fused)), f"target {target}"
        scale = 1.0 + np.abs(assembled[finite]).max()
        assert_allclose(fused[finite], assembled[finite], rtol=1e-12, atol=1e-12 * scale)
        assert np.array_equal(
            fused[~finite & ~np.isnan(fused)], assembled[~finite & ~np.isnan(assembled)]
        )
    for x in gaits:  # and the derivatives, in the gait parameters and in the physics
        for wrt in ("x", "physics"):
            v, jac = program.flat_jacobian(x, speed, wrt)
            values, tangents = program.arrays(x, wrt)
            v_ref = assembled_flat(program, values, speed)[0]
            jac_ref = assembled_tangents(program, tangents, speed).T
            assert_allclose(v, v_ref, rtol=1e-12, atol=1e-12 * (1.0 + np.abs(v_ref).max()))
            scale = 1.0 + np.abs(jac_ref).max()
            assert_allclose(jac, jac_ref, rtol=0, atol=1e-12 * scale, err_msg=f"d/d {wrt}")


def _assembled(problem, x):
    """The problem's objective and rows assembled in numpy from the program's arrays
    (constraint_rows on them, the problem's scales and margins, numpy.nan_to_num's
    guards): values and derivatives in the gait parameters."""
    from hzdwalk.optim.gait_problem import NONFINITE_CONSTRAINT, NONFINITE_OBJECTIVE

    program, speed = problem.program, problem.target_speed
    with np.errstate(all="ignore"):
        values, tangents = program.arrays(x, "x")
        flat = assembled_flat(program, values, speed)[0]
        jac = assembled_tangents(program, tangents, speed).T
    big = NONFINITE_CONSTRAINT
    eq = np.nan_to_num(
        flat[problem._eq_columns] * problem._eq_factor, nan=big, posinf=big, neginf=-big
    )
    inequality = flat[problem._in_columns] * problem._in_factor - problem._in_margin
    inequality = np.nan_to_num(inequality, nan=-big, posinf=big, neginf=-big)
    objective = float(values.objective[0])
    objective = objective if np.isfinite(objective) else NONFINITE_OBJECTIVE
    d_eq = jac[problem._eq_columns] * problem._eq_factor[:, None]
    d_in = jac[problem._in_columns] * problem._in_factor[:, None]
    d = [np.nan_to_num(v) for v in (tangents.objective, d_eq, d_in)]
    return (objective, eq, inequality), d


def test_fused_rows_equal_the_numpy_assembly(feasible):
    """The optimizer's rows from the program's own call (the derived affine map, the
    selection of its rows, the guards) against the numpy assembly of the same rows from
    the program's arrays: values and Jacobian, full and screened problems, at feasible
    gaits and at a far one (the guards against non-finite values)."""
    from hzdwalk.optim.gait_problem import GaitProblem

    evaluator, speed, gaits = feasible
    rng = np.random.default_rng(5)
    far = gaits[0] + rng.normal(0.0, 1.0, gaits[0].shape)
    for n_theta in (101, evaluator.n_theta):
        full = GaitProblem(evaluator.on_grid(n_theta), speed)
        for k, x in enumerate([*gaits, far]):
            problem = full if k else full.restricted(x, 0.3)
            a, da = problem.value(x), problem.derivatives(x)
            (objective, eq, inequality), db = _assembled(problem, x)
            step = f"n_theta {n_theta}, gait {k}"
            assert_allclose(a.objective, objective, rtol=1e-11, err_msg=step)
            assert_allclose(a.equality, eq, rtol=1e-11, atol=1e-12, err_msg=step)
            assert_allclose(a.inequality, inequality, rtol=1e-11, atol=1e-12, err_msg=step)
            for part, (left, right) in zip(
                ("objective", "eq", "in"), zip(da, db, strict=True), strict=True
            ):
                scale = 1.0 + np.abs(right).max()
                assert_allclose(
                    left, right, rtol=0, atol=1e-12 * scale, err_msg=f"{step}: d {part}"
                )


def test_affine_map_refuses_a_row_it_cannot_hold(monkeypatch):
    """A row reading two samples of one array component is not of the map's form: the
    derivation says so (None) instead of returning a wrong map."""
    import hzdwalk.hzd.affine_rows as affine_rows

    evaluator = GaitEvaluator(load_biped("bauer2015"), ModelSettings(), n_theta=41)
    c, physics = evaluator.constants(), evaluator.program("exact").physics
    assert affine_rows.derive_affine_rows(c, physics, c.n_J + 1, 41) is not None
    original = affine_rows.constraint_rows

    def with_a_difference(xp, c, physics, a, target_speed=None):
        rows = original(xp, c, physics, a, target_speed)
        rows["force_change"] = a.ground_force[:, 1:, 1] - a.ground_force[:, :-1, 1]
        return rows

    monkeypatch.setattr(affine_rows, "constraint_rows", with_a_difference)
    assert affine_rows.derive_affine_rows(c, physics, c.n_J + 1, 41) is None


def test_fused_guards_replace_non_finite_rows():
    """The compiled call's guards: a NaN value becomes the row's stand-in, an infinite one
    +-bound, as numpy.nan_to_num does for the numpy assembly; unguarded rows stay as they
    are."""
    from hzdwalk.hzd import symmetric_gait
    from hzdwalk.hzd.affine_rows import AffineRows

    evaluator = GaitEvaluator(load_biped("bauer2015"), ModelSettings(), n_theta=41)
    program = evaluator.program("exact")
    x = symmetric_gait(evaluator.biped, 0.2, -0.1).free_vector()
    step = AffineRows.picks([scalar_pick("step_length")])
    rows = AffineRows.stacked([step] * 5)
    rows = AffineRows(
        *(getattr(rows, f) for f in ("pointer", "source", "component", "sample", "coefficient")),
        offset=np.array([np.nan, np.inf, -np.inf, 0.0, np.nan]),
    )
    out = program.mapped_rows(x, rows, 4, np.array([7.0, 7.0, 7.0, 7.0]), 1e3, "x")
    length = program.mapped_rows(x, step, 0, np.zeros(0), 1e3, "x")[0]
    assert_allclose(out[:3, 0], [7.0, 1e3, -1e3])
    assert_allclose(out[3], length, rtol=1e-15)
    assert np.isnan(out[4, 0])
    assert_allclose(out[:3, 1:], np.broadcast_to(length[1:], (3, len(length) - 1)), rtol=1e-15)


def test_finite_difference_program_agrees_with_the_exact_one(feasible):
    """The comparison type ("fd") differences the same rows: its Jacobians in the gait
    parameters and in the physics agree with the generated ones to the differences'
    truncation error, and an optimizer problem built on it sees the same derivatives."""
    from hzdwalk.hzd.gait_program import FiniteDifferenceProgram
    from hzdwalk.optim.gait_problem import GaitProblem

    evaluator, speed, gaits = feasible
    exact, fd = evaluator.program("exact"), evaluator.program("fd", 1e-7)
    assert isinstance(fd, FiniteDifferenceProgram) and fd.derivatives == "fd"
    x = gaits[0]
    # physics: a force row near a spring's rest angle has a kink within the step
    for wrt, tolerance in (("x", 1e-4), ("physics", 1e-3)):
        (v, jac), (v_fd, jac_fd) = (p.flat_jacobian(x, speed, wrt) for p in (exact, fd))
        assert_allclose(v_fd, v, rtol=1e-13, atol=1e-13)
        scale = 1.0 + np.abs(jac).max()
        assert np.abs(jac_fd - jac).max() <= tolerance * scale, wrt
    # the objective curves strongly along theta- (f'' ~ 2e5): a small step
    a = GaitProblem(evaluator, speed, 1e-9, "exact").derivatives(x)
    b = GaitProblem(evaluator, speed, 1e-9, "fd").derivatives(x)
    for left, right in zip(a, b, strict=True):
        assert np.abs(left - right).max() <= 1e-3 * (1.0 + np.abs(left).max())
