"""Exceptions of the optimization layer: one base class, specific subclasses with data."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class OptimError(Exception):
    """Base class of all errors raised by :mod:`optim`."""


class ConfigError(OptimError, ValueError):
    """A run configuration is invalid.

    Attributes:
        key: The offending key (dotted for nested tables).
        value: Its value.
        allowed: What is allowed instead.
    """

    def __init__(self, key: str, value: object, allowed: str, known: Iterable[str] = ()) -> None:
        self.key = key
        self.value = value
        self.allowed = allowed
        known = [str(k) for k in known]
        close = difflib.get_close_matches(str(value), known, n=1) if isinstance(value, str) else []
        close = close or difflib.get_close_matches(str(key).split(".")[-1], known, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        super().__init__(f"invalid {key} = {value!r}: {allowed}{hint}")


class InfeasibleSpeedError(OptimError):
    """No feasible gait was found at a speed.

    Attributes:
        speed: The target speed [m/s].
        reason: Why (the violated constraints of the best gait found).
    """

    def __init__(self, speed: float, reason: str) -> None:
        self.speed = speed
        self.reason = reason
        super().__init__(f"no feasible gait at {speed:g} m/s: {reason}")


class CheckpointError(OptimError):
    """A checkpoint file is corrupt or belongs to a different run.

    Attributes:
        path: The checkpoint file.
        reason: What is wrong.
    """

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"checkpoint {path!r}: {reason}")
