"""Playback of a running gait: the full-order simulation's strides, flight visible."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from hzdwalk.hzd.running_simulation import RunningSimulation
from hzdwalk.robot import PlanarBiped
from hzdwalk.viz.playback import animation_html
from hzdwalk.viz.robot_scene import RobotScene


def _frames(
    biped: PlanarBiped, run: RunningSimulation, fps: float
) -> tuple[list[np.ndarray], dict[str, np.ndarray]]:
    """World configurations at ``fps`` and the hip and feet traces; every other stride's
    legs relabeled back (the simulation's stance leg is always leg 1)."""
    swap = list(biped.description.swap)
    starts = np.cumsum([0.0] + [float(t[-1]) for t, _ in run.trajectory])
    frames, hip, feet = [], [], ([], [])  # type: ignore[var-annotated]
    for t in np.arange(0.0, starts[-1] + 0.5 / fps, 1.0 / fps):
        k = min(int(np.searchsorted(starts, t, side="right")) - 1, len(run.trajectory) - 1)
        times, states = run.trajectory[k]
        local = min(t - starts[k], float(times[-1]))
        q = np.array([np.interp(local, times, states[:, i]) for i in range(states.shape[1])])
        if k % 2:
            q[biped.stance_index] = q[biped.stance_index][swap]
        frames.append(q)
        hip.append(q[[biped.base_x_index, biped.base_z_index]])
        for i in (0, 1):
            feet[i].append(biped.frame_position(q, biped.foot_frame_ids[i]))
    traces = {"hip": np.array(hip), "foot_1": np.array(feet[0]), "foot_2": np.array(feet[1])}
    return frames, traces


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
