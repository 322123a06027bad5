"""Matrix-free linear algebra: restarted right-preconditioned GMRES and bordered operators.

A bordered operator extends ``K`` (size m, with approximate inverse ``K.psolve``) by one column
``b``, one linear row functional ``c`` and a corner ``d``::

    [K   b] [x]   [r  ]
    [c^T d] [t] = [rho]

Its preconditioner is the block elimination (bordering algorithm) with ``K.psolve`` in place of
``K^{-1}``: ``z1 = P r``, ``z2 = P b``, ``t = (rho - c(z1)) / (d - c(z2))``, ``x = z1 - t z2``;
it is exact when ``P = K^{-1}``, so the problem's preconditioner for the Jacobian carries over
to the arclength-augmented system (and, nested once more, to branch-point test systems).
"""
from __future__ import annotations

import math
from typing import Callable

import numpy as np
import scipy.linalg as sla

__all__ = ["Operator", "jacobian_operator", "bordered", "gmres", "solve", "dense_matrix",
           "NUMERICAL_ERRORS"]

#: Exceptions of a problem's functions that count as a numerical failure (a failed solve or
#: step), not as a bug: floating-point errors (``np.errstate(all="raise")``) and singular solves.
NUMERICAL_ERRORS = (ArithmeticError, np.linalg.LinAlgError)


class Operator:
    """A square linear operator of size ``n`` with ``matvec`` and an approximate inverse ``psolve``."""

    def __init__(self, n: int, matvec: Callable, psolve: Callable | None = None,
                 dense: Callable | None = None):
        self.n = int(n)
        self.matvec = matvec
        self.preconditioned = psolve is not None
        self.psolve = psolve if psolve is not None else (lambda r: r)
        #: optional ``dense() -> (n, n) array``, cheaper than ``n`` matvecs (see dense_matrix)
        self.dense = dense


def jacobian_operator(problem, u, p, *, precondition: bool = True) -> Operator:
    """``dF/du`` at ``(u, p)`` with the problem's ``precondition`` (none if it has none, or if
    ``precondition=False``).

    The products are ``problem.jacobian_operator(u, p)(v)`` when the problem has that optional
    method (the u-dependent work of the jvp done once per Newton step), else
    ``problem.jvp(u, p, v)``. The dense matrix (``Operator.dense``, for the dense solver, tests
    and spectra) is the problem's optional ``jacobian(u, p)`` when it has one, else ``n`` jvps.
    """
    pre = getattr(problem, "precondition", None) if precondition else None
    psolve = None if pre is None else (lambda r: np.asarray(pre(u, p, r), dtype=float))
    make = getattr(problem, "jacobian_operator", None)
    if make is not None:
        J = make(u, p)
        matvec = lambda v: np.asarray(J(v), dtype=float)          # noqa: E731
    else:
        matvec = lambda v: np.asarray(problem.jvp(u, p, v), dtype=float)   # noqa: E731

    jac = getattr(problem, "jacobian", None)

    def dense():
        if jac is not None:
            return np.array(jac(u, p), dtype=float).reshape(u.size, u.size)
        M = np.empty((u.size, u.size))
        e = np.zeros(u.size)
        for j in range(u.size):
            e[j] = 1.0
            M[:, j] = matvec(e)
            e[j] = 0.0
        return M

    return Operator(u.size, matvec, psolve, dense)


