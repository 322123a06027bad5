"""The diagnostics of solve_wave: computed once, by a fast method equal to the reference one."""
from __future__ import annotations

import math

import numpy as np
import pytest

from nanoptera.waves import fit_tail, solve_wave
from nanoptera.waves import tails as tails_module
from nanoptera.waves import wave as wave_module
from nanoptera.waves.box import far_field_start
from nanoptera.waves.tailbox import tail_wavenumber, window_start


def _misfit(x, y, k):
    A = np.column_stack([np.cos(k * x), np.sin(k * x), np.ones_like(x)])
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    r = y - A @ coef
    return float(r @ r)


def _scipy_wavenumber(xi, R, k0):
    """The wavenumber of the least-squares sinusoid by scipy.optimize.least_squares (bounded
    trust region, tolerances 1e-14), the second method."""
    from scipy.optimize import least_squares

    sel = xi >= far_field_start(2 * xi[-1])
    x, y = xi[sel], R[sel]
    dk = 2 * math.pi / (x[-1] - x[0])

    def res(kk):
        A = np.column_stack([np.cos(kk[0] * x), np.sin(kk[0] * x), np.ones_like(x)])
        return y - A @ np.linalg.lstsq(A, y, rcond=None)[0]

    sol = least_squares(res, [k0], bounds=([k0 - dk], [k0 + dk]), x_scale=[dk], xtol=1e-14, ftol=1e-14)
    return float(sol.x[0]), x, y


@pytest.fixture(scope="module")
def waves():
    return [solve_wave(0.1, 1.0, n_points=2048, wavelengths=20, warn=False),
            solve_wave(0.25, 1.0, n_points=2048, wavelengths=14, warn=False, rs_tol=1e-2)]


def test_sinusoid_fit_is_the_least_squares_minimum(waves):
    """fit_tail's secant on the variable-projection gradient finds the minimizer that scipy's
    least_squares finds: the misfit no larger (to 1e-10 relative) and the amplitude equal to
    1e-7 relative (measured: misfits within 1e-14, and 1.5e-9 lower at nu = 0.1 where scipy stops
    8e-10 short in k; amplitudes to 3e-10)."""
    xi = np.linspace(0.0, 60.0, 3001)
    train = 0.2 + 0.05 * (1 + 0.5 * np.cos(3.013 * xi - 0.4)) ** 1.5 + np.exp(-xi ** 2)
    noisy = train + 1e-5 * np.random.default_rng(1).standard_normal(xi.size)
    profiles = [(xi, noisy, 3.0)] + [(w.xi_half, w.u, w.k0) for w in waves]
    for x_all, R, k0 in profiles:
        tf = fit_tail(x_all, R, k0)
        k_ref, x, y = _scipy_wavenumber(x_all, R, k0)
        assert _misfit(x, y, tf.wavenumber) <= _misfit(x, y, k_ref) * (1 + 1e-10)
        A = np.column_stack([np.cos(k_ref * x), np.sin(k_ref * x), np.ones_like(x)])
        a, b, _ = np.linalg.lstsq(A, y, rcond=None)[0]
        assert abs(tf.amplitude - math.hypot(a, b)) < 1e-7 * tf.amplitude


def test_one_tail_fit_per_solve(monkeypatch):
    """A wave that Newton reaches from the seed is fitted once (classification and the Wave's
    tail are one fit); the wave-train wavenumber only when read."""
    calls = {"fit_tail": 0, "fit_wave_train": 0}
    fit, train = tails_module.fit_tail, tails_module.fit_wave_train

    def counting_fit(*a, **k):
        calls["fit_tail"] += 1
        return fit(*a, **k)

    def counting_train(*a, **k):
        calls["fit_wave_train"] += 1
        return train(*a, **k)

    monkeypatch.setattr(wave_module, "fit_tail", counting_fit)
    monkeypatch.setattr("nanoptera.waves.tailbox.fit_wave_train", counting_train)
    w = solve_wave(0.05, 1.0, n_points=2048, wavelengths=20, warn=False)
    assert w.converged and calls == {"fit_tail": 1, "fit_wave_train": 0}
    k = w.tail_wavenumber
    assert calls["fit_wave_train"] == 1 and w.tail_wavenumber == k and calls["fit_wave_train"] == 1   # cached
    with pytest.warns(DeprecationWarning, match="tail_wavenumber"):
        assert w.k_tail == k                       # the former name, deprecated


