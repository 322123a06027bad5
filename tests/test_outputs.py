"""The shared output helpers: the output-path check, the JSON converter, and the command
line's errors that name the option (nanoptera._validation, nanoptera._json, nanoptera.cli)."""
import json

import numpy as np
import pytest

from nanoptera._json import to_jsonable
from nanoptera._validation import check_out_dir, check_out_path
from nanoptera.cli import main
from nanoptera.cli._common import emit_json


def _strict_loads(text):
    """json.loads that refuses the NaN/Infinity extension (RFC 8259 JSON only)."""
    def refuse(name):
        raise ValueError(f"not JSON: {name}")
    return json.loads(text, parse_constant=refuse)


# --------------------------------------------------------------------------- output paths
def test_check_out_path_keeps_an_existing_file(tmp_path):
    f = tmp_path / "f.h5"
    f.write_bytes(b"stored")
    with pytest.raises(ValueError, match=r"^out .* already exists; pass --overwrite"):
        check_out_path("out", f)
    with pytest.raises(ValueError, match=r"^store .* already exists; pass --resume"):
        check_out_path("store", f, hint="pass --resume to continue it")
    assert f.read_bytes() == b"stored"
    assert check_out_path("out", f, exist_ok=True) == f and f.read_bytes() == b"stored"


def test_check_out_path_creates_parents_and_names_the_parameter(tmp_path):
    p = check_out_path("plot", tmp_path / "a" / "b" / "f.png", suffix=".png")
    assert p.parent.is_dir() and not p.exists()
    (tmp_path / "file").write_text("")
    for bad, words in [(tmp_path / "file" / "f.png", "a file is in the way"), (tmp_path, "not a directory"),
                       (tmp_path / "f.pdf", "must name a .png file"), ("", "must be a file path")]:
        with pytest.raises(ValueError, match="^plot") as e:
            check_out_path("plot", bad, suffix=".png")
        assert words in str(e.value)
    with pytest.raises(ValueError, match="^out .*a file is in the way"):
        check_out_dir("out", tmp_path / "file")
    assert check_out_dir("out", tmp_path / "d" / "e").is_dir()


@pytest.mark.parametrize("argv", [
    ["simulate", "--n-beads", "10", "--n-plain", "4", "--t-end", "5", "--plot", "{f}"],
    ["wave", "--nu", "0.05", "--c", "1", "--plot", "{f}"],
    ["attenuation-map", "--out", "{f}", "--n", "2", "--scheduler", "serial", "--quiet"],
    ["sweep", "--eps", "0.1", "--nu", "0.1", "--store", "{f}", "--scheduler", "serial", "--quiet"],
])
def test_cli_never_truncates_an_existing_output(tmp_path, capsys, argv):
    # refused before any computation (was: silently redrawn for the PNGs)
    f = tmp_path / ("old.h5" if argv[0] == "sweep" else "old.png")
    f.write_bytes(b"keep me")
    assert main([str(f) if a == "{f}" else a for a in argv]) == 2
    err = capsys.readouterr().err
    assert "already exists" in err and ("--plot" in err or "--out" in err or "--store" in err) and "\n" not in err.strip()
    assert f.read_bytes() == b"keep me"


def test_cli_unwritable_out_is_an_error_not_a_traceback(tmp_path, capsys):
    # wave --plot into a missing directory used to fail after the solve with FileNotFoundError,
    # figures --out with an uncreatable directory with a traceback
    (tmp_path / "file").write_text("")
    bad = tmp_path / "file" / "x.png"
    for argv, option in [(["wave", "--nu", "0.05", "--c", "1", "--plot", str(bad)], "--plot"),
                         (["figures", "--out", str(tmp_path / "file"), "--only", "fig1"], "--out"),
                         (["simulate", "--n-beads", "10", "--n-plain", "4", "--plot", str(bad)], "--plot")]:
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"nanoptera {argv[0]}: error: {option} ") and "a file is in the way" in err


