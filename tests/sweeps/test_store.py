"""The HDF5 store: layout with coordinates, done mask, no overwrite, resume checks."""
import h5py
import numpy as np
import pytest

from nanoptera.sweeps import Grid, RunSettings, SweepStore, load
from nanoptera.sweeps.store import FIELDS


def _fields(k, base=0.0):
    return {"value": base + np.arange(k, dtype=float), "status": np.ones(k, np.int8),
            "n_rhs": np.full(k, 7), "wall_s": np.full(k, 0.01)}


def test_layout_and_partial_writes(tmp_path):
    g = Grid([0.1, 0.2, 0.3], [0.5, 0.6, 0.7, 0.8])
    p = tmp_path / "s.h5"
    with SweepStore.create(p, g, "toy", RunSettings()) as st:
        assert st.pending().tolist() == list(range(12))
        st.begin_session()
        st.write([3, 4, 5, 11], _fields(4, 10.0))   # crosses a row boundary, scattered
        assert st.pending().tolist() == [0, 1, 2, 6, 7, 8, 9, 10]
    d = load(p)
    assert d.value[0, 3] == 10.0 and d.value[1, 0] == 11.0 and d.value[1, 1] == 12.0 and d.value[2, 3] == 13.0
    assert np.isnan(d.value[0, 0]) and d.done.sum() == 4 and d.attempts.sum() == 4
    assert d.session[0, 3] == 1 and d.sessions == 1 and d.status[0, 0] == -128
    with h5py.File(p) as f:  # the grid is attached as dimension scales (netCDF-like)
        assert f["toy"].dims[0][0].name == "/eps" and f["toy"].dims[1][0].name == "/nu"
        np.testing.assert_array_equal(f["nu"][()], g.nu)


def test_never_overwrites(tmp_path):
    g = Grid([0.1], [0.5, 0.6])
    p = tmp_path / "s.h5"
    with SweepStore.create(p, g, "toy", RunSettings()) as st:
        st.begin_session()
        st.write([1], _fields(1))
        with pytest.raises(RuntimeError, match="overwrite"):
            st.write([0, 1], _fields(2))
    assert load(p).attempts.tolist() == [[0, 1]]
    with pytest.raises(ValueError, match="already exists"):
        SweepStore.create(p, g, "toy", RunSettings())
    with pytest.raises(ValueError, match="--resume"):
        SweepStore.open_for_sweep(p, g, "toy", RunSettings(), resume=False)


def test_resume_checks_same_sweep(tmp_path):
    g = Grid([0.1], [0.5, 0.6])
    p = tmp_path / "s.h5"
    SweepStore.create(p, g, "toy", RunSettings()).close()
    with pytest.raises(ValueError, match="--nu"):
        SweepStore.open_for_sweep(p, Grid([0.1], [0.5, 0.7]), "toy", RunSettings(), resume=True)
    with pytest.raises(ValueError, match="observable"):
        SweepStore.open_for_sweep(p, g, "other", RunSettings(), resume=True)
    with pytest.raises(ValueError, match="rtol"):
        SweepStore.open_for_sweep(p, g, "toy", RunSettings(rtol=1e-5), resume=True)
    SweepStore.open_for_sweep(p, g, "toy", RunSettings(), resume=True).close()


def test_xarray_opens_the_store_with_coordinates(tmp_path):
    xr = pytest.importorskip("xarray")
    pytest.importorskip("h5netcdf")
    g = Grid([0.1, 0.2], [0.5, 0.6, 0.7])
    p = tmp_path / "s.h5"
    with SweepStore.create(p, g, "toy", RunSettings()) as st:
        st.begin_session()
        st.write([1, 5], _fields(2, 3.0))
    with xr.open_dataset(p, engine="h5netcdf") as ds:
        assert ds["toy"].dims == ("eps", "nu")
        np.testing.assert_array_equal(ds["nu"].values, g.nu)
        assert float(ds["toy"].sel(eps=0.1, nu=0.6)) == 3.0
        assert float(ds["toy"].sel(eps=0.2, nu=0.7)) == 4.0
        assert ds.attrs["observable"] == "toy"
        assert ds["toy"].attrs["units"] == ds["nu"].attrs["units"] == "1"
        assert ds["wall_s"].attrs["units"] == "s" and ds["wall_s"].dtype == np.float64  # not decoded as times


