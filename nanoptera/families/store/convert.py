"""A :class:`continuation.Branch` in the family store and back, without loss.

:func:`save_branch` / :func:`load_branch` store a driver's branch and read back one equal
(``==``) to it; :func:`branch_to_stored` and :func:`stored_to_branch` are the two halves.
"""
from __future__ import annotations

import json
from typing import Any, Mapping

import numpy as np

from ..status import TraceStatus
from .branch import StoredBranch
from .codec import decode_json, encode_json
from .layout import SPECIAL_EXTRA, empty_special
from .reader import read_branch
from .writer import write_branch

__all__ = ["special_row", "branch_to_stored", "stored_to_branch", "save_branch", "load_branch"]


def special_row(sp, monitors: Mapping[str, float] | None = None) -> dict[str, float]:
    """Float columns of a :class:`continuation.SpecialPoint` (parameters, ``s``, extras, monitors)."""
    row = {k: float(v) for k, v in sp.params.items()}
    row.update(s=float(sp.s), tolerance_reached=float(bool(sp.tolerance_reached)),
               test_value=float(sp.test_value), tangent_p=float(sp.tangent_p))
    row.update({k: float(v) for k, v in (monitors or {}).items()})
    return row


def branch_to_stored(branch, name: str, *, attrs: Mapping[str, Any] | None = None) -> StoredBranch:
    """A :class:`continuation.Branch` as a :class:`StoredBranch` (nothing is lost)."""
    rec = branch.records
    idx = np.array(sorted(branch.solutions), dtype=np.int64)
    solutions = {}
    if len(idx):
        solutions = {"point": idx, "u": np.stack([branch.solutions[i] for i in idx])}
    n_u = solutions["u"].shape[1] if solutions else None
    sps = list(branch.special_points)
    cols = list(dict.fromkeys([*rec, *branch.params, "s", *SPECIAL_EXTRA]))
    special = empty_special(cols, n_u)
    if sps:
        rows = [special_row(sp, sp.data.get("monitors")) for sp in sps]
        for k in set().union(*rows):
            if k not in special:
                special[k] = np.zeros(0)
        special["kind"] = np.array([sp.kind for sp in sps], dtype=object)
        special["name"] = np.array([sp.name for sp in sps], dtype=object)
        special["data"] = np.array([encode_json(sp.data) for sp in sps], dtype=object)
        special["point"] = np.array([sp.index for sp in sps], dtype=np.int64)
        for k in list(special):
            if k in ("kind", "name", "data", "point"):
                continue
            if k in ("u", "tangent_u"):
                special[k] = np.stack([np.full(n_u, np.nan) if getattr(sp, k) is None else np.asarray(getattr(sp, k), float)
                                       for sp in sps])
            else:
                special[k] = np.array([r.get(k, np.nan) for r in rows])
    a = dict(attrs or {})
    a["params"] = dict(branch.params)
    return StoredBranch(name=name, param=branch.param, records=rec, solutions=solutions, special=special,
                        attrs=a, status=TraceStatus.of_branch(branch.status), message=str(branch.message))


def stored_to_branch(stored: StoredBranch):
    """The :class:`continuation.Branch` that was stored (records, solutions, special points)."""
    from continuation.branch import Branch, SpecialPoint

    params = stored.attrs.get("params")
    if isinstance(params, str):
        params = json.loads(params)
    params = dict(params or {stored.param: float(stored.records[stored.param][0]) if stored.n_points else 0.0})
    d = {"param": stored.param, "params": params, "records": stored.records,
         "solution_indices": stored.solutions.get("point", np.zeros(0, np.int64)),
         "solutions": stored.solutions.get("u", np.zeros((0, 0))),
         "status": stored.status.driver_status, "message": stored.message,
         "info": {k: v for k, v in stored.attrs.items()}, "special_points": []}
    sp = stored.special
    for j in range(len(sp.get("kind", []))):
        u = sp["u"][j] if "u" in sp else None
        tu = sp["tangent_u"][j] if "tangent_u" in sp else None
        d["special_points"].append(SpecialPoint(
            kind=str(sp["kind"][j]), index=int(sp["point"][j]),
            params={k: float(sp[k][j]) for k in params},
            u=None if u is None or np.all(np.isnan(u)) else np.asarray(u, float),
            tolerance_reached=bool(sp["tolerance_reached"][j]), name=str(sp["name"][j]),
            s=float(sp["s"][j]),
            tangent_u=None if tu is None or np.all(np.isnan(tu)) else np.asarray(tu, float),
            tangent_p=float(sp["tangent_p"][j]), test_value=float(sp["test_value"][j]),
            data=decode_json(sp["data"][j])).to_dict())
    return Branch.from_dict(d)


def save_branch(path, branch, name: str, *, attrs: Mapping[str, Any] | None = None,
                overwrite: bool = False) -> None:
    """Store a :class:`continuation.Branch` (see :func:`load_branch`)."""
    write_branch(path, branch_to_stored(branch, name, attrs=attrs), overwrite=overwrite)


def load_branch(path, name: str | None = None):
    """Read a stored branch back as a :class:`continuation.Branch` (equal to the one written)."""
    return stored_to_branch(read_branch(path, name))
