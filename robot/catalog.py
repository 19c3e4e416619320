"""Where robot descriptions come from: bundled URDFs, example-robot-data, or a path."""

from __future__ import annotations

import sys
from importlib import resources
from pathlib import Path

from robot.exceptions import UrdfNotFoundError

#: Robots shipped in ``urdf/``: name -> file name.
BUNDLED_ROBOTS: dict[str, str] = {"bauer2015": "bauer2015.urdf", "rabbit5": "rabbit5.urdf"}

#: example-robot-data names that need an explicit file (the default is ``<name>.urdf``).
_ERD_FILES: dict[str, tuple[str, str]] = {
    "talos": ("talos_data", "talos_reduced.urdf"),
    "solo12": ("solo_description", "solo12.urdf"),
    "solo": ("solo_description", "solo.urdf"),
    "double_pendulum": ("double_pendulum_description", "double_pendulum.urdf"),
    "ur5": ("ur_description", "ur5_robot.urdf"),
    "panda": ("panda_description", "panda.urdf"),
    "anymal": ("anymal_b_simple_description", "anymal.urdf"),
    "bolt": ("bolt_description", "bolt.urdf"),
    "cassie": ("cassie_description", "cassie.urdf"),
}


def bundled_urdf_path(name: str) -> Path:
    """Path of a bundled URDF file.

    Args:
        name: A key of :data:`BUNDLED_ROBOTS`.

    Returns:
        The file path inside the installed ``urdf`` package.
    """
    if name not in BUNDLED_ROBOTS:
        raise UrdfNotFoundError(name, tuple(BUNDLED_ROBOTS))
    return Path(str(resources.files("urdf").joinpath(BUNDLED_ROBOTS[name])))


def example_robot_data_dir() -> Path | None:
    """The ``robots`` folder of the installed example-robot-data package, if any."""
    for entry in sys.path:
        candidate = Path(entry) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
        if candidate.is_dir():
            return candidate
    return None


def example_robot_data_urdf(name: str) -> Path | None:
    """Locate an example-robot-data URDF by robot name (``talos``, ``solo12``, ...).

    Args:
        name: Robot name as example-robot-data's loaders spell it.

    Returns:
        The URDF path, or None when the package or the robot is absent.
    """
    root = example_robot_data_dir()
    if root is None:
        return None
    if name in _ERD_FILES:
        folder, file_name = _ERD_FILES[name]
        path = root / folder / "urdf" / file_name
        if path.is_file():
            return path
        path = root / folder / "robots" / file_name
        return path if path.is_file() else None
    matches = sorted(root.glob(f"*/urdf/{name}.urdf")) + sorted(root.glob(f"*/robots/{name}.urdf"))
    return matches[0] if matches else None


def resolve_urdf(robot: str | Path) -> Path:
    """Turn a robot name or path into a URDF file path.

    Args:
        robot: A bundled name (``bauer2015``), an example-robot-data name, or a file path.

    Returns:
        An existing file path.

    Raises:
        UrdfNotFoundError: When nothing matches.
    """
    text = str(robot)
    if text in BUNDLED_ROBOTS:
        return bundled_urdf_path(text)
    path = Path(text).expanduser()
    if path.is_file():
        return path
    if not path.suffix:
        erd = example_robot_data_urdf(text)
        if erd is not None:
            return erd
    raise UrdfNotFoundError(text, tuple(BUNDLED_ROBOTS))
