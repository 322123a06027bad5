"""The families subcommands: --json outputs, plot, verify, bad input."""
from __future__ import annotations

import json
import math
import re

import pytest

from nanoptera.cli import main

SMALL = ["--n-points", "384", "--L-target", "30"]


def _json(capsys, argv):
    rc = main(argv)
    out = capsys.readouterr().out.strip().splitlines()
    return rc, json.loads(out[-1])


def test_trace_json_plot_and_verify(tmp_path, capsys):
    path = tmp_path / "f.h5"
    rc, s = _json(capsys, ["trace", "--param", "nu", "--start", "0.02", "--stop", "0.03", "--c", "1",
                           "--out", str(path), "--json", "--max-steps", "30", *SMALL])
    assert rc == 0
    for key in ("points", "folds", "events", "status", "wall_s"):
        assert key in s
    assert s["status"] == "reached_bound" and "bound" in s["message"]
    ev = [e for e in s["events"] if e["type"] == "event:tail_minimum"]
    assert len(ev) == 1 and abs(ev[0]["value"] - 1 / (4 * math.pi ** 2 - 1)) < 1e-9   # k0 = 2 pi (eq. (37))
    # a second run refuses to overwrite; --resume of a finished branch is a no-op
    assert main(["trace", "--param", "nu", "--start", "0.02", "--stop", "0.03", "--c", "1",
                 "--out", str(path), *SMALL]) == 2
    assert "already exists" in capsys.readouterr().err
    rc, s2 = _json(capsys, ["trace", "--param", "nu", "--start", "0.02", "--stop", "0.03", "--c", "1",
                            "--out", str(path), "--json", "--resume", *SMALL])
    assert rc == 0 and s2["points"] == s["points"]
    rc, p = _json(capsys, ["plot", str(path), "--out", str(tmp_path / "f.png"), "--json"])
    assert rc == 0 and (tmp_path / "f.png").stat().st_size > 10_000
    png = (tmp_path / "f.png").read_bytes()   # an existing figure is kept unless --overwrite
    assert main(["plot", str(path), "--out", str(tmp_path / "f.png")]) == 2
    assert "--out" in capsys.readouterr().err and (tmp_path / "f.png").read_bytes() == png
    assert main(["plot", str(path), "--out", str(tmp_path / "f.png"), "--overwrite"]) == 0
    capsys.readouterr()
    rc, v = _json(capsys, ["verify", str(path), "--every", "100", "--t-end", "20", "--json"])
    assert [r["point"] for r in v["points"]] == [0, s["points"] - 1]
    assert all(r["release_speed_error"] < 1e-4 for r in v["points"])
    assert rc == 0 and v["all_passed"]


def test_trace_param_c(capsys):
    rc, s = _json(capsys, ["trace", "--param", "c", "--start", "1.0", "--stop", "0.98", "--nu", "0.05",
                           "--json", "--max-steps", "5", *SMALL])
    assert rc == 0 and s["param"] == "c" and s["fixed"] == {"nu": 0.05}


def test_antiresonance_json(capsys):
    rc, s = _json(capsys, ["antiresonance", "--c", "1", "--n", "1", "--json", *SMALL])
    assert rc == 0
    assert abs(s["nu"] - 1 / (4 * math.pi ** 2 - 1)) < 1e-12                           # k0 = 2 pi (eq. (37))
    # a second box (the default grid, L ~ 80 instead of 30): where the tail vanishes the wave is a
    # solitary wave, the same in every box; the margin is 100x the corrector tolerance (1e-11)
    from nanoptera.waves import solve_wave

    other = solve_wave(s["nu"], 1.0)
    assert abs(other.amplitude / s["amplitude"] - 1) < 1e-9
    # the located point is a zero of the tail: 1e-4 away in nu the tail is >= 1000x larger (it grows
    # linearly, and |nu - nu_1| < 1e-12 here)
    for d in (-1e-4, 1e-4):
        assert s["tail_amplitude"] < 1e-3 * solve_wave(s["nu"] + d, 1.0).tail_amplitude


