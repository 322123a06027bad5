"""Tails: the fits, box independence, canonical tail vs the residue prediction, anti-resonance."""

import math

import numpy as np
import pytest

from nanoptera.waves import canonical_tail, fit_tail, residue_prediction, solve_wave, symbol
from nanoptera.waves.tails import fit_wave_train


def test_fit_recovers_a_sinusoid():
    xi = np.linspace(0, 60, 3001)
    R = 0.01 * np.cos(3.31 * xi + 0.7) + 2e-4 + np.exp(-xi ** 2)
    tf = fit_tail(xi, R, k0=3.3)
    assert tf.amplitude == pytest.approx(0.01, rel=1e-8)
    assert tf.wavenumber == pytest.approx(3.31, rel=1e-8)
    assert tf.phase == pytest.approx(0.7, abs=1e-6)
    assert tf.offset == pytest.approx(2e-4, rel=1e-5)
    assert tf.quality < 1e-6


@pytest.mark.parametrize("wavenumber", ["fit", "fixed"])
def test_fit_tail_recovers_a_synthetic_tail(wavenumber):
    """A tail A cos(k xi + theta) + d of known amplitude, wavenumber, phase and offset on a window
    that holds a non-integer number of periods, beyond a core the window leaves out: both modes
    recover it to the accuracy of a backward-stable least-squares solve, O(cond(basis) eps
    max|R|) (measured < 1 such unit, asserted < 100; the fitted k to 1e-14 relative, the stop of
    its secant, and so A, theta, d to that times the window); "fixed" is handed the true k."""
    A, k, theta, d, L = 3e-3, 3.047, -1.1, 0.02, 70.0
    xi = np.linspace(0.0, L / 2, 1751)
    R = d + A * np.cos(k * xi + theta) + np.exp(-xi ** 2)
    tf = fit_tail(xi, R, 3.0 if wavenumber == "fit" else k, xi_far=8.0, wavenumber=wavenumber)
    x = xi[xi >= 8.0]
    unit = (np.linalg.cond(np.column_stack([np.ones_like(x), np.cos(k * x), np.sin(k * x)]))
            * np.finfo(float).eps * np.max(np.abs(R)))
    if wavenumber == "fit":
        assert abs(tf.wavenumber - k) < 1e-13 * k
        unit = max(unit, 1e-14 * k * x[-1] * A)     # the k error times the window, in R
    else:
        assert tf.wavenumber == k
    assert abs(tf.amplitude - A) / unit < 100 and abs(tf.offset - d) / unit < 100
    assert abs(tf.phase - theta) * A / unit < 100 and tf.rms / unit < 100
    # the signed tail of the box of length L: the coefficient of cos(k (xi - L/2))
    assert abs(tf.signed(L) - A * np.cos(k * L / 2 + theta)) / unit < 100


def test_fit_tail_wavenumber_is_checked():
    with pytest.raises(ValueError, match="wavenumber must be one of"):
        fit_tail(np.linspace(0, 10, 50), np.zeros(50), 3.0, wavenumber="free")


def test_box_fit_of_the_families_is_the_fixed_tail_fit():
    """nanoptera.families.fit_box_tail is fit_tail(wavenumber="fixed") as a tuple (its phase the
    opposite sign: R ~ d + A cos(k xi - phase))."""
    from nanoptera.families import fit_box_tail
    xi = np.linspace(0.0, 30.0, 601)
    R = 0.1 + 2e-3 * np.cos(3.0 * xi - 0.4)
    tf = fit_tail(xi, R, 3.0, xi_far=10.0, wavenumber="fixed")
    assert fit_box_tail(xi, R, 3.0, 10.0, L=30.0) == (tf.amplitude, -tf.phase, tf.offset, tf.signed(30.0))
    with pytest.raises(ValueError, match="xi_min"):
        fit_box_tail(xi, R, 3.0, 29.9)


def _train(xi, k):
    """A periodic, non-sinusoidal train (all harmonics, decaying like those of R_+^{3/2}) on a
    core that the window must leave out."""
    return 0.3 + 0.05 * (1 + 0.5 * np.cos(k * xi - 0.4)) ** 1.5 + np.exp(-xi ** 2)


