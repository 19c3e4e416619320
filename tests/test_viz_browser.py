"""The playback HTML renders the robot in a real headless browser (Debian's chromium)."""

from __future__ import annotations

import os
import shutil
import subprocess

import numpy as np
import pytest

from hzd import GaitCase, ModelSettings, symmetric_gait
from viz import orbit_playback

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.skipif(
    CHROMIUM is None and not os.environ.get("CI"),
    reason="chromium not installed (make test installs it)",
)
def test_screenshot_shows_the_robot(tmp_path, biped):
    assert CHROMIUM is not None, "the set-up (make test) installs Debian's chromium"
    import matplotlib.image as image

    case = GaitCase("bauer2015", biped, symmetric_gait(biped, 0.2, -0.1), ModelSettings())
    html = orbit_playback(case, case.evaluate(), steps=2, html=tmp_path / "gait.html")
    png = tmp_path / "shot.png"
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
        f"--user-data-dir={tmp_path / 'profile'}",
        "--window-size=900,600",
        "--virtual-time-budget=2000",
        f"--screenshot={png}",
        html.as_uri(),
    ]
    subprocess.run(command, capture_output=True, timeout=120, check=False)
    assert png.is_file(), "chromium wrote no screenshot"
    pixels = image.imread(png)[..., :3]
    red, green, blue = pixels[..., 0], pixels[..., 1], pixels[..., 2]
    orange = (red > 0.7) & (green > 0.3) & (green < 0.7) & (blue < 0.35)  # leg 2's material
    rows, cols = np.nonzero(orange)
    assert len(rows) > 50, f"only {len(rows)} robot-coloured pixels"
    height, width = orange.shape
    assert 0.2 * width < cols.mean() < 0.8 * width and 0.1 * height < rows.mean() < 0.9 * height