def test_lazy_tail_wavenumber_is_the_tail_box_measurement(waves):
    """Wave.tail_wavenumber, computed on first access, is the measurement of the tail-referenced box
    (the one implementation in nanoptera.waves.tailbox, also the families' TailBoxProblem's)
    made eagerly: the same number."""
    from nanoptera.families import TailBoxProblem

    for w in waves:
        j0 = window_start(w.L, w.N)
        eager = tail_wavenumber(w.u, j0, w.N, w.tail.wavenumber * w.L, warm=True) / w.L
        assert w.tail_wavenumber == eager
        prob = TailBoxProblem(w.N, w.wavelengths, box_phase=w.box_phase, window=j0)
        p = {"nu": w.nu, "c": w.c}
        kappa = prob.measured_kappa(prob.join(w.u, w.L / prob.L0(p)), p)
        # started at its target kappa rather than the sinusoid's: the same fit to its Newton tolerance
        assert abs(kappa / w.L - w.tail_wavenumber) < 1e-10 * w.tail_wavenumber


def _residual_by_direct_sums(R, S, nu, c, L, offsets=(0.5, 0.2360679775)):
    """eqs. (35)/(36) at the points j dx +- offset dx of the real-space residual, by direct
    cosine sums (interp.evaluate, no FFT), relative to max F(R)."""
    from nanoptera.waves import interp

    F = lambda r: np.maximum(r, 0.0) ** 1.5  # noqa: E731 - the Hertz force written out again
    YR, YS = interp.coefficients(R, "numpy"), interp.coefficients(S, "numpy")
    dx = L / (2 * (R.size - 1))
    j = np.arange(R.size) * dx
    xi = np.concatenate([np.concatenate([j + o * dx, j - o * dx]) for o in offsets])
    r0, rp, rm = (interp.evaluate(YR, L, xi + s) for s in (0.0, 1.0, -1.0))
    s0 = interp.evaluate(YS, L, xi)
    e5 = c * c * interp.evaluate(YR, L, xi, 2) - (F(rp) + F(rm) - 2 * F(r0)) + r0 - s0
    e6 = nu * c * c * interp.evaluate(YS, L, xi, 2) + s0 - r0
    return float(max(np.max(np.abs(e5)), np.max(np.abs(e6))) / np.max(F(R))), e5, e6


def test_real_space_residual_is_the_maximum_at_its_points():
    """interp.real_space_residual (inverse real FFTs; eq. (36) evaluated only where its coefficient
    bound exceeds eq. (35)'s maximum) is the maximum of eqs. (35)/(36) at j dx +- d by direct sums,
    to round-off (1e-11 of max F: sums of ~N terms of order 1), on every backend: for a wave
    (eq. (35) dominates) and with S perturbed by 1e-3 cos(k xi) at the box mode k nearest 3 k0,
    which eq. (36) sees as (1 - nu c^2 k^2) 1e-3, about 10 times what eq. (35) sees, so that
    eq. (36) dominates and must be evaluated."""
    from nanoptera.waves import WaveProblem, interp

    w = solve_wave(0.1, 1.0, n_points=512, wavelengths=20, warn=False, rs_tol=0.5)
    S = WaveProblem(w.N, L=w.L).S_of(w.u, {"nu": w.nu, "c": w.c})
    mode = round(3 * w.k0 * w.L / (2 * math.pi))
    bumped = S + 1e-3 * np.cos(2 * math.pi * mode * w.xi_half / w.L)
    for s, dominant in ((S, 5), (bumped, 6)):
        ref, e5, e6 = _residual_by_direct_sums(w.u, s, w.nu, w.c, w.L)
        assert (np.max(np.abs(e6)) > np.max(np.abs(e5))) == (dominant == 6)
        for backend in ("pyfftw", "scipy", "numpy"):
            got = interp.real_space_residual(w.u, s, w.nu, w.c, w.L, backend=backend)
            assert abs(got - ref) <= 1e-11


def test_uniform_grid_phases_are_the_exponential(waves):
    """On the half grid the sinusoid fit builds e^{ikx} from block products (tails._phases); they
    equal exp(i k x) to the rounding of k x itself (|k x| eps), and the fits at k agree to 1e-12."""
    for w in waves:
        sel = w.xi_half >= far_field_start(w.L)
        x, y = w.xi_half[sel], w.u[sel]
        grid = tails_module._uniform(x)
        assert grid is not None and tails_module._uniform(x * (1 + 1e-6 * np.sin(x))) is None
        z = tails_module._phases(x, w.k0, grid)
        assert np.max(np.abs(z - np.exp(1j * w.k0 * x))) < 8 * np.finfo(float).eps * w.k0 * x[-1]
        fast, direct = tails_module._projected(x, y, w.k0, grid), tails_module._projected(x, y, w.k0)
        assert np.allclose(fast[0], direct[0], rtol=1e-12, atol=0) and abs(fast[2] - direct[2]) <= 1e-12 * abs(direct[2])
