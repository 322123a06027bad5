"""Two-parameter continuation: curves of folds and of user events in a parameter plane.

Both are ordinary continuation problems on an extended unknown, so the whole driver (step
control, test functions, events, milestones) applies to them.

* :class:`FoldProblem` – the standard extended system (Moore–Spence / Jepson) for a fold in
  ``param``, continued in a second parameter::

      F(u, lam) = 0,    J(u, lam) phi = 0,    <l, phi> - 1 = 0,      U = (u, phi, lam)

  matrix-free: its Jacobian applies ``J`` to ``v`` and ``w`` and the second derivative
  ``d/dε J(u + ε v, lam + ε dlam) phi`` by a central difference of ``jvp``. Preconditioner:
  the problem's on both ``u`` blocks. A fold of the fold curve in the free parameter is a cusp.
* :class:`EventCurveProblem` – ``F(u, lam) = 0`` and ``g(u, lam) = 0`` with ``U = (u, lam)``:
  for ``kind="crossing"`` ``g = fn - level``; for ``"minimum"``/``"maximum"`` ``g = d fn / d lam``
  along the one-parameter branch (``du/dlam = -J^{-1} F_lam`` from a Krylov solve), i.e. the
  locus of extrema. Derivatives of ``g`` by central differences.
"""
from __future__ import annotations

import math

import numpy as np

from . import _linalg
from .algorithms import PseudoArclength
from .branch import Branch, SpecialPoint, Status
from .driver import continuation
from .events import Event
from .newton import _norm, newton
from .options import ContinuationOptions, NewtonOptions

__all__ = ["FoldProblem", "EventCurveProblem", "continue_fold", "continue_event"]


class _Extended:
    """Shared plumbing: the base problem, the parameter that became an unknown, FD steps."""

    def __init__(self, problem, param: str, eps: float):
        self.pb, self.param, self.eps = problem, str(param), float(eps)
        self._pre = getattr(problem, "precondition", None)

    def full(self, lam, p):
        """The base problem's parameters: ``p`` with ``param`` set to ``lam``."""
        q = dict(p)
        q[self.param] = float(lam)
        return q

    def _step(self, x) -> float:
        return self.eps * max(1.0, float(np.max(np.abs(x))) if np.size(x) else 1.0)

    def _pre_u(self, u, q, r):
        return r if self._pre is None else np.asarray(self._pre(u, q, r), dtype=float)



class FoldProblem(_Extended):
    """Standard extended system for folds of ``problem`` in ``param`` (see module docstring).

    Parameters
    ----------
    problem : Problem
    param : str
        The fold parameter (an unknown: the last entry of ``U``).
    phi_ref : ndarray
        The normalization vector ``l`` (``<l, phi> = 1``), e.g. the null vector at the start.
    eps : float
        Relative step of the central differences for the second derivatives.
    """

    def __init__(self, problem, param, phi_ref, eps: float = 1e-6):
        super().__init__(problem, param, eps)
        ell = np.asarray(phi_ref, dtype=float)
        self.ell = ell / _norm(problem, ell)
        self.n = ell.size

    def split(self, U):
        """``U -> (u, phi, lam)``."""
        n = self.n
        return U[:n], U[n:2 * n], float(U[2 * n])

    def join(self, u, phi, lam):
        """``(u, phi, lam) -> U`` (inverse of :meth:`split`)."""
        return np.concatenate([u, phi, [lam]])

    def _dj(self, u, q, phi, v, dl, name=None):
        """Directional derivative of ``J(u, q) phi`` along ``(v, d q[param] = dl)`` (or along p[name])."""
        if name is not None:
            h = self._step(np.array([q[name]]))
            qp, qm = dict(q), dict(q)
            qp[name] += h
            qm[name] -= h
            return (np.asarray(self.pb.jvp(u, qp, phi)) - np.asarray(self.pb.jvp(u, qm, phi))) / (2 * h)
        nv = math.sqrt(max(float(self.pb.inner(v, v)), 0.0) + dl * dl)
        if nv == 0.0:
            return np.zeros_like(u)
        h = self._step(u) / nv
        qp, qm = dict(q), dict(q)
        qp[self.param] += h * dl
        qm[self.param] -= h * dl
        return (np.asarray(self.pb.jvp(u + h * v, qp, phi))
                - np.asarray(self.pb.jvp(u - h * v, qm, phi))) / (2 * h)

    def residual(self, U, p):
        """``(F, J phi, <l, phi> - 1)`` at ``U = (u, phi, lam)``."""
        u, phi, lam = self.split(U)
        q = self.full(lam, p)
        return np.concatenate([self.pb.residual(u, q), self.pb.jvp(u, q, phi),
                               [float(self.pb.inner(self.ell, phi)) - 1.0]])

    def jvp(self, U, p, V):
        """Extended Jacobian times ``V = (v, w, dlam)`` (second derivative by central difference)."""
        u, phi, lam = self.split(U)
        v, w, dl = self.split(V)
        q = self.full(lam, p)
        top = np.asarray(self.pb.jvp(u, q, v)) + np.asarray(self.pb.dres_dp(u, q, self.param)) * dl
        mid = self._dj(u, q, phi, v, dl) + np.asarray(self.pb.jvp(u, q, w))
        return np.concatenate([top, mid, [float(self.pb.inner(self.ell, w))]])

    def dres_dp(self, U, p, name):
        """Derivative of the extended residual in the free parameter ``name``."""
        u, phi, lam = self.split(U)
        q = self.full(lam, p)
        return np.concatenate([self.pb.dres_dp(u, q, name), self._dj(u, q, phi, None, 0.0, name),
                               [0.0]])

    def inner(self, A, B):
        """``inner(a_u, b_u) + inner(a_phi, b_phi) + a_lam b_lam``."""
        a_u, a_phi, a_l = self.split(A)
        b_u, b_phi, b_l = self.split(B)
        return float(self.pb.inner(a_u, b_u)) + float(self.pb.inner(a_phi, b_phi)) + a_l * b_l

    def precondition(self, U, p, R):
        """The base problem's preconditioner on both ``u`` blocks, identity on ``lam``."""
        u, _, lam = self.split(U)
        q = self.full(lam, p)
        r_u, r_phi, r_l = self.split(R)
        return self.join(self._pre_u(u, q, r_u), self._pre_u(u, q, r_phi), r_l)


