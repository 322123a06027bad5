"""The observers of the numba drivers (:mod:`._kernels`): dense output, strain peaks, samples,
energy checkpoints, snapshots, the largest velocity of the last bead and the stop event.

Observers are configured by arrays (no Python callbacks): after every accepted step the
driver asks :func:`_obs_need_dense` whether any observer needs the continuous extension
in this step, builds it only then, and calls :func:`_obs_process`.  The continuous
extension of every integrator is stored in the nested form used by scipy's DOP853,
``y(theta) = y_old + theta (F0 + (1-theta)(F1 + theta (F2 + (1-theta)(F3 + ...))))``,
with ``nrows = 7`` rows for DOP853 (order 7) and ``nrows = 3`` (cubic Hermite, order 3)
for the fixed-step symplectic methods.

Integer observer configuration/state ``iobs`` (int64):

====  ==========================================================
0     peaks on (1/0)          1  peaks per contact kept (K)
2     v_last_max on           3  stop event LastBeadSettled on
4     strain samples: inner   5  bead velocities: inner
6     next strain sample      7  next velocity sample
8     next energy checkpoint  9  next snapshot
10    stop stage (0 wait compress, 1 wait open, 2 open)
====  ==========================================================

The observers' arrays travel as two tuples: ``obs`` in the order of
:data:`nanoptera.lattice._kernels.OBSERVER_ARRAYS` (``iobs``, ``fobs``, the primary peaks) and
``samples`` in the order of :data:`nanoptera.lattice._kernels.SAMPLE_ARRAYS` (the strain and
velocity samples, the energy checkpoints, the snapshots), or ``None`` when a run takes no
samples: numba compiles the drivers once per type of ``samples``, and with ``None`` the sampling
code (:func:`_record_samples`, its branches pruned on the argument's type) is not compiled at all,
so that a run that only records peaks compiles only what it runs.

Float observer configuration/state ``fobs`` (float64):

====  ==========================================================
0     peak threshold          1  strain sample interval
2     velocity sample interval 3  stop hold time
4     time the last contact opened  5  v_last_max  6  its time
7     t0 (start time)
====  ==========================================================
"""
from __future__ import annotations

import numpy as np
from numba import njit

from ._kernels_model import _jit, energy_momentum

_jit_inline = njit(cache=True, error_model="numpy", inline="always")


# --------------------------------------------------------------------------- dense output
@_jit
def _dense_val(F, nrows, y_old, i, x):
    """Component ``i`` of the nested continuous extension (module docstring) at theta = x."""
    y = 0.0
    for r in range(nrows - 1, -1, -1):
        y += F[r, i]
        if (nrows - 1 - r) % 2 == 0:
            y *= x
        else:
            y *= 1.0 - x
    return y_old[i] + y


@_jit
def _dense_der(F, nrows, i, x):
    """d/dtheta of the interpolant of component i."""
    y = 0.0
    dy = 0.0
    for r in range(nrows - 1, -1, -1):
        y += F[r, i]
        if (nrows - 1 - r) % 2 == 0:
            dy = dy * x + y
            y *= x
        else:
            dy = dy * (1.0 - x) - y
            y *= 1.0 - x
    return dy


@_jit
def _dense_full(F, nrows, y_old, x, out):
    """All components of the continuous extension at theta = x, written into ``out``."""
    for i in range(y_old.shape[0]):
        out[i] = _dense_val(F, nrows, y_old, i, x)


@_jit
def _g(kind, F, nrows, y_old, i1, i2, x):
    """What an observer finds the root of: kind 0 -> y_i1 - y_i2 (e.g. the strain rate
    V_j - V_{j+1}), kind 1 -> d y_i1 / d theta (e.g. the last bead's acceleration)."""
    if kind == 0:  # difference of two components
        return _dense_val(F, nrows, y_old, i1, x) - _dense_val(F, nrows, y_old, i2, x)
    return _dense_der(F, nrows, i1, x)  # derivative of one component


@_jit
def _root(kind, F, nrows, y_old, i1, i2, g0, g1):
    """Root in [0, 1] of the bracketed g (g0 > 0 >= g1): Illinois regula falsi."""
    a = 0.0
    b = 1.0
    fa = g0
    fb = g1
    if fb == 0.0:
        return 1.0
    side = 0
    ftol = 1e-15 * (abs(g0) + abs(g1))
    for _ in range(200):
        c = (a * fb - b * fa) / (fb - fa)
        if not (a < c < b):
            c = 0.5 * (a + b)
        fc = _g(kind, F, nrows, y_old, i1, i2, c)
        if abs(fc) <= ftol:
            return c
        if fc > 0.0:
            a = c
            fa = fc
            if side == -1:
                fb *= 0.5
            side = -1
        else:
            b = c
            fb = fc
            if side == 1:
                fa *= 0.5
            side = 1
        if b - a < 1e-14:
            break
    return 0.5 * (a + b)


