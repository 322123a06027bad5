"""Why a box cannot hold a wave: the box-length branch through a fold, and the advice.

Where the natural steps in the box length towards the requested box stop, pseudo-arclength in
L (:class:`~nanoptera.waves.problem.BoxLengthProblem`, :func:`continuation.continuation`)
tells a fold of the family in L from a stall (:func:`box_length_branch`); :func:`box_verdict`
turns the folds into a status ("box_fold" or "box_stalled") and a message with the range of
boxes that hold the wave and two boxes to try.
"""
from __future__ import annotations

import dataclasses
import math
import typing

import numpy as np

from continuation import ContinuationOptions, PseudoArclength, Status, continuation

from .box import Box
from .problem import BoxLengthProblem, WaveProblem
from .tails import fit_tail

__all__ = ["BoxVerdict", "LengthBranch", "box_length_branch", "box_verdict", "suggest_box",
           "LENGTH_BRANCH_STEPS", "SUGGESTION_MARGIN"]


class BoxVerdict(typing.NamedTuple):
    """Why the homotopy found no wave in the requested box: a status of
    :data:`~nanoptera.waves.wave.STATUS`, a message."""

    status: str
    message: str


#: pseudo-arclength steps in the box length after the natural continuation stopped
LENGTH_BRANCH_STEPS = 60
#: a suggested box stays this far (in k0 wavelengths) from the fold and from a k0 box mode
SUGGESTION_MARGIN = 0.05


class LengthBranch(typing.NamedTuple):
    """Outcome of :func:`_box_length_branch`: the wave in the requested box (reached without a
    fold), else the located fold (L, tail/core there) or nan, and the driver's message."""

    u: np.ndarray | None
    fold_L: float
    fold_tail_ratio: float
    message: str


def box_length_branch(ctx, box: Box, u, L_from: float) -> LengthBranch:
    """Pseudo-arclength in the box length from (u, L_from) towards ``box.L`` at fixed (nu, c).

    ``ctx``: the :class:`~nanoptera.waves.strategies.SolveContext`. Run where the natural steps
    of :meth:`~nanoptera.waves.strategies.SolveContext.continue_in` stopped: it tells a fold of the family in
    L (located by the driver, :class:`~nanoptera.waves.problem.BoxLengthProblem`; the run stops
    at the first one) from a stall of the natural steps (then it goes on and may reach the box).
    A wave is returned only if the branch reaches ``box.L`` without passing a fold.
    """
    nu, c, N = box.nu, box.c, box.N
    opts, backend, path = ctx.options, ctx.backend, ctx.log
    prob = BoxLengthProblem(N, L_from, backend=backend)
    target = box.L / L_from
    up = target > 1.0
    copts = ContinuationOptions(
        ds=1e-4 if up else -1e-4, ds_min=1e-9, ds_max=0.02, max_steps=LENGTH_BRANCH_STEPS,
        p_min=0.5 if up else target, p_max=target if up else 2.0, detect_branch_points=False,
        locate_tol=1e-10, newton=dataclasses.replace(opts.corrector(), max_iter=10, tol=max(opts.tol, 1e-11)))
    br = continuation(prob, u, {"nu": nu, "c": c, "box_scale": 1.0}, "box_scale",
                      algorithm=PseudoArclength(tangent="tangent", corrector=opts.solver(u)), options=copts,
                      callback=lambda b: bool(b.folds))
    ctx.count(br.info.get("newton_total", 0), br.info.get("krylov_total", 0))
    if br.folds:
        f = br.folds[0]
        L_f = f.param("box_scale") * L_from
        u_f = f.u if f.u is not None else br.solution(-1)
        tf = fit_tail(WaveProblem(N, L=L_f, backend=backend).grid({"nu": nu, "c": c}), u_f, box.k0)
        path.append(f"box length (pseudo-arclength): fold at L = {L_f:.10g}")
        return LengthBranch(None, L_f, tf.amplitude / float(u_f[0]), br.message)
    if br.status == Status.P_BOUND:
        u_end = br.solution(-1)
        prob_t = WaveProblem(N, L=box.L, backend=backend)
        res = ctx.newton(prob_t, u_end, {"nu": nu, "c": c})
        if ctx.is_wave(prob_t, res, {"nu": nu, "c": c}):
            path.append(f"box length (pseudo-arclength): {L_from:.6g} -> {box.L:.6g} in {len(br) - 1} steps")
            return LengthBranch(res.u, math.nan, math.nan, br.message)
    path.append(f"box length (pseudo-arclength): no fold, stopped: {br.message}")
    return LengthBranch(None, math.nan, math.nan, br.message)


