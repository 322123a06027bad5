"""The driver: validate, build the observer arrays, run a numba integrator, wrap the result."""
from __future__ import annotations

import inspect
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba.core import types

from .._validation import check_budget, check_choice, check_real
from . import METHOD_NAMES
from . import _kernels as _k
from .chain import Chain
from .dop853 import DOP853
from .observers import (BeadVelocities, EnergyCheckpoints, LastBeadMaxVelocity, LastBeadSettled,
                        PrimaryPeaks, Snapshots, StrainSamples)
from .state import InitialState
from .status import LatticeStatus
from .symplectic import SymplecticIntegrator, Verlet, Yoshida4, Yoshida6

__all__ = ["simulate", "SimulationResult", "METHODS", "ENERGY_DRIFT_BOUND", "check_step_budget",
           "kernels_compiled", "estimate_memory"]

#: a run whose relative energy drift |E(t_final) - E(0)| / |E(0)| exceeds this is a failure
#: (status ``"energy_drift"``): eq. (30) conserves E, and DOP853 at its default tolerances drifts by ~1e-12,
#: the symplectic methods at their default steps by ~1e-7
ENERGY_DRIFT_BOUND = 1e-3

#: The integrator classes by name (the names are :data:`nanoptera.lattice.METHOD_NAMES`).
METHODS = dict(zip(METHOD_NAMES, (DOP853, Verlet, Yoshida4, Yoshida6)))


@dataclass
class SimulationResult:
    """Outcome of :func:`simulate`.

    Attributes
    ----------
    status : LatticeStatus
        ``"reached_t_end"``, ``"stopped_by_event"`` (successes), ``"step_underflow"``,
        ``"non_finite"``, ``"max_steps"``, ``"energy_drift"`` (the relative energy drift
        exceeds ``max_energy_drift``, default :data:`ENERGY_DRIFT_BOUND`) (failures).
    message : str
        Human-readable status, naming the time reached on failure.
    records : dict
        Observer outputs (see :mod:`nanoptera.lattice.observers` for the names).
    n_steps, n_rejected, n_rhs : int
        Accepted steps, rejected steps, right-hand-side (force) evaluations.
    wall_s : float
        Wall time of the integration kernel (excluding validation/compilation).
    final_state : InitialState
        State at ``t_final`` (usable as initial data of a continuation run).
    energy_initial, energy_final, momentum_initial, momentum_final : float
        Conserved quantities at the start and at ``t_final`` (exact step end).
    """

    status: LatticeStatus
    message: str
    t_final: float
    records: dict
    n_steps: int
    n_rejected: int
    n_rhs: int
    wall_s: float
    final_state: InitialState
    chain: Chain
    method: Any
    energy_initial: float
    energy_final: float
    momentum_initial: float
    momentum_final: float

    @property
    def success(self) -> bool:
        return self.status.success

    @property
    def energy_relative_drift(self) -> float:
        """|E(t_final) - E(0)| / |E(0)| (NaN if E(0) = 0)."""
        e0 = self.energy_initial
        return abs(self.energy_final - e0) / abs(e0) if e0 != 0 else math.nan

    def __getitem__(self, name):
        return self.records[name]

    def __repr__(self):
        keys = ", ".join(self.records)
        return (f"SimulationResult(status={self.status.value!r}, message={self.message!r}, "
                f"t_final={self.t_final:g}, n_steps={self.n_steps}, n_rhs={self.n_rhs}, "
                f"records=[{keys}])")


def kernels_compiled(samples: bool = False, method: str | None = None) -> bool:
    """Whether the integrators' numba kernels for runs with (``samples``) or without samples
    (strain or velocity samples, energy checkpoints, snapshots) are compiled in this process or
    cached on this machine for the current source (a first :func:`simulate` then compiles nothing).

    ``method`` (one of :data:`METHODS`) asks about the one driver that method runs (DOP853's or
    the symplectic one); None asks about both."""
    if method is None:
        kernels = (_k.dop853_run, _k.symplectic_run)
    else:
        check_choice("method", method, tuple(METHODS))
        kernels = (_k.dop853_run,) if METHODS[method] is DOP853 else (_k.symplectic_run,)
    for kernel in kernels:
        at = list(inspect.signature(kernel.py_func).parameters).index("samples")
        if any(isinstance(sig[at], types.NoneType) != samples for sig in kernel.signatures):
            continue
        try:
            index = kernel._cache._cache_file._load_index()   # numba's cache index of the kernel
            if not any(isinstance(key[0][at], types.NoneType) != samples for key in index):
                return False
        except Exception:   # another numba: no way to tell, assume it is compiled
            continue
    return True


