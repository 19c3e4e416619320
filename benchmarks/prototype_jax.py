"""The JAX prototype of the exact-derivative path, measured beside the toolkit's program.

The array program :mod:`hzd.orbit_program` runs unchanged on ``jax.numpy``; this script
jits it (double precision) for bauer2015 at n_theta = 401 with one leg-leg spring and
times the values and the full forward-mode Jacobian (``jvp`` along the 21 unit directions
under ``vmap``) beside the toolkit's exact program (the numba kernel when first run), in
one run. JAX is not a dependency of the
toolkit: ``pip install jax`` first (measured with 0.10.2). Run:
``.venv/bin/python benchmarks/prototype_jax.py``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
from bench_evaluation import per_call

from hzdwalk.hzd import GaitEvaluator, ModelSettings, symmetric_gait
from hzdwalk.hzd.constraint_set import constraint_rows

sys.path.insert(0, str(Path(__file__).parents[1] / "tests"))
from reference_orbit import complete, constraint_inputs, orbit

from hzdwalk.robot import ElasticCoupling, PowerLawSpring, load_biped


def main() -> int:
    try:
        import jax
    except ImportError:
        print("JAX is not installed (pip install jax); nothing to measure")
        return 0
    jax.config.update("jax_enable_x64", True)
    jnp = jax.numpy
    biped = load_biped("bauer2015")
    spring = ElasticCoupling("leg_leg", PowerLawSpring.symmetric(500.0))
    evaluator = GaitEvaluator(biped, ModelSettings((spring,)))
    c, physics = evaluator.constants(), evaluator.physics()
    x = symmetric_gait(biped).free_vector()

    def flat(v):
        X = v[None]
        alpha, theta_plus = complete(jnp, c, X[:, :-1].reshape(1, c.n_J, -1), X[:, -1])
        a = orbit(jnp, c, physics, alpha, X[:, -1], theta_plus)
        rows = constraint_rows(jnp, c, physics, constraint_inputs(a), 1.0)
        return jnp.concatenate([a["consumed"][:, None], *rows.values()], axis=1)[0]

    value = jax.jit(flat)
    directions = jnp.eye(len(x))
    jacobian = jax.jit(
        lambda v: jax.vmap(lambda d: jax.jvp(flat, (v,), (d,)), out_axes=(None, 1))(directions)
    )
    start = time.perf_counter()
    value(x).block_until_ready()
    compile_value = time.perf_counter() - start
    start = time.perf_counter()
    jax.block_until_ready(jacobian(x))
    compile_jacobian = time.perf_counter() - start
    program = evaluator.program("exact")
    program.jacobian(x, 1.0)
    reference = program.values(x, 1.0)
    consumed = (
        float(reference.cost_of_transport[0]) * c.weight * -reference.rows["step_length"][0, 0]
    )
    assert np.isclose(float(value(x)[0]), consumed, rtol=1e-10), "JAX and numba disagree"
    ms = 1e3
    jax_value = per_call(lambda: value(x).block_until_ready())
    jax_jacobian = per_call(lambda: jax.block_until_ready(jacobian(x)))
    numba_value = per_call(lambda: program.values(x, 1.0))
    numba_jacobian = per_call(lambda: program.jacobian(x, 1.0))
    print(f"JAX {jax.__version__} (jit, x64) vs the exact program, bauer2015, n_theta = 401:")
    print(
        f"  JAX   values {jax_value * ms:7.3f} ms, values + Jacobian {jax_jacobian * ms:7.3f} ms"
    )
    print(
        f"  exact values {numba_value * ms:7.3f} ms, values + Jacobian "
        f"{numba_jacobian * ms:7.3f} ms"
    )
    print(f"  JAX compile: values {compile_value:.1f} s, Jacobian {compile_jacobian:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
