"""Standalone meshcat HTML: a robot shown, or a gait played back, with no server.

The file inlines meshcat's viewer script and the scene commands (msgpack, base64) and
replays them synchronously on load, so it opens in any browser without a server and no
port is ever opened. A JSON block ``<script id="hzdwalk-playback">`` describes the content
(frames, duration, objects) for scripts and tests.
"""

from __future__ import annotations

import base64
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from hzdwalk.hzd import write_text_atomic
from hzdwalk.viz.robot_scene import RobotScene

META_ID = "hzdwalk-playback"
#: Trace colours (hip, feet, ...): saturated, distinct, visible on the light ground, and
#: none orange (the colour of leg 2, which the browser test looks for).
TRACE_COLORS = (0x1B9E77, 0x7570B3, 0xE7298A, 0x66A61E)


def _viewer_script() -> str:
    """meshcat's viewer bundle (located without importing meshcat's server modules)."""
    import importlib.util

    spec = importlib.util.find_spec("meshcat")
    if spec is None or not spec.submodule_search_locations:
        raise ModuleNotFoundError(
            "playback needs meshcat: pip install 'hzdwalk[viz]'", name="meshcat"
        )
    folder = Path(next(iter(spec.submodule_search_locations)))
    return (folder / "viewer" / "dist" / "main.min.js").read_text()


def _encode(command: Any) -> str:
    import umsgpack

    return base64.b64encode(umsgpack.packb(command.lower())).decode("ascii")


def _quaternion(matrix: np.ndarray) -> list[float]:
    """(x, y, z, w) quaternion of a rotation matrix (three.js order)."""
    import meshcat.transformations as tf

    w, x, y, z = tf.quaternion_from_matrix(matrix)
    return [float(x), float(y), float(z), float(w)]


#: Vertical field of view of meshcat's default camera [rad]; the canvas is 3:2.
FIELD_OF_VIEW = np.radians(75.0)
#: Part of the canvas height the robot fills, and the strip below the ground line.
ROBOT_FRACTION = 0.5
GROUND_MARGIN = 0.12
#: The ground plane reaches this far behind the walking plane [m] (seen from above in
#: perspective, a deeper plane would fill more of the canvas) and 100 m towards the camera
#: (its near edge out of view).
GROUND_BEHIND = 0.3
GROUND_FRONT = 100.0


def fitted_distance(width: float, height: float) -> float:
    """The camera distance [m] at which a robot of ``width`` x ``height`` [m] fills
    :data:`ROBOT_FRACTION` of the canvas height (or of its width, if wider), whatever its
    size."""
    frame_height = max(height, width / 1.5) / ROBOT_FRACTION
    return max(0.05, frame_height / (2.0 * np.tan(FIELD_OF_VIEW / 2)))


def look_at_height(distance: float) -> float:
    """Height of the look-at point [m] above the ground that puts the ground line
    :data:`GROUND_MARGIN` of the canvas above its bottom, seen from ``distance`` [m]."""
    half_frame = distance * np.tan(FIELD_OF_VIEW / 2)
    return float(half_frame * (1.0 - 2.0 * GROUND_MARGIN))


#: Camera distance of the bundled robot (1.13 m of visuals) [m].
CAMERA_DISTANCE = fitted_distance(0.0, 1.13)


def camera_commands(distance: float = CAMERA_DISTANCE) -> list[Any]:
    """A true side view: the camera on -y looking at the world origin, +x to the right.

    The viewer's orbit controls look at the world origin, so the scene is moved to put the
    point to look at there (:func:`world_shift`), not the camera.
    """
    import meshcat.commands as c
    from meshcat.path import Path as MeshcatPath

    # the camera node is y-up (three.js), rotated +90 deg about x: its (x, y, z) is the
    # world's (x, -z, y); so (0, 0, d) puts the camera at world (0, -d, 0)
    camera = MeshcatPath(("Cameras", "default", "rotated", "<object>"))
    return [
        c.SetTransform(np.eye(4), MeshcatPath(("Cameras", "default"))),
        c.SetProperty("position", [0.0, 0.0, distance], camera),
        # the viewer's grid and axes sit at the look-at origin, not on the ground: hidden
        c.SetProperty("visible", False, MeshcatPath(("Grid",))),
        c.SetProperty("visible", False, MeshcatPath(("Axes",))),
    ]


