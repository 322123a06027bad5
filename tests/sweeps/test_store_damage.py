"""Damaged or foreign sweep files: one line, exit code 2, the file never modified."""
from __future__ import annotations

import hashlib

import h5py
import numpy as np
import pytest

from nanoptera.cli import main
from nanoptera.sweeps import Grid, RunSettings, SweepStore, load
from nanoptera.sweeps.store import StoreDamagedError

ARGS = ["--eps", "0.1,0.2", "--nu", "0.5,0.6,0.7", "--scheduler", "serial", "--quiet", "--n-beads", "20",
        "--n-plain", "5"]


def _sha(p) -> str:
    return hashlib.sha256(open(p, "rb").read()).hexdigest()


@pytest.fixture
def sweep_file(tmp_path):
    p = tmp_path / "s.h5"
    settings = RunSettings(n_beads=20, n_plain=5)
    with SweepStore.create(p, Grid([0.1, 0.2], [0.5, 0.6, 0.7]), "v_last_max", settings) as st:
        st.begin_session()
        st.write([0, 1, 2], {"value": np.arange(3.0), "status": np.ones(3, np.int8), "n_rhs": np.full(3, 7),
                             "wall_s": np.full(3, 0.01)})
    return p


def _garbage(p, offset, size):
    with open(p, "r+b") as fh:
        fh.seek(offset)
        fh.write(np.random.default_rng(1).integers(0, 256, size, dtype=np.uint8).tobytes())


def test_a_damaged_point_is_detected(sweep_file, capsys):
    with h5py.File(sweep_file) as f:  # the chunk of row 0 of /v_last_max
        off = f["v_last_max"].id.get_chunk_info(0).byte_offset
    _garbage(sweep_file, off + 4, 8)
    with pytest.raises(StoreDamagedError, match="/v_last_max"):
        load(sweep_file)
    assert main(["check", str(sweep_file)]) == 1
    assert "/v_last_max" in capsys.readouterr().err


def _damage(p, how, damage):
    if how == "no-eps":
        with h5py.File(p, "r+") as f:
            del f["v_last_max"].attrs["DIMENSION_LIST"]
            del f["eps"]
    else:
        damage(p, how)


@pytest.mark.parametrize("how", ["truncate10", "truncate50", "truncate99", "offset96", "zero-tail", "no-eps",
                                 "not-hdf5"])
def test_sweep_resume_on_a_damaged_file(sweep_file, capsys, how, damage):
    _damage(sweep_file, how, damage)
    sha = _sha(sweep_file)
    rc = main(["sweep", *ARGS, "--store", str(sweep_file), "--resume"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and str(sweep_file) in err[0], err
    assert main(["check", str(sweep_file)]) == 1
    capsys.readouterr()
    assert _sha(sweep_file) == sha
