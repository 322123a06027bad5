"""Running an extended (two-parameter) problem through the driver: the start, the wrapped
monitors and events of the base problem, the checks of the algorithm and options."""
from __future__ import annotations

import numpy as np

from .algorithms import check_algorithm
from .branch import Branch, Status
from .driver import continuation
from .events import Event
from .newton import newton
from .options import ContinuationOptions


class _Extended:
    """What every extended (two-parameter) system shares: the base problem ``pb``, the
    parameter ``param`` that became an unknown (the last entry of ``U``), the relative
    difference step ``eps`` and the base preconditioner on a ``u`` block.

    An extended system is a :class:`~continuation.Problem` in ``U`` with, besides, ``split(U)``
    (its blocks), ``join(...)`` (the inverse) and ``full(lam, p)`` (the base problem's
    parameters at ``U[-1] = lam``): :class:`~continuation.FoldProblem`,
    :class:`~continuation.CrossingCurveProblem` and :class:`~continuation.ExtremumCurveProblem`.
    :func:`run_extended` runs any of them through the driver."""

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


def wrap(fns: dict, ext, n):
    """Monitors/events of the base problem evaluated on the extended unknown."""
    return {k: (lambda U, p, f=f: float(f(U[:n], ext.full(U[-1], p)))) for k, f in fns.items()}


def check_run(algorithm, options):
    """The driver's own checks of ``algorithm`` and ``options``, before any extended work."""
    check_algorithm(algorithm)
    if not isinstance(options, ContinuationOptions):
        raise ValueError(f"options must be a ContinuationOptions; got {type(options).__name__}")


def run_extended(ext, U0, p_free, param, free_param, n, algorithm, options, monitors, events,
                  callback, what):
    if free_param == param:
        raise ValueError(f"free_param must differ from param {param!r}")
    if free_param not in p_free:
        raise ValueError(f"free_param must be one of {sorted(p_free)}; got {free_param!r}")
    r = newton(ext, U0, p_free, options.newton)
    if not r.converged:
        b = Branch(free_param, p_free)
        b.status, b.message = Status.START_FAILED, f"{what}: start did not converge: {r.message}"
        return b
    mons = {param: (lambda U, p: float(U[-1]))}
    mons.update(wrap(dict(monitors or {}), ext, n))
    evs = [Event(e.name, (lambda U, p, f=e.fn: float(f(U[:n], ext.full(U[-1], p)))), e.kind,
                 e.level, e.stop, e.fd_step) for e in events]
    br = continuation(ext, r.u, p_free, free_param, algorithm=algorithm, options=options,
                      monitors=mons, events=evs, callback=callback)
    br.info["extended"] = what
    br.info["fold_param"] = param
    return br
