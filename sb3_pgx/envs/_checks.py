"""Keyword-argument checks for the environments: every failure is a ``ValueError`` naming the parameter and its range."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any


def _number(name: str, value: Any) -> float:
    if isinstance(value, bool) or (not isinstance(value, (int, float)) and not hasattr(value, "__float__")):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return number


def check_positive(name: str, value: Any) -> float:
    """``value`` as a float; ``ValueError`` unless it is finite and > 0."""
    number = _number(name, value)
    if number <= 0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return number


def check_non_negative(name: str, value: Any) -> float:
    """``value`` as a float; ``ValueError`` unless it is finite and >= 0."""
    number = _number(name, value)
    if number < 0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return number


def check_between(name: str, value: Any, low: float, high: float, *, open_low: bool = False) -> float:
    """``value`` as a float; ``ValueError`` unless low <= value <= high (low < value with ``open_low``)."""
    number = _number(name, value)
    if number > high or number < low or (open_low and number == low):
        raise ValueError(f"{name} must be in {'(' if open_low else '['}{low}, {high}], got {value!r}")
    return number


def check_int(name: str, value: Any, minimum: int) -> int:
    """``value`` as an int; ``ValueError`` unless it is an integer >= ``minimum``."""
    if isinstance(value, bool) or (not isinstance(value, int) and not (hasattr(value, "__index__"))):
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    number = int(value)
    if number < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return number


def check_choice(name: str, value: Any, choices: Sequence[str]) -> str:
    """``value`` unchanged; ``ValueError`` unless it is one of ``choices``."""
    if value not in choices:
        raise ValueError(f"{name} must be one of {list(choices)}, got {value!r}")
    return str(value)


def check_range(name: str, value: Any, minimum: float, *, open_minimum: bool = False) -> tuple[float, float]:
    """``value`` as ``(low, high)``; ``ValueError`` unless both are finite and minimum <= low < high.

    With ``open_minimum`` the lower end must be strictly above ``minimum``.
    """
    rule = f"a pair (low, high) with {minimum} {'<' if open_minimum else '<='} low < high"
    try:
        low, high = value
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {rule}, got {value!r}") from None
    low_f, high_f = _number(name, low), _number(name, high)
    above_minimum = low_f > minimum if open_minimum else low_f >= minimum
    if not (above_minimum and low_f < high_f):
        raise ValueError(f"{name} must be {rule}, got {value!r}")
    return low_f, high_f
