"""``solve_wave``: exact traveling waves of the mass-in-mass chain (eqs. (35)–(38), kappa = 1).

Pipeline (cold start):

1. seed: the nu = 0 (monatomic Hertz) solitary wave of speed c (:mod:`~nanoptera.waves.seed`);
2. Newton-Krylov at the target (nu, c, box);
3. if that fails (e.g. nu = 0.2, c = 1, L = 120, dx = 0.01, where the seed iteration alone
   collapses to a small periodic wave and Newton from the seed stalls), the fallbacks of
   :data:`~nanoptera.waves.strategies.HOMOTOPY` in turn: box phase 1/2 then the phase; nu
   continuation with the box following k0; nu continuation in boxes referred to the measured
   tail, then the box length, with the fold diagnosis of :mod:`~nanoptera.waves.boxfold`;
4. the result is classified and checked (:func:`~nanoptera.waves.wave.make_wave`): only a
   solitary wave or nanopteron whose real-space residual is below ``rs_tol`` is "converged";
5. default grids, large tails: refined until the amplitude settles (:mod:`~nanoptera.waves.refine`).

``phase_reference="tail"`` sizes the box by the measured tail (:mod:`~nanoptera.waves.tailbox`).
"""
from __future__ import annotations

import dataclasses
import math
import time
import warnings

from .._validation import check_array, check_choice, check_int, check_tolerance
from . import interp
from .box import Box, NearResonanceWarning
from .newton import NewtonOptions
from .pego_english import pego_english
from .problem import WaveProblem
from .refine import AMPLITUDE_GRID_RTOL, MAX_REFINEMENTS, REFINE_TAIL_RATIO, refine_default_grid
from .seed import SEED_DX, SEED_TOL, coarse_start, solitary_seed
from .strategies import HOMOTOPY, SolveContext, tail_adapted_path
from .tailbox import TAIL_BOX_MAX_UPDATE, TAIL_BOX_RTOL, TAIL_PHASE_ATOL, TailBoxSecant
from .wave import (KINDS, PERIODIC_RATIO, RS_TOL, SOLITARY_RATIO, STATUS, TAIL_QUALITY_MAX, WAVE_KINDS, Wave,
                   classify, diagnose, make_wave)

__all__ = ["Wave", "solve_wave", "classify", "KINDS", "RS_TOL", "STATUS", "PHASE_REFERENCES", "TAIL_BOX_RTOL"]

#: box phases referred to k0 (the pole of eq. (37)) or to the measured tail wavenumber
PHASE_REFERENCES = ("k0", "tail")
#: which tails solve_wave reports: the even wave ("both") or also its causal form ("behind")
TAILS = ("both", "behind")
#: names other modules read from here
_REEXPORTED = (AMPLITUDE_GRID_RTOL, MAX_REFINEMENTS, REFINE_TAIL_RATIO, SEED_DX, SEED_TOL, TAIL_BOX_MAX_UPDATE,
               TAIL_PHASE_ATOL, PERIODIC_RATIO, SOLITARY_RATIO, TAIL_QUALITY_MAX)


def _check_call(tol, rs_tol, method, phase_reference, L):
    tol = check_tolerance("tol", tol)
    rs_tol = check_tolerance("rs_tol", rs_tol)
    check_choice("method", method, ("newton", "pego-english"))
    check_choice("phase_reference", phase_reference, PHASE_REFERENCES)
    if phase_reference == "tail" and L is not None:
        raise ValueError("phase_reference='tail' needs the box as wavelengths + box_phase, not L "
                         f"(got L={L!r})")
    if phase_reference == "tail" and method != "newton":
        raise ValueError(f"phase_reference='tail' needs method='newton'; got method={method!r}")
    return tol, rs_tol