def test_every_dataset_has_units_and_long_name(tmp_path):
    g = Grid([0.1, 0.2], [0.5, 0.6, 0.7])
    p = tmp_path / "s.h5"
    SweepStore.create(p, g, "v_last_max", RunSettings(), description="V_N: the last bead's peak").close()
    with h5py.File(p, "r") as f:
        units = {name: d.attrs["units"] for name, d in f.items()}
        assert all(d.attrs["long_name"] for d in f.values())
        assert f["v_last_max"].attrs["long_name"] == "v_last_max: V_N: the last bead's peak"
        assert "value" not in f and f.attrs["format_version"] == 2
    assert set(units) == {"eps", "nu", "v_last_max", *(set(FIELDS) - {"value"})}
    assert units["wall_s"] == units["cpu_s"] == units["computed_at"] == "s"
    assert {units[k] for k in units if k not in ("wall_s", "cpu_s", "computed_at")} == {"1"}


def test_files_without_cpu_s_still_load_and_resume(tmp_path):
    g = Grid([0.1], [0.5, 0.6])
    p = tmp_path / "old.h5"
    SweepStore.create(p, g, "toy", RunSettings()).close()
    with h5py.File(p, "r+") as f:   # a file written before the cpu_s field existed
        del f["cpu_s"]
    with SweepStore.open_for_sweep(p, g, "toy", RunSettings(), resume=True) as st:
        st.begin_session()
        st.write([0], dict(_fields(1), cpu_s=np.array([0.5])))
    d = load(p)
    assert d.done.tolist() == [[True, False]] and np.isnan(d.cpu_s).all()


def _as_format_1(p):
    """Rewrite a new file as format version 1 wrote it: the observable in /value, no units on it."""
    with h5py.File(p, "r+") as f:
        obs = f.attrs["observable"]
        f.move(obs, "value")
        del f["value"].attrs["units"]
        f.attrs["format_version"] = 1


def test_format_1_files_load_resume_and_open_in_xarray(tmp_path):
    g = Grid([0.1, 0.2], [0.5, 0.6, 0.7])
    p = tmp_path / "old.h5"
    with SweepStore.create(p, g, "v_last_max", RunSettings()) as st:
        st.begin_session()
        st.write([1, 5], _fields(2, 3.0))
    _as_format_1(p)
    with SweepStore.open_for_sweep(p, g, "v_last_max", RunSettings(), resume=True) as st:
        assert st.value_name == "value" and st.pending().tolist() == [0, 2, 3, 4]
        st.begin_session()
        st.write([0], _fields(1, 9.0))
    d = load(p)
    assert d.value.ravel()[[0, 1, 5]].tolist() == [9.0, 3.0, 4.0] and d.done.sum() == 3
    with h5py.File(p) as f:   # still format 1: nothing renamed by the resume
        assert "value" in f and "v_last_max" not in f and f.attrs["format_version"] == 1
    pytest.importorskip("xarray")
    from nanoptera.sweeps import open_dataset

    new = tmp_path / "new.h5"
    with SweepStore.create(new, g, "v_last_max", RunSettings()) as st:
        st.begin_session()
        st.write([1, 5, 0], {k: np.asarray(v)[[0, 1, 0]] for k, v in _fields(2, 3.0).items()} | {
            "value": np.array([3.0, 4.0, 9.0])})
    a, b = open_dataset(p), open_dataset(new)
    assert "value" not in a and a["v_last_max"].dims == ("eps", "nu")
    np.testing.assert_array_equal(a["v_last_max"].values, b["v_last_max"].values)
    assert a["v_last_max"].attrs == {"long_name": "v_last_max", "units": "1"} == b["v_last_max"].attrs
    assert a["status"].values.tolist() == [["settled", "settled", "not_run"], ["not_run", "not_run", "settled"]]
    assert all(set(a[k].attrs) == {"long_name", "units"} for k in a.variables)


@pytest.mark.parametrize("name", ["value", "eps", "done", "v-last"])
def test_an_observable_cannot_take_a_reserved_or_odd_dataset_name(tmp_path, name):
    with pytest.raises(ValueError, match="observable"):
        SweepStore.create(tmp_path / "s.h5", Grid([0.1], [0.5]), name, RunSettings())
    assert not (tmp_path / "s.h5").exists()
