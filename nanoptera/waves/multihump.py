"""Multi-hump traveling waves: even waves whose core is two (or more) humps.

The spectral system is the one of :class:`~nanoptera.waves.problem.WaveProblem` (eq. (37),
R = M_R * R_+^{3/2} on the half grid of an even profile); only the seed differs: ``cores``
Hertz (nu = 0) solitary waves of speed c centred at xi_i = (i - (cores - 1)/2) d, scaled by
:data:`SEED_SCALE`, and Newton-Krylov from there. The humps settle at the separation the
equations choose (for nu = 0.10245 near c = 2.2 the two humps sit 2.15 sites apart whatever
d in [1.6, 2.4] seeds them).

Why two humps matter: the tail is driven by F_hat(k0), the Fourier transform of the contact
force F = R_+^{3/2} at the tail wavenumber. For two humps a distance d apart,
F_hat(k0) ~ (1 + exp(i k0 d)) F_hat_1(k0), which vanishes near k0 d = pi. The signed
coefficient of the leading-order (principal-value) tail,

    T = r int F(xi) cos(k0 xi) dxi,   r = h(k0) / (2 c^4 k0)   (residue of M_R at k0),

changes sign along a branch of two-hump waves; at its zero the wave is a genuine solitary
wave (no tail in any box). :func:`tail_zero` locates it in c at fixed nu and
:func:`tail_zero_curve` continues it in nu; :func:`trace_branch` follows a branch in c.

Examples
--------
>>> from nanoptera.waves.multihump import solve_multihump
>>> mh = solve_multihump(0.10245, 2.19459, wavelengths=12)
>>> mh.status, mh.n_humps, round(mh.separation, 2)
('converged', 2, 2.15)
"""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from .._validation import check_int, check_real
from . import interp, symbol
from .box import Box, far_field_start
from .newton import NewtonOptions, newton_krylov
from .problem import WaveProblem
from .seed import solitary_seed
from .symbol import hertz_force
from .tails import fit_tail
from .wave import RS_TOL, Diagnosis, Wave, classify, make_wave

__all__ = ["MultiHumpWave", "solve_multihump", "multihump_seed", "hump_positions", "tail_coefficient",
           "TailZero", "tail_zero", "tail_zero_curve", "trace_branch", "core_end", "SEED_SCALE"]

#: amplitude factor of the seed's Hertz cores (two overlapping cores of speed c are higher
#: than the two-hump wave of speed c; 0.8 converges for 1.6 <= d <= 2.4 at nu = 0.1)
SEED_SCALE = 0.8
#: a local maximum of R in the core counts as a hump if it exceeds this fraction of the largest
HUMP_FRACTION = 0.5
#: grid spacing of the default grid (the humps are ~2 sites apart: 100 points per site)
MULTIHUMP_DX = 0.02


@dataclasses.dataclass(frozen=True)
class MultiHumpWave:
    """An even multi-hump traveling wave (:func:`solve_multihump`).

    Attributes
    ----------
    wave : Wave
        The solution as a :class:`~nanoptera.waves.solve.Wave` (profiles, tail fit,
        residuals; ``wave.kind`` is the one-hump classification of its tail).
    cores : int
        Humps requested.
    n_humps : int
        Humps found in the core (local maxima above :data:`HUMP_FRACTION` of the largest).
    hump_positions, hump_amplitudes : tuple of float
        Continuum positions and heights of the humps (ascending xi; symmetric about 0).
    separation : float
        Distance between neighbouring humps (the two innermost); nan for one hump.
    tail_coefficient : float
        Signed leading-order tail T = r int F cos(k0 xi) dxi (:func:`tail_coefficient`).
    kind : str
        ``"<n>-hump <wave.kind>"`` (e.g. ``"2-hump nanopteron"``).
    status, message : str
        ``"converged"`` (Newton converged, ``n_humps == cores``, real-space residual within
        ``rs_tol``), ``"hump_count"`` (a wave with another number of humps), or the status of
        the wave (``"under_resolved"``, ``"trivial"``, a Newton status).
    """

    wave: Wave
    cores: int
    n_humps: int
    hump_positions: tuple
    hump_amplitudes: tuple
    separation: float
    tail_coefficient: float
    kind: str
    status: str
    message: str

    @property
    def converged(self) -> bool:
        return self.status == "converged"

    @property
    def amplitude(self) -> float:
        return self.wave.amplitude

    def summary(self) -> dict:
        """Scalar facts (JSON-ready): the wave's summary plus the hump data."""
        out = self.wave.summary()
        out.update(cores=self.cores, n_humps=self.n_humps, hump_positions=list(self.hump_positions),
                   hump_amplitudes=list(self.hump_amplitudes), separation=self.separation,
                   tail_coefficient=self.tail_coefficient, kind=self.kind, status=self.status,
                   message=self.message)
        return out


