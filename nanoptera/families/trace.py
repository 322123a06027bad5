"""Trace a nanopteron family: a branch in nu at fixed c, or in c at fixed nu.

The branch is followed by pseudo-arclength continuation (:func:`continuation.continuation`,
tangent predictor, bordered Newton-Krylov corrector) of the spectral traveling-wave system in a
box that follows the tail: along a *segment* the box holds ``m`` tail wavelengths plus the box
phase phi, L(p) = 2 pi (m + phi)/k, so the branch never crosses a box resonance. By default
(``BoxOptions(box_reference="tail")``) ``k`` is the *measured* tail wavenumber
(:class:`~nanoptera.families.tailbox.TailBoxProblem`: L an unknown of the continuation); a
branch is held at the pole k0 = sqrt(1 + 1/nu)/c while its tail is below ``TAIL_HOLD_MIN`` of
the amplitude and then switched to the tail hold at one point. With ``box_reference="k0"`` the
box holds m + phi wavelengths 2 pi/k0; its tail phase drifts with m, so its c = 1 nu-branch
folds at a nu that moves with the box (docs/families.md, "Folds").

Because k changes by a large factor along a family, ``m`` is re-chosen (the branch is
*re-boxed*) whenever L leaves ``[L_min_ratio, L_max_ratio] * L_target``: the last solution is
carried over to the new box and the continuation restarts from it along the same orientation.
Folds are detected (sign change of dp/ds) and passed; the tail amplitude's local minima are
located as events (``"tail_minimum"``, see :func:`~nanoptera.families.events.tail_events`).

The parts: :mod:`~nanoptera.families.options` (the box and continuation options),
:mod:`~nanoptera.families.resume` (where a branch starts), :mod:`~nanoptera.families.recorder`
(the per-point callback), :mod:`~nanoptera.families.stops` (why a segment ends: one rule per
reason), :mod:`~nanoptera.families.rebox` (box changes). Every accepted point is appended to an
HDF5 family file (:mod:`nanoptera.families.store`) as it comes; ``resume=True`` continues a
stored branch from its last point.
"""
from __future__ import annotations

import dataclasses
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from continuation import (Branch, ContinuationOptions, Event, PseudoArclength, Status, adapted_step,
                          continuation)

from .._validation import check_choice, check_int, check_out_path, check_real
from .._version import __version__
from .events import (SLOPE_NOISE_FLOOR, TAIL_EVENT_NAMES, TAIL_NOISE_FLOOR, classify_tail_event,
                     tail_events, tail_minimum_event)
from .options import PARAM_RANGES, BoxOptions, default_options
from .problem import PARAMETERS
from .rebox import solve_start
from .recorder import SegmentRecorder
from .resume import Start, resume_start, resumed_writer
from .status import TraceStatus
from .stops import default_rules
from .store import BranchWriter

__all__ = ["BoxOptions", "TraceResult", "trace", "default_options", "tail_events", "tail_minimum_event",
           "classify_tail_event", "TAIL_EVENT_NAMES",
           "solve_start", "PARAM_RANGES", "TAIL_NOISE_FLOOR", "SLOPE_NOISE_FLOOR"]


class _Monitors:
    """All monitors from one evaluation per point (the driver asks for them one by one)."""

    def __init__(self):
        self.problem: FamilyProblem | None = None
        self._key = None
        self._val: dict = {}

    def __call__(self, u, p) -> dict:
        key = (hash(np.ascontiguousarray(u).tobytes()), tuple(sorted(p.items())), id(self.problem))
        if key != self._key:
            self._val = self.problem.monitors(u, p)
            self._key = key
        return self._val

    def column(self, name):
        return lambda u, p: self(u, p)[name]


