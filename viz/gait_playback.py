"""Gait playback: consecutive steps of a gait (ideal orbit or full-order simulation)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from hzdwalk.hzd import GaitCase, GaitEvaluation, SimulationResult, write_text_atomic
from hzdwalk.robot import PlanarBiped
from hzdwalk.viz.playback import animation_document, animation_html
from hzdwalk.viz.robot_scene import RobotScene


def _full(case: GaitCase, q: np.ndarray, swapped: bool, stance_x: float) -> np.ndarray:
    """Full configuration with the step's stance foot at (stance_x, 0)."""
    biped = case.biped
    d = biped.description
    q_model = q[list(d.swap)] if swapped else q
    q_full = biped.full_configuration(q_model)
    foot = biped.frame_position(q_full, biped.foot_frame_ids[1 if swapped else 0])
    q_full[biped.base_x_index] += stance_x - foot[0]
    q_full[biped.base_z_index] -= foot[1]
    return q_full


def _frames(
    case: GaitCase,
    step_times: list[np.ndarray],
    step_states: list[np.ndarray],
    stance_x: list[float],
    fps: float,
) -> tuple[list[np.ndarray], dict[str, np.ndarray]]:
    configurations = [
        _full(case, q, k % 2 == 1, stance_x[k])
        for k, q in resampled_steps(step_times, step_states, fps)
    ]
    return configurations, frame_traces(case.biped, configurations)


def resampled_steps(
    step_times: list[np.ndarray], step_states: list[np.ndarray], fps: float
) -> list[tuple[int, np.ndarray]]:
    """``(step index, state)`` at ``fps`` frames per second over consecutive steps, each
    step's samples ``step_states[k]`` (K, m) at its times from its start, interpolated."""
    starts = np.cumsum([0.0] + [float(t[-1]) for t in step_times])
    frames = []
    for t in np.arange(0.0, starts[-1] + 0.5 / fps, 1.0 / fps):
        k = min(int(np.searchsorted(starts, t, side="right")) - 1, len(step_times) - 1)
        times, states = step_times[k], step_states[k]
        local = min(t - starts[k], float(times[-1]))
        frames.append((k, np.array([np.interp(local, times, states[:, i])
                                    for i in range(states.shape[1])])))  # fmt: skip
    return frames


def frame_traces(biped: PlanarBiped, configurations: list[np.ndarray]) -> dict[str, np.ndarray]:
    """The hip's and the feet's world (x, z) over world configurations (the traces of a
    playback) [m]."""
    hip = [q[[biped.base_x_index, biped.base_z_index]] for q in configurations]
    feet = [[biped.frame_position(q, biped.foot_frame_ids[i]) for q in configurations]
            for i in (0, 1)]  # fmt: skip
    return {"hip": np.array(hip), "foot_1": np.array(feet[0]), "foot_2": np.array(feet[1])}


def caption(case: GaitCase, evaluation: GaitEvaluation, steps: int, name: str = "") -> str:
    """One line saying what a playback shows: robot, gait, speed, c_T, springs, steps."""
    springs = ", ".join(
        f"{c.kind} k+ {c.spring.k_plus:.4g} k- {c.spring.k_minus:.4g}"
        + (
            f" nu {c.spring.nu_plus:.3g}/{c.spring.nu_minus:.3g}"
            if (c.spring.nu_plus, c.spring.nu_minus) != (1.0, 1.0)
            else ""
        )
        for c in case.settings.couplings
    )
    parts = [
        case.robot,
        name,
        f"{evaluation.speed:.2f} m/s",
        f"c_T {evaluation.cost_of_transport:.4f}",
        f"springs: {springs or 'none'}",
        f"{steps} steps",
    ]
    return " · ".join(p for p in parts if p)


def orbit_playback(
    case: GaitCase,
    evaluation: GaitEvaluation,
    steps: int,
    html: str | Path,
    fps: float = 30.0,
    trace: bool = True,
    name: str = "",
) -> Path:
    """Animate ``steps`` steps of the periodic orbit, timed by its real step time.

    ``name`` (e.g. the gait file) appears in the caption."""
    document, _ = orbit_document(case, evaluation, steps, fps, trace, name)
    return write_text_atomic(html, document)


def orbit_document(
    case: GaitCase,
    evaluation: GaitEvaluation,
    steps: int,
    fps: float = 30.0,
    trace: bool = True,
    name: str = "",
) -> tuple[str, dict[str, Any]]:
    """The page of :func:`orbit_playback` as a string, with what it shows."""
    n = case.biped.n
    times = [evaluation.time] * steps
    states = [evaluation.q[:, :n]] * steps
    stance_x = [k * float(evaluation.step_length) for k in range(steps)]
    configurations, traces = _frames(case, times, states, stance_x, fps)
    meta = {
        "robot": case.robot,
        "steps": steps,
        "step_time": evaluation.step_time,
        "source": "hzd orbit",
        "speed": evaluation.speed,
        "cost_of_transport": evaluation.cost_of_transport,
        "caption": caption(case, evaluation, steps, name),
    }
    scene = RobotScene(case.robot if case.biped.urdf_path is None else str(case.biped.urdf_path))
    document = animation_document(scene, configurations, fps, meta, traces if trace else None)
    return document, meta


def simulation_playback(
    case: GaitCase, run: SimulationResult, html: str | Path, fps: float = 30.0, trace: bool = True
) -> Path:
    """Animate a full-order simulation (e.g. from a perturbed start)."""
    n = case.biped.n
    states = [s[:, :n] for s in run.states]
    configurations, traces = _frames(case, list(run.times), states, list(run.stance_foot_x), fps)
    meta = {
        "robot": case.robot,
        "steps": len(run.steps),
        "step_time": float(np.mean([s.step_time for s in run.steps])),
        "source": "full-order simulation",
        "success": run.success,
        "caption": (
            f"{Path(case.robot).stem}: full-order simulation, {len(run.steps)} steps, "
            + ("each step completed" if run.success else f"FAILED: {run.reason or 'a contact'}")
        ),
    }
    return animation_html(
        RobotScene(str(case.biped.urdf_path)),
        configurations,
        fps,
        html,
        meta,
        traces if trace else None,
    )
