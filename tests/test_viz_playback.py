"""Standalone meshcat HTML: robot geometry and gait animations, parsed back from the file."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from hzdwalk.biped.cli import main
from hzdwalk.hzd import GaitCase, ModelSettings, symmetric_gait
from hzdwalk.viz import orbit_playback, read_commands, read_meta, show_html


@pytest.fixture(scope="module")
def gait_case(biped):
    return GaitCase("bauer2015", biped, symmetric_gait(biped, 0.2, -0.1), ModelSettings(), 0.86)


def test_orbit_playback_has_geometry_and_timed_animation(tmp_path, gait_case):
    evaluation = gait_case.evaluate()
    path = orbit_playback(gait_case, evaluation, steps=3, html=tmp_path / "gait.html")
    meta = read_meta(path)
    total = 3 * evaluation.step_time
    assert meta["frames"] == int(np.floor(total * 30 + 0.5)) + 1
    assert_allclose(meta["duration"], total, atol=1 / 30)
    commands = read_commands(path)
    objects = [c for c in commands if c["type"] == "set_object"]
    kinds = {
        c["object"]["geometries"][0]["type"] for c in objects if c["object"].get("geometries")
    }
    assert {"BoxGeometry", "CylinderGeometry", "SphereGeometry"} <= kinds  # trunk, legs, feet
    assert any("ground" in c["path"] for c in objects)
    assert sum("traces" in c["path"] for c in objects) == 3  # hip and both feet
    animation = next(c for c in commands if c["type"] == "set_animation")
    clips = animation["animations"]
    # one clip per robot object, and the scene's shift that keeps the robot in view
    assert len(clips) == len(meta["objects"]) + 1 == 6
    follow = next(c for c in clips if c["path"] == "/meshcat")["clip"]["tracks"][0]["keys"]
    assert_allclose(follow[-1]["value"][0] - follow[0]["value"][0], -3 * evaluation.step_length,
                    rtol=0.15)  # fmt: skip
    for clip in clips:
        for track in clip["clip"]["tracks"]:
            assert len(track["keys"]) == meta["frames"]
    # the robot walks forward: the trunk's x advances by about three step lengths
    trunk = next(c for c in clips if "trunk" in c["path"])["clip"]["tracks"]
    positions = next(t for t in trunk if t["name"] == ".position")["keys"]
    advance = positions[-1]["value"][0] - positions[0]["value"][0]
    assert_allclose(advance, 3 * evaluation.step_length, rtol=0.15)


def test_show_example_robot_data_robot(tmp_path):
    path = show_html("solo12", tmp_path / "solo.html")
    commands = read_commands(path)
    meshes = [c for c in commands if c["type"] == "set_object" and "/robot/" in c["path"]]
    assert len(meshes) == len(read_meta(path)["objects"]) > 10
    assert any(c["type"] == "set_object" and "ground" in c["path"] for c in commands)


def test_cli_replay_and_show(tmp_path, gait_case, capsys):
    gait = gait_case.save(tmp_path / "gait.json")
    assert main(["replay", str(gait), "--steps", "2", "--html", str(tmp_path / "a.html")]) == 0
    assert read_meta(tmp_path / "a.html")["steps"] == 2
    assert (
        main(
            [
                "replay",
                str(gait),
                "--steps",
                "2",
                "--from-simulation",
                "--html",
                str(tmp_path / "b.html"),
            ]
        )
        == 0
    )
    assert read_meta(tmp_path / "b.html")["source"] == "full-order simulation"
    assert main(["show", "double_pendulum", "--html", str(tmp_path / "d.html")]) == 0
    assert "not usable for gaits" in capsys.readouterr().out


def test_playback_is_captioned_and_traces_have_contrast(tmp_path, gait_case):
    evaluation = gait_case.evaluate()
    path = orbit_playback(gait_case, evaluation, steps=2, html=tmp_path / "g.html", name="g.json")
    meta = read_meta(path)
    text = path.read_text()
    assert '<div id="hzdwalk-caption">' in text
    for part in ("bauer2015", "g.json", f"{evaluation.speed:.2f} m/s", "springs: none", "2 steps"):
        assert part in meta["caption"], (part, meta["caption"])
    assert f"c_T {evaluation.cost_of_transport:.4f}" in meta["caption"]
    colors = {
        c["object"]["materials"][0]["color"]
        for c in read_commands(path)
        if c["type"] == "set_object" and "traces" in c["path"]
    }
    assert len(colors) == 3, "hip and feet traces in distinct colours"
    for color in colors:  # not near black: some channel above half
        assert max((color >> 16) & 255, (color >> 8) & 255, color & 255) > 128, hex(color)