def _make_method(method, rtol, atol, dt):
    if isinstance(method, (DOP853, SymplecticIntegrator)):
        if rtol is not None or atol is not None or dt is not None:
            raise ValueError("rtol/atol/dt must be set on the integrator object when method is an instance")
        return method
    check_choice("method", method, tuple(METHODS))
    cls = METHODS[method]
    if cls is DOP853:
        kw = {}
        if rtol is not None:
            kw["rtol"] = rtol
        if atol is not None:
            kw["atol"] = atol
        if dt is not None:
            kw["dt"] = dt
        return DOP853(**kw)
    if rtol is not None or atol is not None:
        raise ValueError(f"rtol/atol apply to method 'dop853' only; method {method!r} takes dt")
    return cls() if dt is None else cls(dt=dt)


#: DOP853 at its default tolerances takes about this many steps per contact time (measured on the
#: default impact: 24914 steps to t = 400 at V0 = 1); seconds per step and bead of the drivers
_STEPS_PER_CONTACT_TIME = 62.0
_SECONDS_PER_STEP_BEAD = {"dop853": 1.6e-7, "symplectic": 1e-7}


def estimate_memory(n_beads: int, method="dop853") -> float:
    """Bytes a :func:`simulate` run of ``n_beads`` beads needs (state, integrator work
    vectors, peak records, the chain's own arrays), for a check before anything is built.

    Examples
    --------
    >>> 0.5e6 < estimate_memory(1000) < 5e6
    True
    """
    integ = METHODS[method]() if isinstance(method, str) and method in METHODS else method
    return (_bytes_per_bead(integ) + 64.0) * float(n_beads)


def _bytes_per_bead(integ) -> float:
    """Memory of a run per bead: the state (4 doubles a bead) times the stage and work
    vectors of the integrator (DOP853: 12 stages and 4 work vectors), plus the peak records."""
    vectors = 17 if isinstance(integ, DOP853) else 6
    return 8.0 * 4 * vectors + 8.0 * 2 * 64


def _step_advice(integ) -> str:
    if isinstance(integ, DOP853) and not integ.dt:
        return "lower rtol and atol"
    return "lower --dt" + ("" if isinstance(integ, DOP853) else ", or use method dop853")


