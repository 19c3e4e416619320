"""Build (or load) the generated programs once in the parent process, before workers start.

One small inner solve with a spring and the physics gradient builds (or loads) every
variant of bauer2015's generated programs on 101 samples (:mod:`hzd.generated_orbit`);
a local pool forks its workers after this. A program of another robot, grid or coupling
count is built by the first worker that needs it while the others wait on its file lock;
a Dask worker on this machine loads the disk cache.
"""

from __future__ import annotations

import time

_PREPARED = False


def prepare_compiled_code() -> float:
    """Build or load the generated programs an inner solve calls, once per process.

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
