"""Curves of folds in a parameter plane: :class:`FoldProblem` (the Moore–Spence / Jepson
extended system ``F(u, lam) = 0``, ``J(u, lam) phi = 0``, ``<l, phi> - 1 = 0`` in
``U = (u, phi, lam)``, matrix-free with the second derivative ``d/dε J(u + ε v, lam + ε dlam)
phi`` by a central difference of ``jvp``) and :func:`continue_fold`. A fold of the fold curve
in the free parameter is a cusp.
"""
from __future__ import annotations

import math

import numpy as np

from . import _checks
from ._extended import _Extended, check_run, run_extended
from .algorithms import PseudoArclength
from .branch import Branch, SpecialPoint
from .newton import _norm
from .options import ContinuationOptions

__all__ = ["FoldProblem", "continue_fold"]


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
        Relative step of the central differences for the second derivatives, in (0, 0.1).
    """

    def __init__(self, problem, param, phi_ref, eps: float = 1e-6):
        super().__init__(problem, param, _checks.real("eps", eps, 0.0, 0.1, lo_open=True,
                                                      hi_open=True))
        ell = np.asarray(phi_ref, dtype=float)
        nl = _norm(problem, ell) if np.all(np.isfinite(ell)) else math.nan
        if not (math.isfinite(nl) and nl > 0):
            raise ValueError(f"phi_ref must be a finite nonzero vector; got norm {nl!r}")
        self.ell = ell / nl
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
    check_run(algorithm, options)
    if not isinstance(fold, SpecialPoint) or fold.u is None or fold.tangent_u is None:
        raise ValueError("fold must be a SpecialPoint with u and tangent_u (kind 'fold')")
    if param not in fold.params:
        raise ValueError(f"param must be one of {sorted(fold.params)}; got {param!r}")
    ext = FoldProblem(problem, param, fold.tangent_u)
    u = np.asarray(fold.u, dtype=float)
    U0 = ext.join(u, ext.ell, fold.params[param])
    p_free = {k: v for k, v in fold.params.items() if k != param}
    return run_extended(ext, U0, p_free, param, free_param, u.size, algorithm, options,
                         monitors, events, callback, "fold")