def check_step_budget(chain: Chain, t_end: float, initial: InitialState | None = None, method="dop853",
                      rtol: float | None = None, atol: float | None = None, dt: float | None = None,
                      v0: float = 1.0) -> None:
    """Refuse, before running, a :func:`simulate` call that cannot end within its step budget.

    A fixed step needs t_end / dt steps. An adaptive one needs at least one step per
    contact time: a collision at speed V lasts ~ V^((1 - p)/(p + 1)) (for the Hertz
    exponent p = 3/2, V^(-1/5), from the scaling of eq. (32)), one at strain s
    ~ s^((1 - p)/2). :func:`simulate` itself runs until ``max_steps`` and then returns
    status ``"max_steps"``; the command line calls this first, so that a request like
    ``--v0 1e200`` (contact time 1e-40) is refused at once instead of after hours.

    Raises
    ------
    ValueError
        Naming ``t_end``, the estimated number of steps and the budget.

    Examples
    --------
    >>> check_step_budget(Chain(), 400.0)   # the default impact: well within the budget
    """
    t_end = check_real("t_end", t_end, 0.0, math.inf, lo_open=True, hi_open=True)
    integ = _make_method(method, rtol, atol, dt)
    initial = InitialState.impulse(chain, v0) if initial is None else initial
    p = chain.p
    vscale = float(np.max(np.abs(initial.V)))
    sscale = float(np.max(initial.strain, initial=0.0))
    dt = getattr(integ, "dt", None)
    if dt:
        need, why = t_end / dt, f"t_end / dt = {t_end:g} / {dt:g}"
    else:
        scales = [vscale ** ((1 - p) / (p + 1)) if vscale > 0 else math.inf,
                  sscale ** ((1 - p) / 2) if sscale > 0 else math.inf]
        tau = min(scales)
        if not math.isfinite(tau) or tau <= 0:
            return
        need = t_end / tau
        why = (f"the initial speed {vscale:g} makes a contact last ~{tau:.3g} (V^((1-p)/(p+1))), so t_end = {t_end:g} takes "
               f"at least {need:.3g} steps" if scales[0] <= scales[1] else
               f"the initial strain {sscale:g} makes a contact last ~{tau:.3g}, so t_end = {t_end:g} takes "
               f"at least {need:.3g} steps")
    if need > integ.max_steps:
        raise ValueError(f"t_end = {t_end:g} cannot be reached within the step budget max_steps = "
                         f"{integ.max_steps:g}: {why}; lower v0 or t_end")
    steps = need if dt else need * _STEPS_PER_CONTACT_TIME
    per = _SECONDS_PER_STEP_BEAD["dop853" if isinstance(integ, DOP853) else "symplectic"]
    check_budget("n_beads", chain.n_beads, nbytes=_bytes_per_bead(integ) * chain.n_beads,
                 seconds=steps * chain.n_beads * per, what=f"about {steps:.3g} steps to t_end = {t_end:g}")


def _sample_times(every, t_end):
    n = int(math.floor(t_end / every * (1 + 1e-13))) + 1
    return np.arange(n) * every


def _sampled(obs, indices, n, name, t_end):
    """Index array, sample times and NaN-filled outputs of a sampling observer."""
    idx = np.arange(n) if indices is None else np.asarray(indices, dtype=np.int64)
    if idx.min() < 0 or idx.max() > n - 1:
        raise ValueError(f"{name} must be in [0, {n - 1}]; got {indices}")
    t = _sample_times(obs.every, t_end)
    val = np.full((t.size, idx.size), np.nan)
    inner = np.full((t.size, idx.size), np.nan) if obs.inner else np.zeros((0, 0))
    return idx.astype(np.int64), t, val, inner


def _put_samples(rec, name, which, k, t, val, idx, inner_on, inner):
    """Records ``<name>_t``, ``<name>``, ``<name>_<which>`` (+ ``inner_<name>``) of the
    first ``k`` samples a sampling observer took."""
    rec[f"{name}_t"] = t[:k]
    rec[name] = val[:k]
    rec[f"{name}_{which}"] = idx
    if inner_on:
        rec[f"inner_{name}"] = inner[:k]


