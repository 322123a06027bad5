"""Sweeps of the real lattice: equal to single runs, through a real Dask cluster, resumable."""
import json
import os
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest

from nanoptera.sweeps import Grid, RunSettings, load, run_sweep
from nanoptera.sweeps.attenuation import map_settings

SETTINGS = map_settings()                      # the attenuation map's settings (N=125, V0=1)
GRID = Grid([0.05, 0.5], [0.05, 0.9])          # includes both of the paper's efficient regions


@pytest.fixture(scope="module")
def embedded():
    """The 2 x 2 sweep on the embedded default (LocalCluster of processes)."""
    r = run_sweep(GRID, "v_last_max", SETTINGS, n_workers=2, chunk_size=1)
    assert r.success, r.message
    return r


def test_sweep_equals_single_runs_of_simulate(embedded):
    from nanoptera.lattice import Chain, InitialState, LastBeadMaxVelocity, LastBeadSettled, simulate

    for i, e in enumerate(GRID.eps):
        for j, n in enumerate(GRID.nu):
            chain = Chain(n_beads=125, n_plain=40, eps=e, nu=n)
            res = simulate(chain, SETTINGS.t_max, initial=InitialState.impulse(chain, 1.0),
                           record=(LastBeadMaxVelocity(),), stop=LastBeadSettled(), method="dop853",
                           rtol=SETTINGS.rtol, atol=SETTINGS.atol)
            assert res.status == "stopped_by_event"
            assert embedded.values[i, j] == res.records["v_last_max"]   # exactly
            assert embedded.n_rhs[i, j] == res.n_rhs


def test_sweep_equals_simulate_cli(embedded):
    """Each point of the sweep equals `nanoptera simulate` at the same method and tolerances."""
    for i, j in [(0, 1), (1, 0)]:
        e, n = float(GRID.eps[i]), float(GRID.nu[j])
        out = subprocess.run(
            [sys.executable, "-m", "nanoptera", "simulate", "--n-beads", "125", "--n-plain", "40",
             "--eps", repr(e), "--nu", repr(n), "--v0", "1", "--method", "dop853",
             "--rtol", repr(SETTINGS.rtol), "--atol", repr(SETTINGS.atol),
             "--t-end", repr(SETTINGS.t_max), "--stop-settled", "--json"],
            capture_output=True, text=True, timeout=120)
        assert out.returncode == 0, out.stderr
        rec = json.loads(out.stdout.strip().splitlines()[-1])
        assert rec["v_last_max"] == embedded.values[i, j]       # exactly


@pytest.mark.timeout(240)
def test_distributed_two_workers_bit_for_bit(embedded, dask_two_workers):
    r = run_sweep(GRID, "v_last_max", SETTINGS, scheduler=dask_two_workers, chunk_size=1)
    assert r.where == dask_two_workers and r.n_workers == 2 and r.success
    np.testing.assert_array_equal(r.values, embedded.values)     # bit for bit
    assert r.values.tobytes() == embedded.values.tobytes()
    np.testing.assert_array_equal(r.n_rhs, embedded.n_rhs)
    # the same cluster through a Client passed in Python (used, not closed by the sweep)
    from distributed import Client

    with Client(dask_two_workers, timeout="30s", set_as_default=False) as client:
        rc = run_sweep(GRID, "v_last_max", SETTINGS, client=client, chunk_size=2)
        assert rc.where == f"client {dask_two_workers}" and rc.n_workers == 2 and rc.n_chunks == 2
        assert rc.values.tobytes() == embedded.values.tobytes()
        assert client.status == "running"


def _done_count(path):
    try:
        with h5py.File(path, "r", locking=False) as f:
            return int(f["done"][()].sum())
    except (OSError, KeyError):
        return 0


