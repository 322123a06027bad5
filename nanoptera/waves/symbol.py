"""The Fourier multiplier of the traveling-wave equations (eq. (37), eq. (38)), kappa = 1.

Substituting Delta_i(t) = R(i - c t), d_i(t) = S(i - c t) in eq. (33)/eq. (34) gives the
advance-delay system eq. (35)/eq. (36); in Fourier space (symbol of d^2/dxi^2 is -k^2,
of the second difference xi -> xi+1, xi-1 is -4 sin^2(k/2))::

    R_hat = M_R(k) F_hat,   S_hat = M_S(k) F_hat,   F = R_+^{3/2}

    M_S(k) = h(k) / (c^2 (1 + nu - nu c^2 k^2)),   h(k) = (sin(k/2) / (k/2))^2
    M_R(k) = (1 - nu c^2 k^2) M_S(k)               (eq. (37))
    S_hat  = R_hat / (1 - nu c^2 k^2)               (eq. (38))

``M_S`` is written without the division of eq. (38), so S has no spurious pole at
nu c^2 k^2 = 1 (where M_R has a zero). The only pole is at
k0 = sqrt(1 + 1/nu) / c (the tail wavenumber); h(k) has double zeros at k = 2 pi n
that cancel the pole when k0 = 2 pi n (anti-resonance, nu_n(c) = 1/(4 pi^2 n^2 c^2 - 1)).
At k = 0 the equations are degenerate (0 = 0); the multiplier's limit
M_R(0) = 1/(c^2 (1 + nu)) closes the system (zero strain at infinity).

All functions are vectorized in ``k``.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["k0", "dk0", "nu_antiresonance", "h", "dh", "multiplier", "multiplier_S",
           "dmultiplier", "pole_residue", "hertz_force", "P"]

#: Hertz exponent of the contact force F = R_+^P
P = 1.5


def hertz_force(u: np.ndarray) -> np.ndarray:
    """F = u_+^{3/2} (the force of eq. (35)), computed as u_+ sqrt(u_+)."""
    up = np.maximum(u, 0.0)
    return up * np.sqrt(up)


def k0(nu: float, c: float) -> float:
    """Tail wavenumber k0 = sqrt(1 + 1/nu)/c (``inf`` for nu = 0)."""
    return math.inf if nu == 0 else math.sqrt(1.0 + 1.0 / nu) / c


def dk0(nu: float, c: float, name: str) -> float:
    """Derivative of :func:`k0` with respect to ``name`` in {"nu", "c"}."""
    kk = k0(nu, c)
    if name == "c":
        return -kk / c
    if name == "nu":
        return -1.0 / (2.0 * c * c * nu * nu * kk)
    raise ValueError(f"name must be one of ['c', 'nu']; got {name!r}")


def nu_antiresonance(n: int, c: float) -> float:
    """nu_n(c) = 1/(4 pi^2 n^2 c^2 - 1): the mass ratio with k0 = 2 pi n (no tail)."""
    return 1.0 / (4.0 * math.pi ** 2 * n * n * c * c - 1.0)


def h(k):
    """h(k) = (sin(k/2)/(k/2))^2, the symbol of the centred second difference over -k^2."""
    return np.sinc(np.asarray(k, dtype=float) / (2.0 * np.pi)) ** 2


def dh(k):
    """dh/dk."""
    k = np.asarray(k, dtype=float)
    x = k / 2.0
    s = np.sinc(k / (2.0 * np.pi))
    with np.errstate(invalid="ignore", divide="ignore"):
        ds = np.where(np.abs(x) < 1e-4, -x / 3.0 * 0.5, (np.cos(x) * x - np.sin(x)) / (2.0 * x * x))
    return 2.0 * s * ds


def _over_pole(num, den, hk):
    """num/den with the removable singularity at anti-resonance (0 where h(k) ~ 0 ~ den)."""
    near = np.abs(den) < 1e-12
    if not near.any():   # no mode near the pole: the plain quotient
        return num / den
    with np.errstate(divide="ignore", invalid="ignore"):
        out = num / den
    return np.where(near & (hk < 1e-24), 0.0, out)


def multiplier_S(k, nu: float, c: float, hk=None):
    """M_S(k) = h(k) / (c^2 (1 + nu - nu c^2 k^2)): S_hat = M_S F_hat (``hk``: h(k) if known)."""
    k = np.asarray(k, dtype=float)
    hk = h(k) if hk is None else hk
    return _over_pole(hk, c * c * (1.0 + nu - nu * c * c * k * k), hk)


def multiplier(k, nu: float, c: float, hk=None):
    """M_R(k) of eq. (37): R_hat = M_R F_hat (``hk``: h(k) if known).

    At anti-resonance a box mode exactly at k0 = 2 pi n gets the limit 0 (h has a double
    zero there, the pole is simple).
    """
    k = np.asarray(k, dtype=float)
    a = nu * c * c * k * k
    hk = h(k) if hk is None else hk
    return _over_pole((1.0 - a) * hk, c * c * (1.0 + nu - a), hk)


def dmultiplier(k, nu: float, c: float, name: str):
    """Partial derivative of M_R(k; nu, c) at fixed k, for ``name`` in {"nu", "c", "k"}."""
    k = np.asarray(k, dtype=float)
    a = nu * c * c * k * k
    hk = h(k)
    den = 1.0 + nu - a
    g = (1.0 - a) / den
    dg_da = -nu / den ** 2
    if name == "nu":  # d/dnu [(1-a)/(1+nu-a)] with a = nu c^2 k^2  ->  -1/(1+nu-a)^2
        return -hk / (c * c * den ** 2)
    if name == "c":
        return hk / (c * c) * dg_da * (2.0 * a / c) - 2.0 * g * hk / c ** 3
    if name == "k":
        return (g * dh(k) + hk * dg_da * 2.0 * nu * c * c * k) / (c * c)
    raise ValueError(f"name must be one of ['c', 'k', 'nu']; got {name!r}")


def pole_residue(nu: float, c: float) -> float:
    """Residue of M_R at k = k0: r = h(k0) / (2 c^4 k0) (M_R ~ r/(k - k0) near the pole).

    The principal-value inverse transform of r F_hat/(k - k0) gives the leading-order
    tail R ~ -A sin(k0 |xi|) with A = r |int F(xi) cos(k0 xi) d xi| (see
    :func:`nanoptera.waves.tails.residue_prediction`).
    """
    kk = k0(nu, c)
    if not math.isfinite(kk):
        return 0.0
    return float(h(kk)) / (2.0 * c ** 4 * kk)
