"""The HDF5 family store: round trip, crash safety, refusal to overwrite, schema."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import h5py
import numpy as np
import pytest

from nanoptera.families.store import (
    SCHEMA, BranchExistsError, BranchWriter, StoredBranch, compact, list_branches, read_branch,
    decode_json, repair, write_branch,
)


def synthetic(name="b", n=7, n_u=16, seed=0) -> StoredBranch:
    rng = np.random.default_rng(seed)
    nu = np.linspace(0.01, 0.2, n)
    return StoredBranch(
        name=name, param="nu",
        records={"nu": nu, "c": np.ones(n), "amplitude": rng.random(n), "tail_amplitude": rng.random(n),
                 "ds": rng.random(n), "n_newton": rng.integers(1, 6, n).astype(float)},
        solutions={"point": np.arange(0, n, 2), "u": rng.random((len(range(0, n, 2)), n_u)),
                   "R": rng.random((len(range(0, n, 2)), n_u // 2))},
        special={"kind": np.array(["fold", "event"], dtype=object), "name": np.array(["fold", "tail_min"], dtype=object),
                 "data": np.array(["{}", '{"event_kind": "minimum"}'], dtype=object), "point": np.array([3, 5]),
                 **{k: rng.random(2) for k in ("nu", "c", "amplitude", "tail_amplitude", "ds", "n_newton",
                                               "tolerance_reached", "test_value", "tangent_p")}},
        attrs={"grid": {"n": n_u // 2, "wavelengths": 10}, "box_phase": 0.5, "tolerances": {"newton": 1e-10},
               "lattice": {"p": 1.5, "kappa": 1.0}, "fixed": {"c": 1.0}, "command": "pytest",
               "nanoptera_version": "0.1.0", "complete": True},
        status="reached_bound", message="reached stop",
    )


def _write_with_writer(path, b: StoredBranch):
    with BranchWriter(path, b.name, param=b.param, attrs=b.attrs) as w:
        sol = dict(zip(b.solutions["point"], range(len(b.solutions["point"]))))
        for i in range(b.n_points):
            j = sol.get(i)
            w.append({k: v[i] for k, v in b.records.items()},
                     u=None if j is None else b.solutions["u"][j],
                     profiles=None if j is None else {"R": b.solutions["R"][j]})
        for j, kind in enumerate(b.special["kind"]):
            w.add_special(kind, b.special["point"][j], {k: b.special[k][j] for k in b.special},
                          name=b.special["name"][j], data=decode_json(b.special["data"][j]))
        w.close(b.status, b.message)


@pytest.mark.parametrize("how", ["bulk", "writer"])
def test_round_trip_is_exact(tmp_path, how):
    b = synthetic()
    path = tmp_path / "f.h5"
    if how == "bulk":
        write_branch(path, b)
    else:
        _write_with_writer(path, b)
    back = read_branch(path, "b")
    assert back.equals(b)
    assert back.attrs["grid"] == b.attrs["grid"] and back.attrs["command"] == "pytest"
    assert not synthetic(seed=1).equals(b)  # the comparison can fail


def test_schema_attributes_and_dimension_scales(tmp_path):
    path = tmp_path / "f.h5"
    write_branch(path, synthetic())
    with h5py.File(path, "r") as f:
        assert f.attrs["schema"] == SCHEMA
        g = f["branches/b"]
        for key in ("param", "fixed", "lattice", "grid", "box_phase", "tolerances", "nanoptera_version",
                    "command", "status", "message", "complete"):
            assert key in g.attrs, key
        amp = g["records/amplitude"]
        assert [[s.name.rsplit("/", 1)[1] for s in d.values()] for d in amp.dims] == [["point"]]
        assert g["records/point"].is_scale and not g["records/nu"].is_scale
        assert amp.attrs["coordinates"] == "nu" and amp.attrs["units"] == "1"
        assert g["records/amplitude"].maxshape == (None,)
        u = g["solutions/u"]
        assert [[s.name.rsplit("/", 1)[1] for s in d.values()] for d in u.dims] == [["solution"], ["unknown"]]
        assert g["solutions/R"].dims[1].values()[0].name.endswith("/node")
        assert g["special/kind"].dims[0].values()[0].name.endswith("/special")
        assert not any("committed" in grp for grp in (g["records"], g["solutions"], g["special"]))


def test_refuses_to_overwrite_and_keeps_other_branches(tmp_path):
    path = tmp_path / "f.h5"
    write_branch(path, synthetic("a"))
    write_branch(path, synthetic("b"))
    with pytest.raises(BranchExistsError, match="already exists"):
        write_branch(path, synthetic("a", seed=3))
    with pytest.raises(BranchExistsError, match="already exists"):
        BranchWriter(path, "a", param="nu")
    assert read_branch(path, "a").equals(synthetic("a"))
    write_branch(path, synthetic("a", seed=3), overwrite=True)
    assert read_branch(path, "a").equals(synthetic("a", seed=3))
    assert read_branch(path, "b").equals(synthetic("b"))
    assert list_branches(path) == ["a", "b"]
    with pytest.raises(ValueError, match="name must be one of"):
        read_branch(path, "zzz")


_WRITER = textwrap.dedent("""
    import sys, numpy as np
    from nanoptera.families.store import BranchWriter
    w = BranchWriter(sys.argv[1], sys.argv[2], param="nu", attrs={"command": "killed"})
    i = 0
    while True:
        w.append({"nu": float(i), "amplitude": 2.0 * i}, u=np.full(2000, float(i)))
        if i % 5 == 4:
            w.add_special("fold", i, {"nu": i - 0.5, "amplitude": 2.0 * i - 1.0})
        i += 1
        if i == 10:
            print("ready", flush=True)
