"""solve_wave: exact cases, agreement of solvers, reach, classification, grid convergence, bad input."""
import dataclasses
import warnings

import numpy as np
import pytest

from nanoptera.waves import (Box, NearResonanceWarning, NewtonOptions, WaveProblem, newton_krylov, pego_english,
                             solve_wave, symbol)


def test_nu0_hertz_scaling_is_exact():
    """nu = 0: R(xi; c) = c^4 R(xi; 1) exactly (eq. (37) with M = (sin(k/2)/(c k/2))^2)."""
    ref = solve_wave(0.0, 1.0, L=40.0, dx=0.05)
    assert ref.converged and ref.kind == "solitary"
    for c in (0.5, 2.0, 3.0):
        w = solve_wave(0.0, c, L=40.0, dx=0.05)
        assert w.converged
        assert w.amplitude / c ** 4 == pytest.approx(ref.amplitude, rel=1e-12)
        assert np.max(np.abs(w.R / c ** 4 - ref.R)) < 1e-12


def test_nu0_default_grid_converged_to_1e8():
    a = solve_wave(0.0, 1.0).amplitude
    b = solve_wave(0.0, 1.0, dx=0.0125).amplitude
    assert abs(a - b) / b < 1e-8


def test_default_grid_amplitude_converged_nu_positive():
    """Defaults (box and grid): amplitude converged in the grid to 1e-8 relative, against an
    explicit dx = 0.025/8 in the same box. At nu = 0.2 (tail 4.8% of the core) dx = 0.025 alone
    is off by 2.8e-8, so the default refines (measured after refinement: 8.7e-10)."""
    ref = {}
    for nu in (0.05, 0.2, 0.3):
        w = solve_wave(nu, 1.0)
        ref[nu] = fine = solve_wave(nu, 1.0, dx=0.025 / 8)
        assert w.converged and fine.converged and fine.L == pytest.approx(w.L)
        assert abs(w.amplitude - fine.amplitude) / fine.amplitude < 1e-8
        assert (w.N > Box.make(nu, 1.0).N) == (nu == 0.2)   # refined: more points than the default box
    coarse = solve_wave(0.2, 1.0, dx=0.025)  # an explicit dx is never refined, and is not enough
    assert coarse.N == Box.make(0.2, 1.0, dx=0.025).N
    assert abs(coarse.amplitude - ref[0.2].amplitude) / ref[0.2].amplitude > 1e-8


def test_amplitude_is_continuum_maximum():
    w = solve_wave(0.05, 1.0)
    xi = np.linspace(-0.5, 0.5, 2001)
    dense = w.R_at(xi)
    assert w.amplitude >= dense.max() - 1e-14
    assert w.R_at(0.0, 1)[0] == pytest.approx(0.0, abs=1e-12)
    # even symmetry puts the maximum at xi = 0, a grid point: the located maximum is R(0)
    assert w.amplitude == pytest.approx(w.u[0], rel=1e-14)
    # and a grid shifted by half a cell (no point at the peak) would miss it: the interpolant is used
    assert w.amplitude - w.R_at(w.dx / 2)[0] > 1e-6


def test_pego_english_and_newton_agree():
    prob = WaveProblem(1620, wavelengths=58, box_phase=0.5)
    p = {"nu": 0.05, "c": 1.0}
    x = prob.grid(p)
    u0 = 1.5 * np.exp(-x ** 2 / 4)
    pe = pego_english(prob, u0, p, tol=1e-13, max_iter=5000)
    nk = newton_krylov(prob, pe.u * (1 + 1e-3 * np.cos(x)), p, NewtonOptions(tol=1e-13))
    assert pe.converged and nk.converged
    assert np.max(np.abs(pe.u - nk.u)) < 1e-11
    assert pe.factor == pytest.approx(1.0, abs=1e-10)
    w = solve_wave(0.05, 1.0, wavelengths=58, n_points=1620, method="pego-english", tol=1e-13)
    assert w.converged and abs(w.amplitude - nk.u[0]) < 1e-11


def test_plain_iteration_is_unstable_in_the_scaling_direction():
    prob = WaveProblem(800, L=40.0)
    p = {"nu": 0.0, "c": 1.0}
    exact = pego_english(prob, np.exp(-prob.grid(p) ** 2), p, tol=1e-13).u
    down = pego_english(prob, 0.999 * exact, p, tol=1e-13, stabilize=False, max_iter=3000)
    up = pego_english(prob, 1.001 * exact, p, tol=1e-13, stabilize=False, max_iter=3000)
    assert down.status == "collapsed"
    assert up.status == "diverged"
    stab = pego_english(prob, 1.001 * exact, p, tol=1e-13)
    assert stab.converged