def world_shift(point: Sequence[float]) -> np.ndarray:
    """Transform of the scene that brings world ``point`` (x, z) [m] to the look-at origin."""
    shift = np.eye(4)
    shift[:3, 3] = [-point[0], 0.0, -point[1]]
    return shift


def scene_commands(scene: RobotScene, q: np.ndarray, ground: bool = True) -> list[Any]:
    """Commands that create the robot's objects at configuration q (and a ground plane)."""
    import meshcat.commands as c
    import meshcat.geometry as g
    from meshcat.path import Path as MeshcatPath

    commands: list[Any] = []
    if ground:
        plane = g.Box([200.0, GROUND_FRONT + GROUND_BEHIND, 0.01])
        commands.append(
            c.SetObject(
                plane, g.MeshLambertMaterial(color=0xB0B8C0), MeshcatPath(("meshcat", "ground"))
            )
        )
        lowered = np.eye(4)
        lowered[:3, 3] = [0.0, (GROUND_BEHIND - GROUND_FRONT) / 2, -0.005]  # camera on -y
        commands.append(c.SetTransform(lowered, MeshcatPath(("meshcat", "ground"))))
    placements = scene.placements(q)
    for obj in scene.objects:
        path = MeshcatPath(("meshcat", "robot", obj.name))
        commands.append(c.SetObject(obj.geometry, obj.material, path))
        commands.append(c.SetTransform(placements[obj.name], path))
    return commands


def script_json(data: Any) -> str:
    """JSON that is safe inside ``<script>``: ``<``, ``>`` and ``&`` as unicode escapes, so
    that no name in it (a link called ``</script><script>...``) can end the element."""
    text = json.dumps(data)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def write_html(
    path: str | Path, commands: Sequence[Any], meta: dict[str, Any], title: str
) -> Path:
    """Write the standalone HTML atomically; ``meta["caption"]``, when given, is shown over
    the scene (robot, gait, speed, c_T, springs, steps)."""
    return write_text_atomic(path, html_document(commands, meta, title))


#: The time and step shown at the bottom left of an animation, from the animator's clock
#: and the page's own description (step time, steps), ten times a second.
CLOCK_SCRIPT = f"""
var hzdwalkMeta = JSON.parse(document.getElementById("{META_ID}").textContent);
function hzdwalkTick() {{
  var actions = (viewer.animator && viewer.animator.actions) || [];
  if (!actions.length) return;
  var t = actions[0].time, text = "t = " + t.toFixed(2) + " s";
  var stepTime = hzdwalkMeta.step_time, steps = hzdwalkMeta.steps;
  if (stepTime > 0 && steps) {{
    text += ", step " + Math.min(steps, Math.floor(t / stepTime) + 1) + " of " + steps;
  }}
  document.getElementById("hzdwalk-clock").textContent = text;
}}
hzdwalkTick();
setInterval(hzdwalkTick, 100);"""


