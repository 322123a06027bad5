"""Curves of events in a parameter plane, one class per kind of curve behind the interface of
:class:`EventCurveProblem`, and :func:`continue_event`:

* :class:`CrossingCurveProblem` (``Event(kind="crossing")``): ``F(u, lam) = 0`` and
  ``g = fn - level`` in ``U = (u, lam)``;
* :class:`ExtremumCurveProblem` (``"minimum"``/``"maximum"``): the unit tangent
  ``t = (t_u, t_p)`` of the ``lam``-branch joins the unknowns, ``U = (u, t_u, t_p, lam)``, with
  ``J t_u + F_lam t_p = 0``, ``|t| = 1`` and ``g = d fn/ds = D fn [t] = 0``, the locus of
  extrema (``d fn/ds`` by the complex step where ``fn`` takes one, else by a fourth-order
  difference: :class:`continuation._derivatives.EventDerivative`).

``EventCurveProblem(problem, event, param, ...)`` makes the one of the event's kind. The steps
of the differences are in :mod:`continuation._derivatives`.
"""
from __future__ import annotations

import math
from typing import ClassVar

import numpy as np

from . import _checks, _linalg
from ._derivatives import (CS_PARAM_STEP, DERIVATIVES, F2_STEP, G_JAC_STEP, G_PARAM_STEP, G_STEP,
                           TANGENT_SCALE, EventDerivative, _rel_step)
from ._extended import _Extended, check_run, run_extended
from .algorithms import PseudoArclength
from .branch import Branch, SpecialPoint
from .events import Event
from .newton import _norm
from .options import ContinuationOptions, NewtonOptions

__all__ = ["EventCurveProblem", "CrossingCurveProblem", "ExtremumCurveProblem", "continue_event"]


