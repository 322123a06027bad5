"""``nanoptera map``."""
import json
import math

import numpy as np
import pytest

from nanoptera.cli import main


def _run(capsys, *argv):
    rc = main(["map", *argv])
    out = capsys.readouterr().out
    return rc, out


def test_map_json(capsys, oracle_profile):
    from nanoptera.cli.reduced import UNIT_IMPULSE_PEAK

    rc, out = _run(capsys, "--eps", "0.05", "--nu", "0.05", "--n-contacts", "12", "--json")
    assert rc == 0
    d = json.loads(out)
    assert set(d["ansatz"]) == {"B", "alpha", "f1", "f2", "f3", "g1000"}
    # B: the peak of the unit-speed solitary wave, against the independent Petviashvili oracle
    assert d["ansatz"]["B"] == pytest.approx(oracle_profile.B, rel=1e-10)
    assert d["n_contacts"] == 12 and d["peak0"] == UNIT_IMPULSE_PEAK   # the default start
    for name in ("eq18_cos4", "eq18_exact", "eq18_paper", "eq100", "eq103", "eq21", "eq22"):
        assert len(d["predictions"][name]["peak"]) == 13
        assert d["predictions"][name]["peak"][0] == pytest.approx(UNIT_IMPULSE_PEAK, rel=1e-15)
    assert "omega0_not_small" in d["predictions"]["eq21"]["flags"]


def test_map_compare_json(capsys):
    pytest.importorskip("nanoptera.lattice")
    rc, out = _run(capsys, "--eps", "0.02", "--nu", "0.05", "--n-contacts", "10", "--compare",
                   "--n-beads", "50", "--n-plain", "20", "--json")
    assert rc == 0
    d = json.loads(out)
    assert len(d["lattice"]["peak"]) == 11 and len(d["errors"]["eq18_cos4"]) == 11
    assert d["summary"]["eq18_cos4"]["max"] < 0.05


def test_map_json_matches_the_printed_form_of_eq18(capsys):
    # the CLI's eq18_cos4 column against eq. (18) written out from its own printed ansatz constants
    rc, out = _run(capsys, "--eps", "0.05", "--nu", "0.05", "--n-contacts", "5", "--json")
    d = json.loads(out)
    a = d["ansatz"]
    A = np.asarray(d["predictions"]["eq18_cos4"]["peak"]) / a["B"]
    om, al, k = 1.0, a["alpha"], 0.05 / (a["f1"] * math.sqrt(a["B"]))
    K = om ** 4 - 20 * om ** 2 * al ** 2 * np.sqrt(A[1:]) + 64 * al ** 4 * A[1:]
    rat = 24 * al ** 4 * A[1:] ** 2 * np.sin(om * math.pi / (2 * al * A[1:] ** 0.25)) / (om * K)
    assert np.max(np.abs(A[:-1] ** 1.25 - A[1:] ** 1.25 - k * rat)) < 1e-12


def test_map_text(capsys):
    rc, out = _run(capsys, "--eps", "0.05", "--nu", "0.05", "--n-contacts", "3")
    assert rc == 0 and "alpha" in out
    assert len([ln for ln in out.splitlines() if ln.strip()[:1].isdigit()]) == 4   # contacts 0..3


@pytest.mark.parametrize("argv, name", [
    (["--nu", "0"], "--nu must be in (0, inf)"),
    (["--nu", "-1"], "--nu must be in (0, inf)"),
    (["--eps", "-0.1"], "--eps must be in [0, inf)"),
    (["--eps", "nan"], "--eps must be a finite"),
    (["--n-contacts", "0"], "--n-contacts must be an integer in [1, inf)"),
    (["--peak0", "0"], "--peak0 must be in (0, inf)"),
    (["--a0", "0"], "--peak0 must be in (0, inf)"),     # the other spelling, told as the option shown
    (["--peak0", "0.7", "--compare"], "--peak0 cannot be combined with --compare"),
    (["--compare", "--n-beads", "50", "--n-plain", "20", "--n-contacts", "40"], "--n-contacts must be an integer in [1, 29]"),
    (["--compare", "--n-beads", "50", "--n-plain", "48"], "--n-plain must be"),
])
def test_map_bad_input(capsys, argv, name):
    rc = main(["map", "--n-contacts", "3", *argv])
    assert rc == 2
    err = capsys.readouterr().err
    assert name in err and err.startswith("nanoptera map: error:")
