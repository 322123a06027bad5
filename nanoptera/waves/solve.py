"""``solve_wave``: exact traveling waves of the mass-in-mass chain (eqn5-eqn8, kappa = 1).

Pipeline (cold start):

1. seed: the nu = 0 (monatomic Hertz) solitary wave of speed c, from the
   Petviashvili-stabilized Pego-English iteration (always converges there) to 1e-8 on a
   coarse grid N/2^k (dx <= 0.025), spectrally interpolated to the target grid;
2. Newton-Krylov at the target (nu, c, box);
3. if that fails (e.g. nu = 0.2, c = 1, L = 120, dx = 0.01, where the seed iteration
   alone collapses to a small periodic wave and Newton from the seed stalls), a
   homotopy: solve in the box with the same number m of tail wavelengths and box
   phase 1/2 (k0 midway between box modes, the principal-value tail, the best
   conditioned box), then continue in the box phase to the requested one on the
   fixed index grid; if the phase-1/2 box fails, continue in nu at box phase 1/2 (box
   following k0) from nu/4, nu/16, ... first;
4. if that fails too (large tails: the tail's wavenumber k_tail exceeds k0 by up to a few
   per cent, the requested box drifts towards a resonance and the (m, phi)-family folds),
   continue in nu from nu/4, nu/16, ... in boxes holding m_eff + 1/2 *measured* tail
   wavelengths (L = 2 pi (m_eff + 1/2)/k_tail, k_tail from the tail fit of the previous
   step), m_eff chosen so that the requested box holds between m_eff and m_eff + 1 of them,
   then continue in L to the requested box; where those natural steps stop, pseudo-arclength
   in L (:class:`~nanoptera.waves.problem.BoxLengthProblem`) tells a fold from a stall, and the
   family from the other side (m_eff + 1/2 +- 1 measured wavelengths, continued the other way)
   is tried. If both fold, the status is "box_fold" and the message gives both folds, the range
   of boxes that hold the wave and two boxes to try (a k0 box and a tail-referenced one).

Every result is classified ("solitary", "nanopteron", "zero", "periodic") and carries
the real-space residual of eqn5/eqn6 at off-grid points; only a wave of kind
"solitary"/"nanopteron" whose real-space residual is below ``rs_tol`` is "converged".
"""
from __future__ import annotations

import dataclasses
import functools
import math
import time
import typing
import warnings

import numpy as np

from continuation import ContinuationOptions, PseudoArclength, Status, continuation

from .._validation import check_array, check_choice, check_tolerance
from . import interp, symbol
from .box import DEFAULT_DX, Box, NearResonanceWarning
from .newton import NewtonOptions, NewtonResult, newton_krylov
from .pego_english import pego_english
from .problem import BoxLengthProblem, WaveProblem
from .tails import TailFit, far_field_start, fit_tail, fit_wave_train

__all__ = ["Wave", "solve_wave", "classify", "KINDS", "RS_TOL", "STATUS", "PHASE_REFERENCES", "TAIL_BOX_RTOL"]

KINDS = ("solitary", "nanopteron", "zero", "periodic")
#: default tolerance on the real-space residual (relative to max R_+^{3/2})
RS_TOL = 1e-4
#: tail amplitude (relative to the core amplitude) below which a wave counts as solitary
SOLITARY_RATIO = 1e-9
#: tail amplitude (relative to the core) above which there is no distinct core
PERIODIC_RATIO = 0.5
#: largest rms misfit / amplitude of the far-field sinusoid fit of a nanopteron (measured:
#: <= 0.23 for tails up to 22% of the core; a core in the far field gives ~7)
TAIL_QUALITY_MAX = 1.0

STATUS = {
    "converged": "converged",
    "trivial": "Newton converged, but to a trivial wave (zero or periodic), not a solitary wave/nanopteron",
    "under_resolved": "Newton converged, but the real-space residual exceeds rs_tol: refine dx",
    "max_iter": "Newton iteration limit reached before tol",
    "line_search_failed": "Newton stalled (line search failed)",
    "collapsed": "iterate collapsed to the zero solution",
    "non_finite": "non-finite values",
    "diverged": "Newton diverged (residual grew past divergence_factor times the first one)",
    "pe_max_iter": "Pego-English iteration limit reached",
    "pe_collapsed": "Pego-English iteration collapsed to the zero solution",
    "tail_phase_failed": "the box could not be made to hold m + phi measured tail wavelengths "
                         "(phase_reference='tail')",
    "box_fold": "this box cannot hold this wave at this phase: the family of boxes continued from a "
                "box that holds it folds before the requested box",
    "box_stalled": "the continuation in the box length towards the requested box stalled without a fold",
}
#: default grid: waves with tail/core above this are refined until the amplitude settles
REFINE_TAIL_RATIO = 0.03
#: default grid: relative change of the amplitude under halving dx that ends the refinement
AMPLITUDE_GRID_RTOL = 1e-8
#: default grid: at most this many halvings of dx
MAX_REFINEMENTS = 3
#: box phases referred to k0 (the pole of eqn7) or to the measured tail wavenumber
PHASE_REFERENCES = ("k0", "tail")
#: phase_reference="tail": stop when the box length changes by less than this (relative)
TAIL_BOX_RTOL = 1e-10


