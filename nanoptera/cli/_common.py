"""Helpers shared by the subcommands: JSON output and range parsing."""
from __future__ import annotations

import json
import math
import sys

import numpy as np


def to_jsonable(obj):
    """Convert numpy scalars/arrays (and NaN/inf, as null) into plain JSON values."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.floating, float)):
        x = float(obj)
        return x if math.isfinite(x) else None
    return obj


def emit_json(obj, stream=None) -> None:
    """Print one JSON object on one line."""
    stream = stream or sys.stdout
    stream.write(json.dumps(to_jsonable(obj)) + "\n")
    stream.flush()
