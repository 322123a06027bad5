"""The seed of :func:`~nanoptera.waves.solve_wave`: the nu = 0 (monatomic Hertz) solitary wave,
and the coarse-grid solution at the target nu that it leads to.

At nu = 0 the Petviashvili-stabilized Pego-English iteration always converges
(:func:`~nanoptera.waves.pego_english.pego_english`); its wave of speed c starts Newton at
nu > 0, an O(nu) distance away. :func:`coarse_start` runs that Newton solve on a coarse grid
first: interpolated to the requested grid, its solution is as far from the fine one as the coarse
grid's discretization error (~2e-8 at nu = 0.05, c = 1, 12 points per tail wavelength), so the
Newton solve on the fine grid takes one step (GMRES to :data:`SEED_FINE_KRYLOV_RTOL`) instead of
four.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from . import interp
from .newton import NewtonOptions, NewtonResult, newton_krylov
from .pego_english import pego_english
from .problem import WaveProblem

__all__ = ["solitary_seed", "coarse_grid", "coarse_start", "CoarseStart", "SEED_DX", "SEED_TOL",
           "SEED_COARSE_DX", "SEED_POINTS_PER_WAVELENGTH", "SEED_NEWTON_TOL", "SEED_MIN_LEVELS",
           "SEED_COARSE_TOL", "SEED_FINE_KRYLOV_RTOL", "SEED_HERTZ_PEAK", "SEED_HERTZ_WIDTH"]

#: the seed is iterated on the coarsest grid N / 2^k with spacing <= SEED_DX (the nu = 0 core is
#: ~5 sites wide: 50 points) and interpolated spectrally
SEED_DX = 0.1
#: Pego-English tolerance of the seed. It only starts Newton at nu > 0, an O(nu) distance away:
#: Newton takes as many steps from it as from the seed of dx = 0.025 to 1e-8 (measured at nu = 0.05,
#: c = 1, N = 2^14 and 2^16: 4 Newton / 19 GMRES either way; nu = 0.1, c = 3: 5 / 30; nu = 0.01,
#: c = 0.5: 3 / 10 and 3 / 11), at a seventh of the cost (benchmarks/bench_waves.py)
SEED_TOL = 1e-4
#: the coarse grid of :func:`coarse_start`: spacing at most SEED_COARSE_DX and at least
#: SEED_POINTS_PER_WAVELENGTH points per tail wavelength 2 pi/k0. Its solution, interpolated, starts
#: the fine grid as far away as the coarse grid's discretization error: measured at N = 2^15, L ~ 80,
#: (nu, c) = (0.05, 1): 4e-7 / 4e-8 / 7e-9 at 4.4 / 8.8 / 17.5 points per wavelength, 2 fine Newton
#: steps from any; (0.2, 1) and (0.1, 3), large tails: 1e-5 ... 3e-7 from dx = 0.16 ... 0.02, 2-3 steps
SEED_COARSE_DX = 0.2
SEED_POINTS_PER_WAVELENGTH = 8
#: Newton tolerance on the coarse grid: below the discretization error that its solution carries
#: (measured at nu = 0.05, c = 1, N = 2^14, 2^16 from N = 1024-4096: the start 2e-8 ... 1e-9 away
#: at 1e-9 and at 1e-12 alike; 1e-6 leaves 3 more GMRES iterations on the fine grid)
SEED_NEWTON_TOL = 1e-9
#: Pego-English tolerance of the nu = 0 wave that starts the coarse Newton solve: it is an O(nu)
#: distance from the solution anyway (measured, N = 512, 1024, L ~ 80: 10 iterations instead of 20
#: for 1e-4, and the same Newton steps or one fewer at (nu, c) = (0.05, 1), (0.2, 1), (0.1, 3),
#: (0.01, 0.5), (0.3, 1))
SEED_COARSE_TOL = 1e-2
#: the start of that iteration: c^4 SEED_HERTZ_PEAK sech^4(xi/SEED_HERTZ_WIDTH), within 0.04 of the
#: nu = 0 wave (which is c^4 times the wave of c = 1 and has its peak 1.48736 at xi = 0): 2 iterations
#: to SEED_COARSE_TOL instead of 10 from the Gaussian start of :func:`solitary_seed` (measured at
#: L = 40, 80, 120, dx = 0.12-0.16), ending as close to the wave (0.015 against 0.031)
SEED_HERTZ_PEAK = 1.4874
SEED_HERTZ_WIDTH = 1.4
#: :func:`coarse_start` is used only for a coarse grid of at most N / 2^SEED_MIN_LEVELS points
SEED_MIN_LEVELS = 2
#: GMRES tolerance (upper bound of the forcing term) of the Newton solve on the requested grid from
#: the coarse solution: that start is ~1e-8 away, so one step solved to 1e-5 reaches 1e-12 (measured
#: at nu = 0.05, c = 1, N = 2^14, 2^16: 1 step / 6 GMRES; at 1e-2: 2 / 7; at nu = 0.2, c = 1 and
#: nu = 0.1, c = 3, starts 1e-6 away: 2 / 21 and 2 / 18 (1e-2: 3 / 21 and 2 / 17))
SEED_FINE_KRYLOV_RTOL = 1e-5


def coarse_grid(N: int, L: float, k0: float = math.inf, dx: float = SEED_DX) -> tuple[int, int]:
    """``(n_c, levels)``: the coarsest grid n_c = N / 2^levels (n_c/2 even, >= 8) with spacing
    L/n_c <= ``dx`` and, for a tail (k0 finite), at least :data:`SEED_POINTS_PER_WAVELENGTH`
    points per tail wavelength 2 pi/k0.

    Examples
    --------
    >>> coarse_grid(16384, 120.0, 4.58, dx=SEED_COARSE_DX)
    (1024, 4)
    """
    dx_max = dx if not math.isfinite(k0) else min(dx, 2 * math.pi / k0 / SEED_POINTS_PER_WAVELENGTH)
    n_c, levels = N, 0
    while n_c % 4 == 0 and n_c // 2 >= 8 and L / (n_c // 2) <= dx_max:
        n_c //= 2
        levels += 1
    return n_c, levels


def _hertz_wave(prob: WaveProblem, c: float, tol: float = SEED_TOL, start: str = "gauss") -> np.ndarray:
    """The nu = 0 solitary wave of speed c on the grid of ``prob``, Pego-English to ``tol`` from
    1.5 c^4 exp(-xi^2/4) (``start="gauss"``) or from the closer sech^4 profile (``"sech4"``,
    :data:`SEED_HERTZ_WIDTH`)."""
    p = {"nu": 0.0, "c": c}
    x = prob.grid(p)
    if start == "sech4":
        u0 = (SEED_HERTZ_PEAK * c ** 4) / np.cosh(x / SEED_HERTZ_WIDTH) ** 4
    else:
        u0 = 1.5 * c ** 4 * np.exp(-x * x / 4.0)
    return pego_english(prob, u0, p, tol=tol, max_iter=2000).u


def solitary_seed(N: int, L: float, c: float, backend="pyfftw") -> np.ndarray:
    """The nu = 0 Hertz solitary wave of speed c on the half grid of N points on [0, L/2].

    Iterated to :data:`SEED_TOL` on the coarsest grid N/2^k (N/2^k even) with L/(N/2^k) <=
    :data:`SEED_DX`, then refined to N points by spectral interpolation
    (:func:`~nanoptera.waves.interp.refine`).

    Examples
    --------
    >>> u = solitary_seed(1024, 40.0, 1.0)  # iterated to SEED_TOL: near the peak 1.48736 of the wave
    >>> u.shape, round(float(u[0]), 3)
    ((513,), 1.487)
    """
    n_c, levels = coarse_grid(N, L)
    u = _hertz_wave(WaveProblem(n_c, L=L, backend=backend), c)
    for _ in range(levels):
        u = interp.refine(u, backend)
    return u


@dataclasses.dataclass(frozen=True)
class CoarseStart:
    """The start of the fine-grid Newton solve made by :func:`coarse_start`.

    ``u``: the coarse solution interpolated to the requested half grid (None if the coarse Newton
    solve did not converge); ``n_points``: the coarse grid; ``result``: the coarse Newton solve."""

    u: np.ndarray | None
    n_points: int
    result: NewtonResult

    @staticmethod
    def fine_options(options: NewtonOptions) -> NewtonOptions:
        """The Newton options of the solve on the requested grid from ``u``: GMRES to at most
        :data:`SEED_FINE_KRYLOV_RTOL` (the start is close: one tighter step instead of two)."""
        if options.krylov_rtol <= SEED_FINE_KRYLOV_RTOL:
            return options
        return dataclasses.replace(options, krylov_rtol=SEED_FINE_KRYLOV_RTOL)


def coarse_start(N: int, L: float, nu: float, c: float, k0: float, options: NewtonOptions,
                 backend="pyfftw") -> CoarseStart | None:
    """Newton at (nu, c) on the coarse grid of :func:`coarse_grid` (spacing at most
    :data:`SEED_COARSE_DX`) from the nu = 0 wave there (Pego-English to :data:`SEED_COARSE_TOL` from a
    sech^4 profile), to :data:`SEED_NEWTON_TOL` (or ``options.tol`` if larger), interpolated
    spectrally to N points.

    None where the coarse grid is less than :data:`SEED_MIN_LEVELS` halvings below N; ``u`` None
    where the coarse Newton solve does not converge (the caller then starts from the nu = 0 wave
    on the requested grid, :func:`solitary_seed`).

    Examples
    --------
    >>> s = coarse_start(4096, 40.0, 0.05, 1.0, 4.58, NewtonOptions())
    >>> s.n_points, s.u.shape, s.result.converged
    (256, (2049,), True)
    """
    n_c, levels = coarse_grid(N, L, k0, SEED_COARSE_DX)
    if levels < SEED_MIN_LEVELS:
        return None
    prob = WaveProblem(n_c, L=L, backend=backend)
    opts = dataclasses.replace(options, tol=max(options.tol, SEED_NEWTON_TOL))
    res = newton_krylov(prob, _hertz_wave(prob, c, SEED_COARSE_TOL, "sech4"), {"nu": nu, "c": c}, opts)
    return CoarseStart(interp.refine(res.u, backend, levels) if res.converged else None, n_c, res)
