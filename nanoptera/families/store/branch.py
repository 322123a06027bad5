"""A branch as the family store holds it: :class:`StoredBranch`."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..status import TraceStatus

__all__ = ["StoredBranch", "BranchExistsError"]


class BranchExistsError(ValueError):
    """Raised when a write would replace a branch that is already stored."""


@dataclass
class StoredBranch:
    """A branch as the store sees it: columns, stored solutions, special points.

    Attributes
    ----------
    name : str
        Group name under ``/branches``.
    param : str
        The continuation parameter (its column is in ``records``).
    records : dict of str -> ndarray (n,)
        Columnar records, one value per point (``point`` is implied by order).
    solutions : dict of str -> ndarray
        ``point`` (m,) record indices, ``u`` (m, n_u); optional ``xi``, ``R``, ``S``
        (m, n_prof).
    special : dict of str -> ndarray
        ``kind`` (k,) str, ``point`` (k,) int, and one float column per record column.
    attrs : dict
        Metadata: the branch attributes of the file (param, fixed, lattice, grid, tolerances,
        options, command, created, complete, ...; docs/families.md).
    status : TraceStatus
        Why the branch ended (a string; ``"interrupted"`` for a run that never closed the
        branch). Files with the integer statuses of older versions are read too.
    message : str
    """

    name: str
    param: str
    records: dict[str, np.ndarray]
    solutions: dict[str, np.ndarray] = field(default_factory=dict)
    special: dict[str, np.ndarray] = field(default_factory=dict)
    attrs: dict[str, Any] = field(default_factory=dict)
    status: TraceStatus = TraceStatus.STEPS_DONE
    message: str = ""

    INTERRUPTED = TraceStatus.INTERRUPTED

    @property
    def n_points(self) -> int:
        return len(self.records[self.param]) if self.param in self.records else 0

    @property
    def complete(self) -> bool:
        return bool(self.attrs.get("complete", False))

    def equals(self, other: "StoredBranch", *, rtol: float = 0.0, atol: float = 0.0) -> bool:
        """Exact (default) or tolerance equality of every column, solution and special point."""
        if self.param != other.param or self.status != other.status or self.message != other.message:
            return False
        for a, b in ((self.records, other.records), (self.solutions, other.solutions),
                     (self.special, other.special)):
            if set(a) != set(b):
                return False
            for k in a:
                x, y = np.asarray(a[k]), np.asarray(b[k])
                if x.shape != y.shape:
                    return False
                if x.dtype.kind in "fc":
                    if not np.allclose(x, y, rtol=rtol, atol=atol, equal_nan=True):
                        return False
                elif not np.array_equal(x, y):
                    return False
        return True
