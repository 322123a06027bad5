"""The family file's layout: a raw file opens tidily in xarray, rows are committed by their
index, and files of the first schema are read, repaired and upgraded without loss.

``data/legacy_v1.h5`` and ``data/legacy_v1_killed.h5`` were written by the first-schema store
(``committed`` counters): a closed file with two branches (the second's status stored as the
integer 0 of older files) and a file whose writer was killed in the middle of its fifth point.
The values they hold are the formulas of ``_legacy_rows`` below.
"""
from __future__ import annotations

import shutil
import warnings
from pathlib import Path

import h5py
import numpy as np
import pytest

from nanoptera.cli import main
from nanoptera.families import TraceStatus
from nanoptera.families.store import (SCHEMA, BranchWriter, StoredBranch, list_branches, load_branch, read_branch,
                                      repair, write_branch)

DATA = Path(__file__).resolve().parent / "data"
xr = pytest.importorskip("xarray")
pytest.importorskip("h5netcdf")
#: xarray's own choice (None: the first installed netCDF engine that reads HDF5) and h5netcdf
ENGINES = [None, "h5netcdf"]


def _open_raw(path, group, engine):
    """``xarray.open_dataset`` on the raw file, every warning an error."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with xr.open_dataset(path, group=group, engine=engine) as ds:
            return ds.load()


def _legacy_rows(n):
    """What the first-schema fixture's writer appended: point i, a solution at every even i."""
    nu = 0.01 * (np.arange(n) + 1)
    sol = np.arange(0, n, 2)
    u = np.array([np.cos(np.arange(8) * (i + 1) / 7.0) for i in sol])
    return {"nu": nu, "amplitude": 1.0 + 0.1 * np.arange(n), "tail_amplitude": 1e-3 * np.arange(n)}, sol, u


@pytest.fixture(params=["writer", "bulk"])
def traced_file(request, nu_branch, tmp_path):
    """A traced branch as its BranchWriter wrote it, or copied whole by write_branch."""
    _, path = nu_branch
    if request.param == "bulk":
        copy = tmp_path / "bulk.h5"
        write_branch(copy, read_branch(path))
        path = copy
    return path


@pytest.mark.parametrize("engine", ENGINES)
def test_raw_groups_open_tidily_in_xarray(traced_file, engine):
    b = read_branch(traced_file)
    base = f"branches/{b.name}"  # "nu_c=1": a name with "=" is a plain group path
    assert "=" in b.name
    rec = _open_raw(traced_file, f"{base}/records", engine)
    assert dict(rec.sizes) == {"point": b.n_points}
    assert set(rec.variables) == {"point", *b.records}
    assert b.param in rec.coords and rec[b.param].dims == ("point",)
    for key, value in b.records.items():
        assert rec[key].dims == ("point",)
        np.testing.assert_array_equal(rec[key].values, value)
    np.testing.assert_array_equal(rec["point"].values, np.arange(b.n_points))
    assert rec["amplitude"].attrs["long_name"] == "strain amplitude R_max"

    sol = _open_raw(traced_file, f"{base}/solutions", engine)
    m, n_u = b.solutions["u"].shape
    n_prof = b.solutions["R"].shape[1]
    assert dict(sol.sizes) == {"solution": m, "unknown": n_u, "node": n_prof}
    assert sol["u"].dims == ("solution", "unknown")
    assert sol["R"].dims == sol["S"].dims == sol["xi"].dims == ("solution", "node")
    assert "xi" in sol["R"].coords  # the profile carries its own grid
    for key, value in b.solutions.items():
        np.testing.assert_array_equal(sol[key].values, value)
    assert f"(N = {b.attrs['grid']['n_points']})" in sol["u"].attrs["layout"]
    assert ("note" in sol["u"].attrs) == (n_u != n_prof)

    sp = _open_raw(traced_file, f"{base}/special", engine)
    assert sp.sizes["special"] == len(b.special["kind"]) > 0
    for key, value in b.special.items():
        if value.dtype == object:
            assert list(sp[key].values) == list(value)
        else:
            np.testing.assert_array_equal(sp[key].values, value)  # NaN where a column is undefined

    for ds in (rec, sol, sp):
        assert not [d for d in ds.dims if str(d).startswith("phony_dim")]
        assert "committed" not in ds.variables
        for key, var in ds.variables.items():
            assert var.attrs.get("units") and var.attrs.get("long_name"), key
    root = _open_raw(traced_file, "/", engine)
    assert root.attrs["schema"] == SCHEMA and "group='branches/<name>/records'" in root.attrs["comment"]


def test_a_row_counts_only_once_its_index_is_written(tmp_path):
    """A row whose data reached the file but whose index did not (a writer killed between the
    two flushes) is not read, and the next writer writes that row again."""
    path = tmp_path / "f.h5"
    w = BranchWriter(path, "b", param="nu")
    for i in range(3):
        w.append({"nu": float(i), "amplitude": 10.0 + i}, u=np.full(4, float(i)))
    records = w._ds["records"]
    for key in ("nu", "amplitude"):  # the data of row 3, then the row index resized but unwritten
        records[key].resize((4,))
        records[key][3] = -1.0
    records["point"].resize((4,))
    w._f.flush()
    b = read_branch(path, "b")
    assert b.n_points == 3 and b.status == TraceStatus.INTERRUPTED
    np.testing.assert_array_equal(b.records["amplitude"], [10.0, 11.0, 12.0])
    w.abandon()
    with BranchWriter(path, "b", param="nu", resume=True) as w:
        assert w.n_points == 3
        w.append({"nu": 3.0, "amplitude": 13.0}, u=np.full(4, 3.0))
    b = read_branch(path, "b")
    np.testing.assert_array_equal(b.records["amplitude"], [10.0, 11.0, 12.0, 13.0])
    np.testing.assert_array_equal(b.solutions["u"][:, 0], [0.0, 1.0, 2.0, 3.0])


