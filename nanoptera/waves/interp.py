"""Spectral (trigonometric) interpolation of even box profiles, the continuum maximum,
and the real-space residual of the advance-delay equations eq. (35)/eq. (36).

A profile on the half grid (values at xi_j = j L/N, j = 0..N/2, even about 0) is
the trigonometric polynomial ``R(xi) = (1/N) sum_j Y_j e^{i k_j xi}`` with
``Y = dct1(R)`` (Y_{-j} = Y_j). Shifts by any delta (including the advance/delay
xi +- 1 that need not be grid multiples) are applied as the phase e^{i k delta}.
"""
from __future__ import annotations

import functools
import math

import numpy as np

from .fft import get_backend
from .symbol import hertz_force

__all__ = ["coefficients", "evaluate", "shifted", "continuum_max", "real_space_residual", "full_profile", "refine"]


def coefficients(u: np.ndarray, backend="pyfftw") -> np.ndarray:
    """Cosine coefficients Y = dct1(u) (the rfft of the even extension)."""
    return get_backend(backend).dct1(u)


def refine(u: np.ndarray, backend="pyfftw", levels: int = 1) -> np.ndarray:
    """The half-grid profile on the grid of 2^levels times the points (N -> 2N by default), by
    spectral interpolation.

    Zero-padding of the cosine coefficients: u_j = (1/N) sum_k w_k Y_k cos(pi j k/(n-1)) on
    n = N/2 + 1 points is evaluated at the 2^levels (n - 1) + 1 points of the finer grid (the
    Nyquist coefficient, counted once on the coarse grid, becomes an interior one and is halved).

    Examples
    --------
    >>> import numpy as np
    >>> x = np.linspace(0.0, np.pi, 9)
    >>> bool(np.allclose(refine(np.cos(2 * x)), np.cos(2 * np.linspace(0.0, np.pi, 17))))
    True
    >>> bool(np.allclose(refine(np.cos(2 * x), levels=2), np.cos(2 * np.linspace(0.0, np.pi, 33))))
    True
    """
    fft = get_backend(backend)
    n = u.shape[0]
    Y = fft.dct1(u)
    Yp = np.zeros((n - 1) * 2 ** int(levels) + 1)
    Yp[:n] = Y
    Yp[n - 1] *= 0.5
    return fft.dct1(Yp) / (2 * (n - 1))


def full_profile(u: np.ndarray) -> np.ndarray:
    """Even extension to the centred full grid xi = (l - N/2) dx, l = 0..N-1."""
    return np.concatenate([u[:0:-1], u[:-1]])


def evaluate(Y: np.ndarray, L: float, xi, derivative: int = 0) -> np.ndarray:
    """Evaluate the interpolant (or its ``derivative``-th derivative) at arbitrary points ``xi``.

    Direct cosine/sine sums, O(len(xi) * N); use :func:`shifted` for whole shifted grids.

    Parameters
    ----------
    Y : ndarray
        Cosine coefficients :func:`coefficients` of the half-grid profile.
    L : float
        Box length.
    xi : float or array_like
        Points (any, on or off the grid).
    derivative : int >= 0
        Order of the derivative.

    Returns
    -------
    ndarray
    """
    n = Y.shape[0]
    N = 2 * (n - 1)
    k = 2 * math.pi * np.arange(n) / L
    w = np.full(n, 2.0)
    w[0] = w[-1] = 1.0
    coef = w * Y / N
    x = np.atleast_1d(np.asarray(xi, dtype=float))
    ph = np.outer(x, k)
    if derivative % 4 == 0:
        base = np.cos(ph)
    elif derivative % 4 == 1:
        base = -np.sin(ph)
    elif derivative % 4 == 2:
        base = -np.cos(ph)
    else:
        base = np.sin(ph)
    return base @ (coef * k ** derivative)


