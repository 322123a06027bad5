"""The start of solve_wave: the coarse-grid Newton solve that seeds the requested grid, and
Wave.start, the route that reached the wave."""
import math

import numpy as np

from nanoptera.waves import NewtonOptions, WaveProblem, newton_krylov, solve_wave, symbol
from nanoptera.waves.pego_english import pego_english
from nanoptera.waves.seed import (SEED_COARSE_TOL, SEED_HERTZ_PEAK, SEED_HERTZ_WIDTH, SEED_MIN_LEVELS, CoarseStart,
                                  _hertz_wave, coarse_grid, coarse_start, solitary_seed)
from nanoptera.waves.wave import STARTS

NU, C = 0.05, 1.0
K0 = symbol.k0(NU, C)
L = 2 * math.pi * 40.5 / K0
P = {"nu": NU, "c": C}


def test_coarse_grid_keeps_the_tail_resolved():
    """The coarsest N/2^k with dx <= the given spacing and >= 8 points per tail wavelength, L = 120:
    k0 = 4.58 (wavelength 1.37), dx <= 0.2: dx = 0.117 (0.234 > 0.2); k0 = 20 (wavelength 0.31):
    dx = 0.029 is 10.7 points, 0.059 would be 5.4; no tail, dx <= 0.1: 0.059 (0.117 > 0.1)."""
    assert coarse_grid(16384, 120.0, 4.58, 0.2) == (1024, 4)
    assert coarse_grid(4096, 120.0, 20.0, 0.2) == (4096, 0)
    assert coarse_grid(4096, 120.0) == (2048, 1)
    assert coarse_start(1024, 80.0, 0.0, 1.0, math.inf, NewtonOptions()) is None   # dx = 0.078: 1 < SEED_MIN_LEVELS


def test_sech4_start_is_close_to_the_hertz_wave():
    """The sech^4 start of the coarse nu = 0 iteration against the nu = 0 wave iterated to 1e-12 from
    the Gaussian start: within 0.05 c^4 (measured 0.04; the Gaussian start is 0.69 c^4 away), at
    c = 1 and c = 2 (the wave of speed c is c^4 times that of c = 1), and the iteration to
    SEED_COARSE_TOL from it ends within 0.03 c^4 of the wave (measured 0.015)."""
    for c, n in ((1.0, 1024), (2.0, 512)):
        prob, p = WaveProblem(n, L=120.0), {"nu": 0.0, "c": c}
        x = prob.grid(p)
        wave = pego_english(prob, 1.5 * c ** 4 * np.exp(-x * x / 4), p, tol=1e-12).u
        start = SEED_HERTZ_PEAK * c ** 4 / np.cosh(x / SEED_HERTZ_WIDTH) ** 4
        assert np.max(np.abs(start - wave)) < 0.05 * c ** 4
        assert np.max(np.abs(_hertz_wave(prob, c, SEED_COARSE_TOL, "sech4") - wave)) < 0.03 * c ** 4


def test_coarse_start_reaches_the_same_wave_in_fewer_fine_steps():
    """Newton from the interpolated coarse solution and Newton from the nu = 0 wave on the fine
    grid (the solve without a coarse stage) reach the same wave; the coarse start is within the
    coarse grid's discretization error of it (measured 2e-8 relative), so the fine grid takes 1
    Newton step (GMRES to SEED_FINE_KRYLOV_RTOL) instead of 4 (work counts, so that a slower start
    shows)."""
    N = 2 ** 13
    prob = WaveProblem(N, L=L)
    cs = coarse_start(N, L, NU, C, K0, NewtonOptions(tol=1e-12))
    assert cs.result.converged and cs.n_points * 2 ** SEED_MIN_LEVELS <= N
    ref = newton_krylov(prob, solitary_seed(N, L, C), P, NewtonOptions(tol=1e-12))
    new = newton_krylov(prob, cs.u, P, CoarseStart.fine_options(NewtonOptions(tol=1e-12)))
    assert ref.converged and new.converged
    scale = float(np.max(ref.u))
    assert np.max(np.abs(new.u - ref.u)) / scale < 1e-3 * np.max(np.abs(solitary_seed(N, L, C) - ref.u)) / scale
    assert np.max(np.abs(new.u - ref.u)) / scale < 1e-10        # both solve G = 0 to 1e-12: 100 tol
    assert np.max(np.abs(cs.u - ref.u)) / scale < 1e-6
    assert new.n_newton == 1 < ref.n_newton
    w = solve_wave(NU, C, L=L, n_points=N)
    assert w.converged and w.start == "seed" and "coarse grid" in w.path[0]
    assert np.max(np.abs(w.u - new.u)) / scale < 1e-12              # that very solve


def test_a_failed_coarse_solve_falls_back_to_the_seed_on_the_grid():
    """nu = 0.2, c = 1, L = 120, dx = 0.01: Newton fails from the coarse seed as from the fine one;
    the solve goes on from the nu = 0 wave on the requested grid and reaches the wave by the
    box-phase homotopy, as without a coarse stage."""
    w = solve_wave(0.2, 1.0, L=120.0, dx=0.01, warn=False)
    assert w.converged and w.start == "half_phase"
    assert "coarse grid" in w.path[0] and w.path[1] == "seed: nu=0 solitary wave (Pego-English)"


def test_start_names_the_route():
    """Wave.start is one of STARTS, in summary(); a given seed is "given", the refined default grid
    keeps the start of its first grid; the tail-referenced box names its start."""
    w = solve_wave(NU, C, L=L, n_points=2 ** 12)
    again = solve_wave(NU, C, L=L, n_points=2 ** 12, seed=w.u)
    assert (w.start, again.start) == ("seed", "given") and again.n_newton_total <= 1
    assert w.summary()["start"] == "seed" and set(STARTS) >= {"seed", "given", "tail_adapted", "k0_box"}
    t = solve_wave(0.1, 1.0, wavelengths=40, box_phase=0.3, phase_reference="tail")
    assert t.converged and t.start == "k0_box"