def hump_positions(xi: np.ndarray, R: np.ndarray, L: float) -> tuple[tuple, tuple]:
    """Humps of an even half-grid profile: continuum local maxima in the core.

    Parameters
    ----------
    xi, R : ndarray
        Half grid xi_j = j L/N, j = 0..N/2, and the even profile there.
    L : float
        Box length.

    Returns
    -------
    positions, amplitudes : tuple of float
        All humps (both sides of 0, ascending), each a local maximum above
        :data:`HUMP_FRACTION` of the largest value in |xi| < L/4, refined by Newton on R' = 0.
    """
    core = xi < L / 4
    top = float(np.max(R[core]))
    Y = interp.coefficients(R)
    left = np.concatenate([R[1:2], R[:-1]])  # R(-dx) = R(dx): a maximum at 0 is seen
    right = np.concatenate([R[1:], R[-2:-1]])
    pos, amp = [], []
    for j in np.flatnonzero(core & (R >= left) & (R > right) & (R > HUMP_FRACTION * top)):
        x = float(xi[j])
        for _ in range(30):
            d1 = float(interp.evaluate(Y, L, x, 1)[0])
            d2 = float(interp.evaluate(Y, L, x, 2)[0])
            if d2 >= 0:
                break
            step = max(-xi[1], min(xi[1], -d1 / d2))
            x += step
            if abs(step) < 1e-13:
                break
        pos.append(abs(x))
        amp.append(float(interp.evaluate(Y, L, abs(x))[0]))
    full = sorted({round(p, 10): a for p, a in zip(pos, amp)}.items())
    positions, amplitudes = [], []
    for p, a in full:
        if p > 1e-9:
            positions = [-p] + positions + [p]
            amplitudes = [a] + amplitudes + [a]
        else:
            positions.append(0.0)
            amplitudes.append(a)
    order = np.argsort(positions)
    return tuple(float(positions[i]) for i in order), tuple(float(amplitudes[i]) for i in order)


def tail_coefficient(xi: np.ndarray, R: np.ndarray, nu: float, c: float, *, xi_far: float | None = None) -> float:
    """Signed leading-order tail T = r int_{|xi| < xi_far} F(xi) cos(k0 xi) dxi of an even profile.

    The principal-value inverse of eq. (37) near the pole gives the tail R ~ -T sin(k0 |xi|);
    |T| is :func:`~nanoptera.waves.tails.residue_prediction`. A sign change of T along a
    branch is a zero of the tail (a solitary wave).

    Parameters
    ----------
    xi, R : ndarray
        Half grid and even profile.
    nu, c : float
    xi_far : float, optional
        End of the core (default :func:`~nanoptera.waves.tails.far_field_start`).

    Returns
    -------
    float
    """
    kk = symbol.k0(nu, c)
    if not math.isfinite(kk):
        return 0.0
    if xi_far is None:
        xi_far = far_field_start(2 * float(xi[-1]))
    dx = float(xi[1] - xi[0])
    w = np.where(xi < xi_far, 1.0, 0.0)
    w[0] = 0.5
    return symbol.pole_residue(nu, c) * 2 * dx * float(np.sum(w * hertz_force(R) * np.cos(kk * xi)))


def multihump_seed(xi: np.ndarray, c: float, cores: int, separation: float, scale: float = SEED_SCALE) -> np.ndarray:
    """``cores`` nu = 0 Hertz waves of speed c at (i - (cores - 1)/2) * separation, times ``scale``.

    Parameters
    ----------
    xi : ndarray
        Half grid (the seed is even).
    c : float
    cores : int >= 1
    separation : float > 0
    scale : float > 0

    Returns
    -------
    ndarray
    """
    L_h, N_h = 40.0, 1600
    Y = interp.coefficients(solitary_seed(N_h, L_h, c))
    out = np.zeros_like(xi)
    for i in range(cores):
        x0 = (i - (cores - 1) / 2) * separation
        near = np.abs(xi - x0) < 19.0
        out[near] += interp.evaluate(Y, L_h, xi[near] - x0)
    return scale * out


