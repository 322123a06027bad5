"""The per-point arrays of a sweep and what they say of the whole: :class:`PointArrays`,
:func:`outcome` (used by :func:`~nanoptera.sweeps.engine.run_sweep`)."""
from __future__ import annotations

import numpy as np

from .status import PointStatus, SweepStatus

__all__ = ["PointArrays", "outcome"]


class PointArrays:
    """The per-point arrays of a sweep, read from its store and filled by finished chunks."""

    def __init__(self, shape, fields=()):
        self._fields = tuple(fields)
        self.fields = {f.name: f.empty(shape) for f in self._fields}
        self.values = np.full(shape, np.nan)
        self.status = np.full(shape, PointStatus.NOT_RUN.code, dtype=np.int8)
        self.n_rhs = np.zeros(shape, dtype=np.int64)
        self.run_wall = np.full(shape, np.nan)
        self.run_cpu = np.full(shape, np.nan)
        self.done = np.zeros(shape, dtype=bool)

    def load(self, data) -> None:
        """The points of a store (:class:`~nanoptera.sweeps.store.SweepData`)."""
        self.values[...], self.status[...], self.n_rhs[...] = data.value, data.status, data.n_rhs
        self.run_wall[...], self.run_cpu[...], self.done[...] = data.wall_s, data.cpu_s, data.done
        for name, a in self.fields.items():
            a[...] = data.fields[name]

    def absorb(self, idx, out: dict) -> None:
        """The points ``idx`` (flat indices) of one finished chunk (:func:`compute_chunk`)."""
        i, j = np.divmod(idx, self.values.shape[1])
        self.values[i, j] = out["value"]
        self.status[i, j] = out["status"]
        self.n_rhs[i, j] = out["n_rhs"]
        self.run_wall[i, j] = out["wall_s"]
        self.run_cpu[i, j] = out["cpu_s"]
        for name, a in self.fields.items():
            a[i, j] = out[name]
        self.done[i, j] = True

    def counts(self) -> tuple[int, int]:
        """Failed runs (NaN values of settled runs included) and undefined points, among the done."""
        undefined = self.done & (self.status == PointStatus.UNDEFINED.code)
        failed = self.done & (PointStatus.failed(self.status) | (~np.isfinite(self.values) & ~undefined))
        return int(failed.sum()), int(undefined.sum())


def outcome(interrupted: bool, n_failed: int, n_undefined: int, n_done: int, n_points: int,
             n_computed: int, n_skipped: int, observable: str) -> tuple:
    """The :class:`SweepStatus` and message of a sweep."""
    if interrupted:
        code, msg = SweepStatus.INTERRUPTED, f"interrupted: {n_done} of {n_points} points done"
    elif n_failed:
        code, msg = SweepStatus.FAILED_RUNS, (f"{n_failed} of {n_points} runs failed or did not settle; "
                                              f"see point_status")
    else:
        code, msg = SweepStatus.COMPLETE, f"{n_points} points done ({n_computed} computed, {n_skipped} already stored)"
    if n_undefined:
        msg += f"; {n_undefined} points where {observable} is undefined (NaN)"
    return code, msg
