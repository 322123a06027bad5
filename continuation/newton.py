"""Newton–Krylov: the one Newton solver of the toolkit (plain and bordered).

:class:`NewtonKrylov` is a small frozen algorithm object (forcing of the linear solves,
optional backtracking line search, the caller's convergence norm and an optional *reject* hook);
:class:`~continuation.options.NewtonOptions` holds the tolerances and budgets; the outcome is a
:class:`NewtonResult` whose ``status`` is a :class:`NewtonStatus` (a ``str``).
:func:`newton` is ``NewtonKrylov().solve`` (the continuation corrector's settings);
``nanoptera.waves.newton_krylov`` is the same solver with Eisenstat–Walker forcing, a line
search, the relative sup norm and a collapse-to-zero reject hook.

Each iteration solves ``J dx = -F`` (plain) or, for the bordered corrector, for ``(u, lam)``
with ``lam = p[param]``::

    F(u, p) = 0
    N(u, lam) = theta <u - u0, d_u> + (1 - theta) (lam - lam0) d_lam - ds = 0

the system ``[[J, F_lam], [theta <d_u, .>, (1-theta) d_lam]] dx = -(F, N)``, matrix-free by
GMRES (Jacobian products from ``problem.jacobian_operator`` or ``problem.jvp``, ``F_lam`` from
``problem.dres_dp``) with the bordering preconditioner built on ``problem.precondition`` (see
:mod:`continuation._linalg`).
"""
from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from typing import Callable, ClassVar, Dict, Mapping, Optional

import numpy as np

from . import _checks, _linalg
from .options import NewtonOptions
from .status import StatusEnum

__all__ = ["NewtonStatus", "NEWTON_MESSAGES", "NewtonResult", "NewtonKrylov", "newton", "Arclength", "FORCINGS"]

#: forcing terms of :class:`NewtonKrylov` (the GMRES relative tolerance of each step)
FORCINGS = ("fixed", "eisenstat-walker")

class NewtonStatus(StatusEnum):
    """Why a Newton solve stopped; a ``str`` (``r.status == "converged"``) with its message.

    ``converged``
        The residual norm reached ``tol`` (or the step criterion of ``NewtonOptions.step_tol``).
    ``max_iter``
        ``max_iter`` iterations without convergence.
    ``diverged``
        The residual norm exceeded ``divergence_factor`` times the first one.
    ``line_search_failed``
        The backtracking line search went below ``min_step`` without decrease (stalled).
    ``non_finite``
        Non-finite residual or linear-solve values (or the problem raised an ``ArithmeticError``
        / ``LinAlgError``).
    ``rejected``
        The caller's ``reject`` hook refused an iterate (a caller may name this status
        otherwise with ``NewtonKrylov.reject_status``, e.g. ``"collapsed"``).
    """

    CONVERGED = "converged", "the residual norm reached tol (or the step criterion held)", True
    MAX_ITER = "max_iter", "max_iter iterations without convergence", False
    DIVERGED = "diverged", "the residual exceeded divergence_factor times the first one", False
    LINE_SEARCH_FAILED = "line_search_failed", "the line search went below min_step without decrease", False
    NON_FINITE = "non_finite", "non-finite residual or linear-solve values", False
    REJECTED = "rejected", "the reject hook refused an iterate", False

    def __repr__(self):
        return repr(self.value)


#: what each :class:`NewtonStatus` means (a result's ``message`` adds the numbers)
NEWTON_MESSAGES = {s: s.message for s in NewtonStatus}


