"""Derivative checks for problems: ``jvp`` and ``dres_dp`` against central differences."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict

import numpy as np

__all__ = ["JvpCheck", "check_jvp"]


@dataclass
class JvpCheck:
    """Relative errors ``|fd - exact| / max(|fd|, |exact|)`` (Euclidean norms).

    Attributes
    ----------
    jvp_error : float
        For ``jvp(u, p, v)``.
    dres_dp_errors : dict name -> float
        For ``dres_dp(u, p, name)``, each parameter.
    h : float
        The difference step used along ``v``.
    """

    jvp_error: float
    dres_dp_errors: Dict[str, float] = field(default_factory=dict)
    h: float = math.nan

    @property
    def max_error(self) -> float:
        """The largest of all relative errors."""
        return max([self.jvp_error, *self.dres_dp_errors.values()])

    def ok(self, tol: float = 1e-6) -> bool:
        """All relative errors below ``tol``."""
        return self.max_error <= tol


def _rel(a, b) -> float:
    den = max(float(np.linalg.norm(a)), float(np.linalg.norm(b)), 1e-300)
    return float(np.linalg.norm(a - b)) / den


def check_jvp(problem, u, p, v=None, *, eps: float = 1e-6, seed: int = 0) -> JvpCheck:
    """Compare ``problem.jvp`` and ``problem.dres_dp`` with second-order central differences.

    Parameters
    ----------
    problem : Problem
    u : array_like
        Point of the check.
    p : mapping
        Parameters; every one is checked in ``dres_dp``.
    v : array_like, optional
        Direction (default: seeded standard normal).
    eps : float
        Relative difference step: ``h = eps * max(1, max|u|) / max|v|``.

    Returns
    -------
    JvpCheck
        A correct ``jvp`` gives errors ~ ``eps**2`` (truncation) + roundoff/``eps``.

    Examples
    --------
    >>> from continuation.examples import Bratu
    >>> chk = check_jvp(Bratu(20), np.full(20, 0.1), {"lam": 2.0})
    >>> chk.ok(1e-7), sorted(chk.dres_dp_errors)
    (True, ['lam'])
    """
    u = np.asarray(u, dtype=float)
    p = {str(k): float(x) for k, x in dict(p).items()}
    if v is None:
        v = np.random.default_rng(seed).standard_normal(u.size)
    v = np.asarray(v, dtype=float)
    if v.shape != u.shape:
        raise ValueError(f"v must have shape {u.shape}; got {v.shape}")
    h = eps * max(1.0, float(np.max(np.abs(u)))) / max(float(np.max(np.abs(v))), 1e-300)
    fd = (np.asarray(problem.residual(u + h * v, p)) - np.asarray(problem.residual(u - h * v, p))) / (2 * h)
    err = _rel(fd, np.asarray(problem.jvp(u, p, v)))
    errs = {}
    for name, val in p.items():
        hp = eps * max(1.0, abs(val))
        pp, pm = dict(p), dict(p)
        pp[name], pm[name] = val + hp, val - hp
        fdp = (np.asarray(problem.residual(u, pp)) - np.asarray(problem.residual(u, pm))) / (2 * hp)
        errs[name] = _rel(fdp, np.asarray(problem.dres_dp(u, p, name)))
    return JvpCheck(err, errs, h)
