"""The lattice comparison harness (short chains only; the paper's sets live in scripts/)."""
import numpy as np
import pytest

pytest.importorskip("nanoptera.lattice")

from nanoptera.reduced import REDUCTIONS, compare_to_lattice  # noqa: E402


def test_without_coupling_every_reduction_is_exact():
    c = compare_to_lattice(0.0, 0.05, n_beads=60, n_plain=30, n_contacts=20)
    assert c.status == 0 and not c.region2_ended and c.region2_length == 20
    for name, s in c.summary.items():
        if name == "eq18_paper":               # printed constants drift by 5.5e-5 per contact
            assert s["max"] == pytest.approx(20 * 5.5e-5, rel=0.15)
        else:                                  # steady pulse, identity maps
            assert s["max"] < 2e-4, name


def test_small_coupling_short_chain():
    c = compare_to_lattice(0.01, 0.05, n_beads=60, n_plain=20, n_contacts=25)
    assert c.status == 0 and set(c.predictions) == set(REDUCTIONS)
    assert c.region2_length == 25
    assert np.all(np.diff(c.lattice_peak[2:]) < 0)       # the primary pulse decays
    for name in ("eq18_cos4", "eq18_exact", "eq100", "eq103"):
        assert c.summary[name]["max"] < 0.03, name
    assert c.errors["eq18_cos4"].shape == (26,)
    d = c.as_dict()
    assert d["summary"]["eq18_exact"]["n"] == 25


def test_region2_ends_for_comparable_masses():
    c = compare_to_lattice(0.1, 1.0, n_beads=70, n_plain=30, n_contacts=20)
    assert c.region2_ended and 3 <= c.region2_length <= 10
    assert "omega0_not_small" in c.summary["eq21"]["flags"]


def test_bad_input():
    with pytest.raises(ValueError, match="nu"):
        compare_to_lattice(0.05, 0.0)
    with pytest.raises(ValueError, match="n_contacts"):
        compare_to_lattice(0.05, 0.05, n_beads=30, n_plain=20, n_contacts=50)


@pytest.mark.parametrize("omega0, map_ratio", [(0.5, 0.86), (2.0, 2.09)])
def test_decay_rate_as_eps_goes_to_zero(omega0, map_ratio):
    """The finding of docs/reduced.md: eq. (18)'s decay rate is off by an O(1), omega0-dependent
    factor as eps -> 0; the energy-flux map's is not."""
    eps = 0.0025
    c = compare_to_lattice(eps, eps / omega0 ** 2, n_beads=70, n_plain=40, n_contacts=25)
    lat = c.lattice_peak

    def ratio(name):
        p = c.predictions[name].peak
        return np.log(p[22] / p[2]) / np.log(lat[22] / lat[2])

    assert ratio("eq18_cos4") == pytest.approx(map_ratio, rel=0.03)
    assert ratio("energy") == pytest.approx(1.0, abs=0.05)
