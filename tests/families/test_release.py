"""Release of stored family points, and of large-tail points re-converged on a finer grid."""
from __future__ import annotations

import math

import numpy as np
import pytest

from nanoptera.cli import main
from nanoptera.families.release import refined_wave, verify_family
from nanoptera.families.store import read_branch
from nanoptera.families.tailbox import TailBoxProblem


def _row_near(path, nu):
    st = read_branch(path)
    nus = st.records["nu"][st.solutions["point"]]
    return st, int(np.argmin(np.abs(nus - nu)))


def test_refined_large_tail_point_is_released(tail_nu_branch):
    """nu = 0.27 (tail 0.22 of the amplitude), N = 384: under-resolved as stored (real-space
    residual 3.8e-3 > 1e-4); re-converged on 16 N in the same tail box it passes the wave check
    and the release."""
    res, path = tail_nu_branch
    st, j = _row_near(path, 0.27)
    point = int(st.solutions["point"][j])
    assert st.records["tail_amplitude"][point] > 0.2 * st.records["amplitude"][point]
    plain = verify_family(path, points=[j], t_end=20.0)["points"][0]
    assert plain["wave_status"] == "under_resolved" and "release_passed" not in plain
    rs = {}
    for K in (2, 16):
        _, rec, wave, info = refined_wave(st, j, K)
        rs[K] = wave.real_space_residual
        assert info["n_points"] == 384 * K and info["newton_status"] == "converged"
        # the refined box still holds m + phi *measured* tail wavelengths (L re-converged)
        prob = TailBoxProblem(wave.N, int(rec["wavelengths"]), window=int(rec["tail_window"]) * K)
        p = {"nu": rec["nu"], "c": 1.0}
        kappa = prob.measured_kappa(prob.join(wave.u, wave.L / prob.L0(p)), p)
        assert abs(kappa / prob.kappa_target - 1) < 1e-8
        # the amplitude moves by the grid error of the stored point only
        assert abs(info["amplitude_change"]) < 2e-4 and abs(info["L_change"]) < 2e-4
    # real-space residual order >= 1.2 per halving of dx (the kinks of R_+^{3/2}: ~1.5 measured)
    assert rs[2] / rs[16] > 2 ** (3 * 1.2)
    out = verify_family(path, points=[j], refine=16, t_end=20.0)
    row = out["points"][0]
    assert out["refine"] == 16 and row["wave_status"] == "converged" and row["real_space_residual"] < 1e-4
    assert row["release_passed"] and row["release_speed_error"] < 1e-5
    assert row["refined"]["n_points"] == 6144


def test_refine_validated(tail_nu_branch, capsys):
    _, path = tail_nu_branch
    with pytest.raises(ValueError, match=r"refine must be one of \(1, 2, 4, 8, 16\)"):
        verify_family(path, refine=3)
    with pytest.raises(ValueError, match=r"points must be an integer in \[0, 50\]"):
        verify_family(path, points=[10 ** 6])
    assert main(["verify", str(path), "--refine", "5"]) == 2
    assert "refine must be one of" in capsys.readouterr().err


def test_cli_verify_refine_prints_the_fine_grid(tail_nu_branch, capsys):
    _, path = tail_nu_branch
    st = read_branch(path)
    n = len(st.solutions["point"])
    # every n-th: the first point (no tail) and the last (nu = 0.3, tail 0.31 of the amplitude)
    rc = main(["verify", str(path), "--every", str(n), "--refine", "2", "--t-end", "20"])
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 2 and rc == 1
    assert "[N = 768: residual" in out[0] and out[0].endswith("passed")
    assert "nu=0.3 [N = 768" in out[1] and "not released" in out[1] and "exceeds rs_tol" in out[1]


def test_large_tail_release_outruns_the_chain_end(tail_nu_branch):
    """nu = 0.212 (tail 0.092 of the core), re-converged on 8 N: on the chain verify used to build
    (the kept front tail ending W + 20 sites ahead of the core's final position) the tapered
    end of the tail sends a defect back through the tail (measured 0.58 sites per time unit,
    below the bound disturbance_speed = 0.83) that meets the core at t ~ 89 and the amplitude
    drifts (8e-3 at t = 100, measured). verify now lengthens the chain ahead by
    disturbance_speed * t_end: drift 7e-6, speed error 5e-7 at t = 100 (measured)."""
    from nanoptera.lattice import PrimaryPeaks, Snapshots, simulate
    from nanoptera.waves import verify
    from nanoptera.waves.release import disturbance_speed, release_state

    _, path = tail_nu_branch
    st, j = _row_near(path, 0.212)
    _, rec, wave, _ = refined_wave(st, j, 8)
    assert wave.converged and wave.tail_amplitude > 0.09 * wave.amplitude
    t_end, W = 100.0, min(wave.L / 2, 60.0)
    j0 = int(math.ceil(W)) + 5
    runs = {}
    for extra in (0, 120):  # the old layout, and 120 beads more ahead
        n = j0 + 100 + int(math.ceil(W)) + 20 + extra
        chain, state = release_state(wave, n, j0, W)
        runs[extra] = simulate(chain, t_end, initial=state, rtol=1e-11, atol=1e-14,
                               record=(PrimaryPeaks(max_peaks=1, threshold=0.5 * wave.amplitude),
                                       Snapshots(tuple(np.linspace(0, 60, 7)))))
    n_old = runs[0].records["snapshot_strain"].shape[1]
    pa = np.asarray(runs[0].records["primary_amplitude"])[j0 + 3:j0 + 97]
    assert np.max(np.abs(pa - wave.amplitude)) / wave.amplitude > 1e-3  # the old release drifted
    # the two chains differ only behind a front that left the end at t = 0 no faster than the bound
    S0, S1 = runs[0].records["snapshot_strain"], runs[120].records["snapshot_strain"][:, :n_old]
    for t, a, b in zip(runs[0].records["snapshot_t"][1:], S0[1:], S1[1:]):
        first = np.nonzero(np.abs(a - b) > 1e-6 * wave.amplitude)[0][0]
        assert n_old - 1 - first < disturbance_speed(wave) * t + 12  # 12: the taper T + 2
    r = verify(wave, t_end=t_end)
    assert r.passed and r.amplitude_drift < 1e-4 and r.speed_error < 1e-5
