"""The sweep observable ``growth_rate``: the Floquet verdict of the wave of each (nu, c).

At each point of a ``nu x c`` grid (:data:`~nanoptera.sweeps.grid.WAVE_AXES`) the
canonical-tail traveling wave of eqs. (35)-(36) is solved in a box of N sites
(:func:`nanoptera.stability.wave_on_sites`: N near ``L_target`` holding m + 1/2 tail
wavelengths, the minimal tail) and its Floquet multipliers on the ring and the open chain
(and, where the ring grows, of the periodic tail alone) give a verdict
(:func:`nanoptera.stability.stability`). The point's value is the growth rate per time
unit of the reported geometry; the verdict, the largest multiplier, the tail-to-core ratio,
the ring's N and the message are stored beside it (:data:`FIELDS`).

A wave that does not converge is a failed point (``wave_failed``) with the solver's
message; a spectrum that cannot be computed is ``spectrum_failed``. Neither stops the sweep.
"""
from __future__ import annotations

import dataclasses
import math

from nanoptera._validation import check_choice, check_int, check_real

from .grid import WAVE_AXES
from .observables import Field, Observable, PointResult, register_observable
from .status import PointStatus

__all__ = ["ChartSettings", "FIELDS", "VERDICT_CODES", "WAVE_STABILITY"]

#: the verdicts in a fixed order (their index is the colour of the chart; -1: no verdict)
VERDICT_CODES = ("stable", "reentry", "core_unstable", "tail_unstable")
#: longest message kept per point (bytes of UTF-8)
MESSAGE_WIDTH = 240

#: the per-point values stored beside the growth rate
FIELDS = (
    Field("verdict", "S16", b"", "stable, reentry, core_unstable or tail_unstable (empty: no verdict)"),
    Field("max_multiplier", "f8", math.nan, "max |mu| of the reported geometry"),
    Field("tail_over_core", "f8", math.nan, "tail amplitude over core amplitude of the wave"),
    Field("ring_growth", "f8", math.nan, "growth per time unit on the ring (outside the neutral disk)"),
    Field("open_growth", "f8", math.nan, "growth per time unit on the open chain (outside the neutral disk)"),
    Field("n_sites", "i4", 0, "N, the sites of the ring (the wave's box)"),
    Field("message", f"S{MESSAGE_WIDTH}", b"", "why the verdict (or why the point failed)"),
    Field("check_verdict", "S16", b"", "the verdict in the check box (check_L_target; empty: not checked)"),
    Field("check_growth", "f8", math.nan, "growth per time unit in the check box"),
    Field("check_n_sites", "i4", 0, "N of the check box (0: not checked)"),
)


@dataclasses.dataclass(frozen=True)
class ChartSettings:
    """How the wave of each point is solved and analysed (frozen, validated).

    Parameters
    ----------
    sites : int or None
        Ring of N sites for every point (>= 8); default None: N chosen per point by its
        tail near ``L_target``.
    L_target : float
        Box aimed at when N is chosen (default 48: N in 40-56).
    dx : float
        Grid spacing of the wave solve.
    geometry : {"ring", "open"}
        The spectrum reported as the growth rate and max multiplier (the verdict uses both).
    method : {"rk8", "rk4"}
        Integrator of the monodromy.
    growth_tol : float
        Growth per time unit that counts as unstable.
    tail : bool
        Compute the periodic tail's own spectrum where the ring grows (needed for
        ``tail_unstable``).
    check_L_target : float or None
        Solve and analyse each wave again in a box near this many sites (N chosen by its
        tail), stored as ``check_verdict``, ``check_growth``, ``check_n_sites``: whether the
        verdict holds in another N (the cost of a point about doubles). Default None: no check.
    """

    sites: int | None = None
    L_target: float = 48.0
    dx: float = 0.025
    geometry: str = "ring"
    method: str = "rk8"
    growth_tol: float = 5e-3
    tail: bool = True
    check_L_target: float | None = None

    def __post_init__(self):
        if self.sites is not None:
            check_int("sites", self.sites, 8, 2000)
        check_real("L_target", self.L_target, 8.0, 2000.0)
        check_real("dx", self.dx, 0.0, 0.5, lo_open=True)
        check_choice("geometry", self.geometry, ("ring", "open"))
        check_choice("method", self.method, ("rk8", "rk4"))
        check_real("growth_tol", self.growth_tol, 0.0, 1.0)
        if not isinstance(self.tail, bool):
            raise ValueError(f"tail must be True or False; got {self.tail!r}")
        if self.check_L_target is not None:
            check_real("check_L_target", self.check_L_target, 8.0, 2000.0)

    def options(self):
        """The :class:`nanoptera.stability.StabilityOptions` these settings describe."""
        from nanoptera.stability import FloquetOptions, StabilityOptions

        return StabilityOptions(floquet=FloquetOptions(method=self.method), growth_tol=self.growth_tol,
                                tail=self.tail)

    def as_attrs(self) -> dict:
        """Plain values for HDF5 attributes / JSON (``sites``, ``check_L_target`` None -> 0)."""
        return {"sites": int(self.sites or 0), "L_target": float(self.L_target), "dx": float(self.dx),
                "geometry": str(self.geometry), "method": str(self.method),
                "growth_tol": float(self.growth_tol), "tail": int(self.tail),
                "check_L_target": float(self.check_L_target or 0.0)}

    @classmethod
    def from_attrs(cls, attrs) -> "ChartSettings":
        sites = int(attrs["sites"])
        return cls(sites=sites or None, L_target=float(attrs["L_target"]), dx=float(attrs["dx"]),
                   geometry=str(attrs["geometry"]), method=str(attrs["method"]),
                   growth_tol=float(attrs["growth_tol"]), tail=bool(int(attrs["tail"])),
                   check_L_target=float(attrs.get("check_L_target", 0.0)) or None)


