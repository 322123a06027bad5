"""The result of :func:`~nanoptera.waves.solve_wave`: :class:`Wave`, its classification and statuses.

Every wave is classified ("solitary", "nanopteron", "zero", "periodic", :func:`classify`) and
carries the real-space residual of eq. (35)/eq. (36) at off-grid points; only a wave of kind
"solitary"/"nanopteron" whose real-space residual is below ``rs_tol`` is "converged"
(:func:`make_wave`).
"""
from __future__ import annotations

import dataclasses
import functools
import math
import warnings

import numpy as np

from . import interp
from .box import Box, far_field_start
from .newton import NewtonResult
from .problem import WaveProblem
from .tailbox import SOLITARY_RATIO, holds_phase, measured_k_tail
from .tails import TailFit, fit_tail

__all__ = ["Wave", "classify", "make_wave", "centred", "Diagnosis", "diagnose", "KINDS", "WAVE_KINDS", "STATUS",
           "STARTS", "RS_TOL", "SOLITARY_RATIO", "PERIODIC_RATIO", "TAIL_QUALITY_MAX"]

KINDS = ("solitary", "nanopteron", "zero", "periodic")
#: the kinds that count as a traveling wave (the others are trivial solutions)
WAVE_KINDS = ("solitary", "nanopteron")
#: default tolerance on the real-space residual (relative to max R_+^{3/2})
RS_TOL = 1e-4
#: tail amplitude (relative to the core) above which there is no distinct core
PERIODIC_RATIO = 0.5
#: largest rms misfit / amplitude of the far-field sinusoid fit of a nanopteron (measured:
#: <= 0.23 for tails up to 22% of the core; a core in the far field gives ~7)
TAIL_QUALITY_MAX = 1.0

#: :attr:`Wave.start`: where the Newton solve that gave the wave's profile started
STARTS = {
    "seed": "the solver's own seed (the nu = 0 solitary wave, through the Newton solve on a coarse grid)",
    "given": "the caller's seed",
    "half_phase": "the box of box phase 1/2, continued in the box phase (homotopy)",
    "nu_following": "continuation in nu with the box following k0, then in the box phase (homotopy)",
    "tail_adapted": "continuation in nu in boxes of m + 1/2 measured tail wavelengths, then in the box length "
                    "(homotopy, and a start of phase_reference='tail')",
    "other_side": "as tail_adapted, from the box of one measured tail wavelength more or less (homotopy)",
    "k0_box": "phase_reference='tail': the k0 box (m, phi), then the box length",
    "k0_box_half": "phase_reference='tail': the k0 box (m, 1/2), then the box length",
}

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


