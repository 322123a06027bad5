"""Branch switching at a simple branch point.

At a simple branch point ``x* = (u*, p*)`` the augmented Jacobian ``[J, F_p]`` has a
two-dimensional kernel spanned by the tangent ``tau`` of the branch that was followed and a
second direction ``phi`` (theta-orthogonal to ``tau``), stored by the driver in
``SpecialPoint.data["null_u"], data["null_p"]`` (dense: smallest right singular vector of the
bordered Jacobian; matrix-free: ``V z`` of the block-bordered test, ``S z = 0``).

Switching is the *perturbation + orthogonal tangent* method: one pseudo-arclength corrector
from the predictor ``x* + ds phi`` on the hyperplane ``<x - x*, phi>_theta = ds``. The second
branch leaves ``x*`` along ``t2 = alpha tau + beta phi`` with ``beta != 0`` (else it would be the
first branch), so it crosses that hyperplane at distance ``O(ds / beta)`` while the first
branch meets it only at distance ``O(sqrt(ds))``; the corrector therefore lands on the second
branch for small ``ds``. (The algebraic branching equation, which needs second derivatives
and the left kernel vector, is not used.) A landing counts as the second branch when the
chord from ``x*`` makes an angle with ``tau`` that does not shrink when ``ds`` is halved (on the
first branch it is ``O(ds)``, its curvature; at least ``sin = 0.045``, about 2.6 degrees). The
step is halved until that holds, then the ordinary driver continues from there.
"""
from __future__ import annotations

import math

import numpy as np

from .algorithms import PseudoArclength
from .branch import Branch, SpecialPoint, Status
from .driver import continuation
from .newton import Arclength, newton
from .options import ContinuationOptions

__all__ = ["switch_branch"]


def switch_branch(problem, bp: SpecialPoint, param: str, *, ds: float | None = None,
                  direction: int | None = None, algorithm=PseudoArclength(),
                  options: ContinuationOptions = ContinuationOptions(),
                  monitors=None, events=(), callback=None) -> Branch:
    """Continue the second branch through the simple branch point ``bp``.

    Parameters
    ----------
    problem : Problem
    bp : SpecialPoint
        A ``kind="bp"`` special point from a Branch (it carries ``u``, ``params`` and the kernel
        direction in ``data``).
    param : str
        The continuation parameter of the branch ``bp`` was found on.
    ds : float, optional
        Size of the switching step (default ``options.ds``); without ``direction`` its sign
        chooses the side of the second branch (along ``+phi`` or ``-phi``).
    direction : {+1, -1}, optional
        The side of the second branch: along ``+phi`` or ``-phi``, where the null vector
        ``phi = (data["null_u"], data["null_p"])`` is oriented deterministically by the driver:
        its first ``u``-component of magnitude at least ``1e-3`` times its largest is positive
        (so ``direction=+1`` starts with that component of ``u - u*`` growing). Given, it
        overrides the sign of ``ds``.
    algorithm, options, monitors, events, callback :
        As for :func:`continuation.continuation`, used for the new branch.

    Returns
    -------
    Branch
        The second branch, starting at the first point past ``bp`` (status ``START_FAILED``
        when no switching step converged).

    Examples
    --------
    Pitchfork ``F = p u - u^3``: the trivial branch ``u = 0`` has a branch point at ``p = 0``;
    the second branch is ``u^2 = p``.

    >>> import numpy as np
    >>> from continuation import continuation, switch_branch, ContinuationOptions
    >>> class Pitchfork:
    ...     def residual(self, u, p): return p["p"]*u - u**3
    ...     def jvp(self, u, p, v): return (p["p"] - 3*u**2)*v
    ...     def dres_dp(self, u, p, name): return u.copy()
    ...     def inner(self, a, b): return float(np.dot(a, b))
    >>> opts = ContinuationOptions(ds=0.05, ds_max=0.1, max_steps=40, p_max=1.0)
    >>> trivial = continuation(Pitchfork(), [0.0], {"p": -0.5}, "p", options=opts)
    >>> bp = trivial.branch_points[0]
    >>> second = switch_branch(Pitchfork(), bp, "p", options=opts)
    >>> bool(np.allclose(second.solution(-1)**2, second["p"][-1]))
    True
    """
    h, phi_u, phi_p = _switching_step(bp, param, ds, direction, options)
    landing = _Landing(problem, bp, param, phi_u, phi_p, getattr(algorithm, "theta", 0.5),
                       options.newton, getattr(algorithm, "corrector", None))
    while h >= options.ds_min:
        got = landing.at(h)
        # on the second branch the chord's angle to the first tangent stays O(1) as h halves;
        # a landing back on the first branch has an angle O(h) (its curvature): it halves too
        if got is not None and got[4] > 0.045:
            half = landing.at(0.5 * h)
            if half is not None and half[4] > 0.75 * got[4]:
                r, du, dl, nrm, _ = got
                return continuation(problem, r.u, r.params, param, algorithm=algorithm,
                                    options=options, monitors=monitors, events=events,
                                    callback=callback, initial_tangent=(du / nrm, dl / nrm))
        h *= 0.5
    p_star, last = dict(bp.params), landing.results
    b = Branch(param, p_star)
    b.status = Status.START_FAILED
    b.message = ("branch switching failed: no corrector converged onto a second branch for "
                 f"ds down to ds_min={options.ds_min:g}")
    if last:
        b.message += f" (last corrector: {last[-1].message})"
    return b


