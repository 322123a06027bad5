"""The result of a continuation run: :class:`Branch`, its :class:`SpecialPoint` s and status."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

import numpy as np

from .status import Status

__all__ = ["Status", "SpecialPoint", "Branch"]


@dataclass
class SpecialPoint:
    """A located special point of a branch.

    Attributes
    ----------
    kind : str
        ``"fold"``, ``"bp"`` (simple branch point), ``"event"`` or ``"milestone"``.
    index : int
        Index of the first branch point past the special point (for a milestone, the point itself).
    params : dict
        All parameter values at the located point.
    u : ndarray or None
        Solution at the located point.
    tolerance_reached : bool
        Whether the location met ``locate_tol`` (a milestone: whether the parameter is exact).
    name : str
        Event name (for events), else the kind.
    s : float
        Arclength at the located point (cumulative along the branch).
    tangent_u, tangent_p : ndarray / float
        Unit tangent at the located point (``tangent_p`` its parameter component).
    test_value : float
        The test function at the located point (zero when located exactly).
    data : dict
        Extra arrays/floats (e.g. ``"null_u"``, ``"null_p"`` for a branch point: the second
        kernel direction used by :func:`continuation.switch_branch`).
    """

    kind: str
    index: int
    params: Dict[str, float]
    u: Optional[np.ndarray] = None
    tolerance_reached: bool = True
    name: str = ""
    s: float = math.nan
    tangent_u: Optional[np.ndarray] = None
    tangent_p: float = math.nan
    test_value: float = math.nan
    data: Dict[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        if not self.name:
            self.name = self.kind

    def param(self, name: str) -> float:
        """Located value of parameter ``name``."""
        return float(self.params[name])

    def to_dict(self) -> dict:
        """Plain dict of numbers, strings and arrays (``from_dict`` rebuilds it)."""
        return {"kind": self.kind, "index": int(self.index), "params": dict(self.params),
                "u": None if self.u is None else np.asarray(self.u),
                "tolerance_reached": bool(self.tolerance_reached), "name": self.name,
                "s": float(self.s),
                "tangent_u": None if self.tangent_u is None else np.asarray(self.tangent_u),
                "tangent_p": float(self.tangent_p), "test_value": float(self.test_value),
                "data": dict(self.data)}

    @classmethod
    def from_dict(cls, d: dict) -> "SpecialPoint":
        """Rebuild from :meth:`to_dict`'s output (missing optional keys take their defaults)."""
        d = dict(d)
        return cls(kind=str(d["kind"]), index=int(d["index"]),
                   params={str(k): float(v) for k, v in dict(d["params"]).items()},
                   u=None if d.get("u") is None else np.asarray(d["u"], dtype=float),
                   tolerance_reached=bool(d.get("tolerance_reached", True)),
                   name=str(d.get("name", "")), s=float(d.get("s", math.nan)),
                   tangent_u=None if d.get("tangent_u") is None else np.asarray(d["tangent_u"], float),
                   tangent_p=float(d.get("tangent_p", math.nan)),
                   test_value=float(d.get("test_value", math.nan)), data=dict(d.get("data", {})))

    def __eq__(self, other):
        if not isinstance(other, SpecialPoint):
            return NotImplemented
        return _equal(self.to_dict(), other.to_dict())


def _equal(a, b) -> bool:
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b))
    if a is None or b is None:
        return a is None and b is None
    if isinstance(a, (np.ndarray, float, int, np.floating, np.integer)) and not isinstance(a, bool):
        a, b = np.asarray(a), np.asarray(b)
        return a.shape == b.shape and bool(np.array_equal(a, b, equal_nan=a.dtype.kind == "f"))
    return a == b


