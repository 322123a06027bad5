"""Numba drivers of the chain (eq. 30): the DOP853 and symplectic loops.

Everything here is a pure ``@njit(cache=True)`` function on flat float64 arrays (the two
drivers also ``nogil``: while one runs, ``stats[0]`` holds the time it has reached); the
Python layer (:mod:`nanoptera.lattice.simulation`) validates input and builds the arrays.
The kernels trust their arguments; integers that are constants at a call site (``nrows`` of
the continuous extension, the kind of a root) are passed as run-time values (``F.shape[0]``,
``np.int64(k)``): numba compiles a function once for each distinct literal argument, so
literals would compile these functions two or three times over on the first call.
The model (right-hand side, energy) lives in
:mod:`._kernels_model`, the unrolled DOP853 stages in :mod:`._dop853_stages` (generated).

State layout (``n = 2 N + 2 M``, ``M`` resonators at beads ``ridx``)::

    y[0:N]            X   outer displacements
    y[N:2N]           V   outer velocities
    y[2N:2N+M]        x   inner displacements (of the beads ridx)
    y[2N+M:2N+2M]     v   inner velocities

The DOP853 driver steps the packed state ``z = [X, x, V, v]`` (positions, then velocities)
and stores only the stage accelerations (the Nystrom form of the tableau, generated in
:mod:`._dop853_stages`); the observers get the flat layout.

The observers (dense output, peaks, samples, the stop event) live in :mod:`._observe`.
"""
from __future__ import annotations

import math

import numpy as np

from . import _dop853_stages as _st
from ._kernels_model import _jit, _jit_driver, accel, energy_momentum, rhs  # noqa: F401
from ._observe import _obs_dense, _obs_need_dense, _obs_start, _obs_step

#: the arrays of the observer tuple ``obs``, in order
OBSERVER_ARRAYS = ("iobs", "fobs", "peak_amp", "peak_time", "peak_count")
#: the arrays of the tuple ``samples`` (None for a run without samples: the drivers compile once
#: per type of ``samples``, and without samples the sampling code is not compiled), in order
SAMPLE_ARRAYS = ("s_idx", "s_t", "s_val", "s_in", "b_idx", "b_t", "b_val", "b_in", "e_t", "e_val", "snap_t", "snap_val")

# status codes of the drivers (also used by SimulationResult)
RUNNING = 2
DONE = 0
STOPPED = 1
FAIL_STEP = -1
FAIL_NONFINITE = -2
FAIL_MAX_STEPS = -3


# --------------------------------------------------------------------------- DOP853
@_jit
def _all_finite(a):
    for i in range(a.shape[0]):
        if not math.isfinite(a[i]):
            return False
    return True


@_jit
def _copy(src, dst, n):
    for i in range(n):
        dst[i] = src[i]


@_jit
def _pack(y, q, w, N, M):
    """Flat ``y = [X, V, x, v]`` -> packed positions ``q = [X, x]`` and velocities ``w = [V, v]``."""
    _copy(y[:N], q[:N], N)
    _copy(y[N:2 * N], w[:N], N)
    _copy(y[2 * N:2 * N + M], q[N:N + M], M)
    _copy(y[2 * N + M:2 * N + 2 * M], w[N:N + M], M)


@_jit
def _unpack(q, w, y, N, M):
    """Inverse of :func:`_pack`."""
    _copy(q[:N], y[:N], N)
    _copy(w[:N], y[N:2 * N], N)
    _copy(q[N:N + M], y[2 * N:2 * N + M], M)
    _copy(w[N:N + M], y[2 * N + M:2 * N + 2 * M], M)


