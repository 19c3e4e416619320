"""Gait files: versioned JSON holding one gait, its robot and settings, and its metrics.

Format (version 1), all angles URDF joint angles [rad]::

    {
      "format": "hzdwalk-gait", "version": 1,
      "robot": "bauer2015",                  # bundled name or URDF path (relative to the file)
      "alpha": [[a0, ..., an], ...],         # one row per actuated joint, description order
      "theta_minus": -0.2,                   # URDF phase (paper: theta - pi)
      "theta_plus": 0.2,                     # derived from the impact (informative)
      "couplings": [{"kind": "leg_leg", "k_plus": 940, "k_minus": 940,
                     "nu_plus": 1, "nu_minus": 1, "rest_angle": 0}],
      "damping": 0.0, "c_stat": 0.00181, "mu0": 0.6,
      "target_speed": 1.0,                   # optional [m/s]
      "metrics": {...}                       # of the last evaluation (informative)
    }
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from hzdwalk.hzd.argument_checks import is_number
from hzdwalk.hzd.exceptions import GaitFileError, HzdError, OutputPathError
from hzdwalk.hzd.gait_evaluator import MU0_BAUER2015, ModelSettings
from hzdwalk.hzd.gait_parameters import GaitParameters
from hzdwalk.hzd.limits import MAX_DEGREE, MAX_N_THETA
from hzdwalk.robot import (
    C_STAT_BAUER2015,
    COUPLING_KINDS,
    ElasticCoupling,
    PowerLawSpring,
    RobotError,
)
from hzdwalk.robot.input_file import read_input_text

FORMAT = "hzdwalk-gait"
VERSION = 1
_KNOWN = {
    "format",
    "version",
    "robot",
    "alpha",
    "theta_minus",
    "theta_plus",
    "couplings",
    "damping",
    "c_stat",
    "mu0",
    "slope",
    "target_speed",
    "metrics",
    "n_theta",
    "notes",
    "checks",
}


@dataclass(frozen=True)
class GaitFile:
    """Contents of a gait file.

    Attributes:
        robot: Bundled robot name or URDF path.
        alpha: Bezier coefficients as stored, shape (n_J, n_alpha + 1) [rad].
        theta_minus: Phase at impact [rad].
        settings: Couplings, damping, c_stat, mu0.
        target_speed: Desired speed, if recorded [m/s].
        n_theta: Quadrature samples to evaluate with.
        metrics: Metrics of the last evaluation, as stored.
        checks: Verification records (re-evaluation, simulation), as stored.
    """

    robot: str
    alpha: np.ndarray
    theta_minus: float
    settings: ModelSettings
    target_speed: float | None = None
    n_theta: int = 401
    metrics: dict[str, Any] = field(default_factory=dict)
    checks: dict[str, Any] = field(default_factory=dict)


def coupling_to_dict(coupling: ElasticCoupling) -> dict[str, Any]:
    """JSON form of a coupling."""
    s = coupling.spring
    out: dict[str, Any] = {
        "kind": coupling.kind,
        "k_plus": s.k_plus,
        "k_minus": s.k_minus,
        "nu_plus": s.nu_plus,
        "nu_minus": s.nu_minus,
        "rest_angle": s.rest_angle,
    }
    if coupling.weights:
        out["weights"] = [list(row) for row in coupling.weights]
    return out


_COUPLING_FIELDS = ("kind", "k_plus", "k_minus", "nu_plus", "nu_minus", "rest_angle", "weights")


def coupling_from_dict(data: dict[str, Any], path: str = "<config>") -> ElasticCoupling:
    """Parse one coupling (full form, or ``{"kind", "k", "nu"}`` for symmetric springs)."""
    where = "couplings"
    if not isinstance(data, dict):
        raise GaitFileError(path, where, f"each coupling must be an object, got {data!r}")
    kind = data.get("kind")
    weights = _weights(data.get("weights", []), path, where)
    if not isinstance(kind, str) or (kind not in COUPLING_KINDS and not weights):
        raise GaitFileError(
            path,
            where,
            f"unknown coupling kind {kind!r}; known: {COUPLING_KINDS} (or any name with "
            "its weights)",
        )
    short, full = {"kind", "k", "nu", "rest_angle", "weights"}, set(_COUPLING_FIELDS)
    known = short if "k" in data else full
    unknown = sorted(set(data) - known)
    if unknown:
        form = "symmetric form (k given)" if "k" in data else "full form"
        raise GaitFileError(
            path,
            where,
            f"coupling field {unknown[0]!r} unknown in the {form}; known: "
            f"{sorted(known)} (other form: {sorted((short | full) - known)})",
        )
    for name, value in data.items():
        if name in ("kind", "weights"):
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise GaitFileError(path, where, f"coupling {name} = {value!r}: must be a number")
    try:
        if "k" in data:
            spring = PowerLawSpring.symmetric(
                float(data["k"]), float(data.get("nu", 1.0)), float(data.get("rest_angle", 0.0))
            )
        else:
            spring = PowerLawSpring(
                float(data["k_plus"]),
                float(data.get("k_minus", data["k_plus"])),
                float(data.get("nu_plus", 1.0)),
                float(data.get("nu_minus", data.get("nu_plus", 1.0))),
                float(data.get("rest_angle", 0.0)),
            )
        return ElasticCoupling(kind, spring, weights)
    except KeyError as error:
        raise GaitFileError(path, where, f"coupling {kind!r} lacks {error}") from None
    except (TypeError, ValueError, RobotError) as error:
        raise GaitFileError(path, where, str(error)) from None


def _weights(rows: Any, path: str, where: str) -> tuple[tuple[float, ...], ...]:
    """A coupling's own rows of ``phi = w @ q_J`` (lists of numbers), or none."""
    if not isinstance(rows, list) or not all(
        isinstance(row, list)
        and row
        and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in row)
        for row in rows
    ):
        raise GaitFileError(path, where, f"coupling weights {rows!r}: lists of numbers")
    return tuple(tuple(float(v) for v in row) for row in rows)