def _variant(nu, c, cores, separation, tail, kw) -> Wave:
    """solve_wave with ``cores`` humps and/or the one-sided (tail-behind) form."""
    from .multihump import solve_multihump
    from .onesided import with_one_sided

    cores = check_int("cores", cores, 1)
    check_choice("tail", tail, TAILS)
    if cores == 1:
        wave = solve_wave(nu, c, **kw)
    else:
        if kw["phase_reference"] != "k0" or kw["method"] != "newton":
            raise ValueError("cores >= 2 needs phase_reference='k0' and method='newton'")
        mh = solve_multihump(nu, c, cores=cores, separation=separation, wavelengths=kw["wavelengths"],
                             box_phase=kw["box_phase"], L=kw["L"], dx=kw["dx"], n_points=kw["n_points"],
                             tol=max(kw["tol"], 1e-11), rs_tol=kw["rs_tol"], seed=kw["seed"], options=kw["options"])
        wave = dataclasses.replace(mh.wave, humps=mh.hump_positions, status=mh.status, message=mh.message)
    return with_one_sided(wave) if tail == "behind" else wave


def _newton_options(options, tol) -> NewtonOptions:
    opts = options or NewtonOptions(tol=tol)
    return opts if opts.tol == tol else dataclasses.replace(opts, tol=tol)


def solve_wave(nu: float, c: float, *, wavelengths: int | None = None, box_phase: float = 0.5,
               L: float | None = None, dx: float | None = None, n_points: int | None = None,
               tol: float = 1e-12, rs_tol: float = RS_TOL, method: str = "newton", seed=None,
               homotopy: bool = True, options: NewtonOptions | None = None, backend="pyfftw",
               warn: bool = True, phase_reference: str = "k0", cores: int = 1, separation: float = 2.0,
               tail: str = "both") -> Wave:
    """Compute the traveling wave of speed ``c`` of the chain with mass ratio ``nu``.

    Parameters
    ----------
    nu : float in [0, inf)
        Mass ratio of the resonators (nu = 0: monatomic Hertz chain, solitary wave).
    c : float in (0, inf)
        Wave speed (kappa = 1 units of eq. (33)/eq. (34)).
    wavelengths : int, optional
        Box of ``wavelengths + box_phase`` tail wavelengths, L = 2 pi (m + phi)/k0.
    box_phase : float in (0, 1)
        Default 1/2 (k0 midway between box modes).
    L : float, optional
        Box length instead of wavelengths (default: ~80 for nu > 0, 40 for nu = 0).
    dx : float, optional
        Grid spacing (default :data:`~nanoptera.waves.box.DEFAULT_DX`, at least 24 points
        per tail wavelength); ``n_points`` sets N directly. With neither (and Newton), large
        tails are re-solved on finer grids until the amplitude settles to 1e-8
        (:func:`~nanoptera.waves.refine.refine_default_grid`).
    tol : float in (0, 1)
        Relative residual target of the spectral system.
    rs_tol : float in (0, 1)
        Tolerance on the real-space residual for the wave to count as converged.
    method : {"newton", "pego-english"}
        Newton-Krylov (default) or the stabilized fixed-point iteration alone.
    seed : ndarray, optional
        Initial half-grid profile (N/2 + 1 values), e.g. a neighbouring solution (warm start).
    homotopy : bool
        Allow the box-phase / nu continuation fallback when Newton from the seed fails.
    options : NewtonOptions, optional
    backend : {"pyfftw", "scipy", "numpy"}
    warn : bool
        Emit :class:`~nanoptera.waves.box.NearResonanceWarning` for a near-resonant box.
    phase_reference : {"k0", "tail"}
        What ``wavelengths + box_phase`` count: wavelengths 2 pi/k0 of the pole of eq. (37)
        (default), or of the measured tail, 2 pi/k_tail (:attr:`Wave.tail_wavenumber`), with L
        solved self-consistently (:mod:`~nanoptera.waves.tailbox`): the tail then has the same
        phase relative to the core in every box, so the tail amplitude at fixed phi is box
        independent (docs/waves.md). Needs ``method="newton"`` and ``wavelengths``/``box_phase``
        (not ``L``); ignored for nu = 0 and for waves without a tail.
    cores : int >= 1
        ``cores >= 2`` seeds that many Hertz cores ``separation`` sites apart (k0 box, Newton;
        :func:`~nanoptera.waves.multihump.solve_multihump`); ``Wave.humps``: where they settle.
    separation : float > 0
        Distance of the seeded cores (the solution chooses its own).
    tail : {"both", "behind"}
        ``"behind"`` also gives the causal form, tail behind only (``Wave.one_sided``: wake
        amplitude, frequency, decay by energy balance; :mod:`nanoptera.waves.onesided`).

    Returns
    -------
    Wave

    Examples
    --------
    >>> from nanoptera import solve_wave
    >>> w = solve_wave(0.0, 1.0)
    >>> w.kind, round(w.amplitude, 6)
    ('solitary', 1.487359)
    """
    t0 = time.perf_counter()
    tol, rs_tol = _check_call(tol, rs_tol, method, phase_reference, L)
    given = dict(wavelengths=wavelengths, box_phase=box_phase, L=L, dx=dx, n_points=n_points, tol=tol,
                 rs_tol=rs_tol, method=method, seed=seed, homotopy=homotopy, options=options, backend=backend,
                 warn=warn, phase_reference=phase_reference)
    if cores != 1 or tail != "both":
        return _variant(nu, c, cores, separation, tail, given)
    with warnings.catch_warnings():
        if not warn:
            warnings.simplefilter("ignore", NearResonanceWarning)
        box = Box.make(nu, c, wavelengths=wavelengths, box_phase=box_phase, L=L, dx=dx, n_points=n_points,
                       warn=warn)
    wave, finer = _solve_and_finer(box, t0, given)
    refine = dx is None and n_points is None and method == "newton"
    return refine_default_grid(wave, finer, t0) if refine else wave


