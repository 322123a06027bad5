"""One tolerance policy (docs/tolerances.md): every command that computes states in ``--help``
and in its JSON (``"tolerance"``) the tolerances it used and the errors they buy; the errors
it claims hold against a tighter computation."""
from __future__ import annotations

import json

import pytest

from nanoptera.cli import _COMMANDS, main

SMALL = ["--n-points", "384", "--L-target", "30"]

#: commands without a numerical tolerance of their own, and why
NO_TOLERANCE = {
    "plot": "draws a stored branch (no computation)",
    "check": "reads a file's checksums (no computation)",
    "figures": "each figure is made by its own command's functions (their tolerances in its caption)",
}


@pytest.fixture
def family(small_family):
    return small_family


def _argv(command, family):
    return {
        "simulate": ["--n-beads", "8", "--n-plain", "4", "--t-end", "2"],
        "wave": ["--nu", "0.05", "--c", "1"],
        "trace": ["--param", "nu", "--start", "0.05", "--stop", "0.3", "--c", "1", "--max-steps", "2", *SMALL],
        "antiresonance": SMALL,
        "verify": [str(family), "--every", "100", "--t-end", "20"],
        "map": ["--n-contacts", "5"],
        "sweep": ["--eps", "0.1", "--nu", "0.5", "--scheduler", "serial", "--n-beads", "20", "--n-plain", "5"],
        "attenuation-map": ["--out", "{tmp}/m.png", "--eps", "0.1,0.2", "--nu", "0.4,0.5", "--scheduler",
                            "serial", "--n-beads", "20", "--n-plain", "5"],
        "stability": ["--nu", "0", "--c", "1", "--sites", "20"],
        "stability-chart": ["--nu", "0", "--c", "1", "--sites", "20", "--scheduler", "serial", "--no-tail"],
    }[command]


def _tolerance_keys_ok(tol: dict) -> bool:
    names = set(tol)
    return (any(k.endswith("tol") or k in ("rtol", "atol") for k in names)
            and any(k.endswith("_error") for k in names))


def test_every_command_is_covered():
    assert set(NO_TOLERANCE) | {"simulate", "wave", "trace", "antiresonance", "verify", "map", "sweep",
                                "attenuation-map", "stability", "stability-chart"} >= set(_COMMANDS)


@pytest.mark.parametrize("command", sorted(set(_COMMANDS) - set(NO_TOLERANCE)))
def test_json_states_the_tolerance_and_the_error_it_buys(command, family, tmp_path, capsys):
    argv = [a.format(tmp=tmp_path) for a in _argv(command, family)]
    capsys.readouterr()
    rc = main([command, *argv, "--json", *(["--quiet"] if command in ("simulate", "sweep", "attenuation-map",
                                                                      "verify", "map", "stability-chart") else [])])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert isinstance(out.get("tolerance"), dict), f"{command} --json has no 'tolerance'"
    assert _tolerance_keys_ok(out["tolerance"]), f"{command}: {out['tolerance']}"


@pytest.mark.parametrize("command", sorted(set(_COMMANDS) - set(NO_TOLERANCE)))
def test_help_states_the_tolerance(command, capsys):
    with pytest.raises(SystemExit):
        main([command, "--help"])
    assert "tolerance" in capsys.readouterr().out.lower()


def test_stability_of_a_stored_branch_states_its_tolerance(family, capsys):
    assert main(["stability", str(family), "--points", "0", "--refine", "1", "--no-write", "--json"]) == 0
    tol = json.loads(capsys.readouterr().out)["tolerance"]
    assert tol["growth_tol"] == 5e-3 and "multiplier_error" in tol


def test_the_wave_error_it_claims_holds(capsys):
    """The Newton error stated at --tol 1e-8 bounds the amplitude's and the tail's distance from
    the same wave (same box, same grid) solved to 1e-14."""
    from nanoptera.waves import solve_wave

    for nu in (0.05, 0.2):
        assert main(["wave", "--nu", str(nu), "--c", "1", "--tol", "1e-8", "--dx", "0.025", "--json"]) == 0
        out = json.loads(capsys.readouterr().out)
        tol = out["tolerance"]
        assert tol["tol"] == 1e-8 and tol["residual"] <= 1e-8 and tol["grid_amplitude_error"] is None
        ref = solve_wave(nu, 1.0, tol=1e-14, dx=0.025)
        assert ref.L == out["L"] and ref.N == out["N"]
        assert abs(out["amplitude"] / ref.amplitude - 1) <= tol["newton_amplitude_error"]
        assert abs(out["tail_amplitude"] - ref.tail_amplitude) / ref.amplitude <= tol["newton_tail_error"]


def test_the_stability_error_is_small_against_the_growth_that_counts(capsys):
    assert main(["stability", "--nu", "0", "--c", "1", "--sites", "20", "--json"]) == 0
    tol = json.loads(capsys.readouterr().out)["tolerance"]
    assert 0 < tol["growth_error"] < 1e-2 * tol["growth_tol"]
