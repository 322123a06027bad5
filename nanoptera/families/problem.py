"""The traveling-wave problem seen by the continuation driver, with the monitors of a family.

:class:`FamilyProblem` wraps :class:`nanoptera.waves.WaveProblem` in the mode where the box
follows the tail (m wavelengths and box phase phi fixed, L(p) = 2 pi (m + phi)/k0(p)
recomputed from p, eq. (37) with k0 = sqrt(1 + 1/nu)/c) and adds what a family records at each
point (:meth:`FamilyProblem.monitors`):

``amplitude``
    max R (the core sits at xi = 0);
``tail_amplitude``, ``tail_phase``, ``tail_signed``
    least-squares fit of the far field, ``R(xi) ~ d + a cos(k0 xi) + b sin(k0 xi)`` on
    ``tail_start <= xi <= L/2``: amplitude ``sqrt(a^2 + b^2)`` and phase ``atan2(b, a)``
    (so that ``R ~ d + A cos(k0 xi - phase)``), and the signed coefficient of
    ``cos(k0 (xi - L/2))`` (the tail allowed by the box's symmetry about L/2; linear in R);
    this is the *computed* tail, it knows nothing of the anti-resonance formula;
``residual``
    ``||G(u)||_inf / ||u||_inf`` of the spectral system eq. (37);
``L``, ``k0``, ``wavelengths``
    the box.

On request (``extra=True``): ``real_space_residual`` (eq. (35)/eq. (36) off the grid, relative to
max R_+^{3/2}: the number :attr:`nanoptera.waves.Wave.real_space_residual` reports) and
``grid_residual`` (eq. (35)/eq. (36) on the grid with trigonometric interpolants for xi +- 1,
relative to max R; before it was called ``real_space_residual`` here).
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from .._validation import check_choice, check_int, check_real
from ..waves import symbol
from ..waves.problem import WaveProblem, hertz_force
from ..waves.tails import fit_tail

__all__ = ["FamilyProblem", "PARAMETERS", "fit_box_tail"]

PARAMETERS = ("nu", "c")
#: default start of the far-field window (the nu = 0 core is ~5 sites wide and decays
#: super-exponentially; at xi = 8 it is below 1e-16 of the amplitude)
TAIL_START = 8.0


def fit_box_tail(xi: np.ndarray, R: np.ndarray, k0: float, xi_min: float,
                 L: float | None = None) -> tuple[float, float, float, float]:
    """The far-field fit of a box at its wavenumber, as a tuple:
    :func:`nanoptera.waves.tails.fit_tail` with ``wavenumber="fixed"`` (``R ~ d + a cos(k0 xi)
    + b sin(k0 xi)`` on ``xi >= xi_min``, linear least squares) and the signed tail of a box of
    length ``L``.

    Returns
    -------
    amplitude, phase, offset, signed : float
        ``sqrt(a^2 + b^2)``, ``atan2(b, a)`` (so that ``R ~ d + A cos(k0 xi - phase)``: minus
        the ``TailFit.phase``), ``d``, and the signed tail ``TailFit.signed(L)``, the
        coefficient of ``cos(k0 (xi - L/2))`` (``a`` if ``L`` is None). The signed tail changes
        sign where the amplitude, its modulus, passes through zero, so it is as smooth as R
        along a branch.

    Raises
    ------
    ValueError
        If fewer than 4 points lie at ``xi >= xi_min``.

    Examples
    --------
    >>> xi = np.linspace(0, 30, 601)
    >>> A, ph, d, t = fit_box_tail(xi, 0.1 + 2e-3 * np.cos(3.0 * xi - 0.4), 3.0, 10.0)
    >>> round(A, 12), round(ph, 12), round(d, 12)
    (0.002, 0.4, 0.1)
    """
    if np.count_nonzero(xi >= xi_min) < 4:
        raise ValueError(f"xi_min must leave at least 4 points of the far field; got {xi_min!r}")
    tf = fit_tail(xi, R, k0, xi_far=xi_min, wavenumber="fixed")
    signed = tf.signed(0.0) if L is None else tf.signed(L)
    return tf.amplitude, -tf.phase, tf.offset, signed


class FamilyProblem:
    """A :class:`continuation.Problem` for a family in ``param`` (``"nu"`` or ``"c"``).

    Parameters
    ----------
    n_points : int
        Full periodic grid size N (even); the unknown is R on the half grid (N/2 + 1 values).
    wavelengths : int
        Tail wavelengths m in the box (held fixed along a segment of the branch).
    box_phase : float in (0, 1)
        phi in L = 2 pi (m + phi)/k0.
    param : {"nu", "c"}
        The continuation parameter (used for metadata; the protocol accepts either).
    tail_start : float
        Start of the far-field window of :func:`fit_box_tail`.
    backend : str
        FFT backend of the wave problem.
    """

    parameters = PARAMETERS

    def __init__(self, n_points: int, wavelengths: int, *, box_phase: float = 0.5, param: str = "nu",
                 tail_start: float = TAIL_START, backend: str = "pyfftw"):
        self.param = check_choice("param", param, PARAMETERS)
        self.wave = WaveProblem(n_points, wavelengths=check_int("wavelengths", wavelengths, 1),
                                box_phase=box_phase, backend=backend)
        self.N = self.wave.N
        self.n = self.wave.n
        self.wavelengths = self.wave.wavelengths
        self.box_phase = self.wave.box_phase
        self.tail_start = check_real("tail_start", tail_start, 0.0)
        self.backend = backend

    # -- the Problem protocol (delegated) -------------------------------------------------
    @staticmethod
    def _admissible(p) -> bool:
        return float(p["nu"]) > 0.0 and float(p["c"]) > 0.0

    def residual(self, u, p):
        """eq. (37)'s residual; NaN outside nu > 0, c > 0 (so that a predictor overshooting the
        admissible range is rejected by the corrector instead of raising)."""
        if not self._admissible(p):
            return np.full(self.n, np.nan)
        return self.wave.residual(u, p)

    def jvp(self, u, p, v):
        if not self._admissible(p):
            return np.full(self.n, np.nan)
        return self.wave.jvp(u, p, v)

    def dres_dp(self, u, p, name):
        if not self._admissible(p):
            return np.full(self.n, np.nan)
        return self.wave.dres_dp(u, p, name)

    def inner(self, a, b):
        return self.wave.inner(a, b)

    # -- geometry ---------------------------------------------------------------------------
    def L(self, p) -> float:
        return self.wave.L(p)

    def grid(self, p) -> np.ndarray:
        return self.wave.grid(p)

    def with_wavelengths(self, wavelengths: int) -> "FamilyProblem":
        """The same problem in a box of ``wavelengths`` tail wavelengths (same N, phase)."""
        return FamilyProblem(self.N, wavelengths, box_phase=self.box_phase, param=self.param,
                             tail_start=self.tail_start, backend=self.backend)

    def transfer(self, u: np.ndarray, p, target: "FamilyProblem") -> np.ndarray:
        """Initial guess on ``target``'s box from a solution ``u`` on this box (same p).

        The core (xi < tail_start) is interpolated; the far field is continued by its fitted
        tail d + A cos(k0 xi - phase), which is symmetric about L/2 in both boxes because they
        share the box phase.
        """
        from scipy.interpolate import CubicSpline

        xi, xt = self.grid(p), target.grid(p)
        k0 = symbol.k0(float(p["nu"]), float(p["c"]))
        A, ph, d, _ = fit_box_tail(xi, u, k0, self.tail_start)
        core = CubicSpline(xi, u, bc_type=((1, 0.0), (1, 0.0)))(np.minimum(xt, xi[-1]))
        tail = d + A * np.cos(k0 * xt - ph)
        w = np.clip((xt - self.tail_start) / 2.0, 0.0, 1.0)  # blend over two sites
        return (1 - w) * core + w * tail

    # -- monitors -----------------------------------------------------------------------------
    def monitors(self, u, p, *, extra: bool = False) -> dict[str, float]:
        """Monitored quantities at (u, p) (see the module docstring)."""
        nu, c = float(p["nu"]), float(p["c"])
        if not self._admissible(p):
            return dict.fromkeys(("amplitude", "tail_amplitude", "tail_signed", "tail_phase", "residual",
                                  "L", "k0", "wavelengths"), math.nan)
        xi = self.grid(p)
        k0 = symbol.k0(nu, c)
        A, ph, _, t = fit_box_tail(xi, u, k0, self.tail_start, self.L(p))
        umax = float(np.max(np.abs(u)))
        G = self.residual(u, p)
        out = {
            "amplitude": float(np.max(u)),
            "tail_amplitude": A,
            "tail_signed": t,
            "tail_phase": ph,
            "residual": float(np.max(np.abs(G)) / umax) if umax > 0 else math.inf,
            "L": self.L(p),
            "k0": k0,
            "wavelengths": float(self.wavelengths),
        }
        if extra:
            out["real_space_residual"] = self.real_space_residual(u, p)
            out["grid_residual"] = self.grid_residual(u, p)
        return out

    def canonical_tail(self, p) -> dict[str, float]:
        """The canonical tail at p (:func:`nanoptera.waves.canonical_tail`: the minimal tail
        amplitude over the box phase, in a box of this problem's m and N) -- on request, it
        costs a dozen wave solves. Returns ``canonical_tail`` and ``canonical_box_phase``."""
        from ..waves import canonical_tail

        ct = canonical_tail(float(p["nu"]), float(p["c"]), wavelengths=self.wavelengths, dx=self.L(p) / self.N,
                            warn=False)
        return {"canonical_tail": float(ct.amplitude), "canonical_box_phase": float(ct.box_phase)}

    def S(self, u, p) -> np.ndarray:
        """S on the half grid (eq. (38), without the division)."""
        return self.wave.S_of(u, p)

    def profiles(self, u, p, stride: int = 1) -> dict[str, np.ndarray]:
        """``xi``, ``R``, ``S`` on the half grid, every ``stride``-th point."""
        s = slice(None, None, int(stride))
        return {"xi": self.grid(p)[s], "R": np.asarray(u)[s], "S": self.S(u, p)[s]}

    def real_space_residual(self, u, p) -> float:
        """eq. (35)/eq. (36) off the grid, relative to max R_+^{3/2}: the number
        :attr:`nanoptera.waves.Wave.real_space_residual` reports
        (:func:`nanoptera.waves.interp.real_space_residual`)."""
        from ..waves.interp import real_space_residual

        return real_space_residual(np.asarray(u, dtype=float), self.S(u, p), float(p["nu"]), float(p["c"]),
                                   self.L(p), backend=self.backend)

    def grid_residual(self, u, p) -> float:
        """max |eq. (35)| + max |eq. (36)| *on the grid*, relative to max R (:meth:`grid_residual_at`).

        This is the number that ``real_space_residual`` meant here before it was made the
        waves module's off-grid residual (it is smaller: on the grid nodes the spectral system
        holds to its residual; the kinks of R_+^{3/2} show between them)."""
        return self.grid_residual_at(u, self.S(u, p), float(p["nu"]), float(p["c"]), self.L(p))

    @staticmethod
    def grid_residual_at(u, S, nu: float, c: float, L: float) -> float:
        """max |eq. (35)| + max |eq. (36)| on the grid of a box of length L, relative to max R.

        Second derivatives and the shifts xi -> xi +- 1 are taken from the trigonometric
        interpolants of R, S and F = R_+^{3/2} on the full periodic grid, i.e. eq. (35)/eq. (36) are
        evaluated in real space rather than through the combined multiplier of eq. (37).
        """
        u = np.asarray(u, dtype=float)
        N = 2 * (u.size - 1)

        def full(f):  # even extension to the full periodic grid 0..N-1
            return np.concatenate([f, f[-2:0:-1]])

        k = 2 * math.pi * np.fft.rfftfreq(N, d=L / N)
        Rf, Sf, Ff = (np.fft.rfft(full(x)) for x in (u, S, hertz_force(u)))
        d2R = np.fft.irfft(-k ** 2 * Rf, N)
        d2S = np.fft.irfft(-k ** 2 * Sf, N)
        Fp = np.fft.irfft(Ff * np.exp(1j * k), N)   # F(xi + 1)
        Fm = np.fft.irfft(Ff * np.exp(-1j * k), N)  # F(xi - 1)
        R, Sv, F = full(u), full(S), full(hertz_force(u))
        e5 = c * c * d2R - (Fp + Fm - 2 * F) + (R - Sv)
        e6 = c * c * nu * d2S + (Sv - R)
        scale = float(np.max(np.abs(R)))
        return float((np.max(np.abs(e5)) + np.max(np.abs(e6))) / scale)

    def attrs(self) -> dict:
        """Metadata of the box and lattice for the store."""
        return {
            "grid": {"n_points": self.N, "n_unknowns": self.n, "wavelengths": self.wavelengths,
                     "symmetry": "even, half grid xi_j = j L/N, j = 0..N/2", "tail_start": self.tail_start,
                     "backend": str(self.backend)},
            "box_phase": self.box_phase,
            "lattice": {"hertz_exponent": 1.5, "kappa": 1.0, "equations": "eqn5-eqn8 (strain form)"},
        }


def parameters(nu: float | None, c: float | None) -> dict[str, float]:
    """Validated parameter mapping."""
    return {"nu": check_real("nu", nu, 0.0, math.inf, lo_open=True),
            "c": check_real("c", c, 0.0, math.inf, lo_open=True)}


def box_for(p: Mapping[str, float], L_target: float, box_phase: float) -> int:
    """Wavelength count m with L = 2 pi (m + phi)/k0 closest to ``L_target`` (at least 1)."""
    k0 = symbol.k0(float(p["nu"]), float(p["c"]))
    return max(1, int(round(L_target * k0 / (2 * math.pi) - box_phase)))