# --------------------------------------------------------------------------- observers
@_jit_inline
def _obs_need_dense(t_old, t_new, y_old, y_new, f_old, f_new, N, obs, samples):
    """True if an observer needs the continuous extension in the step (t_old, t_new]."""
    iobs, fobs, peak_count = obs[0], obs[1], obs[4]
    if iobs[0] == 1:
        K = iobs[1]
        thr = 0.5 * fobs[0]
        for j in range(N - 1):
            if peak_count[j] < K:
                s0 = y_old[N + j] - y_old[N + j + 1]
                s1 = y_new[N + j] - y_new[N + j + 1]
                if s0 > 0.0 and s1 <= 0.0:
                    if y_new[j] - y_new[j + 1] > thr or y_old[j] - y_old[j + 1] > thr:
                        return True
    if iobs[2] == 1:
        if f_old[2 * N - 1] > 0.0 and f_new[2 * N - 1] <= 0.0:
            return True
    return _samples_due(t_new, iobs, samples)


@_jit
def _samples_due(t_new, iobs, samples):
    """True if a sample falls due by t_new (False without samples: nothing else is compiled)."""
    if samples is not None:
        s_t, b_t, e_t, snap_t = samples[1], samples[5], samples[8], samples[10]
        if iobs[6] < s_t.shape[0] and s_t[iobs[6]] <= t_new:
            return True
        if iobs[7] < b_t.shape[0] and b_t[iobs[7]] <= t_new:
            return True
        if iobs[8] < e_t.shape[0] and e_t[iobs[8]] <= t_new:
            return True
        if iobs[9] < snap_t.shape[0] and snap_t[iobs[9]] <= t_new:
            return True
    return False


@_jit
def _record_samples(t_old, h, y_old, F, nrows, N, M, rpos, ridx, eps, nu, p, iobs, samples, tmp, t_new, y_new):
    """Samples whose time falls in (t_old, t_new], read off the continuous extension (nothing,
    and nothing compiled, for ``samples`` None)."""
    if samples is not None:
        _take_samples(t_old, h, y_old, F, nrows, N, M, rpos, ridx, eps, nu, p, iobs, samples, tmp, t_new, y_new)


@_jit
def _take_samples(t_old, h, y_old, F, nrows, N, M, rpos, ridx, eps, nu, p, iobs, samples, tmp, t_new, y_new):
    """:func:`_record_samples` for a tuple ``samples`` (:data:`~nanoptera.lattice._kernels.SAMPLE_ARRAYS`)."""
    s_idx, s_t, s_val, s_in, b_idx, b_t, b_val, b_in, e_t, e_val, snap_t, snap_val = samples
    b2 = 2 * N
    while iobs[6] < s_t.shape[0] and s_t[iobs[6]] <= t_new:
        k = iobs[6]
        x = (s_t[k] - t_old) / h
        for q in range(s_idx.shape[0]):
            j = s_idx[q]
            s_val[k, q] = _dense_val(F, nrows, y_old, j, x) - _dense_val(F, nrows, y_old, j + 1, x)
            if iobs[4] == 1:
                r1 = rpos[j]
                r2 = rpos[j + 1]
                if r1 >= 0 and r2 >= 0:
                    s_in[k, q] = (_dense_val(F, nrows, y_old, b2 + r1, x)
                                  - _dense_val(F, nrows, y_old, b2 + r2, x))
        iobs[6] += 1
    while iobs[7] < b_t.shape[0] and b_t[iobs[7]] <= t_new:
        k = iobs[7]
        x = (b_t[k] - t_old) / h
        for q in range(b_idx.shape[0]):
            i = b_idx[q]
            b_val[k, q] = _dense_val(F, nrows, y_old, N + i, x)
            if iobs[5] == 1 and rpos[i] >= 0:
                b_in[k, q] = _dense_val(F, nrows, y_old, b2 + M + rpos[i], x)
        iobs[7] += 1
    while iobs[8] < e_t.shape[0] and e_t[iobs[8]] <= t_new:
        k = iobs[8]
        if e_t[k] == t_new:
            en, mo = energy_momentum(y_new, N, M, ridx, eps, nu, p)
        else:
            _dense_full(F, nrows, y_old, (e_t[k] - t_old) / h, tmp)
            en, mo = energy_momentum(tmp, N, M, ridx, eps, nu, p)
        e_val[k, 0] = en
        e_val[k, 1] = mo
        iobs[8] += 1
    while iobs[9] < snap_t.shape[0] and snap_t[iobs[9]] <= t_new:
        k = iobs[9]
        if snap_t[k] == t_new:
            for i in range(y_new.shape[0]):
                snap_val[k, i] = y_new[i]
        else:
            _dense_full(F, nrows, y_old, (snap_t[k] - t_old) / h, tmp)
            for i in range(tmp.shape[0]):
                snap_val[k, i] = tmp[i]
        iobs[9] += 1