class EventCurveProblem(_Extended):
    """``F(u, lam) = 0``, ``g(u, lam) = 0`` for an :class:`Event` (see module docstring).

    Parameters
    ----------
    problem : Problem
    event : Event
    param : str
        The parameter of the one-parameter branch (an unknown: the last entry of ``U``).
    eps : float
        Relative central-difference step for the derivatives of ``g``.
    newton_options : NewtonOptions
        Krylov settings of the inner solve for ``du/dlam`` (extremum events only).
    """

    def __init__(self, problem, event: Event, param, eps: float = 1e-6,
                 newton_options: NewtonOptions = NewtonOptions()):
        super().__init__(problem, param, eps)
        if not isinstance(event, Event):
            raise ValueError(f"event must be an Event; got {event!r}")
        self.event, self.nopt = event, newton_options

    def g(self, u, lam, p) -> float:
        """The event condition at ``(u, lam)``."""
        q = self.full(lam, p)
        ev = self.event
        if ev.kind == "crossing":
            return float(ev.fn(u, q)) - ev.level
        J = _linalg.jacobian_operator(self.pb, u, q)
        w, *_ = _linalg.solve(J, -np.asarray(self.pb.dres_dp(u, q, self.param), dtype=float), self.nopt)
        h = ev.fd_step
        return (float(ev.fn(u + h * w, self.full(lam + h, p)))
                - float(ev.fn(u - h * w, self.full(lam - h, p)))) / (2 * h)

    def residual(self, U, p):
        """``(F, g)`` at ``U = (u, lam)``."""
        u, lam = U[:-1], float(U[-1])
        return np.concatenate([self.pb.residual(u, self.full(lam, p)), [self.g(u, lam, p)]])

    def jvp(self, U, p, V):
        """Extended Jacobian times ``V = (v, dlam)`` (the ``g`` row by central difference)."""
        u, lam = U[:-1], float(U[-1])
        v, dl = V[:-1], float(V[-1])
        q = self.full(lam, p)
        top = np.asarray(self.pb.jvp(u, q, v)) + np.asarray(self.pb.dres_dp(u, q, self.param)) * dl
        nv = math.sqrt(max(float(self.pb.inner(v, v)), 0.0) + dl * dl)
        if nv == 0.0:
            dg = 0.0
        else:
            h = self._step(u) / nv
            dg = (self.g(u + h * v, lam + h * dl, p) - self.g(u - h * v, lam - h * dl, p)) / (2 * h)
        return np.concatenate([top, [dg]])

    def dres_dp(self, U, p, name):
        """Derivative of ``(F, g)`` in the free parameter ``name``."""
        u, lam = U[:-1], float(U[-1])
        q = self.full(lam, p)
        h = self._step(np.array([p[name]]))
        pp, pm = dict(p), dict(p)
        pp[name] += h
        pm[name] -= h
        dg = (self.g(u, lam, pp) - self.g(u, lam, pm)) / (2 * h)
        return np.concatenate([self.pb.dres_dp(u, q, name), [dg]])

    def inner(self, A, B):
        """``inner(a_u, b_u) + a_lam b_lam``."""
        return float(self.pb.inner(A[:-1], B[:-1])) + float(A[-1]) * float(B[-1])

    def precondition(self, U, p, R):
        """The base problem's preconditioner on ``u``, identity on ``lam``."""
        u, lam = U[:-1], float(U[-1])
        return np.concatenate([self._pre_u(u, self.full(lam, p), R[:-1]), [R[-1]]])