@pytest.mark.parametrize("argv, target", [
    (["simulate", "--n-beads", "10", "--n-plain", "4", "--t-end", "5", "--plot", "{f}"], "nanoptera.lattice.simulate"),
    (["wave", "--nu", "0.05", "--c", "1", "--plot", "{f}"], "nanoptera.waves.solve_wave"),
])
def test_cli_plot_suffix_is_checked_before_the_run(tmp_path, capsys, monkeypatch, argv, target):
    # was: the run went through and matplotlib then failed with "Format 'txt' is not supported"
    def computed(*args, **kwargs):
        raise AssertionError("computed before the --plot check")
    monkeypatch.setattr(target, computed)
    f = tmp_path / "plot.txt"
    assert main([str(f) if a == "{f}" else a for a in argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"nanoptera {argv[0]}: error: --plot must name a .png file; got {str(f)!r}"
    assert not f.exists()


def test_simulate_plot_into_a_new_directory(tmp_path, capsys):
    png = tmp_path / "new" / "dir" / "s.png"
    assert main(["simulate", "--n-beads", "10", "--n-plain", "4", "--t-end", "5", "--plot", str(png)]) == 0
    assert png.stat().st_size > 1000
    assert main(["simulate", "--n-beads", "10", "--n-plain", "4", "--t-end", "5", "--plot", str(png),
                 "--overwrite"]) == 0


# --------------------------------------------------------------------------- JSON
def test_to_jsonable_numpy_and_nonfinite():
    obj = {"a": np.array([[1.0, np.nan], [np.inf, -2.5]]), 3: np.int32(7), "b": (np.bool_(False), np.float32(0.5)),
           "s": np.str_("x"), "n": None, "neg": -np.inf}
    out = to_jsonable(obj)
    assert out == {"a": [[1.0, None], [None, -2.5]], "3": 7, "b": [False, 0.5], "s": "x", "n": None, "neg": None}
    assert type(out["3"]) is int and type(out["b"][0]) is bool
    kept = to_jsonable(obj, keep_nonfinite=True)
    assert np.isnan(kept["a"][0][1]) and kept["a"][1][0] == np.inf and kept["neg"] == -np.inf


def test_emit_json_is_strict_json(capsys):
    emit_json({"v": np.array([np.nan, 1.0]), "t": float("inf")})
    assert _strict_loads(capsys.readouterr().out) == {"v": [None, 1.0], "t": None}


def test_simulate_json_with_nan_records_is_strict_json(capsys):
    # a short run: most contacts see no primary peak (NaN times and amplitudes)
    assert main(["simulate", "--n-beads", "12", "--n-plain", "4", "--t-end", "3", "--json"]) == 0
    out = _strict_loads(capsys.readouterr().out)
    assert None in out["primary_time"] and isinstance(out["v_last_max"], (float, type(None)))


# --------------------------------------------------------------------------- errors name the option
@pytest.mark.parametrize("argv, words", [
    (["simulate", "--n-beads", "1"], "--n-beads: n_beads must be an integer in [2, inf)"),
    (["simulate", "--n-beads", "10", "--n-plain", "20"], "--n-plain: n_plain must be an integer in [0, 10]"),
    (["simulate", "--t-end", "-1"], "--t-end: t_end must be in (0, inf)"),
    (["simulate", "--nu", "0"], "--nu must be in (0, inf)"),
    (["simulate", "--plot", "x.png", "--plot-every", "-1"], "--plot-every: plot_every must be in (0, inf)"),
    (["wave", "--nu", "0.1", "--c", "1", "--box-phase", "1"], "--box-phase: box_phase must be in (0, 1)"),
    (["wave", "--nu", "0.1", "--c", "-2"], "--c must be in (0, inf)"),
    (["sweep", "--eps", "0.1", "--nu", "0.1", "--n-beads", "-5"], "--n-beads: n_beads must be an integer"),
    (["sweep", "--eps", "0.1", "--nu", "0.1", "--n-workers", "0"], "--n-workers: n_workers must be an integer in [1, 4096]"),
    (["sweep", "--eps", "0.1", "--nu", "0.1", "--observable", "bogus"], "--observable must be one of ["),
    (["sweep", "--eps", "1:0.1:3", "--nu", "0.1"], "--eps: stop must be greater than start"),
    (["sweep", "--eps", "0.1:1:-3", "--nu", "0.1"], "--eps count must be an integer in [1, "),
    (["map", "--n-contacts", "-1"], "--n-contacts must be an integer in [1, inf)"),
    (["sweep", "--eps", "0.1", "--nu", "0.1", "--connect-timeout", "-1"],  # was ignored without --scheduler
     "--connect-timeout: connect_timeout must be in (0, 600]"),
    (["sweep", "--eps", "0.1", "--nu", "0.1", "--store", "res.csv"], "--store must name an HDF5 file (.h5, .hdf5, .nc)"),
    (["attenuation-map", "--out", "m.png", "--store", "s.txt"], "--store must name an HDF5 file"),
    (["trace", "--param", "nu", "--start", "0.01", "--stop", "0.1", "--c", "1", "--ds", "-1"],
     "--ds: |ds| must be in [ds_min, ds_max]"),
])
def test_bad_cli_input_names_the_option(capsys, argv, words):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"nanoptera {argv[0]}: error: ") and words in err and "\n" not in err


@pytest.mark.parametrize("only", [",", "", " , "])
def test_figures_only_without_a_name_is_refused(tmp_path, capsys, only):
    # was: an empty --only selected nothing, so every figure was made (minutes of work)
    assert main(["figures", "--out", str(tmp_path / "figs"), "--only", only]) == 2
    err = capsys.readouterr().err
    assert "--only must name at least one figure" in err and not (tmp_path / "figs").exists()


def test_attenuation_map_help_states_the_tolerances_it_uses():
    # was: "--rtol ... (default 1e-08)" (RunSettings'), while the map runs at MAP_RTOL = 1e-6
    from nanoptera.cli import build_parser
    from nanoptera.cli.sweep import _settings
    from nanoptera.sweeps.attenuation import MAP_ATOL, MAP_RTOL
    from nanoptera.sweeps.observables import RunSettings

    sub = next(a for a in build_parser()._actions if a.dest == "command").choices
    for command, (rtol, atol) in {"attenuation-map": (MAP_RTOL, MAP_ATOL),
                                  "sweep": (RunSettings().rtol, RunSettings().atol)}.items():
        helps = {a.dest: a.help for a in sub[command]._actions}
        assert helps["rtol"].endswith(f"(default {rtol:g})") and helps["atol"].endswith(f"(default {atol:g})")
    args = build_parser().parse_args(["attenuation-map", "--out", "m.png"])
    used = _settings(args, rtol=MAP_RTOL, atol=MAP_ATOL)
    assert (used.rtol, used.atol) == (MAP_RTOL, MAP_ATOL) and MAP_RTOL != RunSettings().rtol
