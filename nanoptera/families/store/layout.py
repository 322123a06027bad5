"""How a branch is laid out in a family file: the schema, the groups and their datasets.

A branch is the group ``/branches/<name>`` with three subgroups of columns that grow one row
at a time: ``records`` (one row per point), ``solutions`` (one per stored solution) and
``special`` (one per located special point); each subgroup's ``committed`` counter says how
many rows are complete (see :mod:`.reader` and :mod:`.writer`).  Every numeric dataset has a
Fletcher-32 checksum per chunk; the string columns of a row are covered by a CRC-32 column.
The layout is documented in ``docs/families.md``.
"""
from __future__ import annotations

import zlib
from typing import Iterable, Mapping

import h5py
import numpy as np

from nanoptera._storefile import TEXT_CRC, damaged
from nanoptera._version import __version__

from ..status import TraceStatus
from .branch import StoredBranch
from .codec import set_attrs

__all__ = ["SCHEMA", "SPECIAL_EXTRA", "check_branch_name", "create_columns", "create_counter", "empty_special",
           "attach_scales", "write_whole", "init_file", "text_crc", "check_text_crc"]

SCHEMA = "nanoptera.families/1"
STR = h5py.string_dtype()

#: float columns every special point has besides the record columns and parameters
SPECIAL_EXTRA = ("tolerance_reached", "test_value", "tangent_p")


def check_branch_name(name) -> str:
    """Return ``name`` if it can name a branch: a non-empty string without ``/`` (no nesting).

    Examples
    --------
    >>> check_branch_name("nu_c=1")
    'nu_c=1'
    """
    if not isinstance(name, str) or not name or "/" in name or name in (".", "..") or name != name.strip():
        raise ValueError(f"name must be a non-empty branch name without '/' or surrounding spaces; got {name!r}")
    return name


def create_columns(g: h5py.Group, columns: Mapping[str, np.ndarray], *, chunk_rows: int,
                    scales: Mapping[str, h5py.Dataset] | None = None) -> dict[str, h5py.Dataset]:
    """One resizable dataset per column, each with a Fletcher-32 checksum per chunk; string
    columns (which HDF5 cannot filter) are covered by a ``text_crc32`` column instead."""
    out = {}
    columns = {k: (np.array([str(x) for x in np.asarray(v)], dtype=object) if np.asarray(v).dtype.kind in "USO"
                   else np.asarray(v)) for k, v in columns.items()}
    texts = sorted(k for k, v in columns.items() if v.dtype == object)
    if texts:
        n = len(columns[texts[0]])
        columns[TEXT_CRC] = np.array([text_crc([columns[k][i] for k in texts]) for i in range(n)], np.uint32)
    for key, value in columns.items():
        tail = value.shape[1:]
        chunks = (1, *tail) if tail else (chunk_rows,)
        text = value.dtype == object
        out[key] = g.create_dataset(key, data=value, maxshape=(None, *tail), chunks=chunks,
                                    dtype=STR if text else value.dtype, fletcher32=not text)
    out["committed"] = create_counter(g, len(next(iter(columns.values()))) if columns else 0)
    return out


def text_crc(values) -> int:
    """CRC-32 of one row's string columns (in the order of their names)."""
    return zlib.crc32("\x1f".join(str(v) for v in values).encode())


def check_text_crc(group: h5py.Group, out: dict[str, np.ndarray]) -> None:
    """Verify (and drop from ``out``) the ``text_crc32`` column of a group read into ``out``."""
    crc = out.pop(TEXT_CRC, None)
    if crc is None:
        return
    texts = sorted(k for k, v in out.items() if v.dtype == object)
    for i, c in enumerate(crc):
        if text_crc([out[k][i] for k in texts]) != int(c):
            raise damaged(group.file.filename, f"the strings of row {i} of {group.name} "
                                               f"({', '.join(texts)}) fail their CRC-32")


def create_counter(g: h5py.Group, n: int) -> h5py.Dataset:
    """The ``committed`` counter of a group (chunked so that it carries a checksum too)."""
    return g.create_dataset("committed", data=np.array([n], dtype=np.int64), chunks=(1,), fletcher32=True)


def empty_special(columns: Iterable[str], n_u: int | None = None) -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {"kind": np.zeros(0, STR), "name": np.zeros(0, STR),
                                  "data": np.zeros(0, STR), "point": np.zeros(0, np.int64)}
    for k in columns:
        out.setdefault(k, np.zeros(0))
    if n_u:
        out["u"] = np.zeros((0, n_u))
        out["tangent_u"] = np.zeros((0, n_u))
    return out


def attach_scales(ds: Mapping[str, h5py.Dataset], param: str) -> None:
    ds["point"].make_scale("point")
    ds[param].make_scale(param)
    for key, d in ds.items():
        if key in ("committed", "point", param):
            continue  # a dimension scale cannot carry scales itself
        d.dims[0].attach_scale(ds["point"])
        d.dims[0].attach_scale(ds[param])


def write_whole(f: h5py.File, b: StoredBranch) -> h5py.Group:
    """Write a complete branch in one go (no SWMR)."""
    g = f["branches"].create_group(b.name)
    attrs = dict(b.attrs)
    attrs.update(param=b.param, status=TraceStatus.of_branch(b.status).value, message=str(b.message))
    attrs.setdefault("complete", b.status != StoredBranch.INTERRUPTED)
    set_attrs(g, attrs)
    n = b.n_points
    rec = {"point": np.arange(n, dtype=np.int64), **{k: np.asarray(v, float) for k, v in b.records.items()}}
    ds = create_columns(g.create_group("records"), rec, chunk_rows=256)
    attach_scales(ds, b.param)
    if b.solutions:
        create_columns(g.create_group("solutions"), b.solutions, chunk_rows=64)
    else:
        create_counter(g.create_group("solutions"), 0)
    if b.special:
        create_columns(g.create_group("special"), b.special, chunk_rows=64)
    else:
        create_columns(g.create_group("special"), empty_special([*b.records, *SPECIAL_EXTRA]), chunk_rows=64)
    return g


def init_file(f: h5py.File) -> None:
    if "schema" not in f.attrs:
        f.attrs["schema"] = SCHEMA
        f.attrs["nanoptera_version"] = __version__
    if "branches" not in f:
        f.create_group("branches")