@dataclasses.dataclass(frozen=True, eq=False)
class Wave:
    """A traveling wave Delta_i(t) = R(i - c t), d_i(t) = S(i - c t) on a periodic box.

    Attributes
    ----------
    xi, R, S : ndarray
        Centred full grid xi in [-L/2, L/2) and the profiles there.
    nu, c, L : float
    N : int
        Grid points on the full box; ``dx = L/N``.
    wavelengths, box_phase : int or None, float
        Box as m + phi tail wavelengths (None/nan for nu = 0), counted in wavelengths
        2 pi/k0 (``phase_reference="k0"``) or 2 pi/k_tail of the measured tail
        (``phase_reference="tail"``).
    amplitude : float
        Maximum of the continuum profile R(xi) (spectral interpolation + Newton on R').
    tail_amplitude, tail_phase : float
        From the far-field sinusoid fit ``tail`` (:class:`~nanoptera.waves.tails.TailFit`).
    k_tail : float
        The measured tail wavenumber: the far-field wave train with harmonics
        (:func:`~nanoptera.waves.tails.fit_wave_train`), the wavenumber that the box of
        ``phase_reference="tail"`` and :attr:`tail_box_phase` refer to (nan for a wave
        without a measurable tail, e.g. solitary). ``tail.wavenumber`` is the single
        sinusoid's, biased by the tail's harmonics.
    residual : float
        Relative residual ||G||_inf/||R||_inf of the spectral system.
    real_space_residual : float
        eqn5/eqn6 at off-grid points (:func:`~nanoptera.waves.interp.real_space_residual`).
    kind : {"solitary", "nanopteron", "zero", "periodic"}
    status, message : str
    newton : NewtonResult or None
    path : tuple of str
        What the solver did (seed, homotopy stages).
    u : ndarray
        R on the half grid xi_j = j dx, j = 0..N/2 (the unknown of :class:`WaveProblem`).
    n_newton_total, n_krylov_total : int
        Newton steps and GMRES iterations summed over all solves (homotopy included).
    wall_s : float
    phase_reference : {"k0", "tail"}
        What ``wavelengths``/``box_phase`` count (see :func:`solve_wave`).
    """

    xi: np.ndarray
    R: np.ndarray
    S: np.ndarray
    nu: float
    c: float
    L: float
    N: int
    wavelengths: int | None
    box_phase: float
    amplitude: float
    tail_amplitude: float
    tail_phase: float
    tail: TailFit
    residual: float
    real_space_residual: float
    kind: str
    status: str
    message: str
    newton: NewtonResult | None
    path: tuple
    wall_s: float
    u: np.ndarray = dataclasses.field(repr=False, default=None)
    n_newton_total: int = 0
    n_krylov_total: int = 0
    phase_reference: str = "k0"

    @functools.cached_property
    def k_tail(self) -> float:
        """The measured tail wavenumber (wave train with harmonics): see the class docstring."""
        if self.u is None or not np.all(np.isfinite(self.u)):
            return math.nan
        return _k_tail(self.xi_half, self.u, self.tail)

    @property
    def converged(self) -> bool:
        return self.status == "converged"

    @property
    def dx(self) -> float:
        return self.L / self.N

    @property
    def k0(self) -> float:
        return symbol.k0(self.nu, self.c)

    @property
    def tail_box_phase(self) -> float:
        """Box phase seen by the tail: frac(k_tail L / (2 pi)), k_tail = :attr:`k_tail` (wave train)."""
        x = self.k_tail * self.L / (2 * math.pi)
        return x - math.floor(x) if math.isfinite(x) else math.nan

    @property
    def xi_half(self) -> np.ndarray:
        return np.arange(self.N // 2 + 1) * self.dx

    def _half(self, f):
        return np.concatenate([f[self.N // 2:], f[:1]])

    def R_at(self, xi, derivative: int = 0) -> np.ndarray:
        """Spectral interpolant of R (or a derivative) at arbitrary points."""
        return interp.evaluate(interp.coefficients(self.u), self.L, xi, derivative)

    def S_at(self, xi, derivative: int = 0) -> np.ndarray:
        """Spectral interpolant of S at arbitrary points."""
        return interp.evaluate(interp.coefficients(self._half(self.S)), self.L, xi, derivative)

    def summary(self) -> dict:
        """The scalar facts (JSON-ready)."""
        return {
            "nu": self.nu, "c": self.c, "L": self.L, "N": self.N, "dx": self.dx,
            "wavelengths": self.wavelengths, "box_phase": self.box_phase, "k0": self.k0,
            "phase_reference": self.phase_reference, "tail_box_phase": self.tail_box_phase,
            "amplitude": self.amplitude, "tail_amplitude": self.tail_amplitude, "tail_phase": self.tail_phase,
            "tail_wavenumber": self.k_tail, "tail_sinusoid_wavenumber": self.tail.wavenumber,
            "tail_fit_quality": self.tail.quality,
            "residual": self.residual, "real_space_residual": self.real_space_residual,
            "kind": self.kind, "status": self.status, "message": self.message, "converged": self.converged,
            "newton_iterations": self.n_newton_total, "krylov_iterations": self.n_krylov_total,
            "path": list(self.path), "wall_s": self.wall_s,
        }


def classify(amplitude: float, tail_amplitude: float, c: float, max_abs: float, tail_quality: float = 0.0) -> str:
    """Kind of a solution from its core and far-field amplitudes.

    Parameters
    ----------
    amplitude : float
        Core amplitude R(0).
    tail_amplitude : float
        Far-field sinusoid amplitude (:class:`~nanoptera.waves.tails.TailFit`).
    c : float
        Wave speed (the zero test is relative to the Hertz scale c^4 of eqn7).
    max_abs : float
        max |R| over the box.
    tail_quality : float
        rms misfit / amplitude of the far-field fit; above :data:`TAIL_QUALITY_MAX` the far
        field is not a sinusoid (e.g. a second core at xi = L/2: a periodic train), "periodic".

    Returns
    -------
    {"zero", "periodic", "solitary", "nanopteron"}
    """
    if not max_abs > 1e-8 * c ** 4:
        return "zero"
    if not amplitude > 0 or tail_amplitude >= PERIODIC_RATIO * amplitude:
        return "periodic"
    if tail_amplitude > SOLITARY_RATIO * amplitude and not tail_quality <= TAIL_QUALITY_MAX:
        return "periodic"
    if tail_amplitude <= SOLITARY_RATIO * amplitude:
        return "solitary"
    return "nanopteron"


#: the seed is iterated on the coarsest grid N / 2^k with spacing <= SEED_DX (the nu = 0 core is
#: ~5 sites wide; at dx = 0.025 its amplitude is converged to 1e-8) and interpolated spectrally
SEED_DX = DEFAULT_DX
#: Pego-English tolerance of the seed: it only starts Newton at nu > 0 (an O(nu) distance away)
SEED_TOL = 1e-8


def _solitary_seed(N: int, L: float, c: float, backend) -> np.ndarray:
    """The nu = 0 Hertz solitary wave of speed c on the grid (Petviashvili iteration).

    Iterated to ``SEED_TOL`` on the coarsest grid N/2^k (N/2^k even) with L/(N/2^k) <= SEED_DX,
    then refined to N points by spectral interpolation (:func:`~nanoptera.waves.interp.refine`).
    """
    n_c, levels = N, 0
    while n_c % 4 == 0 and n_c // 2 >= 8 and L / (n_c // 2) <= SEED_DX:
        n_c //= 2
        levels += 1
    prob = WaveProblem(n_c, L=L, backend=backend)
    p = {"nu": 0.0, "c": c}
    x = prob.grid(p)
    u = pego_english(prob, 1.5 * c ** 4 * np.exp(-x * x / 4.0), p, tol=SEED_TOL, max_iter=2000).u
    for _ in range(levels):
        u = interp.refine(u, backend)
    return u


class _Work:
    """Newton/GMRES work summed over every solve of one solve_wave call."""

    def __init__(self):
        self.newton = 0
        self.krylov = 0

    def __call__(self, *args, **kw):
        res = newton_krylov(*args, **kw)
        self.newton += res.n_newton
        self.krylov += res.n_krylov
        return res


def _centred(u: np.ndarray) -> tuple[np.ndarray, bool]:
    """The even profile with its core at xi = 0.

    The periodic box has two centres of symmetry, xi = 0 and xi = L/2; Newton may put the core
    on either. Reversing the half grid is the exact shift by L/2 (u_j = R(j dx) ->
    R(j dx + L/2) = u_{N/2 - j}), the same periodic wave.
    """
    if u.size > 2 and np.all(np.isfinite(u)) and int(np.argmax(u)) > (u.size - 1) // 2:
        return u[::-1].copy(), True
    return u, False


def _kind_of(prob, u, p) -> str:
    u = _centred(u)[0]
    xi = prob.grid(p)
    nu, c = float(p["nu"]), float(p["c"])
    tf = fit_tail(xi, u, symbol.k0(nu, c))
    return classify(float(u[0]), tf.amplitude, c, float(np.max(np.abs(u))), tf.quality)


def _is_wave(prob, res, p) -> bool:
    """A Newton result that converged to a solitary wave or nanopteron (not zero, not periodic)."""
    return res.converged and _kind_of(prob, res.u, p) in ("solitary", "nanopteron")


class _Reached(typing.NamedTuple):
    """Outcome of :func:`_continue`: ``u`` at the end (None if the end was not reached) and the
    last accepted point ``(s_last, u_last)`` (the start if no step was accepted)."""

    u: np.ndarray | None
    s_last: float
    u_last: np.ndarray


def _continue(make_problem, u, s0, s1, p_of, opts, path, label, work, max_steps=200) -> _Reached:
    """Natural continuation in a scalar s from s0 (solution u) to s1 with a secant predictor.

    Steps that do not converge to a solitary wave/nanopteron are halved; below 1e-6 |s1 - s0|
    the continuation stops (at a fold of the family in s, or where Newton's basin is too small).
    """
    s, u_prev, s_prev = s0, None, None
    ds = (s1 - s0) / 4.0
    steps = 0
    while (s1 - s) * math.copysign(1, s1 - s0) > 1e-15 and steps < max_steps:
        steps += 1
        sn = s + ds
        if (s1 - sn) * math.copysign(1, s1 - s0) < 0:
            sn = s1
        guess = u if u_prev is None else u + (u - u_prev) * (sn - s) / (s - s_prev)
        res = work(make_problem(sn), guess, p_of(sn), dataclasses.replace(opts, max_iter=15))
        if _is_wave(make_problem(sn), res, p_of(sn)):
            u_prev, s_prev, u, s = u, s, res.u, sn
            if res.n_newton <= 4:
                ds *= 1.5
        else:
            ds /= 2
            if abs(ds) < 1e-6 * max(abs(s1 - s0), 1e-300):
                path.append(f"{label}: step too small at {s:.6g}")
                return _Reached(None, s, u)
    if steps >= max_steps:
        path.append(f"{label}: step limit at {s:.6g}")
        return _Reached(None, s, u)
    path.append(f"{label}: {s0:.6g} -> {s1:.6g} in {steps} steps")
    return _Reached(u, s, u)


def solve_wave(nu: float, c: float, *, wavelengths: int | None = None, box_phase: float = 0.5,
               L: float | None = None, dx: float | None = None, n_points: int | None = None,
               tol: float = 1e-12, rs_tol: float = RS_TOL, method: str = "newton", seed=None,
               homotopy: bool = True, options: NewtonOptions | None = None, backend="pyfftw",
               warn: bool = True, phase_reference: str = "k0") -> Wave:
    """Compute the traveling wave of speed ``c`` of the chain with mass ratio ``nu``.

    Parameters
    ----------
    nu : float in [0, inf)
        Mass ratio of the resonators (nu = 0: monatomic Hertz chain, solitary wave).
    c : float in (0, inf)
        Wave speed (kappa = 1 units of eqn3/eqn4).
    wavelengths : int, optional
        Box of ``wavelengths + box_phase`` tail wavelengths, L = 2 pi (m + phi)/k0.
    box_phase : float in (0, 1)
        Default 1/2 (k0 midway between box modes).
    L : float, optional
        Box length instead of wavelengths (default: ~80 for nu > 0, 40 for nu = 0).
    dx : float, optional
        Grid spacing (default :data:`~nanoptera.waves.box.DEFAULT_DX`, at least 24 points
        per tail wavelength); ``n_points`` sets N directly. With neither (and Newton), waves
        whose tail exceeds :data:`REFINE_TAIL_RATIO` of the core are re-solved on finer grids
        until the amplitude changes by <= :data:`AMPLITUDE_GRID_RTOL` (see
        :func:`_refine_default_grid`), so the default amplitude is grid converged to 1e-8.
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
        What ``wavelengths + box_phase`` count. ``"k0"`` (default): wavelengths 2 pi/k0 of the
        pole of eqn7, L = 2 pi (m + phi)/k0. ``"tail"``: wavelengths 2 pi/k_tail of the
        measured tail (:attr:`Wave.k_tail`, the far-field wave train with harmonics of
        :func:`~nanoptera.waves.tails.fit_wave_train`, as in
        :class:`nanoptera.families.TailBoxProblem`; it exceeds k0 by a finite-amplitude shift),
        L = 2 pi (m + phi)/k_tail solved self-consistently (the k0 box first, then
        L <- 2 pi (m + phi)/k_tail(L) with Newton warm starts until L changes by less than
        :data:`TAIL_BOX_RTOL`). The tail then has the same phase relative to the core in
        every box, so the tail amplitude at fixed phi is box independent (m vs 1.5 m:
        6e-7 instead of 1.2e-2 at nu = 0.1, phi = 0.3; docs/waves.md). Needs
        ``method="newton"`` and the box given by ``wavelengths``/``box_phase`` (not ``L``);
        ignored for nu = 0 and for waves without a tail.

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
    tol = check_tolerance("tol", tol)
    rs_tol = check_tolerance("rs_tol", rs_tol)
    check_choice("method", method, ("newton", "pego-english"))
    check_choice("phase_reference", phase_reference, PHASE_REFERENCES)
    if phase_reference == "tail" and L is not None:
        raise ValueError("phase_reference='tail' needs the box as wavelengths + box_phase, not L "
                         f"(got L={L!r})")
    if phase_reference == "tail" and method != "newton":
        raise ValueError(f"phase_reference='tail' needs method='newton'; got method={method!r}")
    with warnings.catch_warnings():
        if not warn:
            warnings.simplefilter("ignore", NearResonanceWarning)
        box = Box.make(nu, c, wavelengths=wavelengths, box_phase=box_phase, L=L, dx=dx, n_points=n_points,
                       warn=warn)
    nu, c, N, Lb = box.nu, box.c, box.N, box.L
    refine = dx is None and n_points is None and method == "newton"
    again = dict(wavelengths=wavelengths, box_phase=box_phase, L=L, tol=tol, rs_tol=rs_tol, homotopy=homotopy,
                 options=options, backend=backend, warn=False, phase_reference=phase_reference)
    if phase_reference == "tail" and nu > 0:
        wave = _solve_tail_referenced(box, t0, tol=tol, rs_tol=rs_tol, seed=seed, homotopy=homotopy,
                                      options=options, backend=backend)
        return _refine_default_grid(wave, again, t0) if refine else wave
    p = {"nu": nu, "c": c}
    opts = options or NewtonOptions(tol=tol)
    if options is None or options.tol != tol:
        opts = dataclasses.replace(opts, tol=tol)
    prob = WaveProblem(N, L=Lb, backend=backend)
    path: list[str] = []
    if seed is not None:
        u0 = check_array("seed", seed, shape=(box.n_half,))
        path.append("seed: given")
    else:
        u0 = _solitary_seed(N, Lb, c, backend)
        path.append("seed: nu=0 solitary wave (Pego-English)")

    newton_res = None
    detail = verdict_status = None  # why no wave was found, when the homotopy says
    work = _Work()
    if method == "pego-english":
        pe = pego_english(prob, u0, p, tol=tol, max_iter=20000)
        u = pe.u
        status = {"converged": "converged", "collapsed": "pe_collapsed"}.get(pe.status, "pe_max_iter")
        path.append(f"pego-english: {pe.status} in {pe.n_iter} iterations")
        resid = pe.residual
    else:
        newton_res = work(prob, u0, p, opts)
        path.append(f"newton: {newton_res.status} ({newton_res.n_newton} steps)")
        ok = _is_wave(prob, newton_res, p)
        if not ok and homotopy and nu > 0:
            u, verdict = _homotopy(box, u0, seed is None, opts, backend, path, work)
            if u is not None:
                newton_res = work(prob, u, p, opts)
                path.append(f"newton (after homotopy): {newton_res.status}")
            elif verdict is not None:
                verdict_status, detail = verdict
            else:
                detail = f"homotopy failed ({path[-1]})"
        u = newton_res.u
        status = verdict_status or newton_res.status
        resid = newton_res.residual

    wave = _finish(box, prob, u, p, status, resid, newton_res, path, rs_tol, backend, t0, work, detail=detail)
    return _refine_default_grid(wave, again, t0) if refine else wave


def _refine_default_grid(wave: Wave, kw: dict, t0: float) -> Wave:
    """Default grid, large tails: halve dx until the amplitude changes by <= AMPLITUDE_GRID_RTOL.

    The default dx = min(0.025, lambda0/24) converges the amplitude to 1e-8 only while the tail
    is small: the kinks of R_+^{3/2} at the tail's zero crossings make the convergence algebraic,
    with a constant that grows with the tail (measured at c = 1, errors against dx/8: tail/core
    1.8e-2 (nu = 0.3): 5.5e-9; 4.8e-2 (nu = 0.2): 2.8e-8, dx/2: 8.2e-9). Waves with
    tail/core > REFINE_TAIL_RATIO (converged, or under-resolved in the real-space residual)
    are re-solved on grids of 2N, 4N, ... points (seeded by spectral interpolation,
    :func:`~nanoptera.waves.interp.refine`) until two successive amplitudes agree to
    AMPLITUDE_GRID_RTOL, at most MAX_REFINEMENTS times; the finest usable wave is returned,
    ``path`` says what was done (and if the agreement was not reached).

    Parameters
    ----------
    wave : Wave
        The wave on the default grid.
    kw : dict
        The box and solver arguments of the :func:`solve_wave` call (no dx, n_points, seed).
    t0 : float
        ``time.perf_counter()`` at the start of the call (for ``wall_s``).

    Returns
    -------
    Wave
    """
    usable = ("converged", "under_resolved")
    if not (wave.status in usable and wave.kind == "nanopteron"
            and wave.tail_amplitude > REFINE_TAIL_RATIO * wave.amplitude):
        return wave
    path = list(wave.path)
    n_newton, n_krylov = wave.n_newton_total, wave.n_krylov_total
    unsettled = None   # why the amplitude is not known to be grid-converged, if it is not
    for _ in range(MAX_REFINEMENTS):
        if kw.get("phase_reference") == "tail":  # start from the coarse wave in its own box
            fine = _solve_tail_referenced(
                Box.make(wave.nu, wave.c, wavelengths=kw["wavelengths"], box_phase=kw["box_phase"],
                         n_points=2 * wave.N, warn=False), time.perf_counter(), tol=kw["tol"],
                rs_tol=kw["rs_tol"], seed=interp.refine(wave.u), seed_L=wave.L, homotopy=kw["homotopy"],
                options=kw["options"], backend=kw["backend"])
        else:
            fine = solve_wave(wave.nu, wave.c, n_points=2 * wave.N, seed=interp.refine(wave.u), **kw)
        n_newton += fine.n_newton_total
        n_krylov += fine.n_krylov_total
        if fine.status not in usable or fine.kind != "nanopteron":
            unsettled = f"grid refinement: N = {fine.N} {fine.status}; N = {wave.N} kept"
            path.append(unsettled)
            break
        change = abs(fine.amplitude - wave.amplitude) / fine.amplitude
        path.append(f"grid refinement: N = {wave.N} -> {fine.N}, amplitude change {change:.2e}")
        wave = fine
        if wave.converged and change <= AMPLITUDE_GRID_RTOL:
            break
    else:
        unsettled = (f"grid refinement: amplitude change {change:.2e} still above "
                     f"{AMPLITUDE_GRID_RTOL:g} after {MAX_REFINEMENTS} doublings")
        path.append(unsettled)
    message = wave.message if unsettled is None else f"{wave.message}; amplitude not grid-converged ({unsettled})"
    return dataclasses.replace(wave, path=tuple(path), n_newton_total=n_newton, n_krylov_total=n_krylov,
                               message=message, wall_s=time.perf_counter() - t0)


def _solve_tail_referenced(box: Box, t0: float, *, tol, rs_tol, seed, homotopy, options, backend,
                           seed_L: float | None = None) -> Wave:
    """solve_wave with ``phase_reference="tail"``: a start, then :func:`_tail_referenced_box`.

    Starts, in this order, until the secant on L succeeds from one of them: the seed in the box
    of length ``seed_L`` (given by the grid refinement); the k0 box (m, phi) if it converges to
    a wave holding m + a fraction measured tail wavelengths (a start across an integer would
    have to cross a box resonance); the box of about m + 1/2 measured tail wavelengths reached
    by :func:`_tail_adapted_path` (large tails: the k0 box can lie in a fold gap, or on a branch
    whose measured phase never reaches phi; docs/waves.md "Stress"); the k0 box (m, 1/2).
    """
    m, phi, N = box.wavelengths, box.box_phase, box.N
    kw = dict(n_points=N, tol=tol, rs_tol=rs_tol, homotopy=homotopy, options=options, backend=backend, warn=False)
    work = _Work()
    p = {"nu": box.nu, "c": box.c}
    opts = dataclasses.replace(options or NewtonOptions(tol=tol), tol=tol)
    path: list[str] = []
    first = []  # the k0 box (m, phi) wave, for the failure report

    def k0_box(phase, given):
        def start():
            w = solve_wave(box.nu, box.c, wavelengths=m, box_phase=phase, seed=given, **kw)
            path.extend(w.path)
            work.newton += w.n_newton_total
            work.krylov += w.n_krylov_total
            first.append(w)
            held = w.k_tail * w.L / (2 * math.pi)  # measured tail wavelengths in the k0 box
            if not w.converged:
                path.append(f"phase reference tail: k0 box (m={m}, phi={phase:g}) {w.status}")
                return None
            if w.kind == "nanopteron" and math.isfinite(held) and math.floor(held) != m:
                path.append(f"phase reference tail: k0 box (m={m}, phi={phase:g}) holds {held:.4f} measured "
                            f"tail wavelengths, not {m} + a fraction")
                return None
            return w.u, w.L
        return start

    def tail_adapted():
        path.append(f"phase reference tail: start from the box of {m} + 1/2 measured tail wavelengths")
        got = _tail_adapted_path(N, box.c, box.nu, m, opts, backend, path, work)
        return None if got is None else (got[0], got[1])

    starts = []
    if seed_L is not None:
        u_seed = check_array("seed", seed, shape=(box.n_half,))
        path.append(f"seed: given, in the box L = {seed_L:.12g}")
        starts.append(lambda: (u_seed, seed_L))
        seed = None
    starts.append(k0_box(phi, seed))
    if homotopy:
        starts.append(tail_adapted)
    if abs(phi - 0.5) > 1e-14:
        starts.append(k0_box(0.5, None))
    tried = False
    for start in starts:
        got = start()
        if got is None:
            continue
        tried = True
        done = _tail_referenced_box(Box(nu=box.nu, c=box.c, L=got[1], N=N), got[0], m, phi, opts, backend, path,
                                    work)
        if done is not None and done[1].converged:
            tbox, res = done
            return _finish(tbox, WaveProblem(N, L=tbox.L, backend=backend), res.u, p, res.status, res.residual, res,
                           path, rs_tol, backend, t0, work, wavelengths=m, box_phase=phi, phase_reference="tail")
    w = first[0] if first else None
    if w is None:  # only the seed was tried (and failed), and no other start exists
        w = solve_wave(box.nu, box.c, wavelengths=m, box_phase=phi, **kw)
    tbox = Box(nu=box.nu, c=box.c, L=w.L, N=N)
    # a k0 box refused as a start may be a converged wave: it is not one of this box
    status = "tail_phase_failed" if tried or w.converged else w.status
    detail = f"{path[-1]}" if tried else f"no start: the k0 box (m={m}, phi={phi:g}): {w.message}"
    return _finish(tbox, WaveProblem(N, L=w.L, backend=backend), w.u, p, status, w.residual, w.newton, path, rs_tol,
                   backend, t0, work, wavelengths=m, box_phase=phi, phase_reference="tail", detail=detail)


#: phase_reference="tail": largest change of L in one secant update, in tail wavelengths
TAIL_BOX_MAX_UPDATE = 0.5


def _tail_referenced_box(box: Box, u, m: int, phi: float, opts, backend, path, work, max_iter: int = 20):
    """Make the box hold m + phi *measured* tail wavelengths: L = 2 pi (m + phi)/k_tail(L).

    Secant iteration on g(L) = 2 pi (m + phi)/k_tail(L) - L (a fixed-point step first) from
    the box ``box`` (solution ``u``): k_tail from the far-field wave-train fit
    (:func:`~nanoptera.waves.tails.fit_wave_train`, the wavenumber of
    :class:`nanoptera.families.TailBoxProblem` too); each new box is solved by Newton from the
    previous profile on the fixed index grid (natural continuation in L when the jump is too
    large for one Newton solve). An update moves L by at most :data:`TAIL_BOX_MAX_UPDATE` tail
    wavelengths (a secant through two nearly equal g can point far away: at nu = 0.3, c = 3
    it once asked for L = -299). k_tail depends weakly on L, so 2-6 updates suffice.
    Returns ``(Box, NewtonResult)`` or None (failure, noted in ``path``); a wave without a
    measurable tail keeps its box.
    """
    nu, c, N = box.nu, box.c, box.N
    p = {"nu": nu, "c": c}
    L = box.L
    prob = WaveProblem(N, L=L, backend=backend)
    res = work(prob, u, p, opts)  # the NewtonResult of the current box (0 steps: u solves it)
    prev = None
    best = (math.inf, L, math.nan)  # (|g|, L, measured tail wavelengths) closest to the target

    def closest():
        return (f"closest: L = {best[1]:.6g} holds {best[2]:.4f} measured tail wavelengths; the measured phase "
                f"may not reach {phi:g} on this branch")
    for it in range(max_iter):
        tf = fit_tail(prob.grid(p), u, box.k0)
        k_t = _k_tail(prob.grid(p), u, tf)
        if not (math.isfinite(k_t) and tf.amplitude > SOLITARY_RATIO * abs(u[0])):
            path.append("phase reference tail: no measurable tail, k0 box kept")
            return Box(nu=nu, c=c, L=L, N=N), res
        g = 2 * math.pi * (m + phi) / k_t - L
        if abs(g) < best[0]:
            best = (abs(g), L, k_t * L / (2 * math.pi))
        if abs(g) <= TAIL_BOX_RTOL * L:
            path.append(f"phase reference tail: L = {L:.12g} holds {m} + {phi:g} tail wavelengths "
                        f"(k_tail/k0 = {k_t / box.k0:.8f}) after {it} updates")
            return Box(nu=nu, c=c, L=L, N=N), res
        L_new = L + g
        if prev is not None and g != prev[1]:
            L_new = L - g * (L - prev[0]) / (g - prev[1])
        cap = TAIL_BOX_MAX_UPDATE * 2 * math.pi / k_t
        L_new = min(max(L_new, L - cap), L + cap)
        prev = (L, g)
        prob = WaveProblem(N, L=L_new, backend=backend)
        res = work(prob, u, p, opts)
        if not _is_wave(prob, res, p):
            u_c = _continue(lambda s: WaveProblem(N, L=s, backend=backend), u, L, L_new, lambda s: p, opts, path,
                            "phase reference tail: box length", work).u
            if u_c is None:
                path.append(f"phase reference tail: the box length continuation to L = {L_new:.6g} stopped "
                            f"({closest()})")
                return None
            res = work(prob, u_c, p, opts)
            if not res.converged:
                path.append(f"phase reference tail: Newton failed at L = {L_new:.6g} ({closest()})")
                return None
        u, L = res.u, L_new
    path.append(f"phase reference tail: box length not settled in {max_iter} updates ({closest()})")
    return None


class _BoxVerdict(typing.NamedTuple):
    """Why the homotopy found no wave in the requested box: a status of :data:`STATUS`, a message."""

    status: str
    message: str


def _homotopy(box: Box, u_seed, seed_is_solitary, opts, backend, path, work):
    """Stage 1: box phase 1/2, then continuation in the phase. Stage 2: continuation in nu at
    phase 1/2 with the box following k0, then in the phase. Stage 3: continuation in nu in
    boxes referred to the measured tail wavenumber, then in L (natural steps; where they stop,
    pseudo-arclength in L decides between a fold of the family and a stall).

    Returns ``(u, None)`` (u solves the requested box) or ``(None, verdict)`` with a
    :class:`_BoxVerdict` or None (no diagnosis: the stage that failed is in ``path``).
    """
    nu, c, N = box.nu, box.c, box.N
    m, phi_t = box.wavelengths, box.box_phase
    k0 = box.k0

    def L_of(phi):
        return 2 * math.pi * (m + phi) / k0

    seed_half = u_seed if seed_is_solitary else _solitary_seed(N, L_of(0.5), c, backend)
    prob_half = WaveProblem(N, L=L_of(0.5), backend=backend)
    p = {"nu": nu, "c": c}
    res = work(prob_half, seed_half, p, opts)
    u = res.u if _is_wave(prob_half, res, p) else None
    path.append(f"homotopy: box phase 1/2 newton {res.status}")

    def to_requested_phase(u_half):
        if u_half is None or abs(phi_t - 0.5) < 1e-14:
            return u_half
        return _continue(lambda s: WaveProblem(N, L=L_of(s), backend=backend), u_half, 0.5, phi_t,
                         lambda s: p, opts, path, "homotopy box phase", work).u

    u = to_requested_phase(u)
    if u is not None:
        return u, None
    # stage 2: continuation in nu at box phase 1/2, the box following k0 (fixed index grid)
    u = to_requested_phase(_nu_continuation_following(box, opts, backend, path, work))
    if u is not None:
        return u, None
    # stage 3: the tail's wavenumber k_tail exceeds k0 as the tail grows, so a box fixed by k0
    # drifts towards a box resonance (the (m, phi) family folds). Continue in nu with the box
    # holding m_eff + 1/2 *measured* tail wavelengths, then move L to the requested box.
    m_eff = m
    for attempt in range(2):
        got = _tail_adapted_path(N, c, nu, m_eff, opts, backend, path, work)
        if got is None:
            return None, None
        u, L_end, ratio = got
        eff = box.L * k0 * ratio / (2 * math.pi)  # measured tail wavelengths in the requested box
        if int(math.floor(eff)) == m_eff or attempt == 1:
            break
        m_eff = max(1, int(math.floor(eff)))
        path.append(f"homotopy: requested box holds {eff:.3f} measured tail wavelengths; redo with m={m_eff}")
    reached = _continue(lambda s: WaveProblem(N, L=s, backend=backend), u, L_end, box.L, lambda s: p, opts,
                        path, "homotopy box length", work)
    if reached.u is not None:
        return reached.u, None
    branch = _box_length_branch(box, reached.u_last, reached.s_last, opts, backend, path, work)
    if branch.u is not None:
        return branch.u, None
    # the other side: the family of the box holding one measured tail wavelength more (or less),
    # continued in L the other way. Its wave has a larger tail, whose larger k_tail moves the box
    # resonance out of the way (nu = 0.1, c = 1, (42, 0.75): 42.94 measured wavelengths, tail 12%)
    d = 1 if box.L > L_end else -1
    other = None
    got = _tail_adapted_path(N, c, nu, m_eff + d, opts, backend, path, work) if m_eff + d >= 1 else None
    if got is not None:
        path.append(f"homotopy: the other side, from the box of {m_eff + d} + 1/2 measured tail wavelengths")
        reached = _continue(lambda s: WaveProblem(N, L=s, backend=backend), got[0], got[1], box.L, lambda s: p,
                            opts, path, "homotopy box length", work)
        if reached.u is not None:
            return reached.u, None
        other = _box_length_branch(box, reached.u_last, reached.s_last, opts, backend, path, work)
        if other.u is not None:
            return other.u, None
        other = (other, got[1], m_eff + d)
    return None, _box_verdict(box, branch, L_end, m_eff, eff, L_end * k0 * ratio / (2 * math.pi), other)


def _nu_continuation_following(box, opts, backend, path, work):
    """Continuation in nu from nu/4, nu/16, ... at box phase 1/2 with the box following k0."""
    nu, c, N, m = box.nu, box.c, box.N, box.wavelengths
    follow = WaveProblem(N, wavelengths=m, box_phase=0.5, backend=backend)
    nu_s = nu
    start = None
    for _ in range(6):
        nu_s /= 4.0
        if follow.L({"nu": nu_s, "c": c}) < 16.0:
            break
        ps = {"nu": nu_s, "c": c}
        r = work(follow, _solitary_seed(N, follow.L(ps), c, backend), ps, opts)
        if _is_wave(follow, r, ps):
            start = r.u
            break
    if start is None:
        path.append("homotopy: no starting point for the nu-continuation")
        return None
    path.append(f"homotopy: nu-continuation (box following k0) from nu={nu_s:.6g}")
    return _continue(lambda s: follow, start, nu_s, nu, lambda s: {"nu": s, "c": c}, opts, path,
                     "homotopy nu", work).u


#: _tail_adapted_path: failed steps in a row after which a halved step also shrinks the box change
BLEND_AFTER = 3


def _tail_adapted_path(N, c, nu_t, m_eff, opts, backend, path, work):
    """Continuation in nu from a small nu to nu_t in boxes L = 2 pi (m_eff + 1/2)/k_tail.

    Returns ``(u, L, k_tail/k0)`` at nu_t, or None.
    """
    step_opts = dataclasses.replace(opts, max_iter=15)

    def L_for(nu_, ratio):
        return 2 * math.pi * (m_eff + 0.5) / (symbol.k0(nu_, c) * ratio)

    u = None
    nu = nu_t
    for _ in range(4):
        nu /= 4.0
        L = L_for(nu, 1.0)
        if L < 2 * (10.0 + 2 * math.pi / symbol.k0(nu, c)):
            break
        ps = {"nu": nu, "c": c}
        prob = WaveProblem(N, L=L, backend=backend)
        r = work(prob, _solitary_seed(N, L, c, backend), ps, step_opts)
        if _is_wave(prob, r, ps):
            u = r.u
            break
    if u is None:
        path.append(f"homotopy: no start for the tail-adapted nu-continuation (m={m_eff})")
        return None
    ratio, dnu, steps = 1.0, nu, 0
    held = m_eff + 0.5  # measured tail wavelengths in the box of the last accepted step
    n_failed = 0  # failed steps since the last accepted one
    while nu < nu_t and steps < 200:
        steps += 1
        nn = min(nu + dnu, nu_t)
        ps = {"nu": nn, "c": c}
        # the box of m_eff + 1/2 measured wavelengths; after BLEND_AFTER failed steps the held count
        # goes linearly in nu to m_eff + 1/2 at nu_t instead, so that a shorter step is also a
        # smaller change of the box (k_tail/k0 can jump by 2 % between steps: nu = 0.2, c = 2)
        x = (held + (m_eff + 0.5 - held) * (nn - nu) / (nu_t - nu)) if n_failed >= BLEND_AFTER else m_eff + 0.5
        Lg = 2 * math.pi * x / (symbol.k0(nn, c) * ratio)
        prob = WaveProblem(N, L=Lg, backend=backend)
        r = work(prob, u, ps, step_opts)
        if _is_wave(prob, r, ps):
            tf = fit_tail(prob.grid(ps), r.u, symbol.k0(nn, c))
            k_t = _k_tail(prob.grid(ps), r.u, tf)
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
        path.append(f"homotopy: tail-adapted nu-continuation (m={m_eff}) stopped at nu={nu:.6g}")
        return None
    path.append(f"homotopy: tail-adapted nu-continuation (m={m_eff}) in {steps} steps, k_tail/k0={ratio:.5f}")
    return u, L, ratio


#: pseudo-arclength steps in the box length after the natural continuation stopped
LENGTH_BRANCH_STEPS = 60
#: a suggested box stays this far (in k0 wavelengths) from the fold and from a k0 box mode
SUGGESTION_MARGIN = 0.05


class _LengthBranch(typing.NamedTuple):
    """Outcome of :func:`_box_length_branch`: the wave in the requested box (reached without a
    fold), else the located fold (L, tail/core there) or nan, and the driver's message."""

    u: np.ndarray | None
    fold_L: float
    fold_tail_ratio: float
    message: str


def _box_length_branch(box: Box, u, L_from: float, opts, backend, path, work) -> _LengthBranch:
    """Pseudo-arclength in the box length from (u, L_from) towards ``box.L`` at fixed (nu, c).

    Run where the natural steps of :func:`_continue` stopped: it tells a fold of the family in
    L (located by the driver, :class:`~nanoptera.waves.problem.BoxLengthProblem`; the run stops
    at the first one) from a stall of the natural steps (then it goes on and may reach the box).
    A wave is returned only if the branch reaches ``box.L`` without passing a fold.
    """
    nu, c, N = box.nu, box.c, box.N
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
    work.newton += int(br.info.get("newton_total", 0))
    work.krylov += int(br.info.get("krylov_total", 0))
    if br.folds:
        f = br.folds[0]
        L_f = f.param("box_scale") * L_from
        u_f = f.u if f.u is not None else br.solution(-1)
        tf = fit_tail(WaveProblem(N, L=L_f, backend=backend).grid({"nu": nu, "c": c}), u_f, box.k0)
        path.append(f"box length (pseudo-arclength): fold at L = {L_f:.10g}")
        return _LengthBranch(None, L_f, tf.amplitude / float(u_f[0]), br.message)
    if br.status == Status.P_BOUND:
        u_end = br.solution(-1)
        prob_t = WaveProblem(N, L=box.L, backend=backend)
        res = work(prob_t, u_end, {"nu": nu, "c": c}, opts)
        if _is_wave(prob_t, res, {"nu": nu, "c": c}):
            path.append(f"box length (pseudo-arclength): {L_from:.6g} -> {box.L:.6g} in {len(br) - 1} steps")
            return _LengthBranch(res.u, math.nan, math.nan, br.message)
    path.append(f"box length (pseudo-arclength): no fold, stopped: {br.message}")
    return _LengthBranch(None, math.nan, math.nan, br.message)


def _suggest_box(x_start: float, x_fold: float) -> tuple[int, float]:
    """A box m + phi (k0 wavelengths) between the continuation start and the fold, as far as
    possible from the fold and from a k0 box mode (both at least :data:`SUGGESTION_MARGIN`
    when the interval allows it)."""
    xs = np.linspace(x_start, x_fold, 81)
    score = np.minimum(np.abs(xs - x_fold), np.abs(xs - np.round(xs)))
    x = float(xs[int(np.argmax(score))])
    return int(math.floor(x)), x - math.floor(x)


def _box_verdict(box: Box, branch: _LengthBranch, L_start: float, m_eff: int, eff: float,
                 held_start: float, other=None) -> _BoxVerdict:
    """The failure class and the advice, from the box-length branches of the homotopy's stage 3.

    ``eff``: measured tail wavelengths in the requested box (estimated with the tail wavenumber of
    the start); ``held_start``: those in the start box L_start (which holds the wave); ``other``:
    ``(branch, L_start, m)`` of the family continued from the other side, or None.
    """
    k0 = box.k0

    def waves(L):
        return k0 * L / (2 * math.pi)

    start = f"continued in L from the box of {m_eff} + 1/2 measured tail wavelengths (L = {L_start:.6g})"
    dist = abs(eff - round(eff))
    near = (f"the requested box holds ~{eff:.3f} measured tail wavelengths (a box mode {dist:.2f} mode spacings "
            f"from the measured tail wavenumber{': near-resonant' if dist < SUGGESTION_MARGIN else ''})")
    m_t = int(math.floor(held_start))
    phi_t = min(max(round(held_start - m_t, 2), SUGGESTION_MARGIN), 1 - SUGGESTION_MARGIN)
    tail_advice = f"phase_reference='tail' with wavelengths={m_t}, box_phase={phi_t:.2f}"
    if not math.isfinite(branch.fold_L):
        return _BoxVerdict("box_stalled", f"{start}, the branch stopped before L = {box.L:.6g} without a fold "
                                          f"({branch.message}); {near}; try {tail_advice} or a finer dx")
    x_s, x_f, x_t = waves(L_start), waves(branch.fold_L), waves(box.L)
    m_s, phi_s = _suggest_box(x_s, x_f)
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
    return _BoxVerdict("box_fold", (
        f"{start}, the family folds at L = {branch.fold_L:.6g} (m + phi = {x_f:.4f} k0 wavelengths, tail/core "
        f"{branch.fold_tail_ratio:.3g}) before the requested L = {box.L:.6g} (m + phi = {x_t:.4f}){gap}; {near}. "
        f"Boxes with m + phi in [{lo:.4f}, {hi:.4f}] hold it: try wavelengths={m_s}, box_phase={phi_s:.3f}, "
        f"or {tail_advice}"))


#: phase_reference="tail": largest |frac(k_tail L/2 pi) - phi| of a converged wave
TAIL_PHASE_ATOL = 1e-6


def _k_tail(xi: np.ndarray, u: np.ndarray, tf: TailFit) -> float:
    """The measured tail wavenumber of the half-grid profile ``u``: the far-field wave train
    (:func:`~nanoptera.waves.tails.fit_wave_train`, on the window of ``tf``) started at the
    sinusoid's wavenumber of ``tf`` (:func:`~nanoptera.waves.tails.fit_tail`); nan without a
    measurable tail (amplitude <= :data:`SOLITARY_RATIO` of the core: a solitary wave)."""
    if not (math.isfinite(tf.wavenumber) and tf.amplitude > SOLITARY_RATIO * abs(float(u[0]))):
        return math.nan
    return fit_wave_train(xi, u, tf.wavenumber, xi_far=tf.xi_far, start="given").wavenumber


def _holds_phase(k_tail: float, L: float, phi: float) -> bool:
    """Whether the box of length L holds an integer + phi measured tail wavelengths 2 pi/k_tail."""
    x = k_tail * L / (2 * math.pi) - phi
    return math.isfinite(x) and abs(x - round(x)) <= TAIL_PHASE_ATOL


def _finish(box, prob, u, p, status, resid, newton_res, path, rs_tol, backend, t0, work, *,
            wavelengths=None, box_phase=None, phase_reference="k0", detail=None) -> Wave:
    nu, c, N, L = box.nu, box.c, box.N, box.L
    status = str(status)  # a plain str (a continuation.NewtonStatus is a str subclass h5py refuses)
    u, shifted = _centred(u)
    if shifted:
        path = list(path) + ["core found at xi = L/2: shifted by L/2 (the same periodic wave)"]
    xi_h = prob.grid(p)
    S_h = prob.S_of(u, p)
    Y = interp.coefficients(u, backend)
    if np.all(np.isfinite(u)):
        _, amp = interp.continuum_max(Y, L, u)
        tf = fit_tail(xi_h, u, box.k0)
        rs = interp.real_space_residual(u, S_h, nu, c, L, backend=backend)
        kind = classify(amp, tf.amplitude, c, float(np.max(np.abs(u))), tf.quality)
    else:
        amp, rs, kind = math.nan, math.nan, "zero"
        tf = TailFit(math.nan, math.nan, math.nan, math.nan, math.nan, math.nan, far_field_start(L), box.k0)
    if status == "converged":
        if kind not in ("solitary", "nanopteron"):
            status = "trivial"
        elif not rs <= rs_tol:
            status = "under_resolved"
        elif phase_reference == "tail" and kind == "nanopteron" and not _holds_phase(
                k_t := _k_tail(xi_h, u, tf), L, box_phase):
            status = "tail_phase_failed"  # a safety net: the box must hold m + phi measured wavelengths
            detail = (f"the wave's box holds {k_t * L / (2 * math.pi):.6f} measured tail wavelengths, "
                      f"not {wavelengths} + {box_phase:g}")
    message = STATUS[status]
    if status == "trivial":
        message += f" (kind {kind})"
        if kind == "periodic" and not tf.quality <= TAIL_QUALITY_MAX:
            message += f": the far field is not a sinusoid (fit quality {tf.quality:.3g} > {TAIL_QUALITY_MAX:g})"
    if status == "under_resolved":
        message += f" (real-space residual {rs:.3g} > rs_tol {rs_tol:.3g})"
    if detail is not None and status != "converged":
        message += f": {detail}"
    return Wave(xi=box.xi_full, R=interp.full_profile(u), S=interp.full_profile(S_h), nu=nu, c=c, L=L, N=N,
                wavelengths=box.wavelengths if wavelengths is None else wavelengths,
                box_phase=box.box_phase if box_phase is None else box_phase, amplitude=amp,
                tail_amplitude=tf.amplitude, tail_phase=tf.phase, tail=tf, residual=resid,
                real_space_residual=rs, kind=kind, status=status, message=message, newton=newton_res,
                path=tuple(path), wall_s=time.perf_counter() - t0, u=u,
                n_newton_total=work.newton, n_krylov_total=work.krylov, phase_reference=phase_reference)
