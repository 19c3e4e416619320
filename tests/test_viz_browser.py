"""The playback HTML renders the robot in a real headless browser (Debian's chromium)."""

from __future__ import annotations

import os
import shutil
import subprocess

import numpy as np
import pytest

from hzdwalk.hzd import GaitCase, ModelSettings, symmetric_gait
from hzdwalk.viz import orbit_playback
from hzdwalk.viz.playback import read_meta

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
NEEDS_CHROMIUM = pytest.mark.skipif(
    CHROMIUM is None and not os.environ.get("CI"),
    reason="chromium not installed (make test installs it)",
)


@pytest.mark.skipif(
    CHROMIUM is None and not os.environ.get("CI"),
    reason="chromium not installed (make test installs it)",
)
def _screenshot(url: str, png, profile) -> np.ndarray:
    """The page at ``url`` rendered by headless chromium (900 x 600), as RGB pixels."""
    import matplotlib.image as image

    command = [
        CHROMIUM,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--use-gl=swiftshader",
        "--enable-unsafe-swiftshader",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={profile}",
        "--window-size=900,600",
        "--virtual-time-budget=2000",
        f"--screenshot={png}",
        url,
    ]
    subprocess.run(command, capture_output=True, timeout=120, check=False)
    assert png.is_file(), "chromium wrote no screenshot"
    return image.imread(png)[..., :3]