def test_a_solution_whose_record_was_never_committed_is_written_again(tmp_path):
    """A writer that stopped between a point's solution row and its record row: the next
    writer of that branch replaces the orphan solution instead of keeping two for one point."""
    path = tmp_path / "f.h5"
    w = BranchWriter(path, "b", param="nu")
    for i in range(2):
        w.append({"nu": float(i)}, u=np.full(4, float(i)))
    w._append_row("solutions", {"point": 2, "u": np.full(4, -1.0)})  # its record never follows
    w.abandon()
    assert read_branch(path, "b").solutions["point"].tolist() == [0, 1]
    with BranchWriter(path, "b", param="nu", resume=True) as w:
        w.append({"nu": 2.0}, u=np.full(4, 2.0))
    b = read_branch(path, "b")
    assert b.solutions["point"].tolist() == [0, 1, 2]
    np.testing.assert_array_equal(b.solutions["u"][:, 0], [0.0, 1.0, 2.0])


def test_first_schema_file_reads_as_written(tmp_path):
    path = DATA / "legacy_v1.h5"
    with h5py.File(path, "r") as f:
        assert f.attrs["schema"] == "nanoptera.families/1" and "committed" in f["branches/nu_c=1/records"]
    assert list_branches(path) == ["nu_c=1", "second"]
    b = read_branch(path, "nu_c=1")
    records, sol, u = _legacy_rows(5)
    assert set(b.records) == set(records)
    for key, value in records.items():
        np.testing.assert_array_equal(b.records[key], value)
    np.testing.assert_array_equal(b.solutions["point"], sol)
    np.testing.assert_array_equal(b.solutions["u"], u)
    np.testing.assert_array_equal(b.solutions["R"], u[:, :7:2])
    assert list(b.special["name"]) == ["tail_minimum"] and b.special["s"][0] == 0.5
    assert b.status == TraceStatus.REACHED_BOUND and b.complete
    assert read_branch(path, "second").status == TraceStatus.STEPS_DONE  # stored as the integer 0
    branch = load_branch(path, "nu_c=1")
    np.testing.assert_array_equal(branch.special_points[0].data["null_u"], np.arange(3.0))
    ds = pytest.importorskip("nanoptera.families").open_dataset(path, "nu_c=1")
    np.testing.assert_array_equal(ds["amplitude"].values, records["amplitude"])


def test_a_writer_upgrades_a_first_schema_file_keeping_everything(tmp_path):
    path = tmp_path / "f.h5"
    shutil.copy(DATA / "legacy_v1.h5", path)
    before = {n: read_branch(path, n) for n in list_branches(path)}
    with BranchWriter(path, "nu_c=1", param="nu", resume=True) as w:
        w.append({"nu": 0.06, "amplitude": 1.5, "tail_amplitude": 5e-3}, u=np.zeros(8), profiles={"R": np.zeros(4)})
    with h5py.File(path, "r") as f:
        assert f.attrs["schema"] == SCHEMA
        assert not any("committed" in f[f"branches/{n}/records"] for n in before)
    after = read_branch(path, "nu_c=1")
    assert after.n_points == 6
    for key, value in before["nu_c=1"].records.items():
        np.testing.assert_array_equal(after.records[key][:5], value)
    np.testing.assert_array_equal(after.solutions["u"][:3], before["nu_c=1"].solutions["u"])
    assert read_branch(path, "second").equals(before["second"])
    rec = _open_raw(path, "branches/second/records", "h5netcdf")
    np.testing.assert_array_equal(rec["nu"].values, [0.1, 0.2])


def test_a_first_schema_file_of_a_killed_writer_is_repaired_into_the_current_schema(tmp_path, capsys):
    path = tmp_path / "k.h5"
    shutil.copy(DATA / "legacy_v1_killed.h5", path)
    b = read_branch(path, "b")  # the fifth point was being written: not part of the branch
    records, sol, u = _legacy_rows(4)
    assert b.n_points == 4 and b.status == StoredBranch.INTERRUPTED
    np.testing.assert_array_equal(b.records["amplitude"], records["amplitude"])
    assert main(["check", str(path)]) == 0  # read as readers read it, and said to be left open
    assert "family file intact" in (out := capsys.readouterr().out) and "flagged open by a writer" in out
    assert repair(path) is True
    assert main(["check", str(path)]) == 0 and "flagged open" not in capsys.readouterr().out
    assert read_branch(path, "b").equals(b)
    rec = _open_raw(path, "branches/b/records", "h5netcdf")
    np.testing.assert_array_equal(rec["amplitude"].values, records["amplitude"])
    sol_ds = _open_raw(path, "branches/b/solutions", "h5netcdf")
    np.testing.assert_array_equal(sol_ds["u"].values, u)
