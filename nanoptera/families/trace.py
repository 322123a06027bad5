"""Trace a nanopteron family: a branch in nu at fixed c, or in c at fixed nu.

The branch is followed by pseudo-arclength continuation (:func:`continuation.continuation`,
tangent predictor, bordered Newton-Krylov corrector) of the spectral system eqn7 in a box that
follows the tail: along a *segment* the box holds ``m`` tail wavelengths plus the box phase
phi, L(p) = 2 pi (m + phi)/k0(p), so the branch never crosses a box resonance. Because k0 =
sqrt(1 + 1/nu)/c changes by a large factor along a family, ``m`` is re-chosen (the branch is
*re-boxed*) whenever L leaves ``[L_min_ratio, L_max_ratio] * L_target``: the last solution is
carried over to the new box (same N, same phi, its fitted tail continued) and the
continuation restarts from it along the same orientation. Folds are detected (sign change of
dp/ds) and passed; the tail amplitude's local minima are located as events
(``"tail_minimum"``, see :func:`tail_events`).

By default (``BoxOptions(box_reference="tail")``) the box holds m + phi wavelengths of the
*measured* tail instead (:class:`~nanoptera.families.tailbox.TailBoxProblem`: L an unknown of
the continuation); a branch is held at k0 while its tail is below ``TAIL_HOLD_MIN`` of the
amplitude and then switched to the tail hold at one point (like a re-boxing). The k0 box above
(``box_reference="k0"``) is the issue's literal recipe; its tail phase drifts with m, so its
c = 1 nu-branch folds at a nu that moves with the box (docs/families.md, "Folds").

Every accepted point is appended to an HDF5 family file (:mod:`nanoptera.families.store`)
as it comes; ``resume=True`` continues a stored branch from its last point.
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Mapping, Sequence

import numpy as np

from continuation import (Branch, ContinuationOptions, Event, NewtonOptions, PseudoArclength,
                          SpecialPoint, Status, continuation)

from .._validation import check_choice, check_int, check_out_path, check_real
from .._version import __version__
from ..waves.solve import PERIODIC_RATIO as _PERIODIC_RATIO
from .problem import PARAMETERS, TAIL_START, FamilyProblem, box_for
from .tailbox import TAIL_HOLD_MIN, TailBoxProblem, window_start
from .store import (BranchWriter, list_branches, read_branch, special_row,
                    stored_to_branch)

__all__ = ["BoxOptions", "TraceResult", "trace", "default_options", "tail_events", "tail_minimum_event",
           "classify_tail_event", "TAIL_EVENT_NAMES",
           "solve_start", "PARAM_RANGES", "TAIL_NOISE_FLOOR", "SLOPE_NOISE_FLOOR"]

#: allowed ranges of the parameters (nu > 0: the box follows the tail, which needs one)
PARAM_RANGES = {"nu": (0.0, 100.0), "c": (0.0, 10.0)}
#: a tail zero is reported only if the signed tail at one of the bracketing points exceeds
#: this fraction of the core amplitude (the fitted tail of a tail-less wave is round-off,
#: 1e-18..1e-17 of the amplitude; below ~1e-16 its wiggles make spurious minima)
TAIL_NOISE_FLOOR = 1e-16
#: a tail extremum is reported only if the test function d t/ds at one of the bracketing points
#: exceeds this fraction of the amplitude (its round-off level is ~1e-16)
SLOPE_NOISE_FLOOR = 1e-15
#: monitors recorded at every point
MONITORS = ("amplitude", "tail_amplitude", "tail_signed", "tail_phase", "residual", "L", "k0",
            "wavelengths")
#: monitors added with ``box_reference="tail"`` (:class:`~nanoptera.families.tailbox.TailBoxProblem`)
TAIL_BOX_MONITORS = ("box_scale", "tail_wavenumber", "tail_hold", "tail_window")
#: what a family box is sized by: the pole k0 of eqn7 or the measured tail wavenumber
BOX_REFERENCES = ("k0", "tail")


@dataclass(frozen=True)
class BoxOptions:
    """The computational box of a family (see the module docstring).

    Parameters
    ----------
    n_points : int
        Full periodic grid size N (even, >= 64); unknowns N/2 + 1.
    L_target : float
        Box length aimed at when (re)boxing; >= 24 (core + a far-field window).
    L_min_ratio, L_max_ratio : float
        Re-box when L/L_target leaves this interval (0 < min < 1 < max).
    box_phase : float in (0, 1)
    tail_start : float
        Start of the far-field window of the tail fit (< L_target * L_min_ratio / 2).
    backend : str
        FFT backend (``"pyfftw"``, ``"scipy"``, ``"numpy"``).
    box_reference : {"tail", "k0"}
        ``"tail"`` (default): the box holds m + phi wavelengths of the measured tail, L an
        unknown of the continuation (:class:`~nanoptera.families.tailbox.TailBoxProblem`; held
        at k0 until the tail exceeds ``TAIL_HOLD_MIN`` of the amplitude): the branch is then box
        independent to the grid error and has no fold at c = 1 up to nu = 0.3;
        ``"k0"``: m + phi wavelengths 2 pi/k0 (:class:`FamilyProblem`), the issue's literal
        recipe, whose tail phase drifts with m (the c = 1 nu-branch then folds at a nu that
        moves with the box: docs/families.md, "Folds").
    """

    n_points: int = 1024
    L_target: float = 40.0
    L_min_ratio: float = 0.8
    L_max_ratio: float = 1.25
    box_phase: float = 0.5
    tail_start: float = TAIL_START
    backend: str = "pyfftw"
    box_reference: str = "tail"

    def __post_init__(self):
        n = check_int("n_points", self.n_points, 64)
        if n % 2:
            raise ValueError(f"n_points must be an even integer >= 64; got {self.n_points!r}")
        check_real("L_target", self.L_target, 24.0, 1e4)
        check_real("L_min_ratio", self.L_min_ratio, 0.0, 1.0, lo_open=True, hi_open=True)
        check_real("L_max_ratio", self.L_max_ratio, 1.0, 10.0, lo_open=True)
        check_real("box_phase", self.box_phase, 0.0, 1.0, lo_open=True, hi_open=True)
        hi = 0.5 * self.L_target * self.L_min_ratio - 1.0
        check_real("tail_start", self.tail_start, 0.0, hi, hi_open=True)
        check_choice("backend", self.backend, ("pyfftw", "scipy", "numpy"))
        check_choice("box_reference", self.box_reference, BOX_REFERENCES)

    def problem(self, p: Mapping[str, float], param: str, wavelengths: int | None = None, *,
                hold: str = "k0", window: int | None = None):
        """The family problem of a box of ``wavelengths`` (default: L closest to L_target) at p:
        a :class:`FamilyProblem` (``box_reference="k0"``) or a
        :class:`~nanoptera.families.tailbox.TailBoxProblem` with the given ``hold`` and fit
        ``window`` (default :func:`~nanoptera.families.tailbox.window_start` of the k0 box at p)."""
        m = box_for(p, self.L_target, self.box_phase) if wavelengths is None else int(wavelengths)
        fam = FamilyProblem(self.n_points, m, box_phase=self.box_phase, param=param,
                            tail_start=self.tail_start, backend=self.backend)
        if self.box_reference == "k0":
            return fam
        if window is None:
            window = window_start(fam.L(p), self.n_points)
        return TailBoxProblem(self.n_points, m, window=int(window), box_phase=self.box_phase, hold=hold,
                              param=param, tail_start=self.tail_start, backend=self.backend)

    def monitors(self) -> tuple:
        """The monitor columns of a branch in this box."""
        return MONITORS + (TAIL_BOX_MONITORS if self.box_reference == "tail" else ())

    def in_window(self, L: float, slack: float = 0.0) -> bool:
        """L inside [L_min_ratio - slack, L_max_ratio + slack] * L_target."""
        return (self.L_min_ratio - slack) * self.L_target <= L <= (self.L_max_ratio + slack) * self.L_target


def default_options(**changes) -> ContinuationOptions:
    """Continuation options used for families (tolerances chosen so that tails of 1e-12 are
    resolved: the Newton tolerance is on the RMS residual of eqn7)."""
    base = ContinuationOptions(
        ds=0.004, ds_min=1e-7, ds_max=0.02, max_steps=400, detect_folds=True,
        detect_branch_points=False, locate_tol=1e-10, newton_target=3, max_turn=math.pi / 4,
        newton=NewtonOptions(tol=1e-11, max_iter=10, krylov_rtol=1e-12, krylov_maxiter=400,
                             krylov_restart=80))
    return dataclasses.replace(base, **changes) if changes else base


#: names of the driver events on the signed tail, and what a located one is called on the branch
TAIL_EVENT_NAMES = ("tail_extremum_max", "tail_extremum_min", "tail_zero")


def tail_events(monitor: Callable, fd_step: float = 1e-6) -> list[Event]:
    """Events on the computed signed tail ``t`` (``tail_signed``) along a branch.

    Extrema of ``t`` (``d t/ds`` changes sign; a central difference of step ``fd_step`` along
    the tangent, exact for the linear functional t up to O(fd_step^2)) and zeros of ``t``. On
    the branch they are classified by the sign of ``t`` around them (:func:`classify_tail_event`):
    an extremum of ``t`` towards zero is a local minimum of the tail amplitude
    (``"tail_minimum"``, where the tail has a double zero: the anti-resonances), one away from
    zero a ``"tail_maximum"``, a sign change a ``"tail_zero"``. The modulus ``|t|`` itself is
    not used as the test function: its difference quotient along the tangent line is spoiled
    near the double zero by the curvature of the branch.
    """
    def t(u, p):
        return monitor(u, p)["tail_signed"]
    return [Event("tail_extremum_max", t, kind="maximum", fd_step=fd_step),
            Event("tail_extremum_min", t, kind="minimum", fd_step=fd_step),
            Event("tail_zero", t, kind="crossing")]


def tail_minimum_event(monitor: Callable, sign: float, fd_step: float = 1e-6) -> Event:
    """The event whose zeros are minima of the tail amplitude where ``sign(t) = sign``
    (used for the two-parameter continuation of an anti-resonance)."""
    return Event("tail_minimum", lambda u, p: monitor(u, p)["tail_signed"],
                 kind="maximum" if sign < 0 else "minimum", fd_step=fd_step)


def classify_tail_event(name: str, t_bracket) -> str:
    """Name on the branch of a located tail event (see :func:`tail_events`)."""
    if name == "tail_zero":
        return "tail_zero"
    s = float(np.sign(np.mean(t_bracket)))
    if name == "tail_extremum_max":
        return "tail_minimum" if s < 0 else "tail_maximum"
    return "tail_minimum" if s > 0 else "tail_maximum"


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
    """

    branch: Branch
    path: Path | None
    name: str
    wall_s: float
    n_segments: int = 1
    resumed_from: int | None = None

    @property
    def status(self) -> int:
        return self.branch.status

    @property
    def message(self) -> str:
        return self.branch.message

    def summary(self) -> dict:
        """JSON-ready summary: points, folds, events, status, message, wall_s."""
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
                "points": len(b), "folds": folds, "events": events, "status": int(b.status),
                "message": b.message, "wall_s": self.wall_s, "segments": self.n_segments,
                "range": [float(np.min(rec[param])), float(np.max(rec[param]))] if len(b) else None,
                "out": None if self.path is None else str(self.path), "name": self.name}