def classify(amplitude: float, tail_amplitude: float, c: float, max_abs: float, tail_quality: float = 0.0) -> str:
    """Kind of a solution from its core and far-field amplitudes.

    Parameters
    ----------
    amplitude : float
        Core amplitude R(0).
    tail_amplitude : float
        Far-field sinusoid amplitude (:class:`~nanoptera.waves.tails.TailFit`).
    c : float
        Wave speed (the zero test is relative to the Hertz scale c^4 of eq. (37)).
    max_abs : float
        max |R| over the box.
    tail_quality : float
        rms misfit / amplitude of the far-field fit; above :data:`TAIL_QUALITY_MAX` the far
        field is not a sinusoid (e.g. a second core at xi = L/2: a periodic train), "periodic".

    Returns
    -------
    {"zero", "periodic", "solitary", "nanopteron"}

    Examples
    --------
    >>> classify(1.5, 1e-3, 1.0, 1.5, 0.01), classify(1.5, 1e-12, 1.0, 1.5), classify(0.0, 0.0, 1.0, 0.0)
    ('nanopteron', 'solitary', 'zero')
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


def centred(u: np.ndarray) -> tuple[np.ndarray, bool]:
    """The even profile with its core at xi = 0, and whether it was shifted.

    The periodic box has two centres of symmetry, xi = 0 and xi = L/2; Newton may put the core
    on either. Reversing the half grid is the exact shift by L/2 (u_j = R(j dx) ->
    R(j dx + L/2) = u_{N/2 - j}), the same periodic wave.
    """
    if u.size > 2 and np.all(np.isfinite(u)) and int(np.argmax(u)) > (u.size - 1) // 2:
        return u[::-1].copy(), True
    return u, False


def half_grid(u: np.ndarray, L: float) -> np.ndarray:
    """xi_j = j L/N, j = 0..N/2, of the half-grid profile ``u`` (N = 2 (u.size - 1))."""
    return np.arange(u.size) * (L / (2 * (u.size - 1)))


@dataclasses.dataclass(frozen=True)
class Diagnosis:
    """What the classification of a half-grid profile measured (:func:`diagnose`).

    ``u`` is the centred profile (core at xi = 0), ``tail`` the far-field sinusoid fit at k0,
    ``kind`` one of :data:`KINDS` from the grid maximum u[0]."""

    u: np.ndarray
    shifted: bool
    tail: TailFit
    kind: str


def diagnose(u: np.ndarray, L: float, nu: float, c: float, k0: float) -> Diagnosis:
    """Centre ``u``, fit its far field (:func:`~nanoptera.waves.tails.fit_tail`) and classify it."""
    u, shifted = centred(u)
    if not np.all(np.isfinite(u)):
        tf = TailFit(math.nan, math.nan, math.nan, math.nan, math.nan, math.nan, far_field_start(L), k0)
        return Diagnosis(u, shifted, tf, "zero")
    tf = fit_tail(half_grid(u, L), u, k0)
    return Diagnosis(u, shifted, tf, classify(float(u[0]), tf.amplitude, c, float(np.abs(u).max()), tf.quality))


@dataclasses.dataclass(frozen=True, eq=False)
class Wave:
    """A traveling wave Delta_i(t) = R(i - c t), d_i(t) = S(i - c t) on a periodic box.

    Attributes
    ----------
    xi, R, S : ndarray
        Centred full grid xi in [-L/2, L/2) and the profiles there.
    nu, c, L : float
    N : int
        Grid points on the full box.
    box : Box
        The periodic box (nu, c, L, N): ``dx``, ``k0``, ``xi_half`` are its.
    wavelengths, box_phase : int or None, float
        Box as m + phi tail wavelengths (None/nan for nu = 0), counted in wavelengths
        2 pi/k0 (``phase_reference="k0"``) or 2 pi/k_tail of the measured tail
        (``phase_reference="tail"``).
    amplitude : float
        Maximum of the continuum profile R(xi) (spectral interpolation + Newton on R').
    tail_amplitude, tail_phase : float
        From the far-field sinusoid fit ``tail`` (:class:`~nanoptera.waves.tails.TailFit`).
    tail_wavenumber : float
        The measured tail wavenumber: the far-field wave train with harmonics
        (:func:`~nanoptera.waves.tailbox.tail_wavenumber`), the wavenumber that the box of
        ``phase_reference="tail"`` and :attr:`tail_box_phase` refer to (nan for a wave
        without a measurable tail, e.g. solitary). ``tail.wavenumber`` is the single
        sinusoid's, the start of that fit, biased by the tail's harmonics. (``k_tail``: its
        former name, deprecated.)
    residual : float
        Relative residual ||G||_inf/||R||_inf of the spectral system.
    real_space_residual : float
        eq. (35)/eq. (36) at off-grid points (:func:`~nanoptera.waves.interp.real_space_residual`).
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
        What ``wavelengths``/``box_phase`` count (see :func:`~nanoptera.waves.solve_wave`).
    humps : tuple of float
        Hump positions of a multi-hump wave (``solve_wave(..., cores=2)``); empty otherwise.
    one_sided : OneSidedWave or None
        The causal (tail-behind) form of the wave with its wake and energy-balance decay
        (``solve_wave(..., tail="behind")``, :mod:`nanoptera.waves.onesided`).
    start : str
        Where the Newton solve that gave ``u`` started, one of :data:`STARTS` ("seed", "given",
        the homotopy routes "half_phase", "nu_following", "tail_adapted", "other_side"; with
        ``phase_reference="tail"`` the starts "given", "k0_box", "tail_adapted", "k0_box_half");
        after a grid refinement, the start on the first grid.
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
    humps: tuple = ()
    one_sided: object = None
    start: str = "seed"

    @functools.cached_property
    def box(self) -> Box:
        """The periodic box of the wave."""
        return Box(nu=self.nu, c=self.c, L=self.L, N=self.N)

    dx = property(lambda self: self.box.dx, doc="Grid spacing L/N.")
    k0 = property(lambda self: self.box.k0, doc="Pole of eq. (37), sqrt(1 + 1/nu)/c.")
    xi_half = property(lambda self: self.box.xi, doc="Half grid xi_j = j dx, j = 0..N/2.")

    @functools.cached_property
    def tail_wavenumber(self) -> float:
        """The measured tail wavenumber (wave train with harmonics): see the class docstring."""
        if self.u is None or not np.all(np.isfinite(self.u)):
            return math.nan
        return measured_k_tail(self.u, self.L, self.tail)

    @property
    def k_tail(self) -> float:
        """Deprecated name of :attr:`tail_wavenumber`."""
        warnings.warn("Wave.k_tail is deprecated; use Wave.tail_wavenumber", DeprecationWarning,
                      stacklevel=2)
        return self.tail_wavenumber

    @property
    def converged(self) -> bool:
        return self.status == "converged"

    @property
    def tail_box_phase(self) -> float:
        """Box phase seen by the tail: frac(k L / (2 pi)), k = :attr:`tail_wavenumber`."""
        x = self.tail_wavenumber * self.L / (2 * math.pi)
        return x - math.floor(x) if math.isfinite(x) else math.nan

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
            "tail_wavenumber": self.tail_wavenumber, "tail_sinusoid_wavenumber": self.tail.wavenumber,
            "tail_fit_quality": self.tail.quality,
            "residual": self.residual, "real_space_residual": self.real_space_residual,
            "kind": self.kind, "status": self.status, "message": self.message, "converged": self.converged,
            "n_newton_total": self.n_newton_total, "n_krylov_total": self.n_krylov_total,
            "start": self.start, "path": list(self.path), "wall_s": self.wall_s,
            **({"n_humps": len(self.humps), "hump_positions": list(self.humps)} if self.humps else {}),
            **({f"one_sided_{k}": v for k, v in self.one_sided.summary().items()} if self.one_sided else {}),
        }


