"""Pego-English fixed-point iteration (eq. (37)) with a Petviashvili stabilizing factor.

The plain iteration R <- M_R * R_+^{3/2} is unstable in the scaling direction
(the nonlinearity is homogeneous of degree p = 3/2: a profile slightly too large
grows without bound, one slightly too small decays to the zero solution). The
Petviashvili factor removes that eigenvalue::

    s = <R, R> / <R, M_R * F(R)>,    R <- s^gamma M_R * F(R),   gamma = p/(p-1) = 3

(s -> 1 at a fixed point). The iteration is the seed of the Newton-Krylov solver.

Examples
--------
>>> import numpy as np
>>> from nanoptera.waves import WaveProblem, pego_english
>>> prob = WaveProblem(512, L=40.0)
>>> p = {"nu": 0.0, "c": 1.0}
>>> res = pego_english(prob, np.exp(-prob.grid(p) ** 2), p, tol=1e-10)
>>> res.converged
True
"""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from .._validation import check_int, check_real, check_tolerance
from .newton import IterationRecord

__all__ = ["pego_english", "PegoEnglishResult", "GAMMA"]

GAMMA = 1.5 / (1.5 - 1.0)  # p/(p-1) = 3

MESSAGES = {
    "converged": "converged: relative residual below tol",
    "max_iter": "iteration limit reached before tol",
    "collapsed": "iterate collapsed to the zero solution",
    "diverged": "iterate grew without bound",
    "non_finite": "non-finite values",
}


@dataclasses.dataclass(frozen=True)
class PegoEnglishResult(IterationRecord):
    """Outcome of :func:`pego_english` (u, residual_norms, converged, n_iter, status, message, factor)."""

    u: np.ndarray
    residual_norms: tuple
    converged: bool
    n_iter: int
    status: str
    message: str
    factor: float
    wall_s: float = 0.0


def pego_english(problem, u0, p, *, tol: float = 1e-10, max_iter: int = 5000, gamma: float = GAMMA,
                 stabilize: bool = True) -> PegoEnglishResult:
    """Iterate R <- s^gamma M_R * R_+^{3/2} (eq. (37)) from ``u0``.

    Parameters
    ----------
    problem : WaveProblem
        Supplies ``apply_multiplier(u, p)`` and ``inner``.
    u0 : ndarray
        Starting profile (even, half grid).
    p : mapping
        ``{"nu": ..., "c": ...}``.
    tol : float in (0, 1)
        Relative residual ||R - M F(R)||_inf / ||R||_inf.
    max_iter : int
    gamma : float
        Petviashvili exponent (default p/(p-1) = 3).
    stabilize : bool
        False runs the plain iteration (to show its instability).

    Returns
    -------
    PegoEnglishResult
        ``factor`` is the last stabilizing factor s (-> 1 at a fixed point).
    """
    check_tolerance("tol", tol)
    check_int("max_iter", max_iter, 1)
    check_real("gamma", gamma, 0.0, 10.0)
    t0 = time.perf_counter()
    u = np.array(u0, dtype=float, copy=True)
    u0max = float(np.abs(u).max())
    norms = []
    status = "max_iter"
    s = math.nan
    it = 0
    for it in range(1, max_iter + 1):
        Mu = problem.apply_multiplier(u, p)
        umax = float(np.abs(u).max())
        norms.append(float(np.abs(u - Mu).max()) / umax if umax > 0 else math.inf)
        if not np.isfinite(norms[-1]):
            status = "non_finite" if umax > 0 else "collapsed"
            break
        if norms[-1] <= tol:
            status = "converged"
            break
        if umax < 1e-8 * u0max:
            status = "collapsed"
            break
        if umax > 1e8 * u0max:
            status = "diverged"
            break
        if stabilize:
            den = problem.inner(u, Mu)
            if not den > 0:
                status = "collapsed"
                break
            s = problem.inner(u, u) / den
            u = s ** gamma * Mu
        else:
            u = Mu
    return PegoEnglishResult(u=u, residual_norms=tuple(norms), converged=status == "converged", n_iter=it,
                             status=status, message=MESSAGES[status], factor=s,
                             wall_s=time.perf_counter() - t0)