def _validate_range(param: str, start, stop) -> tuple[float, float]:
    lo, hi = PARAM_RANGES[param]
    a = check_real("start", start, lo, hi, lo_open=True)
    b = check_real("stop", stop, lo, hi, lo_open=True)
    if a == b:
        raise ValueError(f"stop must differ from start; got start = stop = {a!r}")
    return a, b


def solve_start(box: BoxOptions, p: Mapping[str, float], param: str,
                newton: NewtonOptions | None = None) -> tuple[FamilyProblem, np.ndarray]:
    """A converged nanopteron at ``p`` in a box of ``box``: seeded by the Hertz solitary wave
    (nu = 0, amplitude scaled as c^4) and corrected by Newton-Krylov.

    Raises
    ------
    RuntimeError
        If Newton does not converge (the message says where).
    """
    from continuation import newton as newton_solve

    from ..waves.problem import WaveProblem

    nu, c = float(p["nu"]), float(p["c"])
    fam = dataclasses.replace(box, box_reference="k0").problem(p, param)
    L = fam.L(p)
    solitary = WaveProblem(box.n_points, L=max(L, 16.0), backend=box.backend)
    q0 = {"nu": 0.0, "c": c}
    xi0 = solitary.grid(q0)
    # the nu = 0 wave of speed c is c^4 times the one of speed 1 (eqn5 with S = R)
    guess = c ** 4 * 1.35 * np.cos(np.minimum(np.abs(xi0) / math.sqrt(10.0) * 2.0, math.pi / 2)) ** 4
    opts = newton or default_options().newton
    r0 = newton_solve(solitary, guess, q0, dataclasses.replace(opts, max_iter=40))
    if not r0.converged:
        raise RuntimeError(f"seed (nu = 0, c = {c:g}) did not converge: {r0.message}")
    u = np.interp(fam.grid(p), xi0, r0.u)
    r = newton_solve(fam, u, p, dataclasses.replace(opts, max_iter=40))
    if not r.converged or not np.max(r.u) > 0.5 * np.max(r0.u):
        raise RuntimeError(f"Newton at the start nu = {nu:g}, c = {c:g} failed: {r.message}")
    if box.box_reference == "tail":  # held at k0 (s = 1) while the tail is small, else to the tail
        tb = box.problem(p, param, fam.wavelengths, hold="k0")
        U = tb.lift(r.u)
        if _needs_tail_hold(box, tb, tb.monitors(U, p)):
            new, U_new, why = _switch_hold(tb, U, p, dataclasses.replace(opts, max_iter=40))
            if new is None:
                raise RuntimeError(f"the start nu = {nu:g}, c = {c:g} could not be held to its tail: {why}")
            return new, U_new
        return tb, U
    return fam, r.u


