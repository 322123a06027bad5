"""One-sided (causal) waves: the quasi-steady wave with its tail behind only.

Without precompression the linear chain has the flat optical band omega0^2 = 1 + 1/nu
(kappa = 1) and omega = 0: zero group velocity. A moving core leaves the resonators ringing
*behind* it and nothing ahead; in the co-moving frame the wake is the residue of the eq. (37)
multiplier at its pole k0 taken on one side (causal inversion), instead of the principal
value that the even, periodic-box waves of :func:`~nanoptera.waves.solve.solve_wave` hold.

Near the pole M_R ~ r/(k - k0) - r/(k + k0), r = h(k0)/(2 c^4 k0)
(:func:`~nanoptera.waves.symbol.pole_residue`). The principal-value kernel has the tail
-r sin(k0 |xi|); the causal kernel adds the homogeneous solution r sin(k0 xi), so that
nothing is left ahead and the tail behind doubles. For an even core with signed tail
coefficient T = r int F cos(k0 xi) dxi (:func:`~nanoptera.waves.multihump.tail_coefficient`),
to leading order in the tail::

    R_causal(xi) = R_pv(xi) + T sin(k0 xi),    wake  -2 T sin(k0 |xi|)  for xi < 0.

The wake carries energy away. Each site the core passes is left oscillating in the
out-of-phase bead/resonator mode with strain amplitude A_w; with displacement amplitude
B = A_w / (2 sin(k/2)) its energy is (:func:`wake_energy_per_site`)::

    e_w = (1/2) omega0^2 B^2 (1 + 1/nu) = (1 + 1/nu)^2 A_w^2 / (8 sin^2(k/2))

(the Hertz contact energy of the wake, O(A_w^{5/2}), is neglected), so the core loses e_w per
site travelled: dA/dn = -e_w / (dE/dA), with E(A) the lattice energy of the waves along the
family (:func:`wave_energy`). This is the decay the quasi-steady wave predicts.

The core responds to its own causal wake at the same order in T (:func:`causal_correction`):
with G_c = G_pv + r sin(k0 xi) and R = R_pv + delta, linearized about the even core,

    delta = J delta + (T + a) sin(k0 xi) + b cos(k0 xi),   J = M_R * [(3/2) R_pv+^{1/2} .]
    a = r int F' delta cos(k0 xi),   b = -r int F' delta sin(k0 xi)

(F' windowed to the core), solved on the full box as eta = delta - (T + a) sin - b cos with the
translation pinned (<delta, R_pv'> = 0, a bordered system whose multiplier is the secular part,
O(T^2): the slow deceleration). This first-order causal wave gets the core's asymmetry and the
wake: at nu = 0.10245, c = 2.19459 its humps are within 1.2e-4 of the lattice pulse's and its
wake within 1.2 %, where the leading order (delta = T sin(k0 xi)) has the humps reversed and the
wake 12 % too large.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from .._validation import check_real
from . import symbol
from .tails import far_field_start, fit_tail

__all__ = ["causal_wake", "wave_energy", "wake_energy_per_site", "OneSidedWave", "one_sided_wave", "decay_per_site",
           "with_one_sided", "neighbour", "causal_correction", "CausalCorrection", "FAMILY_STEP",
           "CORE_HALF_WIDTH", "MAX_DENSE"]

#: half width (sites) of the core window of the causal correction (the Hertz core is ~5 sites)
CORE_HALF_WIDTH = 8.0
#: largest grid of the dense bordered solve; finer waves are corrected on a coarser grid
MAX_DENSE = 3200

#: relative speed step of the neighbours that give dE/dA along the family
FAMILY_STEP = 1e-3


def wave_energy(wave, *, window: float | None = None, phase: float = 0.0) -> float:
    """Lattice energy (eq. (33), kappa = 1) of the traveling wave's core at one instant.

    Sites j with xi_j = j + phase, |xi_j| <= ``window``; beads ahead of the window at rest.
    With Delta_j = R(xi_j), d_j = S(xi_j) and X_j = sum_{l >= j} Delta_l::

        V_j = -c sum_{l >= j} R'(xi_l),   v_j = -c sum_{l >= j} S'(xi_l),
        x_j - X_j = sum_{l >= j} (S - R)(xi_l),
        E = sum_j  V_j^2/2 + nu v_j^2/2 + (2/5) (Delta_j)_+^{5/2} + (x_j - X_j)^2/2.

    For an exact traveling wave E does not depend on ``phase`` (energy conservation); the
    tails outside the window are left out.

    Parameters
    ----------
    wave : Wave
        A solved wave (``R_at``, ``S_at``, ``nu``, ``c``, ``L``).
    window : float, optional
        Half width of the core in sites (default the far-field start of the tail fit).
    phase : float
        Offset of the lattice sites against the profile.

    Returns
    -------
    float
    """
    if window is None:
        window = far_field_start(wave.L)
    xi = np.arange(math.floor(window), -math.floor(window) - 1, -1, dtype=float) + phase  # front first
    xi = xi[np.abs(xi) <= window]
    c, nu = wave.c, wave.nu
    R, S = wave.R_at(xi), wave.S_at(xi)
    V = -c * np.cumsum(wave.R_at(xi, 1))
    v = -c * np.cumsum(wave.S_at(xi, 1))
    rel = np.cumsum(S - R)
    up = np.maximum(R, 0.0)
    return float(np.sum(0.5 * V ** 2 + 0.5 * nu * v ** 2 + 0.4 * up * up * np.sqrt(up) + 0.5 * rel ** 2))


def causal_wake(xi, R, nu: float, c: float, *, core: float = 8.0) -> float:
    """Wake amplitude 2 r |int_{|xi| < core} F(xi) exp(i k0 xi) dxi| of any (not necessarily even) core.

    The causal residue of eq. (37) at k0 applied to the contact force F = R_+^{3/2} of the core:
    for an even core it is 2 |T| (:func:`~nanoptera.waves.multihump.tail_coefficient`); for a
    measured, asymmetric one (e.g. a lattice pulse's co-moving profile) it says what wake that
    core drives.

    Parameters
    ----------
    xi, R : array_like
        Profile samples on a uniform grid (xi = 0 the centre of the core), kappa = 1 units.
    nu, c : float
    core : float
        Half width of the core window (sites).

    Returns
    -------
    float
    """
    xi = np.asarray(xi, dtype=float)
    R = np.asarray(R, dtype=float)
    kk = symbol.k0(nu, c)
    sel = np.abs(xi) < core
    up = np.maximum(R[sel], 0.0)
    integral = np.trapezoid(up * np.sqrt(up) * np.exp(1j * kk * xi[sel]), xi[sel])
    return 2 * symbol.pole_residue(nu, c) * float(abs(integral))


def wake_energy_per_site(amplitude: float, nu: float, k: float) -> float:
    """Energy per site of a linear wake of strain amplitude A and wavenumber k (kappa = 1).

    e_w = (1 + 1/nu)^2 A^2 / (8 sin^2(k/2)): each bead/resonator pair in the out-of-phase
    mode (frequency omega0 = sqrt(1 + 1/nu), resonator amplitude 1/nu of the bead's), bead
    displacement amplitude B = A / (2 sin(k/2)). The Hertz contacts (no linear stiffness)
    add O(A^{5/2}), neglected.
    """
    amplitude = check_real("amplitude", amplitude, 0.0)
    nu = check_real("nu", nu, 0.0, lo_open=True)
    k = check_real("k", k, 0.0, lo_open=True)
    s = math.sin(k / 2)
    if abs(s) < 1e-12:
        raise ValueError(f"k must not be a multiple of 2 pi (no strain in the wake); got {k!r}")
    return (1 + 1 / nu) ** 2 * amplitude ** 2 / (8 * s * s)


def decay_per_site(wake_amplitude: float, nu: float, k: float, dE_dA: float) -> float:
    """Amplitude lost per site travelled, e_w / (dE/dA) (energy balance, see the module)."""
    return wake_energy_per_site(wake_amplitude, nu, k) / dE_dA


@dataclasses.dataclass(frozen=True)
class CausalCorrection:
    """First-order causal correction of an even wave (:func:`causal_correction`).

    Attributes
    ----------
    xi, R : ndarray
        Full box and the corrected profile R_pv + delta.
    a, b : float
        Self-consistent amplitudes of sin(k0 xi), cos(k0 xi) added to T sin(k0 xi).
    secular : float
        Multiplier of the translation constraint (the part of the forcing along R_pv' that no
        steady correction absorbs).
    n_points : int
        Grid of the dense solve.
    """

    xi: np.ndarray
    R: np.ndarray
    a: float
    b: float
    secular: float
    n_points: int


def _dense_correction(R0, L, nu, c, T, core):
    """The bordered dense system of :func:`causal_correction` on the grid of R0 (centred, full box)."""
    N = R0.size
    xi = (np.arange(N) - N // 2) * (L / N)
    k = 2 * np.pi * np.fft.rfftfreq(N, d=L / N)
    M = symbol.multiplier(k, nu, c)
    k0, r, dx = symbol.k0(nu, c), symbol.pole_residue(nu, c), L / N
    win = np.abs(xi) < core
    Fp = np.where(win, 1.5 * np.sqrt(np.maximum(R0, 0.0)), 0.0)
    s, co = np.sin(k0 * xi), np.cos(k0 * xi)
    B = np.zeros((N + 3, N + 3))
    # J v = M * (F' v): its columns are the shifted kernel times F'
    kernel = np.fft.irfft(M, N)  # M * delta_0, periodic
    cols = np.flatnonzero(Fp)
    for j in cols:
        B[:N, j] = -Fp[j] * np.roll(kernel, j)
    B[np.arange(N), np.arange(N)] += 1.0
    Js = np.fft.irfft(M * np.fft.rfft(Fp * s), N)
    Jc = np.fft.irfft(M * np.fft.rfft(Fp * co), N)
    wq = Fp * dx
    B[:N, N], B[:N, N + 1] = -Js, -Jc
    B[N, :N] = -r * wq * co
    B[N, N], B[N, N + 1] = 1 - r * np.sum(wq * s * co), -r * np.sum(wq * co * co)
    B[N + 1, :N] = r * wq * s
    B[N + 1, N], B[N + 1, N + 1] = r * np.sum(wq * s * s), 1 + r * np.sum(wq * co * s)
    Rp = np.fft.irfft(1j * k * np.fft.rfft(R0), N)
    B[:N, N + 2] = Rp
    B[N + 2, :N] = np.where(win, Rp, 0.0)
    rhs = np.zeros(N + 3)
    rhs[:N] = T * Js
    rhs[N] = r * T * np.sum(wq * s * co)
    rhs[N + 1] = -r * T * np.sum(wq * s * s)
    x = np.linalg.solve(B, rhs)
    return x[:N], float(x[N]), float(x[N + 1]), float(x[N + 2])


def causal_correction(wave, *, tail_coefficient: float | None = None, core: float = CORE_HALF_WIDTH) -> CausalCorrection:
    """The even wave's core corrected, at first order in its tail, for the causal (one-sided) wake.

    See the module docstring for the equations. Dense bordered solve on the wave's grid, or on
    the grid N / 2^k <= :data:`MAX_DENSE` (eta spectrally interpolated back; the homogeneous
    parts are added exactly on the full grid).

    Parameters
    ----------
    wave : Wave
        Even wave solved in a box of phase 1/2 (principal-value tail).
    tail_coefficient : float, optional
        Signed T (default from the core).
    core : float
        Half width of the window of F' (sites).

    Returns
    -------
    CausalCorrection
    """
    from . import interp
    from .multihump import tail_coefficient as _tail_coefficient

    nu, c, L = wave.nu, wave.c, wave.L
    T = _tail_coefficient(wave.xi_half, wave.u, nu, c) if tail_coefficient is None else tail_coefficient
    u = wave.u
    while 2 * (u.size - 1) > MAX_DENSE and (u.size - 1) % 2 == 0:
        u = u[::2]
    Nc = 2 * (u.size - 1)
    eta, a, b, lam = _dense_correction(np.roll(interp.full_profile(u), 0), L, nu, c, T, core)
    if Nc != wave.N:
        # eta is periodic: interpolate it spectrally to the wave's grid (centred full grids)
        E = np.fft.rfft(np.fft.ifftshift(eta))
        full = np.zeros(wave.N // 2 + 1, dtype=complex)
        full[:E.size] = E
        full[E.size - 1] *= 0.5
        eta = np.fft.fftshift(np.fft.irfft(full * (wave.N / Nc), wave.N))
    k0 = symbol.k0(nu, c)
    R = wave.R + eta + (T + a) * np.sin(k0 * wave.xi) + b * np.cos(k0 * wave.xi)
    return CausalCorrection(xi=wave.xi, R=R, a=a, b=b, secular=lam, n_points=Nc)


@dataclasses.dataclass(frozen=True)
class OneSidedWave:
    """The quasi-steady causal wave built on an even core (:func:`one_sided_wave`).

    Attributes
    ----------
    core : Wave
        The even (principal-value) wave whose core is used.
    order : {0, 1}
        0: R = R_pv + T sin(k0 xi); 1: the first-order causal correction (:func:`causal_correction`).
    xi, R : ndarray
        Full box and the one-sided profile.
    tail_coefficient : float
        Signed T of the even core.
    a, b, secular : float
        The first-order coefficients (0 for order 0), see :class:`CausalCorrection`.
    wake_amplitude : float
        Strain amplitude of the wake behind in ``R`` (fit at the tail wavenumber over
        -L/2 + 1 < xi < -10), kappa = 1 units.
    wake_amplitude_leading : float
        2 |T|, the leading-order wake.
    wake_wavenumber, wake_frequency : float
        k_tail of the core wave (k0 where not measurable) and the lab frequency c k_tail.
    front_residual : float
        Amplitude left ahead of the core in ``R`` (10 < xi < L/2 - 1).
    energy, dE_dA : float
        Lattice energy of the core and its derivative along the family (nan if not given).
    decay : float
        Predicted amplitude loss per site, e_w(wake_amplitude) / dE_dA.
    relative_decay : float
        decay / amplitude.
    """

    core: object
    order: int
    xi: np.ndarray
    R: np.ndarray
    tail_coefficient: float
    a: float
    b: float
    secular: float
    wake_amplitude: float
    wake_amplitude_leading: float
    wake_wavenumber: float
    wake_frequency: float
    front_residual: float
    energy: float
    dE_dA: float
    decay: float
    relative_decay: float

    def summary(self) -> dict:
        return {k: getattr(self, k) for k in ("order", "tail_coefficient", "a", "b", "secular", "wake_amplitude",
                                              "wake_amplitude_leading", "wake_wavenumber", "wake_frequency",
                                              "front_residual", "energy", "dE_dA", "decay", "relative_decay")}


def _sinusoid_amplitude(xi, R, k, sel) -> float:
    A = np.c_[np.cos(k * xi[sel]), np.sin(k * xi[sel]), np.ones(np.count_nonzero(sel))]
    coef = np.linalg.lstsq(A, R[sel], rcond=None)[0]
    return float(math.hypot(coef[0], coef[1]))


def one_sided_wave(wave, *, order: int = 1, tail_coefficient: float | None = None, family=None) -> OneSidedWave:
    """Causal (tail-behind) wave on the core of an even wave, with its energy-balance decay.

    Parameters
    ----------
    wave : Wave
        Even wave solved in a box with phase 1/2 (its tail is the principal-value one).
    order : {0, 1}
        1 (default): the first-order causal correction of the core (:func:`causal_correction`);
        0: the leading order R_pv + T sin(k0 xi).
    tail_coefficient : float, optional
        Signed T (default from the core, :func:`~nanoptera.waves.multihump.tail_coefficient`).
    family : tuple of two Waves, optional
        Two waves of the same family on either side (e.g. c (1 -+ 1e-3)): dE/dA by their
        central difference. Without it ``dE_dA``, ``decay`` are nan.

    Returns
    -------
    OneSidedWave
    """
    from .multihump import tail_coefficient as _tail_coefficient

    if wave.u is None or not np.all(np.isfinite(wave.u)):
        raise ValueError("wave must be a solved wave with a finite profile")
    if order not in (0, 1):
        raise ValueError(f"order must be one of [0, 1]; got {order!r}")
    T = _tail_coefficient(wave.xi_half, wave.u, wave.nu, wave.c) if tail_coefficient is None else tail_coefficient
    kk = wave.k0
    if order == 1:
        corr = causal_correction(wave, tail_coefficient=T)
        R, a, b, lam = corr.R, corr.a, corr.b, corr.secular
    else:
        R, a, b, lam = wave.R + T * np.sin(kk * wave.xi), 0.0, 0.0, 0.0
    k_tail = wave.tail_wavenumber if math.isfinite(wave.tail_wavenumber) else kk
    edge = wave.L / 2 - 1.0
    wake = _sinusoid_amplitude(wave.xi, R, k_tail, (wave.xi < -10.0) & (wave.xi > -edge))
    front = _sinusoid_amplitude(wave.xi, R, k_tail, (wave.xi > 10.0) & (wave.xi < edge))
    energy = wave_energy(wave)
    if family is not None:
        lo, hi = family
        dE_dA = (wave_energy(hi) - wave_energy(lo)) / (hi.amplitude - lo.amplitude)
        decay = decay_per_site(wake, wave.nu, k_tail, dE_dA)
    else:
        dE_dA = decay = math.nan
    return OneSidedWave(core=wave, order=order, xi=wave.xi, R=R, tail_coefficient=T, a=a, b=b, secular=lam,
                        wake_amplitude=wake, wake_amplitude_leading=2 * abs(T), wake_wavenumber=k_tail,
                        wake_frequency=wave.c * k_tail, front_residual=front, energy=energy, dE_dA=dE_dA,
                        decay=decay, relative_decay=decay / wave.amplitude)


def neighbour(wave, c: float):
    """The wave of the same family at speed ``c``: Newton warm-started from ``wave`` (core scaled
    by (c / wave.c)^4) on the same N points, in the box of the same m + phi k0 wavelengths (the
    principal-value family; a fixed L would move the box phase and with it the amplitude: 3 % in
    dE/dA at nu = 0.10245, c = 2.19), or of the same L if the wave has no (m, phi).
    Returns a :class:`~nanoptera.waves.wave.Wave`."""
    import time

    from .box import Box
    from .newton import NewtonOptions, newton_krylov
    from .problem import WaveProblem
    from .wave import RS_TOL, make_wave

    t0 = time.perf_counter()
    L = wave.L
    if wave.wavelengths is not None and math.isfinite(wave.box_phase) and wave.nu > 0:
        L = 2 * math.pi * (wave.wavelengths + wave.box_phase) / symbol.k0(wave.nu, c)
    box = Box(nu=wave.nu, c=float(c), L=L, N=wave.N)
    res = newton_krylov(WaveProblem(box.N, L=box.L), wave.u * (c / wave.c) ** 4, {"nu": box.nu, "c": box.c},
                        NewtonOptions(tol=1e-11, max_iter=40))
    return make_wave(box, res.u, res.status, res.residual_norm, res, [f"neighbour of c = {wave.c:g}"], RS_TOL,
                     "pyfftw", time.perf_counter() - t0, (res.n_newton, res.n_krylov))


def with_one_sided(wave):
    """``wave`` with :attr:`~nanoptera.waves.wave.Wave.one_sided` set (neighbours c (1 -+ FAMILY_STEP)
    for dE/dA); a wave that did not converge, or whose neighbours do not, comes back unchanged
    with the reason appended to its path."""
    if not wave.converged:
        return wave
    fam = [neighbour(wave, wave.c * (1 + s * FAMILY_STEP)) for s in (-1, 1)]
    if not all(w.converged for w in fam):
        bad = next(w for w in fam if not w.converged)
        return dataclasses.replace(wave, path=tuple(wave.path) + (f"one-sided: neighbour at c = {bad.c:g} "
                                                                  f"{bad.status}",))
    return dataclasses.replace(wave, one_sided=one_sided_wave(wave, family=tuple(fam)),
                               path=tuple(wave.path) + ("one-sided: causal wake, dE/dA from c (1 -+ 1e-3)",))
