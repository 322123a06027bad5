"""The stability chart over (nu, c): its points are single-wave stability results, it resumes
without recomputing, its input is checked, and its anti-resonance curves are the closed form."""
import dataclasses
import json
import math

import numpy as np
import pytest

from nanoptera.cli import main
from nanoptera.sweeps import (WAVE_AXES, WAVE_STABILITY, ChartSettings, Grid, StabilityChart, antiresonance_c,
                              load, run_sweep, stability_chart)

#: a small box and a coarse grid: each point costs 0.1-0.7 s (0.05-0.15 s without the tail's spectrum)
CHEAP = ChartSettings(sites=24, dx=0.05)
NO_TAIL = dataclasses.replace(CHEAP, tail=False)
NU, C = [0.05, 0.2], [0.8, 1.5]


@pytest.fixture(scope="module")
def small_chart(tmp_path_factory):
    p = tmp_path_factory.mktemp("chart") / "c.h5"
    chart, res = stability_chart(NU, C, settings=CHEAP, store=p, scheduler="serial")
    return p, chart, res


def test_each_point_is_the_single_wave_stability(small_chart):
    """Every stored field equals an independent stability_of call at that (nu, c): the sweep puts
    each result at its own point (nu outer, c inner) and stores it unchanged (the same arithmetic:
    bit for bit). The four points have four outcomes: reentry, core_unstable, tail_unstable, and
    a wave that does not converge in a box of 24 sites (a failed point with the solver's message)."""
    from nanoptera.stability import stability_of

    p, chart, res = small_chart
    assert res.status == "failed_runs" and res.n_computed == 4 and res.n_failed == 1
    stored = StabilityChart.from_store(p)
    for i, nu in enumerate(NU):
        for j, c in enumerate(C):
            r = stability_of(nu, c, CHEAP.sites, dx=CHEAP.dx)
            for ch in (chart, stored):
                assert ch.message[i, j] == r.message[:240] and ch.n_sites[i, j] == r.n_sites
                if r.status != "ok":
                    assert ch.status[i, j] == "wave_failed" and ch.verdict[i, j] == "" and ch.failed[i, j]
                    assert "did not converge" in ch.message[i, j] and math.isnan(ch.growth_rate[i, j])
                    continue
                assert ch.verdict[i, j] == r.verdict and ch.status[i, j] == "computed"
                assert ch.growth_rate[i, j] == r.growth_rate and ch.max_multiplier[i, j] == r.max_multiplier
                assert ch.tail_over_core[i, j] == r.tail_over_core
                assert ch.ring_growth[i, j] == r.ring.growth_rate and ch.open_growth[i, j] == r.open.growth_rate
    assert sorted(chart.verdict.ravel()) == ["", "core_unstable", "reentry", "tail_unstable"]
    assert chart.counts() == {"stable": 0, "reentry": 1, "core_unstable": 1, "tail_unstable": 1, "failed": 1,
                              "not_done": 0}


def test_the_store_is_a_dataset_on_nu_and_c(small_chart):
    xr = pytest.importorskip("xarray")
    p, chart, _ = small_chart
    with xr.open_dataset(p, engine="h5netcdf") as ds:
        assert ds["verdict"].dims == ("nu", "c")
        np.testing.assert_array_equal(ds["nu"].values, NU)
        np.testing.assert_array_equal(ds["c"].values, C)
        assert [v.decode() for v in ds["verdict"].values.ravel()] == list(chart.verdict.ravel())
        assert ds.attrs["observable"] == "growth_rate" and ds.attrs["axes"] == "nu c"
        np.testing.assert_array_equal(ds["growth_rate"].values, chart.growth_rate)


def test_open_dataset_gives_text_as_strings(small_chart):
    pytest.importorskip("xarray")
    from nanoptera.sweeps import open_dataset

    p, chart, _ = small_chart
    ds = open_dataset(p)
    assert ds["verdict"].dims == ("nu", "c") and ds["verdict"].values.tolist() == chart.verdict.tolist()
    assert ds["message"].values.tolist() == chart.message.tolist()
    assert ds["status"].values.tolist() == chart.status.tolist()


