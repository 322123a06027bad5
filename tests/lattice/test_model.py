"""Chain/InitialState/rescaling helpers and the bad-input contract."""
import math
import re

import numpy as np
import pytest

from nanoptera.lattice import (DOP853, BeadVelocities, Chain, InitialState, PrimaryPeaks,
                               StrainSamples, Verlet, rescale_impulse, simulate)


def test_chain_defaults_and_mask():
    c = Chain()
    assert (c.n_beads, c.n_plain, c.n_contacts) == (125, 40, 124)
    m = c.resonator_mask
    assert not m[:40].any() and m[40:].all()
    assert c.n_state == 2 * 125 + 2 * 85
    assert c.omega_tail == pytest.approx(math.sqrt(0.05 * (1 + 1 / 0.128)), rel=1e-15)
    c2 = Chain(n_beads=5, resonators=[0, 1, 0, 1, 1])
    assert c2.resonator_index.tolist() == [1, 3, 4] and c2.n_plain == 1


def test_initial_state_roundtrip():
    c = Chain(n_beads=6, n_plain=2)
    s = InitialState.impulse(c, 2.5)
    assert s.V[0] == 2.5 and not s.X.any()
    y = np.arange(c.n_state, dtype=float)
    back = InitialState.from_flat(c, y)
    assert np.all(np.isnan(back.x[:2])) and np.array_equal(back.to_flat(c), y)


@pytest.mark.parametrize("kw, word", [
    (dict(nu=0.0), "nu"), (dict(nu=-1), "nu"), (dict(eps=-0.1), "eps"),
    (dict(n_beads=1, n_plain=0), "n_beads"), (dict(n_plain=-1), "n_plain"),
    (dict(n_plain=126), "n_plain"), (dict(eps=math.nan), "eps"), (dict(nu=math.inf), "nu"),
    (dict(p=0.5), "p"), (dict(n_beads=4, resonators=[1, 0]), "resonators"),
])
def test_chain_bad_input(kw, word):
    with pytest.raises(ValueError, match=word):
        Chain(**kw)


@pytest.mark.parametrize("kw, word", [
    (dict(t_end=0.0), "t_end"), (dict(t_end=-1.0), "t_end"), (dict(t_end=math.nan), "t_end"),
    (dict(t_end=math.inf), "t_end"), (dict(rtol=0.0), "rtol"), (dict(rtol=1.0), "rtol"),
    (dict(atol=-1e-3), "atol"), (dict(atol=2.0), "atol"), (dict(rtol=math.nan), "rtol"),
    (dict(method="rk4"), "method"), (dict(method="verlet", rtol=1e-6), "rtol"),
    (dict(method="verlet", dt=0.0), "dt"), (dict(method="verlet", dt=math.inf), "dt"),
    (dict(v0=math.nan), "v0"),
])
def test_simulate_bad_input(kw, word):
    kw = dict(t_end=1.0) | kw
    with pytest.raises(ValueError, match=word):
        simulate(Chain(n_beads=4, n_plain=2), **kw)


def test_bad_initial_and_observers():
    c = Chain(n_beads=4, n_plain=2)
    bad = InitialState(np.array([0, 0, np.nan, 0.]), np.zeros(4), np.zeros(4), np.zeros(4))
    with pytest.raises(ValueError, match="initial.X"):
        simulate(c, 1.0, initial=bad)
    bad = InitialState(np.zeros(4), np.zeros(4), np.array([0, 0, np.inf, 0.]), np.zeros(4))
    with pytest.raises(ValueError, match="initial.x"):
        simulate(c, 1.0, initial=bad)
    # NaN inner entries of plain beads are ignored
    ok = InitialState(np.zeros(4), np.array([1, 0, 0, 0.]), np.array([np.nan, np.nan, 0, 0]),
                      np.zeros(4))
    assert simulate(c, 1.0, initial=ok).success
    with pytest.raises(ValueError, match="contacts"):
        simulate(c, 1.0, record=[StrainSamples([5], 0.1)])
    with pytest.raises(ValueError, match="beads"):
        simulate(c, 1.0, record=[BeadVelocities([-1], 0.1)])
    with pytest.raises(ValueError, match="every"):
        StrainSamples([0], every=0.0)
    with pytest.raises(ValueError, match="threshold"):
        PrimaryPeaks(threshold=math.nan)
    with pytest.raises(ValueError, match="dt"):
        Verlet(dt=-1.0)
    with pytest.raises(ValueError, match="rtol"):
        DOP853(rtol=1.5)


def test_rescale_impulse_values():
    e, ts, ls = rescale_impulse(0.05, 32.0)
    assert (e, ts, ls) == pytest.approx((0.05 / 4, 2.0, 1 / 16), rel=1e-14)
    with pytest.raises(ValueError, match="v0"):
        rescale_impulse(0.05, 0.0)
    with pytest.raises(ValueError, match="eps"):
        rescale_impulse(-1.0, 1.0)


