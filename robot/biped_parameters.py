"""Physical parameters of a three-link planar biped and URDF generation from them.

The defaults are Table 1 of Bauer et al. (2015): a 1.80 m, 80 kg robot with a trunk and two
kneeless legs. :func:`build_urdf` writes the same kinematic structure as the bundled
``urdf/bauer2015.urdf`` (planar base ``base_x``, ``base_z``, ``base_pitch`` at the hip,
then ``hip_1`` and ``hip_2``), so that parameter studies (App. A.2: scaled leg CoM position
r_l and radius of gyration i_l) regenerate the model instead of editing XML.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from pathlib import Path

import numpy as np

from hzdwalk.robot.exceptions import InvalidParameterError

#: Standard gravity used throughout [m/s^2] (Table 1).
STANDARD_GRAVITY = 9.81


@dataclass(frozen=True)
class BipedParameters:
    """Geometry and inertia of a trunk + two-leg planar biped (Fig. 4, Table 1).

    Distances are measured from the hip along the body axis.

    Attributes:
        trunk_mass: m_t [kg].
        trunk_inertia: J_t about the trunk CoM, pitch axis [kg m^2].
        trunk_com: r_t, hip to trunk CoM [m].
        trunk_length: l_t [m] (geometry only).
        leg_mass: m_l of each leg [kg].
        leg_inertia: J_l about the leg CoM, pitch axis [kg m^2].
        leg_com: r_l, hip to leg CoM [m].
        leg_length: l_l, hip to point foot [m].
        trunk_width: Visual/out-of-plane width of the trunk [m]; sets the in-plane-irrelevant
            inertia entries only.
        leg_radius: Visual/out-of-plane radius of a leg [m]; as ``trunk_width``.
        name: Robot name written into the URDF.
    """

    trunk_mass: float = 48.2
    trunk_inertia: float = 3.09
    trunk_com: float = 0.289
    trunk_length: float = 0.533
    leg_mass: float = 15.9
    leg_inertia: float = 1.29
    leg_com: float = 0.335
    leg_length: float = 0.892
    trunk_width: float = 0.30
    leg_radius: float = 0.06
    name: str = "bauer2015"

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name == "name":
                continue
            value = getattr(self, f.name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise InvalidParameterError(f.name, value, "a finite number > 0")
        if self.leg_com >= self.leg_length:
            raise InvalidParameterError(
                "leg_com", self.leg_com, f"less than leg_length = {self.leg_length}"
            )

    @property
    def total_mass(self) -> float:
        """Total mass m = m_t + 2 m_l [kg]."""
        return self.trunk_mass + 2.0 * self.leg_mass

    @property
    def leg_gyration_radius(self) -> float:
        """i_l = sqrt(J_l / m_l), the leg's radius of gyration about its CoM [m]."""
        return math.sqrt(self.leg_inertia / self.leg_mass)

    def scaled_leg(self, com_factor: float = 1.0, gyration_factor: float = 1.0) -> BipedParameters:
        """Parameters with r_l and i_l scaled as in the paper's App. A.2.

        Args:
            com_factor: Factor on the leg CoM distance r_l [-].
            gyration_factor: Factor on the leg radius of gyration i_l [-] (J_l scales with
                its square).

        Returns:
            New parameters; the name gets a suffix describing the scaling.
        """
        suffix = f"_rl{com_factor:g}_il{gyration_factor:g}"
        return replace(
            self,
            leg_com=self.leg_com * com_factor,
            leg_inertia=self.leg_inertia * gyration_factor**2,
            name=self.name + suffix,
        )


def _origin(z: float = 0.0) -> np.ndarray:
    transform = np.eye(4)
    transform[2, 3] = z
    return transform


def _inertia_tensor(pitch_inertia: float, out_of_plane: float) -> np.ndarray:
    # Ixx = Iyy = J (a slender body), Izz about the body axis; triangle inequalities hold.
    return np.diag([pitch_inertia, pitch_inertia, out_of_plane])


