"""The derivatives that the two-parameter extended systems take by differences or by the
complex step: the steps (each comment says what it trades, truncation against roundoff), the
relative step of a point made of blocks (:func:`_rel_step`), and :class:`EventDerivative`, the
derivative of an event function along a direction of ``(u, lam)``.
"""
from __future__ import annotations

import math
import warnings

import numpy as np

#: Relative step ``hb`` of the central differences along the tangent ``t`` of exact ``jvp`` /
#: ``dres_dp`` (second derivatives of ``F``, extremum kinds): linear in ``V``, so the step only
#: trades truncation ``hb^2`` (a Jacobian error: the Newton rate) against roundoff
#: ``eps_mach / hb`` (not linear in ``V``: GMRES stalls there); the measured choice is in
#: docs/validation/continuation.md ("Steps of the two-parameter differences").
F2_STEP = 1e-4
#: Relative step of the fourth-order difference (E4) of ``fn`` along the tangent in the
#: extremum condition: truncation ``h^4 |fn^(5)| / 30``, roundoff ``~1.5 eps_mach |fn| / h``;
#: ``1e-3`` balances them at ``~3e-13`` relative for O(1) scales.
G_STEP = 1e-3
#: Relative step ``k`` along ``V`` of the Jacobian's ``g`` row (difference mode), the mixed
#: difference ``[f(k, h) - f(k, -h) - f(0, h) + f(0, -h)] / (2 h k)`` with
#: ``f(k, h) = fn(x + k y + h (t + k a))`` and ``h`` the step of (E4): error ``O(h^2)``, linear in
#: ``V`` (it slows Newton only), plus ``O(k) + O(eps_mach / (h k))``, not linear in ``V``, where
#: GMRES stalls (~1e-6 relative); the located curve, the zero set of the residual, does not
#: depend on it.
G_JAC_STEP = 1e-6
#: Relative step of the central difference of (E4) in the free parameter (``dres_dp``): error
#: ``~k^2 + 3e-13 / k``, ``~1e-8`` at ``1e-4`` (the Jacobian's free-parameter column only).
G_PARAM_STEP = 1e-4
#: Complex step (relative): ``Im fn(x + i k d) / k`` has no cancellation, so ``k`` is tiny.
CS_STEP = 1e-20
#: Relative step in the free parameter of (E4') (exact to roundoff): error ``~k^2 + eps_mach / k``.
CS_PARAM_STEP = 1e-5
#: The tangent unknowns are stored times this factor, so that in the driver's arclength (the
#: problem's ``inner`` on ``U``) the turning of the tangent counts ``TANGENT_SCALE^2`` as much as
#: the motion of ``(u, lam)``; the residual rows (E2), (E3) stay in the tangent's own units
#: (measured: docs/validation/continuation.md).
TANGENT_SCALE = 0.1
#: How (E4) differentiates ``fn``: by the complex step where ``fn`` takes one, else by differences.
DERIVATIVES = ("auto", "complex-step", "difference")


def _scale(*xs) -> float:
    """The size ``max |x|_inf`` of a point made of the blocks ``xs`` (1 if it is zero)."""
    m = max((float(np.max(np.abs(np.atleast_1d(x)))) for x in xs if np.size(x)), default=0.0)
    return m if m > 0.0 and math.isfinite(m) else 1.0


def _rel_step(rel: float, *groups) -> float | None:
    """Step ``h`` such that, for each ``(x, d)`` pair, the change ``h |d|_inf`` is at most
    ``rel`` times ``max(|x|_inf, S / 10)``, ``S`` the size of the pair's group (``max |x|_inf``
    over its blocks): relative per block, a block near zero (a parameter through 0) measured
    against a tenth of its point's size. A group is a tuple of pairs; a bare pair is a group of
    one. Relative, not floored at 1: a problem and its rescaling ``u -> s u`` take the same
    relative steps (the cusp at ``s = 1e-2``: 1e-5 error with a floor at 1, 1e-12 without).
    ``None`` if every ``d`` is zero."""
    worst = 0.0
    for grp in groups:
        if len(grp) == 2 and not isinstance(grp[0], tuple):
            grp = (grp,)
        floor = 0.1 * _scale(*(x for x, _ in grp))
        for x, d in grp:
            if np.size(d):
                xs = float(np.max(np.abs(np.atleast_1d(x)))) if np.size(x) else 0.0
                worst = max(worst, float(np.max(np.abs(np.atleast_1d(d)))) / max(xs, floor))
    return rel / worst if worst > 0.0 and math.isfinite(worst) else None


