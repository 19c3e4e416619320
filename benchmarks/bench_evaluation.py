"""Benchmark: one gait evaluation and its Jacobian at n_theta = 401, every path in one run.

Prints, measured in this one run on bauer2015 with a leg-leg spring at a symmetric gait:

* the program generated from the one definition (``hzd.generated_orbit``, the optimizer's
  path): values, and values plus the full Jacobian with respect to the 21 free gait
  parameters, the two timed in turn (this machine's speed drifts: a ratio of two separate
  timings compared different moments), through ``GaitProgram`` and as the raw compiled
  call;
* the optimizer's scaled rows from the program's call (``GaitProblem.value`` and
  ``derivatives``, the affine map of ``hzd.affine_rows``);
* the tests' numpy reference of the orbit (``tests/reference_orbit.py``): values; and the
  forward-difference Jacobian of the generated values (22 calls, ``--derivatives fd``);
* ``hzd.GaitEvaluator.evaluate`` (the verdict: the whole orbit, energies, basin);
* the tests' independent closed-form numpy evaluation of the same gait (the reference);
* for comparison, one Pinocchio ``stance_terms`` call per sample;
* the full-order closed-loop simulation of two steps (what verifies every written gait).

Run: ``make bench`` or ``.venv/bin/python benchmarks/bench_evaluation.py``.
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from closed_form_3link import ThreeLink
from closed_form_hzd import ClosedFormGait
from reference_orbit import reference_flat

from hzdwalk.hzd import GaitCase, GaitEvaluator, ModelSettings, symmetric_gait
from hzdwalk.optim.gait_problem import GaitProblem
from hzdwalk.robot import ElasticCoupling, PowerLawSpring, load_biped


def mean_time(function, number: int) -> float:
    """Mean time of ``number`` calls [s]."""
    start = time.perf_counter()
    for _ in range(number):
        function()
    return (time.perf_counter() - start) / number


def per_call(function, repeats: int = 7, number: int = 100) -> float:
    """Median over ``repeats`` of the mean time of ``number`` calls [s]."""
    return statistics.median(mean_time(function, number) for _ in range(repeats))


def alternating(first, second, repeats: int = 15, number: int = 100) -> tuple[float, float]:
    """Medians over ``repeats`` of the mean time of ``number`` calls of each [s], the two
    timed in turn: a ratio of the two then compares the same moments of the machine."""
    pairs = [(mean_time(first, number), mean_time(second, number)) for _ in range(repeats)]
    return statistics.median(p[0] for p in pairs), statistics.median(p[1] for p in pairs)


def main() -> None:
    biped = load_biped("bauer2015")
    spring = ElasticCoupling("leg_leg", PowerLawSpring.symmetric(500.0))
    evaluator = GaitEvaluator(biped, ModelSettings((spring,)), n_theta=401)
    params = symmetric_gait(biped, 0.2, -0.1)
    x = params.free_vector()
    exact, differences = evaluator.program("exact"), evaluator.program("fd")
    exact.jacobian(x, 1.0)  # generate and compile (or load the cache) outside the timing
    kernel, kernel_jacobian = alternating(
        lambda: exact.values(x, 1.0), lambda: exact.jacobian(x, 1.0)
    )
    p, gravity = exact.physics, exact._gravity
    raw_values, raw_jacobian = exact._generated(None), exact._generated("x")
    raw, raw_with_jacobian = alternating(
        lambda: raw_values(x, p.springs, p.damping, p.c_stat, gravity),
        lambda: raw_jacobian(x, p.springs, p.damping, p.c_stat, gravity),
    )
    points = [x + 1e-12 * k for k in range(1000)]  # distinct points: no cached value
    counter = iter(range(10**9))
    problem = GaitProblem(evaluator, 1.0)
    fused, fused_jacobian = alternating(
        lambda: problem.value(points[next(counter) % 1000]),
        lambda: problem.derivatives(points[next(counter) % 1000]),
    )
    program = per_call(lambda: reference_flat(exact, x[None], 1.0))
    fd_jacobian = per_call(lambda: differences.jacobian(x, 1.0), number=20)
    full = per_call(lambda: evaluator.evaluate(params, 1.0))
    reference = ClosedFormGait(ThreeLink(), n_theta=401)
    closed = per_call(
        lambda: reference.evaluate(params.alpha, params.theta_minus, params.theta_plus)
    )
    e = evaluator.evaluate(params)
    pinocchio_loop = per_call(
        lambda: [biped.stance_terms(q, dq) for q, dq in zip(e.q, e.dq, strict=True)],
        repeats=3,
        number=5,
    )
    case = GaitCase("bauer2015", biped, params, ModelSettings((spring,)))
    simulation = per_call(lambda: case.simulate(steps=2, evaluation=e), repeats=3, number=1)
    ms = 1e3
    print("gait evaluation, bauer2015, n_theta = 401, 21 free parameters (medians, this run;")
    print("  values and + Jacobian timed in turn)")
    print(f"  generated program, values             {kernel * ms:8.3f} ms")
    print(
        f"  generated program, values + Jacobian  {kernel_jacobian * ms:8.3f} ms"
        f"  ({kernel_jacobian / kernel:.1f} x values)"
    )
    print(
        f"  compiled call alone, values           {raw * ms:8.3f} ms,"
        f" + Jacobian {raw_with_jacobian * ms:.3f} ms"
    )
    print(f"  optimizer rows, values                {fused * ms:8.3f} ms")
    print(
        f"  optimizer rows, + Jacobian            {fused_jacobian * ms:8.3f} ms"
        f"  ({fused_jacobian / fused:.1f} x values)"
    )
    print(f"  numpy reference (tests), values       {program * ms:8.3f} ms")
    print(
        f"  values + forward differences          {fd_jacobian * ms:8.3f} ms"
        f"  ({fd_jacobian / kernel_jacobian:.1f} x the exact Jacobian)"
    )
    print(f"  GaitEvaluator.evaluate (the verdict)  {full * ms:8.3f} ms")
    print(
        f"  closed-form numpy reference           {closed * ms:8.3f} ms"
        f"  (generated values {kernel / closed:.2f} x)"
    )
    print(f"  Pinocchio stance_terms x 401          {pinocchio_loop * ms:8.3f} ms")
    print(f"full-order simulation, two steps (Pinocchio, DOP853)  {simulation:.3f} s")


if __name__ == "__main__":
    main()
