"""The Problem protocol that every solver in :mod:`continuation` consumes.

A problem is data plus a residual ``F(u, p) = 0`` with ``u`` a 1-D float array
and ``p`` a mapping of named real parameters (any one of them can be the
continuation parameter)::

    residual(u, p)          -> F(u, p)                    (shape of u)
    jvp(u, p, v)            -> dF/du (u, p) @ v           (exact, matrix-free)
    dres_dp(u, p, name)     -> dF/dp_name (u, p)          (shape of u)
    inner(a, b)             -> float, the inner product used for norms and the
                               arclength constraint
    precondition(u, p, r)   -> approximately (dF/du)^{-1} r   (optional)
"""
from __future__ import annotations

from typing import Mapping, Protocol, runtime_checkable

import numpy as np

Params = Mapping[str, float]


@runtime_checkable
class Problem(Protocol):
    def residual(self, u: np.ndarray, p: Params) -> np.ndarray: ...

    def jvp(self, u: np.ndarray, p: Params, v: np.ndarray) -> np.ndarray: ...

    def dres_dp(self, u: np.ndarray, p: Params, name: str) -> np.ndarray: ...

    def inner(self, a: np.ndarray, b: np.ndarray) -> float: ...
