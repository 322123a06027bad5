"""Tails of nanopterons: far-field sinusoid fit, residue prediction, canonical tail.

* :func:`fit_tail` fits the far field (|xi| >= xi_far, away from the core) of an even
  box profile to ``A cos(k xi + theta) + b`` by nonlinear least squares seeded at k0
  (A, theta, b by linear least squares inside, k by ``scipy.optimize.least_squares``).
* :func:`residue_prediction`: the leading-order tail of the infinite-line
  principal-value solution. Near the pole M_R ~ r/(k - k0) with
  r = h(k0)/(2 c^4 k0) (:func:`~nanoptera.waves.symbol.pole_residue`); the PV inverse
  transform of r F_hat/(k - k0) + (the mirror pole) gives
  ``R_tail(xi) ~ -A_pv sin(k0 |xi|)`` with ``A_pv = r |int F(xi) cos(k0 xi) dxi|``,
  F = R_+^{3/2} of the core. Any other tail adds a homogeneous ``B cos(k0 xi)`` and has
  amplitude sqrt(A_pv^2 + B^2) >= A_pv, so A_pv predicts the canonical (minimal) tail;
  in the even periodic box it is realized near box phase 1/2.
* :func:`canonical_tail` minimizes the measured tail amplitude over the box phase
  with a bounded 1-D optimizer (``scipy.optimize.minimize_scalar``), warm-starting each
  solve from the previous one on a fixed index grid.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from . import symbol

__all__ = ["TailFit", "fit_tail", "far_field_start", "residue_prediction", "CanonicalTail", "canonical_tail"]


@dataclasses.dataclass(frozen=True)
class TailFit:
    """Far-field fit R(xi) ~ amplitude cos(wavenumber xi + phase) + offset on [xi_far, L/2].

    ``quality`` is the rms misfit over the amplitude (small = a clean sinusoid).
    """

    amplitude: float
    phase: float
    wavenumber: float
    offset: float
    rms: float
    quality: float
    xi_far: float
    k0: float

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


def far_field_start(L: float) -> float:
    """Start of the far field: |xi| >= min(10, max(6, L/8)).

    The Hertz core decays super-exponentially (R(5)/R(0) ~ 1e-15 for nu = 0, any c).
    """
    return min(10.0, max(6.0, L / 8.0))


def _linear_fit(x, y, k):
    A = np.column_stack([np.cos(k * x), np.sin(k * x), np.ones_like(x)])
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    return coef, y - A @ coef


def fit_tail(xi: np.ndarray, R: np.ndarray, k0: float, *, xi_far: float | None = None) -> TailFit:
    """Fit the far field of an even half-grid profile (``xi`` >= 0) to a sinusoid near k0.

    Least squares of R(xi) ~ A cos(k xi + theta) + b on ``xi >= xi_far``: A, theta, b linear,
    the wavenumber k nonlinear, seeded at the pole k0 of eqn7 and bounded to within one
    spectral spacing 2 pi/(window length) of it.

    Parameters
    ----------
    xi : ndarray
        Half-grid points 0 = xi_0 < ... < xi_{N/2} = L/2.
    R : ndarray
        Profile at ``xi``.
    k0 : float
        Pole of eqn7, sqrt(1 + 1/nu)/c (``inf`` for nu = 0).
    xi_far : float, optional
        Start of the far field (default :func:`far_field_start`).

    Returns
    -------
    TailFit
        For nu = 0 (k0 = inf) the amplitude is max |R| over the far field, wavenumber nan.

    Examples
    --------
    >>> import numpy as np
    >>> xi = np.linspace(0.0, 40.0, 2001)
    >>> tf = fit_tail(xi, 0.01 * np.cos(3.01 * xi + 0.4), 3.0)
    >>> round(tf.amplitude, 8), round(tf.wavenumber, 8)
    (0.01, 3.01)
    """
    from scipy.optimize import least_squares

    L = 2 * float(xi[-1])
    if xi_far is None:
        xi_far = far_field_start(L)
    sel = xi >= xi_far
    x, y = xi[sel], R[sel]
    if not math.isfinite(k0) or x.size < 8:
        amp = float(np.max(np.abs(y))) if y.size else math.nan
        return TailFit(amp, 0.0, math.nan, 0.0, amp, math.nan, xi_far, k0)

    def res(kk):
        return _linear_fit(x, y, kk[0])[1]

    dk = 2 * math.pi / (x[-1] - x[0])
    sol = least_squares(res, [k0], bounds=([k0 - dk], [k0 + dk]), x_scale=[dk], xtol=1e-14, ftol=1e-14)
    k = float(sol.x[0])
    (a, b, off), r = _linear_fit(x, y, k)
    amp = math.hypot(a, b)
    phase = math.atan2(-b, a)
    rms = float(np.sqrt(np.mean(r * r)))
    return TailFit(amp, phase, k, float(off), rms, rms / amp if amp > 0 else math.inf, xi_far, k0)


def residue_prediction(xi: np.ndarray, R: np.ndarray, nu: float, c: float, *, xi_far: float | None = None) -> float:
    """Leading-order tail amplitude A_pv = r |int F cos(k0 xi) dxi| from the core (|xi| < xi_far).

    r = h(k0)/(2 c^4 k0) is the residue of the eqn7 multiplier at its pole
    (:func:`~nanoptera.waves.symbol.pole_residue`) and F = R_+^{3/2}; the integral is the
    trapezoid rule over the core of the even profile (both sides).

    Parameters
    ----------
    xi, R : ndarray
        Half grid and profile (even about 0), e.g. ``wave.xi_half``, ``wave.u``.
    nu, c : float
        Mass ratio and speed.
    xi_far : float, optional
        End of the core (default :func:`far_field_start`).

    Returns
    -------
    float
        A_pv (0 for nu = 0).
    """
    kk = symbol.k0(nu, c)
    if not math.isfinite(kk):
        return 0.0
    L = 2 * float(xi[-1])
    if xi_far is None:
        xi_far = far_field_start(L)
    dx = xi[1] - xi[0]
    F = np.maximum(R, 0.0) ** 1.5
    w = np.where(xi < xi_far, 1.0, 0.0)
    w[0] = 0.5
    integral = 2 * dx * float(np.sum(w * F * np.cos(kk * xi)))
    return symbol.pole_residue(nu, c) * abs(integral)


@dataclasses.dataclass(frozen=True)
class CanonicalTail:
    """Result of :func:`canonical_tail`: minimal tail amplitude over the box phase.

    Attributes: amplitude, box_phase, wave (the :class:`Wave` at the minimum),
    predicted (residue prediction A_pv), ratio (amplitude / predicted),
    n_solves, history (list of (box_phase, tail amplitude)), status, message.
    """

    amplitude: float
    box_phase: float
    wave: object
    predicted: float
    ratio: float
    n_solves: int
    history: tuple
    status: str
    message: str


def canonical_tail(nu: float, c: float, *, wavelengths: int | None = None, bounds=(0.05, 0.95),
                   xatol: float = 1e-4, dx: float | None = None, tol: float = 1e-12, **solve_kw) -> CanonicalTail:
    """Minimal tail amplitude over the box phase phi (bounded 1-D optimization, not a grid).

    Parameters
    ----------
    nu : float in (0, inf)
    c : float in (0, inf)
    wavelengths : int, optional
        Tail wavelengths m of the box (default: a box of about ``L_NANOPTERON``).
    bounds : (float, float)
        Search interval for phi inside (0, 1).
    xatol : float
        Absolute tolerance on phi.
    dx, tol, **solve_kw
        Passed to :func:`~nanoptera.waves.solve.solve_wave`.

    Returns
    -------
    CanonicalTail
    """
    from scipy.optimize import minimize_scalar

    from .._validation import check_real
    from .box import Box
    from .solve import solve_wave

    nu = check_real("nu", nu, 0.0, lo_open=True)
    c = check_real("c", c, 0.0, lo_open=True)
    lo = check_real("bounds[0]", bounds[0], 0.0, 1.0, lo_open=True, hi_open=True)
    hi = check_real("bounds[1]", bounds[1], lo, 1.0, lo_open=True, hi_open=True)
    box = Box.make(nu, c, wavelengths=wavelengths, box_phase=0.5, dx=dx, warn=False)
    m = box.wavelengths
    n_points = box.N
    state = {"u": None, "best": None}
    history = []

    def objective(phi):
        w = solve_wave(nu, c, wavelengths=m, box_phase=phi, n_points=n_points, tol=tol,
                       seed=state["u"], **solve_kw)
        if not w.converged:
            w = solve_wave(nu, c, wavelengths=m, box_phase=phi, n_points=n_points, tol=tol, **solve_kw)
        amp = w.tail_amplitude if w.converged else math.inf
        history.append((float(phi), float(amp)))
        if w.converged:
            state["u"] = w.u
            if state["best"] is None or amp < state["best"].tail_amplitude:
                state["best"] = w
        return amp

    opt = minimize_scalar(objective, bounds=(lo, hi), method="bounded", options={"xatol": xatol})
    best = state["best"]
    if best is None:
        return CanonicalTail(math.nan, math.nan, None, math.nan, math.nan, len(history), tuple(history),
                             "failed", "no box phase gave a converged nanopteron")
    pred = residue_prediction(best.xi_half, best.u, nu, c)
    return CanonicalTail(best.tail_amplitude, best.box_phase, best, pred,
                         best.tail_amplitude / pred if pred > 0 else math.nan, len(history), tuple(history),
                         "converged" if opt.success else "max_iter",
                         f"bounded minimization over box phase in [{lo:g}, {hi:g}]: {opt.message}")