@pytest.mark.timeout(300)
def test_killed_sweep_resumes_without_recomputing(tmp_path, killable):
    out = tmp_path / "killed.h5"
    settings = RunSettings(rtol=1e-9, atol=1e-11)           # ~60 ms a run: time to kill mid-way
    eps, nu = "0.02:0.5:5", "0.05:0.9:5"
    argv = [sys.executable, "-m", "nanoptera", "sweep", "--eps", eps, "--nu", nu, "--store", str(out),
            "--rtol", "1e-9", "--atol", "1e-11", "--n-workers", "2", "--chunk-size", "1", "--quiet"]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    p = killable(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 180
    while _done_count(out) < 3 and time.monotonic() < deadline and p.poll() is None:
        time.sleep(0.02)
    os.killpg(p.pid, 9)                                       # SIGKILL the sweep and its workers
    p.wait(timeout=30)
    before = load(out)
    k = int(before.done.sum())
    assert 3 <= k < 25, f"kill landed after {k} of 25 points; cannot test resume"
    print(f"SIGKILL after {k} of 25 points were stored")
    # resume through the CLI (embedded cluster), then compare with an uninterrupted sweep
    r = subprocess.run(argv + ["--resume", "--json"], env=env, capture_output=True, text=True,
                       timeout=240)
    assert r.returncode == 0, r.stderr
    rec = json.loads(r.stdout.strip().splitlines()[-1])
    assert rec["n_skipped"] == k and rec["n_computed"] == 25 - k   # only the missing points ran
    after = load(out)
    grid = Grid.from_ranges(eps, nu)
    ref = run_sweep(grid, "v_last_max", settings, scheduler="serial")
    assert after.done.all() and after.sessions == 2
    assert after.value.tobytes() == ref.values.tobytes()      # equals the uninterrupted sweep
    # no stored point computed twice: a point is stored once its done flag is written, so only a
    # point whose write the kill interrupted (counted, not yet flagged done) is computed again
    interrupted = (before.attempts > 0) & ~before.done
    assert interrupted.sum() <= 1                               # the writes are one at a time
    assert (after.attempts == 1 + interrupted).all()
    kept = before.done
    assert (after.session[kept] == 1).all() and (after.session[~kept] == 2).all()
    np.testing.assert_array_equal(after.computed_at[kept], before.computed_at[kept])
    np.testing.assert_array_equal(after.value[kept], before.value[kept])


def test_cli_json_flattens_nu_fastest(embedded, tmp_path):
    out = subprocess.run(
        [sys.executable, "-m", "nanoptera", "sweep", "--eps", "0.05,0.5", "--nu", "0.05,0.9",
         "--rtol", repr(SETTINGS.rtol), "--atol", repr(SETTINGS.atol), "--scheduler", "serial",
         "--store", str(tmp_path / "s.h5"), "--json", "--quiet"],
        capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    rec = json.loads(out.stdout.strip().splitlines()[-1])
    assert rec["eps"] == [0.05, 0.5] and rec["nu"] == [0.05, 0.9]
    assert rec["values"] == embedded.values.ravel().tolist()       # [(e0,n0), (e0,n1), (e1,n0), ...]
    assert load(tmp_path / "s.h5").value.tolist() == embedded.values.tolist()


def test_region2_observables_equal_the_reduced_models_comparison():
    """region2_length / decay_rate (event-stopped runs) against `reduced.compare_to_lattice`
    (a separate fixed-t_end run with its own peak bookkeeping) at the paper's Fig. 3 point."""
    from nanoptera.reduced import compare_to_lattice
    from nanoptera.sweeps import get_observable

    s = RunSettings(rtol=1e-10, atol=1e-12)
    length = get_observable("region2_length")(0.05, 0.128, s)
    rate = get_observable("decay_rate")(0.05, 0.128, s)
    assert length.status == "settled" and rate.status == "settled"
    cmp = compare_to_lattice(0.05, 0.128, reductions=(), rtol=1e-10, atol=1e-12)
    assert cmp.region2_ended and length.value == cmp.region2_length == 16   # contacts 41-56 (Fig. 3)
    k = np.arange(1, cmp.region2_length + 1)          # resonator contacts of Region 2
    slope = np.polyfit(k.astype(float), np.log(cmp.lattice_peak[k]), 1)[0]
    np.testing.assert_allclose(rate.value, -slope, rtol=1e-6)
    assert 0.01 < rate.value < 0.1                    # decay per contact, cf. Fig. 4 (0.70 -> 0.45 over 14)
