"""Exceptions of the HZD layer: one base class, specific subclasses carrying data."""

from __future__ import annotations


class HzdError(Exception):
    """Base class of all errors raised by :mod:`hzd`."""


class InvalidGaitError(HzdError, ValueError):
    """Gait parameters are malformed (shape, non-finite values, ...).

    Attributes:
        name: The offending field.
        value: Its value (or a description of it).
        allowed: What is allowed instead.
    """

    def __init__(self, name: str, value: object, allowed: str) -> None:
        self.name = name
        self.value = value
        self.allowed = allowed
        super().__init__(f"invalid {name} = {value}: allowed is {allowed}")


class ArgumentTypeError(HzdError, TypeError):
    """An argument of the Python API has the wrong type.

    Attributes:
        name: The argument.
        value: What was given (shortened).
        allowed: What is allowed instead.
    """

    def __init__(self, name: str, value: object, allowed: str) -> None:
        self.name = name
        self.value = value
        self.allowed = allowed
        super().__init__(f"invalid {name} = {value}: allowed is {allowed}")


class GaitFileError(HzdError):
    """A gait file cannot be read or does not follow the format.

    Attributes:
        path: The file.
        field: The offending field ("" for the whole file).
        reason: What is wrong and what is allowed.
    """

    def __init__(self, path: str, field: str, reason: str) -> None:
        self.path = path
        self.field = field
        self.reason = reason
        where = f" field {field!r}" if field else ""
        super().__init__(f"gait file {path!r}{where}: {reason}")


class OutputPathError(HzdError):
    """A result cannot be written where it was asked to go.

    Attributes:
        path: The output path.
        reason: What is wrong and what is allowed.
    """

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"output {path!r}: {reason}")
