"""The continuation driver: predictor, bordered Newton–Krylov corrector, step control,
bounds and milestones, test functions and location of special points.

Test functions (evaluated at every accepted point, sign changes located by Illinois
secant/bisection on the arclength of the step, see :mod:`continuation.detection`):

* fold: ``dp/ds``, the parameter component of the unit tangent ``tau`` (solved from the bordered
  system ``[[J, F_p], [<d, .>_theta]] tau = [0, 1]``);
* simple branch point: a function with the sign of ``det [[J, F_p], [<tau, .>_theta]]``, which
  changes sign at a simple branch point but not at a fold: ``bp_method="dense"`` the scaled
  determinant, ``"bordered"`` the matrix-free block-bordered test (see :mod:`continuation._bp`);
* events: ``fn(u, p) - level`` (crossing) or ``d fn / ds`` (minimum / maximum);
* spectral (``ContinuationOptions.stability``): the real part of the mode that crosses the
  imaginary axis (Hopf and its relatives, see :mod:`continuation.spectrum`).

A step is accepted when its corrector converged, the corrected point is within
``max_step_ratio`` steps of its base and the tangent turned by at most ``max_turn``; a branch
that returns to its first point ends as a closed loop.
"""
from __future__ import annotations

import math
import sys
import time
from typing import Callable, Mapping, Optional, Sequence

import numpy as np

from . import _bp, _linalg
from . import spectrum as _spectrum
from .algorithms import PseudoArclength, check_algorithm
from .bounds import Bounds
from .branch import Branch, SpecialPoint, Status
from .context import Context, Point
from .detection import Detection
from .events import Event
from .newton import NewtonResult, _norm, bordered_jacobian, linear_failure, newton
from .options import ContinuationOptions
from .protocol import Problem
from .steps import adapted_step, rejected_step

__all__ = ["continuation", "BranchIterator"]


#: a tangent whose GMRES solve stopped above this relative residual is a failed tangent (its
#: direction, and the turn, fold and orientation tests built on it, cannot be trusted)
TANGENT_RTOL = 1e-2


def _validate(problem, u0, p0, param, algorithm, options, monitors, events):
    if not isinstance(problem, Problem):
        raise ValueError("problem must implement continuation.Problem (residual, jvp, dres_dp, inner)")
    u0 = np.array(u0, dtype=float, copy=True)
    if u0.ndim != 1 or u0.size == 0 or not np.all(np.isfinite(u0)):
        raise ValueError(f"u0 must be a non-empty finite 1-D array; got shape {u0.shape}")
    try:
        p0 = {str(k): float(v) for k, v in dict(p0).items()}
    except (TypeError, ValueError):
        raise ValueError("p0 must be a mapping of parameter names to real numbers") from None
    if not all(math.isfinite(v) for v in p0.values()):
        raise ValueError(f"p0 values must be finite; got {p0}")
    if param not in p0:
        raise ValueError(f"param must be one of the parameter names {sorted(p0)}; got {param!r}")
    check_algorithm(algorithm)
    if not isinstance(options, ContinuationOptions):
        raise ValueError(f"options must be a ContinuationOptions; got {type(options).__name__}")
    if not options.p_min <= p0[param] <= options.p_max:
        raise ValueError(f"p0[{param!r}] must be in [p_min, p_max] = [{options.p_min:g}, "
                         f"{options.p_max:g}]; got {p0[param]!r}")
    monitors = dict(monitors or {})
    for k, f in monitors.items():
        if not callable(f):
            raise ValueError(f"monitors[{k!r}] must be callable fn(u, p) -> float")
    evs = tuple(options.events) + tuple(events)
    names = set()
    for ev in evs:
        if not isinstance(ev, Event):
            raise ValueError(f"events must be Event instances; got {ev!r}")
        if ev.name in names:
            raise ValueError(f"event names must be unique; {ev.name!r} repeated")
        names.add(ev.name)
    return u0, p0, monitors, evs


