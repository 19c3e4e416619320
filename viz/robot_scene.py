"""Meshcat geometry of any URDF robot, placed by Pinocchio forward kinematics.

Visual geometry comes from Pinocchio's URDF geometry parser (boxes, cylinders, spheres and
STL/OBJ/DAE meshes, e.g. example-robot-data robots); nothing here computes physics beyond
forward kinematics.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from hzdwalk.robot.catalog import example_robot_data_dir, resolve_urdf
from hzdwalk.robot.exceptions import UrdfParseError, native_reason
from hzdwalk.robot.planar_biped import PlanarBiped, read_urdf


def _meshcat():
    try:
        import meshcat.geometry as g
    except ImportError:  # a declared extra: the command line names it in one line
        raise ModuleNotFoundError(
            "playback needs meshcat: pip install 'hzdwalk[viz]'", name="meshcat"
        ) from None
    return g


#: Colours of the stance and the swing leg of a biped whose URDF gives no materials (RGB,
#: those of the bundled robots' legs).
LEG_COLORS = ((0.2, 0.4, 0.8), (0.9, 0.5, 0.1))


@dataclass(frozen=True)
class SceneObject:
    """One visual element: meshcat geometry and material, and how to place it.

    Attributes:
        name: Unique path component.
        geometry: meshcat geometry.
        material: meshcat material.
        index: Index into Pinocchio's geometry model.
        correction: Constant transform applied after the geometry placement (meshcat's
            cylinders run along y, URDF's along z; mesh scale).
    """

    name: str
    geometry: object
    material: object
    index: int
    correction: np.ndarray


class RobotScene:
    """Visual model of a URDF robot.

    Args:
        robot: Bundled name, example-robot-data name or URDF path.
    """

    def __init__(self, robot: str | Path) -> None:
        g = _meshcat()
        self.robot = str(robot)
        self.path = resolve_urdf(robot)
        package_dirs = [str(self.path.parent), str(self.path.parent.parent)]
        erd = example_robot_data_dir()
        if erd is not None:
            package_dirs += [str(erd), str(erd.parent.parent)]
        urdf = read_urdf(self.path)  # the toolkit's form: folded axes, a planar base
        try:
            self.model = pin.buildModelFromXML(urdf.xml)
            self.visual = pin.buildGeomFromUrdfString(
                self.model, urdf.xml, pin.GeometryType.VISUAL, package_dirs=package_dirs
            )
        except (RuntimeError, ValueError) as error:
            raise UrdfParseError(str(self.path), native_reason(error)) from None
        self.data = self.model.createData()
        self.visual_data = pin.GeometryData(self.visual)
        self.objects: list[SceneObject] = []
        # the legs are looked up (loading the robot as a biped) only for a file that leaves
        # some material out
        objects = self.visual.geometryObjects
        leg_of = {} if all(o.overrideMaterial for o in objects) else self._legs_of_joints()
        for index, obj in enumerate(objects):
            color = np.asarray(obj.meshColor, dtype=float)
            leg = leg_of.get(self.model.names[obj.parentJoint])
            if not obj.overrideMaterial and leg is not None:  # no material in the file
                color = np.array([*LEG_COLORS[leg], 1.0])
            rgb = int(color[0] * 255) << 16 | int(color[1] * 255) << 8 | int(color[2] * 255)
            material = g.MeshLambertMaterial(color=rgb, opacity=float(color[3]))
            correction = np.eye(4)
            shape = obj.geometry
            kind = type(shape).__name__
            if kind == "Box":
                geometry = g.Box((2 * np.asarray(shape.halfSide)).tolist())
            elif kind == "Cylinder":
                geometry = g.Cylinder(2 * shape.halfLength, shape.radius)
                correction[:3, :3] = pin.utils.rpyToMatrix(np.pi / 2, 0.0, 0.0)
            elif kind == "Sphere":
                geometry = g.Sphere(shape.radius)
            elif obj.meshPath and Path(obj.meshPath).is_file():
                suffix = Path(obj.meshPath).suffix.lower()
                loader = {
                    ".stl": g.StlMeshGeometry,
                    ".obj": g.ObjMeshGeometry,
                    ".dae": g.DaeMeshGeometry,
                }.get(suffix)
                if loader is None:
                    continue
                geometry = loader.from_file(obj.meshPath)
                correction[:3, :3] = np.diag(np.asarray(obj.meshScale, dtype=float))
            else:
                continue
            self.objects.append(
                SceneObject(f"{index:03d}_{obj.name}", geometry, material, index, correction)
            )

    @functools.cached_property
    def biped(self) -> PlanarBiped | None:
        """The robot loaded as a planar biped, or None for any other robot (loaded once,
        on first use: leg colours, the standing pose of a show page)."""
        from hzdwalk.robot import load_biped

        try:
            return load_biped(self.robot)
        except Exception:  # not a planar biped
            return None

    def _legs_of_joints(self) -> dict[str, int]:
        """Leg index (0: stance, 1: swing) of each actuated joint of a planar biped; empty
        for any other robot (shown with its own or the default colours)."""
        if self.biped is None:
            return {}
        return {name: leg for leg, joints in enumerate(self.biped.leg_joints) for name in joints}

    def extent(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(lowest, highest) (x, z) [m] over the model's frames and visual objects at q."""
        return self.placements_and_extent(q)[1]

    def placements_and_extent(
        self, q: np.ndarray
    ) -> tuple[dict[str, np.ndarray], tuple[np.ndarray, np.ndarray]]:
        """:meth:`placements` and :meth:`extent` at q from one forward-kinematics pass."""
        placements = self.placements(q)  # runs the forward kinematics
        pin.updateFramePlacements(self.model, self.data)
        moving = [i for i, frame in enumerate(self.model.frames) if frame.parentJoint > 0]
        points = [self.data.oMf[i].translation for i in moving]  # not the fixed world's
        points += [matrix[:3, 3] for matrix in placements.values()]
        xz = np.array(points)[:, [0, 2]]
        return placements, (xz.min(axis=0), xz.max(axis=0))

    def placements(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """World transforms (4 x 4) of every object at configuration q."""
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateGeometryPlacements(self.model, self.data, self.visual, self.visual_data)
        return {
            o.name: self.visual_data.oMg[o.index].homogeneous @ o.correction for o in self.objects
        }
