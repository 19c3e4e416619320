"""Topologies of any coupling kinds (LAW-TAG[+TAG...]), scaled to the robot."""

from __future__ import annotations

import numpy as np
import pytest

from hzdwalk.optim.exceptions import ConfigError
from hzdwalk.optim.spring_topologies import (
    TOPOLOGIES,
    get_topology,
    robot_rows,
    robot_topology,
    stiffness_scale,
    topology_from_name,
)
from hzdwalk.optim.table3 import contained_rows


def test_the_papers_rows_regenerate_from_their_names():
    """Each of Table 3's rows built from its name alone has the paper row's parameters,
    bounds and starts (so bauer2015's runs are unchanged)."""
    for name, row in TOPOLOGIES.items():
        if name == "none":
            continue
        built = topology_from_name(name)
        assert built.parameters == row.parameters, name
        for attribute in ("lower", "upper"):
            np.testing.assert_array_equal(getattr(built, attribute), getattr(row, attribute))
        np.testing.assert_array_equal(built.start(), row.start())
    assert robot_rows(("leg_leg", "trunk_leg")) == list(TOPOLOGIES)


def test_kneed_topologies_and_their_springs():
    t = get_topology("2nlin-kn+ss", scale=0.359)
    assert t.parameters == ("phi0_kn", "k_kn_plus", "k_kn_minus", "nu_kn_plus", "nu_kn_minus",
                            "k_ss", "nu_ss")  # fmt: skip
    assert t.kinds == ("knee", "shank_shank") and t.label == "2nlin. kn + sh_sh"
    np.testing.assert_allclose(t.upper[[1, 2, 5]], [1795.0, 17950.0, 1795.0])
    knee, shanks = t.couplings(np.array([-0.3, 10.0, 20.0, 1.5, 2.0, 30.0, 1.2]))
    assert (knee.kind, knee.spring.k_plus, knee.spring.k_minus) == ("knee", 10.0, 20.0)
    assert (knee.spring.nu_plus, knee.spring.nu_minus, knee.spring.rest_angle) == (1.5, 2.0, -0.3)
    assert shanks.spring.rest_angle == 0.0 and shanks.spring.k_plus == shanks.spring.k_minus
    for bad in ("2lin-ll", "lin-xx", "lin-kn+kn", "cubic-kn", "lin-"):
        with pytest.raises(ConfigError):
            topology_from_name(bad)
    rows = robot_rows(("leg_leg", "trunk_leg", "knee", "trunk_shank", "shank_shank"))
    assert len(rows) == 21 and "2nlin-ts" in rows and "nlin-ss" in rows
    assert "lin-kn" in contained_rows("2nlin-kn", rows)


def test_a_robots_topology_is_scaled_and_must_use_its_couplings():
    assert stiffness_scale(80.0, 0.892) == 1.0
    rabbit = robot_topology("lin-ll", "rabbit5")
    assert rabbit.stiffness_scale == pytest.approx(32.0 * 0.8 / (80.0 * 0.892), abs=1e-3)
    assert robot_topology("lin-ll", "bauer2015") is TOPOLOGIES["lin-ll"]
    with pytest.raises(ConfigError, match="lacks"):
        robot_topology("lin-ts", "bauer2015")


def test_a_robots_table_has_no_paper_columns_and_writes_as_strict_json():
    """rabbit5's rows carry no paper values (None, not NaN: the summary is strict JSON),
    and its table shows beta in URDF angles, mean c_T and the saving against no spring."""
    import json

    from hzdwalk.optim.table3 import format_robot_table, table3_rows

    results = {
        "none": {"mean_cost_of_transport": 0.05, "beta": {}, "success": True, "wall_time": 1.0},
        "lin-kn": {
            "mean_cost_of_transport": 0.04,
            "beta": {"phi0_kn": -0.1, "k_kn": 72.5},
            "success": True,
            "wall_time": 30.0,
        },
    }
    rows = table3_rows(results, paper=False)
    json.dumps(rows, allow_nan=False)
    assert all(r["paper_mean_cost_of_transport"] is None for r in rows)
    table = format_robot_table(rows, "rabbit5", [0.5, 0.8])
    assert "| lin. kn | phi0_kn -0.1, k_kn 72.5 | 0.0400 | 20.0 % | 30 s |" in table, table
    paper_rows = table3_rows({"lin-ll": {**results["none"], "beta": {"k_ll": 900.0}}})
    assert paper_rows[0]["paper_mean_cost_of_transport"] == 0.0509


