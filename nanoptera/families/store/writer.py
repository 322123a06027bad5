"""Writing a family file: :class:`BranchWriter` (point by point) and :func:`write_branch`.

One writer at a time holds a file (:class:`~nanoptera._storefile.WriterLock`).  A
:class:`BranchWriter` appends in SWMR mode (``libver="latest"``): each row's data first,
a flush, then the group's ``committed`` counter, a flush, so that a process killed at
any moment leaves every earlier row readable.  A file left open by a killed writer is
repaired (:func:`.rewrite.repair`) before it is written again.
"""
from __future__ import annotations

import datetime as _dt
from pathlib import Path
from typing import Any, Iterable, Mapping

import h5py
import numpy as np

from nanoptera._storefile import TEXT_CRC, WriterLock
from nanoptera._version import __version__

from ..status import TraceStatus
from .branch import BranchExistsError, StoredBranch
from .codec import encode_json, set_attrs
from .layout import (SPECIAL_EXTRA, attach_scales, check_branch_name, create_columns, empty_special, init_file,
                     text_crc, write_whole)
from .reader import list_branches, read_branch
from .rewrite import atomic_rewrite, repair_locked

__all__ = ["BranchWriter", "write_branch"]


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def write_branch(path, branch: StoredBranch, *, overwrite: bool = False) -> None:
    """Store a complete branch in ``path`` (created if missing).

    Raises
    ------
    BranchExistsError
        If ``path`` already holds a branch of that name and ``overwrite`` is False.
    """
    path = Path(path)
    check_branch_name(branch.name)
    with WriterLock(path):
        existing = list_branches(path)
        if branch.name in existing:
            if not overwrite:
                raise BranchExistsError(f"branch {branch.name!r} already exists in {path}; pass overwrite=True "
                                        f"(--overwrite) to replace it")
            atomic_rewrite(path, [read_branch(path, n) for n in existing if n != branch.name] + [branch])
            return
        if not path.exists():
            atomic_rewrite(path, [branch], new=True)
            return
        repair_locked(path)
        with h5py.File(path, "a", libver="latest") as f:
            init_file(f)
            write_whole(f, branch)


