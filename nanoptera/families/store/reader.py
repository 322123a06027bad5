"""Reading a family file: the committed rows of each branch, also while a writer runs.

A reader opens a file that a live or killed writer holds in SWMR mode and slices every
dataset of a group to the group's committed row count, so that it never sees a row that
was being written.  Whatever HDF5 cannot read, or a checksum that fails, is reported as
:class:`~nanoptera._storefile.StoreDamagedError`.
"""
from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np

from nanoptera._storefile import damaged, open_h5

from ..status import TraceStatus
from .branch import StoredBranch
from .codec import get_attrs
from .layout import LEGACY_COUNTER, LEGACY_SCHEMA, ROW_DIM, check_text_crc

__all__ = ["list_branches", "read_branch", "open_read", "committed_rows", "file_schema"]


def open_read(path) -> h5py.File:
    """Open for reading, also a file whose writer is running or was killed.

    Raises
    ------
    StoreDamagedError
        A file that is not HDF5, or that HDF5 cannot open (truncated, damaged).
    """
    try:
        return h5py.File(path, "r")
    except OSError as exc:
        # a file that a writer holds open (or that a killed writer left flagged "open for
        # write") is read in SWMR mode; any other failure is damage (in SWMR mode HDF5 would
        # retry its reads of a truncated file for minutes)
        text = str(exc)
        if not ("unable to lock file" in text or "already open for write" in text):
            return open_h5(path, "r", kind="family file")
        return open_h5(path, "r", kind="family file", swmr=True, locking=False)


def committed_rows(group: h5py.Group, datasets: dict[str, h5py.Dataset] | None = None) -> int:
    """How many rows of ``group`` are complete (``datasets``: its datasets, if already opened).

    No dataset of the group is shorter, and row ``i`` is complete where the group's row
    dimension scale reads ``i`` (written after the row's data); in files of the first schema
    the group's ``committed`` counter says it.
    """
    datasets = dict(group.items()) if datasets is None else datasets
    growing = {k: d for k, d in datasets.items() if isinstance(d, h5py.Dataset) and d.maxshape[0] is None}
    n = min((d.shape[0] for d in growing.values()), default=0)
    if LEGACY_COUNTER in datasets:
        return min(n, int(datasets[LEGACY_COUNTER][0]))
    rows = growing[ROW_DIM[group.name.rsplit("/", 1)[1]]][:n]
    short = np.flatnonzero(rows != np.arange(n))
    return int(short[0]) if len(short) else n


def _read_columns(group: h5py.Group) -> dict[str, np.ndarray]:
    datasets = dict(group.items())
    swmr = group.file.swmr_mode
    for ds in datasets.values():
        if swmr:  # a file a writer holds: its datasets as they are now
            ds.refresh()
    try:
        n = committed_rows(group, datasets)
    except (OSError, KeyError) as exc:
        raise damaged(group.file.filename, f"the committed rows of {group.name} cannot be read", exc) from None
    out = {}
    skip = LEGACY_COUNTER if LEGACY_COUNTER in datasets else ROW_DIM[group.name.rsplit("/", 1)[1]]
    for key, ds in datasets.items():
        if key == skip or ds.maxshape[0] is not None:
            continue
        try:
            if ds.dtype.kind == "O" or h5py.check_string_dtype(ds.dtype) is not None:
                a = np.array([x.decode() if isinstance(x, bytes) else str(x) for x in ds[:n]], dtype=object)
            else:
                a = ds[:n]
        except (OSError, UnicodeDecodeError) as exc:  # a Fletcher-32 mismatch, an unreadable chunk
            raise damaged(group.file.filename, f"dataset {ds.name} cannot be read", exc) from None
        out[key] = a
    check_text_crc(group, out)
    return out


def file_schema(path) -> str:
    """The schema of the family file ``path`` (the first one where the file does not say)."""
    with open_read(path) as f:
        value = f.attrs.get("schema", LEGACY_SCHEMA)
    return value.decode() if isinstance(value, bytes) else str(value)


def list_branches(path) -> list[str]:
    """Names of the branches stored in ``path`` (empty if the file does not exist)."""
    if not Path(path).exists():
        return []
    with open_read(path) as f:
        try:
            return sorted(f["branches"].keys()) if "branches" in f else []
        except (OSError, RuntimeError, KeyError) as exc:
            raise damaged(path, "the list of branches cannot be read", exc) from None


def read_branch(path, name: str | None = None) -> StoredBranch:
    """Read the committed part of one branch (the only one when ``name`` is None).

    Raises
    ------
    ValueError
        If ``path`` is no file, or holds no branch called ``name`` (the message lists those it holds).
    """
    if not Path(path).is_file():
        raise ValueError(f"path must be an existing family file (.h5); got {str(path)!r}")
    try:
        return _read_branch(path, name)
    except (OSError, RuntimeError, KeyError, json.JSONDecodeError) as exc:  # the structure is damaged
        raise damaged(path, f"branch {name!r} cannot be read", exc) from None


def _read_branch(path, name: str | None) -> StoredBranch:
    with open_read(path) as f:
        names = sorted(f["branches"].keys()) if "branches" in f else []
        if name is None:
            if len(names) != 1:
                raise ValueError(f"name must be one of {names} for {path}; got None")
            name = names[0]
        if name not in names:
            raise ValueError(f"name must be one of {names} for {path}; got {name!r}")
        g = f["branches"][name]
        attrs = get_attrs(g)
        records = _read_columns(g["records"]) if "records" in g else {}
        records.pop("point", None)
        solutions = _read_columns(g["solutions"]) if "solutions" in g else {}
        special = _read_columns(g["special"]) if "special" in g else {}
    param = attrs.pop("param")
    message = str(attrs.pop("message", ""))
    status = TraceStatus.from_stored(attrs.pop("status", StoredBranch.INTERRUPTED), message)
    if not records:
        records = {param: np.zeros(0)}
    n = len(records[param])
    if not attrs.get("complete", False):
        status = StoredBranch.INTERRUPTED
        message = f"interrupted after point {n - 1}: the writer never closed the branch (killed, or still running)"
    # a solution or special point whose record never got committed is not part of the branch
    for cols in (solutions, special):
        if cols and "point" in cols:
            keep = cols["point"] < n
            if not keep.all():
                for key in list(cols):
                    cols[key] = cols[key][keep]
    return StoredBranch(name=name, param=param, records=records, solutions=solutions,
                        special=special, attrs=attrs, status=status, message=message)
