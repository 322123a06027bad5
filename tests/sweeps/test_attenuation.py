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
