"""Newton-Krylov for the spectral traveling-wave system: the settings of the one Newton solver.

The solver is :class:`continuation.NewtonKrylov` (see :mod:`continuation.newton`); this
module chooses what suits eq. (37): each Newton step solves dG/du du = -G with restarted GMRES
(matrix-free, the exact jvp of :class:`~nanoptera.waves.problem.WaveProblem` through its
``jacobian_operator``, right preconditioning by ``problem.precondition`` when present), with an
Eisenstat-Walker forcing term and a backtracking line search (Armijo, on the problem's norm of
G). No finite differences.

Convergence is measured in the relative sup norm ``||G(u)||_inf / ||u||_inf``; a run whose
iterate collapses to u = 0 (always a solution of eq. (37)) stops with status ``"collapsed"`` (the
solver's reject hook), never ``"converged"``. ``NewtonResult`` is
:class:`continuation.NewtonResult`; its statuses are those of
:class:`continuation.NewtonStatus` with ``"rejected"`` named ``"collapsed"``
(see ``STATUS_MESSAGES``).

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

import numpy as np

import continuation
from continuation import NewtonKrylov, NewtonResult

from .._validation import check_choice, check_int, check_tolerance

__all__ = ["NewtonOptions", "NewtonResult", "newton_krylov", "gmres", "relative_sup_norm",
           "STATUS_MESSAGES"]

#: the statuses of :func:`newton_krylov` (each result's ``message`` adds the numbers)
STATUS_MESSAGES = {
    "converged": "converged: relative residual below tol",
    "max_iter": "Newton iteration limit reached before tol",
    "line_search_failed": "line search could not reduce the residual (stalled)",
    "collapsed": "iterate collapsed to the zero solution",
    "diverged": "relative residual grew past divergence_factor times the first one",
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
        Backtracking with the Armijo condition on the problem's norm sqrt(inner(G, G)) (for
        :class:`WaveProblem` the trapezoid-weighted mean square of G).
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
        if not isinstance(self.line_search, bool):
            raise ValueError(f"line_search must be True or False; got {self.line_search!r}")
        if not isinstance(self.precondition, bool):
            raise ValueError(f"precondition must be True or False; got {self.precondition!r}")

    def corrector(self) -> continuation.NewtonOptions:
        """Tolerances and budgets for :class:`continuation.NewtonKrylov` (no step criterion:
        ``tol`` is relative, so the roundoff floor it guards against is reached anyway)."""
        return continuation.NewtonOptions(tol=self.tol, max_iter=self.max_iter,
                                          krylov_rtol=self.krylov_rtol,
                                          krylov_maxiter=self.krylov_maxiter,
                                          krylov_restart=self.krylov_restart, step_tol=0.0)

    def solver(self, u0) -> NewtonKrylov:
        """The strategy: forcing, line search, relative sup norm, collapse check against ``u0``."""
        u0max = float(np.abs(u0).max()) if np.size(u0) else 0.0
        return NewtonKrylov(forcing=self.forcing, line_search=self.line_search,
                            min_step=self.min_step, norm=relative_sup_norm,
                            reject=_collapse_check(u0max, self.collapse_ratio),
                            reject_status="collapsed", precondition=self.precondition,
                            verify_krylov=False)


class IterationRecord:
    """Mixin of the iteration results: ``residual`` is the last entry of ``residual_norms``."""

    @property
    def residual(self) -> float:
        return self.residual_norms[-1] if self.residual_norms else math.nan


def gmres(A, b, *, M=None, rtol=1e-6, restart=80, maxiter=400, x0=None):
    """Restarted right-preconditioned GMRES for callables: ``continuation.gmres``
    (modified Gram-Schmidt, Givens rotations).

    Solves ``A x = b``; ``M`` approximates ``A^{-1}``. Returns ``(x, n_iter, rel_residual)``
    (Euclidean, relative to ``||b||``). A cycle that reaches ``rtol`` by its Givens estimate
    returns that estimate without a further ``A`` application.
    """
    b = np.asarray(b, dtype=float)
    # Newton checks the true residual of every step, so GMRES need not verify its estimate
    x, it, _, rel = continuation.gmres(continuation.Operator(b.shape[0], A, M), b, rtol, maxiter,
                                       restart, x0=x0, verify_residual=False)
    return x, it, rel


def relative_sup_norm(r, u) -> float:
    """``||r||_inf / ||u||_inf`` (``||r||_inf`` when u = 0): the convergence norm of eq. (37)."""
    un = float(np.abs(u).max()) if u.size else 0.0
    rn = float(np.abs(r).max()) if r.size else 0.0
    return rn / un if un > 0 else rn


def _collapse_check(u0max: float, ratio: float):
    """The reject hook: ``||u||_inf <= ratio ||u0||_inf`` (the iterate went to the zero wave)."""
    floor = ratio * u0max

    def collapsed(u, p):
        umax = float(np.abs(u).max())
        if umax <= floor:
            return (f"||u||_inf = {umax:.3g} <= collapse_ratio x ||u0||_inf = {floor:.3g} "
                    "(collapsed to the zero solution)")
        return None

    return collapsed


def newton_krylov(problem, u0, p, options: NewtonOptions | None = None) -> NewtonResult:
    """Solve ``problem.residual(u, p) = 0`` by Newton-Krylov from ``u0``.

    ``options.solver(u0)`` and ``options.corrector()`` are what it hands to
    :meth:`continuation.NewtonKrylov.solve`.

    Parameters
    ----------
    problem : continuation.Problem
        Needs ``residual``, ``jvp`` (or ``jacobian_operator``) and ``inner``; ``precondition``
        optional.
    u0 : ndarray
        Initial guess (e.g. the Pego-English seed or a neighbouring solution).
    p : mapping
        Parameters, e.g. ``{"nu": 0.05, "c": 1.0}``.
    options : NewtonOptions

    Returns
    -------
    continuation.NewtonResult
        ``status`` one of ``STATUS_MESSAGES``; ``residual_norms`` in the relative sup norm.
    """
    opt = NewtonOptions() if options is None else options
    if not isinstance(opt, NewtonOptions):
        raise ValueError(f"options must be a nanoptera.waves.NewtonOptions; got {type(opt).__name__}")
    u0 = np.asarray(u0, dtype=float)
    return opt.solver(u0).solve(problem, u0, p, opt.corrector())
