"""JSON in a family file: tagged arrays in special-point data, and the branch attributes.

:func:`encode_json` keeps what plain JSON loses (numpy arrays with their dtype, complex
numbers, NaN and infinities) as tagged objects, so that :func:`decode_json` gives back the
values that were stored; everything else is converted by :func:`nanoptera._json.to_jsonable`.
"""
from __future__ import annotations

import json
import math
from typing import Any, Mapping

import h5py
import numpy as np

from nanoptera._json import to_jsonable

__all__ = ["encode_json", "decode_json", "set_attrs", "get_attrs", "JSON_ATTRS"]

#: branch attributes stored as JSON text (also any dict, list or tuple value)
JSON_ATTRS = ("fixed", "lattice", "grid", "tolerances", "options", "params", "range", "compacted")


def _tagged(o):
    if isinstance(o, dict):
        return {str(k): _tagged(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_tagged(v) for v in o]
    if isinstance(o, np.ndarray):
        if np.iscomplexobj(o):  # e.g. the Floquet multipliers of a spectral special point
            return {"__ndarray__": np.stack([o.real, o.imag], axis=-1).tolist(), "dtype": str(o.dtype)}
        return {"__ndarray__": o.tolist(), "dtype": str(o.dtype)}
    if isinstance(o, np.generic):
        o = o.item()
    if isinstance(o, complex):
        return {"__complex__": [_tagged(o.real), _tagged(o.imag)]}
    if isinstance(o, float) and not math.isfinite(o):
        return {"__float__": repr(o)}
    return to_jsonable(o)


def encode_json(obj) -> str:
    """JSON with numpy arrays tagged so that :func:`decode_json` gives them back as arrays.

    Examples
    --------
    >>> text = encode_json({"null_u": np.array([1.0, 2.0]), "z": 1 + 2j, "x": float("nan")})
    >>> back = decode_json(text)
    >>> back["null_u"], back["z"], math.isnan(back["x"])
    (array([1., 2.]), (1+2j), True)
    """
    return json.dumps(_tagged(obj))


def _untagged(o):
    if isinstance(o, dict):
        if "__ndarray__" in o:
            dtype = np.dtype(o.get("dtype", "float64"))
            if dtype.kind == "c":
                a = np.asarray(o["__ndarray__"], dtype=float)
                return (a[..., 0] + 1j * a[..., 1]).astype(dtype)
            return np.asarray(o["__ndarray__"], dtype=dtype)
        if "__complex__" in o:
            re, im = (_untagged(x) for x in o["__complex__"])
            return complex(re, im)
        if "__float__" in o:
            return float(o["__float__"])
        return {k: _untagged(v) for k, v in o.items()}
    if isinstance(o, list):
        return [_untagged(v) for v in o]
    return o


def decode_json(text: str):
    """The value :func:`encode_json` stored (arrays, complex numbers and NaN restored)."""
    return _untagged(json.loads(text))


def set_attrs(group: h5py.Group, attrs: Mapping[str, Any]) -> None:
    """Write branch attributes: :data:`JSON_ATTRS` and containers as JSON, None as ``"null"``."""
    for key, value in attrs.items():
        if key in JSON_ATTRS or isinstance(value, (dict, list, tuple)):
            group.attrs[key] = json.dumps(to_jsonable(value, keep_nonfinite=True))
        elif value is None:
            group.attrs[key] = "null"
        else:
            group.attrs[key] = value


def get_attrs(group: h5py.Group) -> dict[str, Any]:
    """Read what :func:`set_attrs` wrote (JSON decoded, bytes as str, numpy scalars as Python)."""
    out: dict[str, Any] = {}
    for key, value in group.attrs.items():
        if isinstance(value, bytes):
            value = value.decode()
        if isinstance(value, np.generic):
            value = value.item()
        if isinstance(value, str) and (key in JSON_ATTRS or value == "null"):
            value = json.loads(value)
        out[key] = value
    return out