def test_failures_return_status_and_time():
    c = Chain(n_beads=5, n_plain=2)
    huge = InitialState(np.array([1e200, 0, 0, 0, 0.]), np.zeros(5), np.zeros(5), np.zeros(5))
    r = simulate(c, 10.0, initial=huge, record=[])
    assert r.status == "step_underflow" and not r.success and "t = " in r.message and "underflow" in r.message
    r = simulate(c, 10.0, initial=huge, record=[], method="verlet")
    assert r.status == "non_finite" and "non-finite" in r.message and "t = " in r.message
    r = simulate(c, 10.0, record=[], method=DOP853(max_steps=3))
    assert r.status == "max_steps" and r.n_steps == 3 and 0 < r.t_final < 10


def _time_in_message(r):
    return float(re.search(r"at t = (\S+) \(t_end", r.message).group(1))


@pytest.mark.parametrize("p, v0, method", [
    (1.5, 1.0, Verlet(dt=2.0)),          # far beyond Verlet's stability limit: the state grows
    (200.0, 100.0, Verlet(dt=0.01)),     # overlap 2 after two steps: 2^200, then inf forces
    (200.0, 100.0, DOP853(dt=0.01)),     # the same without error control
])
def test_blow_up_ends_with_status_and_time(p, v0, method):
    """Runs built to blow up end with status "non_finite", a message naming the time reached, and the
    last finite state (at that time) as ``final_state``."""
    c = Chain(n_beads=20, n_plain=5, p=p)
    r = simulate(c, 1000.0, initial=InitialState.impulse(c, v0), record=[], method=method)
    assert r.status == "non_finite" and not r.success and "non-finite state" in r.message
    assert 0 <= r.t_final < 1000.0 and _time_in_message(r) == r.t_final
    assert np.all(np.isfinite(r.final_state.to_flat(c)))


def test_adaptive_survives_what_breaks_fixed_steps():
    """DOP853 with error control takes the p = 200 impact that overflows fixed steps."""
    c = Chain(n_beads=20, n_plain=5, p=200.0)
    r = simulate(c, 5.0, initial=InitialState.impulse(c, 100.0), record=[])
    assert r.status == "reached_t_end" and abs(r.momentum_final - 100.0) < 1e-9
    assert r.energy_relative_drift < 1e-9


def test_a_run_without_samples_compiles_no_sampling_code():
    """The drivers are compiled once per observer set: a run that records peaks only passes
    samples=None and never compiles the sampling kernel; one with samples records them (the same
    peaks either way)."""
    import subprocess
    import sys

    code = ("from nanoptera.lattice import Chain, simulate, PrimaryPeaks\n"
            "from nanoptera.lattice import _observe\n"
            "r = simulate(Chain(n_beads=12, n_plain=12), 8.0, record=[PrimaryPeaks()])\n"
            "print(r.success, len(_observe._take_samples.signatures))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True", "0"]
    chain = Chain(n_beads=12, n_plain=12)
    plain = simulate(chain, 8.0, record=[PrimaryPeaks()])
    sampled = simulate(chain, 8.0, record=[PrimaryPeaks(), BeadVelocities([11], every=1.0)])
    assert sampled.records["velocity"].shape == (9, 1)
    assert np.array_equal(plain.records["primary_amplitude"], sampled.records["primary_amplitude"],
                          equal_nan=True)


def test_initial_step_is_hairers_heuristic():
    """The DOP853 first step (computed outside the driver) against scipy's select_initial_step on
    the same state with the flat right-hand side kernel (a second force loop) as f: the same
    heuristic, with a norm summed in another order, so equal to 1e-12 relative; the derivative
    of the packed kernel equals the flat kernel's to round-off."""
    from scipy.integrate._ivp.common import select_initial_step

    from nanoptera.lattice import _kernels as k
    from nanoptera.lattice.simulation import _flat_derivative, initial_step

    for chain, v0 in ((Chain(n_beads=12, n_plain=4, eps=0.2, nu=0.3), 1.0), (Chain(n_beads=8, n_plain=8), 0.5),
                      (Chain(n_beads=10, n_plain=2, eps=0.05, nu=0.128, p=2.0), 2.0)):
        y = InitialState.impulse(chain, v0).to_flat(chain)
        N, M = chain.n_beads, chain.n_resonators

        def f(t, y, chain=chain, N=N, M=M):
            out = np.empty_like(y)
            k.rhs(y, out, np.empty(max(N - 1, 1)), N, M, chain.resonator_index, chain.eps,
                  1.0 / chain.nu if chain.nu > 0 else math.inf, chain.p, chain.p == 1.5)
            return out

        f0 = f(0.0, y)
        assert np.max(np.abs(_flat_derivative(y, chain) - f0)) <= 1e-14 * np.max(np.abs(f0))
        for rtol, atol, span in ((1e-12, 1e-14, 400.0), (1e-6, 1e-9, 0.5)):
            ref = select_initial_step(f, 0.0, y, span, np.inf, f0, 1, 7, rtol, atol)
            assert abs(initial_step(y, span, rtol, atol, chain) - ref) <= 1e-12 * ref