class _Run(Context, Detection, Bounds):
    """One run: the :class:`~continuation.context.Context` the algorithm sees, the test
    objects, the corrector with the step acceptance tests, and the detection
    (:class:`~continuation.detection.Detection`) and bounds (:class:`~continuation.bounds.Bounds`)
    parts."""

    def __init__(self, problem, p0, param, algorithm, options, monitors, events):
        super().__init__(problem, p0, param, algorithm, options)
        self.monitors, self.events = monitors, events
        self.bp = None                     # branch-point test object (continuation._bp)
        self.locate_work = [0, 0]          # Newton, Krylov iterations spent locating
        self.bp_mode = None
        self.tangent_failure = ""
        self.bp_failures = []              # residuals of unconverged branch-point test solves
        self.spec = None                   # the stability strategy (continuation.spectrum)

    def tangent(self, u, lam, row_u, row_l):
        """Unit tangent at (u, lam) with <tau, row> > 0; returns (tu, tl, krylov); ``tu`` None
        when the solve failed (``self.tangent_failure`` says why)."""
        p = self.p_at(lam)
        A = bordered_jacobian(self.pb, u, p, self.param, row_u, row_l, self.theta)
        rhs = np.zeros(u.size + 1)
        rhs[-1] = 1.0
        x, kit, ok, rel = _linalg.solve(A, rhs, self.nopt)
        if not ok and not np.any(row_u):
            # row (0, row_l): GMRES on the bordered form can stall until its Krylov space holds
            # the answer; the tangent is also (z, 1) with J z = -F_p (J regular: not at a fold)
            J = _linalg.jacobian_operator(self.pb, u, p)
            Fp = np.asarray(self.pb.dres_dp(u, p, self.param), dtype=float)
            z, kit2, ok2, rel2 = _linalg.solve(J, -Fp, self.nopt)
            kit += kit2
            if ok2 or rel2 < rel:
                x, ok, rel = np.append(z, 1.0), ok2, rel2   # (oriented below)
        if not ok and math.isfinite(rel) and rel > TANGENT_RTOL:
            self.tangent_failure = ("the tangent could not be computed: "
                                    + linear_failure(rel, self.nopt))
            return None, None, kit
        if not np.all(np.isfinite(x)) or not np.any(x):
            self.tangent_failure = "the tangent could not be computed (singular bordered Jacobian)"
            return None, None, kit
        tu, tl = self.normalize(x[:-1], float(x[-1]))
        if self.inner_t(tu, tl, row_u, row_l) < 0:
            tu, tl = -tu, -tl
        return tu, tl, kit

    # -- test functions --------------------------------------------------------------------
    def eval_tests(self, pt: Point):
        """Test functions at ``pt`` into ``pt.tests`` (fold, branch point, stability, events)."""
        opt = self.opt
        p = self.p_at(pt.lam)
        t = {"fold_test": pt.tl if opt.detect_folds else math.nan}
        if self.bp is not None:
            A = bordered_jacobian(self.pb, pt.u, p, self.param, pt.tu, pt.tl, self.theta)
            t["bp_test"], kit = self.bp.value(A, self.nopt, pt.extra)
            if "bp_failure" in pt.extra:
                self.bp_failures.append(pt.extra.pop("bp_failure"))
            pt.n_krylov += kit
        exps = None
        if self.spec is not None:
            exps = self.spectrum_at(pt, p)
            t["n_unstable"] = math.nan if exps is None else float(
                _spectrum.n_unstable(exps, self.spec))
            t.update(_spectrum.leading_columns(exps, self.spec.n_leading))
        for ev in self.events:
            if ev.spectral:
                t[ev.column] = (math.nan if exps is None
                                else float(ev.fn(pt.u, p, exps)) - ev.level)
            elif ev.kind == "crossing":
                t[ev.column] = float(ev.fn(pt.u, p)) - ev.level
            else:
                h = ev.fd_step
                fp = float(ev.fn(pt.u + h * pt.tu, self.p_at(pt.lam + h * pt.tl)))
                fm = float(ev.fn(pt.u - h * pt.tu, self.p_at(pt.lam - h * pt.tl)))
                t[ev.column] = (fp - fm) / (2 * h)
        pt.tests = t

    def spectrum_at(self, pt: Point, p):
        """The strategy's spectrum at ``pt`` into ``pt.extra["spectrum"]`` -> its exponents
        (None where it is not available)."""
        n = pt.u.size
        M = pt.extra.get("bp_matrix")
        try:
            sp = self.spec.compute(self.pb, pt.u, p, dense_jacobian=None if M is None else M[:n, :n],
                                   newton_options=self.nopt)
        except _linalg.NUMERICAL_ERRORS:
            sp = None
        pt.extra["spectrum"] = sp
        return None if sp is None else sp.exponents()

    def init_bp(self, pt: Point):
        """Choose the branch-point test (``bp_method``, ``dense_max``) and start it at ``pt``."""
        opt = self.opt
        if not opt.detect_branch_points:
            return
        n = pt.u.size
        mode = opt.bp_method
        self.bp_mode = ("dense" if n <= opt.dense_max else "bordered") if mode == "auto" else mode
        if self.bp_mode == "dense":
            self.bp = _bp.DenseBPTest()
        else:
            self.bp = _bp.BorderedBPTest(n + 1, opt.bp_vectors)
            A = bordered_jacobian(self.pb, pt.u, self.p_at(pt.lam), self.param, pt.tu, pt.tl,
                                  self.theta)
            pt.n_krylov += self.bp.start(A, self.nopt)

    def accept_bp_state(self, pt: Point):
        """After ``pt`` is accepted: let the test update its state and re-evaluate ``pt``."""
        if self.bp is None:
            return
        A = bordered_jacobian(self.pb, pt.u, self.p_at(pt.lam), self.param, pt.tu, pt.tl,
                              self.theta)
        res = self.bp.accept(A, self.nopt, pt.extra)
        if res is not None:
            pt.tests["bp_test"], kit = res
            pt.n_krylov += kit

    # -- corrector -------------------------------------------------------------------------
    def make_point(self, prev: Point, r: NewtonResult, lam: float, d_u, d_l, h) -> Optional[Point]:
        """The point of the corrected ``(r.u, lam)`` reached by step ``h`` from ``prev``: tangent
        (oriented along the step direction), arclength, work counts, test functions."""
        tu, tl, kit = self.tangent(r.u, lam, *self.alg.orientation(prev, d_u, d_l))
        if tu is None:
            return None
        dist = self.norm_t(r.u - prev.u, lam - prev.lam)
        pt = Point(r.u, lam, tu, tl, r.n_newton, r.n_krylov + kit, prev.s + math.copysign(dist, h), h)
        self.eval_tests(pt)
        return pt

    def trial(self, prev, d_u, d_l, h, min_iter: int = 0):
        """Corrected and tested point at step ``h`` -> ``(point or None, NewtonResult, why)``,
        ``why`` the reason a point is None (a failed corrector, the step acceptance guard, a
        failed tangent solve).

        (A converged corrector's solution is finite: Newton only takes finite steps.)"""
        r, lam = self.alg.correct(self, prev, d_u, d_l, h, min_iter)
        if not r.converged:
            return None, r, f"corrector: {r.message}"
        ratio = self.opt.max_step_ratio
        if ratio != math.inf:
            dist = self.norm_t(r.u - prev.u, lam - prev.lam)
            ref = self.alg.step_length(self, prev, d_u, d_l, h)
            if dist > ratio * ref + self.opt.locate_tol:
                return None, r, (f"the corrector converged {dist:.3g} away from the last point, "
                                 f"more than max_step_ratio={ratio:g} x the step {ref:.3g} "
                                 f"(onto another branch)")
        pt = self.make_point(prev, r, lam, d_u, d_l, h)
        return pt, r, None if pt is not None else self.tangent_failure


