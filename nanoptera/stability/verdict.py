"""Which traveling waves a chain keeps: ring and open-chain multipliers, the tail alone, a verdict.

Verdicts:

* ``stable``: no ring multiplier grows faster than ``growth_tol`` per time unit outside the
  neutral disk (:class:`.floquet.FloquetOptions`). On a ring
  whose leading multipliers Krylov did not converge (a long ring's re-entry band,
  :mod:`.krylov`): neither a core mode of the open chain nor the tail alone grows.
* ``tail_unstable``: the periodic tail alone is unstable (:func:`.tail.tail_spectrum` grows
  faster than ``growth_tol``), at least as fast as any core mode; a core mode is named in
  the message.
* ``core_unstable``: the open (cut) chain grows, its leading mode has at least
  ``core_fraction`` of its norm on the core (|xi| <= 5), and the tail alone grows slower:
  the core itself is unstable (real or oscillatory; the message gives the multiplier).
* ``reentry``: ring-only growth that neither a core mode nor the tail explains. In the
  uncompressed far field ("sonic vacuum") perturbations drift freely behind the core and
  come back round the ring; the plain Hertz wave (nu = 0) has N log|mu| ~ log(0.58 N) on
  the ring, and every |mu| <= 1 + 2e-6 open. An open-chain growth whose mode is not on the
  core belongs to the chain's ends (the cut through a tail) and is only mentioned.
"""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from .._validation import check_choice, check_real
from .floquet import FloquetOptions, Spectrum, floquet
from .monodromy import GEOMETRIES
from .sites import WaveOnSites
from .tail import TailSpectrum, tail_spectrum

__all__ = ["StabilityOptions", "StabilityResult", "stability", "VERDICTS", "REENTRY_CONSTANT"]

VERDICTS = ("stable", "reentry", "core_unstable", "tail_unstable")
#: the ring re-entry law of the nu = 0 Hertz wave, N log|mu| ~ log(REENTRY_CONSTANT N)
REENTRY_CONSTANT = 0.58


@dataclasses.dataclass(frozen=True)
class StabilityOptions:
    """Thresholds of the verdict (frozen, validated).

    Parameters
    ----------
    floquet : FloquetOptions
    growth_tol : float >= 0
        Growth per time unit (c log|mu|) that counts as unstable (default 5e-3).
    core_fraction : float in (0, 1]
        Share of the open chain's leading mode on the core for ``core_unstable``.
    tail : bool
        Compute the tail's Floquet-Bloch spectrum when the verdict needs it.
    """

    floquet: FloquetOptions = FloquetOptions()
    growth_tol: float = 5e-3
    core_fraction: float = 0.5
    tail: bool = True

    def __post_init__(self):
        if not isinstance(self.floquet, FloquetOptions):
            raise ValueError(f"floquet must be a FloquetOptions; got {self.floquet!r}")
        check_real("growth_tol", self.growth_tol, 0.0, 1.0)
        check_real("core_fraction", self.core_fraction, 0.0, 1.0, lo_open=True)


@dataclasses.dataclass(frozen=True)
class StabilityResult:
    """Stability of one traveling wave.

    Attributes
    ----------
    verdict : {"stable", "reentry", "core_unstable", "tail_unstable"} or ""
        Empty when the status is not ``ok``.
    status, message : str
        ``ok``, ``wave_failed`` (the wave did not converge: nothing computed).
    nu, c, n_sites : float, float, int
    geometry : {"ring", "open"}
        The spectrum that :attr:`multipliers`, :attr:`max_multiplier`, :attr:`growth_rate` report.
    ring, open : Spectrum or None
    tail : TailSpectrum or None
    multipliers : ndarray (complex)
    max_multiplier, growth_rate : float
        Of the reported geometry (growth outside the neutral disk, per time unit).
    tail_over_core : float
        The wave's tail amplitude over its core amplitude (0 for a solitary wave).
    reentry_law : float
        N log|mu_ring| / log(0.58 N): 1 for the sonic-vacuum re-entry of the nu = 0 wave.
    wall_s : float
    """

    verdict: str
    status: str
    message: str
    nu: float
    c: float
    n_sites: int
    geometry: str
    ring: Spectrum | None
    open: Spectrum | None
    tail: TailSpectrum | None
    multipliers: np.ndarray
    max_multiplier: float
    growth_rate: float
    tail_over_core: float
    reentry_law: float
    wall_s: float

    @property
    def stable(self) -> bool:
        return self.verdict == "stable"

    def summary(self) -> dict:
        """JSON-ready facts (multipliers as [re, im] pairs, the leading 40)."""
        mu = self.multipliers[:40]
        out = {"verdict": self.verdict, "status": self.status, "message": self.message, "nu": self.nu,
               "c": self.c, "n_sites": self.n_sites, "geometry": self.geometry,
               "max_multiplier": self.max_multiplier, "growth_rate": self.growth_rate,
               "tail_over_core": self.tail_over_core, "reentry_law": self.reentry_law,
               "multipliers": [[float(z.real), float(z.imag)] for z in mu], "wall_s": self.wall_s}
        for name in ("ring", "open", "tail"):
            part = getattr(self, name)
            out[name] = part.summary() if part is not None else None
        return out