def _solve_and_finer(box: Box, t0: float, given: dict):
    """The wave of ``box`` and ``finer(w)``, the same problem on 2 w.N points seeded by ``w``
    (:func:`~nanoptera.waves.refine.refine_default_grid`); ``given``: solve_wave's arguments."""
    same = {k: given[k] for k in ("tol", "rs_tol", "homotopy", "options", "backend")}
    m, phi = given["wavelengths"], given["box_phase"]
    if given["phase_reference"] == "tail" and box.nu > 0:
        def finer(w):
            return _solve_tail_referenced(Box.make(w.nu, w.c, wavelengths=m, box_phase=phi, n_points=2 * w.N,
                                                   warn=False),
                                          time.perf_counter(), seed=interp.refine(w.u), seed_L=w.L, **same)
        return _solve_tail_referenced(box, t0, seed=given["seed"], **same), finer

    def finer(w):
        return solve_wave(w.nu, w.c, n_points=2 * w.N, seed=interp.refine(w.u), wavelengths=m, box_phase=phi,
                          L=given["L"], warn=False, phase_reference=given["phase_reference"], **same)
    return _solve_in_box(box, t0, method=given["method"], seed=given["seed"], **same), finer


def _first_solve(ctx: SolveContext, prob: WaveProblem, p: dict, seed):
    """Newton in the requested box from the caller's seed, or from the coarse-grid solution
    (:func:`~nanoptera.waves.seed.coarse_start`), or from the nu = 0 wave on the requested grid
    (where the coarse solve fails or its start does not lead to a wave): ``(result, diagnosis, start)``."""
    box = ctx.box

    def newton_from(u0, options=None):
        res = ctx.newton(prob, u0, p, options)
        return res, diagnose(res.u, box.L, box.nu, box.c, box.k0)

    if seed is not None:
        u0 = check_array("seed", seed, shape=(box.n_half,))
        ctx.log.append("seed: given")
        res, diag = newton_from(u0)
        ctx.log.append(f"newton: {res.status} ({res.n_newton} steps)")
        return res, diag, "given"
    coarse = coarse_start(box.N, box.L, box.nu, box.c, box.k0, ctx.options, ctx.backend)
    if coarse is not None:
        ctx.count(coarse.result.n_newton, coarse.result.n_krylov)
    if coarse is not None and coarse.u is None:
        ctx.log.append(f"seed: Newton at nu on the coarse grid N = {coarse.n_points} {coarse.result.status}; "
                       "the nu=0 wave on this grid instead")
    elif coarse is not None:
        res, diag = newton_from(coarse.u, coarse.fine_options(ctx.options))
        if res.converged and diag.kind in WAVE_KINDS:
            ctx.log.append(f"seed: nu=0 solitary wave (Pego-English), Newton at nu on the coarse grid N = "
                           f"{coarse.n_points} ({coarse.result.n_newton} steps), interpolated")
            ctx.log.append(f"newton: {res.status} ({res.n_newton} steps)")
            return res, diag, "seed"
        ctx.log.append(f"seed: Newton from the coarse-grid solution (N = {coarse.n_points}) {res.status} "
                       f"({diag.kind}); the nu=0 wave on this grid instead")
    ctx.seed = solitary_seed(box.N, box.L, box.c, ctx.backend)
    ctx.log.append("seed: nu=0 solitary wave (Pego-English)")
    res, diag = newton_from(ctx.seed)
    ctx.log.append(f"newton: {res.status} ({res.n_newton} steps)")
    return res, diag, "seed"