class BranchWriter:
    """Append a branch point by point, crash-safely (SWMR, flush per point).

    Parameters
    ----------
    path : path-like
        The HDF5 file (created if missing; other branches in it are kept).
    name : str
        Branch group name.
    param : str
        Continuation parameter (a record column, also a dimension scale).
    attrs : mapping
        Branch attributes (lattice, grid, box_phase, tolerances, command, ...).
    overwrite : bool
        Replace an existing branch of that name (otherwise ``BranchExistsError``).
    special_columns : iterable of str
        Float columns of special points besides the record columns and :data:`SPECIAL_EXTRA`.
    special_solutions : bool
        Store the solution and tangent of each special point (``special/u``, ``special/tangent_u``).
    resume : bool
        Append to an existing branch of that name instead (its ``complete`` flag is
        cleared until :meth:`close`).

    Examples
    --------
    >>> import tempfile, os
    >>> p = os.path.join(tempfile.mkdtemp(), "f.h5")
    >>> with BranchWriter(p, "b", param="nu") as w:
    ...     w.append({"nu": 0.1, "amplitude": 1.0}, u=np.zeros(4))   # the index of the point
    ...     w.close(0, "done")
    0
    >>> read_branch(p, "b").records["nu"]
    array([0.1])
    """

    def __init__(self, path, name: str, *, param: str, attrs: Mapping[str, Any] | None = None,
                 overwrite: bool = False, resume: bool = False, special_columns: Iterable[str] = (),
                 special_solutions: bool = False):
        self.path = Path(path)
        self._special_solutions = bool(special_solutions)
        self._special_columns = tuple(special_columns)
        self.name = check_branch_name(str(name))
        self.param = str(param)
        self._closed = True
        self._lock = WriterLock(self.path)  # one writer per file, held until close()/abandon()
        try:
            self._open(attrs, overwrite=overwrite, resume=resume)
        except BaseException:
            self._lock.release()
            raise
        self._closed = False

    def _open(self, attrs, *, overwrite: bool, resume: bool) -> None:
        existing = list_branches(self.path)
        if self.name in existing and not resume:
            if not overwrite:
                raise BranchExistsError(f"branch {self.name!r} already exists in {self.path}; use "
                                        f"overwrite=True (--overwrite) to replace it or resume=True (--resume)")
            atomic_rewrite(self.path, [read_branch(self.path, n) for n in existing if n != self.name])
        elif resume and self.name not in existing:
            raise ValueError(f"name must be one of {existing} to resume in {self.path}; got {self.name!r}")
        repair_locked(self.path)
        self._f = h5py.File(self.path, "a", libver="latest")
        init_file(self._f)
        self._ds: dict[str, dict[str, h5py.Dataset]] = {}
        if resume:
            g = self._f["branches"][self.name]
            stored_param = str(g.attrs["param"])
            if stored_param != self.param:
                self._f.close()
                raise ValueError(f"param must be {stored_param!r} to resume {self.name!r}; got {self.param!r}")
            self._g = g
            g.attrs["complete"] = False
            g.attrs["status"] = StoredBranch.INTERRUPTED.value
            g.attrs["message"] = "running"
            if attrs:
                set_attrs(g, {k: v for k, v in attrs.items() if k not in ("created",)})
            if "records" in g and "point" in g["records"]:
                self._bind()
        else:
            self._g = self._f["branches"].create_group(self.name)
            a = dict(attrs or {})
            a.setdefault("created", _now())
            a.setdefault("nanoptera_version", __version__)
            a.update(param=self.param, status=StoredBranch.INTERRUPTED.value, message="running", complete=False)
            set_attrs(self._g, a)
        self._f.flush()

    # -- structure -----------------------------------------------------------------
    def _bind(self) -> None:
        for grp in ("records", "solutions", "special"):
            self._ds[grp] = {k: d for k, d in self._g[grp].items()}
        if not self._f.swmr_mode:
            self._f.swmr_mode = True

    def _create(self, record: Mapping[str, float], u, profiles) -> None:
        g = self._g
        rec = {"point": np.zeros(0, np.int64), **{k: np.zeros(0) for k in record}}
        ds = create_columns(g.create_group("records"), rec, chunk_rows=256)
        attach_scales(ds, self.param)
        sol: dict[str, np.ndarray] = {"point": np.zeros(0, np.int64)}
        if u is not None:
            sol["u"] = np.zeros((0, np.size(u)))
        for key, arr in (profiles or {}).items():
            sol[key] = np.zeros((0, np.size(arr)))
        create_columns(g.create_group("solutions"), sol, chunk_rows=64)
        cols = [*record, *self._special_columns, *SPECIAL_EXTRA]
        create_columns(g.create_group("special"), empty_special(cols, np.size(u) if u is not None and self._special_solutions else None),
                        chunk_rows=64)
        self._f.flush()
        self._bind()

    @staticmethod
    def _append_rows(ds: Mapping[str, h5py.Dataset], row: Mapping[str, Any]) -> None:
        n = int(ds["committed"][0])
        if TEXT_CRC in ds:
            row = {**row, TEXT_CRC: text_crc([row.get(k, "") for k in sorted(ds) if ds[k].dtype.kind == "O"])}
        missing = set(ds) - set(row) - {"committed"}
        extra = set(row) - set(ds)
        if missing or extra:
            raise ValueError(f"record columns must be {sorted(set(ds) - {'committed'})}; "
                             f"missing {sorted(missing)}, unexpected {sorted(extra)}")
        for key, value in row.items():
            d = ds[key]
            d.resize((n + 1, *d.shape[1:]))
            d[n] = value
        # the whole file (raw data, chunk index, global heap of the strings) reaches the OS
        # before the counter that makes the row visible
        ds["committed"].file.flush()
        ds["committed"][0] = n + 1
        ds["committed"].file.flush()

    # -- public --------------------------------------------------------------------
    @property
    def n_points(self) -> int:
        return int(self._ds["records"]["committed"][0]) if "records" in self._ds else 0

    def append(self, record: Mapping[str, float], *, u=None, profiles: Mapping[str, np.ndarray] | None = None) -> int:
        """Append one point (and, if given, its solution); returns its index."""
        if self._closed:
            raise ValueError("writer is closed")
        record = {k: float(v) for k, v in record.items()}
        if self.param not in record:
            raise ValueError(f"record must contain the continuation parameter {self.param!r}")
        if "records" not in self._ds:
            self._create(record, u, profiles)
        i = self.n_points
        sol = self._ds["solutions"]
        if u is not None or profiles:
            row: dict[str, Any] = {"point": i}
            if u is not None:
                row["u"] = np.asarray(u, float).ravel()
            for key, arr in (profiles or {}).items():
                row[key] = np.asarray(arr, float).ravel()
            self._append_rows(sol, row)
        self._append_rows(self._ds["records"], {"point": i, **record})
        return i

    def add_special(self, kind: str, point: int, values: Mapping[str, float], *, name: str | None = None,
                    u=None, tangent_u=None, data: Mapping[str, Any] | None = None) -> None:
        """Store one located special point.

        ``values`` gives the float columns (record columns, parameters, ``tolerance_reached``,
        ``test_value``, ``tangent_p``; missing ones are NaN); ``data`` is stored as JSON
        (arrays kept as arrays).
        """
        if "special" not in self._ds:
            raise ValueError("add_special needs at least one appended point")
        ds = self._ds["special"]
        row: dict[str, Any] = {"kind": str(kind), "name": str(name or kind), "point": int(point),
                               "data": encode_json(data or {})}
        for k, d in ds.items():
            if k in row or k == "committed":
                continue
            if k in ("u", "tangent_u"):
                v = u if k == "u" else tangent_u
                row[k] = np.full(d.shape[1:], np.nan) if v is None else np.asarray(v, float).ravel()
            else:
                row[k] = float(values.get(k, np.nan))
        self._append_rows(ds, row)

    def close(self, status: TraceStatus = TraceStatus.STEPS_DONE, message: str = "") -> None:
        """Mark the branch complete with its status and message, and close the file."""
        if self._closed:
            return
        self._closed = True
        try:
            self._f.close()
            with h5py.File(self.path, "a", libver="latest") as f:
                g = f["branches"][self.name]
                g.attrs["status"] = TraceStatus.of_branch(status).value
                g.attrs["message"] = str(message)
                g.attrs["complete"] = True
        finally:
            self._lock.release()

    def abandon(self) -> None:
        """Close without marking the branch complete (it reads back as interrupted)."""
        if not self._closed:
            self._closed = True
            try:
                self._f.close()
            finally:
                self._lock.release()

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self.close(0, "")
        else:
            self.abandon()
        return False