def _observer_arrays(record, stop, chain: Chain, initial: InitialState, y: np.ndarray, t_end: float):
    """The observers' arrays of the kernels, ``(obs, samples)`` in the order of
    ``_kernels.OBSERVER_ARRAYS`` and ``_kernels.SAMPLE_ARRAYS`` (``samples`` None when ``record``
    takes no samples, so that the kernels without sampling are the ones compiled and run), and the
    names of the observers in ``record``."""
    N, nc, p = chain.n_beads, chain.n_beads - 1, chain.p
    # strain scale of the motion: V0^(2/(p+1)) of an impulse (eq. 32), or the largest
    # initial compression if that is larger (e.g. a released traveling wave)
    vscale = float(np.max(np.abs(initial.V)))
    sscale = max(vscale ** (2.0 / (p + 1.0)), float(np.max(initial.strain, initial=0.0)))
    default_thr = 1e-6 * (sscale if sscale > 0 else 1.0)

    iobs = np.zeros(11, dtype=np.int64)
    fobs = np.zeros(8)
    fobs[0] = default_thr
    fobs[5] = -np.inf
    fobs[6] = math.nan
    empty_f = np.zeros(0)
    empty_2 = np.zeros((0, 0))
    empty_i = np.zeros(0, dtype=np.int64)
    peak_amp = peak_time = empty_2
    peak_count = empty_i
    s_idx, s_t, s_val, s_in = empty_i, empty_f, empty_2, empty_2
    b_idx, b_t, b_val, b_in = empty_i, empty_f, empty_2, empty_2
    e_t, e_val = empty_f, empty_2
    snap_t, snap_val = empty_f, empty_2
    names = set()
    for obs in record:
        kind = type(obs).__name__
        if kind in names:
            raise ValueError(f"record lists {kind} twice")
        names.add(kind)
        if isinstance(obs, PrimaryPeaks):
            iobs[0] = 1
            iobs[1] = obs.max_peaks
            if obs.threshold is not None:
                fobs[0] = obs.threshold
            peak_amp = np.full((nc, obs.max_peaks), np.nan)
            peak_time = np.full((nc, obs.max_peaks), np.nan)
            peak_count = np.zeros(nc, dtype=np.int64)
        elif isinstance(obs, StrainSamples):
            s_idx, s_t, s_val, s_in = _sampled(obs, obs.contacts, nc, "contacts", t_end)
            iobs[4] = int(obs.inner)
        elif isinstance(obs, BeadVelocities):
            b_idx, b_t, b_val, b_in = _sampled(obs, obs.beads, N, "beads", t_end)
            iobs[5] = int(obs.inner)
        elif isinstance(obs, LastBeadMaxVelocity):
            iobs[2] = 1
        elif isinstance(obs, EnergyCheckpoints):
            e_t = np.array([t for t in obs.times if t <= t_end], dtype=float)
            e_val = np.full((e_t.size, 2), np.nan)
        elif isinstance(obs, Snapshots):
            snap_t = np.array([t for t in obs.times if t <= t_end], dtype=float)
            snap_val = np.full((snap_t.size, y.size), np.nan)
        else:
            raise ValueError(f"record entries must be observers from nanoptera.lattice.observers; got {obs!r}")
    if stop is not None:
        iobs[3] = 1
        if stop.hold is not None:
            fobs[3] = stop.hold
        elif chain.resonator_mask[-1] and chain.eps > 0:
            fobs[3] = 2 * math.pi / chain.omega_tail
        else:
            fobs[3] = 0.0

    samples = (s_idx, s_t, s_val, s_in, b_idx, b_t, b_val, b_in, e_t, e_val, snap_t, snap_val)
    sampling = names & {"StrainSamples", "BeadVelocities", "EnergyCheckpoints", "Snapshots"}
    return (iobs, fobs, peak_amp, peak_time, peak_count), samples if sampling else None, names


def _records(obs: tuple, samples: tuple | None, names: set, chain: Chain) -> dict[str, Any]:
    """``SimulationResult.records`` from the observers' arrays after a run."""
    iobs, fobs, peak_amp, peak_time, peak_count = obs
    empty_i, empty_f, empty_2 = np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros((0, 0))
    if samples is None:
        samples = (empty_i, empty_f, empty_2, empty_2) * 2 + (empty_f, empty_2) * 2
    s_idx, s_t, s_val, s_in, b_idx, b_t, b_val, b_in, e_t, e_val, snap_t, snap_val = samples
    rec: dict[str, Any] = {}
    if iobs[0]:
        rec["primary_amplitude"] = peak_amp[:, 0].copy()
        rec["primary_time"] = peak_time[:, 0].copy()
        rec["peak_amplitudes"] = peak_amp
        rec["peak_times"] = peak_time
        rec["peak_threshold"] = float(fobs[0])
    if s_idx.size:
        _put_samples(rec, "strain", "contacts", int(iobs[6]), s_t, s_val, s_idx, iobs[4], s_in)
    if b_idx.size:
        _put_samples(rec, "velocity", "beads", int(iobs[7]), b_t, b_val, b_idx, iobs[5], b_in)
    if iobs[2]:
        rec["v_last_max"] = float(fobs[5])
        rec["t_last_max"] = float(fobs[6])
    if "EnergyCheckpoints" in names:
        k = int(iobs[8])
        rec["energy_t"] = e_t[:k]
        rec["energy"] = e_val[:k, 0]
        rec["momentum"] = e_val[:k, 1]
    if "Snapshots" in names:
        k = int(iobs[9])
        rec["snapshot_t"] = snap_t[:k]
        st = [InitialState.from_flat(chain, snap_val[i]) for i in range(k)]
        n = chain.n_beads
        rec["snapshot_X"] = np.array([s.X for s in st]).reshape(k, n)
        rec["snapshot_V"] = np.array([s.V for s in st]).reshape(k, n)
        rec["snapshot_x"] = np.array([s.x for s in st]).reshape(k, n)
        rec["snapshot_v"] = np.array([s.v for s in st]).reshape(k, n)
        rec["snapshot_strain"] = rec["snapshot_X"][:, :-1] - rec["snapshot_X"][:, 1:]
        rec["snapshot_inner_strain"] = rec["snapshot_x"][:, :-1] - rec["snapshot_x"][:, 1:]
    return rec


