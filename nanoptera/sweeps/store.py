"""HDF5 store of a sweep: the grid as coordinates, a ``done`` mask, resumable.

Layout (netCDF-4-like, so ``xarray.open_dataset(path, engine="h5netcdf")`` reads it;
every 2-D dataset has the grid's two axes, ``(eps, nu)`` for the impact problem and
``(nu, c)`` for the stability chart, attached as HDF5 dimension scales)::

    /                 attrs: format="nanoptera-sweep", format_version, observable,
                      observable_description, the RunSettings fields (n_beads, n_plain,
                      v0, method, rtol, atol, dt, t_max), nanoptera_version, created,
                      sessions (how many sweep sessions have written to the file)
    /eps   (n_eps,)   float64 dimension scale (eps~ of eq. 32)
    /nu    (n_nu,)    float64 dimension scale (mass ratio)
                      (a chart: /nu and /c, the wave speed; attribute axes = "nu c")
    /<observable> (n_eps, n_nu) float64  the observable (e.g. /v_last_max), NaN where not done
    /done  (n_eps, n_nu) uint8    1 once the point is stored (written last)
    /status        int8     SimulationResult.status of the run (-128: not run)
    /n_rhs         int64    right-hand-side evaluations of the run
    /wall_s        float64  seconds the run took on its worker
    /cpu_s         float64  CPU seconds of the run (insensitive to competing load)
    /attempts      int32    how many times the point was computed and written
    /session       int32    which session (1, 2, ...) computed it (0: none)
    /computed_at   float64  UNIX time at which it was stored
    /<field>       the observable's other per-point values (``Observable.fields``; none
                   for the impact observables), e.g. the chart's /verdict (S16)

Every dataset has ``long_name`` and ``units`` attributes (``"1"``: dimensionless model
units; ``"s"`` for wall_s, cpu_s and computed_at, seconds since 1970-01-01 UTC).
The observable's dataset is named after it (format version 2); files of format
version 1 call it ``/value`` and are read (and resumed) as they are.

Safety
------
One writer at a time: a store opened for writing holds its :class:`WriterLock`
(``<file>.lock``, an OS lock the kernel drops when the process dies) until it is
closed; a second writer is refused with the first one's PID. A new file is written
under a temporary name and linked into place only if its name is still free, so
two concurrent creators cannot both succeed. Every dataset is chunked (one chunk
per ``eps`` row) with a Fletcher-32 checksum that HDF5 verifies on every read: a
damaged chunk raises :class:`StoreDamagedError` naming the dataset.
All datasets are allocated (written in full with fill values) when the file is
created, so later writes change raw data only (a rewritten chunk keeps its size and
place), never HDF5 metadata. A chunk is
written field by field, flushed, and only then marked ``done`` and flushed again:
a process killed at any moment leaves every finished chunk readable and at worst
recomputes the chunk it was writing. Stored points are never overwritten
(:meth:`SweepStore.write` refuses a point whose ``done`` is set).
"""
from __future__ import annotations

import dataclasses
import os
import time
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from nanoptera._storefile import StoreDamagedError, WriterLock, damaged, open_h5, publish_new
from nanoptera._validation import check_out_path
from nanoptera._version import __version__

from .grid import IMPACT_AXES, Axis, Grid
from .observables import OBSERVABLES, Observable, RunSettings

__all__ = ["SweepStore", "SweepData", "load"]

#: how to ask for an existing file to be continued (said when one is refused)
_RESUME_HINT = "pass --resume (resume=True) to continue it"

FORMAT = "nanoptera-sweep"
FORMAT_VERSION = 2

#: the key of the observable among the per-point fields (its dataset is named after the observable)
VALUE = "value"

#: per-point fields: name -> (dtype, fill value)
FIELDS = {
    "value": (np.float64, np.nan),
    "status": (np.int8, -128),
    "n_rhs": (np.int64, 0),
    "wall_s": (np.float64, np.nan),
    "cpu_s": (np.float64, np.nan),
    "attempts": (np.int32, 0),
    "session": (np.int32, 0),
    "computed_at": (np.float64, np.nan),
    "done": (np.uint8, 0),
}

#: fields a file written by an older version may lack
_OPTIONAL = ("cpu_s",)

