"""Tails of nanopterons: far-field fits, residue prediction, canonical tail.

* :func:`fit_tail` fits the far field (|xi| >= xi_far, away from the core) of an even
  box profile to ``A cos(k xi + theta) + b`` by nonlinear least squares seeded at k0
  (A, theta, b by linear least squares inside, k by a secant on the variable-projection
  gradient), or at k = k0 held (``wavenumber="fixed"``): the tail amplitude and phase that
  :class:`~nanoptera.waves.Wave` reports, and the families' monitors.
* :func:`fit_wave_train` fits the far field to a periodic wave train with
  :data:`TAIL_HARMONICS` harmonics: *the* measured tail wavenumber k_tail of the toolkit, the
  one that defines the tail-referenced boxes (``solve_wave(..., phase_reference="tail")`` and
  :class:`nanoptera.families.TailBoxProblem`). A single sinusoid fitted to a nonlinear tail
  over a window that does not hold a whole number of periods is biased by the harmonics.
* :func:`residue_prediction`: the leading-order tail of the infinite-line
  principal-value solution. Near the pole M_R ~ r/(k - k0) with
  r = h(k0)/(2 c^4 k0) (:func:`~nanoptera.waves.symbol.pole_residue`); the PV inverse
  transform of r F_hat/(k - k0) + (the mirror pole) gives
  ``R_tail(xi) ~ -A_pv sin(k0 |xi|)`` with ``A_pv = r |int F(xi) cos(k0 xi) dxi|``,
  F = R_+^{3/2} of the core. Any other tail adds a homogeneous ``B cos(k0 xi)`` and has
  amplitude sqrt(A_pv^2 + B^2) >= A_pv, so A_pv predicts the canonical (minimal) tail;
  in the even periodic box it is realized near box phase 1/2.
(The canonical tail, the minimum over the box phase, is :mod:`nanoptera.waves.canonical`.)
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from .._validation import check_choice, check_int
from . import symbol
from .box import far_field_start

__all__ = ["TailFit", "fit_tail", "WaveTrainFit", "fit_wave_train", "TAIL_HARMONICS", "far_field_start",
           "residue_prediction"]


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

    def signed(self, L: float) -> float:
        """The coefficient of ``cos(wavenumber (xi - L/2))``: the tail shape that a box of length
        ``L`` symmetric about ``L/2`` allows, ``amplitude cos(wavenumber L/2 + phase)`` (it
        changes sign where the amplitude, its modulus, passes through zero)."""
        return self.amplitude * math.cos(0.5 * self.wavenumber * L + self.phase)


def _uniform(x) -> tuple[float, float] | None:
    """``(x0, h)`` if ``x`` is the uniform grid x0 + j h to round-off (a window of the half grid),
    else None."""
    n = x.size
    if n < 2:
        return None
    x0, h = float(x[0]), float(x[-1] - x[0]) / (n - 1)
    if not h > 0 or np.max(np.abs(x - (x0 + h * np.arange(n)))) > 1e-13 * max(abs(x0), abs(float(x[-1]))):
        return None
    return x0, h


#: the uniform-grid phases e^{i k (x0 + j h)} are products of blocks of this many
PHASE_BLOCK = 256


def _phases(x, k, grid):
    """e^{i k x}: on a uniform grid (``grid`` = (x0, h) of :func:`_uniform`) as the products
    e^{i k (x0 + B h q)} e^{i k h r} (j = B q + r, two short exponentials and one product per
    point, as accurate as the exponential of k x itself: each factor's argument rounds as k x does),
    else the exponential itself."""
    if grid is None:
        return np.exp(1j * (k * x))
    x0, h = grid
    n, B = x.size, PHASE_BLOCK
    q = np.arange((n + B - 1) // B)
    return np.multiply.outer(np.exp(1j * (k * (x0 + (B * h) * q))), np.exp(1j * (k * h) * np.arange(B))).ravel()[:n]


def _inverse3(G) -> tuple:
    """The inverse of the symmetric 3 x 3 matrix ``G`` (rows of floats) by its adjugate, as rows
    of floats (the normal matrix of :func:`_projected` is well conditioned: nearly orthogonal
    columns)."""
    (a, b, c), (_, d, e), (_, _, f) = G
    A, B, C = d * f - e * e, c * e - b * f, b * e - c * d
    D, E, F = a * f - c * c, b * c - a * e, a * d - b * b
    det = a * A + b * B + c * C
    return (A / det, B / det, C / det), (B / det, D / det, E / det), (C / det, E / det, F / det)


def _apply3(Gi, v) -> tuple:
    """The product of the rows ``Gi`` of :func:`_inverse3` with the 3-vector ``v`` (floats)."""
    return tuple(r0 * v[0] + r1 * v[1] + r2 * v[2] for r0, r1, r2 in Gi)


def _projected(x, y, k, grid=None, sum_y=None):
    """The linear least-squares fit of ``a cos(kx) + b sin(kx) + d`` to y at k (normal equations:
    the three columns are nearly orthogonal over a window of many periods): coefficients (a, b, d),
    residual r, the variable-projection gradient g = d(|r|^2/2)/dk = -r . (dA/dk coef) (exact:
    r is orthogonal to the columns of A) and the Gauss-Newton curvature |P_perp dA/dk coef|^2.
    The columns are the real and imaginary parts of z = e^{ikx} (:func:`_phases`): the normal
    matrix from sum z, sum z^2 and n, its right-hand side from y . z (``sum_y``: sum y if known)."""
    z = _phases(x, k, grid)
    zr, zi = z.real, z.imag
    n = x.size
    sz, sz2 = complex(np.sum(z)), complex(np.dot(z, z))
    cc, ss, cs = 0.5 * (n + sz2.real), 0.5 * (n - sz2.real), 0.5 * sz2.imag
    Gi = _inverse3(((cc, cs, sz.real), (cs, ss, sz.imag), (sz.real, sz.imag, float(n))))
    coef = _apply3(Gi, (float(zr @ y), float(zi @ y), float(y.sum()) if sum_y is None else sum_y))
    r = y - coef[2] - (z * complex(coef[0], -coef[1])).real           # a cos + b sin = Re((a - i b) z)
    d = x * (z * complex(coef[1], coef[0])).real                       # b cos - a sin = Re((b + i a) z)
    Ad = (float(zr @ d), float(zi @ d), float(d.sum()))
    GiAd = _apply3(Gi, Ad)
    return coef, r, -float(r @ d), float(d @ d) - (Ad[0] * GiAd[0] + Ad[1] * GiAd[1] + Ad[2] * GiAd[2])


#: fit_tail: Newton-secant steps on the gradient at most, and the relative step that ends them
SINUSOID_MAX_STEPS = 40
SINUSOID_KTOL = 1e-14


def _sinusoid_wavenumber(x, y, k0: float, dk: float):
    """``(k, coef, r)``: the wavenumber in [k0 - dk, k0 + dk] of the least-squares sinusoid, a zero
    of the variable-projection gradient g(k) (a Gauss-Newton step from k0, then secant steps on g,
    superlinear, each kept inside the bounds and inside the last bracket of a sign change), and
    the linear fit there (the last step, below 1e-14 relative, changes it by round-off only)."""
    lo, hi = k0 - dk, k0 + dk
    grid, sum_y = _uniform(x), float(y.sum())
    k, (coef, r, g, h) = k0, _projected(x, y, k0, grid, sum_y)
    prev = None
    for _ in range(SINUSOID_MAX_STEPS):
        if g == 0.0 or not (h > 0 and math.isfinite(g)):
            break
        step = -g / h
        if prev is not None and g != prev[1]:
            step = -g * (k - prev[0]) / (g - prev[1])
        if prev is not None and (g > 0) != (prev[1] > 0):          # a bracket: stay inside it
            a, b = sorted((k, prev[0]))
            lo, hi = max(lo, a), min(hi, b)
        k_new = min(max(k + step, lo), hi)
        if abs(k_new - k) <= SINUSOID_KTOL * abs(k):
            break
        prev = (k, g)
        k = k_new
        coef, r, g, h = _projected(x, y, k, grid, sum_y)
    return k, coef, r


#: how :func:`fit_tail` treats the wavenumber: fitted near ``k0``, or held at ``k0``
TAIL_WAVENUMBERS = ("fit", "fixed")


def fit_tail(xi: np.ndarray, R: np.ndarray, k0: float, *, xi_far: float | None = None,
             wavenumber: str = "fit") -> TailFit:
    """Fit the far field of an even half-grid profile (``xi`` >= 0) to a sinusoid near k0.

    Least squares of R(xi) ~ A cos(k xi + theta) + b on ``xi >= xi_far``: A, theta, b linear,
    the wavenumber k nonlinear, seeded at the pole k0 of eq. (37) and bounded to within one
    spectral spacing 2 pi/(window length) of it. The k of the minimum is a zero of the exact
    variable-projection gradient (Golub-Pereyra), found by a Gauss-Newton step and secant steps
    to 1e-14 relative (the minimizer of ``scipy.optimize.least_squares`` on the same problem
    to its tolerance; tests/waves/test_diagnostics.py). With ``wavenumber="fixed"`` k is k0
    and the fit is the linear least squares alone (linear in R, so as smooth as R along a
    branch: the fit of the families' monitors, :func:`nanoptera.families.fit_box_tail`).

    Parameters
    ----------
    xi : ndarray
        Half-grid points 0 = xi_0 < ... < xi_{N/2} = L/2.
    R : ndarray
        Profile at ``xi``.
    k0 : float
        Pole of eq. (37), sqrt(1 + 1/nu)/c (``inf`` for nu = 0), or the wavenumber itself
        (``wavenumber="fixed"``).
    xi_far : float, optional
        Start of the far field (default :func:`far_field_start`).
    wavenumber : {"fit", "fixed"}
        Fit k near k0 (at least 8 far-field points), or hold it at k0 (at least 4).

    Returns
    -------
    TailFit
        For nu = 0 (k0 = inf), or too few far-field points, the amplitude is max |R| over the
        far field, wavenumber nan.

    Examples
    --------
    >>> import numpy as np
    >>> xi = np.linspace(0.0, 40.0, 2001)
    >>> tf = fit_tail(xi, 0.01 * np.cos(3.01 * xi + 0.4), 3.0)
    >>> round(tf.amplitude, 8), round(tf.wavenumber, 8)
    (0.01, 3.01)
    """
    fixed = check_choice("wavenumber", wavenumber, TAIL_WAVENUMBERS) == "fixed"
    L = 2 * float(xi[-1])
    if xi_far is None:
        xi_far = far_field_start(L)
    sel = xi >= xi_far
    x, y = xi[sel], R[sel]
    if not math.isfinite(k0) or x.size < (4 if fixed else 8):
        amp = float(np.abs(y).max()) if y.size else math.nan
        return TailFit(amp, 0.0, math.nan, 0.0, amp, math.nan, xi_far, k0)
    if fixed:
        k = float(k0)
        basis = np.column_stack([np.cos(k * x), np.sin(k * x), np.ones_like(x)])
        (a, b, off), *_ = np.linalg.lstsq(basis, y, rcond=None)
        r = y - basis @ np.array([a, b, off])
    else:
        k, (a, b, off), r = _sinusoid_wavenumber(x, y, float(k0), 2 * math.pi / (x[-1] - x[0]))
    amp = math.hypot(a, b)
    phase = math.atan2(-b, a)
    rms = float(np.sqrt(np.mean(r * r)))
    return TailFit(amp, phase, k, float(off), rms, rms / amp if amp > 0 else math.inf, xi_far, k0)


#: harmonics of the far-field wave train fitted by :func:`fit_wave_train` (fewer where the window
#: or the grid cannot carry them)
TAIL_HARMONICS = 8
#: starts of :func:`fit_wave_train`
WAVE_TRAIN_STARTS = ("sinusoid", "given")


@dataclasses.dataclass(frozen=True, eq=False)
class WaveTrainFit:
    """Far-field fit ``R(xi) ~ offset + sum_h cos_h cos(h k xi) + sin_h sin(h k xi)`` (:func:`fit_wave_train`).

    Attributes
    ----------
    wavenumber : float
        k (nan if the fit failed).
    offset : float
    cos, sin : ndarray
        a_h, b_h for h = 1..harmonics.
    harmonics : int
        H actually fitted.
    rms : float
        rms misfit over the window.
    n_iter : int
        Newton steps on the normal equations.
    gradient : ndarray or None
        dk/dR at the input points (0 outside the window), with ``gradient=True``.
    status : {"converged", "max_iter", "failed"}
    message : str
    """

    wavenumber: float
    offset: float
    cos: np.ndarray
    sin: np.ndarray
    harmonics: int
    rms: float
    n_iter: int
    gradient: np.ndarray | None
    status: str
    message: str

    @property
    def converged(self) -> bool:
        return self.status == "converged"


def _failed_train(n, gradient, message) -> WaveTrainFit:
    return WaveTrainFit(math.nan, math.nan, np.zeros(0), np.zeros(0), 0, math.nan, 0,
                        np.full(n, math.nan) if gradient else None, "failed", message)


def fit_wave_train(xi: np.ndarray, R: np.ndarray, k: float, *, xi_far: float | None = None,
                   harmonics: int = TAIL_HARMONICS, start: str = "sinusoid", max_steps: int = 8,
                   gradient: bool = False) -> WaveTrainFit:
    """Wavenumber of the far field as a periodic wave train with harmonics (nonlinear least squares).

    The far field ``xi >= xi_far`` is fitted to ``R ~ d + sum_{h=1}^{H} a_h cos(h k xi) +
    b_h sin(h k xi)`` by least squares in (d, a_h, b_h, k). The start is the single sinusoid of
    :func:`fit_tail` (k bounded to one spectral spacing 2 pi/(window length) around ``k``),
    polished by at most ``max_steps`` Newton steps on the normal equations J^T r = 0 with the
    exact Hessian J^T J - sum_i r_i grad^2 f_i, so that k is a smooth function of R to
    round-off. Its gradient follows from the implicit function theorem: d theta/dR = H^{-1} J^T,
    so grad k = J H^{-1} e_k on the window (0 elsewhere).

    Why harmonics: a large tail is a *nonlinear* wave train (the Hertz force R_+^{3/2} of eq. (37)
    is not analytic at 0), and a single sinusoid fitted to it over a window that does not hold
    a whole number of periods is biased by the harmonics (measured against the period of the
    far-field maxima and a windowed FFT peak: docs/validation/families.md). This is
    the wavenumber that defines the tail-referenced boxes (docs/waves.md).

    Parameters
    ----------
    xi : ndarray
        Uniformly spaced points (e.g. the half grid ``wave.xi_half``, or an index variable j/N).
    R : ndarray
        Profile at ``xi``.
    k : float in (0, inf)
        Wavenumber estimate (e.g. the pole k0 of eq. (37)), or the start itself (``start="given"``).
    xi_far : float, optional
        Start of the window (default :func:`far_field_start` of L = 2 xi[-1]; ``-inf``: all
        points).
    harmonics : int >= 1
        H (reduced so that the window over-determines the 2H + 2 unknowns and H k stays below
        half the Nyquist wavenumber pi/dxi).
    start : {"sinusoid", "given"}
        ``"given"``: Newton from ``k`` itself (when it is known to be close, e.g. a previous
        measurement), falling back to the sinusoid start if it does not converge within one
        spectral spacing of ``k``.
    max_steps : int >= 1
        Newton steps.
    gradient : bool
        Also return dk/dR.

    Returns
    -------
    WaveTrainFit
        ``status`` "failed" (wavenumber nan) for a window of < 8 points, a non-finite ``k`` or
        a singular system; "max_iter" if the Newton steps did not settle to 1e-12 (relative).

    Examples
    --------
    A non-sinusoidal periodic train over a window of a non-integer number of periods:

    >>> import numpy as np
    >>> xi = np.linspace(0.0, 40.0, 2001)
    >>> R = (1 + 0.5 * np.cos(3.01 * xi + 0.4)) ** 1.5
    >>> round(fit_wave_train(xi, R, 3.0, xi_far=6.0).wavenumber, 9)
    3.01
    >>> round(fit_tail(xi, R, 3.0, xi_far=6.0).wavenumber, 6)   # one sinusoid: biased
    3.009883
    """
    H = check_int("harmonics", harmonics, 1)
    start = check_choice("start", start, WAVE_TRAIN_STARTS)
    max_steps = check_int("max_steps", max_steps, 1)
    xi = np.asarray(xi, dtype=float)
    R = np.asarray(R, dtype=float)
    if xi.ndim != 1 or R.shape != xi.shape:
        raise ValueError(f"xi and R must be 1-D arrays of the same length; got shapes {xi.shape}, {R.shape}")
    if xi_far is None:
        xi_far = far_field_start(2 * float(xi[-1]))
    sel = xi >= xi_far
    j0 = int(np.argmax(sel)) if sel.any() else xi.size
    x, y = xi[j0:], R[j0:]
    if x.size < 8 or not math.isfinite(k) or not sel[j0:].all():
        return _failed_train(xi.size, gradient, "the window needs >= 8 increasing points and k finite")
    window = x[-1] - x[0]
    if start == "given":
        got = _train_newton(x, y, float(k), H, max_steps, gradient, strict=True)
        if got is not None and abs(got[0] - k) < 2 * math.pi / window:
            return _train_result(got, j0, xi.size)
    kap = fit_tail(x, y, float(k), xi_far=-math.inf).wavenumber
    got = _train_newton(x, y, kap, H, max_steps, gradient) if math.isfinite(kap) else None
    if got is None:
        return _failed_train(xi.size, gradient, "the harmonic fit failed (singular normal equations)")
    return _train_result(got, j0, xi.size)


def _train_result(got, j0, n) -> WaveTrainFit:
    kap, th, H, rms, it, ok, g = got
    grad = None
    if g is not None:
        grad = np.zeros(n)
        grad[j0:] = g
    return WaveTrainFit(kap, float(th[0]), th[1:H + 1].copy(), th[H + 1:2 * H + 1].copy(), H, rms, it, grad,
                        "converged" if ok else "max_iter",
                        f"{H} harmonics, {it} Newton steps" + ("" if ok else " (not settled to 1e-12)"))


def _train_newton(x, y, kap, H, max_steps, gradient, strict=False):
    """Newton steps of :func:`fit_wave_train` from ``kap``: (k, theta, H, rms, steps, settled,
    grad on the window or None); None if a step fails or (``strict``) they do not settle."""
    dx = (x[-1] - x[0]) / (x.size - 1)
    # the window must over-determine the 2H + 2 unknowns, and h k stay below half the Nyquist
    H = max(1, min(H, (x.size - 2) // 4, int(math.pi / (2 * kap * dx)) if kap > 0 else 1))
    h = np.arange(1, H + 1, dtype=float)
    th_t = x[:, None] * h[None, :]
    one = np.ones((x.size, 1))

    def parts(c, kap):
        ph = th_t * kap
        co, si = np.cos(ph), np.sin(ph)
        a, b = c[1:H + 1], c[H + 1:]
        fk = (th_t * (b * co - a * si)).sum(axis=1)               # df/dk
        J = np.hstack([one, co, si, fk[:, None]])
        r = y - J[:, :-1] @ c
        Hs = J.T @ J
        # - sum r_i grad^2 f_i: d2f/da_h dk = -h x sin, d2f/db_h dk = h x cos,
        # d2f/dk2 = -sum h^2 x^2 (a_h cos + b_h sin)
        rt = r[:, None] * th_t
        Hs[1:H + 1, -1] += (rt * si).sum(axis=0)
        Hs[H + 1:2 * H + 1, -1] -= (rt * co).sum(axis=0)
        Hs[-1, :-1] = Hs[:-1, -1]
        Hs[-1, -1] += ((rt * th_t) * (a * co + b * si)).sum()
        return r, J, Hs

    ph0 = th_t * kap
    X = np.hstack([one, np.cos(ph0), np.sin(ph0)])
    settled = False
    try:
        th = np.concatenate([np.linalg.solve(X.T @ X, X.T @ y), [kap]])   # the linear part at kap
        for it in range(1, max_steps + 1):
            r, J, Hs = parts(th[:-1], th[-1])
            step = np.linalg.solve(Hs, J.T @ r)
            th = th + step
            if abs(step[-1]) <= 1e-12 * abs(th[-1]):   # converged quadratically: one more step, done
                r, J, Hs = parts(th[:-1], th[-1])
                th = th + np.linalg.solve(Hs, J.T @ r)
                settled = True
                break
        if strict and not settled:
            return None
        kap = float(th[-1])
        if not (math.isfinite(kap) and kap > 0):
            return None
        r, J, Hs = parts(th[:-1], th[-1])
        rms = float(np.sqrt(np.mean(r * r)))
        grad = None
        if gradient:
            e = np.zeros(th.size)
            e[-1] = 1.0
            grad = J @ np.linalg.solve(Hs, e)
    except np.linalg.LinAlgError:
        return None
    return kap, th, H, rms, it, settled, grad


def residue_prediction(xi: np.ndarray, R: np.ndarray, nu: float, c: float, *, xi_far: float | None = None) -> float:
    """Leading-order tail amplitude A_pv = r |int F cos(k0 xi) dxi| from the core (|xi| < xi_far).

    r = h(k0)/(2 c^4 k0) is the residue of the eq. (37) multiplier at its pole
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
