"""``nanoptera map``."""
import json

import pytest

from nanoptera.cli import main


def _run(capsys, *argv):
    rc = main(["map", *argv])
    out = capsys.readouterr().out
    return rc, out


def test_map_json(capsys):
    rc, out = _run(capsys, "--eps", "0.05", "--nu", "0.05", "--contacts", "12", "--json")
    assert rc == 0
    d = json.loads(out)
    assert set(d["ansatz"]) == {"B", "alpha", "f1", "f2", "f3", "g1000"}
    assert d["ansatz"]["B"] == pytest.approx(1.48736, abs=2e-5)
    for name in ("eq18_cos4", "eq18_exact", "eq18_paper", "eq100", "eq103", "eq21", "eq22"):
        assert len(d["predictions"][name]["peak"]) == 13
        assert d["predictions"][name]["peak"][0] == pytest.approx(0.7423)
    assert "omega0_not_small" in d["predictions"]["eq21"]["flags"]


def test_map_compare_json(capsys):
    pytest.importorskip("nanoptera.lattice")
    rc, out = _run(capsys, "--eps", "0.02", "--nu", "0.05", "--contacts", "10", "--compare",
                   "--n-beads", "50", "--n-plain", "20", "--json")
    assert rc == 0
    d = json.loads(out)
    assert len(d["lattice"]["peak"]) == 11 and len(d["errors"]["eq18_cos4"]) == 11
    assert d["summary"]["eq18_cos4"]["max"] < 0.05


def test_map_text_and_bad_input(capsys):
    rc, out = _run(capsys, "--eps", "0.05", "--nu", "0.05", "--contacts", "3")
    assert rc == 0 and "alpha" in out
    rc = main(["map", "--nu", "0", "--contacts", "3"])
    assert rc == 2
    assert "nu must be" in capsys.readouterr().err