def _legs(pixels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rows and columns of the legs' pixels (leg 1 blue, leg 2 orange materials)."""
    red, green, blue = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    orange = (red > 0.7) & (green > 0.3) & (green < 0.7) & (blue < 0.35)
    blue_leg = (blue > 0.6) & (red < 0.35) & (green > 0.25) & (green < 0.55)
    return np.nonzero(orange | blue_leg)


@NEEDS_CHROMIUM
def test_the_camera_frames_the_robot_at_the_first_and_the_last_frame(tmp_path, biped):
    """A side view that follows the walk: the robot's legs are a sensible part of the canvas,
    near its middle, on the first and the last frame of an eight-step walk."""
    assert CHROMIUM is not None, "the set-up (make test) installs Debian's chromium"
    case = GaitCase("bauer2015", biped, symmetric_gait(biped, 0.2, -0.1), ModelSettings())
    html = orbit_playback(case, case.evaluate(), steps=8, html=tmp_path / "walk.html")
    last = read_meta(html)["duration"]
    for label, t in (("first", 0.0), ("last", last)):
        pixels = _screenshot(f"{html.as_uri()}#t={t}", tmp_path / f"{label}.png", tmp_path / "p")
        rows, cols = _legs(pixels)
        height, width = pixels.shape[:2]
        assert len(rows) > 200, f"{label} frame: only {len(rows)} leg pixels"
        box_height = (rows.max() - rows.min()) / height
        assert 0.15 < box_height < 0.7, f"{label} frame: legs {box_height:.2f} of the height"
        assert 0.3 < cols.mean() / width < 0.7, f"{label} frame: legs at x {cols.mean():.0f}"
        assert 0.3 < rows.mean() / height < 0.8, f"{label} frame: legs at y {rows.mean():.0f}"
        # the caption: a light box at the top left with dark text in it
        box = pixels[16:40, 16:400].mean(axis=2)
        assert np.mean(box > 0.8) > 0.5, f"{label} frame: no caption box"
        assert np.mean(box < 0.35) > 0.02, f"{label} frame: no caption text"


@NEEDS_CHROMIUM
def test_screenshot_shows_the_robot(tmp_path, biped):
    assert CHROMIUM is not None, "the set-up (make test) installs Debian's chromium"
    case = GaitCase("bauer2015", biped, symmetric_gait(biped, 0.2, -0.1), ModelSettings())
    html = orbit_playback(case, case.evaluate(), steps=2, html=tmp_path / "gait.html")
    pixels = _screenshot(html.as_uri(), tmp_path / "shot.png", tmp_path / "profile")
    red, green, blue = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    orange = (red > 0.7) & (green > 0.3) & (green < 0.7) & (blue < 0.35)  # leg 2's material
    rows, cols = np.nonzero(orange)
    assert len(rows) > 50, f"only {len(rows)} robot-coloured pixels"
    height, width = orange.shape
    assert 0.2 * width < cols.mean() < 0.8 * width and 0.1 * height < rows.mean() < 0.9 * height


@NEEDS_CHROMIUM
def test_simulation_playbacks_and_show_pages_have_a_caption(tmp_path, biped):
    """The caption box is rendered on a full-order simulation playback and on a `show` page
    (issue 34: they had none)."""
    from hzdwalk.viz import show_html, simulation_playback

    assert CHROMIUM is not None, "the set-up (make test) installs Debian's chromium"
    case = GaitCase("bauer2015", biped, symmetric_gait(biped, 0.2, -0.1), ModelSettings())
    run = case.simulate(steps=1)
    pages = {
        "simulation": simulation_playback(case, run, tmp_path / "sim.html"),
        "show": show_html("bauer2015", tmp_path / "show.html"),
    }
    for label, page in pages.items():
        assert read_meta(page)["caption"], label
        pixels = _screenshot(page.as_uri(), tmp_path / f"{label}.png", tmp_path / f"p{label}")
        box = pixels[16:40, 16:300].mean(axis=2)
        assert np.mean(box > 0.8) > 0.5, f"{label}: no caption box"
        assert np.mean(box < 0.35) > 0.02, f"{label}: no caption text"


def _dom(url: str, profile) -> str:
    """The page's DOM after its scripts ran (headless chromium, 2 s of virtual time)."""
    command = [
        CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--use-gl=swiftshader",
        "--enable-unsafe-swiftshader", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        f"--user-data-dir={profile}", "--window-size=900,600", "--virtual-time-budget=2000",
        "--dump-dom", url,
    ]  # fmt: skip
    return subprocess.run(command, capture_output=True, text=True, timeout=120).stdout


@NEEDS_CHROMIUM
def test_playbacks_show_the_time_and_the_step(tmp_path, biped):
    """A clock at the bottom left: the animator's time and the step it is in (issue 34),
    read from the rendered page at a still frame."""
    import re

    assert CHROMIUM is not None, "the set-up (make test) installs Debian's chromium"
    case = GaitCase("bauer2015", biped, symmetric_gait(biped, 0.2, -0.1), ModelSettings())
    html = orbit_playback(case, case.evaluate(), steps=4, html=tmp_path / "walk.html")
    meta = read_meta(html)
    t = round(1.5 * meta["step_time"], 2)  # in the middle of the second step
    dom = _dom(f"{html.as_uri()}#t={t}", tmp_path / "p")
    clock = re.search(r'<div id="hzdwalk-clock">([^<]*)</div>', dom)
    assert clock, dom[-500:]
    assert clock.group(1) == f"t = {t:.2f} s, step 2 of 4", clock.group(1)


def _camera_distance(page) -> float:
    """The side camera's distance set by a page (its position command)."""
    from hzdwalk.viz.playback import read_commands

    for command in read_commands(page):
        if command.get("property") == "position" and "Cameras" in str(command.get("path")):
            return float(command["value"][2])
    raise AssertionError("no camera position in the page")


def test_the_camera_fits_the_robot_size(tmp_path, biped):
    """A small robot is shown as large on screen as the bundled one (solo12 was about 100 px
    tall behind a 2.4 m floor on the camera distance): half the canvas height, so the
    camera distance scales with the robot's height (1.13 m of visuals: 1.47 m)."""
    from hzdwalk.viz import show_html

    bauer = _camera_distance(show_html("bauer2015", tmp_path / "bauer.html"))
    solo = _camera_distance(show_html("solo12", tmp_path / "solo.html"))
    assert abs(bauer - 1.13 / 0.5 / (2 * np.tan(np.radians(37.5)))) < 0.01, bauer
    assert solo < 0.4 * bauer, (solo, bauer)


def _ground_rows(pixels: np.ndarray) -> np.ndarray:
    """Image rows where the ground plane (grey-blue 0xB0B8C0, lit) fills most of the row."""
    red, green, blue = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    grey = (blue > red + 0.01) & (np.abs(red - green) < 0.06) & (red > 0.25) & (red < 0.85)
    return np.nonzero(grey.mean(axis=1) > 0.6)[0]


@NEEDS_CHROMIUM
def test_the_ground_is_a_strip_at_the_bottom(tmp_path, biped):
    """A quarter of the frame was below ground (the camera looked at half the robot's
    height); now the feet touch the ground about 12 % of the canvas above its bottom, on a
    playback and on a show page, and the ground's strip ends below a fifth of the height."""
    from hzdwalk.viz import show_html

    case = GaitCase("bauer2015", biped, symmetric_gait(biped, 0.2, -0.1), ModelSettings())
    pages = {
        "walk": orbit_playback(case, case.evaluate(), steps=2, html=tmp_path / "walk.html"),
        "show": show_html("bauer2015", tmp_path / "show.html"),
    }
    for label, page in pages.items():
        pixels = _screenshot(page.as_uri(), tmp_path / f"{label}.png", tmp_path / f"p{label}")
        height = pixels.shape[0]
        ground = _ground_rows(pixels)
        assert len(ground), f"{label}: no ground in the picture"
        assert 1.0 - ground.min() / height < 0.22, f"{label}: ground from row {ground.min()}"
        rows, _ = _legs(pixels)
        assert len(rows) > 200, f"{label}: only {len(rows)} leg pixels"
        feet = 1.0 - rows.max() / height
        assert 0.08 < feet < 0.16, f"{label}: the feet {feet:.2f} of the height above the bottom"
        assert rows.min() / height > 0.25, f"{label}: legs reach {rows.min() / height:.2f}"


def test_a_biped_without_materials_shows_its_legs_in_two_colours(tmp_path):
    """Both legs were the default white when the URDF gives no materials; now the stance
    leg is blue and the swing leg orange, the trunk keeps the default."""
    import re

    from hzdwalk.robot import bundled_urdf_path
    from hzdwalk.viz import RobotScene
    from hzdwalk.viz.robot_scene import LEG_COLORS

    text = bundled_urdf_path("bauer2015").read_text()
    plain = re.sub(r"<material.*?</material>|<material[^>]*/>", "", text, flags=re.S)
    assert "<material" not in plain
    (tmp_path / "plain.urdf").write_text(plain)
    colours = {
        o.name.split("_", 1)[1]: o.material.color
        for o in RobotScene(str(tmp_path / "plain.urdf")).objects
    }

    def rgb(c):
        return int(c[0] * 255) << 16 | int(c[1] * 255) << 8 | int(c[2] * 255)

    assert colours["leg_1_0"] == rgb(LEG_COLORS[0]) and colours["leg_2_0"] == rgb(LEG_COLORS[1])
    assert colours["trunk_0"] == rgb((0.9, 0.9, 0.9))
    bundled = {o.name.split("_", 1)[1]: o.material.color for o in RobotScene("bauer2015").objects}
    assert bundled["trunk_0"] != colours["trunk_0"]  # a file's own materials are kept
