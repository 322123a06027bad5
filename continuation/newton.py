"""Newton–Krylov correctors: plain (fixed parameters) and bordered (arclength-augmented).

The bordered corrector solves, for ``(u, lam)`` with ``lam = p[param]``::

    F(u, p) = 0
    N(u, lam) = theta <u - u0, d_u> + (1 - theta) (lam - lam0) d_lam - ds = 0

by Newton's method whose linear systems ``[[J, F_lam], [theta <d_u, .>, (1-theta) d_lam]]`` are
solved matrix-free by GMRES (Jacobian products from ``problem.jvp``, ``F_lam`` from
``problem.dres_dp``) with the bordering preconditioner built on ``problem.precondition``
(see :mod:`continuation._linalg`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, Optional

import numpy as np

from . import _linalg
from .options import NewtonOptions

__all__ = ["NewtonResult", "newton", "Arclength"]


@dataclass
class NewtonResult:
    """Outcome of a Newton solve.

    Attributes
    ----------
    u : ndarray
        Last iterate (the solution when ``converged``).
    residual_norms : ndarray
        Residual norm before each iteration and after the last one.
    converged : bool
    n_newton, n_krylov : int
        Newton iterations and GMRES iterations (all solves together).
    status : int
        0 converged, 1 ``max_iter`` reached, 2 diverged, 3 non-finite residual.
    message : str
    params : dict
        Parameter values at ``u`` (the bordered corrector changes the continuation parameter).
    """

    u: np.ndarray
    residual_norms: np.ndarray
    converged: bool
    n_newton: int
    n_krylov: int
    status: int
    message: str
    params: Dict[str, float] = field(default_factory=dict)

    @property
    def residual_norm(self) -> float:
        """The last residual norm (NaN if none was computed)."""
        return float(self.residual_norms[-1]) if len(self.residual_norms) else math.nan


@dataclass(frozen=True)
class Arclength:
    """The arclength constraint ``theta <u - u0, d_u> + (1-theta)(lam - lam0) d_lam = ds``."""

    u0: np.ndarray
    lam0: float
    d_u: np.ndarray
    d_lam: float
    ds: float
    theta: float = 0.5

    def value(self, problem, u, lam) -> float:
        """The constraint's residual at ``(u, lam)`` (zero on the hyperplane)."""
        return (self.theta * float(problem.inner(u - self.u0, self.d_u))
                + (1 - self.theta) * (lam - self.lam0) * self.d_lam - self.ds)


def _norm(problem, r) -> float:
    """``sqrt(inner(r, r))`` (clipped at 0 against roundoff)."""
    return math.sqrt(max(float(problem.inner(r, r)), 0.0))


def bordered_jacobian(problem, u, p, param, row_u, row_lam, theta) -> _linalg.Operator:
    """``[[J, F_param], [theta <row_u, .>, (1-theta) row_lam]]`` at ``(u, p)``, preconditioned."""
    J = _linalg.jacobian_operator(problem, u, p)
    Fp = np.asarray(problem.dres_dp(u, p, param), dtype=float)
    return _linalg.bordered(J, Fp, lambda v: theta * float(problem.inner(row_u, v)),
                            (1 - theta) * row_lam)