@dataclass
class TraceResult:
    """Outcome of :func:`trace`.

    Attributes
    ----------
    branch : continuation.Branch
        The whole branch (all segments), as stored in ``path``.
    path : Path or None
    name : str
        Branch name in the file.
    wall_s : float
    n_segments : int
        Boxes used (1 + number of re-boxings).
    resumed_from : int or None
        Index of the stored point a resumed run started from.
    status : TraceStatus
        Why the branch ended (``branch.status`` holds the nearest ``continuation.Status``).
    message : str
    success : bool
    """

    branch: Branch
    path: Path | None
    name: str
    wall_s: float
    n_segments: int = 1
    resumed_from: int | None = None
    status: TraceStatus | None = None

    def __post_init__(self):
        self.status = TraceStatus.of_branch(self.branch.status if self.status is None else self.status)

    @property
    def success(self) -> bool:
        return self.status.success

    @property
    def message(self) -> str:
        return self.branch.message

    def summary(self) -> dict:
        """JSON-ready summary: points, folds, events, status, success, message, wall_s, and the
        attributes ``n_segments``, ``resumed_from``, ``path``, ``name`` under their names."""
        b = self.branch
        param = b.param
        folds = [sp.param(param) for sp in b.folds]
        events = [{"type": sp.kind if sp.kind != "event" else f"event:{sp.name}", "name": sp.name,
                   "value": sp.param(param), "tolerance_reached": sp.tolerance_reached,
                   **{k: v for k, v in sp.data.get("monitors", {}).items()
                      if k in ("amplitude", "tail_amplitude")}}
                  for sp in b.special_points if sp.kind != "fold"]
        rec = b.records
        return {"param": param, "fixed": {k: v for k, v in b.params.items() if k != param},
                "points": len(b), "folds": folds, "events": events, "status": self.status,
                "success": self.success, "message": b.message, "wall_s": self.wall_s, "n_segments": self.n_segments,
                "resumed_from": self.resumed_from,
                "range": [float(np.min(rec[param])), float(np.max(rec[param]))] if len(b) else None,
                "path": None if self.path is None else str(self.path), "name": self.name}




@dataclass(frozen=True)
class _Request:
    """The checked arguments of :func:`trace`."""

    param: str
    other: str
    fixed: float
    start: float
    stop: float
    box: BoxOptions
    options: ContinuationOptions
    max_tail: float | None
    profile_stride: int
    canonical_every: int
    name: str
    path: Path | None

    @property
    def direction(self) -> float:
        return 1.0 if self.stop > self.start else -1.0


def _validate_range(param: str, start, stop) -> tuple[float, float]:
    lo, hi = PARAM_RANGES[param]
    a = check_real("start", start, lo, hi, lo_open=True)
    b = check_real("stop", stop, lo, hi, lo_open=True)
    if a == b:
        raise ValueError(f"stop must differ from start; got start = stop = {a!r}")
    return a, b


def _checked(param, start, stop, nu, c, options, box, max_tail, profile_stride, canonical_every,
             name, out, resume) -> _Request:
    param = check_choice("param", param, PARAMETERS)
    other = "c" if param == "nu" else "nu"
    fixed = {"nu": nu, "c": c}[other]
    if fixed is None:
        raise ValueError(f"{other} must be given (the fixed parameter of a {param}-branch)")
    fixed = check_real(other, fixed, *PARAM_RANGES[other], lo_open=True)
    start, stop = _validate_range(param, start, stop)
    box = box or BoxOptions()
    if not isinstance(box, BoxOptions):
        raise ValueError(f"box must be a BoxOptions; got {type(box).__name__}")
    opt = options or default_options()
    if not isinstance(opt, ContinuationOptions):
        raise ValueError(f"options must be a ContinuationOptions; got {type(opt).__name__}")
    check_int("options.max_steps", opt.max_steps, 1)
    profile_stride = check_int("profile_stride", profile_stride, 1)
    canonical_every = check_int("canonical_every", canonical_every, 0)
    if max_tail is not None:
        max_tail = check_real("max_tail", max_tail, 0.0, lo_open=True)
    direction = 1.0 if stop > start else -1.0
    opt = dataclasses.replace(opt, p_min=min(start, stop), p_max=max(start, stop),
                              ds=direction * abs(opt.ds), save_solutions=True)
    path = None if out is None else check_out_path("out", out, exist_ok=True)  # a family file is appended to
    if resume and path is None:
        raise ValueError("resume needs out (the family file to continue)")
    return _Request(param, other, fixed, start, stop, box, opt, max_tail, profile_stride,
                    canonical_every, name or f"{param}_{other}={fixed:g}", path)


def _attrs(req: _Request, events, command) -> dict:
    """The branch attributes stored in the family file."""
    opt = req.options
    return {
        "fixed": {req.other: req.fixed}, "range": [req.start, req.stop],
        "tolerances": {"newton_tol": opt.newton.tol, "krylov_rtol": opt.newton.krylov_rtol,
                       "locate_tol": opt.locate_tol, "tail_noise_floor": TAIL_NOISE_FLOOR},
        "options": {"ds": opt.ds, "ds_min": opt.ds_min, "ds_max": opt.ds_max, "max_steps": opt.max_steps,
                    "algorithm": "pseudo-arclength (tangent)", "box": dataclasses.asdict(req.box),
                    "max_tail": req.max_tail, "events": [e.name for e in events]},
        "command": command or "", "nanoptera_version": __version__,
    }


