"""Argument checks for :mod:`continuation` (kept local: this package never imports nanoptera).

Each check raises ``ValueError`` naming the argument and the allowed range.
"""
from __future__ import annotations

import math
from typing import Any

__all__ = ["real", "integer", "choice"]


def real(name: str, value: Any, lo: float = -math.inf, hi: float = math.inf, *,
         lo_open: bool = False, hi_open: bool = False) -> float:
    """Return ``value`` as a finite float in the interval, else raise ``ValueError``."""
    interval = f"{'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number in {interval}; got {value!r}") from None
    outside = (x <= lo if lo_open else x < lo) or (x >= hi if hi_open else x > hi)
    if not math.isfinite(x) or outside:
        raise ValueError(f"{name} must be in {interval}; got {value!r}")
    return x


def integer(name: str, value: Any, lo: int = 0, hi: int | None = None) -> int:
    """Return ``value`` as an int in ``[lo, hi]`` (``hi=None``: unbounded)."""
    ok = isinstance(value, int) and not isinstance(value, bool)
    if not ok and hasattr(value, "__index__") and not isinstance(value, bool):
        value, ok = int(value), True
    if not ok or value < lo or (hi is not None and value > hi):
        top = "inf" if hi is None else str(hi)
        raise ValueError(f"{name} must be an integer in [{lo}, {top}]; got {value!r}")
    return int(value)


def choice(name: str, value: Any, choices) -> Any:
    """Return ``value`` if it is one of ``choices``."""
    if value not in choices:
        raise ValueError(f"{name} must be one of {list(choices)}; got {value!r}")
    return value
