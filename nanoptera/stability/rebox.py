"""Carry a wave from its box L to a box of an integer number of sites, keeping its tail phase.

A nanopteron depends on how much of a tail wavelength its box holds (the box phase): moving
L to the nearest integer would change the phase by up to half a site (~20 % of a wavelength
at c = 1, nu = 0.25, and the wave by several per cent for large tails). Instead the box is
changed by whole measured tail wavelengths j lambda, j chosen so that L + j lambda is
closest to an integer N (the remaining change |N - L - j lambda| is a few hundredths of a
site for |j| <= 8); the far field is continued periodically into the new box and Newton
re-converges the wave there (:func:`nanoptera.solve_wave` with the seed).
"""
from __future__ import annotations

import math

import numpy as np

from .._validation import check_int, check_real
from ..waves import interp

__all__ = ["integer_box", "wave_in_sites"]


def integer_box(L: float, wavelength: float, *, max_shift: int = 8, L_min: float = 16.0) -> tuple[int, int, float]:
    """(N, j, miss): the integer N nearest to L + j lambda over |j| <= max_shift, N >= L_min."""
    L = check_real("L", L, 1.0, math.inf)
    lam = check_real("wavelength", wavelength, 0.0, math.inf, lo_open=True, hi_open=True)
    check_int("max_shift", max_shift, 0, 1000)
    best = None
    for j in range(-max_shift, max_shift + 1):
        x = L + j * lam
        if x < L_min:
            continue
        N = int(round(x))
        cand = (abs(N - x), abs(j), N, j)
        if best is None or cand < best:
            best = cand
    if best is None:
        raise ValueError(f"L must allow a box of at least {L_min:g} sites; got {L!r}")
    return best[2], best[3], best[0]


def _extended_seed(wave, N: int, n_grid: int, wavelength: float) -> np.ndarray:
    """The half-grid profile of ``wave`` in a box of N sites: the core kept, the far field
    beyond L/2 - lambda repeated with the tail's period."""
    Y = interp.coefficients(wave.u)
    xi = np.arange(n_grid // 2 + 1) * (N / n_grid)
    keep = wave.L / 2 - wavelength
    x = np.where(xi <= keep, xi, keep + np.mod(xi - keep, wavelength))
    return interp.evaluate(Y, wave.L, x)


def wave_in_sites(wave, *, max_shift: int = 8, rs_tol: float = 1e-3, dx: float | None = None):
    """The wave re-converged in a box of an integer number of sites (see module docstring).

    Parameters
    ----------
    wave : nanoptera.waves.Wave
        A wave in any box (e.g. a stored branch point).
    max_shift : int
        Largest box change in tail wavelengths.
    rs_tol : float
        Real-space residual accepted by the re-solve.
    dx : float, optional
        Grid spacing in the new box (default: the wave's).

    Returns
    -------
    (Wave, dict)
        The new wave (check its status) and ``{"N", "shift_wavelengths", "box_miss",
        "amplitude_change", "tail_change"}`` (box_miss in sites; changes relative).
    """
    from ..waves import solve_wave
    from ..waves.box import smooth_size

    k = wave.tail_wavenumber if math.isfinite(wave.tail_wavenumber) else math.nan
    if not math.isfinite(k):  # no tail: any box holds it
        N, j, miss = int(round(wave.L)), 0, abs(round(wave.L) - wave.L)
        lam = wave.L
    else:
        lam = 2 * math.pi / k
        N, j, miss = integer_box(wave.L, lam, max_shift=max_shift)
    h = wave.dx if dx is None else check_real("dx", dx, 0.0, 1.0, lo_open=True)
    n_grid = smooth_size(int(math.ceil(N / h)))
    seed = _extended_seed(wave, N, n_grid, lam)
    new = solve_wave(wave.nu, wave.c, L=float(N), n_points=n_grid, seed=seed, homotopy=False, warn=False,
                     rs_tol=rs_tol)
    info = {"N": N, "shift_wavelengths": j, "box_miss": miss,
            "amplitude_change": new.amplitude / wave.amplitude - 1.0,
            "tail_change": (new.tail_amplitude / wave.tail_amplitude - 1.0) if wave.tail_amplitude > 0 else math.nan}
    return new, info
