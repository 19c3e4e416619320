"""Compile (or load) the compiled code once in the parent process, before workers start.

The numba functions (:mod:`hzd.compiled_cache`) specialize on the types of their arguments
only, which are the same for every robot, grid and spring layout; one small inner solve
with a spring and the physics gradient therefore reaches every signature an inner solve
uses, and builds (or loads) bauer2015's generated programs (:mod:`hzd.generated_orbit`).
A local pool forks its workers after this, so they inherit the code; a generated program
of another robot, grid or coupling count is built by the first worker that needs it while
the others wait on its file lock, and a Dask worker on this machine loads both caches.
"""

from __future__ import annotations

import time

_PREPARED = False


def prepare_compiled_code() -> float:
    """Compile or load every compiled function an inner solve calls, once per process.

    Returns:
        Seconds spent (0 when this process had prepared them already).
    """
    global _PREPARED
    if _PREPARED:
        return 0.0
    start = time.perf_counter()
    from hzdwalk.optim.inner_solve import InnerTask, solve_inner
    from hzdwalk.optim.run_settings import RunSettings

    solve_inner(InnerTask(RunSettings(n_theta=101), "lin-ll", (900.0,), 1.0))
    _PREPARED = True
    return time.perf_counter() - start