def test_cold_start_reach_nu02_L120():
    """nu = 0.2, c = 1, L = 120, dx = 0.01: the seed iteration alone collapses; solve_wave gets there."""
    box_prob = WaveProblem(12000, L=120.0)
    p = {"nu": 0.2, "c": 1.0}
    x = box_prob.grid(p)
    seed = pego_english(WaveProblem(12000, L=120.0), np.exp(-x ** 2 / 4), {"nu": 0.0, "c": 1.0}, tol=1e-12).u
    pe = pego_english(box_prob, seed, p, tol=1e-12, max_iter=3000)
    w_pe = solve_wave(0.2, 1.0, L=120.0, dx=0.01, method="pego-english")
    # the fixed point reached is not the nanopteron: a small periodic wave (the core collapsed)
    assert pe.u[0] < 0.1 and w_pe.kind in ("periodic", "zero") and not w_pe.converged
    assert w_pe.status == "trivial"
    # Newton from that periodic wave (no homotopy) stays on it: classified, never "converged"
    w_nk = solve_wave(0.2, 1.0, L=120.0, dx=0.01, seed=w_pe.u, homotopy=False)
    assert w_nk.newton.converged and w_nk.kind == "periodic" and w_nk.status == "trivial"
    assert "periodic" in w_nk.message
    w = solve_wave(0.2, 1.0, L=120.0, dx=0.01)
    assert w.converged and w.kind == "nanopteron"
    assert w.residual < 1e-12
    assert w.real_space_residual < 1e-5  # measured 3.4e-6: eqs. (35)/(36) off the grid
    assert w.n_newton_total > w.newton.n_newton   # the homotopy stages did the work
    # the same wave by a second route: Newton continued in nu from 0.05 in the same box, no
    # homotopy; both are converged to tol = 1e-12, so they agree to a small multiple of it
    # (measured 0.8 tol in the amplitude)
    u = None
    for nu in (0.05, 0.1, 0.15, 0.2):
        route = solve_wave(nu, 1.0, L=120.0, dx=0.01, seed=u, homotopy=u is None)
        assert route.converged and route.kind == "nanopteron"
        u = route.u
    tol = 1e-12
    assert abs(w.amplitude / route.amplitude - 1) / tol < 1e3
    assert np.max(np.abs(w.u - route.u)) / (tol * np.max(w.u)) < 1e3


def test_warm_start_takes_few_newton_steps():
    w1 = solve_wave(0.05, 1.0, wavelengths=40)
    w2 = solve_wave(0.051, 1.0, wavelengths=40, seed=w1.u)
    assert w2.converged and w2.newton.n_newton <= 4


def test_zero_is_never_a_converged_wave():
    n = solve_wave(0.05, 1.0, wavelengths=40).u.size
    w = solve_wave(0.05, 1.0, wavelengths=40, seed=np.zeros(n), homotopy=False)
    # u = 0 solves eq. (37); the collapse hook refuses it, also when the start is the root
    assert w.kind == "zero" and not w.newton.converged
    assert not w.converged and w.status == "collapsed" and "zero" in w.message
    # with the homotopy the solver escapes the trivial solution
    w = solve_wave(0.05, 1.0, wavelengths=40, seed=np.zeros(n))
    assert w.converged and w.kind == "nanopteron"


def _eqn56_by_direct_sums(w, xi):
    """eqs. (35)/(36) at points xi from Wave.R_at/S_at (direct cosine sums, no FFT), relative to max F."""
    F = lambda r: np.maximum(r, 0.0) ** 1.5  # noqa: E731 - the Hertz force written out again
    r0, rp, rm = w.R_at(xi), w.R_at(xi + 1.0), w.R_at(xi - 1.0)
    e5 = w.c ** 2 * w.R_at(xi, 2) - (F(rp) + F(rm) - 2 * F(r0)) + (r0 - w.S_at(xi))
    e6 = w.nu * w.c ** 2 * w.S_at(xi, 2) + (w.S_at(xi) - r0)
    return max(np.max(np.abs(e5)), np.max(np.abs(e6))) / np.max(F(w.R))


def test_real_space_residual_is_independent():
    w = solve_wave(0.05, 1.0, wavelengths=40)
    assert w.real_space_residual < 1e-6
    # a second evaluation of eqs. (35)/(36) (direct sums at random off-grid points, F written out)
    xi = np.random.default_rng(5).uniform(-w.L / 2, w.L / 2, 400)
    direct = _eqn56_by_direct_sums(w, xi)  # measured 5.08e-8 vs 5.01e-8
    assert 0.5 * w.real_space_residual < direct < 2 * w.real_space_residual
    # the check can fail: the same profile claimed for a speed 1e-4 higher gives 2.8e-4
    wrong = dataclasses.replace(w, c=w.c * (1 + 1e-4))
    assert _eqn56_by_direct_sums(wrong, xi) > 1e-4
    # a converged spectral system on a coarse grid is caught (spectral residual 1e-12)
    coarse = solve_wave(0.2, 1.0, wavelengths=30, dx=0.2, rs_tol=1e-6)
    assert coarse.newton.converged and coarse.residual < 1e-12
    assert coarse.status == "under_resolved" and not coarse.converged
    direct = _eqn56_by_direct_sums(coarse, xi[np.abs(xi) < coarse.L / 2])  # measured 2.80e-4 vs 2.84e-4
    assert 0.5 * coarse.real_space_residual < direct < 2 * coarse.real_space_residual


