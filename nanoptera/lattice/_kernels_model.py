"""Numba kernels of the model (eq. 30): the right-hand side and the conserved quantities.

State layout (``n = 2 N + 2 M``, ``M`` resonators at beads ``ridx``)::

    y[0:N]  X,   y[N:2N]  V,   y[2N:2N+M]  x (beads ridx),   y[2N+M:2N+2M]  v
"""
import math

from numba import njit

# IEEE semantics for division (inf/nan instead of exceptions): failures surface as status
_jit = njit(cache=True, error_model="numpy")
# the integration drivers: they release the GIL, so that a Python thread may watch a run's time
_jit_driver = njit(cache=True, error_model="numpy", nogil=True)
# reductions that may be reassociated (vectorized); never used for the solution itself
_jit_fast = njit(cache=True, error_model="numpy", fastmath={"reassoc", "contract", "nsz", "arcp"})
# stage combinations: fused multiply-add allowed (one rounding instead of two), nothing else
_jit_fma = njit(cache=True, error_model="numpy", fastmath={"contract"})
# inlined at numba level into each caller (no call across array arguments)
_jit_inline = njit(cache=True, error_model="numpy", inline="always")

# --------------------------------------------------------------------------- model
@_jit_inline
def _forces(X, x, aV, av, fw, N, M, ridx, eps, inv_nu, p, hertz):
    """Accelerations of eq. (30), free ends: ``aV = dV/dt`` from the outer displacements
    ``X`` (length N) and ``av = dv/dt`` from the inner ones ``x`` (length M, beads ``ridx``).

    They depend on the displacements only (dX/dt = V and dx/dt = v need no work).  ``fw``
    (length N-1) receives the contact forces f_j = (X_j - X_{j+1})_+^p, each computed once
    (``d * sqrt(d)`` for the Hertz law).  Written on array views so that LLVM vectorizes
    every loop.
    """
    if hertz:
        for j in range(N - 1):
            d = max(X[j] - X[j + 1], 0.0)
            fw[j] = d * math.sqrt(d)
    else:
        for j in range(N - 1):
            d = X[j] - X[j + 1]
            fw[j] = d ** p if d > 0.0 else 0.0
    aV[0] = -fw[0]
    for i in range(1, N - 1):
        aV[i] = fw[i - 1] - fw[i]
    aV[N - 1] = fw[N - 2]
    if M == 0:
        return
    c = -eps * inv_nu
    if ridx[M - 1] - ridx[0] == M - 1:
        # resonators on a contiguous block of beads (the paper's setup): no gather/scatter
        r0 = ridx[0]
        Xr = X[r0:r0 + M]
        aVr = aV[r0:r0 + M]
        for k in range(M):
            aVr[k] += eps * (x[k] - Xr[k])
        for k in range(M):
            av[k] = c * (x[k] - Xr[k])
    else:
        for k in range(M):
            i = ridx[k]
            s = x[k] - X[i]
            aV[i] += eps * s
            av[k] = c * s


@_jit
def rhs(y, out, fw, N, M, ridx, eps, inv_nu, p, hertz):
    """Time derivative of the flat state (eq. 30, free ends), written into ``out``.

    ``fw`` (length N-1) receives the contact forces (:func:`_forces`).
    """
    X = y[:N]
    V = y[N:2 * N]
    x = y[2 * N:2 * N + M]
    v = y[2 * N + M:2 * N + 2 * M]
    oX = out[:N]
    ox = out[2 * N:2 * N + M]
    _forces(X, x, out[N:2 * N], out[2 * N + M:2 * N + 2 * M], fw, N, M, ridx, eps, inv_nu, p, hertz)
    for i in range(N):
        oX[i] = V[i]
    for k in range(M):
        ox[k] = v[k]


@_jit
def accel(q, a, fw, N, M, ridx, eps, inv_nu, p, hertz):
    """Accelerations of the packed displacements ``q = [X, x]`` into ``a = [dV/dt, dv/dt]``
    (both length N + M): the part of eq. (30) that costs work (the DOP853 driver's
    Nystrom form of the stages, :mod:`._gen_dop853`)."""
    _forces(q[:N], q[N:N + M], a[:N], a[N:N + M], fw, N, M, ridx, eps, inv_nu, p, hertz)


@_jit
def energy_momentum(y, N, M, ridx, eps, nu, p):
    """Total energy (the Hamiltonian of eq. 30: kinetic + Delta_+^(p+1)/(p+1) + spring) and
    total momentum ``sum V + nu sum v`` of the flat state."""
    e = 0.0
    mom = 0.0
    for i in range(N):
        e += 0.5 * y[N + i] * y[N + i]
        mom += y[N + i]
    q = p + 1.0
    for j in range(N - 1):
        d = y[j] - y[j + 1]
        if d > 0.0:
            e += d ** q / q
    b = 2 * N
    for k in range(M):
        v = y[b + M + k]
        e += 0.5 * nu * v * v
        mom += nu * v
        s = y[b + k] - y[ridx[k]]
        e += 0.5 * eps * s * s
    return e, mom


