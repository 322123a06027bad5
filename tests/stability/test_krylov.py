"""Blocked Krylov (orthogonal iteration with Rayleigh-Ritz on M^p, weighted norm) against the
dense spectrum of the same monodromy, and its statuses."""
import numpy as np
import pytest

from nanoptera.stability import FloquetOptions, Monodromy, floquet, wave_on_sites
from nanoptera.stability.krylov import leading_multipliers


@pytest.fixture(scope="module")
def hertz64():
    return wave_on_sites(0.0, 1.0, 64)[1]


@pytest.fixture(scope="module")
def core_mode():
    # nu = 0.2101, c = 1 in a box of 48 sites: an oscillatory pair |mu| = 1.0158 on the open chain
    return wave_on_sites(0.2101, 1.0, 48)[1]


def _nearest(z, spectrum):
    return np.min(np.abs(spectrum - z))


def test_open_chain_point_spectrum_equals_dense(core_mode):
    dense = floquet(core_mode, "open", FloquetOptions(solver="dense"))
    kry = floquet(core_mode, "open", FloquetOptions(solver="krylov"))
    assert kry.solver == "krylov" and kry.status == "ok", kry.message
    assert np.all(kry.converged) and np.all(kry.residuals <= 1e-10 * np.abs(kry.multipliers[:10]))
    # the growing pair: the same eigenvalue of the same operator, to round-off times its condition
    assert abs(kry.leading - dense.leading) < 1e-10
    assert abs(kry.growth_rate - dense.growth_rate) < 1e-10
    assert abs(kry.leading_core_fraction - dense.leading_core_fraction) < 1e-6
    # the residual of the dense eigenpair, recomputed by a product, is at round-off as well
    assert dense.residuals[0] < 1e-12


def test_hertz_open_chain_only_the_neutral_pair_outside_the_essential_disk(hertz64):
    # vacuum far field: the weighted transport lies in |mu| <= e^{-a}; outside it only the
    # translation/speed Jordan pair, split by ~sqrt(integration error) (~2e-5)
    opts = FloquetOptions(solver="krylov")
    kry = floquet(hertz64, "open", opts)
    assert kry.status == "ok", kry.message
    assert kry.essential_radius == pytest.approx(np.exp(-0.2))
    outside = kry.multipliers[np.abs(kry.multipliers) > kry.essential_radius]
    assert outside.size == 2 and np.all(np.abs(outside - 1) < 1e-4)
    M = Monodromy(hertz64, "open").dense()
    mu = np.linalg.eigvals(M)
    for z in outside:  # the same split pair in the dense spectrum (Jordan block: ~sqrt(1e-16) apart)
        assert _nearest(z, mu) < 1e-7
    assert "essential disk" in kry.message


def test_budget_exhausted_is_reported(hertz64):
    m = Monodromy(hertz64, "open")
    r = leading_multipliers(m, 4, block=8, periods=4, weight=0.2, tol=1e-10, max_products=40)
    assert r.status == "not_converged" and "converged within" in r.message
    assert r.n_products <= 40 and r.residuals.shape == (8,) and r.converged.shape == (8,)


def test_krylov_options():
    with pytest.raises(ValueError, match="weight"):
        FloquetOptions(weight=-1.0)
    with pytest.raises(ValueError, match="block"):
        FloquetOptions(block=5, n_leading=10)
    with pytest.raises(ValueError, match="periods"):
        FloquetOptions(periods=0)
    assert FloquetOptions().krylov_weight("open") == 0.2 and FloquetOptions().krylov_weight("ring") == 0.0


def test_verdict_when_the_ring_band_is_not_resolved(hertz64):
    # a ring's re-entry band does not converge by Krylov: the verdict comes from the open chain
    # (the Hertz wave: only the neutral pair outside the essential disk) and says why
    from nanoptera.stability import StabilityOptions, stability

    opts = StabilityOptions(floquet=FloquetOptions(solver="krylov", max_products=3300))
    r = stability(hertz64, None, options=opts)
    assert r.ring.status == "not_converged" and r.open.status == "ok"
    assert r.verdict == "stable" and r.status == "ok"
    assert "did not converge" in r.message and not r.ring.converged.any()


def test_tail_continuum_stalls_after_the_core_pair_converged():
    # nu = 0.2101 in a box of 72: the tail's weighted continuum (Ritz values ~0.65) does not
    # converge; the growing core pair does, and equals the dense eigenvalue of the same operator
    w, s = wave_on_sites(0.2101, 1.0, 72)
    kry = floquet(s, "open", FloquetOptions(solver="krylov"))
    dense = floquet(s, "open", FloquetOptions(solver="dense"))
    assert kry.status == "stalled" and "stopped falling" in kry.message
    assert kry.converged[:2].all() and not kry.converged.all()
    assert abs(kry.leading - dense.leading) < 1e-10 and abs(kry.leading) > 1.004
    assert np.isnan(kry.essential_radius)  # a tail, not a vacuum: the disk is not known
