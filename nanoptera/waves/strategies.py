"""What :func:`~nanoptera.waves.solve_wave` tries when Newton from the seed fails.

Each strategy is a small object with one method, ``attempt(ctx) -> Attempt``, on one
:class:`SolveContext` (the requested box, the Newton options, the FFT backend, the log of what
was done, the work counters). :data:`HOMOTOPY` lists them in the order they are tried:

1. :class:`HalfPhaseBox`: solve in the box with the same number m of tail wavelengths and box
   phase 1/2 (k0 midway between box modes, the principal-value tail, the best conditioned
   box), then continue in the box phase to the requested one on the fixed index grid;
2. :class:`NuFollowing`: continue in nu at box phase 1/2 (box following k0) from nu/4,
   nu/16, ... first, then in the box phase;
3. :class:`TailAdapted` (large tails: the tail's wavenumber k_tail exceeds k0 by up to a few
   per cent, the requested box drifts towards a resonance and the (m, phi)-family folds):
   continue in nu from nu/4, nu/16, ... in boxes holding m_tail + 1/2 *measured* tail
   wavelengths (:func:`tail_adapted_path`), then in L to the requested box; where those
   natural steps stop, pseudo-arclength in L (:mod:`~nanoptera.waves.boxfold`) tells a fold
   from a stall, and the family from the other side (m_tail + 1/2 +- 1 measured wavelengths) is
   tried. If both fold, the verdict is "box_fold" with the range of boxes that hold the wave
   and two boxes to try.
"""
from __future__ import annotations

import dataclasses
import math
import typing

import numpy as np

from continuation import ContinuationOptions, Natural, NewtonKrylov, Status, continuation

from . import symbol
from .box import Box
from .boxfold import BoxVerdict, box_length_branch, box_verdict
from .newton import NewtonOptions, NewtonResult, newton_krylov
from .problem import BoxLengthProblem, WaveProblem
from .seed import solitary_seed
from .tailbox import measured_k_tail
from .tails import TailFit, fit_tail
from .wave import WAVE_KINDS, diagnose, half_grid

__all__ = ["SolveContext", "Attempt", "Reached", "HalfPhaseBox", "NuFollowing", "TailAdapted", "HOMOTOPY",
           "tail_adapted_path", "BLEND_AFTER", "STEP_MAX_ITER"]

#: Newton iterations at most per continuation step
STEP_MAX_ITER = 15
#: continuation steps: the Newton iterations that keep the step (fewer grow it, up to x1.5 at <= 4,
#: more shrink it). Natural steps towards a box may have to jump across a fold of the family (the
#: converged wave is on another family of the same box: it is accepted, as a wave of the box, and
#: so the driver's step acceptance guard max_step_ratio is off); with newton_target = 4 the steps
#: grew too slowly to jump at nu = 0.3, c = 1 (a fold in nu at 0.1456 of the box following k0)
NEWTON_TARGET = 6
#: continuation steps at most
CONTINUATION_STEPS = 200
#: tail_adapted_path: failed steps in a row after which a halved step also shrinks the box change
BLEND_AFTER = 3


class _WaveCorrector(NewtonKrylov):
    """The wave Newton strategy (:meth:`~nanoptera.waves.newton.NewtonOptions.solver`) that also
    refuses a converged solution that is not a solitary wave or nanopteron, so that the
    continuation steps stay on the family."""

    @classmethod
    def of(cls, options: NewtonOptions, u0) -> "_WaveCorrector":
        base = options.solver(u0)
        return cls(**{f.name: getattr(base, f.name) for f in dataclasses.fields(base)})

    def solve(self, problem, u, p, options, **kw):
        res = super().solve(problem, u, p, options, **kw)
        nu, c = float(p["nu"]), float(p["c"])
        if res.converged and diagnose(res.u, problem.L(p), nu, c, symbol.k0(nu, c)).kind not in WAVE_KINDS:
            return dataclasses.replace(res, converged=False, status="trivial",
                                       message="Newton converged to a trivial wave (zero or periodic)")
        return res


class Reached(typing.NamedTuple):
    """Outcome of :meth:`SolveContext.continue_in`: ``u`` at the end (None if the end was not
    reached) and the last accepted point ``(s_last, u_last)`` (the start if no step was accepted)."""

    u: np.ndarray | None
    s_last: float
    u_last: np.ndarray


class Attempt(typing.NamedTuple):
    """Outcome of a strategy: ``u`` solving the requested box, or None with a verdict (why no
    wave fits the box) or None (the stage that failed is in the log)."""

    u: np.ndarray | None
    verdict: BoxVerdict | None = None
    #: the route that reached ``u`` when it is not the strategy's ``name`` (:attr:`~nanoptera.waves.Wave.start`)
    route: str | None = None