class EventCurveProblem(_Extended):
    """The curve of an :class:`Event` in the plane of two parameters: ``EventCurveProblem(...)``
    returns a :class:`CrossingCurveProblem` or an :class:`ExtremumCurveProblem` by
    ``event.kind``; both have the members below (the :class:`~continuation.Problem` protocol in
    ``U`` with ``split``, ``join``, ``start``, ``condition``).

    The event row of the residual is divided by ``gamma`` (:attr:`row_scale`, the size of its
    Jacobian row at the first point), so that ``tol`` does not depend on the units of ``fn``.

    Parameters
    ----------
    problem : Problem
    event : Event
    param : str
        The parameter of the one-parameter branch (an unknown: the last entry of ``U``).
    eps : float, optional
        Relative step in (0, 0.1): for ``"crossing"`` of the central difference of ``fn`` and of
        ``jvp`` along ``V`` (default 1e-6); for the extremum kinds ``hb``, of the differences of
        exact ``jvp`` / ``dres_dp`` along ``t`` (default :data:`F2_STEP`).
    newton_options : NewtonOptions
        Krylov settings of the solve for the start tangent when the start point has none.
    g_step : float
        Relative step (in (0, 0.1)) of the fourth-order difference (default :data:`G_STEP`).
    tangent_scale : float
        ``w`` in (0, 1] (default :data:`TANGENT_SCALE`).
    derivative : {"auto", "complex-step", "difference"}
        How ``fn`` is differentiated (``"complex-step"``: ``ValueError`` if ``fn`` does not take
        it).
    param_scale : float > 0, optional
        Typical size of the free parameters: the differences in a free parameter ``mu``
        (``dres_dp``) take steps ``rel * max(|mu|, param_scale)``; None: 1.
        :func:`continue_event` passes ``|mu|`` at the start (when nonzero), so that a problem
        and its rescaling take the same relative steps.
    """

    #: whether the unit tangent of the lam-branch is among the unknowns
    extremum: ClassVar[bool]
    #: default ``eps``
    default_eps: ClassVar[float]

    def __new__(cls, *args, **kwargs):
        if cls is EventCurveProblem:
            event = args[1] if len(args) > 1 else kwargs.get("event")
            if not isinstance(event, Event):
                raise ValueError(f"event must be an Event; got {event!r}")
            cls = CrossingCurveProblem if event.kind == "crossing" else ExtremumCurveProblem
        return super().__new__(cls)

    def __init__(self, problem, event: Event, param, eps: float | None = None,
                 newton_options: NewtonOptions = NewtonOptions(), *, g_step: float = G_STEP,
                 tangent_scale: float = TANGENT_SCALE, derivative: str = "auto",
                 param_scale: float | None = None):
        if not isinstance(event, Event):
            raise ValueError(f"event must be an Event; got {event!r}")
        if (event.kind != "crossing") != self.extremum:
            raise ValueError(f"event must be of a kind of {type(self).__name__}; got {event.kind!r}")
        eps = self.default_eps if eps is None else eps
        super().__init__(problem, param, _checks.real("eps", eps, 0.0, 0.1, lo_open=True,
                                                      hi_open=True))
        if not isinstance(newton_options, NewtonOptions):
            raise ValueError(f"newton_options must be a NewtonOptions; got "
                             f"{type(newton_options).__name__}")
        self.event, self.newton_options = event, newton_options
        self.g_step = _checks.real("g_step", g_step, 0.0, 0.1, lo_open=True, hi_open=True)
        self.tangent_scale = _checks.real("tangent_scale", tangent_scale, 0.0, 1.0, lo_open=True)
        self.derivative = _checks.choice("derivative", derivative, DERIVATIVES)
        self.param_scale = 1.0 if param_scale is None else _checks.real(
            "param_scale", param_scale, 0.0, math.inf, lo_open=True)
        self._gamma = None               # the scale of the event row (fixed at the first one)

    def _n(self, U) -> int:
        """The size of ``u`` in ``U``."""
        raise NotImplementedError

    def split(self, U):
        """``U -> (u, lam)`` (both kinds)."""
        U = np.asarray(U, dtype=float)
        return U[:self._n(U)], float(U[-1])

    def _fn(self, u, lam, p) -> float:
        return float(self.event.fn(u, self.full(lam, p)))

    def _row_scale(self, U, p) -> float:
        """``gamma``: the size of the event row of the Jacobian, the largest ``|row . V|`` over
        three random directions ``V`` of unit ``inner``, at the first point it sees (1 if that
        is zero). The event row is the condition over ``gamma``, a distance in ``U`` to first
        order, so Newton's ``tol`` means the same for ``fn`` and ``a fn``: unscaled,
        ``a = 1e-9`` met ``tol = 1e-12`` at the start and the curve was never corrected. (The
        size of ``D fn`` would not do: at an extremum of ``fn`` along the branch ``D fn`` may
        vanish, e.g. ``(x - mu)^2``.)"""
        if self._gamma is None:
            U = np.asarray(U, dtype=float)
            self._gamma = 1.0
            rng = np.random.default_rng(2)
            g = 0.0
            for _ in range(3):
                V = rng.standard_normal(U.size)
                V /= math.sqrt(max(self.inner(V, V), 1e-300))
                g = max(g, abs(float(self.jvp(U, p, V)[-1])))
            self._gamma = g if g > 0.0 and math.isfinite(g) else 1.0
        return self._gamma

    @property
    def row_scale(self):
        """``gamma`` of the event row (``None`` until the first evaluation fixes it)."""
        return self._gamma

    def _free_step(self, rel, p, name):
        """``(k, p + k e_name, p - k e_name)``: the central difference in the free ``name``."""
        k = rel * max(self.param_scale, abs(float(p[name])))
        pp, pm = dict(p), dict(p)
        pp[name] += k
        pm[name] -= k
        return k, pp, pm


