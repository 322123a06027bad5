"""Release a computed traveling wave on the lattice ("propagation verification").

Lattice data from (R, S) for speed c (kappa = 1 is the lattice's eps = 1), contact
j between beads j and j+1 (0-based), the core at contact j0::

    Delta_j(0) = w(j - j0) R(j - j0),      Delta_j'(0) = -c w(j - j0) R'(j - j0)
    d_j(0)     = w(j - j0) S(j - j0),      d_j'(0)     = -c w(j - j0) S'(j - j0)

(R, R', S, S' at the sites by spectral interpolation). Displacements and velocities are
cumulative sums from the far end, X_j = sum_{l >= j} Delta_l (and likewise V, x, v).

In the small-amplitude limit the tail oscillators have no group velocity in the lab frame
(the Hertz contact has no linear stiffness; each bead-resonator pair oscillates at omega = sqrt(1 + 1/nu) =
c k0): the core of the symmetric wave absorbs the tail ahead of it and leaves the tail
behind it. A wave whose front tail is cut off therefore radiates (measured: amplitude
drift 3e-3 at nu = 0.05, 19% at nu = 0.1 over 200 time units). So by default
(``front="keep"``) the front tail is continued over the whole chain ahead as the
periodic repetition of one measured tail period 2 pi/k_tail of the far field
(xi >= xi_far; the period from ``wave.tail_wavenumber``, :func:`tail_period`), tapered only at the
chain's end; that tapered end sends a defect back through the tail (at <= :func:`disturbance_speed`),
so :func:`verify` puts the end ceil(v t_end) sites further ahead than the core travels
(docs/waves.md, "Release of large-tail waves"); the back tail is truncated smoothly by
the window w(xi) = 1 for xi >= -(W - T), cos^2 taper to 0 at xi = -W (default
W = min(L/2, 60), T = 10). ``front="truncate"`` windows both sides (the chain ahead of
the wave then is at rest).

:func:`verify` propagates with the lattice engine (DOP853, tight tolerances) and
measures the speed (arrival times of the core's peak at each contact, recorded on the
dense output), the amplitude drift (the same peaks), the co-moving core profile error
at ``t_end`` and the persistence of the tail behind the core.
"""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from .._validation import check_real
from . import interp
from .box import far_field_start
from .tails import fit_tail

__all__ = ["ReleaseResult", "ReleaseTolerances", "verify", "release_state", "window", "tail_period",
           "disturbance_speed"]


def tail_period(wave) -> float:
    """Period 2 pi/k of the released front tail: k = ``wave.tail_wavenumber`` (the wave-train fit with
    harmonics, :func:`~nanoptera.waves.tails.fit_wave_train`) where finite, else the far-field
    sinusoid's ``wave.tail.wavenumber``; nan for a wave without a tail."""
    k = wave.tail_wavenumber if wave.kind == "nanopteron" else math.nan
    if not math.isfinite(k):
        k = wave.tail.wavenumber
    return 2 * math.pi / k if math.isfinite(k) and k > 0 else math.nan


def disturbance_speed(wave) -> float:
    """Upper bound of the speed at which a disturbance runs through the released tail.

    The chain's end tapers the kept front tail; that defect travels back into the tail (measured
    0.58 sites per time unit at nu = 0.212, c = 1, tail 0.092 of the core) and, where it meets
    the core, the core's amplitude starts to drift (docs/waves.md, "Release of large-tail
    waves"). The tail is a nonlinear wave train of the Hertz contacts (eq. (35): no linear
    stiffness), so its "sound speed" is that of the outer chain linearized at the tail's crest
    strain A: stiffness (3/2) A^{1/2}, speed v = ((3/2) A^{1/2})^{1/2} (0.83 at nu = 0.212; the
    resonators only slow it down). 0 for a wave without a tail.
    """
    a = wave.tail_amplitude if wave.kind == "nanopteron" else 0.0
    return math.sqrt(1.5 * math.sqrt(a)) if a > 0 and math.isfinite(a) else 0.0


