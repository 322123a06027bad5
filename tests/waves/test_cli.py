"""``nanoptera wave`` command line."""
import json

import pytest

from nanoptera.cli import main

KEYS = ("amplitude", "tail_amplitude", "box_phase", "L", "N", "residual", "real_space_residual",
        "n_newton_total", "converged", "wall_s")


def _run(capsys, argv):
    rc = main(argv)
    out = capsys.readouterr().out
    return rc, json.loads(out.strip().splitlines()[-1])


def test_wave_json(capsys):
    rc, d = _run(capsys, ["wave", "--nu", "0.05", "--c", "1", "--json"])
    assert rc == 0
    for k in KEYS:
        assert k in d
    assert d["converged"] is True and d["kind"] == "nanopteron" and d["residual"] < 1e-12


def test_wave_box_options(capsys):
    rc, d = _run(capsys, ["wave", "--nu", "0.05", "--c", "1", "--wavelengths", "40", "--box-phase", "0.3", "--json"])
    assert rc == 0 and d["wavelengths"] == 40 and d["box_phase"] == pytest.approx(0.3)
    rc, d = _run(capsys, ["wave", "--nu", "0", "--c", "2", "--L", "30", "--dx", "0.05", "--json"])
    assert rc == 0 and d["L"] == 30 and d["kind"] == "solitary"


def test_wave_canonical_and_verify(capsys, tmp_path):
    png = tmp_path / "w.png"
    rc, d = _run(capsys, ["wave", "--nu", "0.05", "--c", "1", "--wavelengths", "30", "--canonical-tail",
                          "--verify", "--t-end", "30", "--plot", str(png), "--json"])
    assert rc == 0
    assert d["canonical_tail_amplitude"] <= d["tail_amplitude"] * (1 + 1e-9)
    assert 0 < d["canonical_box_phase"] < 1 and "canonical_tail_phase" in d
    assert d["release_passed"] is True and d["release_speed_error"] < 1e-4
    assert png.stat().st_size > 0


@pytest.mark.parametrize("argv, text", [
    (["--nu", "-1", "--c", "1"], "nu must be in [0, inf)"),
    (["--nu", "0.1", "--c", "0"], "c must be in (0, inf)"),
    (["--nu", "0.1", "--c", "-2"], "c must be in (0, inf)"),
    (["--nu", "nan", "--c", "1"], "nu must be a finite real number"),
    (["--nu", "0.1", "--c", "inf"], "c must be a finite real number"),
    (["--nu", "0.1", "--c", "1", "--wavelengths", "3"], "wavelengths must be >= 8"),
    (["--nu", "0.1", "--c", "1", "--L", "8"], "L must be in [16, inf)"),
    (["--nu", "0.01", "--c", "1", "--dx", "0.5"], "dx must be < pi/k0"),
    (["--nu", "0.1", "--c", "1", "--box-phase", "1"], "box_phase must be in (0, 1)"),
    (["--nu", "0.1", "--c", "1", "--verify", "--t-end", "-5"], "t_end must be in (0, inf)"),
])
def test_wave_bad_input(capsys, argv, text):
    """Bad input: exit 2 and a message naming the parameter and its allowed range."""
    assert main(["wave", *argv, "--json"]) == 2
    assert text in capsys.readouterr().err


def test_wave_tail_phase_reference(capsys):
    rc, d = _run(capsys, ["wave", "--nu", "0.1", "--c", "1", "--wavelengths", "40", "--box-phase", "0.3",
                          "--phase-reference", "tail", "--json"])
    assert rc == 0 and d["phase_reference"] == "tail" and d["converged"] is True
    assert d["tail_box_phase"] == pytest.approx(0.3, abs=1e-8)
    assert d["L"] * d["tail_wavenumber"] / (2 * 3.141592653589793) == pytest.approx(40.3, abs=1e-8)