@dataclass
class NewtonResult:
    """Outcome of a Newton solve (:meth:`NewtonKrylov.solve`, :func:`newton`,
    ``nanoptera.waves.newton_krylov``).

    Attributes
    ----------
    u : ndarray
        Last accepted iterate (the solution when ``converged``).
    residual_norms : ndarray
        The convergence norm (``NewtonKrylov.norm``; with the arclength constraint
        ``hypot(norm, N)``) before each iteration and after the last one; a failed line search
        repeats the last value.
    converged : bool
        ``status == "converged"``.
    n_newton, n_krylov : int
        Newton iterations (a failed line search counts its iteration) and GMRES iterations (all
        solves together).
    status : NewtonStatus or str
        See :class:`NewtonStatus`; the reject hook's ``reject_status`` when that fired.
    message : str
        What happened, with the numbers (iterations, residual, tolerance).
    params : dict
        Parameter values at ``u`` (the bordered corrector changes the continuation parameter).
    wall_s : float
        Wall time of the solve.
    """

    u: np.ndarray
    residual_norms: np.ndarray
    converged: bool
    n_newton: int
    n_krylov: int
    status: str
    message: str
    params: Dict[str, float] = field(default_factory=dict)
    wall_s: float = 0.0
    #: linear solves (GMRES) that stopped above their tolerance, and the worst relative
    #: residual they reached (NaN when every solve converged)
    n_linear_failed: int = 0
    linear_residual: float = math.nan

    @property
    def residual_norm(self) -> float:
        """The last residual norm (NaN if none was computed)."""
        return float(self.residual_norms[-1]) if len(self.residual_norms) else math.nan

    @property
    def residual(self) -> float:
        """Deprecated name of :attr:`residual_norm`."""
        warnings.warn("NewtonResult.residual is deprecated; use NewtonResult.residual_norm",
                      DeprecationWarning, stacklevel=2)
        return self.residual_norm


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


def bordered_jacobian(problem, u, p, param, row_u, row_lam, theta, *,
                      precondition: bool = True) -> _linalg.Operator:
    """``[[J, F_param], [theta <row_u, .>, (1-theta) row_lam]]`` at ``(u, p)``, preconditioned
    (bordering preconditioner on ``problem.precondition`` unless ``precondition=False``)."""
    J = _linalg.jacobian_operator(problem, u, p, precondition=precondition)
    Fp = np.asarray(problem.dres_dp(u, p, param), dtype=float)
    return _linalg.bordered(J, Fp, lambda v: theta * float(problem.inner(row_u, v)),
                            (1 - theta) * row_lam)


def _check_bool(name, value):
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False; got {value!r}")