def test_resume_after_an_interruption_recomputes_nothing_stored(tmp_path, small_chart):
    calls = []

    def counted(nu, c, s):
        calls.append((nu, c))
        return WAVE_STABILITY.func(nu, c, s)

    obs = dataclasses.replace(WAVE_STABILITY, func=counted)
    grid = Grid(NU, C, axes=WAVE_AXES)
    p = tmp_path / "i.h5"

    def stop_after_two(n):
        if len(calls) == 2:
            raise KeyboardInterrupt

    r1 = run_sweep(grid, obs, NO_TAIL, store=p, scheduler="serial", chunk_size=1, progress=stop_after_two)
    assert r1.status == "interrupted" and load(p).done.sum() == 2
    first = list(calls)
    r2 = run_sweep(grid, obs, NO_TAIL, store=p, resume=True, scheduler="serial")
    assert r2.status == "failed_runs" and (r2.n_skipped, r2.n_computed) == (2, 2)
    assert len(calls) == 4 and not set(calls[2:]) & set(first)        # nothing stored was recomputed
    d = load(p)
    assert (d.attempts == 1).all() and sorted(np.unique(d.session)) == [1, 2]
    # the ring's growth does not depend on the tail's spectrum: the same numbers as the full chart
    np.testing.assert_array_equal(StabilityChart.from_store(p).growth_rate, small_chart[1].growth_rate)


def test_antiresonance_curves_are_where_the_tail_wavenumber_is_2_pi_n():
    """c_n(nu) against the waves' own symbol: k0(nu, c_n) = 2 pi n and nu_n(c_n) = nu."""
    from nanoptera.waves import symbol

    for n in (1, 2, 3):
        for nu in (0.02, 0.1, 0.3, 0.9):
            c = float(antiresonance_c(nu, n))
            assert abs(symbol.k0(nu, c) - 2 * math.pi * n) <= 1e-13 * 2 * math.pi * n
            assert abs(symbol.nu_antiresonance(n, c) - nu) <= 1e-12 * nu
    assert np.isinf(antiresonance_c(0.0, 1))


def test_the_chart_lists_only_the_curves_that_cross_it(small_chart):
    chart = small_chart[1]
    # c_1 = sqrt(1 + 1/nu)/2 pi runs from 0.73 (nu = 0.05) down: no curve reaches c >= 0.8
    assert chart.antiresonances() == []
    # nu in [0.01, 0.3], c in [0.3, 1.6]: c_n(0.01) = 1.60/n enters the range for n <= 5 (c_6 <= 0.27)
    wide = dataclasses.replace(chart, nu=np.array([0.01, 0.3]), c=np.array([0.3, 1.6]))
    curves = wide.antiresonances()
    assert [a["n"] for a in curves] == [1, 2, 3, 4, 5]
    for a in curves:
        np.testing.assert_allclose(a["c"], np.sqrt(1 + 1 / a["nu"]) / (2 * math.pi * a["n"]), rtol=1e-15)


