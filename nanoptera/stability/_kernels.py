"""Numba kernels of the variational equation along a traveling wave (strain form, kappa = 1).

Perturbations of the strains r_i and inner strains d_i of eqs. (33)–(34) obey

    r_i'' = a_{i-1}(t) r_{i-1} - 2 a_i(t) r_i + a_{i+1}(t) r_{i+1} - (r_i - d_i),
    nu d_i'' = r_i - d_i,                 a_i(t) = F'(R(i - c t)) = (3/2) R_+(i - c t)^{1/2},

(nu = 0: d_i = r_i, the plain Hertz chain r'' = D2 (a r)). The integration variable is
theta with t = t(theta) on each step interval; ``sigma = dt/dtheta`` multiplies the
right-hand side (the kink-synchronised substitution of :mod:`.integrator`).

Layout: positions ``U[k]`` (one perturbation per k: r_0..r_{n-1}, then d_0..d_{n-1} when
nu > 0) and velocities ``V[k]`` of the same shape, perturbations independent. ``table[q]`` holds
a_i at the q-th stage time, ``sigma[q]`` the factor dt/dtheta there. ``periodic``: ring
(site n-1 touches site 0) or open chain (nothing beyond the ends).

Pure ``@njit(cache=True)`` functions on arrays; the Python layer validates everything.
"""
import numpy as np
from numba import njit

_jit = njit(cache=True, error_model="numpy", fastmath={"contract"})


@_jit
def _accel(u, out, a, n, has_d, inv_nu, periodic, scale):
    """out = scale * K(t) u for one column ``u`` (length rows) and the stage coefficients ``a``."""
    if has_d:
        for i in range(1, n - 1):
            r = u[i]
            out[i] = scale * (a[i - 1] * u[i - 1] - 2.0 * a[i] * r + a[i + 1] * u[i + 1] - r + u[n + i])
        for i in range(n):
            out[n + i] = scale * inv_nu * (u[i] - u[n + i])
    else:
        for i in range(1, n - 1):
            out[i] = scale * (a[i - 1] * u[i - 1] - 2.0 * a[i] * u[i] + a[i + 1] * u[i + 1])
    for i in (0, n - 1):  # the ends: the ring closes, the open chain has nothing beyond them
        im = i - 1 if i > 0 else n - 1
        ip = i + 1 if i < n - 1 else 0
        am = a[im] if (i > 0 or periodic) else 0.0
        ap = a[ip] if (i < n - 1 or periodic) else 0.0
        r = u[i]
        acc = am * u[im] - 2.0 * a[i] * r + ap * u[ip]
        if has_d:
            acc += u[n + i] - r
        out[i] = scale * acc


@_jit
def propagate(U, V, table, sigma, hs, A, B, n, has_d, inv_nu, periodic, KU, KV, Us, Vs):
    """Advance (U, V) in place over all steps of a schedule with an explicit RK tableau.

    ``U[k]``, ``V[k]``: column k (one perturbation, length rows), columns independent.
    ``hs[s]`` is the theta-step of step s; its stage q uses ``table[s * S + q]`` and
    ``sigma[s * S + q]`` (S = len(B) stages). dU/dtheta = sigma V, dV/dtheta = sigma K U.
    KU, KV: (S, rows) work arrays; Us, Vs: (rows,) work arrays. Step by step, column by
    column: the stages of one column and the step's coefficients stay in cache.
    """
    S = B.shape[0]
    rows = U.shape[1]
    for s in range(hs.shape[0]):
        h = hs[s]
        for k in range(U.shape[0]):
            u = U[k]
            v = V[k]
            for q in range(S):
                for i in range(rows):
                    Us[i] = u[i]
                    Vs[i] = v[i]
                for l in range(q):
                    c = h * A[q, l]
                    if c != 0.0:
                        ku = KU[l]
                        kv = KV[l]
                        for i in range(rows):
                            Us[i] += c * ku[i]
                            Vs[i] += c * kv[i]
                g = sigma[s * S + q]
                kq = KU[q]
                for i in range(rows):
                    kq[i] = g * Vs[i]
                _accel(Us, KV[q], table[s * S + q], n, has_d, inv_nu, periodic, g)
            for q in range(S):
                c = h * B[q]
                if c != 0.0:
                    ku = KU[q]
                    kv = KV[q]
                    for i in range(rows):
                        u[i] += c * ku[i]
                        v[i] += c * kv[i]


@_jit
def sample_sites(coef, shifts, n_sites, out):
    """Fold the cosine series of R onto the ring's sites: ``out[t, j]`` (complex) is the sum
    over modes m = j (mod n_sites) of coef_m exp(-2 pi i m s_t / n_sites); the inverse DFT
    of a row gives R(i - s_t) at the sites i = 0..n_sites-1. The phase factor is advanced
    by multiplication and recomputed exactly every 128 modes."""
    M = coef.shape[0]
    for t in range(shifts.shape[0]):
        w = -2.0 * np.pi * shifts[t] / n_sites
        step = np.cos(w) + 1j * np.sin(w)
        for j in range(n_sites):
            out[t, j] = 0.0
        e = 1.0 + 0.0j
        for m in range(M):
            if m % 128 == 0:
                e = np.cos(w * m) + 1j * np.sin(w * m)
            out[t, m % n_sites] += coef[m] * e
            e *= step