@dataclass(frozen=True)
class NewtonKrylov:
    """Newton–Krylov with GMRES (frozen, validated; vary with ``dataclasses.replace``).

    Tolerances and budgets come from :class:`~continuation.options.NewtonOptions` (``tol``,
    ``max_iter``, ``krylov_rtol``, ``krylov_maxiter``, ``krylov_restart``, ``linear_solver``,
    ``divergence_factor``, ``step_tol``); this object chooses the strategy.

    Parameters
    ----------
    forcing : {"fixed", "eisenstat-walker"}
        GMRES relative tolerance ``eta_k`` of step ``k``: ``"fixed"``, ``eta_k = krylov_rtol``;
        ``"eisenstat-walker"`` (choice 2, gamma = 0.9, alpha = 2):
        ``eta_k = 0.9 (r_k / r_{k-1})^2``, safeguarded by ``0.9 eta_{k-1}^2`` when that exceeds
        0.1, capped at ``eta_max = krylov_rtol`` and floored at ``0.1 tol / r_k`` (no solve far
        below what the target needs), ``r_k`` the convergence norm.
    line_search : bool
        Backtracking (step halved) until the Armijo condition
        ``m(x + a dx) <= (1 - 1e-4 a) m(x)`` holds for the merit ``m = sqrt(inner(F, F) + N^2)``
        (the problem's norm, whatever ``norm`` is); below ``min_step`` the solve stops with
        status ``line_search_failed``, the iterate unchanged.
    min_step : float in (0, 1)
        Smallest line-search step.
    norm : callable or None
        ``norm(F, u) -> float``, the convergence norm compared with ``tol`` (e.g. a relative
        sup norm); None: ``sqrt(inner(F, F))``. With the arclength constraint the norm is
        ``hypot(norm(F, u), N)``.
    reject : callable or None
        ``reject(u, p) -> str or None``, called on every accepted iterate (the first and the
        converged one included, whichever criterion converged it; line-search trials are not
        iterates until accepted): a non-empty string stops the solve with status
        ``reject_status`` and that string in the message (e.g. nanoptera's collapse-to-zero
        check), so a solve never converges onto an iterate the hook refuses.
    reject_status : str
        Status of a rejected solve (``"rejected"``; not the name of another status).
    precondition : bool
        Use ``problem.precondition`` when the problem has one.
    verify_krylov : bool
        GMRES recomputes the true linear residual after a cycle that converged by its Givens
        estimate (see :func:`continuation.gmres`); off, it trusts the estimate (a Newton
        iteration that checks its residual anyway saves one operator application per solve).

    Examples
    --------
    >>> class Sqrt:
    ...     def residual(self, u, p): return u**2 - p["a"]
    ...     def jvp(self, u, p, v): return 2*u*v
    ...     def dres_dp(self, u, p, name): return -np.ones_like(u)
    ...     def inner(self, a, b): return float(np.dot(a, b))
    >>> nk = NewtonKrylov(forcing="eisenstat-walker", line_search=True)
    >>> r = nk.solve(Sqrt(), np.array([1.0]), {"a": 2.0}, NewtonOptions(tol=1e-12, krylov_rtol=0.1))
    >>> r.status, round(float(r.u[0]), 12)
    ('converged', 1.414213562373)
    """

    forcing: str = "fixed"
    line_search: bool = False
    min_step: float = 1.0 / 256
    norm: Optional[Callable[[np.ndarray, np.ndarray], float]] = None
    reject: Optional[Callable[[np.ndarray, Mapping[str, float]], Optional[str]]] = None
    reject_status: str = "rejected"
    precondition: bool = True
    verify_krylov: bool = True

    #: Armijo constant of the line search
    armijo: ClassVar[float] = 1e-4
    #: Eisenstat–Walker choice 2 constants (gamma, alpha)
    ew_gamma: ClassVar[float] = 0.9
    ew_alpha: ClassVar[float] = 2.0

    def __post_init__(self):
        if self.forcing not in FORCINGS:
            raise ValueError(f"forcing must be one of {list(FORCINGS)}; got {self.forcing!r}")
        _check_bool("line_search", self.line_search)
        try:
            ok = 0.0 < float(self.min_step) < 1.0
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise ValueError(f"min_step must be in (0, 1); got {self.min_step!r}")
        for name in ("norm", "reject"):
            f = getattr(self, name)
            if f is not None and not callable(f):
                raise ValueError(f"{name} must be a callable or None; got {f!r}")
        others = {s.value for s in NewtonStatus} - {NewtonStatus.REJECTED.value}
        rs = self.reject_status
        if not isinstance(rs, str) or not rs.isidentifier() or rs in others:
            raise ValueError(f"reject_status must be an identifier other than {sorted(others)}; "
                             f"got {rs!r}")
        if rs == NewtonStatus.REJECTED.value:
            object.__setattr__(self, "reject_status", NewtonStatus.REJECTED)
        _check_bool("precondition", self.precondition)
        _check_bool("verify_krylov", self.verify_krylov)

    def _eta(self, norms, eta_prev, options: NewtonOptions) -> float:
        """The GMRES relative tolerance of the next step (see ``forcing``)."""
        eta_max = options.krylov_rtol
        if self.forcing == "fixed" or len(norms) < 2:
            return eta_max
        eta = self.ew_gamma * (norms[-1] / norms[-2]) ** self.ew_alpha
        safeguard = self.ew_gamma * eta_prev ** self.ew_alpha
        if safeguard > 0.1:
            eta = max(eta, safeguard)
        eta = min(eta_max, max(eta, 1e-14))
        eta = max(eta, 0.1 * options.tol / max(norms[-1], 1e-300))
        return min(eta, eta_max)

    def solve(self, problem, u, p, options: NewtonOptions = NewtonOptions(), *,
              param: str | None = None, constraint: Optional[Arclength] = None,
              min_iter: int = 0) -> NewtonResult:
        """Solve ``F(u, p) = 0`` (with ``constraint``: the bordered system) from ``u``.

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
            :class:`Arclength`) closes the system (the bordered corrector of continuation).
        min_iter : int
            Newton iterations done even if the first residual is below ``tol`` (the location of
            special points uses 1, so that a predictor is always corrected); in
            ``[0, options.max_iter]``.

        Returns
        -------
        NewtonResult
            Never raises on numerical failure: see ``status`` and ``message``.
        """
        t0 = time.perf_counter()
        if not isinstance(options, NewtonOptions):
            raise ValueError(f"options must be a NewtonOptions; got {type(options).__name__}")
        min_iter = _checks.integer("min_iter", min_iter, 0, options.max_iter)
        if constraint is not None and not isinstance(constraint, Arclength):
            raise ValueError(f"constraint must be an Arclength or None; got {constraint!r}")
        u = np.array(u, dtype=float, copy=True)
        p = {str(k): float(v) for k, v in dict(p).items()}
        if constraint is not None and param not in p:
            raise ValueError(f"param must be one of {sorted(p)}; got {param!r}")
        return _Solve(self, problem, options, param, constraint, t0).run(u, p, min_iter)