def _status(status, kind, rs, rs_tol, tail_phase, diag, L):
    """The final status and an extra detail (or None) of a solution of Newton's ``status``."""
    if status != "converged":
        return status, None
    if kind not in WAVE_KINDS:
        return "trivial", None
    if not rs <= rs_tol:
        return "under_resolved", None
    if tail_phase is not None and kind == "nanopteron":
        m, phi = tail_phase
        k_t = measured_k_tail(diag.u, L, diag.tail)
        if not holds_phase(k_t, L, phi):  # a safety net: the box must hold m + phi measured wavelengths
            return "tail_phase_failed", (f"the wave's box holds {k_t * L / (2 * math.pi):.6f} measured tail "
                                         f"wavelengths, not {m} + {phi:g}")
    return "converged", None


def make_wave(box: Box, u, status, resid, newton_res, path, rs_tol, backend, wall_s, work=(0, 0), *,
              wavelengths=None, box_phase=None, phase_reference="k0", detail=None,
              diagnosis: Diagnosis | None = None, start: str = "seed") -> Wave:
    """The :class:`Wave` of the half-grid solution ``u`` of ``box``, classified and checked.

    ``status`` is the solver's; "converged" stays only for a solitary wave or nanopteron whose
    real-space residual is <= ``rs_tol`` (and, ``phase_reference="tail"``, whose box holds m +
    phi measured tail wavelengths). ``work``: (Newton steps, GMRES iterations) of the whole solve;
    ``diagnosis``: :func:`diagnose` of ``u`` if already made; ``start``: :attr:`Wave.start`.
    """
    nu, c, L = box.nu, box.c, box.L
    status = str(status)  # a plain str (a continuation.NewtonStatus is a str subclass h5py refuses)
    d = diagnosis if diagnosis is not None else diagnose(np.asarray(u), L, nu, c, box.k0)
    u, tf, kind = d.u, d.tail, d.kind
    if d.shifted:
        path = list(path) + ["core found at xi = L/2: shifted by L/2 (the same periodic wave)"]
    S_h = WaveProblem(box.N, L=L, backend=backend).S_of(u, {"nu": nu, "c": c})
    if np.all(np.isfinite(u)):
        Y = interp.coefficients(u, backend)
        _, amp = interp.continuum_max(Y, L, u)
        rs = interp.real_space_residual(u, S_h, nu, c, L, backend=backend, coefficients_R=Y)
        kind = classify(amp, tf.amplitude, c, float(np.abs(u).max()), tf.quality)
    else:
        amp, rs = math.nan, math.nan
    m = box.wavelengths if wavelengths is None else wavelengths
    phi = box.box_phase if box_phase is None else box_phase
    status, why = _status(status, kind, rs, rs_tol, (m, phi) if phase_reference == "tail" else None, d, L)
    detail = why or detail
    message = STATUS[status]
    if status == "trivial":
        message += f" (kind {kind})"
        if kind == "periodic" and not tf.quality <= TAIL_QUALITY_MAX:
            message += f": the far field is not a sinusoid (fit quality {tf.quality:.3g} > {TAIL_QUALITY_MAX:g})"
    if status == "under_resolved":
        message += f" (real-space residual {rs:.3g} > rs_tol {rs_tol:.3g})"
    if detail is not None and status != "converged":
        message += f": {detail}"
    return Wave(xi=box.xi_full, R=interp.full_profile(u), nu=nu, c=c, L=L, N=box.N, S=interp.full_profile(S_h), wavelengths=m, box_phase=phi,
                amplitude=amp, tail_amplitude=tf.amplitude, tail_phase=tf.phase, tail=tf, residual=resid,
                real_space_residual=rs, kind=kind, status=status, message=message, newton=newton_res,
                path=tuple(path), wall_s=wall_s, u=u, n_newton_total=int(work[0]), n_krylov_total=int(work[1]),
                phase_reference=phase_reference, start=start)