def window(xi, W: float, T: float):
    """1 for |xi| <= W - T, cos^2 taper to 0 at |xi| = W, 0 beyond."""
    a = np.abs(np.asarray(xi, dtype=float))
    s = np.clip((a - (W - T)) / T, 0.0, 1.0)
    return np.where(s >= 1.0, 0.0, np.cos(0.5 * math.pi * s) ** 2)


@dataclasses.dataclass(frozen=True)
class ReleaseTolerances:
    """Pass/fail thresholds of :func:`verify` (relative)."""

    speed: float = 1e-4
    amplitude: float = 1e-3
    profile: float = 1e-2


@dataclasses.dataclass(frozen=True, eq=False)
class ReleaseResult:
    """Numbers measured by :func:`verify`.

    Attributes
    ----------
    speed : float
        Measured speed (linear fit of the peak arrival times).
    speed_error : float
        |speed - c| / c.
    amplitude_drift : float
        max_j |A_j - amplitude| / amplitude over the contacts the core crossed.
    profile_error : float
        max over the core (|j - s| <= 5) of |Delta_j(t_end) - R(j - s)| / amplitude, s the
        best-fit position at t_end.
    tail_persistence : float
        Far-field tail amplitude behind the core at t_end over the wave's tail amplitude
        (nan for a solitary wave).
    passed : bool
    checks : dict
        name -> (value, tolerance, ok).
    t_end, n_beads, j0, W, T : float/int
    snapshot_t, snapshot_strain, snapshot_inner_strain : ndarray
        Outer and inner strains Delta_j, d_j at the recorded times (for plots).
    simulation : SimulationResult
    wall_s : float
    """

    speed: float
    speed_error: float
    amplitude_drift: float
    profile_error: float
    tail_persistence: float
    passed: bool
    checks: dict
    t_end: float
    n_beads: int
    j0: int
    W: float
    T: float
    snapshot_t: np.ndarray
    snapshot_strain: np.ndarray
    snapshot_inner_strain: np.ndarray
    simulation: object
    wall_s: float

    def summary(self) -> dict:
        return {"release_speed": self.speed, "release_speed_error": self.speed_error,
                "release_amplitude_drift": self.amplitude_drift, "release_profile_error": self.profile_error,
                "release_tail_persistence": self.tail_persistence, "release_passed": self.passed,
                "release_t_end": self.t_end, "release_n_beads": self.n_beads,
                "release_checks": {k: {"value": v, "tolerance": t, "ok": ok} for k, (v, t, ok) in self.checks.items()},
                "release_wall_s": self.wall_s}


def _site_values(wave, xi, front: str):
    """R, R', S, S' at the points xi (front tail periodically continued if front == "keep")."""
    xi = np.asarray(xi, dtype=float).copy()
    lam = tail_period(wave)
    if front == "keep" and wave.kind == "nanopteron" and math.isfinite(lam):
        a = far_field_start(wave.L)
        far = xi > a
        xi[far] = a + np.mod(xi[far] - a, lam)
    YR = interp.coefficients(wave.u)
    YS = interp.coefficients(wave._half(wave.S))
    return (interp.evaluate(YR, wave.L, xi), interp.evaluate(YR, wave.L, xi, 1),
            interp.evaluate(YS, wave.L, xi), interp.evaluate(YS, wave.L, xi, 1))