@pytest.mark.parametrize("argv, option, fragment", [
    (["--nu=-0.1:0.3:4", "--c", "1"], "--nu", "[0, 100]"),
    (["--nu", "0.1,0.05", "--c", "1"], "--nu", "strictly increasing"),
    (["--nu", "0.1", "--c", "0:1.6:4"], "--c", "(0, 10]"),
    (["--nu", "0.1", "--c", "1.6:0.8:4"], "--c", "stop must be greater than start"),
    (["--nu", "0.1", "--c", "1", "--sites", "3"], "--sites", "[8, 2000]"),
    (["--nu", "0.1", "--c", "1", "--geometry", "torus"], "--geometry", "ring"),
    (["--nu", "0.1", "--c", "1", "--resume"], "--resume", "--store"),
    (["--nu", "0.1", "--c", "1", "--store", "chart.txt"], "--store", "HDF5"),
    (["--nu", "0.1", "--c", "1", "--plot", "chart.pdf"], "--plot", ".png"),
    (["--nu", "0.1", "--c", "1", "--scheduler", "not an address"], "--scheduler", "tcp://"),
])
def test_cli_rejects_bad_input_in_one_line(argv, option, fragment, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    rc = main(["stability-chart", *argv, "--quiet"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1
    assert option in err and fragment in err


def test_the_sweep_command_points_to_the_chart(capsys):
    rc = main(["sweep", "--eps", "0.1", "--nu", "0.1", "--observable", "growth_rate", "--quiet"])
    assert rc == 2 and "stability-chart" in capsys.readouterr().err


def test_cli_json_and_plot(tmp_path, capsys):
    out, png = tmp_path / "c.h5", tmp_path / "c.png"
    rc = main(["stability-chart", "--nu", "0.05", "--c", "0.8,1.5", "--sites", "24", "--dx", "0.05", "--no-tail",
               "--store", str(out), "--plot", str(png), "--scheduler", "serial", "--json", "--quiet"])
    assert rc == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["status"] == "complete" and rep["nu"] == [0.05] and rep["c"] == [0.8, 1.5]
    assert np.shape(rep["verdict"]) == (1, 2) and rep["settings"]["sites"] == 24
    assert png.stat().st_size > 10_000
    # resumed: nothing computed, the same chart
    rc = main(["stability-chart", "--nu", "0.05", "--c", "0.8,1.5", "--sites", "24", "--dx", "0.05", "--no-tail",
               "--store", str(out), "--resume", "--scheduler", "serial", "--json", "--quiet"])
    again = json.loads(capsys.readouterr().out)
    assert rc == 0 and again["n_computed"] == 0 and again["verdict"] == rep["verdict"]
    # other settings: refused
    rc = main(["stability-chart", "--nu", "0.05", "--c", "0.8,1.5", "--sites", "26", "--dx", "0.05", "--no-tail",
               "--store", str(out), "--resume", "--scheduler", "serial", "--quiet"])
    assert rc == 2 and "sites" in capsys.readouterr().err


def test_the_check_box_is_the_single_wave_stability_in_that_box():
    """check_L_target: each point again in a box chosen near it, stored beside the chart's own."""
    from nanoptera.stability import stability_of

    s = dataclasses.replace(NO_TAIL, check_L_target=20.0)
    chart, _ = stability_chart([0.05], C, settings=s, scheduler="serial")
    for j, c in enumerate(C):
        r = stability_of(0.05, c, None, L_target=20.0, dx=s.dx, options=s.options())
        assert chart.check_n_sites[0, j] == r.n_sites != chart.n_sites[0, j]
        assert chart.check_verdict[0, j] == r.verdict and chart.check_growth[0, j] == r.growth_rate
    np.testing.assert_array_equal(chart.box_dependent, chart.verdict != chart.check_verdict)
    assert chart.counts()["box_dependent"] == int(chart.box_dependent.sum())


def test_chart_settings_round_trip_through_attributes():
    for s in (ChartSettings(), CHEAP, ChartSettings(geometry="open", method="rk4", tail=False, growth_tol=0.01),
              ChartSettings(check_L_target=64.0)):
        assert ChartSettings.from_attrs(s.as_attrs()) == s
    with pytest.raises(ValueError, match="dx"):
        ChartSettings(dx=0.0)


def _fields_of(chart):
    return {k: getattr(chart, k) for k in ("verdict", "growth_rate", "max_multiplier", "tail_over_core",
                                           "ring_growth", "open_growth", "n_sites", "status", "message")}


@pytest.mark.slow
@pytest.mark.timeout(240)
def test_a_chart_on_two_dask_workers_equals_the_serial_one(small_chart, dask_two_workers):
    """The observable, its settings and its text fields travel to remote workers and back unchanged."""
    _, serial, _ = small_chart
    chart, res = stability_chart(NU, C, settings=CHEAP, scheduler=dask_two_workers, chunk_size=1)
    assert res.where == dask_two_workers and res.n_workers == 2 and res.n_computed == 4
    for name, a in _fields_of(chart).items():
        b = _fields_of(serial)[name]
        assert a.tolist() == b.tolist() or (a.dtype.kind == "f" and np.array_equal(a, b, equal_nan=True)), name


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_a_killed_chart_resumes_without_recomputing(tmp_path, killable):
    import os
    import signal
    import subprocess
    import sys
    import time

    import h5py

    out = tmp_path / "killed.h5"
    argv = [sys.executable, "-m", "nanoptera", "stability-chart", "--nu", "0.02:0.3:3", "--c", "0.8:1.5:3",
            "--sites", "24", "--dx", "0.05", "--no-tail", "--store", str(out), "--n-workers", "2",
            "--chunk-size", "1", "--quiet"]
    env = dict(os.environ, OMP_NUM_THREADS="1")

    def done():
        try:
            with h5py.File(out, "r", locking=False) as f:
                return int(f["done"][()].sum())
        except (OSError, KeyError):
            return 0

    p = killable(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 180
    while done() < 2 and time.monotonic() < deadline and p.poll() is None:
        time.sleep(0.02)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait(timeout=30)
    before = load(out)
    k = int(before.done.sum())
    assert 2 <= k < 9, f"kill landed after {k} of 9 points; cannot test resume"
    r = subprocess.run(argv + ["--resume", "--json"], env=env, capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, r.stderr
    rep = json.loads(r.stdout.strip().splitlines()[-1])
    interrupted = (before.attempts > 0) & ~before.done     # a write the kill cut short
    assert rep["n_skipped"] == k and rep["n_computed"] == 9 - k
    after = load(out)
    assert after.done.all() and (after.attempts == 1 + interrupted).all()
    ref, _ = stability_chart(np.linspace(0.02, 0.3, 3), np.linspace(0.8, 1.5, 3), settings=NO_TAIL,
                             scheduler="serial")
    for name, a in _fields_of(StabilityChart.from_store(out)).items():
        b = _fields_of(ref)[name]
        assert a.tolist() == b.tolist() or (a.dtype.kind == "f" and np.array_equal(a, b, equal_nan=True)), name