def point_of(result) -> PointResult:
    """The sweep point of a :class:`nanoptera.stability.StabilityResult`."""
    fields = {"max_multiplier": result.max_multiplier, "tail_over_core": result.tail_over_core,
              "n_sites": result.n_sites, "message": result.message, "verdict": result.verdict}
    if result.status != "ok":
        return PointResult(math.nan, PointStatus.WAVE_FAILED, 0, result.wall_s, fields)
    fields.update(ring_growth=result.ring.growth_rate, open_growth=result.open.growth_rate)
    return PointResult(float(result.growth_rate), PointStatus.COMPUTED, 0, result.wall_s, fields)


def _wave_stability(nu: float, c: float, s: ChartSettings) -> PointResult:
    point = _analyse(nu, c, s.sites, s.L_target, s)
    if s.check_L_target is None or point.status != PointStatus.COMPUTED:
        return point
    check = _analyse(nu, c, None, s.check_L_target, s)
    fields = dict(point.fields, check_n_sites=check.fields.get("n_sites", 0), check_growth=check.value,
                  check_verdict=check.fields.get("verdict", ""))
    return dataclasses.replace(point, fields=fields, wall_s=point.wall_s + check.wall_s)


def _analyse(nu: float, c: float, n_sites, L_target: float, s: ChartSettings) -> PointResult:
    """The point of the wave of (nu, c) in a box of ``n_sites`` (None: chosen near ``L_target``)."""
    from nanoptera.stability import failed, stability, wave_on_sites

    wave, sites = wave_on_sites(nu, c, n_sites, L_target=L_target, dx=s.dx)
    if sites is None:
        return point_of(failed(wave, s.geometry))
    try:
        return point_of(stability(sites, wave, geometry=s.geometry, options=s.options()))
    except (ArithmeticError, ValueError, RuntimeError) as exc:  # LinAlgError is a ValueError
        return PointResult(math.nan, PointStatus.SPECTRUM_FAILED, 0, 0.0,
                           {"n_sites": sites.n_sites, "tail_over_core": sites.tail_amplitude / sites.amplitude,
                            "message": f"the spectrum failed: {type(exc).__name__}: {exc}"})


def _warm(s: ChartSettings) -> None:
    """One small wave and spectrum, so that numba has compiled/loaded the kernels of the method."""
    from nanoptera.stability import stability, wave_on_sites

    wave, sites = wave_on_sites(0.1, 1.0, 16, dx=0.05)
    if sites is not None:
        stability(sites, wave, options=dataclasses.replace(s, tail=False).options())


WAVE_STABILITY = register_observable(Observable(
    name="growth_rate",
    func=_wave_stability,
    description="growth per time unit of the canonical-tail traveling wave's Floquet multipliers, with a verdict",
    warmup=_warm,
    axes=WAVE_AXES,
    settings_type=ChartSettings,
    fields=FIELDS,
))