def release_state(wave, n_beads: int, j0: int, W: float | None = None, T: float = 10.0, front: str = "keep"):
    """Lattice ``(Chain, InitialState)`` carrying ``wave`` with its core at contact ``j0``.

    Strains Delta_j = w R(j - j0), d_j = w S(j - j0) and their time derivatives -c w R',
    -c w S' (Delta_i(t) = R(i - c t) of eq. (35)/eq. (36)), summed into displacements and velocities.

    Parameters
    ----------
    wave : Wave
        From :func:`~nanoptera.waves.solve.solve_wave`.
    n_beads : int
        Chain length (n_beads - 1 contacts).
    j0 : int
        Contact carrying the core.
    W, T : float
        Half-width of the kept part behind the core and taper length (sites); W <= L/2
        (default min(L/2, 60)).
    front : {"keep", "truncate"}
        ``"keep"`` continues the front tail periodically to the chain's end (tapered over the
        last T sites), ``"truncate"`` windows it like the back tail.

    Returns
    -------
    (Chain, InitialState)
    """
    from .._validation import check_choice
    from ..lattice import Chain, InitialState

    check_choice("front", front, ("keep", "truncate"))
    if wave.kind != "nanopteron" or not math.isfinite(wave.tail.wavenumber):
        front = "truncate"  # no tail to keep (and the box is periodic: never sample past L/2)
    if W is None:
        W = min(wave.L / 2, 60.0)
    W = check_real("W", W, T, wave.L / 2)
    j = np.arange(n_beads - 1)
    xi = (j - j0).astype(float)
    if front == "keep":
        end = (n_beads - 2 - j0) + 1.0
        w = np.where(xi < 0, window(xi, W, T), window(xi, end, T))
    else:
        w = window(xi, W, T)
    inside = w > 0
    r, r1, s, s1 = _site_values(wave, xi[inside], front)
    D = np.zeros(n_beads - 1)
    Dt = np.zeros(n_beads - 1)
    d = np.zeros(n_beads - 1)
    dt = np.zeros(n_beads - 1)
    w = w[inside]
    D[inside] = w * r
    Dt[inside] = -wave.c * w * r1
    d[inside] = w * s
    dt[inside] = -wave.c * w * s1

    def from_strain(s):
        out = np.zeros(n_beads)
        out[:-1] = np.cumsum(s[::-1])[::-1]
        return out

    if wave.nu > 0:
        chain = Chain(n_beads=n_beads, n_plain=0, eps=1.0, nu=wave.nu)
    else:
        chain = Chain(n_beads=n_beads, n_plain=n_beads, eps=0.0, nu=1.0)
    state = InitialState(from_strain(D), from_strain(Dt), from_strain(d), from_strain(dt))
    return chain, state


def _best_shift(YR, L, strain, s0, amp, half=5):
    from scipy.optimize import minimize_scalar

    j = np.arange(strain.shape[0])

    def err(s):
        sel = np.abs(j - s) <= half
        return float(np.sum((strain[sel] - interp.evaluate(YR, L, j[sel] - s)) ** 2))

    r = minimize_scalar(err, bounds=(s0 - 1.0, s0 + 1.0), method="bounded", options={"xatol": 1e-10})
    s = float(r.x)
    sel = np.abs(j - s) <= half
    prof = float(np.max(np.abs(strain[sel] - interp.evaluate(YR, L, j[sel] - s)))) / amp
    return s, prof


def _speed_and_drift(rec, j0: int, travel: int, amp: float):
    """``(speed, drift)`` of the released core: the inverse slope of its peak times against the
    contact index, and the largest relative change of its peak amplitude, over the contacts it
    crossed (3 from either end left out); NaN with fewer than 3 such peaks."""
    pt = np.asarray(rec["primary_time"])
    pa = np.asarray(rec["primary_amplitude"])
    contacts = np.arange(pt.shape[0])
    sel = (contacts >= j0 + 3) & (contacts <= j0 + travel - 3) & np.isfinite(pt)
    if np.count_nonzero(sel) < 3:
        return math.nan, math.nan
    slope, _ = np.polyfit(contacts[sel], pt[sel], 1)
    return 1.0 / slope, float(np.max(np.abs(pa[sel] - amp))) / amp


def _tail_persistence(wave, strain_end, s_end: float, W: float, T: float) -> float:
    """The amplitude of the tail behind the core at the end of the run (:func:`fit_tail` at 10 to
    ``W - T`` sites behind the core at ``s_end``) over the wave's; NaN but for a nanopteron."""
    if wave.kind != "nanopteron":
        return math.nan
    jj = np.arange(strain_end.shape[0]) - s_end
    behind = (jj <= -10) & (jj >= -(W - T))
    if np.count_nonzero(behind) <= 16:
        return math.nan
    x = -jj[behind]
    order = np.argsort(x)
    tf = fit_tail(np.concatenate([[0.0], x[order]]), np.concatenate([[0.0], strain_end[behind][order]]),
                  wave.tail.wavenumber, xi_far=10.0)
    return tf.amplitude / wave.tail_amplitude


