"""The ``biped`` command line: exit codes and error messages."""

from __future__ import annotations

import json
import shlex
import subprocess
import sys

import pytest
from gait_checks import assert_gaits_verified

from hzdwalk.biped.cli import main
from hzdwalk.robot.consistency_check import check_consistency


def test_info_json(capsys):
    assert main(["info", "bauer2015", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["actuated_joints"] == ["hip_1", "hip_2"]
    assert abs(summary["total_mass"] - 80.0) < 1e-9
    assert summary["consistency"]["energy_drift"] < 1e-6


def test_bad_robot_exit_code_2_without_traceback(tmp_path):
    bad = tmp_path / "broken.urdf"
    bad.write_text("this is not xml")
    result = subprocess.run(
        [sys.executable, "-m", "hzdwalk.biped", "info", str(bad)], capture_output=True, text=True
    )
    assert result.returncode == 2
    assert result.stderr.startswith("biped: error:") and "broken.urdf" in result.stderr
    assert "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_non_planar_example_robot_data_exit_2(capsys):
    assert main(["info", "ur5"]) == 2
    err = capsys.readouterr().err
    assert "not a planar x-z point-foot biped" in err and "shoulder_pan_joint" in err, err


def test_consistency_report(biped):
    report = check_consistency(biped, duration=0.5, seed=4)
    assert report.success(1e-6), report
    assert report.min_mass_eigenvalue > 0.1


def test_demo_writes_summary(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path)]) == 0
    assert assert_gaits_verified(tmp_path / "gaits", simulated=True) == 20
    data = json.loads((tmp_path / "robot.json").read_text())
    assert data["consistency"]["success"] is True


def test_version_help_and_one_line_argument_errors(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--version"])
    assert exit_info.value.code == 0
    assert capsys.readouterr().out.startswith("biped (hzdwalk) ")
    assert main([]) == 0  # no command: the help, not an error
    assert "COMMAND" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exit_info:
        main(["optimize", "--speed", "fast"])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("biped: error: argument --speed"), err
    assert "'fast'" in err[0] and "--help" in err[0]


def test_every_subcommand_has_a_description_and_examples_that_parse(capsys):
    from hzdwalk.biped.cli import GUIDE, build_parser

    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices  # type: ignore[union-attr]
    assert set(commands) == set(GUIDE), "a guide entry per subcommand"
    for name in commands:
        with pytest.raises(SystemExit):
            main([name, "--help"])
        text = capsys.readouterr().out
        assert "examples:\n  biped " + name in text, name
        assert GUIDE[name][0].split()[0] in text, name
        for example in GUIDE[name][1]:
            args = parser.parse_args(shlex.split(example)[1:])  # exits 2 if it does not parse
            assert args.command == name, example


def test_choices_are_listed_and_defaults_the_user_did_not_choose_are_printed(capsys):
    with pytest.raises(SystemExit):
        main(["optimize", "--help"])
    assert "lin-ll, nlin-ll" in capsys.readouterr().out
    assert main(["optimize", "--topology", "spring", "--speed", "1"]) == 2
    assert "invalid topology = 'spring'" in capsys.readouterr().err
    assert main(["optimize", "--topology", "lin-kn", "--speed", "1"]) == 2
    err = capsys.readouterr().err
    assert "lacks ['knee']" in err and "lin-ll" in err and len(err.splitlines()) == 1, err


def test_run_flags_and_config_keys_are_one_set():
    """Every run-config key is a flag of `springs` (or set in the TOML only, listed), and
    every run flag is a config key or an optimizer option: nothing restated by hand."""
    from dataclasses import fields

    from hzdwalk.biped.cli import build_parser
    from hzdwalk.biped.run_options import CONFIG_ONLY, FLAG_KEYS
    from hzdwalk.optim.gait_optimizer import OptimizerOptions
    from hzdwalk.optim.run_config import CONFIG_KEYS

    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices  # type: ignore[union-attr]
    springs = {a.dest for a in commands["springs"]._actions}
    keys = set(CONFIG_KEYS)
    assert set(FLAG_KEYS) | set(CONFIG_ONLY) == keys
    assert set(FLAG_KEYS) - {"speed"} <= springs, set(FLAG_KEYS) - springs  # speed: optimize
    optimizer = {f.name for f in fields(OptimizerOptions)}
    cli_only = {"help", "config", "check", "no_verify", "beta", "resume"}
    assert springs - keys - optimizer - cli_only == set()
    for name in ("optimize", "table3", "study"):
        flags = {a.dest for a in commands[name]._actions}
        assert {"robot", "mu0", "c_stat", "damping", "n_theta"} <= flags, name
