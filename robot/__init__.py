"""Robot layer: planar point-foot bipeds from URDF, Pinocchio stance and impact dynamics.

Everything here is true of the machine whatever it does: no virtual constraints, no
optimization. See :class:`PlanarBiped` for the coordinate conventions.
"""

from hzdwalk.robot.actuator_model import C_STAT_BAUER2015, ActuatorModel
from hzdwalk.robot.biped_description import BipedDescription, description_from_conventions
from hzdwalk.robot.biped_parameters import (
    STANDARD_GRAVITY,
    BipedParameters,
    build_urdf,
    write_urdf,
)
from hzdwalk.robot.catalog import BUNDLED_ROBOTS, bundled_urdf_path, resolve_urdf
from hzdwalk.robot.elastic_coupling import (
    COUPLING_KINDS,
    ElasticCoupling,
    PassiveElements,
    PowerLawSpring,
)
from hzdwalk.robot.exceptions import (
    InvalidParameterError,
    MissingFrameError,
    NotPlanarBipedError,
    RobotError,
    UrdfNotFoundError,
    UrdfParseError,
)
from hzdwalk.robot.planar_biped import ImpactResult, PlanarBiped, StanceTerms


def load_biped(
    robot: str = "bauer2015", description: BipedDescription | None = None
) -> PlanarBiped:
    """Load and validate a planar biped (bundled name, example-robot-data name or path)."""
    return PlanarBiped.from_urdf(robot, description)


__all__ = [
    "BUNDLED_ROBOTS",
    "COUPLING_KINDS",
    "C_STAT_BAUER2015",
    "STANDARD_GRAVITY",
    "ActuatorModel",
    "BipedDescription",
    "BipedParameters",
    "ElasticCoupling",
    "ImpactResult",
    "InvalidParameterError",
    "MissingFrameError",
    "NotPlanarBipedError",
    "PassiveElements",
    "PlanarBiped",
    "PowerLawSpring",
    "RobotError",
    "StanceTerms",
    "UrdfNotFoundError",
    "UrdfParseError",
    "build_urdf",
    "bundled_urdf_path",
    "description_from_conventions",
    "load_biped",
    "resolve_urdf",
    "write_urdf",
]
