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
from .codec import encode_json, get_attrs, set_attrs
from .layout import (ROW_DIM, SPECIAL_EXTRA, check_branch_name, create_group, empty_special, init_file, text_crc,
                     write_whole)
from .reader import committed_rows, list_branches, read_branch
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
        repair_locked(path, upgrade=True)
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
        Continuation parameter (a record column; the other columns name it in ``coordinates``).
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
        repair_locked(self.path, upgrade=True)
        self._f = h5py.File(self.path, "a", libver="latest")
        init_file(self._f)
        self._ds: dict[str, dict[str, h5py.Dataset]] = {}
        self._rows: dict[str, int] = {}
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
            self._grid = get_attrs(g).get("grid") or {}
            if "records" in g and "point" in g["records"]:
                self._bind()
        else:
            self._g = self._f["branches"].create_group(self.name)
            a = dict(attrs or {})
            a.setdefault("created", _now())
            a.setdefault("nanoptera_version", __version__)
            a.update(param=self.param, status=StoredBranch.INTERRUPTED.value, message="running", complete=False)
            set_attrs(self._g, a)
            self._grid = a.get("grid") if isinstance(a.get("grid"), Mapping) else {}
        self._f.flush()

    # -- structure -----------------------------------------------------------------
    def _bind(self) -> None:
        for kind in ROW_DIM:
            group = self._g[kind]
            self._ds[kind] = {k: d for k, d in group.items() if d.maxshape[0] is None}
            self._rows[kind] = committed_rows(group)
        # a solution or special point committed after the last committed record (a writer that
        # raised between the two) is not part of the branch, as readers see it: written again
        n = self._rows["records"]
        for kind in ("solutions", "special"):
            after = np.flatnonzero(self._ds[kind]["point"][:self._rows[kind]] >= n)
            if len(after):
                self._rows[kind] = int(after[0])
        if not self._f.swmr_mode:
            self._f.swmr_mode = True

    def _create(self, record: Mapping[str, float], u, profiles) -> None:
        sol: dict[str, np.ndarray] = {"point": np.zeros(0, np.int64)}
        if u is not None:
            sol["u"] = np.zeros((0, np.size(u)))
        for key, arr in (profiles or {}).items():
            sol[key] = np.zeros((0, np.size(arr)))
        n_u = np.size(u) if u is not None and self._special_solutions else None
        special = empty_special([*record, *self._special_columns, *SPECIAL_EXTRA], n_u)
        for kind, columns in (("records", {k: np.zeros(0) for k in record}), ("solutions", sol), ("special", special)):
            create_group(self._g, kind, columns, param=self.param, grid=self._grid)
        self._f.flush()
        self._bind()

    def _append_row(self, kind: str, row: Mapping[str, Any]) -> None:
        ds, dim, n = self._ds[kind], ROW_DIM[kind], self._rows[kind]
        row = {k: v for k, v in row.items() if k != dim}
        if TEXT_CRC in ds:
            row[TEXT_CRC] = text_crc([row.get(k, "") for k in sorted(ds) if ds[k].dtype.kind == "O"])
        columns = set(ds) - {dim}
        missing, extra = columns - set(row), set(row) - columns
        if missing or extra:
            raise ValueError(f"{kind} columns must be {sorted(columns)}; "
                             f"missing {sorted(missing)}, unexpected {sorted(extra)}")
        for key, value in row.items():
            d = ds[key]
            d.resize((n + 1, *d.shape[1:]))
            d[n] = value
        # the whole file (raw data, chunk index, global heap of the strings) reaches the OS
        # before the row index that makes the row visible
        self._f.flush()
        ds[dim].resize((n + 1,))
        ds[dim][n] = n
        self._f.flush()
        self._rows[kind] = n + 1

    # -- public --------------------------------------------------------------------
    @property
    def n_points(self) -> int:
        return self._rows.get("records", 0)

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
        if u is not None or profiles:
            row: dict[str, Any] = {"point": i}
            if u is not None:
                row["u"] = np.asarray(u, float).ravel()
            for key, arr in (profiles or {}).items():
                row[key] = np.asarray(arr, float).ravel()
            self._append_row("solutions", row)
        self._append_row("records", record)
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
            if k in row or k in (ROW_DIM["special"], TEXT_CRC):
                continue
            if k in ("u", "tangent_u"):
                v = u if k == "u" else tangent_u
                row[k] = np.full(d.shape[1:], np.nan) if v is None else np.asarray(v, float).ravel()
            else:
                row[k] = float(values.get(k, np.nan))
        self._append_row("special", row)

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