def _next_ds(ds: float, n_newton: float, opt: ContinuationOptions) -> float:
    """The driver's step adaptation after an accepted point."""
    if n_newton < opt.newton_target:
        return min(ds * opt.ds_grow, opt.ds_max)
    if n_newton > opt.newton_target:
        return max(ds * opt.ds_shrink, opt.ds_min)
    return ds


#: the branch ends when the tail amplitude reaches this fraction of the amplitude: the wave is then
#: "periodic" by :func:`nanoptera.waves.classify` (its far field a train as large as half the core),
#: no longer a nanopteron; past it the c = 1 branch wandered through ~10 box-made folds and its
#: stored points failed the wave check or the release (``nanoptera verify``)
PERIODIC_RATIO = _PERIODIC_RATIO
#: no re-boxing while the tail amplitude exceeds this fraction of the amplitude (unless L leaves
#: the window widened by HOLD_SLACK * L_target on both sides)
REBOX_MAX_TAIL = 1e-2
HOLD_SLACK = 1.25
#: a re-boxed point must agree with the point it replaces to these relative tolerances
#: (amplitude; tail amplitude, relative to the larger of the tail and 1e-9 of the amplitude):
#: the box artifact is ~1e-6 / ~1e-4; a Newton that lands on another solution is far off
REBOX_TOL = (1e-2, 5e-2)