def verify(wave, t_end: float = 200.0, *, W: float | None = None, T: float = 10.0, front: str = "keep",
           tolerances: ReleaseTolerances | None = None, rtol: float = 1e-11, atol: float = 1e-14,
           n_snapshots: int = 21, progress=None) -> ReleaseResult:
    """Release ``wave`` on the lattice and measure what it does for ``t_end`` time units.

    Parameters
    ----------
    wave : Wave
        A converged wave from :func:`~nanoptera.waves.solve.solve_wave`.
    t_end : float in (0, inf)
        Run length; the chain holds the core's travel c t_end, plus (front tail kept)
        ceil(v t_end) sites, v = :func:`disturbance_speed`, so that the defect from the chain's
        end does not reach the core before t_end.
    W, T : float
        Window half-width and taper length (lattice sites) of the released tails.
    front : {"keep", "truncate"}
        Continue the front tail over the chain ahead (default) or cut it off.
    tolerances : ReleaseTolerances
        Defaults: speed 1e-4, amplitude 1e-3, co-moving profile 1e-2 (relative).
    rtol, atol : float
        DOP853 tolerances of the lattice run.
    n_snapshots : int
        Strain snapshots recorded (for plots; the last one is at t_end).
    progress : callable, optional
        ``progress(t, t_end)`` while the lattice runs (:func:`~nanoptera.lattice.simulate`'s).

    Returns
    -------
    ReleaseResult
    """
    from ..lattice import PrimaryPeaks, Snapshots, simulate

    t0 = time.perf_counter()
    if not all(hasattr(wave, a) for a in ("u", "L", "N", "nu", "c")):
        raise ValueError(f"wave must be a Wave (from solve_wave); got {type(wave).__name__}")
    t_end = check_real("t_end", t_end, 0.0, math.inf, lo_open=True, hi_open=True)
    tol = tolerances or ReleaseTolerances()
    if W is None:
        W = min(wave.L / 2, 60.0)
    c, amp = wave.c, wave.amplitude
    travel = int(math.ceil(c * t_end))
    j0 = int(math.ceil(W)) + 5
    # the kept front tail: the defect at the chain's end (its taper) runs back at <= v and must
    # not meet the core before t_end (measured: at nu = 0.212 it did at t = 89 on the old chain)
    ahead = int(math.ceil(disturbance_speed(wave) * t_end)) if front == "keep" else 0
    n_beads = j0 + travel + ahead + int(math.ceil(W)) + 10 + int(math.ceil(T))
    chain, state = release_state(wave, n_beads, j0, W, T, front)
    times = tuple(np.linspace(0.0, t_end, n_snapshots))
    sim = simulate(chain, t_end, initial=state, rtol=rtol, atol=atol, progress=progress,
                   record=(PrimaryPeaks(max_peaks=1, threshold=0.5 * amp), Snapshots(times)))
    rec = sim.records
    speed, drift = _speed_and_drift(rec, j0, travel, amp)
    strain_end = np.asarray(rec["snapshot_strain"])[-1]
    s_end, prof = _best_shift(interp.coefficients(wave.u), wave.L, strain_end,
                              j0 + c * float(rec["snapshot_t"][-1]), amp)
    persistence = _tail_persistence(wave, strain_end, s_end, W, T)
    speed_err = abs(speed - c) / c
    checks = {"speed": (speed_err, tol.speed, bool(speed_err <= tol.speed)),
              "amplitude": (drift, tol.amplitude, bool(drift <= tol.amplitude)),
              "profile": (prof, tol.profile, bool(prof <= tol.profile))}
    passed = bool(sim.success and all(ok for _, _, ok in checks.values()))
    return ReleaseResult(speed=speed, speed_error=speed_err, amplitude_drift=drift, profile_error=prof,
                         tail_persistence=persistence, passed=passed, checks=checks, t_end=t_end, n_beads=n_beads,
                         j0=j0, W=W, T=T, snapshot_t=np.asarray(rec["snapshot_t"]),
                         snapshot_strain=np.asarray(rec["snapshot_strain"]),
                         snapshot_inner_strain=np.asarray(rec["snapshot_inner_strain"]), simulation=sim,
                         wall_s=time.perf_counter() - t0)
