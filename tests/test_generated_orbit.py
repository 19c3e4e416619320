"""The orbit generated from its one definition (hzd/orbit_model.py, CasADi, compiled C)
against the numpy program and central differences, at random gaits of bauer2015 and
rabbit5 with every coupling kind and damping (the derivatives against the removed
hand-written kernel: 1e-13, docs/results.md); and an optimization on it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose
from reference_orbit import reference_flat

from hzdwalk.hzd import GaitEvaluator, ModelSettings, symmetric_gait
from hzdwalk.hzd.generated_orbit import CompiledOrbit, ElementLayout
from hzdwalk.hzd.orbit_model import gravity_vector
from hzdwalk.optim.gait_optimizer import OptimizerOptions, optimize_gait
from hzdwalk.robot import ElasticCoupling, PowerLawSpring, load_biped

COUPLINGS = (
    ElasticCoupling("leg_leg", PowerLawSpring.symmetric(400.0, 1.2)),
    ElasticCoupling("trunk_leg", PowerLawSpring(30.0, 60.0, 1.5, 2.5, 0.15)),
)


@pytest.fixture(scope="module", params=["bauer2015", "rabbit5"])
def case(request):
    """(evaluator on 101 samples, three gaits near the symmetric guess) of one robot."""
    biped = load_biped(request.param)
    evaluator = GaitEvaluator(biped, ModelSettings(COUPLINGS, damping=2.0), n_theta=101)
    x0 = symmetric_gait(biped, degree=evaluator.degree).free_vector()
    rng = np.random.default_rng(7)
    return evaluator, [x0] + [x0 + rng.normal(0.0, 5e-3, x0.shape) for _ in range(2)]


def test_values_match_the_numpy_program(case):
    evaluator, gaits = case
    program = evaluator.program("exact")
    for x in gaits:
        generated = program.flat_values(x[None], 1.0)
        reference = reference_flat(program, x[None], 1.0)
        scale = 1.0 + np.abs(reference).max()
        assert np.abs(generated - reference).max() <= 1e-9 * scale


@pytest.mark.parametrize("wrt", ["x", "physics"])
def test_derivatives_match_central_differences(case, wrt):
    """c_T's and the speed's derivatives (smooth rows) against central differences of the
    numpy program, within 1e-6 plus ten times their change from h to 2 h; every row's in
    tests/test_exact_derivatives.py."""
    evaluator, gaits = case
    generated = evaluator.program("exact")
    for x in gaits[:2]:
        _, jacobian = generated.flat_jacobian(x, 1.0, wrt)
        base = generated.physics_vec

        def central(k: int, h: float, x=x, base=base) -> np.ndarray:
            if wrt == "x":
                e = np.zeros_like(x)
                e[k] = h
                plus = reference_flat(generated, (x + e)[None], 1.0)[0]
                minus = reference_flat(generated, (x - e)[None], 1.0)[0]
            else:
                e = np.zeros_like(base)
                e[k] = h
                up, down = generated.with_physics(base + e), generated.with_physics(base - e)
                plus = reference_flat(up, x[None], 1.0)[0]
                minus = reference_flat(down, x[None], 1.0)[0]
            return (plus[:2] - minus[:2]) / (2 * h)

        n = jacobian.shape[1]
        for k in sorted({0, n // 2, n - 1}):
            scale = 1.0 if wrt == "x" else max(1.0, abs(base[k]))
            fine, coarse = central(k, 1e-6 * scale), central(k, 2e-6 * scale)
            bound = 1e-6 * np.abs(fine) + 10 * np.abs(fine - coarse) + 1e-9
            assert np.all(np.abs(jacobian[:2, k] - fine) <= bound), (k, jacobian[:2, k], fine)


def test_level_gravity_is_the_robots_and_a_slope_turns_it():
    assert_allclose(gravity_vector(9.81, 0.0), [0.0, -9.81], atol=1e-15)
    gx, gz = gravity_vector(9.81, 0.05)
    assert gx < 0 and np.hypot(gx, gz) == pytest.approx(9.81, rel=1e-15)


def test_the_program_returns_what_the_rows_read(case):
    evaluator, gaits = case
    c = evaluator.constants()
    orbit = CompiledOrbit(c, "x")
    layout = ElementLayout.of(c.n, len(c.s))
    values, tangents = orbit(
        gaits[0],
        evaluator.physics().springs,
        2.0,
        evaluator.physics().c_stat,
        gravity_vector(c.gravity, 0.0),
    )
    assert values.shape == (layout.n_elements,)
    assert tangents.shape == (len(orbit.tangent_elements), orbit.T)
    assert np.all(np.isfinite(tangents))


def test_an_optimization_on_the_generated_program_is_verified():
    """bauer2015 at 1.3 m/s from the built-in guess: the removed kernel's path (48 SLSQP
    iterations, c_T 0.10306, docs/results.md)."""
    evaluator = GaitEvaluator(load_biped("bauer2015"), ModelSettings())
    result = optimize_gait(evaluator, 1.3, options=OptimizerOptions(derivatives="exact"))
    assert result.success, result.message
    assert result.cost_of_transport == pytest.approx(0.10306, abs=5e-5)


def test_robots_with_the_same_physics_and_other_rows_get_their_own_program():
    """ros_walker is bauer2015 written as a ROS export, with joint limits: its program
    differs (the rows' tangents), and its derivatives match central differences (a shared
    cache entry once gave it bauer2015's program)."""
    from hzdwalk.hzd.generated_orbit import _digest

    zoo = Path(__file__).resolve().parent / "zoo"
    walker = GaitEvaluator(load_biped(str(zoo / "ros_walker.urdf")), ModelSettings(), n_theta=41)
    paper = GaitEvaluator(load_biped("bauer2015"), ModelSettings(), n_theta=41)
    assert _digest(walker.constants(), "x") != _digest(paper.constants(), "x")
    program = walker.program("exact")
    x = symmetric_gait(walker.biped, degree=walker.degree).free_vector()
    _, jacobian = program.flat_jacobian(x, 0.8)
    h, e = 1e-6, np.zeros_like(x)
    e[-1] = h
    plus = reference_flat(program, (x + e)[None], 0.8)[0]
    minus = reference_flat(program, (x - e)[None], 0.8)[0]
    central = (plus - minus) / (2 * h)
    rows = [0, 1] + [s.start for name, s in program.block_slices(0.8) if name == "theta_order"]
    assert_allclose(jacobian[rows, -1], central[rows], rtol=1e-6)


def test_the_cache_keeps_only_the_current_codes_programs(tmp_path, monkeypatch):
    """A library of other code (an older source) is removed when a program is built."""
    from hzdwalk.hzd import generated_orbit

    monkeypatch.setattr(generated_orbit, "CACHE_FOLDER", tmp_path)
    stale = tmp_path / "orbit_x-000000000000-0123456789abcdef01234567.so"
    stale.write_bytes(b"old")
    evaluator = GaitEvaluator(load_biped("bauer2015"), ModelSettings(), n_theta=21)
    CompiledOrbit(evaluator.constants(), None)
    names = [p.name for p in tmp_path.glob("*.so")]
    assert stale.name not in names and len(names) == 1
    assert names[0].split("-")[1] == generated_orbit.code_digest()


def test_without_a_compiler_the_program_runs_in_casadis_virtual_machine(monkeypatch):
    """No C compiler: the same numbers from CasADi's virtual machine."""
    from hzdwalk.hzd import generated_orbit

    evaluator = GaitEvaluator(load_biped("bauer2015"), ModelSettings(COUPLINGS), n_theta=21)
    c, p = evaluator.constants(), evaluator.physics()
    x = symmetric_gait(evaluator.biped, degree=evaluator.degree).free_vector()
    gravity = gravity_vector(c.gravity, 0.0)
    compiled = [np.array(a) for a in CompiledOrbit(c, "x")(x, p.springs, 0.0, p.c_stat, gravity)]
    monkeypatch.setattr(generated_orbit, "_compiler", lambda: None)
    machine = CompiledOrbit(c, "x")(x, p.springs, 0.0, p.c_stat, gravity)
    for a, b in zip(compiled, machine, strict=True):
        assert_allclose(b, a, rtol=1e-12, atol=1e-12 * (1.0 + np.abs(a).max()))


def test_the_models_impact_matches_pinocchio(biped, rng):
    """OrbitModel.impact (the one definition, CasADi) against Pinocchio's impact on the
    full model, at random states."""
    import casadi as ca

    from hzdwalk.hzd.orbit_model import OrbitModel

    model = OrbitModel(GaitEvaluator(biped, ModelSettings(), n_theta=11).constants())
    q, dq = ca.SX.sym("q", biped.n), ca.SX.sym("dq", biped.n)
    impact = ca.Function("impact", [q, dq], list(model.impact(q, dq)))
    for _ in range(9):
        q0, dq0 = rng.uniform(-0.8, 0.8, biped.n), rng.uniform(-3.0, 3.0, biped.n)
        dq_plus, impulse = (np.asarray(v).ravel() for v in impact(q0, dq0))
        reference = biped.impact(q0, dq0)
        assert_allclose(dq_plus, reference.dq_plus, atol=1e-10)
        assert_allclose(impulse, reference.impulse, atol=1e-9)


def test_the_verdicts_program_is_checked_against_pinocchio(biped, monkeypatch):
    """A generated program that disagrees with Pinocchio is refused on first use."""
    from hzdwalk.hzd import generated_orbit
    from hzdwalk.hzd.exceptions import InvalidGaitError

    split = generated_orbit.split_full

    def skewed(*args):
        arrays = split(*args)
        arrays["M_sigma"] = arrays["M_sigma"] * (1.0 + 1e-6)
        return arrays

    monkeypatch.setattr(generated_orbit, "split_full", skewed)
    evaluator = GaitEvaluator(biped, ModelSettings(), n_theta=101)
    with pytest.raises(InvalidGaitError, match="M dq/dtheta"):
        evaluator.evaluate(symmetric_gait(biped))


def test_variants_build_side_by_side_once(tmp_path, monkeypatch):
    """build_libraries compiles the missing variants together (one compiler each) and
    builds nothing that exists: a second call leaves the libraries as they are."""
    from hzdwalk.hzd import generated_orbit

    monkeypatch.setattr(generated_orbit, "CACHE_FOLDER", tmp_path)
    c = GaitEvaluator(load_biped("bauer2015"), ModelSettings(), n_theta=21).constants()
    generated_orbit.build_libraries(c, (None, "full"))
    built = {p.name: p.stat().st_mtime_ns for p in tmp_path.glob("*.so")}
    assert sorted(name.split("-")[0] for name in built) == ["orbit_None", "orbit_full"]
    generated_orbit.build_libraries(c, (None, "full"))
    assert {p.name: p.stat().st_mtime_ns for p in tmp_path.glob("*.so")} == built
    assert not list(tmp_path.glob("tmp*")), "a build folder was left behind"