def _needs_rebox(box: BoxOptions, rec: Mapping[str, float]) -> bool:
    """Re-box after the point ``rec``: L outside the window -- but not while turning at a fold
    (|dp/ds| small) nor while the tail is large (there the box changes the wave by more than
    REBOX_TOL: the branch stays in its box), unless L is well outside the window. The same rule
    serves a running trace and a resumed one (which must continue as the run would have)."""
    turning = abs(rec.get("fold_test", 1.0)) < 0.05
    large_tail = rec["tail_amplitude"] > REBOX_MAX_TAIL * abs(rec["amplitude"])
    slack = 0.1 if turning else 0.0
    if large_tail:
        slack = max(slack, HOLD_SLACK)
    hold = turning or large_tail
    return not box.in_window(rec["L"]) and (not hold or not box.in_window(rec["L"], slack=slack))


def _rebox(box: BoxOptions, fam: FamilyProblem, u, p, param, newton_options):
    """Carry the solution ``u`` at ``p`` to the box of ``box`` closest to L_target (or a
    neighbouring wavelength count) and re-converge it there; -> (problem, u, why)."""
    from continuation import newton

    m0 = fam.monitors(u, p)
    best = box.problem(p, param).wavelengths
    why = ""
    for m in (best, best + 1, best - 1):
        if m < 1 or m == fam.wavelengths:
            continue
        new = box.problem(p, param, m, hold=getattr(fam, "hold", "k0"))
        r = newton(new, fam.transfer(u, p, new), p, newton_options)
        if not r.converged:
            why = f"Newton did not converge in the box of {m} wavelengths: {r.message}"
            continue
        m1 = new.monitors(r.u, p)
        da = abs(m1["amplitude"] - m0["amplitude"]) / abs(m0["amplitude"])
        dt = abs(m1["tail_amplitude"] - m0["tail_amplitude"]) / max(m0["tail_amplitude"],
                                                                     1e-9 * abs(m0["amplitude"]))
        if da <= REBOX_TOL[0] and dt <= REBOX_TOL[1]:
            return new, r.u, ""
        why = (f"in the box of {m} wavelengths Newton converged to another solution (amplitude "
               f"{m1['amplitude']:.6g} vs {m0['amplitude']:.6g}, tail {m1['tail_amplitude']:.3g} vs "
               f"{m0['tail_amplitude']:.3g})")
    return None, None, why


