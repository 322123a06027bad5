"""Floquet multipliers of a traveling wave in one geometry (ring or open chain).

Dense: the monodromy M = Shift^-1 Phi(1/c) (:mod:`.monodromy`) is built column by column
(4N columns; 2N for nu = 0) and all its eigenvalues computed (LAPACK). Krylov: the leading
multipliers only, from blocked monodromy products, p periods per iteration, in an
exponentially weighted norm on the open chain (:mod:`.krylov`, which defines "leading"), for
large N; ``arnoldi``: ARPACK (``scipy.sparse.linalg.eigs`` on a ``LinearOperator``), for small
chains and comparison. The growth per time unit of a multiplier is c log|mu|.
"""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from .._validation import check_choice, check_int, check_real, check_tolerance
from .integrator import INTEGRATORS
from .krylov import leading_multipliers
from .monodromy import GEOMETRIES, Monodromy
from .sites import WaveOnSites

__all__ = ["FloquetOptions", "Spectrum", "floquet", "CORE_HALF_WIDTH"]

#: sites |xi| <= this count as the core when a mode's localisation is measured
CORE_HALF_WIDTH = 5.0
#: a of the open chain's weighted norm e^{a xi}: the vacuum far field's essential radius e^{-a} = 0.82
DEFAULT_WEIGHT = 0.2


@dataclasses.dataclass(frozen=True)
class FloquetOptions:
    """How the multipliers are computed (frozen, validated).

    Parameters
    ----------
    method : {"rk8", "rk4"}
        Fixed-step integrator synchronised to the kinks (:mod:`.integrator`).
    steps_per_period, min_steps : int or None
        Steps of a kink-free period and per kink interval (default: the method's; rk8: 8
        and 2, rk4: 24 and 6).
    solver : {"auto", "dense", "krylov", "arnoldi"}
        ``"auto"``: dense up to ``dense_max`` sites, ``krylov`` above (:mod:`.krylov`);
        ``arnoldi``: ARPACK's ``eigs`` (slow where the leading multipliers cluster).
    dense_max : int
    n_leading : int >= 1
        Multipliers (and modes) wanted from Krylov/Arnoldi; leading modes reported by all.
    arnoldi_tol : float in (0, 1)
        Relative residual ||M v - mu v|| / |mu| at which a Ritz pair has converged (Krylov;
        ``eigs``' tolerance for Arnoldi).
    weight : float >= 0 or None
        a of the Krylov norm ||e^{a xi} v|| (None: 0.2 on the open chain, 0 on the ring).
    periods : int >= 1
        Monodromy periods per Krylov iteration.
    block : int or None
        Columns carried together by Krylov (None: ``n_leading + 6``).
    max_products : int
        Krylov's budget of column-periods (status ``not_converged`` when it runs out).
    neutral_radius : float in (0, 1)
        Multipliers within this distance of 1 are the neutral ones (translation and speed
        Jordan pair, split by the square root of the integration and wave errors, and on the
        ring the mean-strain pair); they are excluded from :attr:`Spectrum.growth_rate`.
    """

    method: str = "rk8"
    steps_per_period: int | None = None
    min_steps: int | None = None
    solver: str = "auto"
    dense_max: int = 400
    n_leading: int = 10
    arnoldi_tol: float = 1e-10
    neutral_radius: float = 1e-2
    weight: float | None = None
    periods: int = 8
    block: int | None = None
    max_products: int = 10000

    def __post_init__(self):
        check_choice("method", self.method, tuple(INTEGRATORS))
        if self.steps_per_period is not None:
            check_int("steps_per_period", self.steps_per_period, 1, 100000)
        if self.min_steps is not None:
            check_int("min_steps", self.min_steps, 1, 1000)
        check_choice("solver", self.solver, ("auto", "dense", "krylov", "arnoldi"))
        check_int("dense_max", self.dense_max, 3, 5000)
        check_int("n_leading", self.n_leading, 1, 500)
        check_tolerance("arnoldi_tol", self.arnoldi_tol)
        check_real("neutral_radius", self.neutral_radius, 0.0, 1.0, lo_open=True, hi_open=True)
        if self.weight is not None:
            check_real("weight", self.weight, 0.0, 5.0)
        check_int("periods", self.periods, 1, 10000)
        if self.block is not None:
            check_int("block", self.block, self.n_leading + 1, 4000)
        check_int("max_products", self.max_products, 1, 10 ** 9)

    def krylov_weight(self, geometry: str) -> float:
        """a of the weighted norm for ``geometry``."""
        if self.weight is not None:
            return self.weight
        return DEFAULT_WEIGHT if geometry == "open" else 0.0

    def integrator(self):
        """The integrator object these options describe."""
        kw = {k: v for k, v in (("steps_per_period", self.steps_per_period), ("min_steps", self.min_steps))
              if v is not None}
        return INTEGRATORS[self.method](**kw)

    def refined(self, factor: int = 2) -> "FloquetOptions":
        """The same options with ``factor`` times the steps (a tighter integration tolerance)."""
        m = self.integrator()
        return dataclasses.replace(self, steps_per_period=m.steps_per_period * factor,
                                   min_steps=m.min_steps * factor)