@dataclasses.dataclass
class SolveContext:
    """What every strategy of one :func:`~nanoptera.waves.solve_wave` call shares.

    Attributes
    ----------
    box : Box
        The requested box.
    options : NewtonOptions
    backend : str or FFTBackend
    log : list of str
        What was done (the wave's ``path``).
    seed : ndarray or None
        The half-grid seed of the requested box (None: the nu = 0 solitary wave is made here).
    newton_steps, krylov_steps : int
        Newton/GMRES work summed over every solve.
    """

    box: Box
    options: NewtonOptions
    backend: object = "pyfftw"
    log: list = dataclasses.field(default_factory=list)
    seed: np.ndarray | None = None
    newton_steps: int = 0
    krylov_steps: int = 0

    def count(self, n_newton: int, n_krylov: int) -> None:
        self.newton_steps += int(n_newton)
        self.krylov_steps += int(n_krylov)

    def newton(self, prob, u, p, options: NewtonOptions | None = None) -> NewtonResult:
        """Newton-Krylov (:func:`~nanoptera.waves.newton.newton_krylov`), its work counted."""
        res = newton_krylov(prob, u, p, self.options if options is None else options)
        self.count(res.n_newton, res.n_krylov)
        return res

    def is_wave(self, prob, res, p) -> bool:
        """A Newton result that converged to a solitary wave or nanopteron (not zero, not periodic)."""
        nu, c = float(p["nu"]), float(p["c"])
        return res.converged and diagnose(res.u, prob.L(p), nu, c, symbol.k0(nu, c)).kind in WAVE_KINDS

    def tail_fit(self, u, L: float, k0: float) -> TailFit:
        """The far-field sinusoid fit of the half-grid ``u`` in a box of length L."""
        return fit_tail(half_grid(u, L), u, k0)

    def solitary_seed(self, L: float) -> np.ndarray:
        return solitary_seed(self.box.N, L, self.box.c, self.backend)

    def continue_in(self, problem, param: str, u, p0: dict, s1: float, label: str, *, shown=None,
                    max_steps: int = CONTINUATION_STEPS) -> Reached:
        """Natural continuation (:class:`continuation.Natural`, tangent predictor) of the solution
        ``u`` of ``problem`` at ``p0`` in ``param`` to ``s1``.

        A step is accepted only if Newton converges to a solitary wave or nanopteron
        (:class:`_WaveCorrector`); a failed step is halved, and below 1e-6 of the whole interval
        the continuation stops (at a fold of the family, or where Newton's basin is too small).
        ``shown(s)``: the parameter as the log states it (default: s itself).
        """
        shown = shown or (lambda s: s)
        s0 = float(p0[param])
        span = abs(s1 - s0)
        up = s1 > s0
        copts = ContinuationOptions(
            ds=(s1 - s0) / 4.0, ds_min=1e-6 * span, ds_max=span, max_steps=max_steps,
            p_min=-math.inf if up else s1, p_max=s1 if up else math.inf, detect_folds=False,
            detect_branch_points=False, newton_target=NEWTON_TARGET, max_turn=math.pi, max_step_ratio=math.inf,
            progress=False,
            newton=dataclasses.replace(self.options.corrector(), max_iter=STEP_MAX_ITER))
        br = continuation(problem, u, p0, param, algorithm=Natural(predictor="tangent",
                                                                   corrector=_WaveCorrector.of(self.options, u)),
                          options=copts)
        self.count(br.info.get("newton_total", 0), br.info.get("krylov_total", 0))
        if br.status == Status.START_FAILED:
            self.log.append(f"{label}: no start at {shown(s0):.6g} ({br.message})")
            return Reached(None, s0, u)
        s_last, u_last = float(br[param][-1]), br.solution(-1)
        if br.status == Status.P_BOUND and s_last == s1:
            self.log.append(f"{label}: {shown(s0):.6g} -> {shown(s1):.6g} in {len(br) - 1} steps")
            return Reached(u_last, s_last, u_last)
        why = "step limit" if br.status == Status.MAX_STEPS else "step too small"
        self.log.append(f"{label}: {why} at {shown(s_last):.6g}")
        return Reached(None, s_last, u_last)

    def continue_box_length(self, N: int, p, u, L0: float, L1: float, label: str) -> Reached:
        """:meth:`continue_in` the box length from L0 (solution u) to L1 at fixed p (the
        parameter is the box scale s = L/L0 of :class:`~nanoptera.waves.problem.BoxLengthProblem`);
        ``s_last`` of the result is a box length."""
        got = self.continue_in(BoxLengthProblem(N, L0, backend=self.backend), "box_scale", u,
                               {"nu": p["nu"], "c": p["c"], "box_scale": 1.0}, L1 / L0, label,
                               shown=lambda s: s * L0)
        return Reached(got.u, got.s_last * L0, got.u_last)

    def L_of_phase(self, phi: float) -> float:
        """The k0 box of the requested m with box phase phi."""
        return 2 * math.pi * (self.box.wavelengths + phi) / self.box.k0

    def to_phase(self, u_half):
        """Continue the box phase 1/2 solution ``u_half`` to the requested phase (or None)."""
        box = self.box
        if u_half is None or abs(box.box_phase - 0.5) < 1e-14:
            return u_half
        L_half = self.L_of_phase(0.5)
        m = box.wavelengths
        return self.continue_in(BoxLengthProblem(box.N, L_half, backend=self.backend), "box_scale", u_half,
                                {"nu": box.nu, "c": box.c, "box_scale": 1.0}, self.L_of_phase(box.box_phase) / L_half,
                                "homotopy box phase", shown=lambda s: (m + 0.5) * s - m).u


