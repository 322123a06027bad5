"""How a branch is laid out in a family file: the schema, the groups and their datasets.

A branch is the group ``/branches/<name>`` with three subgroups of columns that grow one row
at a time: ``records`` (one row per point), ``solutions`` (one per stored solution) and
``special`` (one per located special point).  Each subgroup is a netCDF-style group that
``xarray.open_dataset(path, group="branches/<name>/records")`` reads as it is:

* its row dimension (``point``, ``solution``, ``special``: :data:`ROW_DIM`) is an HDF5
  dimension scale holding ``0, 1, ..., n-1``, attached to axis 0 of every column; the value
  ``i`` of row ``i`` is written last, after the row's data has reached the file, so it
  marks the row committed (a row whose index does not read ``i`` is not);
* 2-D columns have a second, fixed dimension scale (``unknown`` for ``u``, ``node`` for the
  profiles ``xi``, ``R``, ``S``: :data:`INNER_DIM`);
* every dataset has ``long_name`` and ``units`` (:mod:`.meta`); the record columns name the
  continuation parameter in ``coordinates``, the profiles name ``xi``.

Every numeric dataset has a Fletcher-32 checksum per chunk; the string columns of a row are
covered by its ``text_crc32`` column.  Files of the first schema (``nanoptera.families/1``)
(:data:`LEGACY_SCHEMA`) count the committed rows of a group in a ``committed`` dataset
instead and have no row scale in ``solutions`` and ``special``; they are read as they are and
rewritten in this schema before a writer appends to them.  The layout is
documented in ``docs/families.md``.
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
from .meta import described, describe, profile_note, profile_stride, unknowns_text

__all__ = ["SCHEMA", "LEGACY_SCHEMA", "LEGACY_COUNTER", "ROW_DIM", "INNER_DIM", "SPECIAL_EXTRA", "check_branch_name",
           "create_group", "empty_special", "write_whole", "init_file", "text_crc", "check_text_crc"]

SCHEMA = "nanoptera.families/2"
#: the first schema (read as it is; rewritten in :data:`SCHEMA` before a writer appends)
LEGACY_SCHEMA = "nanoptera.families/1"
#: the dataset that counts a group's committed rows in files of the first schema
LEGACY_COUNTER = "committed"
#: the row dimension of each group (a dimension scale; its value i, written last, commits row i)
ROW_DIM = {"records": "point", "solutions": "solution", "special": "special"}
#: the second dimension of the 2-D columns
INNER_DIM = {"u": "unknown", "tangent_u": "unknown", "xi": "node", "R": "node", "S": "node"}
_CHUNK_ROWS = {"records": 256, "solutions": 64, "special": 64}
STR = h5py.string_dtype()

#: float columns every special point has besides the record columns and parameters
SPECIAL_EXTRA = ("tolerance_reached", "test_value", "tangent_p")

_ROOT_COMMENT = ("nanoptera family file: one group per branch under /branches; each branch's records, "
                 "solutions and special points are netCDF-style groups, e.g. "
                 "xarray.open_dataset(path, group='branches/<name>/records', engine='h5netcdf')")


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


def _as_column(value) -> np.ndarray:
    a = np.asarray(value)
    return np.array([str(x) for x in a], dtype=object) if a.dtype.kind in "USO" else a


def _column_attrs(kind: str, key: str, columns: Mapping[str, np.ndarray], param: str, grid: Mapping) -> dict:
    attrs = describe(key)
    if kind == "special" and key not in ("kind", "name", "data", "point", TEXT_CRC):
        attrs = described(f"{attrs['long_name']} at the located special point", attrs["units"])
    elif kind == "special" and key == "point":
        attrs = describe("special_point")
    elif kind == "solutions" and key == "point":
        attrs = describe("point_of_solution")
    if kind == "records" and key != param:
        attrs["coordinates"] = param
    if key in ("R", "S") and "xi" in columns:
        attrs["coordinates"] = "xi"
    if key == "u":
        n_u = columns[key].shape[1]
        n_prof = next((v.shape[1] for k, v in columns.items() if INNER_DIM.get(k) == "node"), None)
        attrs["layout"] = unknowns_text(dict(grid), n_u)
        note = profile_note(n_u, n_prof, profile_stride(dict(grid), n_prof) if n_prof else None)
        if note:
            attrs["note"] = note
    return attrs


def _inner_scale(g: h5py.Group, dim: str, size: int, grid: Mapping) -> h5py.Dataset:
    if dim in g:
        return g[dim]
    stride = (profile_stride(dict(grid), size) or 1) if dim == "node" else 1
    d = g.create_dataset(dim, data=stride * np.arange(size, dtype=np.int64), chunks=(max(size, 1),), fletcher32=True)
    d.make_scale(dim)
    d.attrs.update(describe(dim))
    return d


def create_group(branch: h5py.Group, kind: str, columns: Mapping[str, np.ndarray], *, param: str,
                 grid: Mapping | None = None) -> dict[str, h5py.Dataset]:
    """Create the group ``kind`` (``records``, ``solutions``, ``special``) of ``branch`` with
    ``columns`` as its first rows, every row committed.

    One resizable dataset per column with a Fletcher-32 checksum per chunk, the string columns
    covered by a ``text_crc32`` column, the row dimension scale :data:`ROW_DIM` ``[kind]``
    (a given column of that name is replaced by ``0..n-1``) and the fixed scales of the 2-D
    columns.  Returns the datasets that grow, by name (the row scale included).
    """
    g = branch.create_group(kind)
    dim, chunk_rows, grid = ROW_DIM[kind], _CHUNK_ROWS[kind], grid or {}
    columns = {k: _as_column(v) for k, v in columns.items() if k != dim}
    n = len(next(iter(columns.values()))) if columns else 0
    texts = sorted(k for k, v in columns.items() if v.dtype == object)
    if texts:
        columns[TEXT_CRC] = np.array([text_crc([columns[k][i] for k in texts]) for i in range(n)], np.uint32)
    rows = g.create_dataset(dim, data=np.arange(n, dtype=np.int64), maxshape=(None,), chunks=(chunk_rows,),
                            fletcher32=True, fillvalue=-1)
    rows.make_scale(dim)
    rows.attrs.update(describe(dim))
    out = {dim: rows}
    for key, value in columns.items():
        tail = value.shape[1:]
        text = value.dtype == object
        d = g.create_dataset(key, data=value, maxshape=(None, *tail), chunks=(1, *tail) if tail else (chunk_rows,),
                             dtype=STR if text else value.dtype, fletcher32=not text)
        d.dims[0].attach_scale(rows)
        if tail:
            d.dims[1].attach_scale(_inner_scale(g, INNER_DIM.get(key, f"{key}_index"), tail[0], grid))
        d.attrs.update(_column_attrs(kind, key, columns, param, grid))
        out[key] = d
    return out


def empty_special(columns: Iterable[str], n_u: int | None = None) -> dict[str, np.ndarray]:
    """The columns of a ``special`` group with no row yet (``u``, ``tangent_u`` if ``n_u``)."""
    out: dict[str, np.ndarray] = {"kind": np.zeros(0, STR), "name": np.zeros(0, STR),
                                  "data": np.zeros(0, STR), "point": np.zeros(0, np.int64)}
    for k in columns:
        out.setdefault(k, np.zeros(0))
    if n_u:
        out["u"] = np.zeros((0, n_u))
        out["tangent_u"] = np.zeros((0, n_u))
    return out


def write_whole(f: h5py.File, b: StoredBranch) -> h5py.Group:
    """Write a complete branch in one go (no SWMR)."""
    g = f["branches"].create_group(b.name)
    attrs = dict(b.attrs)
    attrs.update(param=b.param, status=TraceStatus.of_branch(b.status).value, message=str(b.message))
    attrs.setdefault("complete", b.status != StoredBranch.INTERRUPTED)
    set_attrs(g, attrs)
    grid = b.attrs.get("grid") if isinstance(b.attrs.get("grid"), Mapping) else {}
    records = {k: np.asarray(v, float) for k, v in b.records.items()}
    create_group(g, "records", records, param=b.param, grid=grid)
    create_group(g, "solutions", b.solutions, param=b.param, grid=grid)
    create_group(g, "special", b.special or empty_special([*b.records, *SPECIAL_EXTRA]), param=b.param, grid=grid)
    return g


def init_file(f: h5py.File) -> None:
    """The root attributes and ``/branches`` of a new file (an existing file is left as it is)."""
    if "schema" not in f.attrs:
        f.attrs["schema"] = SCHEMA
        f.attrs["nanoptera_version"] = __version__
        f.attrs["comment"] = _ROOT_COMMENT
    if "branches" not in f:
        f.create_group("branches")