class CrossingCurveProblem(EventCurveProblem):
    """The curve ``fn(u, p) = level`` of a crossing :class:`Event` (see
    :class:`EventCurveProblem`): ``U = (u, lam)``, residual ``(F, (fn - level) / gamma)``; the
    event row of the Jacobian by a central difference of ``fn`` along ``V`` (step ``eps``)."""

    extremum = False
    default_eps = 1e-6
    #: no derivative of ``fn`` is taken (the attribute of :class:`ExtremumCurveProblem`)
    complex_step = None

    def _n(self, U) -> int:
        return U.size - 1

    def tangent(self, U):
        """A crossing curve has no tangent unknowns: ``ValueError``."""
        raise ValueError("tangent: a crossing curve has no tangent unknowns "
                         f"(event kind {self.event.kind!r})")

    def join(self, u, lam, t_u=None, t_p=None):
        """``(u, lam) -> U`` (a tangent, if given, is not used)."""
        return np.concatenate([np.asarray(u, dtype=float), [float(lam)]])

    def start(self, u, p, tangent_u=None, tangent_p=math.nan):
        """The initial ``U`` at a point ``(u, p)`` of the ``lam``-branch (the tangent is not
        used)."""
        return self.join(u, float(p[self.param]))

    def condition(self, U, p) -> float:
        """The event condition at ``U``: ``fn - level``."""
        u, lam = self.split(U)
        return self._fn(u, lam, p) - self.event.level

    def residual(self, U, p):
        """``(F, (fn - level) / gamma)`` at ``U``."""
        U = np.asarray(U, dtype=float)
        u, lam = self.split(U)
        return np.concatenate([self.pb.residual(u, self.full(lam, p)),
                               [self.condition(U, p) / self._row_scale(U, p)]])

    def jvp(self, U, p, V):
        """Extended Jacobian times ``V = (v, dl)``."""
        U, V = np.asarray(U, dtype=float), np.asarray(V, dtype=float)
        u, lam = self.split(U)
        v, dl = V[:-1], float(V[-1])
        q = self.full(lam, p)
        top = np.asarray(self.pb.jvp(u, q, v)) + np.asarray(self.pb.dres_dp(u, q, self.param)) * dl
        nv = math.sqrt(max(float(self.pb.inner(v, v)), 0.0) + dl * dl)
        if nv == 0.0:
            dg = 0.0
        else:
            h = self._step(u) / nv
            dg = (self._fn(u + h * v, lam + h * dl, p) - self._fn(u - h * v, lam - h * dl, p)) / (2 * h)
        return np.concatenate([top, [dg / self._row_scale(U, p)]])

    def dres_dp(self, U, p, name):
        """Derivative of the extended residual in the free parameter ``name``."""
        U = np.asarray(U, dtype=float)
        u, lam = self.split(U)
        k, pp, pm = self._free_step(self.eps, p, name)
        dg = (self.condition(U, pp) - self.condition(U, pm)) / (2 * k * self._row_scale(U, p))
        return np.concatenate([self.pb.dres_dp(u, self.full(lam, p), name), [dg]])

    def inner(self, A, B):
        """``inner(a_u, b_u) + a_lam b_lam``."""
        A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
        return float(self.pb.inner(A[:-1], B[:-1])) + float(A[-1]) * float(B[-1])

    def precondition(self, U, p, R):
        """The base problem's preconditioner on the ``u`` block, identity on ``lam``."""
        U, R = np.asarray(U, dtype=float), np.asarray(R, dtype=float)
        out = R.copy()
        out[:-1] = self._pre_u(U[:-1], self.full(float(U[-1]), p), R[:-1])
        return out