def simulate(chain: Chain, t_end: float, initial: InitialState | None = None,
             record=None, method="dop853", rtol: float | None = None,
             atol: float | None = None, dt: float | None = None,
             stop: LastBeadSettled | None = None, v0: float = 1.0,
             max_energy_drift: float = ENERGY_DRIFT_BOUND, progress=None) -> SimulationResult:
    """Integrate the mass-in-mass chain (eq. 30) from t = 0 to ``t_end``.

    Parameters
    ----------
    chain : Chain
    t_end : float
        Final time (> 0).
    initial : InitialState, optional
        Initial data; default ``InitialState.impulse(chain, v0)`` (eq. 31).
    record : sequence of observers, optional
        What to record (see :mod:`nanoptera.lattice.observers`); default
        ``(PrimaryPeaks(), LastBeadMaxVelocity())``.
    method : {"dop853", "verlet", "yoshida4", "yoshida6"} or an integrator object
    rtol, atol : float, optional
        DOP853 tolerances (defaults 1e-12 and 1e-14: V_N to ~4e-9 relative).
    dt : float, optional
        Step of the symplectic methods (defaults: verlet 0.0005, yoshida4 0.01,
        yoshida6 0.01); for DOP853 a fixed step without error control.
    stop : LastBeadSettled, optional
        Stop event; the run then ends with status 1 when it fires.
    v0 : float
        Impulse of the default initial state.
    max_energy_drift : float
        A run that ends with a relative energy drift above this (or a non-finite state)
        is a failure (status -4, or -2), not a success.
    progress : callable, optional
        ``progress(t, t_end)``, called about every :data:`PROGRESS_INTERVAL_S` seconds with the
        time the run has reached (from a watching thread: the kernel releases the GIL), and
        once at the end. The integration is the same with or without it.

    Returns
    -------
    SimulationResult

    Examples
    --------
    >>> from nanoptera.lattice import Chain, simulate, LastBeadMaxVelocity, LastBeadSettled
    >>> r = simulate(Chain(), 400.0, record=[LastBeadMaxVelocity()], stop=LastBeadSettled())
    >>> r.success, 0 < r.records["v_last_max"] < 1
    (True, True)
    """
    t_end, integ, initial, record, max_energy_drift = _checked_call(
        chain, t_end, initial, record, method, rtol, atol, dt, stop, v0, max_energy_drift)
    y = initial.to_flat(chain)
    obs, samples, names = _observer_arrays(record, stop, chain, initial, y, t_end)
    e0, m0 = _k.energy_momentum(y, chain.n_beads, chain.n_resonators, chain.resonator_index, chain.eps,
                                chain.nu, chain.p)
    if progress is not None and not callable(progress):
        raise ValueError(f"progress must be a callable or None; got {progress!r}")
    stats, wall = _integrate(integ, chain, y, t_end, obs, samples, progress)
    t_final, n_steps, n_rej, n_rhs, code = stats
    e1, m1 = _k.energy_momentum(y, chain.n_beads, chain.n_resonators, chain.resonator_index, chain.eps,
                                chain.nu, chain.p)
    status, msg = _outcome(LatticeStatus.from_code(code), integ, y, e0, e1, t_final, t_end, max_energy_drift)
    rec = _records(obs, samples, names, chain)
    return SimulationResult(
        status=status, message=msg, t_final=float(t_final), records=rec,
        n_steps=int(n_steps), n_rejected=int(n_rej), n_rhs=int(n_rhs), wall_s=wall,
        final_state=InitialState.from_flat(chain, y), chain=chain, method=integ,
        energy_initial=float(e0), energy_final=float(e1),
        momentum_initial=float(m0), momentum_final=float(m1))


