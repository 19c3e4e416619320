"""Exceptions of the robot layer.

Every error raised for bad input derives from :class:`RobotError`, so that callers (and
the CLI, which maps it to exit code 2) can catch one class. Each subclass carries the
offending value as attributes, not only in its message.
"""

from __future__ import annotations


class RobotError(Exception):
    """Base class of all errors raised by :mod:`robot`."""


class UrdfNotFoundError(RobotError):
    """A robot name is not bundled and is not an existing URDF file.

    Attributes:
        name: The name or path that was given.
        known: The bundled robot names that are accepted instead.
    """

    def __init__(self, name: str, known: tuple[str, ...]) -> None:
        self.name = name
        self.known = known
        super().__init__(
            f"robot {name!r} is neither a bundled robot ({', '.join(known)}), "
            "an example-robot-data robot, a robot_descriptions entry (if installed), nor an "
            "existing URDF file"
        )


class UrdfParseError(RobotError):
    """A URDF file cannot be read or parsed.

    Attributes:
        path: The file.
        reason: What the parser reported.
    """

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"cannot load URDF {path!r}: {reason}")


class NotPlanarBipedError(RobotError):
    """The model is not a planar x-z point-foot biped as this toolkit needs.

    Attributes:
        item: The joint, frame or body that violates the expectation.
        found: What the model has there.
        expected: What a planar point-foot biped must have there.
    """

    def __init__(self, item: str, found: str, expected: str) -> None:
        self.item = item
        self.found = found
        self.expected = expected
        super().__init__(
            f"not a planar x-z point-foot biped: {item}: found {found}, expected {expected}"
        )


class MissingFrameError(NotPlanarBipedError):
    """A frame the biped needs (a foot) is absent from the model.

    Attributes:
        frame: The missing frame name.
        available: Names of the frames the model does have.
    """

    def __init__(self, frame: str, available: tuple[str, ...]) -> None:
        self.frame = frame
        self.available = available
        shown = ", ".join(available[:12]) + (" ..." if len(available) > 12 else "")
        super().__init__(
            f"frame {frame!r}", "no such frame", f"one of the model's frames ({shown})"
        )


class InvalidParameterError(RobotError, ValueError):
    """A physical parameter is out of its allowed range (negative mass, NaN, ...).

    Attributes:
        name: Parameter name.
        value: The rejected value.
        allowed: Human-readable description of the allowed range.
    """

    def __init__(self, name: str, value: object, allowed: str) -> None:
        self.name = name
        self.value = value
        self.allowed = allowed
        super().__init__(f"invalid {name} = {value!r}: allowed is {allowed}")


def native_reason(error: BaseException) -> str:
    """The reason in a C++ library's exception text, on one line.

    Pinocchio and coal (assimp) prefix their messages with the source location
    (``From file: ... in function: ... at line: ... message: REASON``); the first line alone
    names only the file of their code.
    """
    lines = [line.strip() for line in str(error).strip().splitlines() if line.strip()]
    located = ("From file:", "in function:", "at line:")
    reason = [line for line in lines if not line.startswith(located)]
    if reason and reason[0].startswith("message:"):
        reason[0] = reason[0][len("message:") :].strip()
    return " ".join(reason) or (lines[0] if lines else type(error).__name__)