class ExtremumCurveProblem(EventCurveProblem):
    """The locus of extrema of ``fn`` along the ``lam``-branches, for a ``"minimum"`` /
    ``"maximum"`` :class:`Event` (see :class:`EventCurveProblem`): ``U = (u, w t_u, w t_p, lam)``
    (size ``2 n + 2``, ``w = tangent_scale``) with the unit tangent ``t = (t_u, t_p)`` of the
    branch in ``lam`` among the unknowns, residual (E1)–(E4)::

        F(u, lam) = 0                                        (E1)
        J t_u + F_lam t_p = 0                                (E2)
        (inner(t_u, t_u) + t_p^2 - 1) / 2 = 0                (E3)
        g = d fn / ds = D fn(u, lam)[t_u, t_p] = 0           (E4)

    the row (E4) divided by ``gamma``. ``g`` is the complex step (E4')
    ``Im fn(u + i k t_u, lam + i k t_p) / k`` (exact to roundoff) where ``fn`` takes complex
    arguments (``derivative="auto"`` probes it once), else the fourth-order difference
    ``[8 (f(h) - f(-h)) - (f(2h) - f(-2h))] / (12 h)``, ``f(a) = fn(u + a t_u, lam + a t_p)``
    (``h`` from ``g_step``; ~1e-13 relative).

    Each Jacobian product costs 4 ``jvp`` and 2 ``fn`` evaluations, no inner solve: the second
    derivative of ``F`` in (E2) uses the symmetry ``D(DF t)[y] = D(DF y)[t]``, a central
    difference of exact ``jvp`` products at ``x +- hb t`` (linear in ``y``: GMRES sees a linear
    operator there; ``dres_dp`` at ``x +- hb t`` is cached per point, ``hb`` from ``eps``); the
    ``g`` row is ``[dfn(x + h t)[y + h a] - dfn(x - h t)[y - h a]] / 2h`` with complex-step
    ``dfn`` (linear in ``V``), or the mixed difference of :data:`G_JAC_STEP`. The derivative of
    (E2) in the free parameter ``mu`` is the difference of exact ``dres_dp(., mu)`` at
    ``x +- hb t``.
    """

    extremum = True
    default_eps = F2_STEP

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._derivative = EventDerivative(self.event.fn, self.param, self.g_step, self.derivative)
        self._point_key, self._point = None, None

    # -- layout ------------------------------------------------------------------------------
    def _n(self, U) -> int:
        return (U.size - 2) // 2

    def _parts(self, U):
        """``U -> (u, t_u, t_p, lam)``, the tangent in its own units (stored times ``w``)."""
        n, w = self._n(U), self.tangent_scale
        return U[:n], U[n:2 * n] / w, float(U[2 * n]) / w, float(U[-1])

    def tangent(self, U):
        """``U -> (t_u, t_p)``, the unit tangent of the ``lam``-branch."""
        _, t_u, t_p, _ = self._parts(np.asarray(U, dtype=float))
        return t_u, t_p

    def join(self, u, lam, t_u=None, t_p=None):
        """``(u, lam, t_u, t_p) -> U``."""
        if t_u is None:
            raise ValueError(f"join: t_u and t_p are needed for event kind {self.event.kind!r}")
        w = self.tangent_scale
        return np.concatenate([np.asarray(u, dtype=float), w * np.asarray(t_u, dtype=float),
                               [w * float(t_p), float(lam)]])

    def start(self, u, p, tangent_u=None, tangent_p=math.nan):
        """The initial ``U`` at a point ``(u, p)`` of the ``lam``-branch: the tangent
        ``(tangent_u, tangent_p)`` scaled to unit norm (E3), or, if none is given, the kernel of
        ``[J, F_lam]`` (:meth:`_branch_tangent`), oriented towards increasing ``lam``."""
        u = np.asarray(u, dtype=float)
        lam = float(p[self.param])
        if tangent_u is None or not math.isfinite(float(tangent_p)):
            tangent_u, tangent_p = self._branch_tangent(u, lam, p)
        t_u, t_p = np.asarray(tangent_u, dtype=float), float(tangent_p)
        nt = math.sqrt(max(float(self.pb.inner(t_u, t_u)), 0.0) + t_p * t_p)
        if not (math.isfinite(nt) and nt > 0):
            raise ValueError("start: the tangent of the start point is zero or not finite")
        return self.join(u, lam, t_u / nt, t_p / nt)

    def _branch_tangent(self, u, lam, p):
        """The kernel of ``[J, F_lam]`` from one bordered Krylov solve ``[[J, F_lam], [r^T]] t =
        (0, 1)`` with a fixed random border ``r``: regular at a fold of the ``lam``-branch (``J``
        singular, ``t_p = 0``), where the normalization ``t_p = 1`` (``J t_u = -F_lam``) has no
        solution. Oriented towards increasing ``lam``."""
        q = self.full(lam, p)
        J = _linalg.jacobian_operator(self.pb, u, q)
        r_u = np.random.default_rng(1).standard_normal(u.size)
        r_u /= max(_norm(self.pb, r_u), 1e-300)
        A = _linalg.bordered(J, np.asarray(self.pb.dres_dp(u, q, self.param), dtype=float),
                             lambda v: float(self.pb.inner(r_u, v)), 1.0)
        x, *_ = _linalg.solve(A, np.concatenate([np.zeros(u.size), [1.0]]), self.newton_options)
        sign = -1.0 if x[-1] < 0 else 1.0
        return sign * x[:-1], sign * float(x[-1])

    # -- the event condition (E4) ------------------------------------------------------------
    @property
    def complex_step(self):
        """Whether (E4) uses the complex step (``None`` until the first evaluation decides)."""
        return self._derivative.uses_complex

    def condition(self, U, p) -> float:
        """The event condition (E4) at ``U``."""
        u, t_u, t_p, lam = self._parts(np.asarray(U, dtype=float))
        return self._derivative.along(u, lam, p, t_u, t_p, self._derivative.difference_step(u, lam, t_u, t_p))

    def _event_row(self, at, p, v, dl, a_u, a_p) -> float:
        """The (E4) row of the Jacobian times ``V = (v, a_u, a_p, dl)`` (class docstring)."""
        u, lam, h, t_u, t_p = at["u"], at["lam"], at["hg"], at["t_u"], at["t_p"]
        derivative = self._derivative
        if derivative.complex_ok(u, lam, p, t_u, t_p):
            # D(dfn(x)[t])[V] = [dfn(x + h t)[y + h a] - dfn(x - h t)[y - h a]] / 2h + O(h^2):
            # linear in V (roundoff eps_mach / h), the O(h^2) only slows Newton (h: the step of
            # (E4), g_step relative to the point)
            return (derivative.complex_step(u + h * t_u, lam + h * t_p, p, v + h * a_u, dl + h * a_p)
                    - derivative.complex_step(u - h * t_u, lam - h * t_p, p, v - h * a_u, dl - h * a_p)
                    ) / (2 * h)
        k = _rel_step(G_JAC_STEP, ((u, v), (lam, dl)), ((t_u, a_u), (t_p, a_p)))
        if k is None:
            return 0.0

        def f(sk, sh):       # fn at x + sk k y + sh h (t + sk k a)
            tu, tp = t_u + sk * k * a_u, t_p + sk * k * a_p
            return self._fn(u + sk * k * v + sh * h * tu, lam + sk * k * dl + sh * h * tp, p)
        if at["f0"] is None:
            at["f0"] = f(0, 1) - f(0, -1)
        return (f(1, 1) - f(1, -1) - at["f0"]) / (2.0 * h * k)

    # -- the extended system -----------------------------------------------------------------
    def _at(self, U, p):
        """Per-point data of the Jacobian (cached for the last ``(U, p)``): ``F_lam`` at ``x`` and
        at ``x +- hb t`` with the points themselves, and the steps."""
        key = (U.tobytes(), tuple(sorted(p.items())))
        if key != self._point_key:
            u, t_u, t_p, lam = self._parts(U)
            q = self.full(lam, p)
            hb = _rel_step(self.eps, ((u, t_u), (lam, t_p))) or self.eps
            ends = [(u + s * hb * t_u, self.full(lam + s * hb * t_p, p)) for s in (1.0, -1.0)]
            dres = self.pb.dres_dp
            self._point = dict(u=u, t_u=t_u, t_p=t_p, lam=lam, q=q, hb=hb, ends=ends,
                               hg=self._derivative.difference_step(u, lam, t_u, t_p), f0=None,
                               Fl=np.asarray(dres(u, q, self.param), dtype=float),
                               Fl_ends=[np.asarray(dres(x, y, self.param), dtype=float)
                                        for x, y in ends])
            self._point_key = key
        return self._point

    def residual(self, U, p):
        """(E1)–(E4) at ``U``."""
        U = np.asarray(U, dtype=float)
        u, t_u, t_p, lam = self._parts(U)
        q = self.full(lam, p)
        tang = (np.asarray(self.pb.jvp(u, q, t_u), dtype=float)
                + np.asarray(self.pb.dres_dp(u, q, self.param), dtype=float) * t_p)
        norm = 0.5 * (float(self.pb.inner(t_u, t_u)) + t_p * t_p - 1.0)
        return np.concatenate([self.pb.residual(u, q), tang,
                               [norm, self.condition(U, p) / self._row_scale(U, p)]])

    def jvp(self, U, p, V):
        """Extended Jacobian times ``V`` (see the class docstring for the differences)."""
        U, V = np.asarray(U, dtype=float), np.asarray(V, dtype=float)
        at = self._at(U, p)
        u, q = at["u"], at["q"]
        v, a_u, a_p, dl = self._parts(V)
        jvp = self.pb.jvp
        top = np.asarray(jvp(u, q, v), dtype=float) + at["Fl"] * dl
        (up, qp), (um, qm) = at["ends"]
        (Flp, Flm) = at["Fl_ends"]
        second = (np.asarray(jvp(up, qp, v), dtype=float) + Flp * dl
                  - np.asarray(jvp(um, qm, v), dtype=float) - Flm * dl) / (2.0 * at["hb"])
        mid = second + np.asarray(jvp(u, q, a_u), dtype=float) + at["Fl"] * a_p
        nrm = float(self.pb.inner(at["t_u"], a_u)) + at["t_p"] * a_p
        return np.concatenate([top, mid, [nrm, self._event_row(at, p, v, dl, a_u, a_p)
                                          / self._row_scale(U, p)]])

    def dres_dp(self, U, p, name):
        """Derivative of the extended residual in the free parameter ``name``."""
        U = np.asarray(U, dtype=float)
        at = self._at(U, p)
        u, lam, hg, t_u, t_p = at["u"], at["lam"], at["hg"], at["t_u"], at["t_p"]
        cs = self._derivative.complex_ok(u, lam, p, t_u, t_p)
        k, pp, pm = self._free_step(CS_PARAM_STEP if cs else G_PARAM_STEP, p, name)
        (up, qp), (um, qm) = at["ends"]
        dres = self.pb.dres_dp
        mid = (np.asarray(dres(up, qp, name), dtype=float)
               - np.asarray(dres(um, qm, name), dtype=float)) / (2.0 * at["hb"])
        along = self._derivative.along
        dg = ((along(u, lam, pp, t_u, t_p, hg) - along(u, lam, pm, t_u, t_p, hg))
              / (2 * k * self._row_scale(U, p)))
        return np.concatenate([dres(u, at["q"], name), mid, [0.0, dg]])

    def inner(self, A, B):
        """``inner(a_u, b_u) + inner(a_tu, b_tu) + a_tp b_tp + a_lam b_lam``."""
        A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
        n = self._n(A)                      # raw blocks: a residual and a step alike
        return (float(self.pb.inner(A[:n], B[:n])) + float(self.pb.inner(A[n:2 * n], B[n:2 * n]))
                + float(np.dot(A[2 * n:], B[2 * n:])))

    def precondition(self, U, p, R):
        """The base problem's preconditioner on the ``u`` and ``t_u`` blocks, identity on the
        scalars."""
        U, R = np.asarray(U, dtype=float), np.asarray(R, dtype=float)
        n = self._n(U)
        q = self.full(float(U[-1]), p)
        out = R.copy()
        out[:n] = self._pre_u(U[:n], q, R[:n])
        w = self.tangent_scale                # d(E2, E3)/d(stored tangent) = (J, t^T) / scale
        out[n:2 * n] = w * self._pre_u(U[:n], q, R[n:2 * n])
        out[2 * n] *= w
        return out


