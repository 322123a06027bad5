"""Whole-file rewrites that never lose a stored point: repair, replace, compact.

Every rewrite copies the committed content of a file into a temporary file beside it,
fsyncs it and renames it over the original (:func:`atomic_rewrite`), so that a process
killed at any moment leaves either the old file or the new one, both complete.  The
caller holds the file's :class:`~nanoptera._storefile.WriterLock`.
"""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Iterable

import h5py
import numpy as np

from nanoptera._storefile import WriterLock, publish_new

from .branch import BranchExistsError, StoredBranch
from .layout import SCHEMA, init_file, write_whole
from .reader import file_schema, list_branches, read_branch

__all__ = ["atomic_rewrite", "repair", "repair_locked", "compact"]


def _can_open_for_write(path) -> bool:
    try:
        with h5py.File(path, "a", libver="latest"):
            return True
    except OSError:
        return False


def atomic_rewrite(path, branches: Iterable[StoredBranch], *, new: bool = False) -> None:
    """Write ``branches`` into a temporary file beside ``path`` and rename it over ``path``.

    The caller holds the :class:`WriterLock` of ``path``. ``new``: ``path`` must not exist
    (then the file is linked into place, failing if a concurrent creator was first).
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        with h5py.File(tmp, "w", libver="latest") as f:
            init_file(f)
            for b in branches:
                write_whole(f, b)
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; a family file is an ordinary file
        if new:
            try:
                publish_new(tmp, path)
            except FileExistsError:
                raise BranchExistsError(f"{path} appeared while it was being written; "
                                        f"it is kept as it is") from None
        else:
            os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def repair(path, *, upgrade: bool = False) -> bool:
    """Make a file left open by a killed writer writable again, keeping every committed point.

    Returns True if the file was rewritten.  The committed content is copied into a
    temporary file that is atomically renamed over ``path`` (written in the current
    :data:`~.layout.SCHEMA`).  ``upgrade=True``: a file of an older schema is rewritten in
    the current one too (every value kept; writers do this themselves before they append).

    Raises
    ------
    StoreBusyError
        If a live writer holds the file (its file is open, not left by a killed writer).
    """
    if not Path(path).exists():
        return False
    with WriterLock(path):
        return repair_locked(path, upgrade=upgrade)


def repair_locked(path, *, upgrade: bool = False) -> bool:
    """:func:`repair` for a caller that holds the file's :class:`WriterLock`; ``upgrade``: also
    rewrite a file of an older schema in the current one (what a writer needs before it appends)."""
    if not Path(path).exists():
        return False
    if _can_open_for_write(path) and not (upgrade and file_schema(path) != SCHEMA):
        return False
    atomic_rewrite(path, [read_branch(path, n) for n in list_branches(path)])
    return True


def compact(src, dst, *, every: int = 10, stride: int = 1, names: Iterable[str] | None = None,
            keep_u: bool = True) -> None:
    """Copy branches to ``dst`` keeping every ``every``-th solution (plus the last and those
    next to special points), profiles subsampled by ``stride``; records and special points
    are kept whole.  Written to a temporary file and renamed (atomic); ``dst`` is locked
    against other writers throughout (so is ``src`` when it is ``dst``)."""
    dst = Path(dst)
    same = dst.exists() and Path(src).resolve() == dst.resolve()
    if dst.exists() and not same:
        raise BranchExistsError(f"dst {dst} exists; remove it first")
    with WriterLock(dst):
        atomic_rewrite(dst, _compacted(src, every=every, stride=stride, names=names, keep_u=keep_u),
                        new=not same)


def _compacted(src, *, every: int, stride: int, names, keep_u: bool) -> list[StoredBranch]:
    out = []
    for name in (names or list_branches(src)):
        b = read_branch(src, name)
        sol = b.solutions
        if sol and len(sol.get("point", [])):
            pts = sol["point"]
            keep = (np.arange(len(pts)) % every == 0)
            keep[-1] = True
            if b.special and len(b.special.get("point", [])):
                keep |= np.isin(pts, b.special["point"])
            new = {}
            for key, arr in sol.items():
                if key == "u" and not keep_u:
                    continue
                a = arr[keep]
                if key in ("xi", "R", "S") and stride > 1:
                    a = a[:, ::stride]
                new[key] = a
            b.solutions = new
        attrs = dict(b.attrs)
        attrs["compacted"] = json.dumps({"every": every, "stride": stride})
        b.attrs = attrs
        out.append(b)
    return out
