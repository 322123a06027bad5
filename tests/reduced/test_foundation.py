"""The heavy-mass reduction (eqs. 24-26): the chain on an elastic foundation."""
import numpy as np
import pytest

from nanoptera.reduced import foundation_rhs, low_amplitude_scales, simulate_foundation


def test_low_amplitude_rescaling_removes_eps():
    # eq. (26): X = eps^2 xbar, tau = tbar / sqrt(eps)  =>  xbar'' + xbar = Hertz(xbar)
    rng = np.random.default_rng(1)
    xbar = np.cumsum(-np.abs(rng.normal(size=12)))  # compressed chain
    for eps in (0.01, 0.3, 2.0):
        L, T = low_amplitude_scales(eps)
        acc_X = foundation_rhs(L * xbar, eps)            # d^2X/dtau^2
        acc_bar = acc_X * T ** 2 / L                      # d^2 xbar / dtbar^2
        ref = foundation_rhs(xbar, 1.0)
        assert np.allclose(acc_bar, ref, rtol=1e-12, atol=1e-13)


def test_plain_chain_conserves_the_pulse():
    r = simulate_foundation(40, 39, 0.0, 40.0)
    assert r.status == 0
    pk = r.peaks[15:30]
    assert np.ptp(pk) / pk.mean() < 1e-4         # steady solitary wave
    assert pk.mean() == pytest.approx(0.7423, abs=2e-4)


def test_heavy_resonators_are_the_foundation():
    lat = pytest.importorskip("nanoptera.lattice")
    eps = 0.1
    f = simulate_foundation(50, 20, eps, 60.0)
    r = lat.simulate(lat.Chain(n_beads=50, n_plain=20, eps=eps, nu=1e7), 60.0,
                     record=(lat.PrimaryPeaks(),))
    pk = np.asarray(r.records["primary_amplitude"])
    sl = slice(19, 35)
    assert np.all(np.isfinite(f.peaks[sl]))
    assert np.max(np.abs(f.peaks[sl] / pk[sl] - 1)) < 2e-4


def test_bad_input():
    with pytest.raises(ValueError, match="n_plain"):
        simulate_foundation(10, 12, 0.1, 5.0)
    with pytest.raises(ValueError, match="eps"):
        low_amplitude_scales(0.0)