def core_end(xi: np.ndarray, R: np.ndarray, L: float) -> float:
    """Start of the far field of a multi-hump profile: the far-field start of one core
    (:func:`~nanoptera.waves.tails.far_field_start`) beyond the outermost hump."""
    pos, _ = hump_positions(xi, R, L) if np.all(np.isfinite(R)) else ((0.0,), ())
    return far_field_start(L) + (max(pos) if pos else 0.0)


def _as_wave(box: Box, u, res, rs_tol, path, t0) -> Wave:
    """The :class:`Wave` of the half-grid solution ``u``, its far field fitted beyond the outermost hump."""
    u = np.asarray(u)
    if np.all(np.isfinite(u)):
        tf = fit_tail(box.xi, u, box.k0, xi_far=core_end(box.xi, u, box.L))
        kind = classify(float(np.max(u)), tf.amplitude, box.c, float(np.max(np.abs(u))), tf.quality)
        diag = Diagnosis(u, False, tf, kind)
    else:
        diag = None
    return make_wave(box, u, res.status, res.residual_norm, res, path, rs_tol, "pyfftw", time.perf_counter() - t0,
                     (res.n_newton, res.n_krylov), diagnosis=diag)


def solve_multihump(nu: float, c: float, *, cores: int = 2, separation: float = 2.0,
                    wavelengths: int | None = None, box_phase: float = 0.5, L: float | None = None,
                    dx: float | None = None, n_points: int | None = None, tol: float = 1e-11,
                    rs_tol: float = RS_TOL, seed: np.ndarray | None = None,
                    options: NewtonOptions | None = None) -> MultiHumpWave:
    """Even traveling wave of speed c whose core is ``cores`` humps (eq. (37), kappa = 1).

    Parameters
    ----------
    nu : float in (0, inf)
    c : float in (0, inf)
    cores : int >= 1
        Humps of the seed (1 gives the one-hump wave from a Hertz seed).
    separation : float > 0
        Distance between the seed's humps (the solution chooses its own).
    wavelengths, box_phase, L, dx, n_points
        The box, as in :func:`~nanoptera.waves.solve.solve_wave` (default grid spacing
        :data:`MULTIHUMP_DX`).
    tol : float in (0, 1)
        Newton tolerance on ||G||_inf / ||u||_inf.
    rs_tol : float in (0, 1)
        Real-space residual needed for "converged".
    seed : ndarray, optional
        Half-grid seed instead of the Hertz cores (e.g. a neighbouring solution).
    options : NewtonOptions, optional

    Returns
    -------
    MultiHumpWave
        Never raises on a failed solve: the status says what happened.
    """
    t0 = time.perf_counter()
    nu = check_real("nu", nu, 0.0, lo_open=True)
    cores = check_int("cores", cores, 1)
    separation = check_real("separation", separation, 0.0, lo_open=True)
    box = Box.make(nu, c, wavelengths=wavelengths, box_phase=box_phase, L=L,
                   dx=MULTIHUMP_DX if (dx is None and n_points is None) else dx, n_points=n_points)
    prob = WaveProblem(box.N, L=box.L)
    p = {"nu": nu, "c": box.c}
    xi = prob.grid(p)
    opts = options or NewtonOptions(tol=tol, max_iter=60)
    if seed is not None:
        u0 = np.asarray(seed, dtype=float)
        if u0.shape != xi.shape:
            raise ValueError(f"seed must have N/2 + 1 = {xi.size} values; got shape {u0.shape}")
        path = ["given seed"]
    else:
        u0 = multihump_seed(xi, box.c, cores, separation)
        path = [f"{cores} Hertz cores of speed {box.c:g}, {separation:g} apart, x {SEED_SCALE:g}"]
    res = newton_krylov(prob, u0, p, opts)
    path.append(f"Newton: {res.status} in {res.n_newton} steps")
    wave = _as_wave(box, res.u, res, rs_tol, path, t0)
    return _multihump_result(wave, cores)


