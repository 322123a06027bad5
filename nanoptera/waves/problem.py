"""The traveling-wave equations as a :class:`continuation.Problem`.

Unknown ``u``: the even profile R on the half grid xi_j = j L/N, j = 0..N/2
(R(-xi) = R(xi), the core centred at xi = 0; the even symmetry removes the
translation null space). Residual of the spectral system eq. (37)::

    G(u; nu, c) = u - C^{-1} [ M_R(k; nu, c) C[F(u)] ],   F(u) = u_+^{3/2}

with C the type-I cosine transform (the real FFT of the even extension) and
k_j = 2 pi j / L. Its exact Jacobian-vector product is
``v - C^{-1}[M_R C[(3/2) u_+^{1/2} v]]``.

Two box modes:

* fixed length ``L`` (``WaveProblem(N, L=...)``): k_j does not depend on p;
* box follows the tail (``WaveProblem(N, wavelengths=m, box_phase=phi)``):
  L(p) = 2 pi (m + phi)/k0(nu, c) is recomputed from p on the fixed index grid,
  so the box always holds m + phi tail wavelengths; ``dres_dp`` includes the
  dependence through L (dk_j/dp = (k_j/k0) dk0/dp).

Examples
--------
>>> import numpy as np
>>> from nanoptera.waves import WaveProblem
>>> prob = WaveProblem(256, L=32.0)
>>> p = {"nu": 0.0, "c": 1.0}
>>> u = np.exp(-prob.grid(p) ** 2)
>>> prob.residual(u, p).shape
(129,)
"""
from __future__ import annotations

import functools
import math

import numpy as np

from .._validation import check_budget, check_int, check_real
from . import symbol
from .box import WAVE_BYTES_PER_POINT, WAVE_SECONDS_PER_POINT, Box, L_MIN
from .fft import get_backend
from .symbol import P, hertz_force

__all__ = ["WaveProblem", "BoxLengthProblem", "hertz_force"]


@functools.lru_cache(maxsize=8)
def _box_modes(n: int, L: float) -> tuple[np.ndarray, np.ndarray]:
    """The box modes k_j = 2 pi j/L, j = 0..n-1, and h(k_j) (:func:`~nanoptera.waves.symbol.h`),
    read-only: the geometry of a box, shared by the multipliers of every (nu, c) in it (the nu = 0
    seed and the wave, M_R and M_S, a box solved again)."""
    k = 2 * math.pi * np.arange(n, dtype=float) / L
    hk = symbol.h(k)
    k.flags.writeable = False
    hk.flags.writeable = False
    return k, hk