class _Solve:
    """One run of :meth:`NewtonKrylov.solve`: the residual evaluation, the linear step, the line
    search, the step criterion, and the work counted on the way (residual norms, GMRES
    iterations, the linear solves that stopped above their tolerance)."""

    def __init__(self, method: NewtonKrylov, problem, options: NewtonOptions, param, constraint,
                 t0: float):
        self.method, self.pb, self.opt = method, problem, options
        self.param, self.constraint, self.t0 = param, constraint, t0
        self.bordered = constraint is not None
        self.need_merit = method.norm is None or method.line_search   # the problem's norm of F
        self.raised = []                  # the numerical errors the residual raised
        self.norms = []
        self.n_krylov = 0
        self.n_lin_failed, self.worst_lin = 0, 0.0   # linear solves above tolerance, worst one

    def evaluate(self, u, p):
        """``(F, N, convergence norm, merit)`` at ``(u, p)``; NaN norms if the problem raised one
        of the numerical errors (``_linalg.NUMERICAL_ERRORS``)."""
        try:
            F = np.asarray(self.pb.residual(u, p), dtype=float)
            N = self.constraint.value(self.pb, u, p[self.param]) if self.bordered else 0.0
            merit = math.hypot(_norm(self.pb, F), N) if self.need_merit else math.nan
            user = self.method.norm
            rn = merit if user is None else math.hypot(float(user(F, u)), N)
            return F, N, rn, merit
        except _linalg.NUMERICAL_ERRORS as e:
            self.raised.append(f"{type(e).__name__}: {e}")
            return None, math.nan, math.nan, math.nan

    def result(self, u, p, status, it, message) -> NewtonResult:
        if status != NewtonStatus.CONVERGED and self.n_lin_failed:
            message += _linear_hint(self.n_lin_failed, self.worst_lin, self.opt)
        return NewtonResult(u, np.array(self.norms), status == NewtonStatus.CONVERGED, it,
                            self.n_krylov, status, message, p, time.perf_counter() - self.t0,
                            self.n_lin_failed, self.worst_lin if self.n_lin_failed else math.nan)

    def rejected(self, u, p, it):
        """The result of a refused iterate ``it``, or None (no hook, or it accepts)."""
        why = self.method.reject(u, p) if self.method.reject is not None else None
        if why:
            return self.result(u, p, self.method.reject_status, it, f"iterate {it} rejected: {why}")
        return None

    def stopped(self, u, p, rn, it, min_iter):
        """The result if the iterate ``it`` ends the solve (non-finite, rejected, converged,
        diverged), else None."""
        opt = self.opt
        if not math.isfinite(rn):
            return self.result(u, p, NewtonStatus.NON_FINITE, it, "non-finite residual" + (
                f" (the residual raised {self.raised[-1]})" if self.raised else ""))
        # the hook sees every accepted iterate, the converged one included (a full or
        # line-search step onto a refused root must not come back as "converged")
        refused = self.rejected(u, p, it)
        if refused is not None:
            return refused
        if rn <= opt.tol and it >= min_iter:
            return self.result(u, p, NewtonStatus.CONVERGED, it,
                               f"converged in {it} iterations (residual {rn:.3g})")
        if rn > opt.divergence_factor * self.norms[0]:
            return self.result(u, p, NewtonStatus.DIVERGED, it, f"diverged: residual {rn:.3g} > "
                               f"{opt.divergence_factor:g} x {self.norms[0]:.3g}")
        return None

    def linear_step(self, u, p, F, N, eta):
        """``(dx, rel)``: the Newton step from GMRES to relative tolerance ``eta`` and its
        relative linear residual."""
        c, method = self.constraint, self.method
        if self.bordered:
            A = bordered_jacobian(self.pb, u, p, self.param, c.d_u, c.d_lam, c.theta,
                                  precondition=method.precondition)
            rhs = np.concatenate([-F, [-N]])
        else:
            A = _linalg.jacobian_operator(self.pb, u, p, precondition=method.precondition)
            rhs = -F
        dx, kit, lin_ok, rel = _linalg.solve(A, rhs, self.opt, rtol=eta,
                                             verify_residual=method.verify_krylov)
        self.n_krylov += kit
        if not lin_ok and math.isfinite(rel):
            self.n_lin_failed += 1
            self.worst_lin = max(self.worst_lin, rel)
        return dx, rel

    def line_search(self, u, p, dx, merit):
        """``(alpha, u_new, p_new, (F, N, rn, merit) there)`` of the step ``alpha dx``: the full
        step, or (line search) the first of ``alpha = 1, 1/2, ...`` with Armijo decrease of the
        merit; ``alpha`` None if that went below ``min_step``."""
        method, n = self.method, u.size
        alpha = 1.0
        while True:
            u_new = u + dx[:n] if alpha == 1.0 else u + alpha * dx[:n]
            p_new = dict(p)
            if self.bordered:
                p_new[self.param] = p[self.param] + alpha * float(dx[-1])
            ev = self.evaluate(u_new, p_new)
            if not method.line_search or (math.isfinite(ev[3])
                                          and ev[3] <= (1 - method.armijo * alpha) * merit):
                return alpha, u_new, p_new, ev
            alpha *= 0.5
            if alpha < method.min_step:
                return None, u, p, None

    def short_step(self, u, p, dx, alpha) -> bool:
        """Whether the step ``alpha dx`` onto ``(u, p)`` is below ``step_tol (1 + |x|)``."""
        n = u.size
        step2 = alpha * alpha * float(self.pb.inner(dx[:n], dx[:n]))
        size2 = float(self.pb.inner(u, u))
        if self.bordered:
            step2 += (alpha * float(dx[-1])) ** 2
            size2 += p[self.param] ** 2
        return math.sqrt(max(step2, 0.0)) <= self.opt.step_tol * (1.0 + math.sqrt(max(size2, 0.0)))

    def run(self, u, p, min_iter: int) -> NewtonResult:
        opt, norms = self.opt, self.norms
        eta = opt.krylov_rtol
        F, N, rn, merit = self.evaluate(u, p)
        for it in range(opt.max_iter + 1):
            norms.append(rn)
            end = self.stopped(u, p, rn, it, min_iter)
            if end is not None:
                return end
            if it == opt.max_iter:
                break
            eta = self.method._eta(norms, eta, opt)
            dx, rel = self.linear_step(u, p, F, N, eta)
            if not np.all(np.isfinite(dx)):
                return self.result(u, p, NewtonStatus.NON_FINITE, it,
                                   "linear solve gave non-finite values (singular Jacobian?)")
            alpha, u, p, ev = self.line_search(u, p, dx, merit)
            if alpha is None:
                norms.append(rn)
                return self.result(u, p, NewtonStatus.LINE_SEARCH_FAILED, it + 1,
                                   f"line search could not reduce the residual {merit:.3g} (step "
                                   f"below min_step {self.method.min_step:g}) at iteration {it + 1}")
            F, N, rn, merit = ev
            # step criterion (roundoff floor of the residual): a short step counts only if it is a
            # Newton step, i.e. the linear solve reduced the linearized residual (rel <= 1/2); a
            # stalled Krylov solve also gives a short step, and must not be taken for convergence
            if (opt.step_tol > 0 and rel <= 0.5 and math.isfinite(rn)
                    and rn <= max(1e3 * opt.tol, norms[0]) and it + 1 >= min_iter
                    and self.short_step(u, p, dx, alpha)):
                norms.append(rn)
                refused = self.rejected(u, p, it + 1)
                if refused is not None:
                    return refused
                return self.result(u, p, NewtonStatus.CONVERGED, it + 1, f"converged in {it + 1} "
                                   f"iterations by the step criterion (residual {rn:.3g})")
        return self.result(u, p, NewtonStatus.MAX_ITER, opt.max_iter,
                           f"not converged in {opt.max_iter} iterations "
                           f"(residual {norms[-1]:.3g} > tol {opt.tol:g})")