def _checked_call(chain, t_end, initial, record, method, rtol, atol, dt, stop, v0, max_energy_drift):
    """The arguments of :func:`simulate`, checked: ``(t_end, integrator, initial, record,
    max_energy_drift)`` with the defaults filled in (a one-line ValueError otherwise)."""
    if not isinstance(chain, Chain):
        raise ValueError(f"chain must be a Chain; got {type(chain).__name__}")
    t_end = check_real("t_end", t_end, 0.0, math.inf, lo_open=True, hi_open=True)
    max_energy_drift = check_real("max_energy_drift", max_energy_drift, 0.0, math.inf, lo_open=True)
    integ = _make_method(method, rtol, atol, dt)
    if initial is None:
        initial = InitialState.impulse(chain, v0)
    if not isinstance(initial, InitialState):
        raise ValueError(f"initial must be an InitialState; got {type(initial).__name__}")
    check_budget("n_beads", chain.n_beads, nbytes=_bytes_per_bead(integ) * chain.n_beads)
    if record is None:
        record = (PrimaryPeaks(), LastBeadMaxVelocity())
    elif not isinstance(record, (list, tuple)):
        record = (record,)
    if stop is not None and not isinstance(stop, LastBeadSettled):
        raise ValueError(f"stop must be None or LastBeadSettled(); got {stop!r}")
    return t_end, integ, initial, record, max_energy_drift


def _integrate(integ, chain: Chain, y: np.ndarray, t_end: float, obs: tuple, samples: tuple | None,
               progress=None):
    """Run the integrator's kernel on the flat state ``y`` (in place) from 0 to ``t_end`` with the
    observers' arrays ``obs``, ``samples``: ``(stats, wall_s)`` with stats = [t_final, n_steps,
    n_rejected, n_rhs, status code]. ``progress(t, t_end)``: told the time reached while the kernel
    runs (:class:`_Watch`)."""
    N, M, ridx = chain.n_beads, chain.n_resonators, chain.resonator_index
    rpos = np.full(N, -1, dtype=np.int64)
    rpos[ridx] = np.arange(M)
    stats = np.zeros(5)
    common = (N, M, ridx, rpos, chain.eps, chain.nu, chain.p, chain.p == 1.5, obs, samples, stats)
    t0 = time.perf_counter()
    with _Watch(stats, t_end, progress):
        if isinstance(integ, DOP853):
            h_init, n_rhs = integ.first_step or 0.0, 0
            if not (integ.dt or h_init):
                h_init, n_rhs = initial_step(y, t_end, integ.rtol, integ.atol, chain), 1
            _k.dop853_run(y, 0.0, t_end, integ.rtol, integ.atol,
                          h_init, integ.dt or 0.0, integ.max_steps, *common,
                          beta=integ.beta, safety=integ.safety, min_factor=integ.min_factor,
                          max_factor=integ.max_factor)
            stats[3] += n_rhs
        else:
            _k.symplectic_run(y, 0.0, t_end, integ.dt, integ.weights, integ.max_steps, *common)
    return stats, time.perf_counter() - t0