@dataclasses.dataclass(frozen=True)
class Spectrum:
    """Floquet multipliers of one wave in one geometry.

    Attributes
    ----------
    multipliers : ndarray (complex)
        Sorted by decreasing modulus (all of them, dense; the leading ones, Arnoldi).
    modes : ndarray (complex), shape (dim, k)
        Eigenvectors of the k = ``n_leading`` leading multipliers (state rows r, d, r', d').
    core_fraction : ndarray
        Share of each leading mode's squared norm on the core sites |xi| <= 5.
    geometry, solver : str
    n_sites, c : int, float
    max_multiplier : float
        max |mu| over all computed multipliers.
    growth_rate : float
        c log|mu| of the largest multiplier outside the neutral disk |mu - 1| <= r (0 if none).
    leading : complex
        That multiplier (nan if none).
    leading_core_fraction : float
        Share of its mode's squared norm on the core sites.
    n_neutral : int
        Multipliers in the neutral disk.
    checks : dict
        ``translation`` ||M y' - y'||/||y'||; ``log_det`` sum log|mu| (ring, dense: 0 for
        det M = 1); ``pairing`` max over |mu| > 1 + r of the distance of 1/conj(mu) to the
        spectrum, relative (ring, dense).
    n_products, n_steps : int
        Columns propagated; steps per period.
    status, message : str
        ``ok``; ``arnoldi_failed`` (ARPACK: the Ritz values that converged are kept);
        ``stalled`` or ``not_converged`` (Krylov: the residuals of some leading Ritz pairs stopped
        falling, or the product budget ran out, before they converged; all Ritz pairs are kept,
        :attr:`converged` says which, :mod:`.krylov`).
    wall_s : float
    residuals : ndarray
        ||M v - mu v|| / ||v|| of each leading mode (Krylov: in its weighted norm).
    converged : ndarray of bool
        residual <= ``arnoldi_tol`` |mu| (dense: all).
    essential_radius : float
        Krylov on the open chain with a vacuum far field: e^{-a}, the radius inside which the
        far field's weighted transport lies (its Ritz values there are not point spectrum);
        nan otherwise.
    """

    multipliers: np.ndarray
    modes: np.ndarray
    core_fraction: np.ndarray
    geometry: str
    solver: str
    n_sites: int
    c: float
    max_multiplier: float
    growth_rate: float
    leading: complex
    leading_core_fraction: float
    n_neutral: int
    checks: dict
    n_products: int
    n_steps: int
    status: str
    message: str
    wall_s: float
    residuals: np.ndarray = dataclasses.field(default_factory=lambda: np.empty(0))
    converged: np.ndarray = dataclasses.field(default_factory=lambda: np.empty(0, bool))
    essential_radius: float = math.nan

    @property
    def growth_rates(self) -> np.ndarray:
        """c log|mu| of every computed multiplier."""
        with np.errstate(divide="ignore"):
            return self.c * np.log(np.abs(self.multipliers))

    def summary(self) -> dict:
        return {"geometry": self.geometry, "solver": self.solver, "n_sites": self.n_sites,
                "max_multiplier": self.max_multiplier, "growth_rate": self.growth_rate,
                "leading": [self.leading.real, self.leading.imag], "n_neutral": self.n_neutral,
                "leading_core_fraction": self.leading_core_fraction,
                "checks": self.checks, "n_products": self.n_products, "n_steps": self.n_steps,
                "status": self.status, "message": self.message, "wall_s": self.wall_s,
                "n_converged": int(np.sum(self.converged)), "essential_radius": self.essential_radius}


