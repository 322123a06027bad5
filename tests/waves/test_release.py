"""Release on the lattice: computed waves propagate as traveling waves on the lattice engine."""
import numpy as np
import pytest

from nanoptera.lattice import Chain, PrimaryPeaks, simulate
from nanoptera.lattice.diagnostics import hertz_ratio
from nanoptera.waves import solve_wave, verify
from nanoptera.waves.release import disturbance_speed, release_state, tail_period, window


def test_nu0_wave_is_the_lattice_solitary_wave():
    """The impulse on a plain Hertz chain settles on a solitary wave whose amplitude/speed^4,
    measured by the lattice engine (peaks and arrival times on the dense output), equals
    R(0)/c^4 of the nu = 0 wave (measured agreement 5e-13)."""
    chain = Chain(n_beads=260, n_plain=260, eps=0.0, nu=1.0)
    r = simulate(chain, 320.0, record=(PrimaryPeaks(max_peaks=1),), rtol=1e-12, atol=1e-15)
    contacts = np.arange(120, 240)
    ratio = hertz_ratio(r.records["primary_time"], r.records["primary_amplitude"], contacts)
    w = solve_wave(0.0, 1.0)
    assert abs(ratio - w.amplitude) / w.amplitude < 1e-7


def test_release_state_is_the_wave():
    """Strains and strain rates of the released state against the wave's own grid values:
    dx = 1/40, so the lattice sites are grid points (no interpolation in the reference), and
    dDelta/dt = -c R' with R' from numpy's FFT of the full periodic profile."""
    w = solve_wave(0.05, 1.0, L=80.0, n_points=3200)
    assert w.converged and w.dx == 0.025
    chain, st = release_state(w, 200, 80, W=40.0, front="truncate")
    strain = st.X[:-1] - st.X[1:]
    rate = st.V[:-1] - st.V[1:]
    inner = st.x[:-1] - st.x[1:]
    j = np.arange(199)
    inside = np.abs(j - 80) <= 30
    at = (j[inside] - 80) * 40 + w.N // 2  # index of xi = j - 80 on the centred full grid
    k = 2 * np.pi * np.fft.rfftfreq(w.N, d=w.dx)
    dR = np.fft.irfft(1j * k * np.fft.rfft(np.fft.ifftshift(w.R)), w.N)
    dR = np.fft.fftshift(dR)
    assert np.max(np.abs(strain[inside] - w.R[at])) < 1e-13
    assert np.max(np.abs(inner[inside] - w.S[at])) < 1e-13
    assert np.max(np.abs(rate[inside] + w.c * dR[at])) < 1e-11
    assert strain[-1] == 0 and st.V[-1] == 0  # the chain ahead at rest
    assert chain.eps == 1.0 and chain.n_plain == 0
    assert window(np.array([0.0, 29.9, 40.0]), 40.0, 10.0).tolist() == [1.0, 1.0, 0.0]


@pytest.mark.parametrize("nu", [0.01, 0.05, 0.1])
def test_released_wave_keeps_speed_and_amplitude(nu):
    """Over 200 time units: speed to 1e-4 and core amplitude to 1e-3 (measured: nu=0.01 5e-13 / 4e-13,
    nu=0.05 3e-8 / 2e-8, nu=0.1 8e-7 / 5e-6; before the chain was lengthened ahead by
    disturbance_speed * t_end the nu = 0.1 drift was 6e-5: the defect from the chain's end)."""
    w = solve_wave(nu, 1.0)
    r = verify(w, t_end=200.0)
    assert r.simulation.success
    assert r.speed_error < 1e-4
    assert r.amplitude_drift < 1e-3
    assert r.passed
    if nu >= 0.05:
        assert r.tail_persistence == pytest.approx(1.0, abs=0.05)


def test_cutting_the_front_tail_makes_the_core_radiate():
    """Control experiment: the tail ahead is part of the wave (the tail oscillators have no group
    velocity); without it the nu = 0.1 core loses ~19% of its amplitude in 200 time units."""
    w = solve_wave(0.1, 1.0)
    r = verify(w, t_end=100.0, front="truncate")
    assert r.amplitude_drift > 1e-2 and not r.passed


def test_tail_period_and_disturbance_speed():
    """The released front tail repeats 2 pi/k_tail (the wave-train fit, not the biased sinusoid);
    the chain-end defect's speed bound is the Hertz sound speed at the tail's crest strain
    ((3/2) A^{1/2})^{1/2}, zero without a tail."""
    w = solve_wave(0.1, 1.0)
    assert w.kind == "nanopteron" and np.isfinite(w.tail_wavenumber)
    assert tail_period(w) == 2 * np.pi / w.tail_wavenumber
    assert disturbance_speed(w) == pytest.approx((1.5 * w.tail_amplitude ** 0.5) ** 0.5, rel=1e-15)
    s = solve_wave(0.0, 1.0)
    assert np.isnan(tail_period(s)) and disturbance_speed(s) == 0.0