def _multihump_result(wave: Wave, cores: int) -> MultiHumpWave:
    if np.all(np.isfinite(wave.u)):
        pos, amp = hump_positions(wave.xi_half, wave.u, wave.L)
        T = tail_coefficient(wave.xi_half, wave.u, wave.nu, wave.c, xi_far=wave.tail.xi_far)
    else:
        pos, amp, T = (), (), math.nan
    n = len(pos)
    mid = [x for x in pos if x >= 0]
    if n >= 2:
        sep = (mid[1] - mid[0]) if n % 2 else 2 * mid[0]
    else:
        sep = math.nan
    status, message = wave.status, wave.message
    if status == "converged" and n != cores:
        status = "hump_count"
        message = f"converged to a wave with {n} humps, not {cores} (humps at {', '.join(f'{x:.3f}' for x in pos)})"
    elif status == "converged":
        message = f"converged: {n}-hump wave, humps {sep:.4f} apart, tail/core {wave.tail_amplitude / wave.amplitude:.3g}"
    return MultiHumpWave(wave=wave, cores=cores, n_humps=n, hump_positions=pos, hump_amplitudes=amp,
                         separation=float(sep), tail_coefficient=T, kind=f"{n}-hump {wave.kind}",
                         status=status, message=message)


def _warm_seed(prev: MultiHumpWave, xi: np.ndarray, c: float) -> np.ndarray:
    """The previous solution's core (|xi| < far field) scaled by (c/c_prev)^4 (Hertz scaling)."""
    w = prev.wave
    near = xi < w.tail.xi_far
    out = np.zeros_like(xi)
    out[near] = w.R_at(xi[near])
    return out * (c / w.c) ** 4