_FIELD_DOCS = {
    "value": "the observable",
    "status": "PointStatus code (1 settled by event, 0 reached t_max, 2 computed, <0 failed, -128 not run)",
    "n_rhs": "right-hand-side evaluations",
    "wall_s": "wall-clock seconds of the run on its worker",
    "cpu_s": "CPU seconds of the run on its worker",
    "attempts": "number of times this point was computed and stored",
    "session": "sweep session that stored this point (0: none)",
    "computed_at": "UNIX time at which the point was stored",
    "done": "1 once the point is stored",
}

#: units of the fields (the model is dimensionless: kappa = 1, unit masses; "1" = model units)
_FIELD_UNITS = {"wall_s": "s", "cpu_s": "s", "computed_at": "s"}

#: names an observable's dataset cannot take
_RESERVED = frozenset(("eps", "nu", *FIELDS))


def value_dataset(observable: str, format_version: int = FORMAT_VERSION) -> str:
    """The name of the dataset holding ``observable`` in a file of ``format_version``.

    >>> value_dataset("v_last_max"), value_dataset("v_last_max", 1)
    ('v_last_max', 'value')
    """
    if int(format_version) < 2:
        return VALUE
    if observable in _RESERVED or not observable.isidentifier():
        raise ValueError(f"observable: {observable!r} cannot name a dataset of a sweep file "
                         f"(a Python identifier other than {', '.join(sorted(_RESERVED))})")
    return observable


def observable_units(observable: str) -> str:
    """The ``units`` of a registered observable (its ``units`` attribute; ``"1"``: model units)."""
    from .observables import OBSERVABLES

    return str(getattr(OBSERVABLES.get(observable), "units", "1"))


@dataclass(frozen=True)
class SweepData:
    """Everything a store holds, read into memory (2-D arrays have the grid's shape;
    ``fields``: the observable's other per-point values by name)."""

    path: Path
    grid: Grid
    observable: str
    settings: RunSettings
    value: np.ndarray
    done: np.ndarray
    status: np.ndarray
    n_rhs: np.ndarray
    wall_s: np.ndarray
    cpu_s: np.ndarray
    attempts: np.ndarray
    session: np.ndarray
    computed_at: np.ndarray
    sessions: int
    attrs: dict
    fields: dict = dataclasses.field(default_factory=dict)


@dataclass(frozen=True)
class _Spec:
    """What the store needs of an observable: its name, axes, settings type and extra fields."""

    name: str
    description: str = ""
    axes: tuple = IMPACT_AXES
    settings_type: type = RunSettings
    fields: tuple = ()

    @classmethod
    def of(cls, observable, description: str = "") -> "_Spec":
        """From an :class:`Observable` (its description unless ``description`` is given), or a name
        (of a registered observable, or a bare impact observable) with ``description``."""
        if isinstance(observable, Observable):
            obs, description = observable, description or observable.description
        else:
            obs = OBSERVABLES.get(str(observable))
        if obs is None:
            return cls(str(observable), description)
        return cls(obs.name, description, tuple(obs.axes), obs.settings_type, tuple(obs.fields))

    def axes_named(self, names, f: h5py.File) -> tuple:
        """The observable's axes if ``names`` are theirs, else axes of those names with no range."""
        if tuple(a.name for a in self.axes) == tuple(names):
            return self.axes
        return tuple(Axis(n, str(f[n].attrs.get("long_name", n)), -np.inf, np.inf, False, False) for n in names)


def _axis_names(attrs) -> tuple:
    names = tuple(str(attrs.get("axes", "eps nu")).split())
    if len(names) != 2:
        raise ValueError(f"axes attribute {attrs.get('axes')!r} does not name two axes")
    return names