def suggest_box(x_start: float, x_fold: float) -> tuple[int, float]:
    """A box m + phi (k0 wavelengths) between the continuation start and the fold, as far as
    possible from the fold and from a k0 box mode (both at least :data:`SUGGESTION_MARGIN`
    when the interval allows it)."""
    xs = np.linspace(x_start, x_fold, 81)
    score = np.minimum(np.abs(xs - x_fold), np.abs(xs - np.round(xs)))
    x = float(xs[int(np.argmax(score))])
    return int(math.floor(x)), x - math.floor(x)


def box_verdict(box: Box, branch: LengthBranch, L_start: float, m_tail: int, measured: float,
                 held_start: float, other=None) -> BoxVerdict:
    """The failure class and the advice, from the box-length branches of the homotopy's stage 3.

    ``measured``: measured tail wavelengths in the requested box (estimated with the tail wavenumber of
    the start); ``held_start``: those in the start box L_start (which holds the wave); ``other``:
    ``(branch, L_start, m)`` of the family continued from the other side, or None.
    """
    k0 = box.k0

    def waves(L):
        return k0 * L / (2 * math.pi)

    start = f"continued in L from the box of {m_tail} + 1/2 measured tail wavelengths (L = {L_start:.6g})"
    dist = abs(measured - round(measured))
    near = (f"the requested box holds ~{measured:.3f} measured tail wavelengths (a box mode {dist:.2f} mode spacings "
            f"from the measured tail wavenumber{': near-resonant' if dist < SUGGESTION_MARGIN else ''})")
    m_t = int(math.floor(held_start))
    phi_t = min(max(round(held_start - m_t, 2), SUGGESTION_MARGIN), 1 - SUGGESTION_MARGIN)
    tail_advice = f"phase_reference='tail' with wavelengths={m_t}, box_phase={phi_t:.2f}"
    if not math.isfinite(branch.fold_L):
        return BoxVerdict("box_stalled", f"{start}, the branch stopped before L = {box.L:.6g} without a fold "
                                          f"({branch.message}); {near}; try {tail_advice} or a finer dx")
    x_s, x_f, x_t = waves(L_start), waves(branch.fold_L), waves(box.L)
    m_s, phi_s = suggest_box(x_s, x_f)
    lo, hi = sorted((x_s, x_f))
    gap = ""
    if other is not None:
        o_branch, o_L, o_m = other
        if math.isfinite(o_branch.fold_L):
            x_o = waves(o_branch.fold_L)
            gap = (f"; from the other side (the box of {o_m} + 1/2 measured tail wavelengths) the family folds "
                   f"at m + phi = {x_o:.4f}: no wave of either family fits a box with m + phi between "
                   f"{min(x_f, x_o):.4f} and {max(x_f, x_o):.4f}")
        else:
            gap = f"; from the other side (the box of {o_m} + 1/2 measured tail wavelengths) it stalled"
    return BoxVerdict("box_fold", (
        f"{start}, the family folds at L = {branch.fold_L:.6g} (m + phi = {x_f:.4f} k0 wavelengths, tail/core "
        f"{branch.fold_tail_ratio:.3g}) before the requested L = {box.L:.6g} (m + phi = {x_t:.4f}){gap}; {near}. "
        f"Boxes with m + phi in [{lo:.4f}, {hi:.4f}] hold it: try wavelengths={m_s}, box_phase={phi_s:.3f}, "
        f"or {tail_advice}"))
