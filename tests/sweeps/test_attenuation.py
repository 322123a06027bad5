"""The Fig. 5 analysis: minima of a known surface, and the paper's first efficient region."""
import numpy as np

from nanoptera.sweeps import AttenuationMap, Grid, run_sweep
from nanoptera.sweeps.attenuation import find_minima, map_grid, map_settings


def test_find_minima_on_a_known_surface():
    x = np.linspace(0, 1, 41)
    E, N = np.meshgrid(x, x, indexing="ij")
    z = 2 - np.exp(-((E - 0.25) ** 2 + (N - 0.5) ** 2) / 0.005) \
        - 0.5 * np.exp(-((E - 0.75) ** 2 + (N - 0.2) ** 2) / 0.005)
    mins = find_minima(z)
    assert mins[0] == (10, 20) and mins[1] == (30, 8)
    amap = AttenuationMap.from_values(x, x, z, map_settings())
    assert amap.normalized.max() == 1.0
    assert (amap.minima[0]["eps"], amap.minima[0]["nu"]) == (0.25, 0.5)
    assert amap.region_minimum((0.6, 0.9), (0.0, 0.4))["eps"] == 0.75


def test_map_grid_is_the_papers_range():
    g = map_grid(100)
    assert g.shape == (100, 100) and g.eps[0] == 0.01 and g.eps[-1] == 1.0 and g.nu[49] == 0.5


def test_deepest_attenuation_near_the_papers_first_region():
    """Sec. IV C: very efficient attenuation near (eps~, nu) = (0.05, 0.05)."""
    ax = np.linspace(0.01, 0.16, 16)
    # in-process: the Dask paths are tested (bit for bit) in test_lattice_sweep.py
    res = run_sweep(Grid(ax, ax.copy()), "v_last_max", map_settings(), scheduler="serial")
    assert res.success, res.message
    amap = AttenuationMap.from_sweep(res)
    best = amap.minima[0]
    assert abs(best["eps"] - 0.05) <= 0.015 and abs(best["nu"] - 0.05) <= 0.015, best
    # a deep minimum: V_N there is below 40 % of the largest V_N of this corner
    assert best["value"] < 0.4


def test_attenuation_map_command(tmp_path, capsys):
    """`nanoptera attenuation-map --out FIG.png` on a 3 x 3 corner: the PNG, the JSON minima,
    the store read back by `AttenuationMap.from_store`, and a resumed rerun computing nothing."""
    import json

    from nanoptera.cli import main
    from nanoptera.sweeps import get_observable

    png, h5 = tmp_path / "fig5.png", tmp_path / "fig5.h5"
    argv = ["attenuation-map", "--out", str(png), "--eps", "0.03:0.05:3", "--nu", "0.03:0.05:3",
            "--store", str(h5), "--scheduler", "serial", "--json", "--quiet"]
    assert main(argv) == 0
    rec = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert png.stat().st_size > 10_000 and rec["n_computed"] == 9 and rec["n_failed"] == 0
    # every stored V_N is the single-run observable at the map's settings
    obs, s = get_observable("v_last_max"), map_settings()
    v = np.array([[obs(e, n, s).value for n in (0.03, 0.04, 0.05)] for e in (0.03, 0.04, 0.05)])
    amap = AttenuationMap.from_store(h5)
    np.testing.assert_array_equal(amap.v_n, v)
    assert rec["v_n_max"] == v.max() and rec["v_n_min"] == v.min()
    i, j = np.unravel_index(np.argmin(v), v.shape)
    assert rec["paper"]["global_minimum"]["value"] == v.min() / v.max()
    assert (rec["paper"]["global_minimum"]["eps"], rec["paper"]["global_minimum"]["nu"]) == \
        (amap.eps[i], amap.nu[j])
    before = png.read_bytes()
    assert main(argv) == 2  # a second run without --resume/--overwrite keeps the map and the store
    err = capsys.readouterr().err
    assert "--out" in err and "already exists" in err and "--overwrite" in err and png.read_bytes() == before
    assert main(argv + ["--resume"]) == 0
    rec2 = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert rec2["n_computed"] == 0 and rec2["n_skipped"] == 9 and rec2["v_n_min"] == rec["v_n_min"]


def _main_quiet(argv):
    from nanoptera.cli import main

    return main(argv + ["--quiet", "--scheduler", "serial"])


def test_attenuation_map_command_checks_out_before_running(tmp_path, capsys):
    (tmp_path / "afile").write_text("")
    for out, fragment in [(tmp_path / "afile" / "f.png", "a file is in the way"), (tmp_path / "f.pdf", ".png")]:
        assert _main_quiet(["attenuation-map", "--out", str(out), "--n", "2"]) == 2
        err = capsys.readouterr().err
        assert "--out" in err and fragment in err
    assert _main_quiet(["attenuation-map", "--out", str(tmp_path / "f.png"), "--n", "1"]) == 2
    assert "--n" in capsys.readouterr().err
    assert _main_quiet(["attenuation-map", "--out", str(tmp_path / "f.png"), "--eps", "0.05"]) == 2
    assert "--eps: a contour map needs at least 2 points" in capsys.readouterr().err
    assert not (tmp_path / "f.png").exists()


def test_report_says_when_no_grid_point_lies_near_a_paper_region():
    # a coarse map whose nu points miss the neighbourhood (0.75, 1] of the paper's nu = 0.9 region
    x = np.array([0.01, 0.02, 0.03, 0.5])
    nu = np.array([0.01, 0.02, 0.03, 0.04])
    amap = AttenuationMap.from_values(x, nu, np.add.outer(x, nu), map_settings())
    text = amap.report()
    assert "nan" not in text and "no grid point of this map lies in its neighbourhood" in text