def bordered(K: Operator, b: np.ndarray, c: Callable, d) -> Operator:
    """The operator ``[[K, b], [c^T, d]]`` (see the module docstring) with bordering preconditioner.

    Parameters
    ----------
    K : Operator
        Size ``m``, with its approximate inverse ``K.psolve``.
    b : ndarray, shape (m,) or (m, k)
        The border column(s).
    c : callable
        ``c(x)`` for ``x`` of size ``m``: a float (one border) or an array of ``k`` values.
    d : float or ndarray, shape (k, k)
        The corner.

    Returns
    -------
    Operator
        Of size ``m + k``; its ``psolve`` is the block elimination with ``K.psolve`` (block
        diagonal where the ``k x k`` Schur complement of the preconditioner is singular).
    """
    m = K.n
    B = np.asarray(b, dtype=float).reshape(m, -1)
    k = B.shape[1]
    D = np.asarray(d, dtype=float).reshape(k, k)

    def C(x):
        return np.asarray(c(x), dtype=float).reshape(k)

    cache = []                             # [Z, S^{-1}] once computed ([] before, [None] broken)

    def matvec(x):
        y = np.empty(m + k)
        y[:m] = K.matvec(x[:m]) + B @ x[m:]
        y[m:] = C(x[:m]) + D @ x[m:]
        return y

    def schur():
        if not cache:
            Z = np.column_stack([np.asarray(K.psolve(B[:, j]), dtype=float) for j in range(k)])
            S = D - np.column_stack([C(Z[:, j]) for j in range(k)])
            scale = np.abs(D).max() + np.abs(S - D).max() + 1e-300
            smin = (abs(S[0, 0]) if k == 1 else np.linalg.svd(S, compute_uv=False).min()) \
                if np.all(np.isfinite(S)) else 0.0
            # the k x k Schur complement is inverted once: psolve is then two products
            cache.extend([Z, np.linalg.inv(S)] if smin > 1e-13 * scale else [None])
        return cache

    def psolve(r):
        sc = schur()
        z1 = np.asarray(K.psolve(r[:m]), dtype=float)
        out = np.empty(m + k)
        if sc[0] is None:                  # bordering breaks down: fall back to block-diagonal
            out[:m] = z1
            diag = np.where(np.diag(D) != 0, np.diag(D), 1.0)
            out[m:] = r[m:] / diag
        else:
            Z, S_inv = sc
            t = S_inv @ (r[m:] - C(z1))
            out[:m] = z1 - Z @ t
            out[m:] = t
        return out

    def dense():
        M = np.empty((m + k, m + k))
        M[:m, :m] = K.dense()
        M[:m, m:] = B
        e = np.zeros(m)
        for j in range(m):
            e[j] = 1.0
            M[m:, j] = C(e)
            e[j] = 0.0
        M[m:, m:] = D
        return M

    return Operator(m + k, matvec, psolve, dense if K.dense is not None else None)


def gmres(A: Operator, rhs: np.ndarray, rtol: float, maxiter: int, restart: int,
          x0: np.ndarray | None = None, *, verify_residual: bool = True):
    """Right-preconditioned restarted GMRES (modified Gram–Schmidt, Givens rotations).

    Returns ``(x, iterations, converged, relative_residual)``; the residual is Euclidean and
    relative to ``||rhs||``. Each cycle ends by recomputing the true residual ``rhs - A x`` and
    restarts while it is above ``rtol`` (the Givens estimate can be optimistic in roundoff, which
    matters for the bordered solves that locate special points). With ``verify_residual=False``
    a cycle that reaches ``rtol`` by its Givens estimate returns that estimate without the
    extra ``A`` application (for callers whose Newton iteration checks the residual anyway).
    Non-finite operator or preconditioner values give ``x`` all NaN and a NaN residual.
    """
    rhs = np.asarray(rhs, dtype=float)
    n = rhs.size
    bnorm = math.sqrt(float(np.dot(rhs, rhs)))
    if bnorm == 0.0:
        return np.zeros(n), 0, True, 0.0
    target = rtol * bnorm
    if x0 is None:
        x = np.zeros(n)
        r = rhs.copy()
    else:
        x = np.array(x0, dtype=float)
        r = rhs - A.matvec(x)
    beta = math.sqrt(float(np.dot(r, r)))
    it = 0
    while True:
        if beta <= target or not math.isfinite(beta):
            return x, it, beta <= target, beta / bnorm
        if it >= maxiter:
            return x, it, False, beta / bnorm
        basis, H, g, k_done, converged, finite = _gmres_cycle(A, r, beta, min(restart, maxiter - it),
                                                              target)
        it += k_done
        if not finite:                 # non-finite operator or preconditioner values
            return np.full(n, np.nan), it, False, math.nan
        y = _triangular_solve(H, g, k_done)
        for k in range(k_done):
            x += y[k] * basis[k]
        if converged and not verify_residual:
            return x, it, True, abs(g[k_done]) / bnorm
        r = rhs - A.matvec(x)
        beta_new = math.sqrt(float(np.dot(r, r)))
        if k_done == 0 or beta_new > 0.9 * beta:   # breakdown or stagnation (roundoff floor)
            return x, it, beta_new <= target, beta_new / bnorm
        beta = beta_new


