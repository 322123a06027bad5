"""The lattice measurement of a pulse: against exact traveling waves and the lattice's own energy."""
import math

import numpy as np
import pytest

from nanoptera.emergent import energy_density, measure_pulse, measure_release, to_kappa1
from nanoptera.emergent.verdict import profile_difference
from nanoptera.lattice import Chain, InitialState
from nanoptera.waves.multihump import solve_multihump

NU = 0.10245
C_STAR = 2.17835254   # the two-hump wave without tail (tests/waves/test_multihump.py)


def test_energy_density_sums_to_the_lattice_energy():
    rng = np.random.default_rng(3)
    chain = Chain(n_beads=30, n_plain=10, eps=0.3, nu=0.2)
    X, V, x, v = (rng.normal(size=30) for _ in range(4))
    x[:10] = v[:10] = np.nan
    st = InitialState(X, V, x, v)
    e = energy_density(X, V, x, v, chain.eps, chain.nu)
    assert float(np.sum(e)) == pytest.approx(st.energy(chain), rel=1e-13)


def test_units():
    f = to_kappa1(0.25)
    assert f == {"speed": 2.0, "strain": 16.0, "frequency": 2.0, "energy": 1024.0}
    with pytest.raises(ValueError, match="eps"):
        to_kappa1(0.0)


def test_measured_solitary_wave_is_the_computed_one():
    """The two-hump wave at its tail zero, released: speed, humps, no decay, no wake (exact wave)."""
    w = solve_multihump(NU, C_STAR, wavelengths=20, box_phase=0.3)
    m = measure_release(w.wave, relax=40)
    assert m.status == "measured", m.message
    assert m.speed == pytest.approx(C_STAR, rel=1e-8)
    assert m.front_amplitude == pytest.approx(w.amplitude, rel=1e-7)
    assert m.back_amplitude == pytest.approx(w.amplitude, rel=1e-7)
    assert m.separation == pytest.approx(w.separation, abs=1e-4)
    assert abs(m.decay_energy) < 1e-9 and abs(m.decay_front) < 1e-9
    assert m.tail_behind < 1e-6 and m.tail_ahead < 1e-12
    d, s = profile_difference(m.xi, m.profile, w.wave.R_at)
    assert d < 1e-6 and abs(s) < 1e-3


def test_profile_difference_finds_the_shift():
    xi = np.linspace(-10, 10, 2001)
    d, s = profile_difference(xi, np.exp(-(xi - 0.3) ** 2), lambda x: np.exp(-x ** 2))
    assert d < 1e-8 and s == pytest.approx(0.3, abs=1e-6)


def test_bad_window():
    with pytest.raises(ValueError, match="window"):
        measure_pulse(0.105, NU, n_beads=100, window=(60, 90))
    with pytest.raises(ValueError, match="window"):
        measure_pulse(0.105, NU, window=(20, 40))


@pytest.mark.slow
def test_paper_pulse_and_lattice_energy_balance():
    """Fig. 16a's pulse; its energy loss per site equals the wake energy it leaves (conservation)."""
    m = measure_pulse(0.105, NU)
    # converged in the integrator's tolerance: DOP853's error scales with rtol, so a run 100x looser
    # differs from this one by ~100x this one's error; both within 1e-5 -> this one within ~1e-7
    loose = measure_pulse(0.105, NU, rtol=1e-9, atol=1e-12)
    assert abs(loose.speed / m.speed - 1) < 1e-5 and abs(loose.front_amplitude / m.front_amplitude - 1) < 1e-5
    assert m.back_amplitude > m.front_amplitude
    loss = m.decay_energy * m.energy
    assert loss / m.wake_energy == pytest.approx(1.0, abs=0.05)
    assert m.tail_behind_frequency == pytest.approx(math.sqrt(0.105 * (1 + 1 / NU)), rel=2e-3)
