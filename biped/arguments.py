"""Argument types of the command line: ranges checked at the boundary (argparse errors
become one line ``biped: error: ...`` with exit code 2)."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable


def integer_in(low: int, high: int) -> Callable[[str], int]:
    """An argparse type: an integer in [low, high]."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{value} is not in [{low}, {high}]")
        return value

    return parse


def number_between(low: float, high: float) -> Callable[[str], float]:
    """An argparse type: a finite number in the open interval (low, high)."""

    def parse(text: str) -> float:
        value = _number(text)
        if not (math.isfinite(value) and low < value < high):
            allowed = f"a finite number in ({low:g}, {high:g})"
            raise argparse.ArgumentTypeError(f"{text!r} is not {allowed}")
        return value

    return parse


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None


def positive_number_up_to(high: float) -> Callable[[str], float]:
    """An argparse type: a finite number in (0, high]."""

    def parse(text: str) -> float:
        value = positive_number(text)
        if value > high:
            raise argparse.ArgumentTypeError(f"{text!r} is not in (0, {high:g}]")
        return value

    return parse


def positive_number(text: str) -> float:
    """An argparse type: a finite number > 0."""
    value = _number(text)
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number > 0")
    return value
