"""The compiled code's cache rules (hzd.compiled_cache) and the run's compile-once step."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

KERNEL = """
from hzdwalk.hzd.compiled_cache import compiled
from probe_pkg.constants import VALUE


@compiled
def twice():
    return 2.0 * VALUE


print(twice())
"""


def _run(root: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(root), "NUMBA_DEBUG_CACHE": "1"}
    env.pop("NUMBA_CACHE_DIR", None)
    return subprocess.run(
        [sys.executable, "-c", "import probe_pkg.kernel"],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )


@pytest.fixture
def probe(tmp_path: Path) -> Path:
    package = tmp_path / "probe_pkg"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "constants.py").write_text("VALUE = 1.5\n")
    (package / "kernel.py").write_text(KERNEL)
    return tmp_path


def _value(result: subprocess.CompletedProcess) -> float:
    assert result.returncode == 0, result.stderr[-2000:]
    return float(result.stdout.strip().splitlines()[-1])


def test_cache_is_retired_when_an_imported_file_changes(probe):
    """numba alone stamps the entry with kernel.py's time and size: the changed constant of
    constants.py would be read from the stale entry (3.0)."""
    assert _value(_run(probe)) == 3.0
    cached = _run(probe)
    assert _value(cached) == 3.0
    assert "data loaded from" in cached.stdout, "the second run should load the cache"
    (probe / "probe_pkg" / "constants.py").write_text("VALUE = 4.0\n")
    changed = _run(probe)
    assert _value(changed) == 8.0
    assert "data loaded from" not in changed.stdout


def test_damaged_cache_files_count_as_absent(probe):
    """A truncated or overwritten index or data file: compiled again, no traceback."""
    assert _value(_run(probe)) == 3.0
    files = sorted((probe / "probe_pkg" / "__pycache__").glob("kernel.*.nb[ic]"))
    assert {f.suffix for f in files} == {".nbi", ".nbc"}, files
    for file in files:
        file.write_bytes(b"\x80\x05garbage")
    assert _value(_run(probe)) == 3.0
    for file in sorted((probe / "probe_pkg" / "__pycache__").glob("kernel.*.nbc")):
        file.write_bytes(file.read_bytes()[: len(file.read_bytes()) // 2])  # truncated
    assert _value(_run(probe)) == 3.0
    assert "data loaded from" in _run(probe).stdout  # written again, loadable


def test_prepared_code_covers_every_inner_solve():
    """After the parent's preparation, inner solves of another robot and a coupling with
    more parameters compile no numba code anew (workers that inherit it never compile),
    and a generated program is built once: solving again builds no library."""
    from numba.core.registry import CPUDispatcher

    from hzdwalk.hzd import generated_orbit
    from hzdwalk.optim import objective_rows
    from hzdwalk.optim.compiled_code import prepare_compiled_code
    from hzdwalk.optim.inner_solve import InnerTask, solve_inner
    from hzdwalk.optim.run_settings import RunSettings

    prepare_compiled_code()

    def signatures() -> dict[str, int]:
        return {
            f"{objective_rows.__name__}.{name}": len(value.signatures)
            for name, value in vars(objective_rows).items()
            if isinstance(value, CPUDispatcher)
        }

    before = signatures()
    assert any(k.endswith("finish_rows") and v for k, v in before.items()), before
    tasks = (
        InnerTask(RunSettings(robot="rabbit5", n_theta=101), "none", (), 0.8),
        InnerTask(RunSettings(n_theta=101), "2nlin-tl", (-2.8, 60.0, 1800.0, 1.0, 1.0), 1.2),
    )
    assert all(solve_inner(task).key for task in tasks)
    after = signatures()
    assert after == before, {k: (before[k], after[k]) for k in before if before[k] != after[k]}
    libraries = sorted(generated_orbit.CACHE_FOLDER.glob("*.so"))
    assert all(solve_inner(task).key for task in tasks)
    assert sorted(generated_orbit.CACHE_FOLDER.glob("*.so")) == libraries


def test_local_pool_prepares_before_its_workers_start(monkeypatch):
    from hzdwalk.optim import compiled_code
    from hzdwalk.optim.executors import make_executor

    calls = []
    monkeypatch.setattr(compiled_code, "prepare_compiled_code", lambda: calls.append(1) or 0.0)
    with make_executor(workers=1):
        pass
    assert calls == []  # inline: nothing to prepare ahead
    with make_executor(workers=2) as pool:
        assert calls == [1]
        assert pool.submit(int, "7").result(timeout=60) == 7


def test_read_only_places_fall_back_to_a_temporary_folder(monkeypatch, tmp_path):
    """Neither the package's folder nor numba's user folder writable (a read-only install):
    the cache goes to a temporary folder; with no writable folder at all the code still
    compiles, without a cache (numba alone raises "cannot cache function")."""
    import numba

    from hzdwalk.hzd import compiled_cache

    fallback = tmp_path / "fallback"
    monkeypatch.setattr(compiled_cache, "FALLBACK_FOLDER", fallback)
    monkeypatch.setattr(compiled_cache, "_writable", lambda folder: folder == fallback)
    monkeypatch.setattr(numba.config, "CACHE_DIR", "")
    compiled_cache._use_fallback_folder.cache_clear()
    compiled_cache._use_fallback_folder(tmp_path / "read-only")
    assert str(fallback) == numba.config.CACHE_DIR

    real_njit = numba.njit

    def no_locator(*args, **options):
        if options.get("cache"):
            raise RuntimeError("cannot cache function 'f': no locator available")
        return real_njit(*args, **options)

    monkeypatch.setattr(numba, "njit", no_locator)
    twice = compiled_cache.compiled(lambda v: 2.0 * v)
    assert twice(1.25) == 2.5
    compiled_cache._use_fallback_folder.cache_clear()


def test_the_first_compilation_is_announced_once():
    """A cache miss of the package's code calls the notice once per process (with the
    cache folder); other code and later compilations do not."""
    import numba
    from numba.core import event

    from hzdwalk.hzd.compiled_cache import _FirstCompilation

    told: list[str] = []
    listener = _FirstCompilation(told.append)
    event.register("numba:compile", listener)
    try:

        def other(v):
            return v + 1.0

        numba.njit(other)(1.0)  # not the package's: no notice
        assert told == []

        def ours(v):
            return v + 2.0

        def ours_too(v):
            return v + 3.0

        ours.__module__ = ours_too.__module__ = "hzdwalk.probe"
        numba.njit(ours)(1.0)
        numba.njit(ours_too)(1.0)
        assert len(told) == 1 and told[0]
    finally:
        event.unregister("numba:compile", listener)


def test_a_generated_program_build_is_announced_once(monkeypatch):
    """The first build of code in a process is said once, whether numba compiles or the
    generated programs' compiler runs (a new machine's silent seconds)."""
    from hzdwalk.hzd import compiled_cache

    told: list[str] = []
    monkeypatch.setattr(compiled_cache, "_ANNOUNCED", [])
    monkeypatch.setattr(compiled_cache.event, "register", lambda *args: None)
    compiled_cache.announce_compilation(told.append)
    compiled_cache.announce_build("/cache/orbits")
    compiled_cache.announce_build("/cache/orbits")
    assert told == ["/cache/orbits"]
