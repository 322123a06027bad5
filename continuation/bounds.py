"""Bounds, milestones and closed loops: where a step must land exactly, or ends the branch.

:class:`Bounds` is the part of a run (mixed into :class:`continuation.driver._Run`) that finds
the milestone or bound a step ``prev -> new`` reaches first and lands on it, and that
recognises a step which closes a loop through the first point.
"""
from __future__ import annotations

import math
from typing import Optional

from .context import Point
from .newton import Arclength, newton

__all__ = ["Bounds"]


class Bounds:
    """Milestones, bounds and loop closure (a mixin of the driver's run)."""

    def crossing_target(self, prev: Point, new: Point):
        """The milestone or bound the step ``prev -> new`` reaches first -> ``(value, is_bound)``
        or None. A step that leaves ``[p_min, p_max]`` from a point on a bound returns that bound
        (``value == prev.lam``)."""
        targets = list(self.opt.milestones)
        bounds = [b for b in (self.opt.p_min, self.opt.p_max) if math.isfinite(b)]
        best = None
        for m in targets + bounds:
            a, b = prev.lam - m, new.lam - m
            leaves = m in bounds and a == 0 and not self.opt.p_min <= new.lam <= self.opt.p_max
            if (a * b < 0) or (b == 0 and a != 0) or leaves:
                if best is None or abs(m - prev.lam) < abs(best - prev.lam):
                    best = m
        if best is None:
            return None
        return best, best in bounds

    def loop_closure(self, first: Point, prev: Point, new: Point, d_u, d_l) -> Optional[Point]:
        """The first point again, landed on the step ``prev -> new``, if that step closes a loop
        (see ``ContinuationOptions.detect_loops``); else None."""
        def g(q):
            return self.inner_t(q.u - first.u, q.lam - first.lam, first.tu, first.tl)

        ga, gb = g(prev), g(new)
        step = self.norm_t(new.u - prev.u, new.lam - prev.lam)
        if not (ga < 0 <= gb) or self.norm_t(new.u - first.u, new.lam - first.lam) > 2 * step:
            return None
        w = -ga / (gb - ga)
        con = Arclength(first.u, first.lam, first.tu, first.tl, 0.0, self.theta)
        r = newton(self.pb, prev.u + w * (new.u - prev.u), self.p_at(prev.lam + w * (new.lam - prev.lam)),
                   self.nopt, param=self.param, constraint=con, method=self.corrector)
        if not r.converged:
            return None
        lam = r.params[self.param]
        x0 = math.sqrt(self.norm_t(first.u, first.lam) ** 2)
        if self.norm_t(r.u - first.u, lam - first.lam) > 1e-6 * (1 + x0):
            return None
        pt = self.make_point(prev, r, lam, d_u, d_l, w * new.ds)
        if pt is not None:
            pt.n_newton += new.n_newton
            pt.n_krylov += new.n_krylov
        return pt

    def land(self, prev: Point, new: Point, m: float, d_u, d_l):
        """A point with the parameter exactly ``m`` between prev and new -> (pt, exact)."""
        w = (m - prev.lam) / (new.lam - prev.lam)
        guess = prev.u + w * (new.u - prev.u)
        r = newton(self.pb, guess, self.p_at(m), self.nopt, method=self.corrector)
        pt = self.make_point(prev, r, float(m), d_u, d_l, w * new.ds) if r.converged else None
        if pt is not None:
            pt.n_newton += new.n_newton              # the step's work and the landing's
            pt.n_krylov += new.n_krylov
            return pt, True
        return self.locate(prev, new, d_u, d_l, lambda q: q.lam - m)[0], False