def test_a_description_defines_its_own_couplings_by_joint_weights(tmp_path):
    """rabbit5's TOML with two couplings of its own, written in the URDF's angles: 'bi'
    (hip + knee, mirrored onto leg 2: the built-in trunk-shank pair) and 'shanks' (one
    spring between the legs: the built-in shank-shank). Their topologies, springs and the
    cost of a gait equal the built-in kinds'; gait files keep their rows."""
    from hzdwalk.hzd import GaitEvaluator, ModelSettings, symmetric_gait
    from hzdwalk.hzd.gait_file import coupling_from_dict, coupling_to_dict
    from hzdwalk.robot import bundled_urdf_path, load_biped

    source = bundled_urdf_path("rabbit5")
    (tmp_path / "walker.urdf").write_text(source.read_text())
    toml = (
        source.with_suffix(".toml")
        .read_text()
        .replace(
            'couplings = ["leg_leg", "trunk_leg", "knee", "trunk_shank", "shank_shank"]',
            'couplings = ["leg_leg", "bi", "shanks"]\n'
            "[custom_couplings]\n"
            "bi = { weights = { hip_1 = 1.0, knee_1 = 1.0 } }\n"
            "shanks = { weights = { hip_1 = -1.0, knee_1 = -1.0, hip_2 = 1.0, knee_2 = 1.0 },"
            " between_legs = true }",
        )
    )
    (tmp_path / "walker.toml").write_text(toml)
    path = str(tmp_path / "walker.urdf")
    walker, rabbit = load_biped(path), load_biped("rabbit5")
    assert walker.description.custom_couplings == (
        ("bi", ((1.0, 1.0, 0.0, 0.0), (0.0, 0.0, 1.0, 1.0))),
        ("shanks", ((-1.0, -1.0, 1.0, 1.0),)),
    )
    rows = robot_rows(walker.description.couplings, walker.description.custom_couplings)
    assert rows == ["none", "lin-ll", "nlin-ll", "lin-bi", "nlin-bi", "2lin-bi", "2nlin-bi",
                    "lin-shanks", "nlin-shanks"]  # fmt: skip
    with pytest.raises(ConfigError, match="lacks"):
        robot_topology("lin-ts", path)
    gait = symmetric_gait(rabbit)
    for own, built_in, beta in (
        ("lin-bi", "lin-ts", [-0.2, 30.0]),
        ("nlin-shanks", "nlin-ss", [40.0, 1.3]),
    ):
        mine, theirs = robot_topology(own, path), robot_topology(built_in, "rabbit5")
        assert mine.parameters == tuple(p.replace(built_in[-2:], own.split("-")[1])
                                        for p in theirs.parameters)  # fmt: skip
        coupling = mine.couplings(np.array(beta))[0]
        assert coupling_from_dict(coupling_to_dict(coupling)) == coupling
        costs = [
            GaitEvaluator(biped, ModelSettings(couplings=t.couplings(np.array(beta))))
            .evaluate(gait).cost_of_transport
            for biped, t in ((walker, mine), (rabbit, theirs))
        ]  # fmt: skip
        np.testing.assert_allclose(costs[0], costs[1], rtol=1e-12)


def test_a_coupling_defined_only_in_the_toml_optimizes_replays_and_re_evaluates(tmp_path, capsys):
    """`biped optimize` with a coupling of the description's own (trunk to hip + knee),
    then `evaluate` and `replay` of the gait file (which stores the coupling's rows)."""
    import json

    from hzdwalk.biped.cli import main
    from hzdwalk.robot import bundled_urdf_path

    source = bundled_urdf_path("rabbit5")
    (tmp_path / "walker.urdf").write_text(source.read_text())
    toml = source.with_suffix(".toml").read_text()
    toml = toml.replace(
        'couplings = ["leg_leg", "trunk_leg", "knee", "trunk_shank", "shank_shank"]',
        'couplings = ["bi"]\n[custom_couplings]\nbi = { weights = { hip_1 = 1.0, knee_1 = 1.0 } }',
    )
    (tmp_path / "walker.toml").write_text(toml)
    gait = tmp_path / "g.json"
    argv = ["optimize", "--robot", str(tmp_path / "walker.urdf"), "--topology", "lin-bi",
            "--beta", "phi0_bi=-0.2", "--beta", "k_bi=20", "--speed", "0.8",
            "--out", str(gait)]  # fmt: skip
    assert main(argv) == 0, capsys.readouterr().err
    stored = json.loads(gait.read_text())["couplings"][0]
    assert stored["kind"] == "bi" and stored["weights"] == [[1, 1, 0, 0], [0, 0, 1, 1]]
    written = float(json.loads(gait.read_text())["metrics"]["cost_of_transport"])
    capsys.readouterr()
    assert main(["evaluate", str(gait), "--json"]) == 0
    again = json.loads(capsys.readouterr().out)["cost_of_transport"]
    assert abs(again - written) < 1e-12 * written
    assert main(["replay", str(gait), "--html", str(tmp_path / "g.html")]) == 0
    assert (tmp_path / "g.html").stat().st_size > 10_000
