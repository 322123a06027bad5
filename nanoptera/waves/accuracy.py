"""What the tolerances of a traveling wave buy: the Newton tolerance and the default grid.

A wave of :func:`~nanoptera.waves.solve_wave` is accurate to two errors:

* the **Newton error**: the spectral system of eqs. (35)-(37) is solved until its relative
  residual ``||G||_inf / ||u||_inf`` is below ``tol`` (default 1e-12). Measured against the same
  wave solved to ``tol = 1e-14`` (same box and grid; nu = 0, 0.05, 0.1, 0.2 at c = 1; tol from
  1e-6 to 1e-12), the amplitude's relative error is at most :data:`AMPLITUDE_PER_RESIDUAL` times
  the residual reached, and the tail amplitude's error, relative to the amplitude, at most
  :data:`TAIL_PER_RESIDUAL` times it (docs/validation/tolerances.md);
* the **grid error**: the default grid (no ``dx``, no ``n_points``) is refined until the
  amplitude changes by at most :data:`~nanoptera.waves.refine.AMPLITUDE_GRID_RTOL` (1e-8
  relative); a grid given by ``dx`` or ``n_points`` has no such bound.

The real-space residual (``rs_tol``, default 1e-4) is a check, not an error bound: a wave whose
residual between the grid nodes exceeds it is ``"under_resolved"``.

Examples
--------
>>> tolerance_record(1e-12, 1e-4, residual=5e-14, real_space_residual=2e-9, grid_default=True)["amplitude_error"]
1.000025e-08
"""
from __future__ import annotations

from .refine import AMPLITUDE_GRID_RTOL

__all__ = ["AMPLITUDE_PER_RESIDUAL", "TAIL_PER_RESIDUAL", "tolerance_record", "accuracy_note"]

#: amplitude relative error per unit of the relative residual reached (measured largest: 2.85)
AMPLITUDE_PER_RESIDUAL = 5.0
#: tail amplitude error (relative to the amplitude) per unit of the residual (measured largest: 1.1)
TAIL_PER_RESIDUAL = 2.0


def tolerance_record(tol: float, rs_tol: float, *, residual: float, real_space_residual: float,
                     grid_default: bool) -> dict:
    """The tolerances of a wave and the errors they buy, for a command's JSON (``"tolerance"``).

    ``amplitude_error`` and ``tail_error`` are relative to the amplitude: the Newton error of
    the residual reached plus, on the default grid, its grid error (None on a given grid: the
    grid error is not bounded there).
    """
    newton_amp = AMPLITUDE_PER_RESIDUAL * residual
    return {"tol": tol, "rs_tol": rs_tol, "residual": residual, "real_space_residual": real_space_residual,
            "newton_amplitude_error": newton_amp, "newton_tail_error": TAIL_PER_RESIDUAL * residual,
            "grid_amplitude_error": AMPLITUDE_GRID_RTOL if grid_default else None,
            "amplitude_error": newton_amp + AMPLITUDE_GRID_RTOL if grid_default else None,
            "tail_error": TAIL_PER_RESIDUAL * residual}


def accuracy_note(tol: float) -> str:
    """One line for ``--help``: the Newton tolerance and the error it buys."""
    return (f"Newton tolerance --tol {tol:g} (relative residual of eqs. (35)-(37)): amplitude to "
            f"{AMPLITUDE_PER_RESIDUAL * tol:.0e} and tail to {TAIL_PER_RESIDUAL * tol:.0e} of the amplitude "
            f"(measured), plus, on the default grid, the amplitude's grid error {AMPLITUDE_GRID_RTOL:g}")