def html_document(commands: Sequence[Any], meta: dict[str, Any], title: str) -> str:
    """The standalone HTML of :func:`write_html`, as a string."""
    import html as html_escape

    caption = meta.get("caption")
    overlay = (
        f'<div id="hzdwalk-caption">{html_escape.escape(str(caption))}</div>' if caption else ""
    )
    animated = int(meta.get("frames", 0) or 0) > 1
    if animated:
        overlay += '<div id="hzdwalk-clock"></div>'
    calls = "\n".join(
        f'viewer.handle_command_bytearray(Uint8Array.from(atob("{_encode(cmd)}"), '
        "ch => ch.charCodeAt(0)));"
        for cmd in commands
    )
    html = f"""<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{html_escape.escape(title)}</title>
<style>body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#hzdwalk-caption, #hzdwalk-clock {{ position: absolute; left: 12px; z-index: 10;
  font: 15px/1.4 sans-serif; color: #111; background: rgba(255, 255, 255, 0.85);
  padding: 6px 10px; border-radius: 4px; pointer-events: none; }}
#hzdwalk-caption {{ top: 12px; }}
#hzdwalk-clock {{ bottom: 12px; font-variant-numeric: tabular-nums; }}</style>
</head>
<body>
{overlay}
<div id="meshcat-pane"></div>
<script type="application/json" id="{META_ID}">{script_json(meta)}</script>
<script>{_viewer_script()}</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
{calls}
// FILE.html#t=1.5 shows the still frame at 1.5 s (for talks, papers and the tests)
var still = new URLSearchParams(location.hash.slice(1)).get("t");
if (still !== null && viewer.animator) {{
  viewer.animator.pause();
  viewer.animator.seek(parseFloat(still));
}}
{CLOCK_SCRIPT if animated else ""}
</script>
</body>
</html>
"""
    return html


def show_html(robot: str, path: str | Path, q: np.ndarray | None = None) -> Path:
    """Render a robot (any URDF) in a configuration to a standalone HTML file."""
    scene = RobotScene(robot)
    q = _configuration(scene, q) if q is not None else standing_pose(scene)
    q = on_ground(scene, q)
    commands = scene_commands(scene, q)
    low, high = scene.extent(q)
    distance = fitted_distance(float(high[0] - low[0]), float(high[1]))  # the ground at z = 0
    commands.append(
        _shift_command(world_shift(((low[0] + high[0]) / 2, look_at_height(distance))))
    )
    commands += camera_commands(distance)
    meta = {
        "robot": robot,
        "objects": [o.name for o in scene.objects],
        "frames": 0,
        "caption": f"{Path(robot).stem}: standing, {len(scene.objects)} bodies (drag to orbit)",
    }
    return write_html(path, commands, meta, f"{robot} (hzdwalk)")


def _configuration(scene: RobotScene, q: np.ndarray) -> np.ndarray:
    """q checked against the model: nq finite values in Pinocchio's joint order.

    Raises:
        InvalidParameterError: Wrong length or non-finite entries.
    """
    from hzdwalk.robot import InvalidParameterError

    q = np.asarray(q, dtype=float).reshape(-1)
    model = scene.model
    if q.shape != (model.nq,) or not np.all(np.isfinite(q)):
        order = ", ".join(
            f"{name} ({model.joints[i].nq})" for i, name in enumerate(model.names) if i > 0
        )
        raise InvalidParameterError(
            "--q", q.tolist(), f"{model.nq} finite values in the joint order {order}"
        )
    return q


def _shift_command(matrix: np.ndarray) -> Any:
    import meshcat.commands as c
    from meshcat.path import Path as MeshcatPath

    return c.SetTransform(matrix, MeshcatPath(("meshcat",)))


def standing_pose(scene: RobotScene, spread: float = 0.25) -> np.ndarray:
    """A planar biped's standing pose (:meth:`robot.PlanarBiped.standing_pose`, whatever its
    zero pose) with the hips spread +-``spread`` rad (legs apart); any other robot's
    neutral pose."""
    import pinocchio as pin

    q = pin.neutral(scene.model)
    biped = scene.biped
    if biped is None or biped.model.nq != scene.model.nq:  # not a planar biped: neutral
        return q
    q[biped.stance_index] = biped.standing_pose()
    for hip, sign in zip(biped.description.hips, (1.0, -1.0), strict=True):
        q[biped.model.joints[biped.model.getJointId(hip)].idx_q] += sign * spread
    return q


def on_ground(scene: RobotScene, q: np.ndarray) -> np.ndarray:
    """q with the base lifted (or lowered) so that the lowest visual point is at z = 0.

    Only for models with a vertical base joint (``base_z``, which the toolkit adds to any
    URDF without base joints); others are returned unchanged.
    """
    model = scene.model
    if not model.existJointName("base_z"):
        return q
    low, _ = scene.extent(q)
    q = q.copy()
    q[model.joints[model.getJointId("base_z")].idx_q] -= low[1]
    return q