def test_core_at_box_edge_is_recentred():
    """The periodic box has two centres, xi = 0 and L/2; Newton from a profile with its core at
    L/2 converges to the same wave shifted by L/2, which is reported centred (before: a
    "converged nanopteron" whose tail amplitude, 0.039, was the core seen by the tail fit)."""
    ref = solve_wave(0.05, 1.0, wavelengths=40)
    w = solve_wave(0.05, 1.0, wavelengths=40, seed=ref.u[::-1].copy(), homotopy=False)
    assert w.converged and w.kind == "nanopteron"
    assert np.max(np.abs(w.u - ref.u)) < 1e-12
    assert w.tail_amplitude == pytest.approx(ref.tail_amplitude, rel=1e-9)


def test_two_cores_are_periodic_not_a_nanopteron():
    """A core at 0 and one at L/2 (a periodic train of period L/2) solves the box problem; it is
    classified periodic (nu = 0: the far field holds a core; nu > 0: the tail fit fails), never
    a converged wave."""
    for nu in (0.0, 0.05):
        ref = solve_wave(nu, 1.0) if nu == 0 else solve_wave(nu, 1.0, wavelengths=40)
        w = solve_wave(nu, 1.0, L=ref.L, n_points=ref.N, seed=ref.u + ref.u[::-1], homotopy=False)
        assert w.newton.converged and w.residual < 1e-12
        assert w.kind == "periodic" and w.status == "trivial" and not w.converged


def test_spectral_convergence_at_antiresonance():
    """k0 = 2 pi: no tail, R > 0 up to roundoff, geometric convergence of the amplitude in N."""
    nu1 = symbol.nu_antiresonance(1, 1.0)
    amps = {N: solve_wave(nu1, 1.0, wavelengths=30, n_points=N, rs_tol=0.5).amplitude for N in (72, 90, 110, 140, 400)}
    err = [abs(amps[N] - amps[400]) for N in (72, 90, 110, 140)]
    assert err[-1] < 1e-13
    assert err[0] > 100 * max(err[2], 1e-16)


def test_observed_order_away_from_antiresonance():
    """nu = 0.1: the kinks of R_+^{3/2} at the tail's zero crossings limit the order (observed ~1.7)."""
    dxs, res = [], []
    for N in (400, 800, 1600, 3200):
        w = solve_wave(0.1, 1.0, wavelengths=20, n_points=N, rs_tol=0.5)
        dxs.append(w.dx)
        res.append(w.real_space_residual)
    order = np.polyfit(np.log(dxs), np.log(res), 1)[0]
    assert 1.0 < order < 2.6


@pytest.mark.parametrize("kw, name", [
    (dict(nu=-0.1, c=1.0), "nu"),
    (dict(nu=0.1, c=0.0), "c"),
    (dict(nu=0.1, c=-1.0), "c"),
    (dict(nu=float("nan"), c=1.0), "nu"),
    (dict(nu=0.1, c=float("inf")), "c"),
    (dict(nu=0.1, c=1.0, box_phase=1.0), "box_phase"),
    (dict(nu=0.1, c=1.0, wavelengths=3), "wavelengths"),
    (dict(nu=0.1, c=1.0, L=10.0), "L"),
    (dict(nu=0.01, c=1.0, dx=0.5), "dx"),
    (dict(nu=0.1, c=1.0, dx=1.5), "dx"),
    (dict(nu=0.0, c=1.0, wavelengths=10), "wavelengths"),
    (dict(nu=0.1, c=1.0, tol=0.0), "tol"),
])
def test_bad_input_names_parameter(kw, name):
    with pytest.raises(ValueError, match=name):
        solve_wave(**kw)


def test_near_resonant_box_warns():
    with pytest.warns(NearResonanceWarning):
        solve_wave(0.1, 1.0, wavelengths=30, box_phase=0.005, homotopy=False)
    with pytest.warns(NearResonanceWarning):
        solve_wave(0.1, 1.0, wavelengths=30, box_phase=0.99, homotopy=False)
    with warnings.catch_warnings():  # no warning for the midway box, nor at anti-resonance
        warnings.simplefilter("error", NearResonanceWarning)
        solve_wave(0.1, 1.0, wavelengths=30, box_phase=0.5)
        solve_wave(symbol.nu_antiresonance(1, 1.0), 1.0, wavelengths=30, box_phase=0.001)


def test_large_tail_reached_by_tail_adapted_homotopy():
    """nu = 0.3, c = 3 (tail 22% of the core, k_tail/k0 ~ 1.05): Newton and the phase-1/2 stage
    fail; the continuation in boxes referred to the measured tail wavenumber gets there."""
    w = solve_wave(0.3, 3.0)
    assert w.converged and w.kind == "nanopteron"
    assert w.start == "tail_adapted"
    assert w.tail_amplitude / w.amplitude > 0.1
    assert w.real_space_residual < 1e-4