@_jit
def _obs_dense(t_old, h, y_old, y_new, f_old, f_new, F, nrows,
               N, M, rpos, ridx, eps, nu, p, obs, samples, tmp):
    """Observers that read the continuous extension F of the step (t_old, t_old + h]."""
    iobs, fobs, peak_amp, peak_time, peak_count = obs[0], obs[1], obs[2], obs[3], obs[4]
    t_new = t_old + h
    # --- strain peaks: sign change + -> - of dDelta_j/dt = V_j - V_{j+1}
    if iobs[0] == 1:
        K = iobs[1]
        thr = fobs[0]
        for j in range(N - 1):
            c = peak_count[j]
            if c < K:
                s0 = y_old[N + j] - y_old[N + j + 1]
                s1 = y_new[N + j] - y_new[N + j + 1]
                if s0 > 0.0 and s1 <= 0.0:
                    if y_new[j] - y_new[j + 1] > 0.5 * thr or y_old[j] - y_old[j + 1] > 0.5 * thr:
                        x = _root(np.int64(0), F, nrows, y_old, N + j, N + j + 1, s0, s1)
                        d = _dense_val(F, nrows, y_old, j, x) - _dense_val(F, nrows, y_old, j + 1, x)
                        if d > thr:
                            peak_amp[j, c] = d
                            peak_time[j, c] = t_old + x * h
                            peak_count[j] = c + 1
    # --- maximum of the last bead's velocity inside the step
    if iobs[2] == 1:
        i = 2 * N - 1
        a0 = f_old[i]
        a1 = f_new[i]
        if a0 > 0.0 and a1 <= 0.0:
            g0 = _dense_der(F, nrows, i, 0.0)
            g1 = _dense_der(F, nrows, i, 1.0)
            if g0 > 0.0 and g1 <= 0.0:
                x = _root(np.int64(1), F, nrows, y_old, i, i, g0, g1)
            else:
                x = 1.0 if g0 > 0.0 else 0.0
            v = _dense_val(F, nrows, y_old, i, x)
            if v > fobs[5]:
                fobs[5] = v
                fobs[6] = t_old + x * h
    _record_samples(t_old, h, y_old, F, nrows, N, M, rpos, ridx, eps, nu, p, iobs, samples, tmp, t_new, y_new)


@_jit_inline
def _obs_step(t_new, y_new, N, M, rpos, nu, iobs, fobs):
    """Per-step observers (step-end values): V_N at the step end and the stop event.
    Returns True when the stop event fires.  Inlined into the drivers (no call overhead)."""
    if iobs[2] == 1:
        v = y_new[2 * N - 1]
        if v > fobs[5]:
            fobs[5] = v
            fobs[6] = t_new
    # --- stop event: last bead settled
    if iobs[3] == 1:
        dl = y_new[N - 2] - y_new[N - 1]
        st = iobs[10]
        if st == 0:
            if dl > fobs[0]:
                iobs[10] = 1
        else:
            vn = y_new[2 * N - 1]
            r = rpos[N - 1]
            if r >= 0:  # centre-of-mass velocity of the detached bead + resonator
                vn = (vn + nu * y_new[2 * N + M + r]) / (1.0 + nu)
            separating = dl <= 0.0
            if separating:
                # nothing behind moves faster (centre-of-mass velocity of each bead + its
                # resonator, or the bead's velocity without one) than the last pair
                b2 = 2 * N + M
                for i in range(N - 1):
                    ri = rpos[i]
                    vi = y_new[N + i]
                    if ri >= 0:
                        vi = (vi + nu * y_new[b2 + ri]) / (1.0 + nu)
                    if vi >= vn:
                        separating = False
                        break
            if st == 1:
                if separating:
                    iobs[10] = 2
                    fobs[4] = t_new
            else:
                if not separating:
                    iobs[10] = 1
                elif t_new - fobs[4] >= fobs[3]:
                    return True
    return False


@_jit
def _obs_start(y0, t0, N, M, rpos, ridx, eps, nu, p, obs, samples):
    """Samples at the initial time (no interpolation needed)."""
    iobs, fobs = obs[0], obs[1]
    if samples is not None:
        F = np.zeros((1, y0.shape[0]))
        tmp = np.empty_like(y0)
        _take_samples(t0 - 1.0, 1.0, y0, F, F.shape[0], N, M, rpos, ridx, eps, nu, p, iobs, samples, tmp, t0, y0)
    if iobs[2] == 1:
        fobs[5] = y0[2 * N - 1]
        fobs[6] = t0
