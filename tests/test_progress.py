"""What the commands say while they run: the compile note, and what `verify` says of a point."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from nanoptera.cli import _common
from nanoptera.cli.families import ADVISED_REFINE, _verdict


def test_compile_note_once_when_the_kernels_are_not_cached(monkeypatch, capsys):
    import nanoptera.lattice.simulation as sim

    monkeypatch.setattr(sim, "kernels_compiled", lambda *a, **k: False)
    assert _common.compile_note(False) and capsys.readouterr().err.strip() == _common.COMPILE_NOTE
    assert not _common.compile_note(True) and capsys.readouterr().err == ""     # --quiet
    monkeypatch.setattr(sim, "kernels_compiled", lambda *a, **k: True)
    assert not _common.compile_note(False) and capsys.readouterr().err == ""


def test_kernels_compiled_sees_an_empty_cache(tmp_path):
    """With numba's cache in an empty folder nothing is compiled yet; in the tree's cache (where
    the test suite has run them) the kernels are."""
    code = "from nanoptera.lattice.simulation import kernels_compiled; print(kernels_compiled())"
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_the_compile_note_is_said_once_per_cache(tmp_path):
    """In an empty numba cache the note is said before the first run of a method's driver and
    not after it; the other driver is still uncompiled."""
    code = ("import sys\n"
            "from nanoptera.cli import _common\n"
            "from nanoptera.lattice import Chain, simulate\n"
            "first = _common.compile_note(False, stream=sys.stderr)\n"
            "simulate(Chain(n_beads=8, n_plain=8), 2.0)\n"
            "again = _common.compile_note(False, stream=sys.stderr)\n"
            "other = _common.compile_note(False, method='verlet', stream=sys.stderr)\n"
            "print(first, again, other)\n")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True", "False", "True"]
    assert out.stderr.count(_common.COMPILE_NOTE) == 2


def _row(**checks):
    return {"point": 3, "nu": 0.2, "release_passed": False,
            "release_checks": {k: {"value": v, "tolerance": t, "ok": v <= t} for k, (v, t) in checks.items()}}


def test_verify_names_the_failed_check_and_advises_a_finer_grid():
    row = _row(speed=(1e-4, 1e-3), profile=(0.3, 0.05))
    text = _verdict(row, refine=1)
    assert "profile 3.00e-01 > 5.00e-02" in text and "speed" not in text
    assert f"--refine {ADVISED_REFINE}" in text
    assert f"--refine {ADVISED_REFINE}" not in _verdict(row, refine=ADVISED_REFINE)
    assert _verdict({**row, "release_passed": True}, refine=1) == "passed"


def test_verify_says_the_lattice_run_failed_when_every_check_passed():
    assert "lattice run failed" in _verdict(_row(speed=(1e-4, 1e-3)), refine=1)


@pytest.mark.parametrize("status, advised", [("under_resolved", True), ("max_iter", False)])
def test_verify_advice_for_a_wave_that_failed_its_check(status, advised):
    row = {"point": 1, "release_passed": None, "wave_status": status, "error": "did not pass the wave check"}
    assert (f"--refine {ADVISED_REFINE}" in _verdict(row, refine=1)) == advised


# --------------------------------------------------------------------------- progress bars
def test_simulate_progress_is_told_the_time_reached_and_changes_nothing():
    from nanoptera.lattice import Chain, simulate
    from nanoptera.lattice import simulation

    chain = Chain(n_beads=60, n_plain=20)
    plain = simulate(chain, 200.0)
    seen = []
    watched = simulate(chain, 200.0, progress=lambda t, t_end: seen.append((t, t_end)))
    assert seen and seen[-1] == (200.0, 200.0) and all(t_end == 200.0 for _, t_end in seen)
    assert [t for t, _ in seen] == sorted(t for t, _ in seen)            # the time only grows
    assert watched.n_steps == plain.n_steps and watched.n_rhs == plain.n_rhs   # the same run
    assert watched.final_state.to_flat(chain).tobytes() == plain.final_state.to_flat(chain).tobytes()
    assert watched.records["v_last_max"] == plain.records["v_last_max"]
    assert simulation.PROGRESS_INTERVAL_S <= 1.0
    with pytest.raises(ValueError, match="progress"):
        simulate(chain, 1.0, progress=3)


@pytest.fixture
def family_file(small_family):
    return small_family


def _long_commands(family_file):
    return {
        "simulate": ["simulate", "--n-beads", "60", "--n-plain", "20", "--t-end", "200"],
        "wave": ["wave", "--nu", "0.05", "--c", "1", "--verify", "--t-end", "20"],
        "verify": ["verify", str(family_file), "--every", "100", "--t-end", "20"],
        "stability": ["stability", str(family_file), "--points", "0", "--refine", "1", "--no-write"],
    }


@pytest.mark.parametrize("name", ["simulate", "wave", "verify", "stability"])
def test_progress_goes_to_stderr_only_and_quiet_turns_it_off(name, family_file, capsys):
    import json

    from nanoptera.cli import main

    argv = _long_commands(family_file)[name]
    main([*argv, "--json", "--progress"])
    cap = capsys.readouterr()
    assert len(cap.out.strip().splitlines()) == 1 and json.loads(cap.out)      # stdout: the JSON alone
    assert "100%" in cap.err                                                     # the bar, finished
    main([*argv, "--json", "--progress", "--quiet"])
    cap = capsys.readouterr()
    json.loads(cap.out)
    assert "%|" not in cap.err and "releasing" not in cap.err