def animation_html(
    scene: RobotScene,
    configurations: Sequence[np.ndarray],
    fps: float,
    path: str | Path,
    meta: dict[str, Any],
    traces: dict[str, np.ndarray] | None = None,
) -> Path:
    """Write an animation of configurations sampled at ``fps`` frames per second."""
    document = animation_document(scene, configurations, fps, meta, traces)
    return write_text_atomic(path, document)


def animation_document(
    scene: RobotScene,
    configurations: Sequence[np.ndarray],
    fps: float,
    meta: dict[str, Any],
    traces: dict[str, np.ndarray] | None = None,
) -> str:
    """The standalone HTML of an animation (:func:`animation_html`), as a string."""
    import meshcat.animation as ma
    import meshcat.commands as c
    import meshcat.geometry as g
    from meshcat.path import Path as MeshcatPath

    commands = scene_commands(scene, configurations[0])
    clips: dict[Any, ma.AnimationClip] = {}
    # the camera follows the walk: each frame the scene is shifted to put the robot's
    # middle (x of its visual extent) at the look-at origin, the ground near the bottom
    placed = [scene.placements_and_extent(q) for q in configurations]
    height = max(float(high[1]) for _, (_, high) in placed)
    width = max(float(high[0] - low[0]) for _, (low, high) in placed)
    distance = fitted_distance(width, height)
    above = look_at_height(distance)
    follow = [world_shift(((low[0] + high[0]) / 2, above)) for _, (low, high) in placed]
    commands.append(_shift_command(follow[0]))
    commands += camera_commands(distance)
    shift_clip = ma.AnimationClip(fps=fps)
    for frame, shift in enumerate(follow):
        shift_clip.set_property(frame, "position", "vector3", shift[:3, 3].tolist())
    clips[MeshcatPath(("meshcat",))] = shift_clip
    for frame, (placements, _) in enumerate(placed):
        for name, matrix in placements.items():
            key = MeshcatPath(("meshcat", "robot", name))
            clip = clips.setdefault(key, ma.AnimationClip(fps=fps))
            clip.set_property(frame, "position", "vector3", matrix[:3, 3].tolist())
            clip.set_property(frame, "quaternion", "quaternion", _quaternion(matrix))
    for index, (name, points) in enumerate((traces or {}).items()):
        vertices = np.column_stack([points[:, 0], np.zeros(len(points)), points[:, 1]]).T
        color = TRACE_COLORS[index % len(TRACE_COLORS)]
        line = g.Line(
            g.PointsGeometry(vertices.astype(np.float32)),
            g.LineBasicMaterial(color=color, linewidth=3),
        )
        commands.append(c.SetObject(line, path=MeshcatPath(("meshcat", "traces", name))))
    commands.append(
        c.SetAnimation(ma.Animation(clips, default_framerate=fps), play=True, repetitions=1000)
    )
    meta = {
        **meta,
        "frames": len(configurations),
        "fps": fps,
        "duration": (len(configurations) - 1) / fps,
        "objects": [o.name for o in scene.objects],
    }
    return html_document(commands, meta, f"{meta.get('robot', 'robot')} gait (hzdwalk)")


def read_meta(path: str | Path) -> dict[str, Any]:
    """The JSON description embedded in a playback file."""
    text = Path(path).read_text()
    start = text.index(f'id="{META_ID}">') + len(f'id="{META_ID}">')
    return json.loads(text[start : text.index("</script>", start)])


def read_commands(path: str | Path) -> list[dict[str, Any]]:
    """Decode the scene commands embedded in a playback file."""
    import re

    import umsgpack

    text = Path(path).read_text()
    return [umsgpack.unpackb(base64.b64decode(b)) for b in re.findall(r'atob\("([^"]+)"\)', text)]
