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
def _accel(u, out, a, o, n, has_d, inv_nu, periodic, scale):
    """out = scale * K(t) u for one column ``u`` (length rows), coefficients a[o], ..., a[o + n - 1]."""
    if has_d:
        for i in range(1, n - 1):
            r = u[i]
            out[i] = scale * (a[o + i - 1] * u[i - 1] - 2.0 * a[o + i] * r + a[o + i + 1] * u[i + 1] - r + u[n + i])
        for i in range(n):
            out[n + i] = scale * inv_nu * (u[i] - u[n + i])
    else:
        for i in range(1, n - 1):
            out[i] = scale * (a[o + i - 1] * u[i - 1] - 2.0 * a[o + i] * u[i] + a[o + i + 1] * u[i + 1])
    for i in (0, n - 1):  # the ends: the ring closes, the open chain has nothing beyond them
        im = i - 1 if i > 0 else n - 1
        ip = i + 1 if i < n - 1 else 0
        am = a[o + im] if (i > 0 or periodic) else 0.0
        ap = a[o + ip] if (i < n - 1 or periodic) else 0.0
        r = u[i]
        acc = am * u[im] - 2.0 * a[o + i] * r + ap * u[ip]
        if has_d:
            acc += u[n + i] - r
        out[i] = scale * acc


@_jit
def _add_stage(u, v, c, ku, kv):
    """u += c ku, v += c kv (nothing for c = 0: the tableau's zeros)."""
    if c != 0.0:
        for i in range(u.shape[0]):
            u[i] += c * ku[i]
            v[i] += c * kv[i]


@_jit
def _column_step(u, v, h, first, S, table, sigma, A, B, n, has_d, inv_nu, periodic, j0, KU, KV, Us, Vs, aloc):
    """One RK step of one column (u, v) in place; its stage q uses ``table[first + q]``. With
    ``j0 >= 0`` the column lives on the window of contacts (j0 + m) mod n, m < len(aloc)."""
    rows = u.shape[0]
    w = aloc.shape[0]
    for q in range(S):
        row = table[first + q]
        if j0 < 0:
            a, o, nn, per = row, 0, n, periodic
        elif j0 + w <= n:
            a, o, nn, per = row, j0, w, False
        else:  # the window wraps round the ring
            for m in range(w):
                aloc[m] = row[(j0 + m) % n]
            a, o, nn, per = aloc, 0, w, False
        for i in range(rows):
            Us[i] = u[i]
            Vs[i] = v[i]
        for l in range(q):
            _add_stage(Us, Vs, h * A[q, l], KU[l], KV[l])
        g = sigma[first + q]
        kq = KU[q]
        for i in range(rows):
            kq[i] = g * Vs[i]
        _accel(Us, KV[q], a, o, nn, has_d, inv_nu, per, g)
    for q in range(S):
        _add_stage(u, v, h * B[q], KU[q], KV[q])


@_jit
def propagate(U, V, table, sigma, hs, A, B, n, has_d, inv_nu, periodic, start, KU, KV, Us, Vs, aloc):
    """Advance (U, V) in place over all steps of a schedule with an explicit RK tableau.

    ``U[k]``, ``V[k]``: column k (one perturbation), columns independent. ``hs[s]`` is the
    theta-step of step s; its stage q uses ``table[s * S + q]`` and ``sigma[s * S + q]``
    (S = len(B) stages). dU/dtheta = sigma V, dV/dtheta = sigma K U. KU, KV: (S, rows) work
    arrays; Us, Vs: (rows,). Step by step, column by column: the stages of one column and the
    step's coefficients stay in cache.

    ``start`` empty: each column holds all n contacts (rows r_0..r_{n-1}, then d_0..d_{n-1}).
    Otherwise column k lives on a window of w = len(aloc) contacts (start[k] + m) mod n
    (rows r, then d, of the window), an open segment: nothing enters from beyond its ends
    (the caller checks that nothing reached them).
    """
    S = B.shape[0]
    windowed = start.shape[0] > 0
    for s in range(hs.shape[0]):
        for k in range(U.shape[0]):
            j0 = start[k] if windowed else -1
            _column_step(U[k], V[k], hs[s], s * S, S, table, sigma, A, B, n, has_d, inv_nu, periodic, j0,
                         KU, KV, Us, Vs, aloc)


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

