"""Pattern search, spring optimization, checkpoint/resume, executors and run configs."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
from numpy.testing import assert_allclose

from hzdwalk.biped.cli import main
from hzdwalk.optim.checkpoint import Checkpoint
from hzdwalk.optim.exceptions import CheckpointError, ConfigError
from hzdwalk.optim.executors import make_executor
from hzdwalk.optim.gait_optimizer import OptimizerOptions
from hzdwalk.optim.inner_solve import InnerResult
from hzdwalk.optim.pattern_search import pattern_search
from hzdwalk.optim.run_config import config_from_mapping, load_config
from hzdwalk.optim.run_settings import RunSettings
from hzdwalk.optim.spring_optimizer import (
    SpeedGrid,
    StagedScreening,
    mean_cost,
    optimize_springs,
    search_grid_settings,
)
from hzdwalk.optim.spring_topologies import TOPOLOGIES, embed, get_topology
from hzdwalk.optim.table3 import nested_start

FAST = RunSettings(n_theta=101, optimizer=OptimizerOptions(max_iterations=80))
SPEEDS = (0.8, 1.2)


class _FakeGrid(SpeedGrid):
    """A speed grid whose solves are synthetic: a solve keeps its start's motion and c_T
    (a gait is known by its theta_minus, which holds its c_T)."""

    def __init__(self, speeds):
        super().__init__(get_topology("lin-ll"), FAST, speeds)
        self.tasks = []

    def run(self, tasks):
        self.tasks.append(list(tasks))
        return {t.key: _fake_result(t.key, t.speed, t.warm_start[1]) for t in tasks}


def _fake_result(key, speed, cost):
    return InnerResult(key, True, speed, (900.0,), cost, ((0.0,),), cost, -cost, {}, "", 0.0)


def test_speed_continuation_starts_only_from_gaits_the_last_round_changed():
    speeds = (0.4, 0.6, 0.8, 1.0, 1.2)
    grid = _FakeGrid(speeds)
    # the 0.4 m/s gait's motion is the better one: it carries over one speed per round
    first = {v: _fake_result(f"k{v}", v, 0.5 if v == 0.4 else 1.0) for v in speeds}
    continued = grid.continue_over_speeds(np.array([900.0]), first)
    assert_allclose([continued[v].cost_of_transport for v in speeds], [0.5] * 5)
    # round 0 from every speed (8 solves), then only from the speed changed before; the
    # solves skipped would repeat earlier ones (same beta, speed and start)
    assert [len(r) for r in grid.tasks] == [8, 2, 2, 2]  # at most len(speeds) - 1 rounds
    origins = [{t.origin.split(":")[1] for t in r} for r in grid.tasks]
    assert origins[1:] == [{"0.6"}, {"0.8"}, {"1"}]


def test_global_search_solves_on_the_search_grid_apart_from_the_others():
    settings = RunSettings()  # 401 samples, the optimizer's search on 101
    coarse = search_grid_settings(settings)
    assert (coarse.n_theta, settings.n_theta) == (101, 401)
    assert coarse.with_values(n_theta=401) == settings  # nothing else changed
    assert search_grid_settings(FAST) == FAST  # already on the search grid
    no_search = replace(settings, optimizer=replace(settings.optimizer, search_n_theta=0))
    assert search_grid_settings(no_search) == no_search
    grid = _FakeGrid((0.8, 1.2))
    grid.origin = "coarse"
    start = {v: _fake_result(f"k{v}", v, 1.0) for v in (0.8, 1.2)}
    grid.solve([np.array([900.0])], start)
    assert [t.key.rsplit("|", 1)[1] for t in grid.tasks[0]] == ["coarse", "coarse"]
    grid.continue_over_speeds(np.array([900.0]), start)
    assert {t.key.rsplit("|", 1)[1] for t in grid.tasks[1]} == {"coarse/r0:0.8", "coarse/r0:1.2"}


def test_pattern_search_finds_known_minimum():
    target = np.array([0.3, -1.4, 2.0])

    def f(points):
        return [float(np.sum((p - target) ** 2 * [1.0, 3.0, 0.5])) for p in points]

    result = pattern_search(f, np.zeros(3), [-2, -2, -2], [3, 3, 3], mesh=0.25, tol_mesh=1e-6)
    assert result.success
    assert_allclose(result.x, target, atol=2e-5)
    assert result.value < 1e-9


def test_pattern_search_respects_bounds_and_tolerance():
    def f(points):
        return [float((p[0] - 5.0) ** 2) for p in points]  # minimum outside the box

    result = pattern_search(f, np.array([0.5]), [0.0], [1.0], tol_mesh=1e-4)
    assert 0.999 <= result.x[0] <= 1.0 and result.mesh < 1e-4
    with pytest.raises(ConfigError, match="tol_mesh"):
        pattern_search(f, np.array([0.5]), [0.0], [1.0], tol_mesh=0.0)


def test_topologies_of_table3():
    assert len(TOPOLOGIES) == 11
    beta = np.array([800, 1.0, 0.7, 15, 3e4, 11, 2])
    couplings = get_topology("2nlin-ll+tl").couplings(beta, "printed")
    assert [c.kind for c in couplings] == ["leg_leg", "trunk_leg"]
    assert couplings[1].spring.k_minus == 3e4 and couplings[1].spring.nu_plus == 11
    swapped = get_topology("2nlin-ll+tl").couplings(beta)  # the default reading
    assert swapped[1].spring.k_plus == 3e4 and swapped[1].spring.nu_minus == 11
    with pytest.raises(ConfigError, match="did you mean 'lin-ll'"):
        get_topology("lin_ll")
    with pytest.raises(ConfigError, match="k_ll"):
        get_topology("lin-ll").validate(np.array([-5.0]))


def test_nested_rows_start_at_the_smaller_rows_optimum():
    nlin = embed(get_topology("lin-ll"), {"k_ll": 900.0}, get_topology("nlin-ll"))
    assert_allclose(nlin, [900.0, 1.0], rtol=0, atol=0)
    both = embed(get_topology("lin-ll"), {"k_ll": 900.0}, get_topology("2lin-ll+tl"))
    assert_allclose(both, [900.0, 0.2, 0.0, 0.0], rtol=0, atol=0)  # no trunk-leg torque
    one_sided = {"phi0_tl": 0.3, "k_tl_plus": 50.0, "k_tl_minus": 900.0}
    assert embed(get_topology("2lin-tl"), one_sided, get_topology("nlin-tl")) is None
    curved = {"k_ll": 900.0, "nu_ll": 0.9}
    assert embed(get_topology("nlin-ll"), curved, get_topology("lin-ll")) is None
    straight = {"k_ll": 900.0, "nu_ll": 1.0}
    assert_allclose(embed(get_topology("nlin-ll"), straight, get_topology("lin-ll")), [900.0])
    finished = {
        "none": {"success": True, "mean_cost_of_transport": 0.12, "beta": {}},
        "lin-tl": {
            "success": True,
            "mean_cost_of_transport": 0.105,
            "beta": {"phi0_tl": 0.2, "k_tl": 140.0},
        },
        "nlin-tl": {
            "success": True,
            "mean_cost_of_transport": 0.104,
            "beta": {"phi0_tl": 0.25, "k_tl": 170.0, "nu_tl": 1.2},
        },
        "2lin-tl": {
            "success": False,
            "mean_cost_of_transport": 0.07,
            "beta": {"phi0_tl": 0.7, "k_tl_plus": 60.0, "k_tl_minus": 1800.0},
        },
    }
    parent, beta = nested_start("2nlin-tl", finished)
    assert parent == "nlin-tl"  # the best verified row it contains (2lin-tl failed)
    assert beta == {
        "phi0_tl": 0.25,
        "k_tl_plus": 170.0,
        "k_tl_minus": 170.0,
        "nu_tl_plus": 1.2,
        "nu_tl_minus": 1.2,
    }
    assert nested_start("lin-ll", finished) == (None, {})  # no springs: generic start


@pytest.fixture(scope="module")
def uninterrupted():
    return optimize_springs(
        get_topology("lin-ll"),
        FAST,
        SPEEDS,
        np.array([600.0]),
        tol_mesh=0.03,
        mesh=0.1,
        search="pattern",
    )


def test_spring_search_improves_and_verifies(uninterrupted):
    r = uninterrupted
    assert r.success, r.message
    assert all(g.success for g in r.gaits.values())
    start = r.history[0][1]
    assert r.mean_cost_of_transport <= start
    assert_allclose(
        r.mean_cost_of_transport, np.mean([g.cost_of_transport for g in r.gaits.values()])
    )
    # a local optimum at the final resolution: the neighbours one TolMesh away (in the
    # search's box-scaled units), solved as the search solves its polls, are no better
    topology = get_topology("lin-ll")
    step = 0.03 * (topology.upper - topology.lower)
    beta = np.array([r.beta["k_ll"]])
    grid = SpeedGrid(topology, FAST, SPEEDS)
    for neighbour in grid.solve([beta - step, beta + step], r.gaits):
        assert mean_cost(neighbour) >= r.mean_cost_of_transport - 1e-9, (
            f"a neighbour of k_ll = {beta[0]:.1f} is better: {mean_cost(neighbour):.6f} < "
            f"{r.mean_cost_of_transport:.6f}"
        )


def test_resume_redoes_no_finished_solve(tmp_path, uninterrupted):
    path = tmp_path / "run.checkpoint.jsonl"
    identity = {"case": "resume-test"}
    calls = {"n": 0}

    def stop_after_five(_line):
        calls["n"] += 1
        if calls["n"] == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        optimize_springs(
            get_topology("lin-ll"),
            FAST,
            SPEEDS,
            np.array([600.0]),
            tol_mesh=0.03,
            mesh=0.1,
            checkpoint=Checkpoint(path, identity),
            progress=stop_after_five,
            search="pattern",
        )
    lines = path.read_text().splitlines()
    assert len(lines) == 1 + 5  # identity + five finished solves, written through
    with open(path, "a") as handle:
        handle.write('{"key": "half a line')  # a kill in the middle of a write
    with pytest.raises(CheckpointError, match="pass --resume"):
        Checkpoint(path, identity)
    resumed_checkpoint = Checkpoint(path, identity, resume=True)
    assert resumed_checkpoint.loaded == 5
    resumed = optimize_springs(
        get_topology("lin-ll"),
        FAST,
        SPEEDS,
        np.array([600.0]),
        tol_mesh=0.03,
        mesh=0.1,
        checkpoint=resumed_checkpoint,
        search="pattern",
    )
    assert resumed.resumed_solves == 5
    assert resumed.inner_solves + 5 == uninterrupted.inner_solves
    assert resumed.beta == uninterrupted.beta
    assert_allclose(
        resumed.mean_cost_of_transport, uninterrupted.mean_cost_of_transport, rtol=1e-12
    )
    again = Checkpoint(path, identity, resume=True)  # the cut line was removed, not glued on
    assert again.loaded == uninterrupted.inner_solves
    assert all(json.loads(line) for line in path.read_text().splitlines())
    with pytest.raises(CheckpointError, match=r"settings differ: case: .*; tol_mesh: "):
        Checkpoint(path, {"case": "other", "tol_mesh": 1e-3}, resume=True)
    looser = Checkpoint(
        path, {**identity, "tol_mesh": 1e-3}, resume=True, may_differ=("tol_mesh",)
    )
    assert looser.loaded == uninterrupted.inner_solves  # a stopping criterion changes no solve


def test_speed_continuation_keeps_the_better_gait_and_resumes(tmp_path):
    topology, beta = get_topology("lin-ll"), np.array([900.0])
    speeds = (0.8, 1.0, 1.2)
    path = tmp_path / "continuation.jsonl"
    grid = SpeedGrid(topology, FAST, speeds, checkpoint=Checkpoint(path, {}))
    first = grid.first_gaits(beta)
    continued = grid.continue_over_speeds(beta, first)
    for v in speeds:
        assert continued[v].success
        assert continued[v].cost_of_transport <= first[v].cost_of_transport  # never worse
        if continued[v] is not first[v]:  # taken from a neighbour's start: a distinct solve
            assert continued[v].key != first[v].key and "|r" in continued[v].key
    solved = grid.solved
    assert solved >= 3 + 4  # the three speeds, then at least one round of four neighbours
    again = SpeedGrid(topology, FAST, speeds, checkpoint=Checkpoint(path, {}, resume=True))
    replay = again.continue_over_speeds(beta, again.first_gaits(beta))
    assert again.solved == 0 and again.resumed == solved
    assert {v: r.key for v, r in replay.items()} == {v: r.key for v, r in continued.items()}


def test_dask_cluster_and_process_pool_agree():
    distributed = pytest.importorskip("distributed")
    topology = get_topology("lin-ll")
    betas = [np.array([500.0]), np.array([900.0])]
    with make_executor(workers=2) as pool:
        local = SpeedGrid(topology, FAST, SPEEDS, pool).solve(betas, None)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        make_executor(scheduler=cluster.scheduler_address) as client,
    ):
        remote = SpeedGrid(topology, FAST, SPEEDS, client).solve(betas, None)
    for a, b in zip(local, remote, strict=True):
        for v in SPEEDS:
            assert a[v].success == b[v].success
            assert a[v].cost_of_transport == b[v].cost_of_transport
            assert a[v].alpha == b[v].alpha


def test_unreachable_scheduler_fails_fast():
    with (
        pytest.raises(ConfigError, match="no Dask scheduler"),
        make_executor(scheduler="tcp://127.0.0.1:9", timeout=1.0),
    ):
        pass


def test_config_validation(tmp_path):
    with pytest.raises(ConfigError, match="did you mean 'speeds'"):
        config_from_mapping({"speds": [1.0]})
    with pytest.raises(ConfigError, match=r"\(0, 5\)"):
        config_from_mapping({"speeds": [0.5, 6.0]})
    with pytest.raises(ConfigError, match="at least one"):
        config_from_mapping({"speeds": []})
    with pytest.raises(ConfigError, match="k_ll"):
        config_from_mapping({"topology": "lin-ll", "beta": {"k_ll": -10.0}})
    with pytest.raises(ConfigError, match="tol_mesh"):
        config_from_mapping({"tol_mesh": 0.0})
    with pytest.raises(ConfigError, match=r"optimizer\.ftoll"):
        config_from_mapping({"optimizer": {"ftoll": 1e-6}})
    bad = tmp_path / "bad.toml"
    bad.write_text("speeds = [1.0,\n")
    with pytest.raises(ConfigError, match="malformed TOML"):
        load_config(bad)
    good = tmp_path / "good.toml"
    good.write_text(
        'topology = "lin-ll"\nspeeds = [1.0]\nout = "res"\n[beta]\nk_ll = 800.0\n'
        "[optimizer]\nmax_iterations = 50\n"
    )
    config = load_config(good)
    assert config.beta_vector().tolist() == [800.0] and config.optimizer.max_iterations == 50
    assert config.out == str(tmp_path / "res")


@pytest.mark.parametrize(
    "argv,message",
    [
        (["springs", "--topology", "nope"], "topology"),
        (["springs", "--topology", "lin-ll", "--speeds", "7"], "speed"),
        (["optimize", "--speed", "-1"], "speed"),
        (["springs", "--topology", "lin-ll", "--beta", "k_ll=-3"], "k_ll"),
        (["springs", "--tol-mesh", "-1"], "tol_mesh"),
        (["springs", "--min-decrease", "nan"], "min_decrease"),
    ],
)
def test_cli_bad_configs_exit_2(argv, message, capsys, tmp_path):
    try:
        code = main([*argv, "--out", str(tmp_path / "o")])
    except SystemExit as exit_info:  # an argument error (argparse's exit, one line)
        code = exit_info.code
    assert code == 2
    err = capsys.readouterr().err
    assert err.startswith("biped: error:") and message in err


def test_cli_optimize_writes_verified_gait(tmp_path, capsys):
    out = tmp_path / "gait.json"
    assert main(["optimize", "--speed", "1.0", "--out", str(out), "--n-theta", "201"]) == 0
    data = json.loads(out.read_text())
    assert data["checks"]["reevaluation"]["feasible"] is True
    assert data["checks"]["simulation"]["success"] is True
    assert data["checks"]["simulation"]["relative_error_step_time"] < 1e-3
    assert abs(data["metrics"]["speed"] - 1.0) < 1e-6


def test_table3_rows_wait_for_the_rows_they_contain():
    from hzdwalk.optim.table3 import contained_rows

    assert contained_rows("none") == contained_rows("lin-ll") == contained_rows("lin-tl") == []
    assert contained_rows("nlin-ll") == ["lin-ll"]
    assert set(contained_rows("lin-ll+tl")) >= {"lin-ll", "lin-tl"}
    others = set(TOPOLOGIES) - {"none", "2nlin-ll+tl"}
    assert set(contained_rows("2nlin-ll+tl")) == others
    # every row nested_start could start a row from is among the rows it waits for:
    # the smaller rows whose parameters embed (at their generic start)
    for name in TOPOLOGIES:
        for other in contained_rows(name):
            assert list(TOPOLOGIES).index(other) < list(TOPOLOGIES).index(name)


def test_concurrent_table3_rows_start_from_the_rows_they_contain(tmp_path):
    from hzdwalk.optim.table3 import reproduce_table3

    base = config_from_mapping(
        {
            "speeds": list(SPEEDS),
            "n_theta": 101,
            "tol_mesh": 0.05,
            "mesh": 0.1,
            "search": "pattern",
            "speed_continuation": False,
            "workers": 2,
        }
    )
    run = reproduce_table3(base, tmp_path, ["nlin-ll", "lin-ll"], no_verify=True)
    assert run.success, {n: r.get("message") for n, r in run.results.items()}
    # nlin-ll waited for lin-ll and started at its optimum (nu_ll = 1)
    assert run.results["lin-ll"]["started_from"] is None
    assert run.results["nlin-ll"]["started_from"] == "lin-ll"
    k_ll = run.results["lin-ll"]["beta"]["k_ll"]
    start = json.loads((tmp_path / "nlin-ll" / "springs_nlin-ll.json").read_text())
    assert start["settings"]["beta0"] == [k_ll, 1.0]
    assert [r["topology"] for r in run.rows] == ["lin-ll", "nlin-ll"]
    assert (tmp_path / "table3.md").is_file()


def test_combined_starts_take_each_coupling_from_the_row_that_has_it():
    from hzdwalk.optim.table3 import combined_starts

    finished = {
        "lin-ll": {"success": True, "mean_cost_of_transport": 0.051, "beta": {"k_ll": 900.0}},
        "2lin-tl": {
            "success": True,
            "mean_cost_of_transport": 0.074,
            "beta": {"phi0_tl": 0.8, "k_tl_plus": 5.0, "k_tl_minus": 1900.0},
        },
        "lin-tl": {
            "success": False,  # not verified: not combined
            "mean_cost_of_transport": 0.1,
            "beta": {"phi0_tl": 0.2, "k_tl": 150.0},
        },
    }
    assert combined_starts("2lin-ll+tl", finished) == [[900.0, 0.8, 5.0, 1900.0]]
    # a row with one coupling has nothing to combine; lin-ll+tl cannot hold 2lin-tl's stop
    assert combined_starts("nlin-ll", finished) == []
    assert combined_starts("lin-ll+tl", finished) == []


def _weighted_bowl():
    """A convex quadratic in 4 parameters: its minimum, the batch objective and its slope."""
    weights = np.array([1.0, 3.0, 0.5, 2.0])
    target = np.array([0.3, -1.4, 2.0, 0.7])

    def f(points):
        return [float(np.sum((p - target) ** 2 * weights)) for p in points]

    def slope(x):
        return 2.0 * weights * (x - target)

    return target, f, slope


def test_ordered_poll_moves_like_the_complete_poll_for_fewer_points():
    """With the exact slope the poll is evaluated steepest-first in batches: on a convex
    quadratic it reaches the same minimum as the complete poll with fewer evaluations,
    and a wrong slope only reorders the poll (the minimum is still found)."""
    target, f, slope = _weighted_bowl()
    box = ([-2.0] * 4, [3.0] * 4)
    complete = pattern_search(f, np.zeros(4), *box, mesh=0.25, tol_mesh=1e-6)
    ordered = pattern_search(f, np.zeros(4), *box, mesh=0.25, tol_mesh=1e-6, slope=slope)
    wrong = pattern_search(f, np.zeros(4), *box, tol_mesh=1e-6, slope=lambda x: -slope(x))
    for result in (complete, ordered, wrong):
        assert result.success
        assert_allclose(result.x, target, atol=2e-5)
    assert ordered.evaluations < 0.6 * complete.evaluations, (
        ordered.evaluations,
        complete.evaluations,
    )
    with pytest.raises(ConfigError, match="batch"):
        pattern_search(f, np.zeros(4), *box, slope=slope, batch=0)


def test_sufficient_decrease_ends_the_noise_chase():
    """On a bowl with a drift like the warm-started inner solves' (each new point 1e-7
    lower than the one before), the paper's rule keeps moving at a small mesh until the
    poll limit; a sufficient decrease above the drift halves the mesh and converges."""
    count = [0]

    def f(points):
        out = []
        for p in points:
            count[0] += 1
            out.append(float(np.sum((p - 0.3) ** 2)) - 1e-7 * count[0])
        return out

    box = ([0.0, 0.0], [1.0, 1.0])
    chase = pattern_search(f, np.array([0.8, 0.1]), *box, tol_mesh=1e-6, max_iterations=300)
    count[0] = 0
    kept = pattern_search(
        f, np.array([0.8, 0.1]), *box, tol_mesh=1e-6, max_iterations=300, min_decrease=1e-6
    )
    assert not chase.success and chase.iterations == 300
    assert kept.success and kept.iterations < 100, kept.iterations
    assert_allclose(kept.x, [0.3, 0.3], atol=2e-3)
    with pytest.raises(ConfigError, match="min_decrease"):
        pattern_search(f, np.array([0.5, 0.5]), *box, min_decrease=-1.0)


def test_poll_points_the_slope_rules_out_are_skipped_on_small_meshes():
    """With ``prune_mesh`` the small meshes' poll points that the exact slope predicts no
    decrease above ``min_decrease`` for are not evaluated: on a convex quadratic the search
    ends at the same point as without, within the decrease threshold of the minimum, for
    fewer evaluations; the message counts the points skipped."""
    target, f, slope = _weighted_bowl()
    box, start = ([-2.0] * 4, [3.0] * 4), np.zeros(4)
    options = {"mesh": 0.25, "tol_mesh": 1e-6, "slope": slope, "min_decrease": 1e-6}
    ordered = pattern_search(f, start, *box, **options)
    pruned = pattern_search(f, start, *box, prune_mesh=1 / 64, **options)
    assert pruned.success and "poll points skipped by the slope" in pruned.message
    assert f([pruned.x])[0] <= f([ordered.x])[0] + 1e-6
    assert_allclose(pruned.x, target, atol=2e-3)
    assert pruned.evaluations < 0.7 * ordered.evaluations, (
        pruned.evaluations,
        ordered.evaluations,
    )
    # without a slope nothing is skipped
    blind = pattern_search(f, start, *box, mesh=0.25, tol_mesh=1e-6, prune_mesh=1 / 64)
    assert "skipped" not in blind.message


def test_larger_meshes_poll_the_descent_half_space_with_prune_ascent():
    """With ``prune_ascent`` the poll points above ``prune_mesh`` that the slope predicts an
    increase for are skipped: on a convex quadratic the same minimum for fewer evaluations;
    a coordinate whose slope is zero at the center is still polled both ways."""
    target, f, slope = _weighted_bowl()
    box, start = ([-2.0] * 4, [3.0] * 4), np.zeros(4)
    options = {"mesh": 0.25, "tol_mesh": 1e-6, "slope": slope, "min_decrease": 1e-6}
    small = pattern_search(f, start, *box, prune_mesh=1 / 64, **options)
    half = pattern_search(f, start, *box, prune_mesh=1 / 64, prune_ascent=True, **options)
    assert half.success and f([half.x])[0] <= f([small.x])[0] + 1e-6
    assert_allclose(half.x, target, atol=2e-3)
    assert half.evaluations < 0.9 * small.evaluations, (half.evaluations, small.evaluations)

    def two_wells(points):  # flat in x1 at x1 = 0, minima at x1 = -0.5 and +0.5
        return [float((p[0] - 0.3) ** 2 + (p[1] ** 2 - 0.25) ** 2) for p in points]

    def two_wells_slope(x):
        return np.array([2.0 * (x[0] - 0.3), 4.0 * x[1] * (x[1] ** 2 - 0.25)])

    wells = pattern_search(
        two_wells, np.zeros(2), [-1.0, -1.0], [1.0, 1.0], mesh=0.25, tol_mesh=1e-6,
        slope=two_wells_slope, min_decrease=1e-9, prune_ascent=True,
    )  # fmt: skip
    assert_allclose(np.abs(wells.x), [0.3, 0.5], atol=1e-3)


class _BetaGrid(SpeedGrid):
    """Synthetic solves whose c_T is beta[0] times the speed; records its tasks."""

    def __init__(self, speeds):
        super().__init__(get_topology("lin-ll"), FAST, speeds, origin="screen")
        self.tasks = []

    def run(self, tasks):
        self.tasks += list(tasks)
        return {t.key: _fake_result(t.key, t.speed, t.beta[0] * t.speed) for t in tasks}


def test_staged_screening_solves_the_best_quarter_at_every_speed():
    screening = (0.4, 1.0, 1.6, 2.2)
    staged = StagedScreening(_BetaGrid(screening[1::2]), _BetaGrid(screening[::2]))
    betas = [np.array([b]) for b in (5.0, 2.0, 7.0, 1.0, 8.0, 3.0, 6.0, 4.0)]
    gaits = staged(betas, None)
    means = [mean_cost(g) for g in gaits]
    assert_allclose([means[3], means[1]], [1.0 * 1.3, 2.0 * 1.3])  # the best two of eight
    assert all(np.isinf(m) for i, m in enumerate(means) if i not in (1, 3))
    assert all(set(g) == set(screening) for g in gaits)
    assert len(staged.first.tasks) == 16 and len(staged.rest.tasks) == 4
    assert {t.beta for t in staged.rest.tasks} == {(1.0,), (2.0,)}
    like = StagedScreening.on(_BetaGrid(screening), screening)
    assert (like.first.speeds, like.rest.speeds) == ((1.0, 2.2), (0.4, 1.6))
    assert like.first.origin == like.rest.origin == "screen"
    single = StagedScreening.on(_BetaGrid((1.0,)), (1.0,))
    assert (single.first.speeds, single.rest.speeds) == ((1.0,), ())
    assert np.isfinite([mean_cost(g) for g in single(betas, None)]).all()  # all ranked
