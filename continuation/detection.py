"""Detection of special points on a step: test-function sign changes and their location.

:class:`Detection` is the part of a run (:class:`continuation.driver._Run` mixes it in) that
finds the special points on an accepted step ``prev -> new``: folds, branch points (forward
and, for the matrix-free test, backward), events and the spectral crossings, each located by
Illinois secant/bisection on the step's arclength (:meth:`Detection.locate`). It uses the
run's ``trial``, test objects (``bp``, ``spec``), ``events`` and the :class:`~continuation.context.Context`
helpers.
"""
from __future__ import annotations

import math
from typing import Callable, Optional

import numpy as np

from . import spectrum as _spectrum
from .branch import SpecialPoint
from .context import Point
from .newton import bordered_jacobian

__all__ = ["Detection", "sign_change", "NULL_SIGNIFICANT"]

#: the null vector at a branch point is oriented so that its first u-component of magnitude at
#: least NULL_SIGNIFICANT x its largest is positive (see switch_branch)
NULL_SIGNIFICANT = 1e-3


def _orientation(null_u: np.ndarray, null_p: float) -> float:
    """+1 or -1: the sign that makes the null vector's first significant u-component positive
    (``null_p``'s sign when ``null_u`` vanishes)."""
    mag = np.abs(null_u)
    top = float(mag.max()) if mag.size else 0.0
    if top == 0.0:
        return 1.0 if null_p >= 0 else -1.0
    first = int(np.argmax(mag >= NULL_SIGNIFICANT * top))
    return 1.0 if null_u[first] > 0 else -1.0


def sign_change(a: float, b: float, kind: str = "crossing") -> bool:
    """Whether the test function changes sign from ``a`` to ``b`` (minimum: - to +, maximum:
    + to -); never across a non-finite value."""
    if not (math.isfinite(a) and math.isfinite(b)):
        return False
    if kind == "minimum":
        return a < 0 <= b
    if kind == "maximum":
        return a > 0 >= b
    return (a < 0 <= b) or (a > 0 >= b)



