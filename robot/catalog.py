"""Where robot descriptions come from: bundled URDFs, example-robot-data, robot_descriptions
(when installed), or a path."""

from __future__ import annotations

import importlib
import importlib.util
import sys
from importlib import resources
from pathlib import Path

from hzdwalk.robot.exceptions import UrdfNotFoundError, UrdfParseError

#: Robots shipped in ``urdf/``: name -> file name.
BUNDLED_ROBOTS: dict[str, str] = {"bauer2015": "bauer2015.urdf", "rabbit5": "rabbit5.urdf"}

#: example-robot-data's loader names whose file is not ``<name>.urdf`` (used when present).
_ERD_ALIASES: dict[str, tuple[str, str]] = {
    "talos": ("talos_data", "talos_reduced.urdf"),
    "talos_full": ("talos_data", "talos_full_v2.urdf"),
    "solo12": ("solo_description", "solo12.urdf"),
    "solo": ("solo_description", "solo.urdf"),
    "ur5": ("ur_description", "ur5_robot.urdf"),
    "hyq": ("hyq_description", "hyq_no_sensors.urdf"),
    "anymal": ("anymal_b_simple_description", "anymal.urdf"),
    "anymal_c": ("anymal_c_simple_description", "anymal.urdf"),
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
    return Path(str(resources.files("hzdwalk.urdf").joinpath(BUNDLED_ROBOTS[name])))


def example_robot_data_dir() -> Path | None:
    """The ``robots`` folder of the installed example-robot-data package, if any."""
    for entry in sys.path:
        candidate = Path(entry) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
        if candidate.is_dir():
            return candidate
    return None


def example_robot_data_robots() -> dict[str, Path]:
    """Every robot of the installed example-robot-data files: name -> URDF path.

    Names are the loader names (``talos``, ``hyq``, ``solo12``, ...) and every URDF file's
    stem (``talos_full_v2``, ``ur5_robot``); found from the files, so the list is exactly
    what is installed.
    """
    root = example_robot_data_dir()
    if root is None:
        return {}
    files = sorted(root.glob("*/urdf/*.urdf")) + sorted(root.glob("*/robots/*.urdf"))
    robots: dict[str, Path] = {}
    for path in files:
        robots.setdefault(path.stem, path)
        package = path.parents[1].name.removesuffix("_description").removesuffix("_data")
        if path.stem == package:
            robots[package] = path
    for name, (folder, file_name) in _ERD_ALIASES.items():
        for sub in ("urdf", "robots"):
            path = root / folder / sub / file_name
            if path.is_file():
                robots[name] = path
                break
    return dict(sorted(robots.items()))


def example_robot_data_urdf(name: str) -> Path | None:
    """Locate an example-robot-data URDF by robot name (``talos``, ``solo12``, ...).

    Args:
        name: A name of :func:`example_robot_data_robots`.

    Returns:
        The URDF path, or None when the package or the robot is absent.
    """
    return example_robot_data_robots().get(name)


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
        described = robot_descriptions_urdf(text)
        if described is not None:
            return described
    raise UrdfNotFoundError(text, tuple(BUNDLED_ROBOTS))


def robot_descriptions_urdf(name: str) -> Path | None:
    """The URDF of a ``robot_descriptions`` entry (``go1`` or ``go1_description``).

    Only when that package is installed (``pip install robot_descriptions``); it fetches
    the robot's repository on first use.

    Raises:
        UrdfParseError: The entry exists but could not be fetched or has no URDF.
    """
    if importlib.util.find_spec("robot_descriptions") is None:
        return None
    module_name = name if name.endswith("_description") else f"{name}_description"
    try:
        module = importlib.import_module(f"robot_descriptions.{module_name}")
    except ModuleNotFoundError as error:
        if error.name == f"robot_descriptions.{module_name}":
            return None  # no such entry
        raise UrdfParseError(name, f"robot_descriptions entry needs {error.name!r}") from None
    except Exception as error:  # a failed download: say so instead of "unknown robot"
        raise UrdfParseError(name, f"robot_descriptions could not fetch it ({error})") from None
    urdf = getattr(module, "URDF_PATH", None)
    if not urdf or not Path(urdf).is_file():
        raise UrdfParseError(name, "this robot_descriptions entry has no URDF file")
    return Path(urdf)