def _number(data: dict[str, Any], key: str, path: str, default: float | None = None) -> float:
    value = data.get(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise GaitFileError(path, key, f"must be a finite number, got {value!r}")
    return float(value)


def gait_file_name(name: str, speed: float, decimals: int = 2) -> str:
    """``NAME_vSPEED.json`` with the speed at ``decimals`` places when that is exact, else
    in full: two speeds never share a file (0.801 and 0.804 m/s are not both ``_v0.80``)."""
    short = f"{speed:.{decimals}f}"
    return f"{name}_v{short if float(short) == speed else repr(float(speed))}.json"


class _DuplicateKeyError(ValueError):
    def __init__(self, key: str) -> None:
        super().__init__(key)
        self.key = key


def _unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """A JSON object whose keys are all different (a second "robot" is an error, not the
    value that wins)."""
    data: dict[str, Any] = {}
    for key, value in pairs:
        if key in data:
            raise _DuplicateKeyError(key)
        data[key] = value
    return data


def load_gait(path: str | Path) -> GaitFile:
    """Read and validate a gait file.

    Raises:
        GaitFileError: Unreadable, not JSON, wrong format/version, bad shapes or values.
    """
    text_path = str(path)
    try:
        data = json.loads(read_input_text(path), object_pairs_hook=_unique_keys)
    except OSError as error:
        raise GaitFileError(text_path, "", f"cannot read ({error.strerror})") from None
    except _DuplicateKeyError as error:
        raise GaitFileError(text_path, error.key, "appears twice in one object") from None
    except (ValueError, UnicodeDecodeError) as error:  # JSONDecodeError, a 5001-digit int
        raise GaitFileError(text_path, "", f"not JSON ({error})") from None
    except RecursionError:
        raise GaitFileError(text_path, "", "not JSON (nested too deeply)") from None
    if not isinstance(data, dict):
        raise GaitFileError(text_path, "", "top level must be a JSON object")
    if data.get("format") != FORMAT:
        raise GaitFileError(text_path, "format", f"must be {FORMAT!r}, got {data.get('format')!r}")
    if data.get("version") != VERSION:
        raise GaitFileError(
            text_path,
            "version",
            f"unsupported version {data.get('version')!r}; this reads {VERSION}",
        )
    unknown = sorted(set(data) - _KNOWN)
    if unknown:
        raise GaitFileError(text_path, unknown[0], f"unknown field; known: {sorted(_KNOWN)}")
    robot = data.get("robot")
    if not isinstance(robot, str) or not robot:
        raise GaitFileError(text_path, "robot", "must be a bundled robot name or a URDF path")
    candidate = Path(path).parent / robot
    if robot.endswith(".urdf") and not os.path.isabs(robot) and candidate.is_file():
        robot = str(candidate)
    rows = data.get("alpha")
    numeric = isinstance(rows, list) and all(
        isinstance(row, list) and all(is_number(v) for v in row) for row in rows
    )
    if not numeric:
        raise GaitFileError(text_path, "alpha", "must be a list of rows of numbers")
    try:
        alpha = np.array(rows, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise GaitFileError(text_path, "alpha", "must be a list of rows of numbers") from None
    if alpha.ndim != 2 or not 4 <= alpha.shape[1] <= MAX_DEGREE + 1 or len(alpha) > 64:
        raise GaitFileError(
            text_path,
            "alpha",
            f"shape {alpha.shape}: need one row per actuated joint and n_alpha + 1 columns, "
            f"3 <= n_alpha <= {MAX_DEGREE}",
        )
    if not np.all(np.isfinite(alpha)):
        raise GaitFileError(text_path, "alpha", "contains NaN or infinite values")
    theta_minus = _number(data, "theta_minus", text_path)
    couplings = data.get("couplings", [])
    if not isinstance(couplings, list):
        raise GaitFileError(text_path, "couplings", "must be a list")
    try:
        settings = ModelSettings(
            couplings=tuple(coupling_from_dict(c, text_path) for c in couplings),
            damping=_number(data, "damping", text_path, 0.0),
            c_stat=_number(data, "c_stat", text_path, C_STAT_BAUER2015),
            mu0=_number(data, "mu0", text_path, MU0_BAUER2015),
            slope=_number(data, "slope", text_path, 0.0),
        )
    except (HzdError, RobotError) as error:
        if isinstance(error, GaitFileError):
            raise
        raise GaitFileError(text_path, getattr(error, "name", ""), str(error)) from None
    target = data.get("target_speed")
    n_theta = data.get("n_theta", 401)
    if (
        not isinstance(n_theta, int)
        or isinstance(n_theta, bool)
        or not 3 <= n_theta <= MAX_N_THETA
    ):
        raise GaitFileError(
            text_path, "n_theta", f"must be an integer in 3..{MAX_N_THETA}, got {n_theta!r}"
        )
    return GaitFile(
        robot=robot,
        alpha=alpha,
        theta_minus=theta_minus,
        settings=settings,
        target_speed=None if target is None else _number(data, "target_speed", text_path),
        n_theta=n_theta,
        metrics=data.get("metrics", {}) or {},
        checks=data.get("checks", {}) or {},
    )


def gait_to_dict(
    robot: str,
    params: GaitParameters,
    settings: ModelSettings,
    metrics: dict[str, Any] | None = None,
    target_speed: float | None = None,
    checks: dict[str, Any] | None = None,
    n_theta: int = 401,
) -> dict[str, Any]:
    """JSON form of a gait (see the module docstring); ``n_theta``, the quadrature samples
    it was evaluated on, is stored when it is not the default 401."""
    data: dict[str, Any] = {
        "format": FORMAT,
        "version": VERSION,
        "robot": robot,
        "alpha": params.alpha.tolist(),
        "theta_minus": params.theta_minus,
        "theta_plus": params.theta_plus,
        "couplings": [coupling_to_dict(c) for c in settings.couplings],
        "damping": settings.damping,
        "c_stat": settings.c_stat,
        "mu0": settings.mu0,
    }
    if settings.slope:
        data["slope"] = settings.slope
    if target_speed is not None:
        data["target_speed"] = target_speed
    if n_theta != 401:
        data["n_theta"] = n_theta
    if metrics is not None:
        data["metrics"] = metrics
    if checks:
        data["checks"] = checks
    return data


def check_output_path(path: str | Path, inputs: Sequence[str | Path | None] = ()) -> Path:
    """Refuse, before any work, an output that could not be written or must not be replaced.

    Only regular files are replaced (never a device, FIFO or folder, nor a file the command
    reads: ``replay G.json --html G.json``); the folder must be creatable and writable.

    Args:
        path: The output file.
        inputs: Files the command reads (None entries are skipped).

    Raises:
        OutputPathError: The path names what it is not allowed to replace, or cannot be
            written.
    """
    path = Path(path)
    for given in inputs:
        if given is not None and _same_file(path, Path(given)):
            raise OutputPathError(str(path), f"is the input {str(given)!r}; give another path")
    if path.exists() and not path.is_file():
        kind = "a folder" if path.is_dir() else "not a regular file (device, FIFO, socket)"
        raise OutputPathError(str(path), f"is {kind}; give a file path to write")
    folder = path.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise OutputPathError(str(path), f"cannot create its folder ({error.strerror})") from None
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputPathError(str(path), f"folder {str(folder)!r} is not writable")
    return path


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (a.exists() and b.exists() and a.samefile(b))
    except OSError:
        return False


def failed_result_path(path: str | Path) -> Path:
    """Where a failed or unverified result goes instead of ``path``: ``NAME.failed.json``."""
    path = Path(path)
    return path.with_name(f"{path.stem}.failed{path.suffix or '.json'}")


def _write_atomic(path: str | Path, write: Callable[[TextIO], None]) -> Path:
    """Write through a temporary file in the same folder, fsync, then rename.

    A crash or a full disk never leaves a half-written file: the previous file stays. Only
    regular files are replaced (:func:`check_output_path`).
    """
    path = check_output_path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "w") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def write_json_atomic(path: str | Path, data: Any) -> Path:
    """Write JSON atomically (see :func:`_write_atomic`)."""

    def dump(handle: TextIO) -> None:
        json.dump(data, handle, indent=2, allow_nan=False)
        handle.write("\n")

    return _write_atomic(path, dump)


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Write text atomically (see :func:`_write_atomic`)."""

    def put(handle: TextIO) -> None:
        handle.write(text)

    return _write_atomic(path, put)


def save_gait(
    path: str | Path,
    robot: str,
    params: GaitParameters,
    settings: ModelSettings,
    metrics: dict[str, Any] | None = None,
    target_speed: float | None = None,
    checks: dict[str, Any] | None = None,
    n_theta: int = 401,
) -> Path:
    """Write a gait file atomically; a robot given as a file path is stored relative to the
    gait file's folder, so the file loads from any working directory; ``n_theta`` as in
    :func:`gait_to_dict`."""
    stored = robot_reference(robot, Path(path).parent)
    return write_json_atomic(
        path, gait_to_dict(stored, params, settings, metrics, target_speed, checks, n_theta)
    )


def robot_reference(robot: str, folder: str | Path) -> str:
    """How a gait file in ``folder`` names ``robot``: a bundled or catalog name as it is, an
    existing URDF path relative to ``folder`` (absolute when on another drive)."""
    if not (robot.endswith(".urdf") and os.path.isfile(robot)):
        return robot
    try:
        return os.path.relpath(os.path.abspath(robot), os.path.abspath(folder))
    except ValueError:  # another drive (Windows)
        return os.path.abspath(robot)
