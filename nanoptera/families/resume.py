"""Where a traced branch starts: a fresh first point, or the last point of a stored branch.

A resumed branch continues as the interrupted run would have: from its last stored point, in
the box of that point (its wavelength count, its tail hold and fit window), oriented by the
secant through the last two points of that box, with the step the driver would have taken
next (:func:`continuation.adapted_step`, the driver's own rule) -- and switched to the tail
hold or re-boxed first if the run was killed between a point and that change of box.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from continuation import Branch, ContinuationOptions, adapted_step

from .options import BoxOptions
from .rebox import needs_rebox, needs_tail_hold, rebox, switch_hold, transfer_direction
from .status import TraceStatus
from .store import BranchWriter, list_branches, read_branch, stored_to_branch

__all__ = ["Start", "resume_start"]


@dataclass
class Start:
    """The first point of a trace and what the segments need from it.

    Attributes
    ----------
    problem : FamilyProblem or TailBoxProblem
        The box of the first segment.
    u : ndarray
        Its solution at ``params``.
    params : dict
    tangent : (ndarray, float) or None
        Orientation of the first segment (``initial_tangent`` of the driver).
    ds : float
        First step length.
    branch : continuation.Branch
        The branch points are appended to (the stored one when resuming).
    box : BoxOptions
        The box options in force (a resumed branch keeps its stored ones).
    resumed_from : int or None
        Index of the stored point a resumed run starts from.
    finished : bool
        The stored branch ended for good; it is returned as it is.
    status : TraceStatus or None
        The stored status of a finished branch.
    """

    problem: object
    u: np.ndarray | None
    params: dict
    tangent: tuple | None
    ds: float
    branch: Branch
    box: BoxOptions
    resumed_from: int | None = None
    finished: bool = False
    status: TraceStatus | None = None


#: the stored statuses after which a branch is complete (returned as it is, not resumed)
_FINAL = (TraceStatus.REACHED_BOUND, TraceStatus.EVENT_STOP, TraceStatus.MAX_TAIL, TraceStatus.PERIODIC,
          TraceStatus.UNIFORM_STRAIN, TraceStatus.STOPPED_BY_CALLBACK)


def resume_start(path, name: str, param: str, other: str, fixed: float, box: BoxOptions,
                 opt: ContinuationOptions, direction: float) -> Start:
    """The last point of the branch ``name`` stored in ``path`` as a :class:`Start`.

    Raises
    ------
    ValueError
        If the file holds no such branch, its parameters differ, it has no point, or the
        re-boxing of its last point fails.
    """
    if name not in list_branches(path):
        raise ValueError(f"name must be one of {list_branches(path)} to resume in {path}; got {name!r}")
    stored = read_branch(path, name)   # one read: the branch and its stored options
    merged = stored_to_branch(stored)
    stored_box = stored.attrs.get("options", {}).get("box")
    if stored_box is not None:
        box = BoxOptions(**stored_box)
    if merged.param != param:
        raise ValueError(f"param must be {merged.param!r} to resume {name!r}; got {param!r}")
    if not math.isclose(merged.params[other], fixed, rel_tol=1e-12):
        raise ValueError(f"{other} must be {merged.params[other]!r} to resume {name!r}; got {fixed!r}")
    if len(merged) == 0:
        raise ValueError(f"branch {name!r} in {path} has no stored point to resume from")
    last = len(merged) - 1
    # a branch that ended for good (bound, event, or a stop rule) is returned as it is
    if stored.status in _FINAL:
        return Start(None, None, {}, None, 0.0, merged, box, last, finished=True, status=stored.status)
    rec = merged.records
    p = merged.point_params(last)
    if box.box_reference == "tail":
        fam = box.problem(p, param, int(rec["wavelengths"][last]),
                          hold="tail" if rec["tail_hold"][last] else "k0", window=int(rec["tail_window"][last]))
    else:
        fam = box.problem(p, param, int(rec["wavelengths"][last]))
    u = merged.solution(last)
    same_box = last >= 1 and rec["wavelengths"][last - 1] == rec["wavelengths"][last]
    if same_box and (last - 1) in merged.solutions:
        row = (u - merged.solution(last - 1), rec[param][last] - rec[param][last - 1])
    else:
        fold_test = rec["fold_test"][last]
        row = (np.zeros_like(u), math.copysign(1.0, fold_test) if fold_test else direction)
    ds = adapted_step(rec["ds"][last], rec["n_newton"][last], opt) if last else abs(opt.ds)
    last_rec = {k: float(v[last]) for k, v in rec.items()}
    if needs_tail_hold(box, fam, last_rec):
        # killed between the last point and the switch to the tail hold: switch as the run
        # would have (the rules' order of precedence: the hold before a re-boxing)
        new, u_new, why = switch_hold(fam, u, p, opt.newton)
        if new is None:
            raise ValueError(f"cannot resume {name!r}: switching its last point to the tail hold failed: {why}")
        row = (np.zeros(new.n), row[1])
        fam, u = new, u_new
    elif needs_rebox(box, last_rec):
        # killed between the last point and its re-boxing: re-box as the run would have
        new, u_new, why = rebox(box, fam, u, p, param, opt.newton)
        if new is None:
            raise ValueError(f"cannot resume {name!r}: re-boxing its last point failed: {why}")
        row = (transfer_direction(fam, new, p, row[0]), row[1])
        fam, u = new, u_new
    merged.special_points = list(merged.special_points)
    return Start(fam, u, p, row, ds, merged, box, last)


def resumed_writer(path, name: str, param: str, attrs: dict, columns) -> BranchWriter:
    """The writer that appends to the stored branch ``name``."""
    return BranchWriter(path, name, param=param, attrs=attrs, resume=True,
                        special_columns=columns, special_solutions=True)