def build_urdf(params: BipedParameters | None = None):  # -> yourdfpy.URDF
    """Build the URDF model of a three-link planar biped with yourdfpy.

    Args:
        params: Physical parameters; Table 1 of the paper when omitted.

    Returns:
        A ``yourdfpy.URDF`` whose joints are, in order, ``base_x`` (prismatic, x),
        ``base_z`` (prismatic, z), ``base_pitch``, ``hip_1``, ``hip_2`` (revolute, axis
        0 -1 0, i.e. counterclockwise seen with +x to the right and +z up), plus fixed
        foot frames ``foot_1`` and ``foot_2`` at the leg tips.
    """
    import yourdfpy as y

    p = params or BipedParameters()
    wide = y.Limit(effort=1.0e4, velocity=1.0e3, lower=-1.0e3, upper=1.0e3)
    angle = y.Limit(effort=1.0e4, velocity=1.0e3, lower=-2 * math.pi, upper=2 * math.pi)
    axis_pitch = np.array([0.0, -1.0, 0.0])
    grey = y.Material(name="trunk_grey", color=y.Color(rgba=np.array([0.6, 0.6, 0.65, 1.0])))
    leg_colors = {
        1: y.Material(name="leg1_blue", color=y.Color(rgba=np.array([0.2, 0.4, 0.8, 1.0]))),
        2: y.Material(name="leg2_orange", color=y.Color(rgba=np.array([0.9, 0.5, 0.1, 1.0]))),
    }
    trunk_izz = p.trunk_mass * (p.trunk_width**2 + (0.6 * p.trunk_width) ** 2) / 12.0
    leg_izz = 0.5 * p.leg_mass * p.leg_radius**2

    links = [
        y.Link(name="world"),
        y.Link(name="base_x_link"),
        y.Link(name="base_z_link"),
        y.Link(
            name="trunk",
            inertial=y.Inertial(
                origin=_origin(p.trunk_com),
                mass=p.trunk_mass,
                inertia=_inertia_tensor(p.trunk_inertia, trunk_izz),
            ),
            visuals=[
                y.Visual(
                    name="trunk_box",
                    origin=_origin(0.5 * p.trunk_length),
                    geometry=y.Geometry(
                        box=y.Box(
                            size=np.array([0.6 * p.trunk_width, p.trunk_width, p.trunk_length])
                        )
                    ),
                    material=grey,
                )
            ],
        ),
    ]
    joints = [
        y.Joint(
            "base_x",
            "prismatic",
            "world",
            "base_x_link",
            _origin(),
            np.array([1.0, 0, 0]),
            limit=wide,
        ),
        y.Joint(
            "base_z",
            "prismatic",
            "base_x_link",
            "base_z_link",
            _origin(),
            np.array([0, 0, 1.0]),
            limit=wide,
        ),
        y.Joint(
            "base_pitch", "revolute", "base_z_link", "trunk", _origin(), axis_pitch, limit=angle
        ),
    ]
    for i in (1, 2):
        links.append(
            y.Link(
                name=f"leg_{i}",
                inertial=y.Inertial(
                    origin=_origin(-p.leg_com),
                    mass=p.leg_mass,
                    inertia=_inertia_tensor(p.leg_inertia, leg_izz),
                ),
                visuals=[
                    y.Visual(
                        name=f"leg_{i}_cylinder",
                        origin=_origin(-0.5 * p.leg_length),
                        geometry=y.Geometry(
                            cylinder=y.Cylinder(radius=0.5 * p.leg_radius, length=p.leg_length)
                        ),
                        material=leg_colors[i],
                    )
                ],
            )
        )
        links.append(
            y.Link(
                name=f"foot_{i}",
                visuals=[
                    y.Visual(
                        name=f"foot_{i}_sphere",
                        origin=_origin(),
                        geometry=y.Geometry(sphere=y.Sphere(radius=0.035)),
                        material=leg_colors[i],
                    )
                ],
            )
        )
        joints.append(
            y.Joint(
                f"hip_{i}", "revolute", "trunk", f"leg_{i}", _origin(), axis_pitch, limit=angle
            )
        )
        joints.append(
            y.Joint(f"foot_{i}_joint", "fixed", f"leg_{i}", f"foot_{i}", _origin(-p.leg_length))
        )
    robot = y.Robot(
        name=p.name,
        links=links,
        joints=joints,
        materials=[grey, *leg_colors.values()],
    )
    return y.URDF(robot=robot, build_scene_graph=False, load_meshes=False)


def write_urdf(path: str | Path, params: BipedParameters | None = None) -> Path:
    """Write the URDF of :func:`build_urdf` to ``path`` atomically.

    Args:
        path: Destination file.
        params: Physical parameters; Table 1 when omitted.

    Returns:
        The written path.
    """
    path = Path(path)
    text = build_urdf(params).write_xml_string()
    if isinstance(text, bytes):
        text = text.decode()
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    tmp.replace(path)
    return path