def _flat_derivative(y: np.ndarray, chain: Chain) -> np.ndarray:
    """dy/dt of the flat state (eq. 30) by the driver's force kernel :func:`~._kernels.accel` on the
    packed displacements (the values the DOP853 driver computes)."""
    N, M = chain.n_beads, chain.n_resonators
    q = np.concatenate([y[:N], y[2 * N:2 * N + M]])
    a = np.empty(N + M)
    with np.errstate(divide="ignore"):   # 1/nu as the driver computes it (inf for nu = 0)
        inv_nu = float(np.float64(1.0) / np.float64(chain.nu))
    _k.accel(q, a, np.empty(max(N - 1, 1)), N, M, chain.resonator_index, chain.eps, inv_nu, chain.p,
             chain.p == 1.5)
    return np.concatenate([y[N:2 * N], a[:N], y[2 * N + M:], a[N:]])


def _rms_scaled(a: np.ndarray, y: np.ndarray, rtol: float, atol: float) -> float:
    """RMS of ``a / (atol + rtol |y|)``, summed in order (as a loop in the driver would)."""
    s = 0.0
    for ai, yi in zip(a.tolist(), y.tolist()):
        w = ai / (atol + abs(yi) * rtol)
        s += w * w
    return np.float64(math.sqrt(s / a.shape[0]))


def initial_step(y: np.ndarray, span: float, rtol: float, atol: float, chain: Chain) -> float:
    """Hairer's initial step for order 7 (scipy's ``select_initial_step``: one force evaluation
    beyond the derivative at the start) of the DOP853 run from the flat state ``y`` over ``span``.
    Float64 arithmetic as in the driver (a zero or non-finite value gives inf/nan, not an error)."""
    with np.errstate(all="ignore"):
        return float(_initial_step(y, np.float64(span), rtol, atol, chain))


def _initial_step(y, span, rtol, atol, chain):
    """:func:`initial_step` itself (the driver's order of operations)."""
    f0 = _flat_derivative(y, chain)
    d0, d1 = _rms_scaled(y, y, rtol, atol), _rms_scaled(f0, y, rtol, atol)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    h0 = min(h0, span)
    d2 = _rms_scaled(_flat_derivative(y + h0 * f0, chain) - f0, y, rtol, atol) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    return min(100.0 * h0, h1, span)


#: seconds between two calls of a run's ``progress``
PROGRESS_INTERVAL_S = 0.25


class _Watch:
    """While a kernel runs (it releases the GIL and keeps the time it has reached in
    ``stats[0]``), a daemon thread calls ``progress(stats[0], t_end)`` every
    :data:`PROGRESS_INTERVAL_S`; once more when the run ends. Nothing without ``progress``."""

    def __init__(self, stats: np.ndarray, t_end: float, progress):
        self.stats, self.t_end, self.progress = stats, t_end, progress
        self._done = None
        self._thread = None

    def _loop(self) -> None:
        while not self._done.wait(PROGRESS_INTERVAL_S):
            self.progress(float(self.stats[0]), self.t_end)

    def __enter__(self):
        if self.progress is not None:
            import threading

            self._done = threading.Event()
            self._thread = threading.Thread(target=self._loop, name="simulate-progress", daemon=True)
            self._thread.start()
        return self

    def __exit__(self, *exc):
        if self._thread is not None:
            self._done.set()
            self._thread.join()
            self.progress(float(self.stats[0]), self.t_end)
        return False


def _outcome(status: LatticeStatus, integ, y, e0, e1, t_final, t_end, max_energy_drift):
    """The run's final status and message: a success with a non-finite state or an energy drift
    above ``max_energy_drift`` is a failure; failures name the time reached."""
    if status.success and not (math.isfinite(e1) and np.all(np.isfinite(y))):
        status = LatticeStatus.NON_FINITE
    drift = abs(e1 - e0) / abs(e0) if e0 != 0 else 0.0
    msg = status.message
    if status.success and drift > max_energy_drift:
        status = LatticeStatus.ENERGY_DRIFT
        msg = (f"energy drift {drift:.3g} above the bound {max_energy_drift:g} at t = {t_final:.17g}: the "
               f"step is too large for this wave ({_step_advice(integ)})")
    elif not status.success:
        msg = f"{msg} at t = {t_final:.17g} (t_end = {t_end:g})"
    elif status == LatticeStatus.STOPPED_BY_EVENT:
        msg = f"stopped by event LastBeadSettled at t = {t_final:.17g}"
    return status, msg