@pytest.mark.parametrize("argv, match", [
    (["trace", "--param", "k", "--start", "0.1", "--stop", "0.2", "--c", "1"], "param must be one of"),
    (["trace", "--param", "nu", "--start", "-0.1", "--stop", "0.2", "--c", "1"], "start must be in"),
    (["trace", "--param", "nu", "--start", "0.1", "--stop", "500", "--c", "1"], "stop must be in"),
    (["trace", "--param", "nu", "--start", "0.1", "--stop", "0.2", "--c", "1", "--ds-min", "0.1",
      "--ds-max", "0.01", "--ds", "0.01"], "ds_max must be in"),
    (["trace", "--param", "nu", "--start", "0.1", "--stop", "0.2", "--nu", "0.1"], "continuation parameter"),
    (["trace", "--param", "nu", "--start", "0.1", "--stop", "0.2", "--c", "1", "--n-points", "101"],
     "n_points must be"),
    (["trace", "--param", "nu", "--start", "0.1", "--stop", "0.2", "--c", "1", "--max-steps", "0"],
     "max_steps must be"),
    (["trace", "--param", "nu", "--start", "0.1", "--stop", "0.2", "--c", "1", "--out", "{not_hdf5}/f.h5"],
     "error: --out .*a file is in the way"),
    (["antiresonance", "--n", "0"], "n must be"),
    (["verify", "missing.h5"], "path must be an existing family file"),
    (["verify", "{not_hdf5}"], "is not HDF5"),
    (["plot", "missing.h5", "--out", "f.png"], "path must be an existing family file"),
    (["plot", "{not_hdf5}", "--out", "{not_hdf5}/f.png"], "error: --out .*a file is in the way"),
])
def test_bad_input_message(argv, match, capsys, tmp_path):
    # each is refused before any computation, with a message naming the option (was a traceback
    # for the missing/non-HDF5 file, the missing directory and --max-steps 0)
    bad = tmp_path / "text.h5"
    bad.write_text("not an HDF5 file")
    argv = [a.replace("{not_hdf5}", str(bad)) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "error:" in err and re.search(match, err)


def test_default_trace_is_tail_referenced_and_has_no_fold(capsys, tmp_path):
    """The default nu-branch command on a small grid: the default box (held to the measured tail) runs
    monotonically in nu to the bound, while ``--box-reference k0`` folds (a box artifact) and
    ends where its tail reaches 1/2 of the amplitude. The anti-resonance is located on both,
    and agrees with nu_1(1) = 1/(4 pi^2 - 1) (independent of either box)."""
    import numpy as np

    from nanoptera.families.trace import BoxOptions

    assert BoxOptions().box_reference == "tail"
    argv = ["trace", "--param", "nu", "--start", "0.02", "--stop", "0.3", "--c", "1", *SMALL, "--json"]
    nu1 = 1.0 / (4 * np.pi ** 2 - 1)
    rc, tail = _json(capsys, [*argv, "--out", str(tmp_path / "t.h5")])
    assert rc == 0 and tail["folds"] == [] and tail["range"][1] == pytest.approx(0.3, abs=1e-12)
    assert tail["message"].startswith("reached the bound nu=0.3")
    from nanoptera.families.store import read_branch
    st = read_branch(tmp_path / "t.h5")
    assert st.attrs["grid"]["box_reference"] == "tail"
    assert np.all(np.diff(st.records["nu"]) > 0)    # no fold: nu grows at every step (not the driver's test)
    rc, k0 = _json(capsys, [*argv, "--box-reference", "k0"])
    assert rc == 0 and len(k0["folds"]) == 1 and 0.1 < k0["folds"][0] < 0.2
    for s in (tail, k0):
        mins = [e["value"] for e in s["events"] if e["name"] == "tail_minimum"]
        assert len(mins) == 1 and abs(mins[0] / nu1 - 1) < 1e-9