def _solve_in_box(box: Box, t0: float, *, method, seed, tol, rs_tol, homotopy, options, backend) -> Wave:
    """solve_wave in the given box (k0 reference): seed, Newton (or Pego-English), fallbacks."""
    p = {"nu": box.nu, "c": box.c}
    ctx = SolveContext(box, _newton_options(options, tol), backend)
    prob = WaveProblem(box.N, L=box.L, backend=backend)
    if method == "pego-english":
        if seed is not None:
            u0 = check_array("seed", seed, shape=(box.n_half,))
            ctx.log.append("seed: given")
        else:
            u0 = solitary_seed(box.N, box.L, box.c, backend)
            ctx.log.append("seed: nu=0 solitary wave (Pego-English)")
        pe = pego_english(prob, u0, p, tol=tol, max_iter=20000)
        status = {"converged": "converged", "collapsed": "pe_collapsed"}.get(pe.status, "pe_max_iter")
        ctx.log.append(f"pego-english: {pe.status} in {pe.n_iter} iterations")
        return make_wave(box, pe.u, status, pe.residual, None, ctx.log, rs_tol, backend,
                         time.perf_counter() - t0, start="given" if seed is not None else "seed")
    res, diag, start = _first_solve(ctx, prob, p, seed)
    detail = verdict = None  # why no wave was found, when the homotopy says
    if not (res.converged and diag.kind in WAVE_KINDS) and homotopy and box.nu > 0:
        got = None
        for strategy in HOMOTOPY:
            got = strategy.attempt(ctx)
            if got.u is not None or got.verdict is not None:
                break
        if got.u is not None:
            res = ctx.newton(prob, got.u, p)
            ctx.log.append(f"newton (after homotopy): {res.status}")
            diag, start = None, got.route or strategy.name
        elif got.verdict is not None:
            verdict, detail = got.verdict
        else:
            detail = f"homotopy failed ({ctx.log[-1]})"
    return make_wave(box, res.u, verdict or res.status, res.residual_norm, res, ctx.log, rs_tol, backend,
                     time.perf_counter() - t0, (ctx.newton_steps, ctx.krylov_steps), detail=detail,
                     diagnosis=diag, start=start)