def _wrap(fns: dict, ext, n):
    """Monitors/events of the base problem evaluated on the extended unknown."""
    return {k: (lambda U, p, f=f: float(f(U[:n], ext.full(U[-1], p)))) for k, f in fns.items()}


def _run_extended(ext, U0, p_free, param, free_param, n, algorithm, options, monitors, events,
                  callback, what):
    if free_param == param:
        raise ValueError(f"free_param must differ from param {param!r}")
    if free_param not in p_free:
        raise ValueError(f"free_param must be one of {sorted(p_free)}; got {free_param!r}")
    r = newton(ext, U0, p_free, options.newton)
    if not r.converged:
        b = Branch(free_param, p_free)
        b.status, b.message = int(Status.START_FAILED), f"{what}: start did not converge: {r.message}"
        return b
    mons = {param: (lambda U, p: float(U[-1]))}
    mons.update(_wrap(dict(monitors or {}), ext, n))
    evs = [Event(e.name, (lambda U, p, f=e.fn: float(f(U[:n], ext.full(U[-1], p)))), e.kind,
                 e.level, e.stop, e.fd_step) for e in events]
    br = continuation(ext, r.u, p_free, free_param, algorithm=algorithm, options=options,
                      monitors=mons, events=evs, callback=callback)
    br.info["extended"] = what
    br.info["fold_param"] = param
    return br


def continue_fold(problem, fold: SpecialPoint, param: str, free_param: str, *,
                  algorithm=PseudoArclength(), options: ContinuationOptions = ContinuationOptions(),
                  monitors=None, events=(), callback=None) -> Branch:
    """Continue the fold ``fold`` (found in ``param``) as a curve in ``(param, free_param)``.

    Parameters
    ----------
    problem : Problem
    fold : SpecialPoint
        A ``kind="fold"`` point (its ``u``, ``params`` and tangent give the start; the tangent's
        ``u`` part is the null vector ``phi`` of ``J`` at the fold).
    param : str
        The fold parameter (becomes an unknown; recorded as the column ``param``).
    free_param : str
        The continuation parameter of the fold curve.
    algorithm, options, monitors, events, callback :
        As for :func:`continuation.continuation`; ``monitors``/``events`` are functions
        ``fn(u, p)`` of the base problem's solution and parameters.

    Returns
    -------
    Branch
        Of the :class:`FoldProblem`; solutions are ``U = (u, phi, lam)``
        (``FoldProblem.split``), ``branch[param]`` the fold parameter along the curve;
        folds of this branch are cusps.
    """
    if not isinstance(fold, SpecialPoint) or fold.u is None or fold.tangent_u is None:
        raise ValueError("fold must be a SpecialPoint with u and tangent_u (kind 'fold')")
    if param not in fold.params:
        raise ValueError(f"param must be one of {sorted(fold.params)}; got {param!r}")
    ext = FoldProblem(problem, param, fold.tangent_u)
    u = np.asarray(fold.u, dtype=float)
    U0 = ext.join(u, ext.ell, fold.params[param])
    p_free = {k: v for k, v in fold.params.items() if k != param}
    return _run_extended(ext, U0, p_free, param, free_param, u.size, algorithm, options,
                         monitors, events, callback, "fold")


def continue_event(problem, point: SpecialPoint, event: Event, param: str, free_param: str, *,
                   algorithm=PseudoArclength(), options: ContinuationOptions = ContinuationOptions(),
                   monitors=None, events=(), callback=None) -> Branch:
    """Continue a located event ``point`` as the curve ``event(u, p) = 0`` in ``(param, free_param)``.

    Parameters
    ----------
    problem : Problem
    point : SpecialPoint
        The located event (kind ``"event"``) from a branch in ``param``.
    event : Event
        The event that produced it (``"crossing"``: ``fn = level``; ``"minimum"``/``"maximum"``:
        the locus of extrema of ``fn`` along branches in ``param``).
    param, free_param : str
        As for :func:`continue_fold`.

    Returns
    -------
    Branch
        Of the :class:`EventCurveProblem`; solutions are ``U = (u, lam)``, ``branch[param]``
        the event parameter along the curve.
    """
    if not isinstance(point, SpecialPoint) or point.u is None:
        raise ValueError("point must be a SpecialPoint with u")
    if param not in point.params:
        raise ValueError(f"param must be one of {sorted(point.params)}; got {param!r}")
    ext = EventCurveProblem(problem, event, param, newton_options=options.newton)
    u = np.asarray(point.u, dtype=float)
    U0 = np.concatenate([u, [point.params[param]]])
    p_free = {k: v for k, v in point.params.items() if k != param}
    return _run_extended(ext, U0, p_free, param, free_param, u.size, algorithm, options,
                         monitors, events, callback, "event")