def continue_event(problem, point: SpecialPoint, event: Event, param: str, free_param: str, *,
                   algorithm=PseudoArclength(), options: ContinuationOptions = ContinuationOptions(),
                   monitors=None, events=(), callback=None, eps: float | None = None,
                   g_step: float = G_STEP, tangent_scale: float = TANGENT_SCALE,
                   derivative: str = "auto") -> Branch:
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
    eps, g_step, tangent_scale, derivative :
        Passed to :class:`EventCurveProblem` (checked there, before any work).

    Returns
    -------
    Branch
        Of the :class:`EventCurveProblem`; solutions are ``U = (u, lam)`` (crossing) or
        ``U = (u, w t_u, w t_p, lam)`` (extremum kinds; ``EventCurveProblem.split`` and
        ``.tangent`` take them apart), ``branch[param]`` the event parameter along the curve;
        for the extremum kinds ``info["event_derivative"]`` says how ``d fn/ds`` was taken
        (``"complex-step"`` or ``"difference"``).
    """
    check_run(algorithm, options)
    if not isinstance(point, SpecialPoint) or point.u is None:
        raise ValueError("point must be a SpecialPoint with u")
    if param not in point.params:
        raise ValueError(f"param must be one of {sorted(point.params)}; got {param!r}")
    mu0 = abs(float(point.params.get(free_param, 0.0)))
    ext = EventCurveProblem(problem, event, param, eps, options.newton, g_step=g_step,
                            tangent_scale=tangent_scale, derivative=derivative,
                            param_scale=mu0 if 0.0 < mu0 < math.inf else None)
    u = np.asarray(point.u, dtype=float)
    U0 = ext.start(u, point.params, point.tangent_u, point.tangent_p)
    p_free = {k: v for k, v in point.params.items() if k != param}
    br = run_extended(ext, U0, p_free, param, free_param, u.size, algorithm, options,
                       monitors, events, callback, "event")
    if ext.extremum:
        br.info["event_derivative"] = {True: "complex-step", False: "difference",
                                       None: "none"}[ext.complex_step]
    return br