def trace_branch(nu: float, cs, *, cores: int = 2, wavelengths: int = 12, separation: float = 2.0,
                 seed_wave: MultiHumpWave | None = None) -> list[MultiHumpWave]:
    """The multi-hump branch at fixed nu along the speeds ``cs`` (natural continuation in c).

    Each wave is warm-started from the previous converged one (core scaled by (c/c_prev)^4),
    the first from ``seed_wave`` if given; a step that fails is retried from the Hertz-core
    seed. Stops at the first failure (the failed wave is the last entry).

    Returns
    -------
    list of MultiHumpWave
    """
    out: list[MultiHumpWave] = []
    for c in cs:
        seed = None
        prev = out[-1] if out else seed_wave
        if prev is not None and prev.converged:
            b = Box.make(nu, c, wavelengths=wavelengths, dx=MULTIHUMP_DX)
            seed = _warm_seed(prev, np.arange(b.N // 2 + 1) * b.dx, c)
        got = solve_multihump(nu, c, cores=cores, wavelengths=wavelengths, separation=separation, seed=seed)
        if not got.converged and seed is not None:
            got = solve_multihump(nu, c, cores=cores, wavelengths=wavelengths, separation=separation)
        out.append(got)
        if not got.converged:
            break
    return out


@dataclasses.dataclass(frozen=True)
class TailZero:
    """A zero of the signed tail coefficient of a multi-hump branch (:func:`tail_zero`).

    Attributes
    ----------
    nu, c : float
        Where the tail vanishes.
    wave : MultiHumpWave
        The wave there.
    k0_separation : float
        k0 d / pi at the zero (the hypothesis F_hat(k0) ~ (1 + e^{i k0 d}) F_hat_1 says 1).
    bracket : tuple of float
        The c interval of the last sign change.
    n_solves : int
    status, message : str
        ``"converged"`` (|c step| < ``xtol``) or ``"no_sign_change"``/``"failed"``.
    """

    nu: float
    c: float
    wave: MultiHumpWave
    k0_separation: float
    bracket: tuple
    n_solves: int
    status: str
    message: str


def tail_zero(nu: float, c_lo: float, c_hi: float, *, cores: int = 2, wavelengths: int = 12,
              xtol: float = 1e-8, seed_wave: MultiHumpWave | None = None, max_iter: int = 40) -> TailZero:
    """The speed in [c_lo, c_hi] where the tail of the multi-hump branch vanishes (fixed nu).

    Regula falsi (Illinois) on the signed tail coefficient T(c) of :func:`tail_coefficient`,
    every solve warm-started from the nearest solved wave (box of ``wavelengths + 1/2`` k0
    wavelengths: the principal-value tail).

    Parameters
    ----------
    nu : float in (0, inf)
    c_lo, c_hi : float
        Bracket, 0 < c_lo < c_hi; T must change sign on it.
    cores : int
    wavelengths : int
    xtol : float
        Absolute tolerance in c.
    seed_wave : MultiHumpWave, optional
        A solved wave near the bracket (warm start).
    max_iter : int

    Returns
    -------
    TailZero
    """
    nu = check_real("nu", nu, 0.0, lo_open=True)
    c_lo = check_real("c_lo", c_lo, 0.0, lo_open=True)
    c_hi = check_real("c_hi", c_hi, c_lo, lo_open=True)
    n = 0
    last = seed_wave

    def solve_at(c):
        nonlocal n, last
        n += 1
        seed = None
        if last is not None and last.converged:
            b = Box.make(nu, c, wavelengths=wavelengths, dx=MULTIHUMP_DX)
            seed = _warm_seed(last, np.arange(b.N // 2 + 1) * b.dx, c)
        got = solve_multihump(nu, c, cores=cores, wavelengths=wavelengths, seed=seed)
        if not got.converged and seed is not None:
            got = solve_multihump(nu, c, cores=cores, wavelengths=wavelengths)
        if got.converged:
            last = got
        return got

    a, b = solve_at(c_lo), solve_at(c_hi)
    if not (a.converged and b.converged):
        bad = a if not a.converged else b
        return TailZero(nu, math.nan, bad, math.nan, (c_lo, c_hi), n, "failed",
                        f"no {cores}-hump wave at the bracket end c = {bad.wave.c:g}: {bad.message}")
    fa, fb = a.tail_coefficient, b.tail_coefficient
    if fa * fb > 0:
        return TailZero(nu, math.nan, a, math.nan, (c_lo, c_hi), n, "no_sign_change",
                        f"the tail coefficient has one sign on [{c_lo:g}, {c_hi:g}] ({fa:.3g}, {fb:.3g})")
    xa, xb, side, best = c_lo, c_hi, 0, a
    for _ in range(max_iter):
        x = (xa * fb - xb * fa) / (fb - fa)
        w = solve_at(x)
        if not w.converged:
            return TailZero(nu, math.nan, w, math.nan, (xa, xb), n, "failed", f"solve at c = {x:.8g}: {w.message}")
        fx, best = w.tail_coefficient, w
        if fx * fb > 0:
            xb, fb = x, fx
            if side == 1:
                fa /= 2
            side = 1
        else:
            xa, fa = x, fx
            if side == -1:
                fb /= 2
            side = -1
        if abs(xb - xa) < xtol or fx == 0:
            break
    c0 = best.wave.c
    kd = symbol.k0(nu, c0) * best.separation / math.pi
    ok = abs(xb - xa) < xtol or best.tail_coefficient == 0
    return TailZero(nu, c0, best, kd, (xa, xb), n, "converged" if ok else "failed",
                    f"tail of the {cores}-hump branch vanishes at c = {c0:.8f} (nu = {nu:g}); k0 d / pi = {kd:.4f}"
                    if ok else f"no convergence in {max_iter} steps: bracket [{xa:.8g}, {xb:.8g}]")


def tail_zero_curve(nus, c_lo: float, c_hi: float, *, cores: int = 2, wavelengths: int = 12,
                    xtol: float = 1e-8, half_width: float = 0.05) -> list[TailZero]:
    """The curve c*(nu) of tail zeros of the multi-hump branch, continued along ``nus``.

    The first zero is bracketed by [c_lo, c_hi]; each next one by the previous zero
    extrapolated linearly (secant in nu) +- ``half_width`` (widened x2 up to three times if
    the sign does not change), warm-started from the previous wave.

    Returns
    -------
    list of TailZero
        One per nu (a failed entry stops the curve).
    """
    out: list[TailZero] = []
    for i, nu in enumerate(nus):
        if i == 0:
            got = tail_zero(nu, c_lo, c_hi, cores=cores, wavelengths=wavelengths, xtol=xtol)
        else:
            guess = out[-1].c if i == 1 else out[-1].c + (out[-1].c - out[-2].c) * (nu - out[-1].nu) / (
                out[-1].nu - out[-2].nu)
            hw = half_width
            for _ in range(4):
                got = tail_zero(nu, guess - hw, guess + hw, cores=cores, wavelengths=wavelengths, xtol=xtol,
                                seed_wave=out[-1].wave)
                if got.status != "no_sign_change":
                    break
                hw *= 2
        out.append(got)
        if got.status != "converged":
            break
    return out