def _save(rule, i, u, p) -> bool:
    if isinstance(rule, bool):
        return rule
    if callable(rule):
        return bool(rule(i, u, p))
    return rule > 0 and i % rule == 0


class BranchIterator:
    """Continuation as an iterator: each ``next`` is one accepted step.

    ``BranchIterator(problem, u0, p0, param, ...)`` takes the arguments of
    :func:`continuation` and corrects the first point; iterating yields each accepted
    :class:`~continuation.context.Point` (the branch so far is :attr:`branch`, its last record
    the point) until the branch ends (bound, event, loop, callback, ``max_steps`` or failure);
    :attr:`branch` then has its status and message. :func:`continuation` is
    ``for _ in BranchIterator(...): pass``.

    Examples
    --------
    >>> from continuation import ContinuationOptions
    >>> from continuation.examples import Circle
    >>> it = BranchIterator(Circle(), [1.0], {"p": 0.0}, "p",
    ...                     options=ContinuationOptions(ds=0.1, ds_max=0.2, max_steps=5))
    >>> lams = [round(float(pt.lam), 3) for pt in it]
    >>> len(lams), str(it.branch.status), len(it.branch)
    (5, 'steps_done', 6)
    """

    def __init__(self, problem, u0, p0: Mapping[str, float], param: str, *,
                 algorithm=PseudoArclength(), options: ContinuationOptions = ContinuationOptions(),
                 monitors: Optional[Mapping[str, Callable]] = None, events: Sequence[Event] = (),
                 callback: Optional[Callable[[Branch], bool]] = None,
                 initial_tangent: Optional[tuple] = None):
        self.t0 = time.perf_counter()
        u0, p0, monitors, evs = _validate(problem, u0, p0, param, algorithm, options, monitors, events)
        self.run = run = _Run(problem, p0, param, algorithm, options, monitors, evs)
        self.options, self.param, self.callback = options, param, callback
        self.branch = Branch(param, p0, info={"algorithm": algorithm.name, "theta": run.theta,
                                              "n": int(u0.size), "param": param, "n_rejected": 0})
        self.done, self.bar, self.cur, self.prev = False, None, None, None
        self.ds = abs(options.ds)
        self.cos_max = math.cos(options.max_turn)
        self._start(u0, p0, initial_tangent)

    # -- start and end ---------------------------------------------------------------------
    def _start(self, u0, p0, initial_tangent):
        run, options, param = self.run, self.options, self.param
        r0 = newton(run.pb, u0, p0, options.newton, method=run.corrector)
        if not r0.converged:
            return self._end(Status.START_FAILED,
                             f"Newton failed at the start {param}={p0[param]:g}: {r0.message}")
        if initial_tangent is not None:
            row_u = np.asarray(initial_tangent[0], dtype=float)
            row_l = float(initial_tangent[1])
            if row_u.shape != u0.shape:
                raise ValueError(f"initial_tangent[0] must have shape {u0.shape}; got {row_u.shape}")
        else:
            row_u, row_l = np.zeros_like(u0), math.copysign(1.0, options.ds)
        lam0 = p0[param]
        tu, tl, kit = run.tangent(r0.u, lam0, row_u, row_l)
        if tu is None:
            return self._end(Status.START_FAILED, f"at the start: {run.tangent_failure}")
        cur = Point(r0.u, lam0, tu, tl, r0.n_newton, r0.n_krylov + kit)
        run.init_bp(cur)
        self.branch.info["bp_method"] = run.bp_mode        # "dense", "bordered" or None (off)
        run.spec = _spectrum.choose(options.stability, run.pb, u0.size, options.dense_max)
        self.branch.info["stability"] = None if run.spec is None else run.spec.name
        run.eval_tests(cur)
        run.accept_bp_state(cur)
        self._record(cur)
        self.cur = self.first = cur
        self.direction = math.copysign(1.0, options.ds if initial_tangent is None else cur.tl)
        if self.callback is not None and self.callback(self.branch):
            return self._end(Status.CALLBACK_STOP, "stopped by the callback at point 0")
        auto = options.progress is None
        if options.progress or (auto and sys.stderr.isatty()):
            from tqdm.auto import tqdm
            self.bar = tqdm(total=options.max_steps, desc=f"continuation in {param}", leave=False,
                            file=sys.stderr, delay=2.0 if auto else 0.0)

    def _record(self, pt: Point):
        branch, run = self.branch, self.run
        i = len(branch)
        p = run.p_at(pt.lam)
        row = {self.param: pt.lam, "s": pt.s, "ds": pt.ds, "n_newton": pt.n_newton,
               "n_krylov": pt.n_krylov, "norm": _norm(run.pb, pt.u)}
        row.update(pt.tests)
        for k, f in run.monitors.items():
            row[k] = float(f(pt.u, p))
        branch.append(row, pt.u if _save(self.options.save_solutions, i, pt.u, p) else None)

    def _end(self, status, message):
        """Finish the branch (status, message, info); the iteration stops."""
        branch, run, options = self.branch, self.run, self.options
        self.done = True
        if self.bar is not None:
            self.bar.close()
        if self.cur is not None:
            last = len(branch) - 1
            rule = options.save_solutions
            if (not isinstance(rule, bool) and not callable(rule) and rule > 0
                    and last not in branch.solutions):
                branch.solutions[last] = self.cur.u.copy()     # an every-k rule keeps the last
            branch.info["last_tangent_u"] = self.cur.tu.copy()
            branch.info["last_tangent_p"] = float(self.cur.tl)
            branch.info["last_ds"] = self.ds
        if run.bp_failures:
            message += (f"; the branch-point test was not evaluated at {len(run.bp_failures)} "
                        f"points (none can be detected there): "
                        + linear_failure(max(run.bp_failures), options.newton))
        branch.info["bp_unconverged"] = len(run.bp_failures)
        branch.status, branch.message = status, message
        branch.info["wall_s"] = time.perf_counter() - self.t0
        if len(branch):
            rec = branch.records
            branch.info["newton_total"] = int(np.nansum(rec["n_newton"]))
            branch.info["krylov_total"] = int(np.nansum(rec["n_krylov"]))
        branch.info["locate_newton"], branch.info["locate_krylov"] = map(int, run.locate_work)

    # -- one accepted step -----------------------------------------------------------------
    def __iter__(self):
        return self

    def __next__(self) -> Point:
        """The next accepted point (StopIteration once the branch has ended)."""
        if self.done:
            raise StopIteration
        if len(self.branch) > self.options.max_steps:
            self._end(Status.MAX_STEPS, f"{self.options.max_steps} steps done")
            raise StopIteration
        before = self.cur
        end = self._step()
        if end is not None:
            self._end(*end)
        if self.cur is before:                    # ended without a new point
            raise StopIteration
        return self.cur

    def _corrected(self, d_u, d_l):
        """The step with rejection: the accepted corrected point, or None (``self.failure``
        says why)."""
        run, options, cur = self.run, self.options, self.cur
        first_why = None
        while True:
            new, _, why = run.trial(cur, d_u, d_l, self.ds)
            if new is not None and run.inner_t(new.tu, new.tl, cur.tu, cur.tl) < self.cos_max:
                why = f"tangent turned by more than max_turn={options.max_turn:.3g} rad"
            if why is None:
                return new
            first_why = first_why or (self.ds, why)
            self.branch.info["n_rejected"] += 1
            self.ds = rejected_step(self.ds, options)
            if self.ds < options.ds_min:
                msg = (f"step rejected down to ds_min={options.ds_min:g} at point "
                       f"{len(self.branch) - 1} ({self.param}={cur.lam:.12g}): {why}")
                if first_why[1] != why:
                    msg += f" (at the first try, ds={first_why[0]:.3g}: {first_why[1]})"
                self.failure = msg
                return None

    def _landing(self, new, d_u, d_l):
        """Milestones, bounds and the loop closure of the step -> ``(new or None, end)``,
        ``end`` the ``(status, message)`` the branch ends with after ``new`` (None: goes on)."""
        run, branch, cur = self.run, self.branch, self.cur
        tgt = run.crossing_target(cur, new)
        if tgt is not None and tgt[0] == cur.lam:       # on a bound, stepping out of it
            return None, (Status.P_BOUND, f"at the bound {self.param}={cur.lam:.12g} at point "
                                          f"{len(branch) - 1}, the branch leaves [p_min, p_max]")
        if tgt is not None:
            m, hit_bound = tgt
            new, exact = run.land(cur, new, m, d_u, d_l)
            kind = "bound" if hit_bound else "milestone"
            branch.special_points.append(SpecialPoint(kind, len(branch), run.p_at(new.lam),
                                                      new.u.copy(), exact, kind, new.s,
                                                      new.tu.copy(), new.tl, new.lam - m))
            if hit_bound:
                return new, (Status.P_BOUND, f"reached the bound {self.param}={new.lam:.12g} at "
                                             f"point {len(branch)}")
        if self.options.detect_loops and len(branch) >= 3:
            closed = run.loop_closure(self.first, cur, new, d_u, d_l)
            if closed is not None:
                length = abs(closed.s - self.first.s)
                branch.info["loop_length"] = length
                return closed, (Status.CLOSED_LOOP, f"closed loop: back at the first point "
                                f"({self.param}={self.first.lam:.12g}) at point {len(branch)}, "
                                f"loop length {length:.12g}")
        return new, None

    def _step(self):
        """One accepted step into ``self.cur`` -> None, or the ``(status, message)`` the branch
        ends with (after the new point, or, ``self.cur`` unchanged, without one)."""
        run, options, branch, cur = self.run, self.options, self.branch, self.cur
        d_u, d_l = run.alg.step_direction(run, cur, self.prev, self.direction)
        new = self._corrected(d_u, d_l)
        if new is None:
            return Status.STEP_TOO_SMALL, self.failure
        n_it = new.n_newton
        new, end = self._landing(new, d_u, d_l)
        if new is None:
            return end
        sps = run.detect(cur, new, d_u, d_l, len(branch))
        stop_sp = next((sp for sp in sps if sp.kind == "event" and sp.data.get("stop")), None)
        if stop_sp is not None:
            sps = [sp for sp in sps if sp.s <= stop_sp.s]
        run.accept_bp_state(new)
        if not any(sp.kind == "bp" for sp in sps) and stop_sp is None:
            sps = sorted(sps + run.detect_bp_backward(cur, new, d_u, d_l, len(branch)),
                         key=lambda sp: sp.s)
        branch.special_points.extend(sps)
        self.prev, self.cur = cur, new
        self._record(new)
        if self.bar is not None:
            self.bar.set_postfix({self.param: f"{new.lam:.6g}", "ds": f"{self.ds:.2g}"},
                                 refresh=False)
            self.bar.update(1)                     # (refreshes, after the delay)
        if stop_sp is not None:
            return Status.EVENT_STOP, (f"event {stop_sp.name!r} located at {self.param}="
                                       f"{stop_sp.param(self.param):.12g} (before point "
                                       f"{len(branch) - 1})")
        if end is not None:
            return end
        if self.callback is not None and self.callback(branch):
            return Status.CALLBACK_STOP, f"stopped by the callback at point {len(branch) - 1}"
        self.ds = adapted_step(self.ds, n_it, options)     # from the corrector's work
        if len(branch) > options.max_steps:
            return Status.MAX_STEPS, f"{options.max_steps} steps done"
        return None


