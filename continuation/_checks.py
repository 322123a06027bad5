"""Argument checks for :mod:`continuation` (kept local: this package never imports nanoptera).

Each check raises ``ValueError`` naming the argument and the allowed range, in the words of
``nanoptera._validation`` (``tests/test_validation_messages.py``): an infinite bound is an open
end, ``[2, inf)``.
"""
from __future__ import annotations

import math
from typing import Any

__all__ = ["real", "integer", "choice"]



def _shown(value: Any) -> str:
    """``value`` as an error message quotes it: a numpy scalar as the plain number it holds."""
    item = getattr(value, "item", None)
    if callable(item) and getattr(value, "shape", None) == ():
        value = item()
    return repr(value)

def real(name: str, value: Any, lo: float = -math.inf, hi: float = math.inf, *,
         lo_open: bool = False, hi_open: bool = False) -> float:
    """Return ``value`` as a finite float in the interval, else raise ``ValueError``."""
    interval = (f"{'(' if lo_open or math.isinf(lo) else '['}{lo:g}, "
                f"{hi:g}{')' if hi_open or math.isinf(hi) else ']'}")
    try:
        x = float(value)
    except (TypeError, ValueError):
        x = math.nan
    if not math.isfinite(x):
        raise ValueError(f"{name} must be a finite real number in {interval}; got {_shown(value)}")
    if (x <= lo if lo_open else x < lo) or (x >= hi if hi_open else x > hi):
        raise ValueError(f"{name} must be in {interval}; got {_shown(value)}")
    return x


def integer(name: str, value: Any, lo: int = 0, hi: int | None = None) -> int:
    """Return ``value`` as an int in ``[lo, hi]`` (``hi=None``: unbounded)."""
    ok = isinstance(value, int) and not isinstance(value, bool)
    if not ok and hasattr(value, "__index__") and not isinstance(value, bool):
        value, ok = int(value), True
    if not ok or value < lo or (hi is not None and value > hi):
        top = "inf)" if hi is None else f"{hi}]"
        raise ValueError(f"{name} must be an integer in [{lo}, {top}; got {_shown(value)}")
    return int(value)


def choice(name: str, value: Any, choices) -> Any:
    """Return ``value`` if it is one of ``choices``."""
    if value not in choices:
        raise ValueError(f"{name} must be one of {list(choices)}; got {_shown(value)}")
    return value