class Branch:
    """A computed branch: columnar records, stored solutions, special points, status.

    Attributes
    ----------
    param : str
        The continuation parameter.
    params : dict
        The parameters at the starting point (the fixed ones keep these values).
    records : dict of str -> ndarray
        One entry per point (axis 0 = point index): the continuation parameter (column named
        ``param``), ``"s"`` (cumulative arclength), ``"ds"`` (step that produced the point; 0 at
        the start), ``"n_newton"``, ``"n_krylov"``, ``"norm"`` (``sqrt(inner(u, u))``),
        ``"fold_test"`` (``dp/ds`` of the unit tangent), ``"bp_test"`` (branch-point test; with
        the matrix-free test each point's value in the basis of the next step, so not every sign
        change between records is a branch point), one ``"event:<name>"``
        per event, and one column per user monitor.
    solutions : dict of int -> ndarray
        Stored solutions by point index (see ``ContinuationOptions.save_solutions``).
    special_points : list of SpecialPoint
    status : Status
        Why the branch ended (a string; ``Status(k)`` reads the integers of older stored
        branches, and assigning one converts it).
    message : str
    info : dict
        Run metadata: ``algorithm``, ``theta``, ``n``, ``bp_method`` (the branch-point test used:
        ``"dense"``, ``"bordered"`` or None), ``n_rejected``, ``newton_total`` and
        ``krylov_total`` (sums of the record columns: accepted steps, tangents and test
        functions), ``locate_newton``/``locate_krylov`` (spent locating special points),
        ``wall_s``, ``last_tangent_u``/``last_tangent_p``/``last_ds`` (to resume).

    Examples
    --------
    >>> b = Branch("lam", {"lam": 0.0})
    >>> b.append({"lam": 0.0, "ds": 0.0}, u=np.zeros(2))
    >>> b["lam"], len(b)
    (array([0.]), 1)
    """

    def __init__(self, param: str, params: dict, *, status: Status | str | int = Status.MAX_STEPS,
                 message: str = "", info: dict | None = None):
        self.param = str(param)
        self.params = {str(k): float(v) for k, v in dict(params).items()}
        self._columns: Dict[str, list] = {}
        self._n = 0
        self.solutions: Dict[int, np.ndarray] = {}
        self.special_points: List[SpecialPoint] = []
        self.status = status
        self.message = str(message)
        self.info: Dict[str, Any] = dict(info or {})

    # -- building ------------------------------------------------------------------------
    def append(self, row: dict, u: np.ndarray | None = None) -> None:
        """Append one point (missing columns are filled with NaN); store ``u`` if given."""
        for k in row:
            if k not in self._columns:
                self._columns[k] = [math.nan] * self._n
        for k, col in self._columns.items():
            col.append(float(row.get(k, math.nan)))
        if u is not None:
            self.solutions[self._n] = np.array(u, dtype=float, copy=True)
        self._n += 1

    # -- access --------------------------------------------------------------------------
    def __len__(self) -> int:
        return self._n

    @property
    def records(self) -> Dict[str, np.ndarray]:
        """All record columns as float arrays (a fresh dict of copies)."""
        return {k: np.asarray(v, dtype=float) for k, v in self._columns.items()}

    def keys(self):
        """Names of the record columns."""
        return list(self._columns)

    def __getitem__(self, name: str) -> np.ndarray:
        """Record column ``name`` as an array (e.g. ``branch["lam"]``)."""
        if name not in self._columns:
            raise KeyError(f"no record column {name!r}; have {self.keys()}")
        return np.asarray(self._columns[name], dtype=float)

    def __contains__(self, name) -> bool:
        return name in self._columns

    @property
    def status(self) -> Status:
        """Why the branch ended (:class:`Status`)."""
        return self._status

    @status.setter
    def status(self, value) -> None:
        self._status = Status(value)

    @property
    def success(self) -> bool:
        """A normal end (``status.success``, see :class:`Status`)."""
        return self._status.success

    @property
    def values(self) -> np.ndarray:
        """The continuation parameter along the branch."""
        return self[self.param]

    def special(self, kind: str | None = None, name: str | None = None) -> List[SpecialPoint]:
        """Special points of the given kind and/or name."""
        return [sp for sp in self.special_points
                if (kind is None or sp.kind == kind) and (name is None or sp.name == name)]

    @property
    def folds(self) -> List[SpecialPoint]:
        """Special points of kind ``"fold"``."""
        return self.special("fold")

    @property
    def branch_points(self) -> List[SpecialPoint]:
        """Special points of kind ``"bp"`` (simple branch points)."""
        return self.special("bp")

    @property
    def events(self) -> List[SpecialPoint]:
        """Special points of kind ``"event"``."""
        return self.special("event")

    def solution(self, index: int) -> np.ndarray:
        """Stored solution of point ``index`` (negative indices count from the end)."""
        i = index + self._n if index < 0 else index
        if i not in self.solutions:
            raise KeyError(f"solution {index} not stored; stored: {sorted(self.solutions)}")
        return self.solutions[i]

    def row(self, index: int) -> Dict[str, float]:
        """Record values of point ``index`` (negative indices count from the end)."""
        return {k: v[index] for k, v in self._columns.items()}

    def point_params(self, index: int) -> dict:
        """All parameter values at point ``index``."""
        p = dict(self.params)
        for k in p:
            if k in self._columns:
                p[k] = self._columns[k][index]
        return p

    # -- round trip ----------------------------------------------------------------------
    def to_dict(self) -> dict:
        """Plain dict (numbers, strings, numpy arrays, nested dicts/lists) that ``from_dict`` rebuilds.

        Keys: ``param``, ``params``, ``records`` (name -> 1-D array), ``solution_indices``
        (int array), ``solutions`` (2-D array, one row per stored index, or a list of arrays when
        sizes differ), ``special_points`` (list of ``SpecialPoint.to_dict()``), ``status``,
        ``message``, ``info``.
        """
        idx = np.array(sorted(self.solutions), dtype=np.int64)
        sols = [self.solutions[i] for i in idx]
        if sols and len({s.shape for s in sols}) == 1:
            sols = np.stack(sols)
        elif not sols:
            sols = np.zeros((0, 0))
        return {"param": self.param, "params": dict(self.params), "records": self.records,
                "solution_indices": idx, "solutions": sols,
                "special_points": [sp.to_dict() for sp in self.special_points],
                "status": self.status.value, "message": self.message, "info": dict(self.info)}

    @classmethod
    def from_dict(cls, d: dict) -> "Branch":
        """Rebuild from :meth:`to_dict`'s output (``Branch.from_dict(b.to_dict()) == b``)."""
        b = cls(d["param"], d["params"], status=d["status"], message=str(d["message"]),
                info=dict(d.get("info", {})))
        rec = {str(k): np.asarray(v, dtype=float) for k, v in dict(d["records"]).items()}
        n = len(next(iter(rec.values()))) if rec else 0
        b._columns = {k: [float(x) for x in v] for k, v in rec.items()}
        b._n = n
        for i, s in zip(np.asarray(d.get("solution_indices", []), dtype=np.int64),
                        list(d.get("solutions", []))):
            b.solutions[int(i)] = np.asarray(s, dtype=float)
        b.special_points = [SpecialPoint.from_dict(sp) for sp in d.get("special_points", [])]
        return b

    def __eq__(self, other):
        if not isinstance(other, Branch):
            return NotImplemented
        a, b = self.to_dict(), other.to_dict()
        a.pop("info"), b.pop("info")
        return _equal(a, b)

    def __repr__(self):
        vals = self.values if self._n else np.array([math.nan])
        return (f"Branch(param={self.param!r}, points={self._n}, "
                f"{self.param} in [{np.nanmin(vals):.6g}, {np.nanmax(vals):.6g}], "
                f"special={[sp.kind for sp in self.special_points]}, status={self.status}, "
                f"message={self.message!r})")