def _transfer_direction(src, dst, p, tu: np.ndarray) -> np.ndarray:
    """A tangent (or secant) carried to another box like a solution: core interpolated, far
    field continued by its fitted tail (the tail of du/ds has the tail's shape). For a
    :class:`~nanoptera.families.tailbox.TailBoxProblem` only the parameter component orients the
    new segment (zero u row: re-boxing does not happen at folds, where it would not suffice)."""
    if isinstance(src, TailBoxProblem):
        return np.zeros(dst.n)
    return src.transfer(np.asarray(tu, dtype=float), p, dst)


def _needs_tail_hold(box: BoxOptions, fam, rec: Mapping[str, float]) -> bool:
    """``box_reference="tail"``: switch a segment held at k0 to the tail hold after the point
    ``rec`` once its tail exceeds TAIL_HOLD_MIN of the amplitude."""
    return (box.box_reference == "tail" and getattr(fam, "hold", None) == "k0"
            and rec["tail_amplitude"] > TAIL_HOLD_MIN * abs(rec["amplitude"]))


def _switch_hold(fam: TailBoxProblem, U, p, newton_options):
    """The point ``U`` re-converged in the same box held to the measured tail; -> (problem, U, why)
    (None, None, why) if Newton fails or lands on another solution (REBOX_TOL)."""
    from continuation import newton

    new = fam.with_hold("tail")
    r = newton(new, U, p, newton_options)
    if not r.converged:
        return None, None, f"Newton did not converge with the box held to the tail: {r.message}"
    m0, m1 = fam.monitors(U, p), new.monitors(r.u, p)
    da = abs(m1["amplitude"] - m0["amplitude"]) / abs(m0["amplitude"])
    dt = abs(m1["tail_amplitude"] - m0["tail_amplitude"]) / max(m0["tail_amplitude"], 1e-9 * abs(m0["amplitude"]))
    if da <= REBOX_TOL[0] and dt <= REBOX_TOL[1]:
        return new, r.u, ""
    return None, None, (f"with the box held to the tail Newton converged to another solution (amplitude "
                        f"{m1['amplitude']:.6g} vs {m0['amplitude']:.6g})")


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
        ``"tail_maximum"``, ``"tail_zero"``; see :func:`tail_events`).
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
    param = check_choice("param", param, PARAMETERS)
    other = "c" if param == "nu" else "nu"
    fixed_val = {"nu": nu, "c": c}[other]
    if fixed_val is None:
        raise ValueError(f"{other} must be given (the fixed parameter of a {param}-branch)")
    lo, hi = PARAM_RANGES[other]
    fixed_val = check_real(other, fixed_val, lo, hi, lo_open=True)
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
    name = name or (f"{param}_{other}={fixed_val:g}")
    path = None if out is None else check_out_path("out", out, exist_ok=True)  # a family file is appended to
    if resume and path is None:
        raise ValueError("resume needs out (the family file to continue)")

    mon = _Monitors()
    evs = list(events)
    if with_tail_events:
        evs.extend(tail_events(mon))
    columns = box.monitors()
    monitors = {k: mon.column(k) for k in columns}

    merged: Branch
    resumed_from = None
    attrs = {
        "fixed": {other: fixed_val}, "range": [start, stop],
        "tolerances": {"newton_tol": opt.newton.tol, "krylov_rtol": opt.newton.krylov_rtol,
                       "locate_tol": opt.locate_tol, "tail_noise_floor": TAIL_NOISE_FLOOR},
        "options": {"ds": opt.ds, "ds_min": opt.ds_min, "ds_max": opt.ds_max, "max_steps": opt.max_steps,
                    "algorithm": "pseudo-arclength (tangent)", "box": dataclasses.asdict(box),
                    "max_tail": max_tail, "events": [e.name for e in evs]},
        "command": command or "", "nanoptera_version": __version__,
    }

    # -- starting point ---------------------------------------------------------------------
    if resume:
        if name not in list_branches(path):
            raise ValueError(f"name must be one of {list_branches(path)} to resume in {path}; got {name!r}")
        stored = read_branch(path, name)   # one read: the branch and its stored options
        merged = stored_to_branch(stored)
        stored_box = stored.attrs.get("options", {}).get("box")
        if stored_box is not None:
            box = BoxOptions(**stored_box)
            columns = box.monitors()
            monitors = {k: mon.column(k) for k in columns}
        if merged.param != param:
            raise ValueError(f"param must be {merged.param!r} to resume {name!r}; got {param!r}")
        if not math.isclose(merged.params[other], fixed_val, rel_tol=1e-12):
            raise ValueError(f"{other} must be {merged.params[other]!r} to resume {name!r}; got {fixed_val!r}")
        if len(merged) == 0:
            raise ValueError(f"branch {name!r} in {path} has no stored point to resume from")
        last = len(merged) - 1
        resumed_from = last
        rec = merged.records
        # a branch that ended for good (bound, event, or one of our stops: tail, periodic, uniform
        # strain, stalled) is returned as it is (resuming it used to append one more point per run)
        if (merged.status in (Status.P_BOUND, Status.EVENT_STOP, Status.CALLBACK_STOP)
                and not merged.message.startswith("interrupted")):
            return TraceResult(merged, path, name, time.perf_counter() - t0, 1, last)
        p_cur = merged.point_params(last)
        if box.box_reference == "tail":
            fam = box.problem(p_cur, param, int(rec["wavelengths"][last]),
                              hold="tail" if rec["tail_hold"][last] else "k0", window=int(rec["tail_window"][last]))
        else:
            fam = box.problem(p_cur, param, int(rec["wavelengths"][last]))
        u_cur = merged.solution(last)
        if last >= 1 and rec["wavelengths"][last - 1] == rec["wavelengths"][last] and (last - 1) in merged.solutions:
            row = (u_cur - merged.solution(last - 1), rec[param][last] - rec[param][last - 1])
        else:
            row = (np.zeros_like(u_cur), math.copysign(1.0, rec["fold_test"][last]) if rec["fold_test"][last] else direction)
        ds_next = _next_ds(rec["ds"][last], rec["n_newton"][last], opt) if last else abs(opt.ds)
        if _needs_rebox(box, {k: float(v[last]) for k, v in rec.items()}):
            # killed between the last point and its re-boxing: re-box as the run would have
            # (the same rule: a point outside the window held in its box stays there)
            new, u_new, why = _rebox(box, fam, u_cur, p_cur, param, opt.newton)
            if new is None:
                raise ValueError(f"cannot resume {name!r}: re-boxing its last point failed: {why}")
            row = (_transfer_direction(fam, new, p_cur, row[0]), row[1])
            fam, u_cur = new, u_new
        writer = BranchWriter(path, name, param=param, attrs=attrs, resume=True,
                              special_columns=[other, *columns], special_solutions=True)
        merged.special_points = list(merged.special_points)
    else:
        p_cur = {param: start, other: fixed_val}
        if start_solution is not None:
            fam, u_cur = start_solution
        else:
            fam, u_cur = solve_start(box, p_cur, param, opt.newton)
        row = None
        ds_next = abs(opt.ds)
        merged = Branch(param, p_cur, info={"segments": 0})
        writer = None
        if path is not None:
            attrs.update(fam.attrs())
            attrs["params"] = dict(p_cur)
            writer = BranchWriter(path, name, param=param, attrs=attrs, overwrite=overwrite,
                                  special_columns=[other, *columns], special_solutions=True)

    # -- segments -----------------------------------------------------------------------------
    n_segments = 0
    status, message = Status.MAX_STEPS, ""
    try:
        while True:
            n_segments += 1
            mon.problem = fam
            skip_first = len(merged) > 0
            base = len(merged)
            s_base = float(merged.records["s"][-1]) if len(merged) else 0.0
            n_sp_seen = 0
            steps_left = opt.max_steps - max(len(merged) - 1, 0)
            if steps_left <= 0:
                status, message = Status.MAX_STEPS, f"{opt.max_steps} steps done"
                break
            seg_opt = dataclasses.replace(opt, max_steps=steps_left,
                                          ds=math.copysign(min(max(ds_next, opt.ds_min), opt.ds_max), opt.ds))
            state = {"rebox": False, "tail": False, "trivial": False, "stalled": False, "periodic": False,
                     "hold": False}

            done = [0]  # segment points already handled

            def on_point(seg: Branch) -> bool:
                nonlocal n_sp_seen
                for sp in seg.special_points[n_sp_seen:]:
                    _add_special(sp, seg)
                n_sp_seen = len(seg.special_points)
                stop = False
                while done[0] < len(seg):
                    j = done[0]
                    done[0] += 1
                    if skip_first and j == 0:
                        continue
                    rec = {k: v[j] for k, v in seg.records.items()}
                    rec["s"] = s_base + rec["s"]
                    if canonical_every:
                        i = len(merged)
                        rec.update(fam.canonical_tail(seg.point_params(j)) if i % canonical_every == 0
                                   else {"canonical_tail": math.nan, "canonical_box_phase": math.nan})
                    u = seg.solutions.get(j)
                    merged.append(rec, u)
                    if writer is not None:
                        writer.append(rec, u=u, profiles=fam.profiles(u, seg.point_params(j), profile_stride))
                    if j < len(seg) - 1:
                        continue
                    if max_tail is not None and rec["tail_amplitude"] > max_tail:
                        state["tail"] = True
                        stop = True
                    if rec["tail_amplitude"] >= PERIODIC_RATIO * abs(rec["amplitude"]):
                        state["periodic"] = True  # no longer a nanopteron (waves.classify: "periodic")
                        stop = True
                    folds = [sp.param(param) for sp in merged.folds[-3:]]
                    if len(folds) == 3 and max(folds) - min(folds) <= 1e-4 * max(abs(x) for x in folds):
                        state["stalled"] = True  # the same fold again and again: going back and forth
                        stop = True
                    if u is not None and np.ptp(u) <= 1e-8 * np.max(np.abs(u)):
                        state["trivial"] = True  # R = const = c^4 (1 + nu)^2, uniform strain
                        stop = True
                    if _needs_tail_hold(box, fam, rec):
                        state["hold"] = True
                        stop = True
                    elif _needs_rebox(box, rec):
                        state["rebox"] = True
                        stop = True
                return stop

            def _add_special(sp: SpecialPoint, seg: Branch):
                index = base + sp.index - (1 if skip_first else 0)
                m = fam.monitors(sp.u, sp.params) if sp.u is not None else {}
                data = {**sp.data, "monitors": m}
                name = sp.name
                if sp.kind == "event" and sp.name in TAIL_EVENT_NAMES:
                    recs = seg.records
                    br = slice(max(sp.index - 1, 0), sp.index + 1)
                    t = recs["tail_signed"][br]
                    amp = np.abs(recs["amplitude"][br])
                    if sp.name == "tail_zero":
                        noisy = np.max(np.abs(t) / amp) <= TAIL_NOISE_FLOOR
                    else:  # the test function is d t/ds: clear of round-off on one side at least
                        g = recs[f"event:{sp.name}"][br]
                        noisy = np.max(np.abs(g) / amp) <= SLOPE_NOISE_FLOOR
                    if noisy:
                        return  # a wiggle of round-off, not a feature of the tail
                    name = classify_tail_event(sp.name, t)
                    data["test_event"] = sp.name
                sp = SpecialPoint(sp.kind, index, dict(sp.params), sp.u, sp.tolerance_reached, name,
                                  s_base + sp.s, sp.tangent_u, sp.tangent_p, sp.test_value, data)
                merged.special_points.append(sp)
                if writer is not None:
                    writer.add_special(sp.kind, sp.index, special_row(sp, m), name=sp.name, u=sp.u,
                                       tangent_u=sp.tangent_u, data=sp.data)

            # the driver records point 0 (and calls back) before the first step: the tail-minimum
            # bracket check above needs the record of the step's end, so special points of a
            # step are handled at its end point
            seg = continuation(fam, u_cur, p_cur, param, algorithm=PseudoArclength(tangent="tangent"),
                               options=seg_opt, monitors=monitors, events=evs, callback=on_point,
                               initial_tangent=row)
            # the driver ends on a bound, an event stop or a failure without calling back for
            # its last point: store it (and its special points) now
            on_point(seg)
            if seg.status in (Status.P_BOUND, Status.EVENT_STOP):
                state["rebox"] = state["tail"] = state["trivial"] = state["stalled"] = state["periodic"] = False
                state["hold"] = False
            status, message = seg.status, seg.message
            last_i = len(merged) - 1
            if status == Status.MAX_STEPS:
                message = f"{opt.max_steps} steps done"
            elif status == Status.P_BOUND:
                message = f"reached the bound {param}={merged.records[param][-1]:.12g} at point {last_i}"
            elif status == Status.STEP_TOO_SMALL:
                message = f"{message} (segment {n_segments}, point {last_i} of the branch)"
            if seg.status == Status.START_FAILED and skip_first:
                message = f"restart after re-boxing failed at {param}={p_cur[param]:.12g}: {message}"
                break
            if state["tail"]:
                message = f"tail amplitude exceeded max_tail={max_tail:g} at point {len(merged) - 1}"
                break
            if state["periodic"]:
                message = (f"the tail reached {PERIODIC_RATIO:g} of the amplitude at point {len(merged) - 1} "
                           f"({param}={merged.records[param][-1]:.12g}): the wave is periodic, no longer a "
                           f"nanopteron (nanoptera.waves.classify; its release fails), so the branch ends")
                break
            if state["stalled"]:
                status = Status.STEP_TOO_SMALL
                message = (f"stalled: the fold at {param}={merged.folds[-1].param(param):.12g} was located three "
                           f"times in a row (within 1e-4: the parameter stays put while the wave changes -- the continuation goes back and forth there) at point {len(merged) - 1}")
                break
            if state["trivial"]:
                message = (f"the branch reached the uniform-strain solution R = c^4 (1 + nu)^2 (no core, "
                           f"no tail) at point {len(merged) - 1}")
                break
            if state["hold"]:
                # -- same box, its length now held to the measured tail (a new unknown's equation)
                j = len(seg) - 1
                p_cur = seg.point_params(j)
                tu, tl = seg.info.get("last_tangent_u"), seg.info.get("last_tangent_p")
                new, u_cur, why = _switch_hold(fam, seg.solution(j), p_cur, opt.newton)
                if new is None:
                    status = Status.START_FAILED
                    message = f"switching the box to the tail hold failed at {param}={p_cur[param]:.12g}: {why}"
                    break
                row = (np.zeros(new.n), tl) if tu is not None else None
                ds_next = _next_ds(seg.records["ds"][j], seg.records["n_newton"][j], opt)
                fam = new
                continue
            if not state["rebox"]:
                break
            # -- re-box: same point, a box of m' wavelengths with L close to L_target
            j = len(seg) - 1
            p_cur = seg.point_params(j)
            tu = seg.info.get("last_tangent_u")
            tl = seg.info.get("last_tangent_p")
            new, u_cur, why = _rebox(box, fam, seg.solution(j), p_cur, param, opt.newton)
            if new is None:
                status = Status.START_FAILED
                message = (f"re-boxing failed at {param}={p_cur[param]:.12g} (point {len(merged) - 1}): {why}")
                break
            row = (_transfer_direction(fam, new, p_cur, tu), tl) if tu is not None else None
            ds_next = _next_ds(seg.records["ds"][j], seg.records["n_newton"][j], opt)
            fam = new
    except BaseException:
        if writer is not None:
            writer.abandon()
        raise
    merged.status, merged.message = int(status), message
    wall = time.perf_counter() - t0
    merged.info.update(segments=n_segments, wall_s=wall)
    if writer is not None:
        writer.close(int(status), message)
    return TraceResult(merged, path, name, wall, n_segments, resumed_from)