def _fresh_start(req: _Request, start_solution) -> Start:
    p = {req.param: req.start, req.other: req.fixed}
    if start_solution is not None:
        fam, u = start_solution
    else:
        fam, u = solve_start(req.box, p, req.param, req.options.newton)
    branch = Branch(req.param, p, info={"segments": 0})
    return Start(fam, u, p, None, abs(req.options.ds), branch, req.box)


def _end_of_segment(seg: Branch, branch: Branch, req: _Request, n_segments: int, p,
                    restart: bool) -> tuple:
    """Status and message of a branch whose last segment ended without a stop rule."""
    status, message = TraceStatus.of_branch(seg.status), seg.message
    last = len(branch) - 1
    if status == TraceStatus.STEPS_DONE:
        message = f"{req.options.max_steps} steps done"
    elif status == TraceStatus.REACHED_BOUND:
        message = f"reached the bound {req.param}={branch.records[req.param][-1]:.12g} at point {last}"
    elif status == TraceStatus.STEP_TOO_SMALL:
        message = f"{message} (segment {n_segments}, point {last} of the branch)"
    elif status == TraceStatus.START_FAILED and restart:
        message = f"restart after re-boxing failed at {req.param}={p[req.param]:.12g}: {message}"
    return status, message


class _RangeBar:
    """Progress of a trace on stderr: the share of [start, stop] reached, points and boxes
    (``options.progress``: True always, None on a terminal after 2 s, False never)."""

    def __init__(self, req: _Request):
        self.req, self.bar = req, None
        show = req.options.progress
        if show or (show is None and sys.stderr.isatty()):
            from tqdm import tqdm

            self.bar = tqdm(total=100, desc=f"trace in {req.param}", unit="%", file=sys.stderr,
                            delay=0.0 if show else 2.0, bar_format="{desc}: {percentage:3.0f}%|{bar}| "
                            "{postfix} [{elapsed}]")

    def __call__(self, branch: Branch) -> None:
        if self.bar is None:
            return
        r = self.req
        p = float(branch.records[r.param][-1])
        self.bar.n = round(100 * min(max((p - r.start) / (r.stop - r.start), 0.0), 1.0), 1)
        self.bar.set_postfix_str(f"{r.param} = {p:.6g}, {len(branch)} points", refresh=True)

    def close(self, status: TraceStatus) -> None:
        if self.bar is not None:
            self.bar.set_description_str(f"trace in {self.req.param}: {status.value}", refresh=True)
            self.bar.close()


def _segments(req: _Request, st: Start, recorder: SegmentRecorder, mon: _Monitors, events) -> tuple:
    """Run segment after segment until a rule ends the branch; -> (status, message, segments)."""
    opt, branch = req.options, st.branch
    fam, u, p, row, ds = st.problem, st.u, st.params, st.tangent, st.ds
    monitors = {k: mon.column(k) for k in st.box.monitors()}
    n_segments = 0
    while True:
        n_segments += 1
        mon.problem = fam
        restart = len(branch) > 0
        recorder.start_segment(fam)
        steps_left = opt.max_steps - max(len(branch) - 1, 0)
        if steps_left <= 0:
            return TraceStatus.STEPS_DONE, f"{opt.max_steps} steps done", n_segments
        seg_opt = dataclasses.replace(opt, max_steps=steps_left, progress=False,
                                      ds=math.copysign(min(max(ds, opt.ds_min), opt.ds_max), opt.ds))
        seg = continuation(fam, u, p, req.param, algorithm=PseudoArclength(tangent="tangent"),
                           options=seg_opt, monitors=monitors, events=events, callback=recorder,
                           initial_tangent=row)
        recorder(seg)  # the driver ends on a bound, an event or a failure without calling back
        rule = None if seg.status in (Status.P_BOUND, Status.EVENT_STOP) else recorder.fired
        if rule is None:
            return (*_end_of_segment(seg, branch, req, n_segments, p, restart), n_segments)
        pt = recorder.point_view()
        if not hasattr(rule, "change"):
            return rule.status, rule.message(pt), n_segments
        tangent = (seg.info.get("last_tangent_u"), seg.info.get("last_tangent_p"))
        new, u_new, row, why = rule.change(pt, opt.newton, tangent)
        if new is None:
            return rule.failed, why, n_segments
        j = len(seg) - 1
        ds = adapted_step(seg.records["ds"][j], seg.records["n_newton"][j], opt)
        p = seg.point_params(j)
        fam, u = new, u_new


def _open_writer(req, st: Start, attrs: dict, resume: bool, overwrite: bool):
    """The writer of the traced branch (appending to the stored one when resuming), or None
    without a file."""
    if req.path is None:
        return None
    columns = [req.other, *st.box.monitors()]
    if resume:
        return resumed_writer(req.path, req.name, req.param, attrs, columns)
    attrs.update(st.problem.attrs(), params=dict(st.params))
    return BranchWriter(req.path, req.name, param=req.param, attrs=attrs, overwrite=overwrite,
                        special_columns=columns, special_solutions=True)