def fourth_order(f, h: float) -> float:
    """``f'(0)`` by the fourth-order central difference ``[8 (f(h) - f(-h)) - (f(2h) - f(-2h))]
    / (12 h)`` (truncation ``h^4 |f^(5)| / 30``)."""
    return (8.0 * (f(h) - f(-h)) - (f(2 * h) - f(-2 * h))) / (12.0 * h)


class EventDerivative:
    """The derivative of an event function ``fn(u, p)`` along a direction ``(d_u, d_lam)`` of
    ``(u, p[param])``: the complex step ``Im fn(u + i k d_u, lam + i k d_lam) / k`` (exact to
    roundoff) where ``fn`` takes complex arguments, else :func:`fourth_order` of step ``h``.

    ``mode`` (one of :data:`DERIVATIVES`): ``"auto"`` decides at the first call, by one probe
    against the difference (:meth:`complex_ok`), and keeps that decision (``uses_complex``);
    ``"complex-step"`` raises ``ValueError`` there if ``fn`` does not take the complex step.
    """

    def __init__(self, fn, param: str, step: float, mode: str):
        self.fn, self.param, self.step, self.mode = fn, param, step, mode
        self.uses_complex = None         # decided at the first call of complex_ok

    def value(self, u, lam, p) -> float:
        """``fn(u, p)`` with ``p[param] = lam``."""
        q = dict(p)
        q[self.param] = float(lam)
        return float(self.fn(u, q))

    def difference_step(self, u, lam, d_u, d_lam) -> float:
        """The step of the fourth-order difference along ``d``, ``step`` relative to the point."""
        return _rel_step(self.step, ((u, d_u), (lam, d_lam))) or self.step

    def difference(self, u, lam, p, d_u, d_lam, h) -> float:
        """The derivative along ``d`` by :func:`fourth_order` of step ``h``."""
        return fourth_order(lambda a: self.value(u + a * d_u, lam + a * d_lam, p), h)

    def complex_step(self, u, lam, p, d_u, d_lam) -> float:
        """The derivative along ``d`` by the complex step (``k`` tiny: no cancellation, no
        truncation)."""
        k = _rel_step(CS_STEP, ((u, d_u), (lam, d_lam)))
        if k is None:
            return 0.0
        q = dict(p)
        q[self.param] = lam + 1j * k * d_lam
        return complex(self.fn(u + 1j * k * d_u, q)).imag / k

    def complex_ok(self, u, lam, p, t_u, t_lam) -> bool:
        """Whether ``fn`` takes the complex step: decided once, at the first call, at a point
        near ``(u, lam)`` and along a direction off ``t`` (at an extremum along ``t`` the
        derivative along it vanishes), against the fourth-order difference."""
        if self.uses_complex is None and self.mode == "difference":
            self.uses_complex = False
        if self.uses_complex is None:
            rng = np.random.default_rng(0)
            su = max(float(np.max(np.abs(t_u))), 0.1)
            # the lam-part sized like the point's own lam / u proportion (scale invariance)
            d_u = t_u + su * rng.standard_normal(t_u.size)
            d_lam = 1.5 * t_lam + 0.5 * su * abs(lam) / _scale(u)
            u1 = u + 1e-2 * _scale(u, lam) * rng.standard_normal(u.size)
            h = self.difference_step(u1, lam, d_u, d_lam)
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")      # e.g. a complex value cast to float
                    cs = self.complex_step(u1, lam, p, d_u, d_lam)
                fd = self.difference(u1, lam, p, d_u, d_lam, h)
                noise = 1e2 * np.finfo(float).eps * abs(self.value(u1, lam, p)) / h
                ok = math.isfinite(cs) and abs(cs - fd) <= 1e-6 * abs(fd) + noise
            except Exception:           # noqa: BLE001 -- whatever fn raises: no complex step
                ok = False
            if not ok and self.mode == "complex-step":
                raise ValueError("derivative='complex-step': the event's fn does not take a "
                                 "complex step (it raised, or disagreed with a difference)")
            self.uses_complex = bool(ok)
        return self.uses_complex

    def along(self, u, lam, p, t_u, t_lam, h) -> float:
        """The derivative along ``t``: the complex step where ``fn`` takes it, else the
        difference of step ``h``."""
        if self.complex_ok(u, lam, p, t_u, t_lam):
            return self.complex_step(u, lam, p, t_u, t_lam)
        return self.difference(u, lam, p, t_u, t_lam, h)