def newton(problem, u, p, options: NewtonOptions = NewtonOptions(), *, param: str | None = None,
           constraint: Optional[Arclength] = None, min_iter: int = 0) -> NewtonResult:
    """Solve ``F(u, p) = 0`` by Newton–Krylov (GMRES with the problem's preconditioner).

    Parameters
    ----------
    problem : Problem
    u : array_like
        Initial guess.
    p : mapping
        Parameters (name -> float).
    options : NewtonOptions
    param, constraint :
        With both given, ``p[param]`` is an unknown too and ``constraint`` (an
        :class:`Arclength`) closes the system (the bordered corrector used by continuation).
    min_iter : int
        Newton iterations done even if the first residual is below ``tol`` (the location of
        special points uses 1, so that a predictor is always corrected).

    Returns
    -------
    NewtonResult

    Examples
    --------
    >>> class Sqrt:
    ...     def residual(self, u, p): return u**2 - p["a"]
    ...     def jvp(self, u, p, v): return 2*u*v
    ...     def dres_dp(self, u, p, name): return -np.ones_like(u)
    ...     def inner(self, a, b): return float(np.dot(a, b))
    >>> r = newton(Sqrt(), np.array([1.0]), {"a": 2.0})
    >>> r.converged, round(float(r.u[0]), 9)
    (True, 1.414213562)
    """
    if not isinstance(options, NewtonOptions):
        raise ValueError(f"options must be a NewtonOptions; got {type(options).__name__}")
    u = np.array(u, dtype=float, copy=True)
    p = {str(k): float(v) for k, v in dict(p).items()}
    bordered = constraint is not None
    if bordered and param not in p:
        raise ValueError(f"param must be one of {sorted(p)}; got {param!r}")

    raised = []

    def residual(u, p):
        """``(F, N, sqrt(inner(F, F) + N^2))`` at ``(u, p)``; NaN norm if the problem raised one
        of the numerical errors (``_linalg.NUMERICAL_ERRORS``)."""
        try:
            F = np.asarray(problem.residual(u, p), dtype=float)
            N = constraint.value(problem, u, p[param]) if bordered else 0.0
            return F, N, math.hypot(_norm(problem, F), N)
        except _linalg.NUMERICAL_ERRORS as e:
            raised.append(f"{type(e).__name__}: {e}")
            return None, math.nan, math.nan

    def result(converged, it, status, message):
        return NewtonResult(u, np.array(norms), converged, it, n_krylov, status, message, p)

    norms = []
    n_krylov = 0
    F, N, rn = residual(u, p)
    for it in range(options.max_iter + 1):
        norms.append(rn)
        if not math.isfinite(rn):
            return result(False, it, 3, "non-finite residual" + (
                f" (the residual raised {raised[-1]})" if raised else ""))
        if rn <= options.tol and it >= min_iter:
            return result(True, it, 0, f"converged in {it} iterations (residual {rn:.3g})")
        if rn > options.divergence_factor * norms[0]:
            return result(False, it, 2, f"diverged: residual {rn:.3g} > "
                                        f"{options.divergence_factor:g} x {norms[0]:.3g}")
        if it == options.max_iter:
            break
        if bordered:
            A = bordered_jacobian(problem, u, p, param, constraint.d_u, constraint.d_lam,
                                  constraint.theta)
            rhs = np.concatenate([-F, [-N]])
        else:
            A = _linalg.jacobian_operator(problem, u, p)
            rhs = -F
        dx, kit, _, rel = _linalg.solve(A, rhs, options)
        n_krylov += kit
        if not np.all(np.isfinite(dx)):
            return result(False, it, 3, "linear solve gave non-finite values (singular Jacobian?)")
        u = u + dx[:u.size]
        step2 = float(problem.inner(dx[:u.size], dx[:u.size]))
        size2 = float(problem.inner(u, u))
        if bordered:
            p[param] = p[param] + float(dx[-1])
            step2 += float(dx[-1]) ** 2
            size2 += p[param] ** 2
        F, N, rn = residual(u, p)
        # step criterion (roundoff floor of the residual): a short step counts only if it is a
        # Newton step, i.e. the linear solve reduced the linearized residual (rel <= 1/2); a
        # stalled Krylov solve also gives a short step, and must not be taken for convergence
        short = math.sqrt(max(step2, 0.0)) <= options.step_tol * (1.0 + math.sqrt(max(size2, 0.0)))
        if (short and rel <= 0.5 and math.isfinite(rn) and rn <= max(1e3 * options.tol, norms[0])
                and it + 1 >= min_iter):
            norms.append(rn)
            return result(True, it + 1, 0, f"converged in {it + 1} iterations by the step "
                                           f"criterion (residual {rn:.3g})")
    return result(False, options.max_iter, 1, f"not converged in {options.max_iter} iterations "
                                              f"(residual {norms[-1]:.3g} > tol {options.tol:g})")