class WaveProblem:
    """Spectral traveling-wave problem (eqs. (35)–(38), kappa = 1) with parameters ``nu``, ``c``.

    Parameters
    ----------
    n_points : int
        Full periodic grid size N (even, >= 8); the unknown has N/2 + 1 entries.
    wavelengths, box_phase : int, float
        Box follows the tail: L(p) = 2 pi (wavelengths + box_phase)/k0(p) (needs nu > 0).
    L : float
        Fixed box length instead.
    backend : str or FFTBackend
        ``"pyfftw"`` (default), ``"scipy"`` or ``"numpy"``.
    """

    parameters = ("nu", "c")

    def __init__(self, n_points: int, *, wavelengths: int | None = None, box_phase: float = 0.5,
                 L: float | None = None, backend="pyfftw"):
        N = check_int("n_points", n_points, 8)
        if N % 2:
            raise ValueError(f"n_points must be an even integer >= 8; got {n_points!r}")
        check_budget("n_points", N, nbytes=WAVE_BYTES_PER_POINT * N, seconds=WAVE_SECONDS_PER_POINT * N)
        if (L is None) == (wavelengths is None):
            raise ValueError("give exactly one of L (fixed box) or wavelengths (box follows the tail)")
        self.N = N
        self.n = N // 2 + 1
        self.fixed_L = None if L is None else check_real("L", L, L_MIN, math.inf)
        self.wavelengths = None if wavelengths is None else check_int("wavelengths", wavelengths, 1)
        self.box_phase = check_real("box_phase", box_phase, 0.0, 1.0, lo_open=True, hi_open=True)
        self.fft = get_backend(backend)
        self._j = np.arange(self.n, dtype=float)
        w = np.ones(self.n)
        w[0] = w[-1] = 0.5
        self._w = w / (self.n - 1)  # mean over the full periodic grid
        self._cache_key = None
        self._cache_val = None

    # -- geometry -------------------------------------------------------------
    @staticmethod
    def _params(p) -> tuple[float, float]:
        return float(p["nu"]), float(p["c"])

    def L(self, p) -> float:
        """Box length at parameters ``p``."""
        if self.fixed_L is not None:
            return self.fixed_L
        nu, c = self._params(p)
        if not nu > 0:
            raise ValueError(f"nu must be in (0, inf) when the box follows the tail; got {nu!r}")
        return 2 * math.pi * (self.wavelengths + self.box_phase) / symbol.k0(nu, c)

    def dL_dp(self, p, name: str) -> float:
        if self.fixed_L is not None:
            return 0.0
        nu, c = self._params(p)
        return -self.L(p) / symbol.k0(nu, c) * symbol.dk0(nu, c, name)

    def dx(self, p) -> float:
        return self.L(p) / self.N

    def grid(self, p) -> np.ndarray:
        """Half-grid points xi_j = j L/N, j = 0..N/2."""
        return self._j * self.dx(p)

    def wavenumbers(self, p) -> np.ndarray:
        return 2 * math.pi * self._j / self.L(p)

    def _modes(self, p) -> tuple[np.ndarray, np.ndarray]:
        """k_j and h(k_j) of the box at ``p`` (cached per box)."""
        return _box_modes(self.n, float(self.L(p)))

    def box(self, p) -> Box:
        nu, c = self._params(p)
        return Box(nu=nu, c=c, L=self.L(p), N=self.N)

    # -- spectral operators -----------------------------------------------------
    def symbol(self, p) -> np.ndarray:
        """M_R at the box modes, already divided by N (so ``apply`` is one pair of DCTs)."""
        nu, c = self._params(p)
        L = self.L(p)
        key = (nu, c, L)
        if key != self._cache_key:
            k, hk = self._modes(p)
            self._cache_val = symbol.multiplier(k, nu, c, hk) / self.N
            self._cache_key = key
        return self._cache_val

    def apply(self, sym: np.ndarray, f: np.ndarray) -> np.ndarray:
        """C^{-1}[sym C[f]] with ``sym`` already scaled by 1/N."""
        return self.fft.cosine_filter(f, sym)

    def apply_multiplier(self, u, p):
        """M_R * F(u): the Pego-English map of eq. (37)."""
        return self.apply(self.symbol(p), hertz_force(u))

    def S_of(self, u, p) -> np.ndarray:
        """S from eq. (38) without division: S_hat = M_S F_hat, M_S = h/(c^2 (1 + nu - nu c^2 k^2))."""
        nu, c = self._params(p)
        k, hk = self._modes(p)
        return self.apply(symbol.multiplier_S(k, nu, c, hk) / self.N, hertz_force(u))

    # -- Problem protocol -------------------------------------------------------
    def residual(self, u, p):
        """G(u) = u - M_R * u_+^{3/2} (eq. (37))."""
        return u - self.apply_multiplier(u, p)

    def jvp(self, u, p, v):
        """Exact dG/du v = v - M_R * ((3/2) u_+^{1/2} v)."""
        return v - self.apply(self.symbol(p), P * np.sqrt(np.maximum(u, 0.0)) * v)

    def jacobian_operator(self, u, p):
        """The jvp with u_+^{1/2} precomputed: a callable v -> dG/du v."""
        d = P * np.sqrt(np.maximum(u, 0.0))
        sym = self.symbol(p)
        return lambda v: v - self.apply(sym, d * v)

    def dres_dp(self, u, p, name: str):
        """dG/dp for ``name`` in {"nu", "c"}, including the box length L(p) when it follows the tail."""
        if name not in self.parameters:
            raise ValueError(f"name must be one of ['c', 'nu']; got {name!r}")
        nu, c = self._params(p)
        k = self.wavenumbers(p)
        dM = symbol.dmultiplier(k, nu, c, name)
        if self.fixed_L is None:
            dk = k / symbol.k0(nu, c) * symbol.dk0(nu, c, name)
            dM = dM + symbol.dmultiplier(k, nu, c, "k") * dk
        return -self.apply(dM / self.N, hertz_force(u))

    def inner(self, a, b) -> float:
        """Mean of a*b over the full periodic grid (trapezoid weights on the half grid)."""
        return float(np.dot(self._w * a, b))

    def norm(self, a) -> float:
        return math.sqrt(max(self.inner(a, a), 0.0))


class BoxLengthProblem(WaveProblem):
    """:class:`WaveProblem` on a box of variable length L = s L_ref, s = ``p["box_scale"]``.

    The continuation parameter is the box scale s (parameters ``nu``, ``c``, ``box_scale``) on
    the fixed index grid (N points), so that a branch can be traced in the box length at fixed
    (nu, c) by pseudo-arclength, through and past folds of the family in L (which the natural
    steps of :func:`~nanoptera.waves.solve.solve_wave` cannot pass). ``dres_dp`` in s is exact:
    k_j = 2 pi j/(s L_ref), dk_j/ds = -k_j/s, dG/ds = -C^{-1}[dM_R/dk (-k/s) C[F(u)]].

    Parameters
    ----------
    n_points : int
        Full periodic grid size N (even, >= 8).
    L_ref : float
        Box length at s = 1.
    backend : str or FFTBackend
    """

    parameters = ("nu", "c", "box_scale")

    def __init__(self, n_points: int, L_ref: float, *, backend="pyfftw"):
        super().__init__(n_points, L=L_ref, backend=backend)

    def L(self, p) -> float:
        s = float(p["box_scale"])
        if not s > 0:
            raise ValueError(f"box_scale must be in (0, inf); got {s!r}")
        return self.fixed_L * s

    def dres_dp(self, u, p, name: str):
        """dG/dp for ``name`` in {"nu", "c", "box_scale"} (nu, c at fixed L)."""
        if name != "box_scale":
            return super().dres_dp(u, p, name)  # fixed_L is set: no L(p) dependence on nu, c
        nu, c = self._params(p)
        k = self.wavenumbers(p)
        dM = symbol.dmultiplier(k, nu, c, "k") * (-k / float(p["box_scale"]))
        return -self.apply(dM / self.N, hertz_force(u))
