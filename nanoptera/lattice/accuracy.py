"""What a lattice tolerance buys: the one policy for the default tolerances of the commands.

Each command runs the lattice at a DOP853 tolerance chosen for its use, and states in ``--help``
and in its JSON (``"tolerance"``) the tolerance and the error it buys: ``simulate`` is the
reference run (rtol 1e-12), ``map --compare`` measures reduced models whose errors against the
lattice are 1e-3 and more (1e-10), ``sweep`` stores V_N for tables and maps (1e-8),
``attenuation-map`` draws contours 0.05 apart (1e-6). The errors
below were measured against rtol 3e-14, atol 1e-16 at (eps, nu) = (0.05, 0.128), (0.01, 0.3),
(0.5, 0.5), (0.2, 0.05) (N = 125, K = 40, V0 = 1, runs stopped by ``LastBeadSettled``); the
largest relative error over those points is given (docs/validation/lattice.md).

Examples
--------
>>> accuracy_note(1e-8, 1e-10)
'rtol 1e-08, atol 1e-10: V_N to 1.9e-05 relative, primary peaks to 1.6e-06'
"""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Accuracy", "MEASURED", "accuracy_of", "accuracy_bound", "accuracy_note", "tolerance_record"]


@dataclass(frozen=True)
class Accuracy:
    """Largest measured relative errors of a DOP853 run at ``(rtol, atol)``."""

    rtol: float
    atol: float
    v_last_max_error: float
    primary_peak_error: float


#: the measured tolerances, tightest first
MEASURED = (Accuracy(1e-12, 1e-14, 3.8e-9, 5.4e-10), Accuracy(1e-10, 1e-12, 5.5e-7, 1.5e-8),
            Accuracy(1e-8, 1e-10, 1.9e-5, 1.6e-6), Accuracy(1e-6, 1e-9, 1.0e-3, 6.7e-5))


def accuracy_of(rtol: float, atol: float) -> Accuracy | None:
    """The measured accuracy of ``(rtol, atol)``, or None for a pair that was not measured."""
    return next((a for a in MEASURED if a.rtol == rtol and a.atol == atol), None)


def accuracy_bound(rtol: float, atol: float) -> Accuracy | None:
    """The measured accuracy of ``(rtol, atol)`` or, for a pair that was not measured, of the
    tightest measured pair at least as loose in both (an upper bound); None if there is none.

    >>> accuracy_bound(1e-11, 1e-14).rtol
    1e-10
    """
    loose = [a for a in MEASURED if a.rtol >= rtol and a.atol >= atol]
    return loose[0] if loose else None


def accuracy_note(rtol: float, atol: float) -> str:
    """One line for ``--help``: the tolerance and the error it buys."""
    a = accuracy_of(rtol, atol)
    head = f"rtol {rtol:g}, atol {atol:g}"
    if a is None:
        return f"{head} (error not measured for this pair)"
    return f"{head}: V_N to {a.v_last_max_error:.1e} relative, primary peaks to {a.primary_peak_error:.1e}"


def tolerance_record(rtol: float | None, atol: float | None, *, bound: bool = False) -> dict:
    """The tolerance used and the error it buys, for a command's JSON (errors None if unmeasured
    or for a fixed-step method, ``rtol``/``atol`` None; ``bound``: for an unmeasured pair, the
    errors of the tightest measured pair at least as loose, an upper bound)."""
    find = accuracy_bound if bound else accuracy_of
    a = None if rtol is None or atol is None else find(rtol, atol)
    return {"rtol": rtol, "atol": atol,
            "v_last_max_relative_error": None if a is None else a.v_last_max_error,
            "primary_peak_relative_error": None if a is None else a.primary_peak_error}