@pytest.mark.parametrize("k", [3.01, 3.047])
def test_wave_train_fit_recovers_a_non_sinusoidal_train(k):
    """fit_wave_train recovers k of a known non-sinusoidal train over a window of a non-integer
    number of periods to 1e-9 (measured 5e-12, 2e-12); the single sinusoid of fit_tail, on the same
    window, is off by 5.8e-5 and 3.3e-7 (relative, it depends on where the window ends in the
    period), the bias the harmonics remove."""
    xi = np.linspace(0.0, 40.0, 2001)
    R = _train(xi, k)
    fit = fit_wave_train(xi, R, 3.0, xi_far=6.0)
    assert fit.converged and fit.harmonics == 8
    assert abs(fit.wavenumber - k) < 1e-9 * k
    assert abs(fit_tail(xi, R, 3.0, xi_far=6.0).wavenumber - k) > 1e-7 * k
    # a start close to the answer ("given") lands on the same k; one harmonic is the sinusoid's bias
    assert abs(fit_wave_train(xi, R, k + 1e-3, xi_far=6.0, start="given").wavenumber - k) < 1e-9 * k
    assert abs(fit_wave_train(xi, R, 3.0, xi_far=6.0, harmonics=1).wavenumber - k) > 1e-7 * k


def test_wave_train_fit_of_a_finite_train_and_its_gradient():
    """A train of exactly 3 harmonics is fitted to round-off (coefficients too); the gradient dk/dR
    (implicit function theorem) agrees with a central difference and vanishes off the window."""
    xi = np.linspace(0.0, 30.0, 1201)
    k = 2.71
    R = 0.1 + 0.02 * np.cos(k * xi) - 0.01 * np.sin(2 * k * xi) + 0.004 * np.cos(3 * k * xi)
    fit = fit_wave_train(xi, R, 2.7, xi_far=5.0, gradient=True)
    assert abs(fit.wavenumber - k) < 1e-12 * k and fit.rms < 1e-13
    assert fit.offset == pytest.approx(0.1, abs=1e-12)
    assert np.allclose(fit.cos[:3], [0.02, 0.0, 0.004], atol=1e-12)
    assert np.allclose(fit.sin[:3], [0.0, -0.01, 0.0], atol=1e-12)
    assert np.all(fit.gradient[xi < 5.0] == 0.0)
    rng = np.random.default_rng(5)
    v = rng.standard_normal(xi.size) * (xi >= 5.0)
    h = 1e-6
    fd = (fit_wave_train(xi, R + h * v, 2.7, xi_far=5.0).wavenumber
          - fit_wave_train(xi, R - h * v, 2.7, xi_far=5.0).wavenumber) / (2 * h)
    assert abs(fd - np.dot(fit.gradient, v)) < 1e-6 * abs(fd)


def test_wave_train_fit_bad_input_and_degenerate_window():
    xi = np.linspace(0.0, 30.0, 301)
    R = np.cos(2.0 * xi)
    with pytest.raises(ValueError, match="harmonics"):
        fit_wave_train(xi, R, 2.0, harmonics=0)
    with pytest.raises(ValueError, match="start"):
        fit_wave_train(xi, R, 2.0, start="k0")
    with pytest.raises(ValueError, match="max_steps"):
        fit_wave_train(xi, R, 2.0, max_steps=0)
    with pytest.raises(ValueError, match="same length"):
        fit_wave_train(xi, R[:-1], 2.0)
    for fit in (fit_wave_train(xi, R, 2.0, xi_far=29.5), fit_wave_train(xi, R, math.inf, gradient=True)):
        assert fit.status == "failed" and math.isnan(fit.wavenumber)
    assert np.all(np.isnan(fit.gradient))


@pytest.mark.parametrize("nu, phi", [(0.1, 0.5), (0.2, 0.75)])
def test_tail_box_is_the_family_tail_box(nu, phi):
    """solve_wave(phase_reference="tail") and the families' TailBoxProblem hold the same measured
    wavenumber (fit_wave_train), so they give the same box: Newton on the extended system (u, s)
    from the solve_wave wave stays there (1 step), L to 1e-9 (measured 1.0e-12 at nu = 0.1,
    6.3e-11 at nu = 0.2; with a single-sinusoid box 3.6e-7 and 2.9e-5). (nu = 0.2: the box
    (21, 0.5) has no such wave on this branch, the measured count folds before 21.5; (21, 0.75) does.)"""
    from continuation import NewtonOptions, newton
    from nanoptera.families import TailBoxProblem
    from nanoptera.families.tailbox import window_start

    N, m, c = 1024, 21, 1.0
    w = solve_wave(nu, c, wavelengths=m, box_phase=phi, phase_reference="tail", n_points=N, warn=False,
                   rs_tol=1e-3)   # dx ~ 0.05: the small grid is under-resolved at rs_tol 1e-4, not the point here
    assert w.converged and w.phase_reference == "tail", w.message
    assert w.L * w.tail_wavenumber / (2 * math.pi) == pytest.approx(m + phi, abs=1e-8)
    p = {"nu": nu, "c": c}
    prob = TailBoxProblem(N, m, box_phase=phi, window=window_start(w.L, N))
    assert abs(prob.measured_kappa(prob.join(w.u, w.L / prob.L0(p)), p) - 2 * math.pi * (m + phi)) < 1e-8
    r = newton(prob, prob.join(w.u, w.L / prob.L0(p)), p,
               NewtonOptions(tol=1e-12, max_iter=20, krylov_rtol=1e-13, krylov_maxiter=400, krylov_restart=80))
    assert r.converged
    u, s = prob.split(r.u)
    assert abs(prob.L_of(p, s) / w.L - 1) < 1e-9
    assert np.max(np.abs(u - w.u)) < 1e-8 * w.u[0]