def continuation(problem, u0, p0: Mapping[str, float], param: str, *,
                 algorithm=PseudoArclength(), options: ContinuationOptions = ContinuationOptions(),
                 monitors: Optional[Mapping[str, Callable]] = None, events: Sequence[Event] = (),
                 callback: Optional[Callable[[Branch], bool]] = None,
                 initial_tangent: Optional[tuple] = None) -> Branch:
    """Trace the branch of ``F(u, p) = 0`` through ``(u0, p0)`` in the parameter ``param``.

    Parameters
    ----------
    problem : Problem
        ``residual``, ``jvp``, ``dres_dp``, ``inner`` and optionally ``precondition``.
    u0 : array_like
        Initial guess of the first point (corrected by Newton at fixed ``p0``).
    p0 : mapping
        All parameters; ``param`` varies, the others stay fixed.
    param : str
        The continuation parameter (a key of ``p0``).
    algorithm : Natural or PseudoArclength
    options : ContinuationOptions
    monitors : dict name -> fn(u, p) -> float, optional
        Quantities recorded at every point (record columns of the same names).
    events : sequence of Event
        Located on the branch (together with ``options.events``).
    callback : callable, optional
        ``callback(branch)`` after each accepted point (the branch so far); a true return value
        ends the run (status ``CALLBACK_STOP``). Use it to append points to a file as they come.
    initial_tangent : (ndarray, float), optional
        Orientation at the first point (``(du, dp)``), e.g. the last tangent of a branch being
        resumed; by default the parameter starts moving in the direction of ``sign(options.ds)``.

    Returns
    -------
    Branch
        Never raises on numerical failure: see ``Branch.status`` / ``Branch.message``.

    Raises
    ------
    ValueError
        Invalid problem, start, parameter name, algorithm, options, monitors or events.

    Examples
    --------
    The unit circle ``u^2 + p^2 = 1`` followed through its fold at ``p = 1``:

    >>> import numpy as np
    >>> from continuation import continuation, ContinuationOptions
    >>> class Circle:
    ...     def residual(self, u, p): return u**2 + p["p"]**2 - 1
    ...     def jvp(self, u, p, v): return 2*u*v
    ...     def dres_dp(self, u, p, name): return np.array([2*p["p"]])
    ...     def inner(self, a, b): return float(np.dot(a, b))
    >>> br = continuation(Circle(), [1.0], {"p": 0.0}, "p",
    ...                   options=ContinuationOptions(ds=0.1, ds_max=0.2, max_steps=30))
    >>> fold = br.folds[0]
    >>> round(fold.param("p"), 10), round(abs(float(fold.u[0])), 4)
    (1.0, 0.0)
    """
    it = BranchIterator(problem, u0, p0, param, algorithm=algorithm, options=options,
                        monitors=monitors, events=events, callback=callback,
                        initial_tangent=initial_tangent)
    for _ in it:
        pass
    return it.branch