@_jit_driver
def dop853_run(y, t0, t_end, rtol, atol, h_init, fixed_h, max_steps,
               N, M, ridx, rpos, eps, nu, p, hertz, obs, samples, stats,
               beta=0.0, safety=0.9, min_factor=0.2, max_factor=10.0):
    """Integrate with DOP853 (Hairer's step control as scipy's) from t0 to t_end in place.

    ``h_init > 0`` is the first step (:func:`~nanoptera.lattice.simulation.initial_step`: Hairer's
    heuristic, computed outside so that the driver does not compile it); ``fixed_h > 0`` takes
    fixed steps of (about) that size without error control (used for convergence-order tests).  ``obs`` and ``samples`` are the observers' arrays
    (:mod:`._observe`; ``samples`` None: no samples).  ``stats`` (float64[5]) receives
    [t_final, n_steps, n_rejected, n_rhs, status].

    The steps run in the Nystrom form of the tableau (:mod:`._gen_dop853`) on the packed
    state ``z = [X, x, V, v]`` with the stage accelerations ``Acc`` (16 x (N + M)); the
    observers get the flat step-end states ``y_old``, ``yc`` and derivatives ``f_old``,
    ``f_new`` (swapped buffers), ``y`` receives the last accepted state at the end.

    Step control (Hairer's DOP853 code, Hairer, Norsett & Wanner I, Sect. IV.2): after an
    accepted step with error ``err`` (and ``err_old`` of the previous accepted step,
    floored at 1e-4) the next step is ``h * min(max_factor, max(min_factor, safety
    err^-(1/8 - beta/5) err_old^beta))``, not larger than h right after a rejection; a
    rejected step is retried with ``h * max(min_factor, safety err^-(1/8 - beta/5))``.
    ``beta = 0`` with the defaults (0.9, 0.2, 10) is scipy's controller (what
    :class:`~nanoptera.lattice.DOP853` runs); ``beta > 0`` is the PI (Gustafsson)
    controller, kept as keyword arguments for the controller study in
    ``benchmarks/bench_lattice.py`` (it was not adopted: docs/lattice.md).
    """
    n = y.shape[0]
    m = N + M
    inv_nu = 1.0 / nu
    Acc = np.zeros((16, m))
    z = np.empty(2 * m)
    z_new = np.empty(2 * m)
    z_old = np.empty(2 * m)
    q = np.empty(m)
    yc = y.copy()          # flat state at the step end and at its start (swapped buffers)
    y_old = np.empty(n)
    f_old = np.empty(n)
    f_new = np.empty(n)
    tmp = np.empty(n)
    fw = np.empty(max(N - 1, 1))
    F = np.zeros((7, n))
    expo = 1.0 / 8.0 - 0.2 * beta
    err_old = 1e-4
    n_rhs = 0
    n_steps = 0
    n_rej = 0
    t = t0
    status = RUNNING
    iobs, fobs = obs[0], obs[1]
    _obs_start(y, t0, N, M, rpos, ridx, eps, nu, p, obs, samples)
    _pack(y, z[:m], z[m:], N, M)
    accel(z[:m], Acc[0], fw, N, M, ridx, eps, inv_nu, p, hertz)
    n_rhs += 1
    _unpack(z[m:], Acc[0], f_old, N, M)                 # the flat derivative at t0
    # ---- first step: given (the Python layer computes Hairer's initial step when none is asked for)
    if fixed_h > 0.0:
        n_fixed = int(math.ceil((t_end - t0) / fixed_h - 1e-12))
        h_abs = (t_end - t0) / n_fixed
    else:
        h_abs = h_init
    while status == RUNNING:
        if n_steps >= max_steps:
            status = FAIL_MAX_STEPS
            break
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs < min_step:
            h_abs = min_step
        rejected = False
        accepted = False
        while not accepted:
            if h_abs < min_step:
                status = FAIL_STEP
                break
            h = h_abs
            t_new = t + h
            if t_new >= t_end or (fixed_h > 0.0 and t_end - t_new < 1e-9 * h):
                t_new = t_end
                h = t_new - t
            # ---- stages 2..12 (unrolled, scipy's tableau) and the 8th-order solution
            _st.stages(z, Acc, q, z_new, h, fw, N, M, ridx, eps, inv_nu, p, hertz)
            n_rhs += 11
            if fixed_h > 0.0:
                if not _all_finite(z_new):
                    status = FAIL_NONFINITE
                    break
                accepted = True
                continue
            # ---- error estimate (scipy's DOP853 norm combining E5 and E3)
            err = _st.error_norm(z, z_new, Acc, h, rtol, atol)
            if not math.isfinite(err):
                h_abs *= min_factor
                rejected = True
                n_rej += 1
                continue
            if err < 1.0:
                if err == 0.0:
                    factor = max_factor
                else:
                    factor = min(max_factor, max(min_factor,
                                                 safety * err ** (-expo) * err_old ** beta))
                if rejected:
                    factor = min(1.0, factor)
                h_abs = h * factor
                err_old = max(err, 1e-4)
                accepted = True
            else:
                h_abs = h * max(min_factor, safety * err ** (-expo))
                rejected = True
                n_rej += 1
        if status != RUNNING:
            break
        accel(z_new[:m], Acc[12], fw, N, M, ridx, eps, inv_nu, p, hertz)  # FSAL, accepted only
        n_rhs += 1
        n_steps += 1
        z_old, z, z_new = z, z_new, z_old
        _unpack(z[m:], Acc[12], f_new, N, M)            # flat derivative at the new step end
        y_old, yc = yc, y_old                           # flat states for the observers
        _unpack(z[:m], z[m:], yc, N, M)
        t_old = t
        t = t_new
        stats[0] = t                                    # the time reached, for a watching thread
        have_dense = _obs_need_dense(t_old, t, y_old, yc, f_old, f_new, N, obs, samples)
        if have_dense:
            _st.dense(z_old, z, Acc, q, F, h, fw, N, M, ridx, eps, inv_nu, p, hertz)
            n_rhs += 3
            _obs_dense(t_old, h, y_old, yc, f_old, f_new, F, F.shape[0],
                       N, M, rpos, ridx, eps, nu, p, obs, samples, tmp)
        stop = _obs_step(t, yc, N, M, rpos, nu, iobs, fobs)
        # FSAL
        for i in range(m):
            Acc[0, i] = Acc[12, i]
        f_old, f_new = f_new, f_old
        if stop:
            status = STOPPED
        elif t >= t_end:
            status = DONE
    _unpack(z[:m], z[m:], y, N, M)                      # the last accepted state, in place
    stats[0] = t
    stats[1] = n_steps
    stats[2] = n_rej
    stats[3] = n_rhs
    stats[4] = status


