"""Type checks of the Python API's arguments, one place for the public entry points.

A wrong type gives :class:`hzd.exceptions.ArgumentTypeError` naming the argument, what was
given and what is allowed, instead of an ``AttributeError`` from deep inside. A boolean or
a string is never a number here (``True`` is not 1 m/s).
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np

from hzdwalk.hzd.exceptions import ArgumentTypeError


def is_number(value: Any) -> bool:
    """A real number that is neither a boolean (``True`` is not 1 m/s) nor a string."""
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def is_finite_number(value: Any) -> bool:
    """:func:`is_number` and finite."""
    return is_number(value) and math.isfinite(value)


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else f"{type(value).__name__} {text[:57]}..."


def require(name: str, value: Any, kind: type | tuple[type, ...], allowed: str) -> None:
    """``value`` is an instance of ``kind``.

    Raises:
        ArgumentTypeError: It is not.
    """
    if not isinstance(value, kind):
        raise ArgumentTypeError(name, _shown(value), allowed)


def require_number(name: str, value: Any, positive: bool = False) -> float:
    """A finite real number (> 0 when ``positive``), as a float.

    Raises:
        ArgumentTypeError: A non-number, a boolean or a string.
        InvalidGaitError: Not finite, or not positive when required.
    """
    from hzdwalk.hzd.exceptions import InvalidGaitError

    if not is_number(value):
        raise ArgumentTypeError(name, _shown(value), "a number")
    number = float(value)
    if not math.isfinite(number) or (positive and number <= 0):
        allowed = "a finite number" + (" > 0" if positive else "")
        raise InvalidGaitError(name, _shown(value), allowed)
    return number


def optional_number(name: str, value: Any, positive: bool = False) -> float | None:
    """:func:`require_number`, or None."""
    return None if value is None else require_number(name, value, positive)
