"""Two-parameter continuation: curves of folds (:mod:`continuation.fold`) and of user events
(:mod:`continuation.eventcurve`) in a parameter plane.

Both are ordinary continuation problems on an extended unknown, so the whole driver (step
control, test functions, events, milestones) applies to them.

* :class:`FoldProblem` – the standard extended system (Moore–Spence / Jepson) for a fold in
  ``param``, continued in a second parameter::

      F(u, lam) = 0,    J(u, lam) phi = 0,    <l, phi> - 1 = 0,      U = (u, phi, lam)

  matrix-free: its Jacobian applies ``J`` to ``v`` and ``w`` and the second derivative
  ``d/dε J(u + ε v, lam + ε dlam) phi`` by a central difference of ``jvp``. Preconditioner:
  the problem's on both ``u`` blocks. A fold of the fold curve in the free parameter is a cusp.
* :class:`EventCurveProblem` (a :class:`CrossingCurveProblem` or an
  :class:`ExtremumCurveProblem`, by the event's kind) – ``F(u, lam) = 0`` and ``g = 0``: for ``kind="crossing"``
  ``g = fn - level`` in ``U = (u, lam)``; for ``"minimum"``/``"maximum"`` the unit tangent
  ``t = (t_u, t_p)`` of the ``lam``-branch joins the unknowns, ``U = (u, t_u, t_p, lam)``, with
  ``J t_u + F_lam t_p = 0``, ``|t| = 1`` and ``g = d fn/ds = D fn [t] = 0`` (the locus of
  extrema, eqns E1–E4 of the class docstring): a standard augmented system, so a Jacobian
  product costs 4 ``jvp`` and 2 ``fn`` calls and no inner solve; ``d fn/ds`` by the complex
  step where ``fn`` takes one (exact), else by a fourth-order difference (~1e-13).
"""
from __future__ import annotations

from ._derivatives import (CS_PARAM_STEP, CS_STEP, DERIVATIVES, F2_STEP, G_JAC_STEP,  # noqa: F401
                           G_PARAM_STEP, G_STEP, TANGENT_SCALE)
from .eventcurve import CrossingCurveProblem, EventCurveProblem, ExtremumCurveProblem, continue_event
from .fold import FoldProblem, continue_fold

__all__ = ["FoldProblem", "EventCurveProblem", "CrossingCurveProblem", "ExtremumCurveProblem",
           "continue_fold", "continue_event"]