class SweepStore:
    """An open sweep file; use :meth:`create`, :meth:`open` or :meth:`open_for_sweep`.

    Examples
    --------
    >>> import tempfile, os
    >>> from nanoptera.sweeps import Grid, RunSettings
    >>> p = os.path.join(tempfile.mkdtemp(), "s.h5")
    >>> with SweepStore.create(p, Grid([0.1, 0.2], [0.5]), "v_last_max", RunSettings()) as st:
    ...     st.pending().tolist()
    [0, 1]
    """

    def __init__(self, path, file: h5py.File, lock: WriterLock | None = None):
        self.path = Path(path)
        self._f = file
        self._lock = lock
        try:
            a = file.attrs
            if a.get("format") != FORMAT:
                raise StoreDamagedError(f"{self.path} is not a nanoptera sweep file (format attribute missing)")
            self.spec = _Spec.of(str(a["observable"]))
            self.observable = self.spec.name
            self.format_version = int(a.get("format_version", 1))
            axes = _axis_names(a)
            self._names = {k: k for k in (*FIELDS, *(x.name for x in self.spec.fields))}
            self._names[VALUE] = value_dataset(self.observable, self.format_version)
            # the observable's own fields are optional: a field added later reads as its fill value
            required = set(FIELDS) - set(_OPTIONAL)
            missing = [self._names[k] for k in self._names if self._names[k] not in file and k in required]
            missing = [k for k in axes if k not in file] + missing
            if missing:
                raise damaged(self.path, f"the sweep file lacks {', '.join(missing)}")
            self.grid = Grid(_read(file, axes[0]), _read(file, axes[1]), axes=self.spec.axes_named(axes, file))
            self.settings = self.spec.settings_type.from_attrs(a)
        except StoreDamagedError:
            self.close()
            raise
        except (OSError, KeyError, TypeError, RuntimeError, ValueError) as exc:
            self.close()
            raise damaged(self.path, "its grid or attributes cannot be read", exc) from None
        except BaseException:
            self.close()
            raise
        self.session = 0

    # ------------------------------------------------------------------ opening
    @classmethod
    def create(cls, path, grid: Grid, observable, settings, description: str = "") -> "SweepStore":
        """Create a new file (and its directory); refuses to touch an existing one.

        ``observable`` is an :class:`~nanoptera.sweeps.observables.Observable` or the name of one
        (its extra fields get datasets of their own); ``settings`` its settings object.
        """
        path = check_out_path("store", path, hint=_RESUME_HINT)
        lock = WriterLock(path)
        try:
            _write_new(path, grid, observable, settings, description)
            return cls(path, h5py.File(path, "r+"), lock)
        except BaseException:
            lock.release()
            raise

    @classmethod
    def open(cls, path, mode: str = "r") -> "SweepStore":
        """Open an existing file; ``mode="r+"`` holds its writer lock until :meth:`close`.

        Raises
        ------
        StoreBusyError
            ``mode="r+"`` while another live process writes the file.
        StoreDamagedError
            A damaged, truncated or foreign file.
        """
        path = Path(path)
        if not path.exists():
            raise ValueError(f"sweep file {path} does not exist")
        lock = WriterLock(path) if mode != "r" else None
        try:
            if lock is not None:  # validated read-only first: a damaged or foreign file is never written
                cls(path, open_h5(path, "r", kind="sweep file")).close()
            f = open_h5(path, mode, kind="sweep file")
        except BaseException:
            if lock is not None:
                lock.release()
            raise
        return cls(path, f, lock)

    @classmethod
    def open_for_sweep(cls, path, grid: Grid, observable, settings, *,
                       resume: bool, description: str = "") -> "SweepStore":
        """Create ``path``, or (``resume=True``) reopen it after checking it is the same sweep."""
        path = check_out_path("store", path, exist_ok=resume, hint=_RESUME_HINT)
        if not path.exists():
            return cls.create(path, grid, observable, settings, description)
        st = cls.open(path, mode="r+")
        try:
            st._check_same(grid, _Spec.of(observable).name, settings)
        except ValueError:
            st.close()
            raise
        return st

    def _check_same(self, grid: Grid, observable: str, settings) -> None:
        if observable != self.observable:
            raise ValueError(f"--resume: {self.path} holds observable {self.observable!r}, not {observable!r}")
        if grid.names != self.grid.names:
            raise ValueError(f"--resume: {self.path} holds a grid of ({', '.join(self.grid.names)}), "
                             f"not ({', '.join(grid.names)})")
        for name in grid.names:
            a, b = getattr(self.grid, name), getattr(grid, name)
            if a.shape != b.shape or not np.array_equal(a, b):
                raise ValueError(f"--resume: --{name} differs from the grid stored in {self.path}")
        if settings != self.settings:
            diff = [k for k, v in settings.as_attrs().items()
                    if not (v == self.settings.as_attrs()[k]
                            or (isinstance(v, float) and np.isnan(v) and np.isnan(self.settings.as_attrs()[k])))]
            raise ValueError(f"--resume: run settings {diff} differ from those stored in {self.path}")

    def close(self) -> None:
        """Close the file and give up its writer lock (idempotent)."""
        try:
            if self._f.id.valid:
                self._f.close()
        finally:
            if self._lock is not None:
                self._lock.release()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # ------------------------------------------------------------------ use
    def begin_session(self) -> int:
        """Count a new session (stored in the ``sessions`` attribute) and return its number."""
        n = int(self._f.attrs["sessions"]) + 1
        self._f.attrs["sessions"] = n
        self._f.flush()
        self.session = n
        return n

    def done_mask(self) -> np.ndarray:
        return _read(self._f, "done").astype(bool)

    def pending(self) -> np.ndarray:
        """Flat indices (inner axis fastest) of the points not yet stored, increasing."""
        return np.flatnonzero(~self.done_mask().ravel())

    @property
    def value_name(self) -> str:
        """The name of the dataset holding the observable (``observable``; ``"value"`` in old files)."""
        return self._names[VALUE]

    def described(self, key: str) -> dict[str, str]:
        """The ``long_name`` and ``units`` stored on the dataset of field ``key`` (or of an axis)."""
        name = self._names.get(key, key)
        a = self._f[name].attrs if name in self._f else {}
        extra = {x.name: x for x in self.spec.fields}
        if key in self.grid.names:
            default = (self.grid.axes[self.grid.names.index(key)].long_name, "1")
        elif key in extra:
            default = (extra[key].long_name, extra[key].units)
        elif key == VALUE:
            default = (self.observable, observable_units(self.observable))
        else:
            default = (_FIELD_DOCS[key], _FIELD_UNITS.get(key, "1"))
        return {"long_name": str(a.get("long_name", default[0])), "units": str(a.get("units", default[1]))}

    def write(self, indices, fields: dict) -> None:
        """Store finished points ``indices`` (flat) with per-point ``fields`` arrays.

        ``fields`` holds ``value`` (the observable), ``status``, ``n_rhs``, ``wall_s`` (and optionally
        ``cpu_s``); ``attempts``,
        ``session``, ``computed_at`` and ``done`` are maintained here. Raises
        ``RuntimeError`` if any point is already stored (stored data is never overwritten).
        """
        idx = np.asarray(indices, dtype=np.int64).ravel()
        if idx.size == 0:
            return
        if self.session == 0:
            raise RuntimeError("call begin_session() before writing")
        order = np.argsort(idx, kind="stable")
        idx = idx[order]
        if np.any(np.diff(idx) == 0):
            raise ValueError("write: duplicate point indices")
        n_nu = self.grid.inner.size
        done = self._f["done"]
        runs = _row_runs(idx, n_nu)
        for i, j0, j1, _ in runs:
            if np.any(done[i, j0:j1]):
                raise RuntimeError(f"refusing to overwrite stored point(s) in row {i} of {self.path}")
        now = time.time()
        f = self._f
        names = self._names
        dtypes = {k: FIELDS[k][0] for k in (VALUE, "status", "n_rhs", "wall_s", "cpu_s")}
        dtypes.update({x.name: np.dtype(x.dtype) for x in self.spec.fields})
        per_point = {k: np.asarray(fields[k])[order] for k in dtypes
                     if k in fields and names[k] in f}  # files written before cpu_s existed lack it
        for i, j0, j1, sl in runs:
            for k, v in per_point.items():
                f[names[k]][i, j0:j1] = v[sl].astype(dtypes[k])
            f["attempts"][i, j0:j1] = f["attempts"][i, j0:j1] + 1
            f["session"][i, j0:j1] = self.session
            f["computed_at"][i, j0:j1] = now
        f.flush()
        for i, j0, j1, _ in runs:
            done[i, j0:j1] = 1
        f.flush()

    def read(self) -> SweepData:
        f = self._f
        names = self._names
        arrays = {k: _read(f, names[k]) if names[k] in f else np.full(self.grid.shape, fill, dtype=dtype)
                  for k, (dtype, fill) in FIELDS.items()}
        arrays["done"] = arrays["done"].astype(bool)
        attrs = {k: (v.item() if hasattr(v, "item") else v) for k, v in f.attrs.items()}
        extra = {x.name: _read(f, x.name) if x.name in f else x.empty(self.grid.shape) for x in self.spec.fields}
        return SweepData(path=self.path, grid=self.grid, observable=self.observable,
                         settings=self.settings, sessions=int(f.attrs["sessions"]), attrs=attrs,
                         fields=extra, **arrays)