class HalfPhaseBox:
    """Stage 1: the box of m + 1/2 k0 wavelengths, then continuation in the box phase."""

    name = "half_phase"

    def attempt(self, ctx: SolveContext) -> Attempt:
        box = ctx.box
        L_half = ctx.L_of_phase(0.5)
        seed = ctx.seed if ctx.seed is not None else ctx.solitary_seed(L_half)
        prob = WaveProblem(box.N, L=L_half, backend=ctx.backend)
        p = {"nu": box.nu, "c": box.c}
        res = ctx.newton(prob, seed, p)
        ctx.log.append(f"homotopy: box phase 1/2 newton {res.status}")
        return Attempt(ctx.to_phase(res.u if ctx.is_wave(prob, res, p) else None))


class NuFollowing:
    """Stage 2: continuation in nu from nu/4, nu/16, ... at box phase 1/2 with the box following
    k0, then in the box phase."""

    name = "nu_following"

    def attempt(self, ctx: SolveContext) -> Attempt:
        box = ctx.box
        nu, c, N, m = box.nu, box.c, box.N, box.wavelengths
        follow = WaveProblem(N, wavelengths=m, box_phase=0.5, backend=ctx.backend)
        nu_s = nu
        start = None
        for _ in range(6):
            nu_s /= 4.0
            ps = {"nu": nu_s, "c": c}
            if follow.L(ps) < 16.0:
                break
            r = ctx.newton(follow, ctx.solitary_seed(follow.L(ps)), ps)
            if ctx.is_wave(follow, r, ps):
                start = r.u
                break
        if start is None:
            ctx.log.append("homotopy: no starting point for the nu-continuation")
            return Attempt(None)
        ctx.log.append(f"homotopy: nu-continuation (box following k0) from nu={nu_s:.6g}")
        u = ctx.continue_in(follow, "nu", start, {"nu": nu_s, "c": c}, nu, "homotopy nu").u
        return Attempt(ctx.to_phase(u))


def _tail_adapted_start(ctx: SolveContext, N, c, nu_t, m_tail, L_for, step_opts):
    """(nu, u): the first of nu_t/4, nu_t/16, ... whose box of m_tail + 1/2 k0 wavelengths Newton
    solves from the solitary seed, or None."""
    nu = nu_t
    for _ in range(4):
        nu /= 4.0
        L = L_for(nu, 1.0)
        if L < 2 * (10.0 + 2 * math.pi / symbol.k0(nu, c)):
            break
        ps = {"nu": nu, "c": c}
        prob = WaveProblem(N, L=L, backend=ctx.backend)
        r = ctx.newton(prob, solitary_seed(N, L, c, ctx.backend), ps, step_opts)
        if ctx.is_wave(prob, r, ps):
            return nu, r.u
    return None