def _linear_hint(n_failed: int, worst: float, options: NewtonOptions) -> str:
    """The message part naming an unconverged linear solver and what to try."""
    return ("; " + linear_failure(worst, options)
            + (f" ({n_failed} linear solves above tolerance)" if n_failed > 1 else ""))


def linear_failure(rel: float, options: NewtonOptions) -> str:
    """One sentence: GMRES stopped at relative residual ``rel``, and the remedies."""
    return (f"the linear solver did not converge: GMRES reached relative residual {rel:.2g} "
            f"(krylov_rtol {options.krylov_rtol:g}) within krylov_maxiter="
            f"{options.krylov_maxiter}, krylov_restart={options.krylov_restart}; try a "
            f"preconditioner (problem.precondition), a larger krylov_restart or krylov_maxiter, "
            f"or linear_solver='dense' for small problems")


#: the continuation corrector: fixed forcing, full steps, the problem's norm
_CORRECTOR = NewtonKrylov()


def newton(problem, u, p, options: NewtonOptions = NewtonOptions(), *, param: str | None = None,
           constraint: Optional[Arclength] = None, min_iter: int = 0,
           method: Optional[NewtonKrylov] = None) -> NewtonResult:
    """Solve ``F(u, p) = 0`` by Newton–Krylov: ``(method or NewtonKrylov()).solve(...)``.

    Parameters
    ----------
    problem, u, p, options, param, constraint, min_iter :
        As in :meth:`NewtonKrylov.solve`.
    method : NewtonKrylov, optional
        The strategy; default ``NewtonKrylov()`` (fixed forcing ``krylov_rtol``, full Newton
        steps, convergence in ``sqrt(inner(F, F))``): the continuation corrector.

    Returns
    -------
    NewtonResult

    Examples
    --------
    The circle ``u^2 + p^2 = 1`` of :mod:`continuation.examples` at ``p = 0.6``:

    >>> from continuation.examples import Circle
    >>> r = newton(Circle(), np.array([1.0]), {"p": 0.6})
    >>> r.converged, r.status, round(float(r.u[0]), 12)
    (True, 'converged', 0.8)
    """
    if method is None:
        method = _CORRECTOR
    elif not isinstance(method, NewtonKrylov):
        raise ValueError(f"method must be a NewtonKrylov; got {type(method).__name__}")
    return method.solve(problem, u, p, options, param=param, constraint=constraint,
                        min_iter=min_iter)