""")


def test_sigkill_mid_write_leaves_every_earlier_point(tmp_path):
    path = tmp_path / "f.h5"
    write_branch(path, synthetic("kept"))
    counts = []
    for trial, delay in enumerate((0.0, 0.2, 0.5)):
        name = f"killed{trial}"
        proc = subprocess.Popen([sys.executable, "-c", _WRITER, str(path), name], stdout=subprocess.PIPE)
        try:
            assert proc.stdout.readline().strip() == b"ready"
            time.sleep(delay)
            assert proc.poll() is None  # still appending when killed
        finally:
            os.kill(proc.pid, signal.SIGKILL)  # never left running (it appends forever)
            proc.wait()
            proc.stdout.close()
        b = read_branch(path, name)  # readable although the writer died holding the file
        n = b.n_points
        counts.append(n)
        assert n >= 10
        np.testing.assert_array_equal(b.records["nu"], np.arange(n))
        np.testing.assert_array_equal(b.records["amplitude"], 2.0 * np.arange(n))
        np.testing.assert_array_equal(b.solutions["point"], np.arange(n))
        assert all((b.solutions["u"][i] == i).all() for i in range(n))
        assert len(b.special["kind"]) == n // 5 or len(b.special["kind"]) == (n - 1) // 5
        assert b.status == StoredBranch.INTERRUPTED and "interrupted" in b.message
        assert not b.complete
    # the next writer repairs the file (temp + rename) without losing anything
    assert repair(path) is True
    assert [read_branch(path, f"killed{t}").n_points for t in range(3)] == counts
    assert read_branch(path, "kept").equals(synthetic("kept"))


def test_writer_resume_appends_after_the_last_point(tmp_path):
    path = tmp_path / "f.h5"
    with BranchWriter(path, "b", param="nu") as w:
        for i in range(3):
            w.append({"nu": i, "amplitude": i}, u=np.full(4, i))
        w.abandon()
    assert read_branch(path, "b").status == StoredBranch.INTERRUPTED
    with pytest.raises(ValueError, match="param must be"):
        BranchWriter(path, "b", param="c", resume=True)
    with BranchWriter(path, "b", param="nu", resume=True) as w:
        assert w.n_points == 3
        w.append({"nu": 3, "amplitude": 3}, u=np.full(4, 3))
        w.close("steps_done", "done")
    b = read_branch(path, "b")
    np.testing.assert_array_equal(b.records["nu"], np.arange(4))
    assert b.status == "steps_done" and b.complete


def test_compact_decimates_solutions_and_keeps_records(tmp_path):
    b = synthetic(n=21)
    b.solutions = {"point": np.arange(21), "u": np.random.rand(21, 8), "R": np.random.rand(21, 10)}
    write_branch(tmp_path / "full.h5", b)
    compact(tmp_path / "full.h5", tmp_path / "small.h5", every=5, stride=2)
    s = read_branch(tmp_path / "small.h5", "b")
    np.testing.assert_array_equal(s.records["nu"], b.records["nu"])
    assert set(s.solutions["point"]) == {0, 5, 10, 15, 20, 3}
    assert s.solutions["R"].shape[1] == 5