def _switching_step(bp, param: str, ds, direction, options):
    """The checked inputs as ``(h, phi_u, phi_p)``: the step size ``|ds|`` (``options.ds`` if
    None) and the kernel direction oriented to the chosen side (``direction``, else the sign of
    ``ds``)."""
    if not isinstance(bp, SpecialPoint) or "null_u" not in bp.data:
        raise ValueError("bp must be a SpecialPoint of kind 'bp' carrying data['null_u'], data['null_p']")
    if param not in bp.params:
        raise ValueError(f"param must be one of {sorted(bp.params)}; got {param!r}")
    if not isinstance(options, ContinuationOptions):
        raise ValueError(f"options must be a ContinuationOptions; got {type(options).__name__}")
    h = options.ds if ds is None else float(ds)
    if not math.isfinite(h) or h == 0:
        raise ValueError(f"ds must be a non-zero finite number; got {ds!r}")
    if direction is not None:
        if direction not in (1, -1) or isinstance(direction, bool):
            raise ValueError(f"direction must be +1, -1 or None; got {direction!r}")
        h = direction * abs(h)
    sign = math.copysign(1.0, h)
    return abs(h), np.asarray(bp.data["null_u"], dtype=float) * sign, float(bp.data["null_p"]) * sign


class _Landing:
    """The switching corrector from the branch point ``x*`` along ``phi`` (the module
    docstring); ``results`` keeps every Newton result."""

    def __init__(self, problem, bp, param, phi_u, phi_p, theta, newton_options, corrector):
        self.pb, self.param, self.phi_u, self.phi_p, self.theta = problem, param, phi_u, phi_p, theta
        self.newton_options, self.corrector = newton_options, corrector
        self.u_star, self.p_star = np.asarray(bp.u, dtype=float), dict(bp.params)
        self.lam_star = self.p_star[param]
        self.t_u = bp.tangent_u if bp.tangent_u is not None else np.zeros_like(self.u_star)
        self.t_p = bp.tangent_p if math.isfinite(bp.tangent_p) else 0.0
        self.results = []

    def at(self, h):
        """Corrected point on ``<x - x*, phi>_theta = h`` -> ``(r, du, dl, nrm, perp)`` or None;
        ``perp`` is the part of the unit chord ``x - x*`` orthogonal to the first tangent."""
        theta, param, lam_star = self.theta, self.param, self.lam_star
        con = Arclength(self.u_star, lam_star, self.phi_u, self.phi_p, h, theta)
        p_guess = dict(self.p_star)
        p_guess[param] = lam_star + h * self.phi_p
        r = newton(self.pb, self.u_star + h * self.phi_u, p_guess, self.newton_options,
                   param=param, constraint=con, method=self.corrector)
        self.results.append(r)
        if not r.converged:
            return None
        du, dl = r.u - self.u_star, r.params[param] - lam_star
        inner = self.pb.inner
        nrm = math.sqrt(theta * float(inner(du, du)) + (1 - theta) * dl * dl)
        along = abs(theta * float(inner(du, self.t_u)) + (1 - theta) * dl * self.t_p) / nrm
        return r, du, dl, nrm, math.sqrt(max(1.0 - along * along, 0.0))
