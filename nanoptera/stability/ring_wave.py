"""The traveling wave in a box of exactly N sites, N chosen by its tail.

A wave is a solution of the ring of N contacts only if its box is L = N. For a nanopteron
the box also fixes the tail (the box phase: how much of a tail wavelength the box holds
beyond whole ones); by default N is the integer near ``L_target`` whose box holds
m + 1/2 measured tail wavelengths most closely (the canonical, minimal tail of small-tail
waves, docs/waves.md), re-chosen once with the solved wave's own k_tail.
"""
from __future__ import annotations

import math

import numpy as np

from .._validation import check_int, check_real
from .sites import WaveOnSites

__all__ = ["wave_on_sites", "sites_for"]

DEFAULT_L_TARGET = 48
DEFAULT_DX = 0.025
#: the box in which the solitary (nu = 0) wave is solved for longer rings
SOLITARY_BOX = 40
RS_TOL = 1e-3


def _embedded_solitary(c: float, N: int, dx: float, tol: float, rs_tol: float):
    """The nu = 0 Hertz wave solved in a box of SOLITARY_BOX sites and placed in the ring of N:
    its profile falls below 1e-100 of the peak within 20 sites, so the far field is exactly 0
    (a solve in the long box costs seconds to minutes and gives the same wave)."""
    from ..waves import solve_wave

    w = solve_wave(0.0, c, L=float(SOLITARY_BOX), dx=dx, tol=tol, rs_tol=rs_tol, warn=False)
    if not w.converged:
        return w, None
    n_grid = 2 * int(math.ceil(N / w.dx / 2))
    xi = np.arange(n_grid // 2 + 1) * (N / n_grid)
    inner = xi < SOLITARY_BOX / 2
    u = np.zeros_like(xi)
    u[inner] = w.R_at(xi[inner])
    return w, WaveOnSites.from_half_grid(u, u, float(N), 0.0, c, w.amplitude)


def sites_for(k: float, L_target: float, phase: float = 0.5) -> list[int]:
    """Integers N within one tail wavelength of ``L_target``, best box phase frac(k N/2 pi) first."""
    lam = 2 * math.pi / k
    lo, hi = max(3, int(math.floor(L_target - lam))), int(math.ceil(L_target + lam))

    def miss(N):
        f = (k * N / (2 * math.pi)) % 1.0
        return abs(f - phase)

    return sorted(range(lo, hi + 1), key=miss)


def wave_on_sites(nu: float, c: float, sites: int | None = None, *, L_target: float = DEFAULT_L_TARGET,
                  dx: float = DEFAULT_DX, tol: float = 1e-12, phase: float = 0.5, rs_tol: float = RS_TOL):
    """Solve the wave of (nu, c) in a box of an integer number of sites.

    Parameters
    ----------
    nu : float >= 0
    c : float > 0
    sites : int >= 8, optional
        The ring's N; default: chosen by the tail near ``L_target`` (see module docstring).
    L_target : float
    dx : float
        Grid spacing of the wave solve (fixed: no automatic refinement).
    tol : float
        Residual target of :func:`nanoptera.solve_wave`.
    phase : float in (0, 1)
        Box phase aimed at when N is chosen.
    rs_tol : float
        Real-space residual accepted (:func:`nanoptera.solve_wave`'s check; default 1e-3:
        large tails at dx = 0.025 reach ~1e-4, the multipliers converge in dx regardless,
        docs/validation/stability.md).

    Returns
    -------
    (Wave, WaveOnSites or None)
        ``None`` when the wave did not converge (its status and message say why). For nu = 0
        and N > 40 the wave is solved in a box of 40 sites and placed in the ring (its profile
        vanishes to 1e-100 beyond 20 sites); the returned Wave is that of the small box.
    """
    from ..waves import solve_wave, symbol

    nu = check_real("nu", nu, 0.0, 100.0)
    c = check_real("c", c, 0.0, 10.0, lo_open=True)
    dx = check_real("dx", dx, 0.0, 0.5, lo_open=True)
    check_real("L_target", L_target, 8.0, 5000.0)
    check_real("phase", phase, 0.0, 1.0, lo_open=True, hi_open=True)

    def solve(N):
        w = solve_wave(nu, c, L=float(N), dx=dx, tol=tol, rs_tol=rs_tol, warn=False)
        return w, (WaveOnSites.from_wave(w) if w.converged else None)

    if sites is not None:
        sites = check_int("sites", sites, 8, 100000)
        if nu == 0 and sites > SOLITARY_BOX:
            return _embedded_solitary(c, sites, dx, tol, rs_tol)
        return solve(sites)
    if nu == 0:
        return solve(int(round(L_target)))
    tried = []
    for N in sites_for(symbol.k0(nu, c), L_target, phase)[:3]:
        w, s = solve(N)
        tried.append(w)
        if s is None:
            continue
        k = w.tail_wavenumber
        if math.isfinite(k):
            best = sites_for(k, L_target, phase)[0]
            if best != N:
                w2, s2 = solve(best)
                if s2 is not None:
                    return w2, s2
        return w, s
    return tried[0], None