def trace(param: str, start: float, stop: float, *, nu: float | None = None, c: float | None = None,
          options: ContinuationOptions | None = None, box: BoxOptions | None = None,
          events: Sequence[Event] = (), with_tail_events: bool = True, max_tail: float | None = None,
          out=None, name: str | None = None, resume: bool = False, overwrite: bool = False,
          command: str | None = None, profile_stride: int = 1, start_solution=None,
          canonical_every: int = 0) -> TraceResult:
    """Trace a nanopteron branch in ``param`` from ``start`` towards ``stop``.

    Parameters
    ----------
    param : {"nu", "c"}
        Continuation parameter; the other one is fixed (``nu=`` or ``c=``).
    start, stop : float
        The branch starts at ``start`` and ends when it reaches ``stop`` (or comes back to
        ``start`` after a fold, or ``options.max_steps`` are done). nu in (0, 100], c in (0, 10].
    nu, c : float
        The fixed parameter (the one that is not ``param``).
    options : ContinuationOptions
        Default :func:`default_options`; ``p_min``/``p_max`` are set from start/stop, the sign
        of ``ds`` from the direction, solutions are always stored.
    box : BoxOptions
    events : sequence of Event
        Extra events (``fn(u, p)`` on the solution).
    with_tail_events : bool
        Locate extrema and zeros of the computed tail (events ``"tail_minimum"``,
        ``"tail_maximum"``, ``"tail_zero"``; see :func:`~nanoptera.families.events.tail_events`).
    max_tail : float, optional
        End the branch when the tail amplitude exceeds this.
    out : path-like, optional
        HDF5 family file; each point is appended as it is accepted.
    name : str, optional
        Branch name (default ``"nu_c=<c>"`` / ``"c_nu=<nu>"``).
    resume : bool
        Continue the stored branch ``name`` in ``out`` from its last point.
    overwrite : bool
        Replace a stored branch of that name (otherwise a ``ValueError`` is raised).
    command : str, optional
        Stored in the branch attributes.
    profile_stride : int
        Store profiles (xi, R, S) every ``profile_stride``-th grid point.
    start_solution : (FamilyProblem, ndarray), optional
        A converged first point instead of :func:`solve_start`.
    canonical_every : int
        If > 0, record the canonical tail (:meth:`FamilyProblem.canonical_tail`, columns
        ``canonical_tail``, ``canonical_box_phase``) at every k-th point (NaN elsewhere).

    Returns
    -------
    TraceResult
        ``status``/``message`` say why the branch ended; never raises on numerical failure
        after the start.

    Examples
    --------
    >>> res = trace("nu", 0.02, 0.03, c=1.0, box=BoxOptions(n_points=256, L_target=30.0),
    ...             options=default_options(max_steps=20))              # doctest: +SKIP
    >>> [round(e["value"], 6) for e in res.summary()["events"]]        # doctest: +SKIP
    [0.021934, 0.025989, 0.03]
    """
    t0 = time.perf_counter()
    req = _checked(param, start, stop, nu, c, options, box, max_tail, profile_stride,
                   canonical_every, name, out, resume)
    mon = _Monitors()
    evs = [*events, *(tail_events(mon) if with_tail_events else ())]
    attrs = _attrs(req, evs, command)
    if resume:
        st = resume_start(req.path, req.name, req.param, req.other, req.fixed, req.box,
                          req.options, req.direction)
        if st.finished:
            return TraceResult(st.branch, req.path, req.name, time.perf_counter() - t0, 1, st.resumed_from,
                               st.status)
    else:
        st = _fresh_start(req, start_solution)
    writer = _open_writer(req, st, attrs, resume, overwrite)
    bar = _RangeBar(req)
    recorder = SegmentRecorder(st.branch, writer, default_rules(req.max_tail), st.box,
                               canonical_every=req.canonical_every, profile_stride=req.profile_stride,
                               on_point=bar)
    try:
        status, message, n_segments = _segments(req, st, recorder, mon, evs)
    except BaseException:
        if writer is not None:
            writer.abandon()
        bar.close(TraceStatus.INTERRUPTED)
        raise
    bar.close(status)
    branch = st.branch
    branch.status, branch.message = status.driver_status, message
    wall = time.perf_counter() - t0
    branch.info.update(segments=n_segments, wall_s=wall)
    if writer is not None:
        writer.close(status, message)
    return TraceResult(branch, req.path, req.name, wall, n_segments, st.resumed_from, status)