def _gmres_cycle(A: Operator, r, beta: float, m: int, target: float):
    """One GMRES cycle of at most ``m`` Arnoldi steps from the residual ``r`` (norm ``beta``):
    ``(basis, H, g, k_done, converged, finite)``, the basis of the update (``x += sum y_k
    basis_k``: the Krylov vectors, or their preconditioned images), the triangularized
    Hessenberg matrix and rotated right-hand side (``|g[k_done]|`` the residual estimate), the
    steps done, whether the estimate reached ``target``, and False if a value was not finite."""
    H = np.zeros((m + 1, m))
    cs = [0.0] * m       # the rotations, as Python floats (:func:`_givens`)
    sn = [0.0] * m
    g = np.zeros(m + 1)
    g[0] = beta
    V = [r / beta]       # Krylov basis, grown one vector per iteration (no m x n block)
    Z = [] if A.preconditioned else None   # preconditioned basis: x = x0 + sum y_k Z_k
    for k in range(m):
        if Z is None:
            w = np.array(A.matvec(V[k]), dtype=float)
        else:
            Z.append(np.asarray(A.psolve(V[k]), dtype=float))
            w = np.array(A.matvec(Z[k]), dtype=float)
        for j in range(k + 1):          # modified Gram-Schmidt
            h = float(np.dot(w, V[j]))
            if not math.isfinite(h):
                return V if Z is None else Z, H, g, k, False, False
            H[j, k] = h
            w -= h * V[j]
        hn = math.sqrt(float(np.dot(w, w)))
        if not math.isfinite(hn):
            return V if Z is None else Z, H, g, k, False, False
        H[k + 1, k] = hn
        if hn > 0:
            w *= 1.0 / hn
        V.append(w)
        _givens(H, cs, sn, g, k)
        if abs(g[k + 1]) <= target:
            return V if Z is None else Z, H, g, k + 1, True, True
        if H[k, k] == 0.0:
            return V if Z is None else Z, H, g, k + 1, False, True
    return V if Z is None else Z, H, g, m, False, True


def _givens(H, cs, sn, g, k: int) -> None:
    """Column ``k`` of ``H``: the earlier rotations applied, then the new one (into ``cs[k]``,
    ``sn[k]``) that zeroes ``H[k + 1, k]``, also applied to ``g``. (The column is rotated as
    Python floats, the same double-precision operations without an array access per entry.)"""
    col = H[:k + 2, k].tolist()
    for j in range(k):
        c, s, a, b = cs[j], sn[j], col[j], col[j + 1]
        col[j] = c * a + s * b
        col[j + 1] = -s * a + c * b
    a, b = col[k], col[k + 1]
    den = math.hypot(a, b)
    if den == 0.0:
        cs[k], sn[k] = 1.0, 0.0
    else:
        cs[k], sn[k] = a / den, b / den
    col[k], col[k + 1] = den, 0.0
    H[:k + 2, k] = col
    g[k + 1] = -sn[k] * g[k]
    g[k] = cs[k] * g[k]


def _triangular_solve(H, g, k: int) -> np.ndarray:
    """``y`` of the leading ``k x k`` upper-triangular block of ``H`` against ``g[:k]`` (least
    squares if a diagonal entry vanished)."""
    y = np.zeros(k)
    if not k:
        return y
    Hk = H[:k, :k]
    diag = [Hk[j, j] for j in range(k)]
    if not all(d != 0.0 for d in diag):
        return np.linalg.lstsq(Hk, g[:k], rcond=None)[0]
    if k > 8:
        return sla.solve_triangular(Hk, g[:k], check_finite=False)
    for j in range(k - 1, -1, -1):      # back substitution: cheaper than a LAPACK call
        y[j] = (g[j] - float(Hk[j, j + 1:] @ y[j + 1:])) / diag[j]
    return y


def dense_matrix(A: Operator) -> np.ndarray:
    """Columns ``A @ e_j`` (``A.n`` matvecs, or the operator's own ``dense()``): for small
    problems only."""
    if A.dense is not None:
        return A.dense()
    M = np.empty((A.n, A.n))
    e = np.zeros(A.n)
    for j in range(A.n):
        e[j] = 1.0
        M[:, j] = A.matvec(e)
        e[j] = 0.0
    return M


def solve(A: Operator, rhs: np.ndarray, newton_options, x0=None, *, rtol: float | None = None,
          verify_residual: bool = True):
    """Solve ``A x = rhs`` with the method of ``newton_options.linear_solver``.

    GMRES runs to the relative tolerance ``rtol`` (default ``newton_options.krylov_rtol``; the
    Newton forcing term), with ``verify_residual`` passed on to :func:`gmres`.

    Returns ``(x, krylov_iterations, converged, relative_residual)``: ``x`` is all NaN when the
    operator produced non-finite values, the dense matrix is singular, or the operator or its
    preconditioner raised one of :data:`NUMERICAL_ERRORS`; the relative residual
    ``|rhs - A x| / |rhs|`` is GMRES's (0 for an exact dense solve, NaN on failure).
    """
    try:
        if newton_options.linear_solver == "dense":
            M = dense_matrix(A)
            if not np.isfinite(M).all():
                return np.full(A.n, np.nan), 0, False, math.nan
            x = np.linalg.solve(M, rhs)         # (LinAlgError for a singular M: failed)
            ok = bool(np.isfinite(x).all())
            return x, 0, ok, 0.0 if ok else math.nan
        return gmres(A, rhs, newton_options.krylov_rtol if rtol is None else rtol,
                     newton_options.krylov_maxiter, newton_options.krylov_restart, x0=x0,
                     verify_residual=verify_residual)
    except NUMERICAL_ERRORS:
        return np.full(A.n, np.nan), 0, False, math.nan
