"""Playback of a running gait: the full-order simulation's strides, flight visible."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from hzdwalk.hzd.running_simulation import RunningSimulation
from hzdwalk.robot import PlanarBiped
from hzdwalk.viz.gait_playback import frame_traces, resampled_steps
from hzdwalk.viz.playback import animation_html
from hzdwalk.viz.robot_scene import RobotScene


def _frames(
    biped: PlanarBiped, run: RunningSimulation, fps: float
) -> tuple[list[np.ndarray], dict[str, np.ndarray]]:
    """World configurations at ``fps`` and the hip and feet traces; every other stride's
    legs relabeled back (the simulation's stance leg is always leg 1)."""
    swap = list(biped.description.swap)
    times = [t for t, _ in run.trajectory]
    states = [q for _, q in run.trajectory]
    frames = []
    for k, q in resampled_steps(times, states, fps):
        if k % 2:
            q[biped.stance_index] = q[biped.stance_index][swap]
        frames.append(q)
    return frames, frame_traces(biped, frames)


def running_playback(
    biped: PlanarBiped,
    robot: str,
    run: RunningSimulation,
    html: str | Path,
    caption: str,
    fps: float = 30.0,
    trace: bool = True,
) -> Path:
    """Write the standalone HTML of a simulated run."""
    frames, traces = _frames(biped, run, fps)
    meta: dict[str, Any] = {
        "robot": robot,
        "steps": len(run.strides),
        "step_time": float(np.mean([s.stance_time + s.flight_time for s in run.strides])),
        "source": "full-order simulation of a running gait",
        "success": run.success,
        "caption": caption,
    }
    scene = RobotScene(str(biped.urdf_path))
    return animation_html(scene, frames, fps, html, meta, traces if trace else None)
