"""Type checks of configuration values at the boundary (TOML and the Python API).

A boolean is never a number here (``workers = true`` is refused), a number never a string;
each check raises :class:`optim.exceptions.ConfigError` naming the key, the value and what
is allowed.
"""

from __future__ import annotations

import math
from typing import Any

from hzdwalk.optim.exceptions import ConfigError


def check_number(key: str, value: Any, low: float | None = None, strict: bool = False) -> None:
    """A finite int or float (not bool), >= low (> low when strict)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(key, value, "a finite number")
    if low is not None and (value <= low if strict else value < low):
        raise ConfigError(key, value, f"a number {'>' if strict else '>='} {low:g}")


def check_integer(
    key: str, value: Any, low: int | None = None, optional: bool = False, high: int | None = None
) -> None:
    """An int (not bool), low <= value <= high; None allowed when optional."""
    if optional and value is None:
        return
    if isinstance(value, bool) or not isinstance(value, int):
        raise ConfigError(key, value, "an integer" + (" or absent" if optional else ""))
    if (low is not None and value < low) or (high is not None and value > high):
        allowed = f"an integer in {low}..{high}" if high is not None else f"an integer >= {low}"
        raise ConfigError(key, value, allowed)


def check_flag(key: str, value: Any) -> None:
    """true or false (a TOML boolean, not a string)."""
    if not isinstance(value, bool):
        raise ConfigError(key, value, "true or false")


def check_text(key: str, value: Any, optional: bool = False) -> None:
    """A string; None allowed when optional."""
    if optional and value is None:
        return
    if not isinstance(value, str):
        raise ConfigError(key, value, "a string" + (" or absent" if optional else ""))