def floquet(sites: WaveOnSites, geometry: str = "ring", options: FloquetOptions | None = None) -> Spectrum:
    """Floquet multipliers of the wave on ``sites`` in ``geometry``.

    Parameters
    ----------
    sites : WaveOnSites
        The wave on its ring of N sites (:func:`nanoptera.stability.wave_on_sites`).
    geometry : {"ring", "open"}
    options : FloquetOptions

    Returns
    -------
    Spectrum
    """
    geometry = check_choice("geometry", geometry, GEOMETRIES)
    opts = options if options is not None else FloquetOptions()
    t0 = time.perf_counter()
    mono = Monodromy(sites, geometry, opts.integrator())
    solver = opts.solver
    if solver == "auto":
        solver = "dense" if sites.n_sites <= opts.dense_max else "krylov"
    status, message, ess, res, conv = "ok", "", math.nan, None, None
    M = None
    if solver == "dense":
        M = mono.dense()
        mu, vec = np.linalg.eig(M)
    elif solver == "krylov":
        r = leading_multipliers(mono, min(opts.n_leading, mono.dim - 1), block=_block(opts, mono.dim),
                                periods=opts.periods, weight=opts.krylov_weight(geometry), tol=opts.arnoldi_tol,
                                max_products=opts.max_products)
        mu, vec, res, conv, ess, status = r.values, r.vectors, r.residuals, r.converged, r.essential_radius, r.status
        message = f"{geometry}, N = {sites.n_sites}, krylov: {r.message}"
    else:
        mu, vec, status, message = _arnoldi(mono, opts)
    order = np.argsort(-np.abs(mu), kind="stable")
    mu, vec = mu[order], vec[:, order]
    k = min(opts.n_leading, mu.shape[0])
    modes = vec[:, :k]
    core_fraction = _core_fraction(modes, mono)
    if res is None:
        MV = M @ modes if M is not None else mono.apply(modes.real) + 1j * mono.apply(modes.imag)
        res = np.linalg.norm(MV - modes * mu[:k], axis=0) / np.linalg.norm(modes, axis=0)
        conv = res <= opts.arnoldi_tol * np.abs(mu[:k]) if solver == "arnoldi" else np.ones(k, bool)
        trusted = np.ones(mu.shape[0], bool)
    else:
        res, conv = res[order], conv[order]
        trusted = conv if np.any(conv) else np.ones(mu.shape[0], bool)  # growth from converged Ritz values
        res, conv = res[:k], conv[:k]
    neutral = np.abs(mu - 1.0) <= opts.neutral_radius
    outside = mu[~neutral & trusted]
    if outside.size:
        j = int(np.nonzero(~neutral & trusted)[0][0])
        lead = mu[j]
        lead_core = _core_fraction(vec[:, j:j + 1], mono)[0]
        growth = sites.c * math.log(abs(lead)) if abs(lead) > 0 else -math.inf
    else:
        lead, growth, lead_core = complex(math.nan, math.nan), 0.0, math.nan
    checks = _checks(mono, sites, M, mu, opts)
    if message == "":
        message = (f"{geometry}, N = {sites.n_sites}, {solver}: max |mu| = {np.max(np.abs(mu)):.8f}, growth "
                   f"{growth:.3e} per time unit outside the neutral disk ({int(neutral.sum())} multipliers within "
                   f"{opts.neutral_radius:g} of 1)")
    return Spectrum(multipliers=mu, modes=modes, core_fraction=core_fraction, geometry=geometry, solver=solver,
                    n_sites=sites.n_sites, c=sites.c, max_multiplier=float(np.max(np.abs(mu))), growth_rate=growth,
                    leading=complex(lead), leading_core_fraction=float(lead_core), n_neutral=int(neutral.sum()), checks=checks,
                    n_products=mono.n_products, n_steps=mono.schedule.n_steps, status=status, message=message,
                    wall_s=time.perf_counter() - t0, residuals=res, converged=conv, essential_radius=ess)


def _block(opts: FloquetOptions, dim: int) -> int:
    b = opts.block if opts.block is not None else opts.n_leading + 6
    return max(1, min(b, dim))


def _core_fraction(modes: np.ndarray, mono: Monodromy) -> np.ndarray:
    core = np.abs(mono.site_positions()) <= CORE_HALF_WIDTH
    w = (np.abs(modes.reshape(mono.dim // mono.n, mono.n, modes.shape[1])) ** 2).sum(axis=0)
    return w[core].sum(axis=0) / np.maximum(w.sum(axis=0), 1e-300)


def _arnoldi(mono: Monodromy, opts: FloquetOptions):
    from scipy.sparse.linalg import ArpackNoConvergence, eigs

    k = min(opts.n_leading, mono.dim - 2)
    rng = np.random.default_rng(12345)
    v0 = rng.standard_normal(mono.dim)
    try:
        mu, vec = eigs(mono.operator(), k=k, which="LM", tol=opts.arnoldi_tol, v0=v0,
                       ncv=min(mono.dim, max(2 * k + 1, 30)))
        return mu, vec, "ok", ""
    except ArpackNoConvergence as exc:
        return (exc.eigenvalues, exc.eigenvectors, "arnoldi_failed",
                f"Arnoldi converged {len(exc.eigenvalues)} of {k} multipliers (tol {opts.arnoldi_tol:g})")


def _checks(mono: Monodromy, sites: WaveOnSites, M, mu, opts: FloquetOptions) -> dict:
    yd = mono.to_chain(sites.velocity())
    Myd = M @ yd if M is not None else mono.apply(yd)
    out = {"translation": float(np.linalg.norm(Myd - yd) / np.linalg.norm(yd))}
    if M is not None and mono.geometry == "ring":
        out["log_det"] = float(np.linalg.slogdet(M)[1])
        big = mu[np.abs(mu) > 1 + opts.neutral_radius]
        if big.size:
            partner = 1.0 / np.conj(big)
            d = np.min(np.abs(partner[:, None] - mu[None, :]), axis=1) / np.abs(partner)
            out["pairing"] = float(np.max(d))
        else:
            out["pairing"] = 0.0
    return out