def shifted(Y: np.ndarray, L: float, delta: float, derivative: int = 0, backend="pyfftw") -> np.ndarray:
    """Values of the interpolant (or its even-order derivative) on the full centred grid shifted by ``delta``.

    Returns f(xi_l + delta) at xi_l = (l - N/2) L/N, l = 0..N-1.
    """
    if derivative % 2:
        raise ValueError(f"derivative must be an even integer; got {derivative!r}")
    n = Y.shape[0]
    N = 2 * (n - 1)
    k = 2 * math.pi * np.arange(n) / L
    X = Y * np.exp(1j * k * (delta - L / 2)) * (-k * k) ** (derivative // 2)
    return get_backend(backend).irfft(X, N)


def _value_and_slopes(Y: np.ndarray, L: float, x: float) -> tuple[float, float, float]:
    """R, R', R'' of the interpolant at one point x (one cosine and one sine sum)."""
    n = Y.shape[0]
    k = 2 * math.pi * np.arange(n) / L
    w = np.full(n, 2.0)
    w[0] = w[-1] = 1.0
    coef = w * Y / (2 * (n - 1))
    ck = coef * k
    if x == 0.0:   # the centre of an even profile: cos = 1, sin = 0 at every mode
        return float(np.sum(coef)), 0.0, float(-np.sum(ck * k))
    co, si = np.cos(k * x), np.sin(k * x)
    return float(co @ coef), float(-(si @ ck)), float(-(co @ (ck * k)))


def continuum_max(Y: np.ndarray, L: float, u: np.ndarray, *, tol: float = 1e-14, max_iter: int = 50):
    """Location and value of the maximum of the continuum profile.

    Starts at the largest grid value and runs Newton on R'(xi) = 0 with the spectral
    R' and R''. Returns ``(xi_max, R_max)``.
    """
    N = 2 * (Y.shape[0] - 1)
    dx = L / N
    j = int(np.argmax(u))
    x = j * dx
    value, d1, d2 = _value_and_slopes(Y, L, x)
    for _ in range(max_iter):
        if d2 >= 0 or d1 == 0:
            break
        step = -d1 / d2
        step = max(-dx, min(dx, step))
        x += step
        value, d1, d2 = _value_and_slopes(Y, L, x)
        if abs(step) < tol * max(1.0, abs(x)):
            break
    return float(x), value


@functools.lru_cache(maxsize=8)
def _shift_phases(n: int, L: float, offsets: tuple) -> tuple:
    """k_j = 2 pi j/L and, for each offset (in units of dx = L/(2 (n - 1))), the phases
    e^{i k d}, e^{i k (d + 1)}, e^{i k (d - 1)} of the shifts by d and d +- 1 (read-only; a box
    solved again, e.g. along a continuation, reuses them)."""
    k = 2 * math.pi * np.arange(n) / L
    dx = L / (2 * (n - 1))
    up, down = np.exp(1j * k), np.exp(-1j * k)
    out = [k]
    for off in offsets:
        ph = np.exp(1j * (off * dx) * k)
        out.append((ph, ph * up, ph * down))
    for a in (out[0], *(x for trio in out[1:] for x in trio)):
        a.flags.writeable = False
    return tuple(out)


def _hertz_in_place(x: np.ndarray) -> np.ndarray:
    """``x`` overwritten with the Hertz force x_+^{3/2} (= x_+ sqrt(x_+), :func:`hertz_force`)."""
    np.maximum(x, 0.0, out=x)
    x *= np.sqrt(x)
    return x


def real_space_residual(R: np.ndarray, S: np.ndarray, nu: float, c: float, L: float,
                        offsets=(0.5, 0.2360679775), backend="pyfftw", coefficients_R=None) -> float:
    """Residual of eq. (35)/eq. (36) at points off the grid, relative to max F(R) = max R_+^{3/2}.

    Parameters
    ----------
    R, S : ndarray
        Half-grid profiles (even about 0).
    nu, c, L : float
        Mass ratio, speed, box length.
    offsets : tuple of float
        Shifts of the evaluation grid in units of dx (0.5 and an irrational 0.236: off-grid).
    backend : str or FFTBackend
    coefficients_R : ndarray, optional
        :func:`coefficients` of ``R`` if already computed.

    Returns
    -------
    float
        max over the shifted grids of |eq. (35)| and |eq. (36)|, over max R_+^{3/2}.

    Notes
    -----
    At xi_l + delta (delta = offset * dx for each offset) evaluates, by spectral
    interpolation of R and S, ::

        eq. (35):  c^2 R''(xi) - [F(R(xi+1)) + F(R(xi-1)) - 2 F(R(xi))] + R(xi) - S(xi)
        eq. (36):  nu c^2 S''(xi) + S(xi) - R(xi)

    with the Hertz force F applied pointwise to the interpolated values (not in
    Fourier space), so the number measures how well the discrete solution solves the continuum
    advance-delay equations, not the spectral system it was solved in. Each shifted set of values
    is one inverse real FFT of the coefficients times e^{i k s} on the full grid (the points
    l dx + delta, l = 0..N-1, are the half grid shifted by +-delta): R at delta, delta + 1,
    delta - 1 and the linear part c^2 R'' + R - S of eq. (35), one cosine series; for delta = dx/2
    the values at delta - 1 are those at delta + 1 reversed (R is even and periodic). eq. (36) is
    linear and holds to the spectral residual by construction of S from eq. (38): its residual,
    the interpolant of the cosine series (1 - nu c^2 k^2) S_hat - R_hat, is bounded at every
    point by the weighted sum of that series' magnitudes over N, and is evaluated at the points
    only when that bound exceeds the residual of eq. (35) (so the maximum is the same).
    """
    fft = get_backend(backend)
    n = R.shape[0]
    N = 2 * (n - 1)
    scale = float(hertz_force(R).max())
    if scale == 0:
        scale = 1.0
    k, *phases = _shift_phases(n, float(L), tuple(float(o) for o in offsets))
    YR = coefficients(R, backend) if coefficients_R is None else coefficients_R
    YS = coefficients(S, backend)
    # the linear parts of eq. (35) and eq. (36) as cosine series: c^2 R'' + R - S and nu c^2 S'' + S - R
    k2 = k * k
    Y5 = (1.0 - (c * c) * k2) * YR - YS
    Y6 = (1.0 - (nu * c * c) * k2) * YS - YR
    worst5 = 0.0
    for off, (ph, ph_up, ph_down) in zip(offsets, phases):
        # the full grid l dx + d, l = 0..N-1: both sides +-d of the half grid
        f0 = _hertz_in_place(fft.irfft_of_product(YR, ph, N))
        e5 = fft.irfft_of_product(Y5, ph, N)
        e5 += 2 * f0
        f_up = _hertz_in_place(fft.irfft_of_product(YR, ph_up, N))              # R(x + 1)
        e5 -= f_up
        if off == 0.5:   # 2 d = dx: R(l dx + d - 1) = R((N - 1 - l) dx + d + 1) (even, periodic)
            e5 -= f_up[::-1]
        else:
            e5 -= _hertz_in_place(fft.irfft_of_product(YR, ph_down, N))         # R(x - 1)
        worst5 = max(worst5, float(np.abs(e5).max()))
    # eq. (36) is linear: its residual is the interpolant of Y6 (the spectral residual of S, ~roundoff),
    # bounded everywhere by sum_j w_j |Y6_j| / N; evaluated at the points only where that bound matters
    w6 = 2 * np.abs(Y6)
    w6[0] *= 0.5
    w6[-1] *= 0.5
    worst = worst5
    if float(np.sum(w6)) / N > worst5:
        for ph, _, _ in phases:
            worst = max(worst, float(np.abs(fft.irfft_of_product(Y6, ph, N)).max()))
    return worst / scale
