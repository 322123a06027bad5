"""Statuses of a sweep: :class:`PointStatus` per point and :class:`SweepStatus` for the whole.

A point's status is stored in the HDF5 file as an int8 code (:attr:`PointStatus.code`; the
lattice drivers' codes, plus ``-4`` undefined, ``-5`` energy drift and ``-128`` not run; for a wave's
stability ``2`` computed, ``-6`` wave failed, ``-7`` spectrum failed) and given to Python as a member.
"""
from __future__ import annotations

import numpy as np

from .._status import StatusEnum
from ..lattice.status import LatticeStatus

__all__ = ["PointStatus", "SweepStatus"]


class PointStatus(StatusEnum):
    """Status of one point of a sweep.

    ``settled`` (the run stopped at the settling event) and ``undefined`` (the run settled but
    the observable is undefined there, e.g. a decay rate over fewer than 3 contacts; the value
    is NaN) are successes; ``not_settled`` (the run reached ``t_max`` first) and the
    integrator's failures are failed runs; ``not_run`` marks a point not computed yet.
    """

    SETTLED = "settled", "the run stopped at the settling event", True
    UNDEFINED = "undefined", "the run settled, but the observable is undefined at this point", True
    NOT_SETTLED = "not_settled", "the run reached t_max before it settled", False
    # the integrator's failures, as simulate reports them
    STEP_UNDERFLOW = LatticeStatus.STEP_UNDERFLOW.value, LatticeStatus.STEP_UNDERFLOW.message, False
    NON_FINITE = LatticeStatus.NON_FINITE.value, LatticeStatus.NON_FINITE.message, False
    MAX_STEPS = LatticeStatus.MAX_STEPS.value, LatticeStatus.MAX_STEPS.message, False
    ENERGY_DRIFT = LatticeStatus.ENERGY_DRIFT.value, LatticeStatus.ENERGY_DRIFT.message, False
    # the stability of a traveling wave (the observable growth_rate)
    COMPUTED = "computed", "the wave was solved and its spectrum computed", True
    WAVE_FAILED = "wave_failed", "the traveling wave did not converge (nothing computed)", False
    SPECTRUM_FAILED = "spectrum_failed", "the wave converged but its spectrum could not be computed", False
    NOT_RUN = "not_run", "not computed", False

    @property
    def code(self) -> int:
        """The int8 code stored in sweep files."""
        return _CODE[self]

    @classmethod
    def from_code(cls, code: int) -> "PointStatus":
        return _OF_CODE[int(code)]

    @classmethod
    def of_run(cls, status: LatticeStatus) -> "PointStatus":
        """The point status of a lattice run that was meant to settle."""
        return _OF_RUN[LatticeStatus(status)]

    @classmethod
    def names(cls, codes) -> np.ndarray:
        """The status strings of an array of codes (same shape)."""
        codes = np.asarray(codes)
        out = np.empty(codes.shape, dtype=object)
        for m in cls:
            out[codes == m.code] = m.value
        return out

    @classmethod
    def failed(cls, codes) -> np.ndarray:
        """Where an array of codes marks a failed run (not a success, and not ``not_run``)."""
        codes = np.asarray(codes)
        ok = [m.code for m in cls if m.success or m is cls.NOT_RUN]
        return ~np.isin(codes, ok)


_CODE = {PointStatus.SETTLED: 1, PointStatus.NOT_SETTLED: 0, PointStatus.STEP_UNDERFLOW: -1,
         PointStatus.NON_FINITE: -2, PointStatus.MAX_STEPS: -3, PointStatus.UNDEFINED: -4,
         PointStatus.ENERGY_DRIFT: -5, PointStatus.COMPUTED: 2, PointStatus.WAVE_FAILED: -6,
         PointStatus.SPECTRUM_FAILED: -7, PointStatus.NOT_RUN: -128}
_OF_CODE = {v: k for k, v in _CODE.items()}
_OF_RUN = {LatticeStatus.STOPPED_BY_EVENT: PointStatus.SETTLED,
           LatticeStatus.REACHED_T_END: PointStatus.NOT_SETTLED,
           LatticeStatus.STEP_UNDERFLOW: PointStatus.STEP_UNDERFLOW,
           LatticeStatus.NON_FINITE: PointStatus.NON_FINITE, LatticeStatus.MAX_STEPS: PointStatus.MAX_STEPS,
           LatticeStatus.ENERGY_DRIFT: PointStatus.ENERGY_DRIFT}


class SweepStatus(StatusEnum):
    """Status of a whole sweep (``SweepResult.status``)."""

    COMPLETE = "complete", "every point done, every run settled", True
    FAILED_RUNS = "failed_runs", "every point done, but some runs failed (see point_status)", False
    INTERRUPTED = "interrupted", "interrupted before every point was done", False
