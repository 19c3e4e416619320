"""The first build's notice (hzd.compiled_cache) and the run's compile-once step."""

from __future__ import annotations


def test_prepared_code_covers_every_inner_solve(monkeypatch):
    """After the parent's preparation a generated program is built once: solving inner
    tasks of another robot and coupling, then solving them again, generates no program the
    second time (counted in this process: other test processes share the cache folder)."""
    from hzdwalk.hzd import generated_orbit
    from hzdwalk.optim.compiled_code import prepare_compiled_code
    from hzdwalk.optim.inner_solve import InnerTask, solve_inner
    from hzdwalk.optim.run_settings import RunSettings

    prepare_compiled_code()
    tasks = (
        InnerTask(RunSettings(robot="rabbit5", n_theta=101), "none", (), 0.8),
        InnerTask(RunSettings(n_theta=101), "2nlin-tl", (-2.8, 60.0, 1800.0, 1.0, 1.0), 1.2),
    )
    assert all(solve_inner(task).key for task in tasks)
    generated = []
    build = generated_orbit._Builder.build
    monkeypatch.setattr(
        generated_orbit._Builder, "build", lambda self: generated.append(self.wrt) or build(self)
    )
    assert all(solve_inner(task).key for task in tasks)
    assert generated == [], f"generated again: {generated}"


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


def test_a_generated_program_build_is_announced_once(monkeypatch):
    """The first build of code in a process is said once (a new machine's silent
    seconds), to the notice registered last."""
    from hzdwalk.hzd import compiled_cache

    told: list[str] = []
    monkeypatch.setattr(compiled_cache, "_ANNOUNCED", [])
    compiled_cache.announce_compilation(lambda folder: told.append("first " + folder))
    compiled_cache.announce_compilation(told.append)
    compiled_cache.announce_build("/cache/orbits")
    compiled_cache.announce_build("/cache/orbits")
    assert told == ["/cache/orbits"]
