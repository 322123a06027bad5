"""Floquet multipliers against independent truths: the re-entry law of the Hertz wave, the
symplectic structure (det M = 1, mu <-> 1/conj(mu)), the neutral Jordan chain of translation
and speed, the integrators' orders, Arnoldi against the dense spectrum."""
import math

import numpy as np
import pytest

from nanoptera import solve_wave
from nanoptera.stability import RK4, RK8, FloquetOptions, Monodromy, WaveOnSites, floquet, wave_on_sites


@pytest.fixture(scope="module")
def hertz20():
    return wave_on_sites(0.0, 1.0, 20)


@pytest.fixture(scope="module")
def small_tail():
    return wave_on_sites(0.05, 1.0, 24)


def test_hertz_ring_reentry_and_open_chain(hertz20):
    # an independent prototype (dense monodromy, scipy DOP853, confirmed by a nonlinear ring run)
    # found |mu| = 1.1307 (N = 20) and 1.0820 (N = 40); the law N log|mu| ~ log(0.58 N)
    w, s = hertz20
    ring = floquet(s, "ring")
    assert abs(ring.max_multiplier - 1.1307) < 1e-4
    assert abs(20 * math.log(ring.max_multiplier) / math.log(0.58 * 20) - 1) < 0.01
    # the wave is stable once nothing re-enters: only the translation/speed Jordan pair is near
    # |mu| = 1, split by ~sqrt(integration error): measured 1e-5 (2x the default steps), 2.5e-6
    # (4x steps per period), 7e-7 (4x, and 4x per kink interval)
    op = floquet(s, "open", FloquetOptions(steps_per_period=32, min_steps=8))
    assert op.max_multiplier <= 1 + 1e-5
    assert op.max_multiplier >= 1 - 1e-5
    assert np.all(np.abs(op.multipliers[2:]) < 0.6)
    w40, s40 = wave_on_sites(0.0, 1.0, 40)
    assert abs(floquet(s40, "ring").max_multiplier - 1.0820) < 1e-4


def test_symplectic_structure_on_the_ring(small_tail):
    # the variational flow has trace-free generator and the shift is a permutation: det M = 1;
    # the linearization of a Hamiltonian lattice pairs mu with 1/conj(mu)
    # (the integrator preserves neither exactly: both errors fall at its order, 8)
    w, s = small_tail
    sp = floquet(s, "ring")
    fine = floquet(s, "ring", FloquetOptions().refined(2))
    assert abs(sp.checks["log_det"]) < 1e-4 and abs(fine.checks["log_det"]) < 1e-6  # measured 2.8e-5, 1.0e-7
    assert abs(sp.checks["log_det"] / fine.checks["log_det"]) > 2 ** 6
    assert sp.checks["pairing"] < 1e-6 and fine.checks["pairing"] < 1e-9  # measured 3.4e-8, 8.7e-11
    assert fine.checks["translation"] < 1e-7  # M y' = y' (measured 2.5e-9: the wave's own error)
    assert sp.n_neutral >= 2
    assert abs(sp.max_multiplier - fine.max_multiplier) < 1e-7


def test_speed_jordan_chain(hertz20):
    # d/dc of y(t + 1/c) = Shift y(t): (M - I) dy/dc = y'/c^2 on the ring
    w, s = hertz20
    c, h = 1.0, 1e-4
    yp = WaveOnSites.from_wave(solve_wave(0.0, c + h, L=20.0, dx=0.025)).state()
    ym = WaveOnSites.from_wave(solve_wave(0.0, c - h, L=20.0, dx=0.025)).state()
    dyc = (yp - ym) / (2 * h)
    M = Monodromy(s, "ring")
    lhs = M.apply(dyc) - dyc
    rhs = s.velocity() / c ** 2
    assert np.linalg.norm(lhs - rhs) / np.linalg.norm(rhs) < 1e-5  # central difference h^2 ~ 1e-8


@pytest.mark.parametrize("cls", [RK4, RK8])
def test_integrator_order(small_tail, cls):
    # errors of the monodromy against a 4x finer schedule: slope of log error vs log steps
    w, s = small_tail
    base = cls()
    ref = Monodromy(s, "ring", base.refined(8)).propagate(np.eye(4 * 24)[:, ::7])
    errs = []
    for f in (1, 2):
        m = base.refined(f) if f > 1 else base
        P = Monodromy(s, "ring", m).propagate(np.eye(4 * 24)[:, ::7])
        errs.append(np.max(np.abs(P - ref)))
    order = math.log2(errs[0] / errs[1])
    assert order > cls.order - 1.5, (errs, order)


def test_kinks_are_the_zeros_of_the_profile(small_tail):
    w, s = small_tail
    R0 = s.R_at(s.zeros)
    assert np.max(np.abs(R0)) < 1e-12 * s.amplitude
    kt = s.kink_times()
    assert np.all((kt >= 0) & (kt < 1 / s.c)) and kt.size == s.zeros.size


def test_arnoldi_equals_dense():
    w, s = wave_on_sites(0.0, 1.0, 24)
    dense = floquet(s, "ring", FloquetOptions(solver="dense"))
    arn = floquet(s, "ring", FloquetOptions(solver="arnoldi", n_leading=6))
    assert arn.solver == "arnoldi" and arn.status == "ok"
    assert np.allclose(np.sort(np.abs(arn.multipliers)), np.sort(np.abs(dense.multipliers[:6])), rtol=0, atol=1e-8)


def test_wave_on_sites_needs_an_integer_box():
    w = solve_wave(0.0, 1.0, L=20.5, dx=0.05)
    with pytest.raises(ValueError, match="L must be an integer"):
        WaveOnSites.from_wave(w)


def test_bad_options():
    with pytest.raises(ValueError, match="method must be one of"):
        FloquetOptions(method="euler")
    with pytest.raises(ValueError, match="neutral_radius"):
        FloquetOptions(neutral_radius=2.0)
    with pytest.raises(ValueError, match="geometry must be one of"):
        floquet(None, "torus")


@pytest.mark.parametrize("geometry", ["ring", "open"])
def test_windowed_dense_equals_full_columns(small_tail, geometry, monkeypatch):
    # dense() carries each unit column on a window of 2 WINDOW + 1 contacts; against carrying
    # every column on the whole chain (ring: windows wrapping round; open: windows at the ends)
    from nanoptera.stability import monodromy

    w, s = small_tail
    monkeypatch.setattr(monodromy, "WINDOW", 8)  # 17 of 24 contacts: windows wrap and clip
    m = Monodromy(s, geometry)
    full = m.shift_back(m.propagate(np.eye(m.dim)))
    assert np.max(np.abs(m.dense() - full)) < 1e-13 * np.max(np.abs(full))
    monkeypatch.setattr(monodromy, "WINDOW", 2)  # too narrow: the edge check carries them in full
    assert np.max(np.abs(m.dense() - full)) < 1e-13 * np.max(np.abs(full))