def tail_adapted_path(ctx: SolveContext, N, c, nu_t, m_tail):
    """Continuation in nu from a small nu to nu_t in boxes L = 2 pi (m_tail + 1/2)/k_tail.

    Returns ``(u, L, k_tail/k0)`` at nu_t, or None.
    """
    step_opts = dataclasses.replace(ctx.options, max_iter=STEP_MAX_ITER)

    def L_for(nu_, ratio):
        return 2 * math.pi * (m_tail + 0.5) / (symbol.k0(nu_, c) * ratio)

    start = _tail_adapted_start(ctx, N, c, nu_t, m_tail, L_for, step_opts)
    if start is None:
        ctx.log.append(f"homotopy: no start for the tail-adapted nu-continuation (m={m_tail})")
        return None
    nu, u = start
    ratio, dnu, steps = 1.0, nu, 0
    held = m_tail + 0.5  # measured tail wavelengths in the box of the last accepted step
    n_failed = 0  # failed steps since the last accepted one
    while nu < nu_t and steps < 200:
        steps += 1
        nn = min(nu + dnu, nu_t)
        ps = {"nu": nn, "c": c}
        # the box of m_tail + 1/2 measured wavelengths; after BLEND_AFTER failed steps the held count
        # goes linearly in nu to m_tail + 1/2 at nu_t instead, so that a shorter step is also a
        # smaller change of the box (k_tail/k0 can jump by 2 % between steps: nu = 0.2, c = 2)
        x = (held + (m_tail + 0.5 - held) * (nn - nu) / (nu_t - nu)) if n_failed >= BLEND_AFTER else m_tail + 0.5
        Lg = 2 * math.pi * x / (symbol.k0(nn, c) * ratio)
        prob = WaveProblem(N, L=Lg, backend=ctx.backend)
        r = ctx.newton(prob, u, ps, step_opts)
        if ctx.is_wave(prob, r, ps):
            tf = ctx.tail_fit(r.u, Lg, symbol.k0(nn, c))
            k_t = measured_k_tail(r.u, Lg, tf)
            if math.isfinite(k_t) and tf.amplitude > 1e-12 * r.u[0]:
                ratio = k_t / symbol.k0(nn, c)
            nu, u, L = nn, r.u, Lg
            held, n_failed = L * symbol.k0(nu, c) * ratio / (2 * math.pi), 0
            if r.n_newton <= 5:
                dnu *= 1.3
        else:
            dnu /= 2
            n_failed += 1
            if dnu < 1e-6 * nu_t:
                break
    if nu < nu_t:
        ctx.log.append(f"homotopy: tail-adapted nu-continuation (m={m_tail}) stopped at nu={nu:.6g}")
        return None
    ctx.log.append(f"homotopy: tail-adapted nu-continuation (m={m_tail}) in {steps} steps, k_tail/k0={ratio:.5f}")
    return u, L, ratio


class TailAdapted:
    """Stage 3: continuation in nu in boxes referred to the measured tail wavenumber, then in L
    (natural steps; where they stop, pseudo-arclength in L decides between a fold of the family
    and a stall), from one side and then from the other (``route`` "other_side")."""

    name = "tail_adapted"

    def attempt(self, ctx: SolveContext) -> Attempt:
        box = ctx.box
        nu, c, N, m, k0 = box.nu, box.c, box.N, box.wavelengths, box.k0
        p = {"nu": nu, "c": c}
        m_tail = m
        for retry in range(2):
            got = tail_adapted_path(ctx, N, c, nu, m_tail)
            if got is None:
                return Attempt(None)
            u, L_end, ratio = got
            measured = box.L * k0 * ratio / (2 * math.pi)  # measured tail wavelengths in the requested box
            if int(math.floor(measured)) == m_tail or retry == 1:
                break
            m_tail = max(1, int(math.floor(measured)))
            ctx.log.append(f"homotopy: requested box holds {measured:.3f} measured tail wavelengths; redo with m={m_tail}")
        reached = ctx.continue_box_length(N, p, u, L_end, box.L, "homotopy box length")
        if reached.u is not None:
            return Attempt(reached.u)
        branch = box_length_branch(ctx, box, reached.u_last, reached.s_last)
        if branch.u is not None:
            return Attempt(branch.u)
        # the other side: the family of the box holding one measured tail wavelength more (or less),
        # continued in L the other way. Its wave has a larger tail, whose larger k_tail moves the box
        # resonance out of the way (nu = 0.1, c = 1, (42, 0.75): 42.94 measured wavelengths, tail 12%)
        d = 1 if box.L > L_end else -1
        other = None
        got = tail_adapted_path(ctx, N, c, nu, m_tail + d) if m_tail + d >= 1 else None
        if got is not None:
            ctx.log.append(f"homotopy: the other side, from the box of {m_tail + d} + 1/2 measured tail wavelengths")
            reached = ctx.continue_box_length(N, p, got[0], got[1], box.L, "homotopy box length")
            if reached.u is not None:
                return Attempt(reached.u, route="other_side")
            other = box_length_branch(ctx, box, reached.u_last, reached.s_last)
            if other.u is not None:
                return Attempt(other.u, route="other_side")
            other = (other, got[1], m_tail + d)
        return Attempt(None, box_verdict(box, branch, L_end, m_tail, measured, L_end * k0 * ratio / (2 * math.pi), other))


#: the fallbacks of :func:`~nanoptera.waves.solve_wave`, in the order they are tried
HOMOTOPY = (HalfPhaseBox(), NuFollowing(), TailAdapted())
