"""Two-hump waves: against one-hump waves, the residue formula, a second box and the lattice."""
import math

import numpy as np
import pytest

from nanoptera.waves import solve_wave, symbol
from nanoptera.waves.multihump import (hump_positions, solve_multihump, tail_coefficient, tail_zero)

NU = 0.10245          # the mass ratio of the paper's Fig. 16a
C_LATTICE = 2.19459   # speed of the pulse the impact distils there (kappa = 1 units)
#: the tail zero of the two-hump branch at NU (tail_zero, m = 12, xtol 1e-8)
C_STAR = 2.17835254


def test_two_humps_far_apart_are_two_one_hump_waves():
    """At the n = 1 anti-resonance (no tail) two humps 20 sites apart = two one-hump waves."""
    nu = symbol.nu_antiresonance(1, 1.0)
    one = solve_wave(nu, 1.0, L=100.0, dx=0.025)
    two = solve_multihump(nu, 1.0, cores=2, separation=20.0, L=100.0, dx=0.025)
    assert two.converged and two.n_humps == 2, two.message
    assert two.hump_positions[1] == pytest.approx(10.0, abs=1e-6)
    assert two.hump_amplitudes[1] == pytest.approx(one.amplitude, rel=1e-9)
    xi = two.wave.xi_half
    pair = one.R_at(xi - 10.0) + one.R_at(xi + 10.0)
    assert np.max(np.abs(two.wave.u - pair)) < 1e-8 * one.amplitude


def test_two_hump_wave_at_the_lattice_speed():
    """The even two-hump wave: both humps, its small tail, and the residue formula for that tail."""
    mh = solve_multihump(NU, C_LATTICE, wavelengths=12)
    assert mh.status == "converged" and mh.kind == "2-hump nanopteron", mh.message
    # the separation is the distance of the two maxima of the spectral interpolant, found here by a
    # second method: Newton on R'(xi) = 0 from the seeded places +-1, with R' and R'' of the interpolant
    w = mh.wave
    maxima = []
    for x in (-1.0, 1.0):
        for _ in range(30):
            x -= w.R_at(np.array([x]), 1)[0] / w.R_at(np.array([x]), 2)[0]
        assert abs(w.R_at(np.array([x]), 1)[0]) < 1e-10 * w.amplitude and w.R_at(np.array([x]), 2)[0] < 0
        maxima.append(x)
    assert abs(mh.separation - (maxima[1] - maxima[0])) < 1e-8
    assert 1.0 < mh.separation < 3.0  # two humps, not merged into one
    w = mh.wave
    assert w.real_space_residual < 1e-6
    # the box tail (phase 1/2: the principal value) against the residue prediction |T|
    assert abs(w.tail_amplitude / abs(mh.tail_coefficient) - 1) < 0.05
    assert w.tail_amplitude / w.amplitude < 2e-3   # the one-hump wave of this speed: 10-13 %
    # the hump data are the continuum maxima of the profile
    assert max(mh.hump_amplitudes) == pytest.approx(w.amplitude, rel=1e-10)


def test_seed_separation_does_not_matter():
    """The humps settle where the equations put them, whatever the seed's separation."""
    seps = [solve_multihump(NU, C_LATTICE, wavelengths=12, separation=d).separation for d in (1.6, 2.4)]
    assert abs(seps[0] - seps[1]) < 1e-8


def test_grid_convergence():
    """Amplitude against dx: the differences fall (algebraic, kinks of R_+^{3/2} in the tail)."""
    amps = [solve_multihump(NU, C_LATTICE, wavelengths=12, dx=dx).amplitude for dx in (0.08, 0.04, 0.02)]
    e1, e2 = abs(amps[0] - amps[2]), abs(amps[1] - amps[2])
    assert e2 < e1 / 2 and e2 < 1e-6 * amps[2]


def test_tail_zero_is_a_solitary_wave_in_another_box():
    """At c* the two-hump tail vanishes in a box other than the locating one (m = 20, phase 0.3)."""
    mh = solve_multihump(NU, C_STAR, wavelengths=20, box_phase=0.3)
    assert mh.converged, mh.message
    # neighbours 1 % away have tails ~1e-3 of the core; at c* (located to 1e-8 in c) < 1e-6
    assert mh.wave.tail_amplitude / mh.wave.amplitude < 1e-6
    near = solve_multihump(NU, 1.01 * C_STAR, wavelengths=20, box_phase=0.3)
    assert near.wave.tail_amplitude / near.wave.amplitude > 1e-3
    # the hypothesis F_hat(k0) ~ (1 + exp(i k0 d)) F_hat_1(k0): zero near k0 d = pi
    assert abs(symbol.k0(NU, C_STAR) * mh.separation / math.pi - 1) < 0.05


