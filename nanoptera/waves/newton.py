"""Newton-Krylov for the spectral traveling-wave system.

Each Newton step solves dG/du du = -G with restarted GMRES (matrix-free, the exact
jvp of :class:`~nanoptera.waves.problem.WaveProblem`, right preconditioning by
``problem.precondition`` when present), with an Eisenstat-Walker forcing term and
a backtracking line search on ||G||_2 (Armijo). No finite differences.

Convergence is measured in the relative sup norm ``||G(u)||_inf / ||u||_inf``;
a run whose iterate collapses to u = 0 (always a solution of eqn7) stops with
status ``"collapsed"``, never ``"converged"``.

Examples
--------
>>> import numpy as np
>>> from nanoptera.waves import WaveProblem, NewtonOptions, newton_krylov
>>> prob = WaveProblem(512, L=40.0)
>>> p = {"nu": 0.0, "c": 1.0}
>>> res = newton_krylov(prob, 1.5 * np.exp(-prob.grid(p) ** 2), p, NewtonOptions(tol=1e-12))
>>> res.converged, res.status
(True, 'converged')
"""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from .._validation import check_choice, check_int, check_tolerance

__all__ = ["NewtonOptions", "NewtonResult", "newton_krylov", "gmres"]

STATUS_MESSAGES = {
    "converged": "converged: relative residual below tol",
    "max_iter": "Newton iteration limit reached before tol",
    "line_search_failed": "line search could not reduce the residual (stalled)",
    "collapsed": "iterate collapsed to the zero solution",
    "non_finite": "non-finite values in the iterate or residual",
}


@dataclasses.dataclass(frozen=True)
class NewtonOptions:
    """Options of :func:`newton_krylov` (frozen, validated; vary with ``dataclasses.replace``).

    Parameters
    ----------
    tol : float in (0, 1)
        Target relative residual ||G||_inf / ||u||_inf.
    max_iter : int >= 1
        Newton iterations.
    krylov_rtol : float in (0, 1)
        Upper bound of the GMRES relative tolerance (forcing term eta_max).
    forcing : {"eisenstat-walker", "fixed"}
        Eisenstat-Walker choice 2 (eta = 0.9 (|G_k|/|G_{k-1}|)^2, capped at krylov_rtol) or fixed.
    krylov_restart : int >= 1
        GMRES restart length.
    krylov_maxiter : int >= 1
        Maximum GMRES iterations per Newton step (all restarts).
    line_search : bool
        Backtracking on ||G||_2 with the Armijo condition.
    min_step : float in (0, 1)
        Smallest line-search step before giving up.
    precondition : bool
        Use ``problem.precondition`` when it exists.
    collapse_ratio : float in (0, 1)
        Stop with status "collapsed" when ||u||_inf falls below this times ||u0||_inf.
    """

    tol: float = 1e-12
    max_iter: int = 40
    krylov_rtol: float = 1e-2
    forcing: str = "eisenstat-walker"
    krylov_restart: int = 80
    krylov_maxiter: int = 400
    line_search: bool = True
    min_step: float = 1.0 / 256
    precondition: bool = True
    collapse_ratio: float = 1e-6

    def __post_init__(self):
        check_tolerance("tol", self.tol)
        check_int("max_iter", self.max_iter, 1)
        check_tolerance("krylov_rtol", self.krylov_rtol)
        check_choice("forcing", self.forcing, ("eisenstat-walker", "fixed"))
        check_int("krylov_restart", self.krylov_restart, 1)
        check_int("krylov_maxiter", self.krylov_maxiter, 1)
        check_tolerance("min_step", self.min_step)
        check_tolerance("collapse_ratio", self.collapse_ratio)


class IterationRecord:
    """Mixin of the solver results: ``residual`` is the last entry of ``residual_norms``."""

    @property
    def residual(self) -> float:
        return self.residual_norms[-1] if self.residual_norms else math.nan


@dataclasses.dataclass(frozen=True)
class NewtonResult(IterationRecord):
    """Outcome of :func:`newton_krylov`.

    Attributes
    ----------
    u : ndarray
        Final iterate.
    residual_norms : tuple of float
        Relative residual ||G||_inf/||u||_inf before each step and at the end.
    converged : bool
    n_newton, n_krylov : int
        Newton steps taken, GMRES iterations in total.
    status : str
        One of ``STATUS_MESSAGES``.
    message : str
    wall_s : float
    """

    u: np.ndarray
    residual_norms: tuple
    converged: bool
    n_newton: int
    n_krylov: int
    status: str
    message: str
    wall_s: float = 0.0