# --------------------------------------------------------------------------- symplectic
@_jit_driver
def symplectic_run(y, t0, t_end, h_req, weights, max_steps,
                   N, M, ridx, rpos, eps, nu, p, hertz, obs, samples, stats):
    """Fixed-step composition of velocity-Verlet (kick-drift-kick) substeps.

    ``weights`` are the substep fractions (``[1]`` = Verlet, 3 = Yoshida 4, 7 = Yoshida 6).
    The step is ``(t_end - t0) / ceil((t_end - t0) / h_req)`` so that it lands on t_end.
    Dense output between steps: cubic Hermite (order 3) from states and derivatives.
    """
    n = y.shape[0]
    inv_nu = 1.0 / nu
    n_total = int(math.ceil((t_end - t0) / h_req - 1e-12))
    h = (t_end - t0) / n_total
    f_old = np.empty(n)
    f_new = np.empty(n)
    y_old = np.empty(n)
    tmp = np.empty(n)
    fw = np.empty(max(N - 1, 1))
    F = np.zeros((3, n))
    nw = weights.shape[0]
    b = 2 * N
    n_rhs = 0
    n_steps = 0
    status = RUNNING
    t = t0
    iobs, fobs = obs[0], obs[1]
    _obs_start(y, t0, N, M, rpos, ridx, eps, nu, p, obs, samples)
    rhs(y, f_new, fw, N, M, ridx, eps, inv_nu, p, hertz)
    n_rhs += 1
    while status == RUNNING:
        if n_steps >= max_steps:
            status = FAIL_MAX_STEPS
            break
        for i in range(n):
            y_old[i] = y[i]
            f_old[i] = f_new[i]
        for w in range(nw):
            hh = weights[w] * h
            half = 0.5 * hh
            for i in range(N):      # kick
                y[N + i] += half * f_new[N + i]
            for k in range(M):
                y[b + M + k] += half * f_new[b + M + k]
            for i in range(N):      # drift
                y[i] += hh * y[N + i]
            for k in range(M):
                y[b + k] += hh * y[b + M + k]
            rhs(y, f_new, fw, N, M, ridx, eps, inv_nu, p, hertz)
            for i in range(N):      # kick
                y[N + i] += half * f_new[N + i]
            for k in range(M):
                y[b + M + k] += half * f_new[b + M + k]
        n_rhs += nw
        # derivative slots of the position components = the final velocities
        for i in range(N):
            f_new[i] = y[N + i]
        for k in range(M):
            f_new[b + k] = y[b + M + k]
        finite = _all_finite(y)
        n_steps += 1
        t_old = t
        t = t0 + n_steps * h
        if n_steps == n_total:
            t = t_end
        if not finite:          # report the last finite state, at the time reached
            status = FAIL_NONFINITE
            t = t_old
            for i in range(n):
                y[i] = y_old[i]
            break
        hs = t - t_old
        stats[0] = t                                    # the time reached, for a watching thread
        have_dense = _obs_need_dense(t_old, t, y_old, y, f_old, f_new, N, obs, samples)
        if have_dense:
            for i in range(n):
                dy = y[i] - y_old[i]
                F[0, i] = dy
                F[1, i] = hs * f_old[i] - dy
                F[2, i] = 2.0 * dy - hs * (f_new[i] + f_old[i])
            _obs_dense(t_old, hs, y_old, y, f_old, f_new, F, F.shape[0],
                       N, M, rpos, ridx, eps, nu, p, obs, samples, tmp)
        stop = _obs_step(t, y, N, M, rpos, nu, iobs, fobs)
        if stop:
            status = STOPPED
        elif n_steps >= n_total:
            status = DONE
    stats[0] = t
    stats[1] = n_steps
    stats[2] = 0
    stats[3] = n_rhs
    stats[4] = status