def _read(f: h5py.File, name: str) -> np.ndarray:
    try:
        return f[name][()]
    except OSError as exc:  # a Fletcher-32 mismatch or an unreadable chunk
        raise damaged(f.filename, f"dataset /{name} cannot be read", exc) from None


def _write_new(path: Path, grid: Grid, observable, settings, description: str = "") -> None:
    """Write a new store under a temporary name and link it to ``path`` if that is still free."""
    spec = _Spec.of(observable, description)
    value_name = value_dataset(spec.name)
    for x in spec.fields:
        if x.name in _RESERVED or x.name in (value_name, *grid.names):
            raise ValueError(f"observable {spec.name!r}: its field {x.name!r} cannot name a dataset of a sweep file")
    tmp = path.with_name(path.name + f".creating-{os.getpid()}")
    with h5py.File(tmp, "w") as f:  # default libver: a killed writer leaves no "open for write" flag
        f.attrs["format"] = FORMAT
        f.attrs["format_version"] = FORMAT_VERSION
        f.attrs["observable"] = spec.name
        f.attrs["observable_description"] = spec.description
        f.attrs["axes"] = " ".join(grid.names)
        for k, v in settings.as_attrs().items():
            f.attrs[k] = v
        f.attrs["nanoptera_version"] = __version__
        f.attrs["created"] = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
        f.attrs["sessions"] = 0
        scales = []
        for axis, values in zip(grid.axes, (grid.outer, grid.inner)):
            d = f.create_dataset(axis.name, data=np.asarray(values, dtype=np.float64), chunks=values.shape,
                                 fletcher32=True)
            d.attrs["long_name"] = axis.long_name
            d.attrs["units"] = "1"
            d.make_scale(axis.name)
            scales.append(d)
        described = f"{spec.name}: {spec.description}" if spec.description else spec.name
        columns = [(value_name if name == VALUE else name, dtype, fill,
                    described if name == VALUE else _FIELD_DOCS[name],
                    observable_units(spec.name) if name == VALUE else _FIELD_UNITS.get(name, "1"))
                   for name, (dtype, fill) in FIELDS.items()]
        columns += [(x.name, np.dtype(x.dtype), x.fill, x.long_name, x.units) for x in spec.fields]
        for name, dtype, fill, long_name, units in columns:
            d = f.create_dataset(name, data=np.full(grid.shape, fill, dtype=dtype),
                                 fillvalue=fill, chunks=(1, grid.shape[1]), fletcher32=True)
            d.attrs["long_name"] = long_name
            d.attrs["units"] = units
            d.dims[0].attach_scale(scales[0])
            d.dims[1].attach_scale(scales[1])
    try:
        publish_new(tmp, path)  # the file appears complete or not at all, and never replaces one
    except FileExistsError:
        raise ValueError(f"store {str(path)!r} already exists (created by a concurrent sweep); "
                         f"{_RESUME_HINT}") from None


def _row_runs(sorted_idx: np.ndarray, n_nu: int):
    """Split sorted flat indices into (row, j0, j1, slice into sorted_idx) runs of consecutive j."""
    runs = []
    start = 0
    n = sorted_idx.size
    for k in range(1, n + 1):
        if k == n or sorted_idx[k] != sorted_idx[k - 1] + 1 or sorted_idx[k] % n_nu == 0:
            i, j0 = divmod(int(sorted_idx[start]), n_nu)
            runs.append((i, j0, j0 + (k - start), slice(start, k)))
            start = k
    return runs


def load(path) -> SweepData:
    """Read a sweep file into memory."""
    with SweepStore.open(path) as st:
        return st.read()