def _tail_starts(box: Box, ctx: SolveContext, seed, seed_L, first: list, solve_kw: dict):
    """The starts of the tail-referenced box, in order (each ``(name, start)``, ``start()`` ->
    (u, L) or None; the name is :attr:`~nanoptera.waves.Wave.start` of a wave reached from it):
    the seed in the box of length ``seed_L``; the k0 box (m, phi) if it converges to a wave
    holding m + a fraction measured tail wavelengths (a start across an integer would have to
    cross a box resonance); the box of about m + 1/2 measured tail wavelengths reached by
    :func:`~nanoptera.waves.strategies.tail_adapted_path` (large tails: the k0 box can lie in a
    fold gap, or on a branch whose measured phase never reaches phi); the k0 box (m, 1/2)."""
    m, phi, N = box.wavelengths, box.box_phase, box.N

    def k0_box(phase, given):
        def start():
            w = solve_wave(box.nu, box.c, wavelengths=m, box_phase=phase, seed=given, **solve_kw)
            ctx.log.extend(w.path)
            ctx.count(w.n_newton_total, w.n_krylov_total)
            first.append(w)
            held = w.tail_wavenumber * w.L / (2 * math.pi)  # measured tail wavelengths in the k0 box
            if not w.converged:
                ctx.log.append(f"phase reference tail: k0 box (m={m}, phi={phase:g}) {w.status}")
                return None
            if w.kind == "nanopteron" and math.isfinite(held) and math.floor(held) != m:
                ctx.log.append(f"phase reference tail: k0 box (m={m}, phi={phase:g}) holds {held:.4f} measured "
                               f"tail wavelengths, not {m} + a fraction")
                return None
            return w.u, w.L
        return start

    def tail_adapted():
        ctx.log.append(f"phase reference tail: start from the box of {m} + 1/2 measured tail wavelengths")
        got = tail_adapted_path(ctx, N, box.c, box.nu, m)
        return None if got is None else (got[0], got[1])

    starts = []
    if seed_L is not None:
        u_seed = check_array("seed", seed, shape=(box.n_half,))
        ctx.log.append(f"seed: given, in the box L = {seed_L:.12g}")
        starts.append(("given", lambda: (u_seed, seed_L)))
        seed = None
    starts.append(("k0_box", k0_box(phi, seed)))
    if solve_kw["homotopy"]:
        starts.append(("tail_adapted", tail_adapted))
    if abs(phi - 0.5) > 1e-14:
        starts.append(("k0_box_half", k0_box(0.5, None)))
    return starts


def _solve_tail_referenced(box: Box, t0: float, *, tol, rs_tol, seed, homotopy, options, backend,
                           seed_L: float | None = None) -> Wave:
    """solve_wave with ``phase_reference="tail"``: a start (:func:`_tail_starts`), then the secant
    on the box length (:class:`~nanoptera.waves.tailbox.TailBoxSecant`) until one succeeds."""
    m, phi, N = box.wavelengths, box.box_phase, box.N
    kw = dict(n_points=N, tol=tol, rs_tol=rs_tol, homotopy=homotopy, options=options, backend=backend, warn=False)
    ctx = SolveContext(box, _newton_options(options, tol), backend)
    first = []  # the k0 box (m, phi) wave, for the failure report
    secant = TailBoxSecant(m, phi)
    tried = False
    for name, start in _tail_starts(box, ctx, seed, seed_L, first, kw):
        got = start()
        if got is None:
            continue
        tried = True
        done = secant.solve(ctx, Box(nu=box.nu, c=box.c, L=got[1], N=N), got[0])
        if done is not None and done[1].converged:
            tbox, res = done
            return make_wave(tbox, res.u, res.status, res.residual_norm, res, ctx.log, rs_tol, backend,
                             time.perf_counter() - t0, (ctx.newton_steps, ctx.krylov_steps), wavelengths=m,
                             box_phase=phi, phase_reference="tail", start=name)
    w = first[0] if first else None
    if w is None:  # only the seed was tried (and failed), and no other start exists
        w = solve_wave(box.nu, box.c, wavelengths=m, box_phase=phi, **kw)
    # a k0 box refused as a start may be a converged wave: it is not one of this box
    status = "tail_phase_failed" if tried or w.converged else w.status
    detail = f"{ctx.log[-1]}" if tried else f"no start: the k0 box (m={m}, phi={phi:g}): {w.message}"
    return make_wave(Box(nu=box.nu, c=box.c, L=w.L, N=N), w.u, status, w.residual, w.newton, ctx.log, rs_tol,
                     backend, time.perf_counter() - t0, (ctx.newton_steps, ctx.krylov_steps), wavelengths=m,
                     box_phase=phi, phase_reference="tail", detail=detail, start="k0_box")