def stability(sites: WaveOnSites, wave=None, *, geometry: str = "ring",
              options: StabilityOptions | None = None) -> StabilityResult:
    """Floquet stability of a traveling wave with a verdict.

    Parameters
    ----------
    sites : WaveOnSites
        The wave on its ring (:func:`nanoptera.stability.wave_on_sites`).
    wave : nanoptera.waves.Wave, optional
        The solved wave (needed for the tail's spectrum; without it no ``tail_unstable``).
    geometry : {"ring", "open"}
        Which spectrum the result reports as ``multipliers``.
    options : StabilityOptions

    Returns
    -------
    StabilityResult

    Examples
    --------
    >>> from nanoptera.stability import stability_of
    >>> r = stability_of(0.0, 1.0, sites=20)
    >>> r.verdict, round(r.max_multiplier, 3)
    ('reentry', 1.131)
    """
    geometry = check_choice("geometry", geometry, GEOMETRIES)
    opts = options if options is not None else StabilityOptions()
    t0 = time.perf_counter()
    ring = floquet(sites, "ring", opts.floquet)
    op = floquet(sites, "open", opts.floquet)
    resolved = ring.status == "ok"  # a long ring's re-entry band is beyond Krylov (.krylov)
    tail = None
    if (ring.growth_rate > opts.growth_tol or not resolved) and opts.tail and wave is not None \
            and sites.tail_amplitude > 0:
        tail = tail_spectrum(wave, opts.floquet)
    verdict, why = _verdict(ring, op, tail, opts, resolved)
    spec = ring if geometry == "ring" else op
    N = sites.n_sites
    law = N * math.log(max(ring.max_multiplier, 1e-300)) / math.log(REENTRY_CONSTANT * N)
    toc = sites.tail_amplitude / sites.amplitude if sites.amplitude > 0 else math.nan
    return StabilityResult(verdict=verdict, status="ok", message=f"{verdict}: {why}", nu=sites.nu, c=sites.c,
                           n_sites=N, geometry=geometry, ring=ring, open=op, tail=tail,
                           multipliers=spec.multipliers, max_multiplier=spec.max_multiplier,
                           growth_rate=spec.growth_rate, tail_over_core=toc, reentry_law=law,
                           wall_s=time.perf_counter() - t0)


def _verdict(ring: Spectrum, op: Spectrum, tail: TailSpectrum | None, opts: StabilityOptions,
             resolved: bool = True) -> tuple[str, str]:
    tol = opts.growth_tol
    if resolved and ring.growth_rate <= tol:
        return "stable", f"ring growth {ring.growth_rate:.3e} <= {tol:g} per time unit"
    core = op.growth_rate > tol and op.leading_core_fraction >= opts.core_fraction
    g_tail = tail.growth_rate if tail is not None and tail.status == "ok" else -math.inf
    kind = "real" if abs(op.leading.imag) <= 1e-9 * abs(op.leading) else "oscillatory"
    core_text = (f"open chain grows at {op.growth_rate:.3e} ({kind}, mu = {op.leading:.6f}, mode "
                 f"{op.leading_core_fraction:.0%} on the core)")
    if g_tail > tol and (not core or g_tail >= op.growth_rate):
        also = f"; also a core mode: {core_text}" if core else ""
        return "tail_unstable", (f"the periodic tail alone grows at {g_tail:.3e} (ring {ring.growth_rate:.3e}, "
                                 f"leading mu = {ring.leading:.6f}){also}")
    if core:
        return "core_unstable", core_text
    if not resolved:
        return "stable", (f"open chain growth {op.growth_rate:.3e} (core modes and the tail alone stable); the "
                          f"ring's leading multipliers did not converge ({ring.status}: {ring.message})")
    loose = (f"; the open chain's growth {op.growth_rate:.3e} is not on the core "
             f"({op.leading_core_fraction:.0%}), an effect of its ends") if op.growth_rate > tol else ""
    return "reentry", (f"ring-only growth {ring.growth_rate:.3e} (leading mu = {ring.leading:.6f}) that neither "
                       f"the core nor the tail alone has: re-entry through the far field{loose}")


def failed(wave, geometry: str = "ring") -> StabilityResult:
    """The result for a wave that did not converge (nothing computed)."""
    return StabilityResult(verdict="", status="wave_failed",
                           message=f"the wave did not converge ({wave.status}): {wave.message}", nu=wave.nu,
                           c=wave.c, n_sites=int(round(wave.L)), geometry=geometry, ring=None, open=None, tail=None,
                           multipliers=np.empty(0, complex), max_multiplier=math.nan, growth_rate=math.nan,
                           tail_over_core=math.nan, reentry_law=math.nan, wall_s=0.0)