def gmres(A, b, *, M=None, rtol=1e-6, restart=80, maxiter=400, x0=None):
    """Restarted right-preconditioned GMRES for callables: ``continuation.gmres``
    (modified Gram-Schmidt, Givens rotations).

    Solves ``A x = b``; ``M`` approximates ``A^{-1}``. Returns ``(x, n_iter, rel_residual)``
    (Euclidean, relative to ``||b||``). A cycle that reaches ``rtol`` by its Givens estimate
    returns that estimate without a further ``A`` application.
    """
    from continuation import Operator
    from continuation import gmres as _gmres

    b = np.asarray(b, dtype=float)
    # Newton checks the true residual of every step, so GMRES need not verify its estimate
    x, it, _, rel = _gmres(Operator(b.shape[0], A, M), b, rtol, maxiter, restart, x0=x0,
                           verify_residual=False)
    return x, it, rel


def _relnorm(r, u) -> float:
    un = float(np.max(np.abs(u))) if u.size else 0.0
    rn = float(np.max(np.abs(r))) if r.size else 0.0
    return rn / un if un > 0 else rn


def newton_krylov(problem, u0, p, options: NewtonOptions | None = None) -> NewtonResult:
    """Solve ``problem.residual(u, p) = 0`` by Newton-Krylov from ``u0``.

    Parameters
    ----------
    problem : continuation.Problem
        Needs ``residual`` and ``jvp`` (or ``jacobian_operator``); ``precondition`` optional.
    u0 : ndarray
        Initial guess (e.g. the Pego-English seed or a neighbouring solution).
    p : mapping
        Parameters, e.g. ``{"nu": 0.05, "c": 1.0}``.
    options : NewtonOptions

    Returns
    -------
    NewtonResult
    """
    opt = options or NewtonOptions()
    t0 = time.perf_counter()
    u = np.array(u0, dtype=float, copy=True)
    u0max = float(np.max(np.abs(u)))
    r = problem.residual(u, p)
    norms = [_relnorm(r, u)]
    r2 = math.sqrt(float(np.dot(r, r)))
    n_krylov = 0
    eta_prev = opt.krylov_rtol
    status = "max_iter"
    it = 0
    prec = getattr(problem, "precondition", None) if opt.precondition else None
    for it in range(opt.max_iter + 1):
        if not np.isfinite(norms[-1]):
            status = "non_finite"
            break
        if norms[-1] <= opt.tol:
            status = "converged"
            break
        if float(np.max(np.abs(u))) <= opt.collapse_ratio * u0max:
            status = "collapsed"
            break
        if it == opt.max_iter:
            break
        if hasattr(problem, "jacobian_operator"):
            A = problem.jacobian_operator(u, p)
        else:
            A = lambda v, u=u: problem.jvp(u, p, v)  # noqa: E731
        M = None if prec is None else (lambda v, u=u: prec(u, p, v))
        if opt.forcing == "eisenstat-walker" and len(norms) > 1:
            eta = 0.9 * (norms[-1] / norms[-2]) ** 2
            if 0.9 * eta_prev ** 2 > 0.1:
                eta = max(eta, 0.9 * eta_prev ** 2)
            eta = min(opt.krylov_rtol, max(eta, 1e-14))
            # no point solving far below what the target needs
            eta = max(eta, 0.1 * opt.tol / max(norms[-1], 1e-300))
            eta = min(eta, opt.krylov_rtol)
        else:
            eta = opt.krylov_rtol
        eta_prev = eta
        du, kit, _ = gmres(A, -r, M=M, rtol=eta, restart=opt.krylov_restart, maxiter=opt.krylov_maxiter)
        n_krylov += kit
        alpha = 1.0
        while True:
            u_try = u + alpha * du
            r_try = problem.residual(u_try, p)
            r2_try = math.sqrt(float(np.dot(r_try, r_try)))
            if not opt.line_search or (np.isfinite(r2_try) and r2_try <= (1 - 1e-4 * alpha) * r2):
                break
            alpha *= 0.5
            if alpha < opt.min_step:
                break
        if opt.line_search and alpha < opt.min_step:
            status = "line_search_failed"
            norms.append(norms[-1])
            break
        u, r, r2 = u_try, r_try, r2_try
        norms.append(_relnorm(r, u))
    n_newton = max(len(norms) - 1, 0)
    return NewtonResult(u=u, residual_norms=tuple(norms), converged=status == "converged",
                        n_newton=n_newton, n_krylov=n_krylov, status=status,
                        message=STATUS_MESSAGES[status], wall_s=time.perf_counter() - t0)
