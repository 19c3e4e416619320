"""The orbit generated from its one definition (hzd/orbit_model.py, CasADi, compiled C)
against the numpy program, the hand-written kernel and central differences, at random gaits
of bauer2015 and rabbit5 with every coupling kind and damping; and an optimization on it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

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
    program = evaluator.program("generated")
    for x in gaits:
        generated = program.flat_values(x[None], 1.0)
        reference = program._flat(program._numpy_arrays(x[None]), 1.0)
        scale = 1.0 + np.abs(reference).max()
        assert np.abs(generated - reference).max() <= 1e-9 * scale


@pytest.mark.parametrize("wrt", ["x", "physics"])
def test_derivatives_match_the_kernel_and_central_differences(case, wrt):
    evaluator, gaits = case
    generated, kernel = evaluator.program("generated"), evaluator.program("exact")
    for x in gaits:
        value, jacobian = generated.flat_jacobian(x, 1.0, wrt)
        kernel_value, kernel_jacobian = kernel.flat_jacobian(x, 1.0, wrt)
        assert_allclose(value, kernel_value, rtol=1e-9, atol=1e-9 * np.abs(kernel_value).max())
        scale = np.abs(kernel_jacobian).max(axis=1, keepdims=True) + 1e-12
        assert np.abs(jacobian - kernel_jacobian).max() <= 1e-8 * (1.0 + scale.max())
        assert np.all(np.abs(jacobian - kernel_jacobian) <= 1e-8 * scale + 1e-12)
    # central differences of the numpy program on the smooth rows (c_T, speed), within
    # 1e-6 plus ten times their change from h to 2 h (their truncation error)
    x = gaits[0]
    _, jacobian = generated.flat_jacobian(x, 1.0, "x")

    def central(k: int, h: float) -> np.ndarray:
        e = np.zeros_like(x)
        e[k] = h
        plus = generated._flat(generated._numpy_arrays((x + e)[None]), 1.0)[0]
        minus = generated._flat(generated._numpy_arrays((x - e)[None]), 1.0)[0]
        return (plus[:2] - minus[:2]) / (2 * h)

    for k in (0, 3, len(x) - 1):
        fine, coarse = central(k, 1e-6), central(k, 2e-6)
        bound = 1e-6 * np.abs(fine) + 10 * np.abs(fine - coarse) + 1e-9
        assert np.all(np.abs(jacobian[:2, k] - fine) <= bound)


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
    evaluator = GaitEvaluator(load_biped("bauer2015"), ModelSettings())
    generated = optimize_gait(evaluator, 1.3, options=OptimizerOptions(derivatives="generated"))
    kernel = optimize_gait(evaluator, 1.3)
    assert generated.success, generated.message
    assert generated.cost_of_transport == pytest.approx(kernel.cost_of_transport, rel=2e-3)


def test_robots_with_the_same_physics_and_other_rows_get_their_own_program():
    """ros_walker is bauer2015 written as a ROS export, with joint limits: its program
    differs (the rows' tangents), and its derivatives match the kernel's (a shared cache
    entry once gave it bauer2015's program)."""
    from hzdwalk.hzd.generated_orbit import _digest

    zoo = Path(__file__).resolve().parent / "zoo"
    walker = GaitEvaluator(load_biped(str(zoo / "ros_walker.urdf")), ModelSettings(), n_theta=41)
    paper = GaitEvaluator(load_biped("bauer2015"), ModelSettings(), n_theta=41)
    assert _digest(walker.constants(), "x") != _digest(paper.constants(), "x")
    x = symmetric_gait(walker.biped, degree=walker.degree).free_vector()
    _, generated = walker.program("generated").flat_jacobian(x, 0.8)
    _, kernel = walker.program("exact").flat_jacobian(x, 0.8)
    assert np.abs(generated - kernel).max() <= 1e-8 * (1.0 + np.abs(kernel).max())