def test_tail_zero_located():
    """The root of T(c) to its tolerance: T changes sign across c* +- 10 xtol (xtol = 1e-8), and
    at c* it is below 1e-3 of |T| there (T is linear near its zero: |T'| ~ 3)."""
    z = tail_zero(NU, 2.1, 2.3)
    assert z.status == "converged", z.message
    lo, hi = (solve_multihump(NU, z.c + d, wavelengths=12, seed=z.wave.wave.u).tail_coefficient
              for d in (-1e-7, 1e-7))
    assert lo * hi < 0
    assert abs(z.wave.tail_coefficient) < 1e-3 * min(abs(lo), abs(hi))
    assert abs(z.c - C_STAR) < 1e-7   # the speed the other tests of c* solve at is this root


def test_hump_positions_of_a_one_hump_profile():
    w = solve_wave(0.0, 1.0, L=40.0)
    pos, amp = hump_positions(w.xi_half, w.u, w.L)
    assert pos == (0.0,) and amp[0] == pytest.approx(w.amplitude, rel=1e-12)


def test_tail_coefficient_sign_follows_the_box_tail():
    """The principal-value tail is -T sin(k0 |xi|): T's sign is the fitted tail's phase."""
    mh = solve_multihump(NU, C_LATTICE, wavelengths=12)
    w = mh.wave
    xi = w.xi_half
    far = (xi > 10) & (xi < 20)
    T = tail_coefficient(xi, w.u, NU, C_LATTICE)
    k = w.k0
    fit = np.linalg.lstsq(np.c_[np.sin(k * xi[far]), np.cos(k * xi[far])], w.u[far], rcond=None)[0]
    assert np.sign(fit[0]) == -np.sign(T)


def test_bad_input():
    with pytest.raises(ValueError, match="cores"):
        solve_multihump(NU, C_LATTICE, cores=0)
    with pytest.raises(ValueError, match="separation"):
        solve_multihump(NU, C_LATTICE, separation=-1.0)
    with pytest.raises(ValueError, match="nu"):
        solve_multihump(0.0, C_LATTICE)


def test_branch_in_c_changes_the_sign_of_its_tail():
    """Along c the two-hump tail coefficient changes sign between 2.1 and 2.2 (c* = 2.17835)."""
    from nanoptera.waves.multihump import trace_branch

    br = trace_branch(NU, [2.1, 2.15, 2.2])
    assert all(w.converged and w.n_humps == 2 for w in br)
    T = [w.tail_coefficient for w in br]
    assert T[0] < 0 < T[2] and T[1] < 0
    # Hertz-like scaling of the branch: amplitude / c^4 within 1 % along it
    r = [w.amplitude / w.wave.c ** 4 for w in br]
    assert max(r) / min(r) - 1 < 0.01


def test_solve_wave_with_two_cores_is_the_two_hump_wave():
    from nanoptera.waves import solve_wave as public

    w = public(NU, C_LATTICE, wavelengths=12, cores=2)
    mh = solve_multihump(NU, C_LATTICE, wavelengths=12)
    assert w.converged and len(w.humps) == 2 and w.summary()["n_humps"] == 2
    assert w.amplitude == pytest.approx(mh.amplitude, rel=1e-12)
    with pytest.raises(ValueError, match="cores"):
        public(NU, C_LATTICE, cores=0)
    with pytest.raises(ValueError, match="tail"):
        public(NU, C_LATTICE, tail="front")


def test_cli_two_cores_tail_behind(capsys):
    import json

    from nanoptera.cli import main

    rc = main(["wave", "--nu", str(NU), "--c", str(C_LATTICE), "--wavelengths", "12", "--cores", "2",
               "--tail", "behind", "--json"])
    d = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert rc == 0 and d["n_humps"] == 2
    assert d["one_sided_wake_amplitude_leading"] == pytest.approx(2 * abs(d["one_sided_tail_coefficient"]), rel=1e-12)
    assert d["one_sided_order"] == 1
    assert main(["wave", "--nu", "0.1", "--c", "1", "--cores", "0"]) == 2