def test_tail_wavenumber_near_k0():
    w = solve_wave(0.1, 1.0, wavelengths=40)
    assert w.kind == "nanopteron"
    assert abs(w.tail.wavenumber - w.k0) / w.k0 < 2e-3  # nonlinear shift of the tail (R_+ > 0 half the time)
    assert w.tail.quality < 1e-3


def test_box_independence_fixed_phase():
    """m vs 1.5 m wavelengths at fixed box phase: the tail amplitude changes (1.2e-4 at nu = 0.05,
    phi = 0.5; 2.0e-3 at nu = 0.05, phi = 0.3; 1.2e-2 at nu = 0.1, phi = 0.3) because the tail's
    wavenumber exceeds k0 (the nonlinear shift, R_+ > 0 half the time), so the tail phase seen
    at the box end (``tail_box_phase``) drifts with L. The prediction, independent of the k0 box:
    the tail-referenced wave at that phase, in the box of m wavelengths. It agrees to the box
    independence of the tail-referenced wave (asserted 3e-6 in the next test; measured here
    1e-7..9e-7 in the tail, 5e-11..2e-8 in the core)."""
    box_independence = 3e-6    # of the tail-referenced wave (test_box_independence_at_fixed_tail_phase)
    for nu, m, phi in ((0.05, 58, 0.5), (0.05, 58, 0.3), (0.1, 40, 0.3)):
        a = solve_wave(nu, 1.0, wavelengths=m, box_phase=phi)
        b = solve_wave(nu, 1.0, wavelengths=3 * m // 2, box_phase=phi)
        assert a.converged and b.converged
        pred = solve_wave(nu, 1.0, wavelengths=m, box_phase=b.tail_box_phase, phase_reference="tail")
        assert pred.converged
        assert abs(b.tail_amplitude / pred.tail_amplitude - 1) / box_independence < 1
        assert abs(b.amplitude / pred.amplitude - 1) / box_independence < 1
        # the k0 box's own dependence is far above that: the effect is real, not noise
        assert abs(a.tail_amplitude / b.tail_amplitude - 1) / box_independence > 30


def test_box_independence_at_fixed_tail_phase():
    """phase_reference="tail": the box holds m + phi wavelengths of the *measured* tail, so the
    tail has the same phase relative to the core in every box and its amplitude is box
    independent. Measured (m vs 1.5 m), with the wave-train k_tail (fit_wave_train): nu = 0.05,
    phi = 0.3: 3.2e-7 (with the single sinusoid: 2.3e-5; k0-referenced: 2.0e-3); nu = 0.1,
    phi = 0.3: 4.9e-7 (6.1e-7; 1.2e-2); nu = 0.1, phi = 0.7: 3.1e-6 (2.3e-5; 72%); nu = 0.2,
    phi = 0.3: 3.7e-5 (2.5e-5; 51%)."""
    for nu, m, phi, tol in ((0.05, 58, 0.3, 3e-6), (0.1, 40, 0.3, 3e-6), (0.1, 40, 0.7, 3e-5)):
        a = solve_wave(nu, 1.0, wavelengths=m, box_phase=phi, phase_reference="tail")
        b = solve_wave(nu, 1.0, wavelengths=3 * m // 2, box_phase=phi, phase_reference="tail")
        assert a.converged and b.converged and a.phase_reference == "tail"
        for w in (a, b):
            # the box holds m + phi fitted tail wavelengths, and even symmetry about xi = L/2 then
            # fixes the fitted tail phase to pi (1 - phi) mod pi (independent of the iteration)
            assert w.L * w.tail_wavenumber / (2 * np.pi) == pytest.approx(w.wavelengths + phi, abs=1e-8)
            assert w.tail_box_phase == pytest.approx(phi, abs=1e-8)
            dth = (w.tail_phase - np.pi * (1 - phi)) % np.pi
            assert min(dth, np.pi - dth) < 1e-4
        assert abs(a.tail_amplitude - b.tail_amplitude) / b.tail_amplitude < tol
        assert abs(a.amplitude - b.amplitude) / b.amplitude < 1e-6
    # control: the same boxes referred to k0 differ by 1.2e-2 at nu = 0.1, phi = 0.3
    a = solve_wave(0.1, 1.0, wavelengths=40, box_phase=0.3)
    b = solve_wave(0.1, 1.0, wavelengths=60, box_phase=0.3)
    assert abs(a.tail_amplitude - b.tail_amplitude) / b.tail_amplitude > 1e-3


def test_tail_reference_bad_input_and_nu0():
    with pytest.raises(ValueError, match="phase_reference"):
        solve_wave(0.1, 1.0, phase_reference="pole")
    with pytest.raises(ValueError, match="phase_reference"):
        solve_wave(0.1, 1.0, L=80.0, phase_reference="tail")
    with pytest.raises(ValueError, match="phase_reference"):
        solve_wave(0.1, 1.0, method="pego-english", phase_reference="tail")
    assert solve_wave(0.0, 1.0, phase_reference="tail").converged  # no tail: nothing to refer to


def test_canonical_tail_box_independent():
    """The canonical tail (minimum over phi) for m and 1.5 m: measured 1.3e-7 (nu=0.05), 4e-6 (nu=0.1)."""
    for nu, m in ((0.05, 58), (0.1, 40)):
        a = canonical_tail(nu, 1.0, wavelengths=m)
        b = canonical_tail(nu, 1.0, wavelengths=3 * m // 2)
        assert abs(a.amplitude - b.amplitude) / b.amplitude < 1e-5


def test_canonical_tail_minimizes_and_matches_residue():
    ct = canonical_tail(0.05, 1.0, wavelengths=40)
    assert ct.status == "converged" and ct.wave.converged
    # a minimum: neighbouring phases give larger tails
    for dphi in (-0.1, 0.1):
        w = solve_wave(0.05, 1.0, wavelengths=40, box_phase=ct.box_phase + dphi)
        assert w.tail_amplitude > ct.amplitude
    # leading-order residue prediction (principal value): ratio measured ~1.0017
    assert ct.ratio == pytest.approx(1.0, abs=0.01)
    assert ct.n_solves < 20


def test_residue_ratio_grows_with_tail():
    """Leading order gets worse as the tail grows: ratio 1.0017 at nu=0.05, 1.077 at nu=0.1."""
    w = solve_wave(0.1, 1.0, wavelengths=40, box_phase=0.36)
    pred = residue_prediction(w.xi_half, w.u, 0.1, 1.0)
    assert 1.02 < w.tail_amplitude / pred < 1.15


@pytest.mark.parametrize("n", [1, 2, 3])
def test_antiresonance_tail_vanishes(n):
    """k0 = 2 pi n: the tail vanishes. Neighbouring nu (+-10%, +25%) for comparison. At c = 1 the
    tails near n = 2 (left side) and n = 3 are below roundoff (predicted 1e-16 ... 1e-22), so
    there the test can only check that the tail is at roundoff and the residue vanishes."""
    nun = symbol.nu_antiresonance(n, 1.0)
    at = solve_wave(nun, 1.0, L=80.0)
    assert at.converged and at.kind == "solitary"
    assert at.tail_amplitude < 1e-15 * at.amplitude
    neighbours = [solve_wave(nun * f, 1.0, L=80.0) for f in (0.9, 1.1, 1.25)]
    biggest = max(w.tail_amplitude for w in neighbours)
    if n == 1:
        assert at.tail_amplitude < 1e-9 * biggest and biggest > 1e-7
    elif n == 2:
        assert at.tail_amplitude < 1e-4 * biggest and biggest > 1e-13
    pred_at = residue_prediction(at.xi_half, at.u, nun, 1.0)
    pred_nb = max(residue_prediction(w.xi_half, w.u, w.nu, 1.0) for w in neighbours)
    assert pred_at < 1e-20 * pred_nb