class Detection:
    """Special points of a step (a mixin of the driver's run; see the module docstring)."""

    def counted_trial(self, prev, d_u, d_l, h):
        """A location trial (always one Newton step), its work added to ``locate_work``."""
        pt, r, _ = self.trial(prev, d_u, d_l, h, min_iter=1)
        self.locate_work[0] += r.n_newton
        self.locate_work[1] += r.n_krylov + (pt.n_krylov - r.n_krylov if pt is not None else 0)
        return pt

    def locate(self, prev: Point, new: Point, d_u, d_l, key: Callable[[Point], float]):
        """Illinois secant/bisection for key(point) = 0 on the step from prev to new.

        The bracket ``[a, b]`` is in the step's arclength (parameter step for Natural); each
        trial is corrected from the nearer bracket end along that end's tangent (so it stays
        on this branch near a branch point), and a trial whose tangent turns by more than
        ``max_turn`` from that end's (it jumped to another branch) is retried by bisection.
        A trial with ``|key|`` a hundred times the bracket ends' ends the search (a sign change
        through a pole); the result is then the best point with ``tolerance_reached`` False.
        """
        cos_max = math.cos(self.opt.max_turn)
        a, ga, pa = 0.0, key(prev), prev
        b, gb, pb = new.ds, key(new), new
        g_small = 1e-14 * max(abs(ga), abs(gb))      # |g| this small counts as a zero
        g_pole = 1e2 * max(abs(ga), abs(gb))         # |g| this large: a pole, not a zero
        best, best_g = (prev, abs(ga)) if abs(ga) < abs(gb) else (new, abs(gb))
        side, reached, h_old = 0, False, None

        def at(s_):
            start, h = (pa, s_ - a) if s_ - a <= b - s_ else (pb, s_ - b)
            pt = self.counted_trial(start, *self.alg.bracket_direction(start, d_l), h)
            if pt is not None and self.inner_t(pt.tu, pt.tl, start.tu, start.tl) < cos_max:
                return None
            return pt

        for _ in range(self.opt.locate_max_iter):
            if abs(b - a) <= self.opt.locate_tol or best_g <= g_small:
                reached = True
                break
            h = b - gb * (b - a) / (gb - ga) if gb != ga else 0.5 * (a + b)
            if not (min(a, b) < h < max(a, b)):
                h = 0.5 * (a + b)
            pt = at(h)
            if pt is None:
                h = 0.5 * (a + b)
                pt = at(h)
                if pt is None:
                    break
            g = key(pt)
            if abs(g) <= best_g:
                best, best_g = pt, abs(g)
            if abs(g) > g_pole:          # the sign change goes through a pole: give up
                break
            if g == 0.0 or (h_old is not None and abs(h - h_old) <= self.opt.locate_tol):
                reached = True
                break
            h_old = h
            if g * gb > 0:
                b, gb, pb = h, g, pt
                if side == -1:
                    ga *= 0.5
                side = -1
            else:
                a, ga, pa = h, g, pt
                if side == +1:
                    gb *= 0.5
                side = +1
        return best, reached

    # -- special points --------------------------------------------------------------------
    def detect(self, prev: Point, new: Point, d_u, d_l, index: int) -> list:
        """Special points on the step ``prev -> new`` (sign changes of the test functions),
        located and sorted by arclength; ``index`` is the branch index of ``new``."""
        tp, tn = prev.tests, new.tests

        def changed(k, kind="crossing"):
            return sign_change(tp.get(k, math.nan), tn.get(k, math.nan), kind)

        found = []
        if self.opt.detect_folds and changed("fold_test"):
            found.append(self.special("fold", "fold", "fold_test", None, prev, new, d_u, d_l, index))
        if self.bp is not None and changed("bp_test"):
            found.append(self.special("bp", "bp", "bp_test", None, prev, new, d_u, d_l, index))
        for ev in self.events:
            if changed(ev.column, ev.kind):
                found.append(self.special("event", ev.name, ev.column, ev, prev, new, d_u, d_l,
                                          index))
        found = [sp for sp in found if sp is not None]
        if self.spec is not None:
            found += self.detect_spectral(prev, new, d_u, d_l, index, found)
        found.sort(key=lambda sp: sp.s)
        return found

    def detect_spectral(self, prev: Point, new: Point, d_u, d_l, index: int, found: list) -> list:
        """Hopf (torus, period-doubling, real) crossings of the spectrum on the step, located as
        zeros of the crossing mode's real part; a change of the unstable count that none of
        them (nor a fold or branch point in ``found``) explains is a ``stability_change``."""
        sa, sb = prev.extra.get("spectrum"), new.extra.get("spectrum")
        na, nb = prev.tests.get("n_unstable", math.nan), new.tests.get("n_unstable", math.nan)
        if sa is None or sb is None:
            return []
        out = []
        for kind, key, lam0 in _spectrum.crossings(sa, sb, self.spec):
            g = lambda q, key=key: key(q.extra.get("spectrum"))
            if not sign_change(g(prev), g(new)):
                continue
            sp = self.special(kind, kind, None, None, prev, new, d_u, d_l, index, key=g)
            e = sp.data.pop("exponents", None)
            target = complex(0.0, lam0.imag)
            lam = complex(e[np.argmin(np.abs(e - target))]) if e is not None and e.size else lam0
            sp.data.update(omega=abs(lam.imag), eigenvalue=lam, n_unstable=(na, nb),
                           direction=1 if g(new) > g(prev) else -1)
            if kind == "torus":
                sp.data["angle"] = abs(lam.imag) * sb.period
            out.append(sp)
        if not out and na != nb and math.isfinite(na) and math.isfinite(nb) and not any(
                sp.kind in ("fold", "bp") for sp in found):
            mid = 0.5 * (na + nb)
            g = lambda q: q.tests.get("n_unstable", math.nan) - mid
            sp = self.special("stability_change", "stability_change", None, None, prev, new,
                              d_u, d_l, index, key=g)
            sp.data["n_unstable"] = (na, nb)
            out.append(sp)
        return out

    def detect_bp_backward(self, prev: Point, new: Point, d_u, d_l, index: int) -> list:
        """Branch point on the step ``prev -> new`` seen in the basis updated at ``new``.

        Call after :meth:`accept_bp_state` (``new``'s test value is in the new basis): the
        matrix-free test evaluates ``prev`` once more in that basis (``k`` solves). A crossing
        close to ``new`` is well resolved by the basis updated there, one close to ``prev`` by
        the basis updated at ``prev`` (the forward check in :meth:`detect`).
        """
        if self.bp is None or not self.bp.has_poles:
            return []
        A = bordered_jacobian(self.pb, prev.u, self.p_at(prev.lam), self.param, prev.tu, prev.tl,
                              self.theta)
        g_prev, kit = self.bp.value(A, self.nopt, {})
        new.n_krylov += kit
        if not sign_change(g_prev, new.tests.get("bp_test", math.nan)):
            return []
        sp = self.special("bp", "bp", "bp_test", None, prev, new, d_u, d_l, index, g_prev=g_prev)
        return [] if sp is None else [sp]

    def special(self, kind, name, col, ev, prev: Point, new: Point, d_u, d_l, index: int,
                g_prev: Optional[float] = None, key=None) -> Optional[SpecialPoint]:
        """Locate the sign change of test ``col`` (or of ``key(point)``) on the step and build
        its SpecialPoint (None for a branch-point test that went through a pole). ``g_prev``
        replaces ``prev``'s test value (the backward branch-point check)."""
        if key is None:
            key = lambda q: q.tests[col]              # noqa: E731
        ga = key(prev) if g_prev is None else g_prev
        gb = key(new)
        if self.opt.locate:
            pt, ok = self.locate(prev, new, d_u, d_l, lambda q: ga if q is prev else key(q))
        else:
            pt, ok = new, False
        if kind == "bp" and self.bp.has_poles and self.opt.locate:
            # a zero is located to tolerance with |g| far below the ends'; a pole is not
            if not ok or abs(key(pt)) > 1e-2 * min(abs(ga), abs(gb)):
                return None
        tu, tl = pt.tu, pt.tl
        if kind == "bp":
            # the tangent solve is singular at the branch point: use the bracket's mean tangent
            tu, tl = self.normalize(prev.tu + new.tu, prev.tl + new.tl)
        sp = SpecialPoint(kind, index, self.p_at(pt.lam), pt.u.copy(), bool(ok), name, pt.s,
                          tu.copy(), float(tl), float(key(pt)))
        spec = pt.extra.get("spectrum")
        if spec is not None:
            sp.data["exponents"] = spec.exponents()
        if kind == "bp":
            nu_, nl_ = self.null_direction(pt, tu, tl)
            if nu_ is not None:
                sign = _orientation(nu_, nl_)
                sp.data["null_u"], sp.data["null_p"] = sign * nu_, sign * float(nl_)
        if ev is not None:
            sp.data["event_kind"] = ev.kind
            sp.data["level"] = ev.level
            sp.data["stop"] = ev.stop
        return sp

    def null_direction(self, pt: Point, tu, tl):
        """Kernel direction of ``[J, F_p]`` at a branch point, theta-orthogonal to ``(tu, tl)``.

        Candidates: the kernel vector of the test system (dense: smallest right singular vector
        of the bordered Jacobian; bordered: ``v``) and the (ill-conditioned) tangent solved at the
        located point; both lie in the two-dimensional kernel there. The one with the larger
        part orthogonal to the branch tangent ``(tu, tl)`` gives the direction.
        """
        v = self.bp.kernel(pt.extra)
        cands = [(pt.tu, pt.tl)] + ([] if v is None else [(v[:-1], float(v[-1]))])
        best, best_n = None, 0.0
        for cu, cl in cands:
            c = self.inner_t(cu, cl, tu, tl)
            ru, rl = cu - c * tu, cl - c * tl
            nrm, full = self.norm_t(ru, rl), self.norm_t(cu, cl)
            if full > 0 and nrm / full > best_n:
                best, best_n = (ru, rl), nrm / full
        if best is None or best_n < 1e-8:
            return None, None
        return self.normalize(*best)

