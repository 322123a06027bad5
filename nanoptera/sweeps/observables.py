"""Named observables of a sweep: one computation per point -> one number (and its companions).

An :class:`Observable` names what a sweep computes at each point of its grid: a
module-level function ``f(a, b, settings) -> PointResult`` of the grid's two
parameters, the grid's :class:`~nanoptera.sweeps.grid.Axis` pair, the settings type
shared by every point (a frozen dataclass with ``as_attrs``/``from_attrs``), and the
per-point fields it returns beside its value (:class:`Field`, stored as datasets of
their own). The engine and the store know nothing else of the problem.

The impact observables below sweep the ``(eps, nu)`` plane with :class:`RunSettings`:
each is a module-level function ``f(eps, nu, settings) -> PointResult``
that builds the chain of eq. (30) (``settings.n_beads`` beads, the first
``settings.n_plain`` without resonators), starts it with the impulse of eq. (31)
(``X_1'(0) = V0``), asks the lattice engine to record only what the observable
needs, and stops the run by an event as soon as that number is settled.

Registered observables
----------------------
``v_last_max``
    V_N: the maximal velocity of the last bead after it has detached (Sec. IV C,
    Fig. 5); the run stops by ``LastBeadSettled``. Not normalized here (the
    attenuation map normalizes by the maximum over its grid).
``region2_length``
    The number of resonator contacts over which the primary pulse stays
    single-humped (Region 2 of Figs. 3, 4).
``decay_rate``
    The decay rate ``-d ln(A_k)/dk`` of the primary strain amplitude per contact,
    fitted over Region 2 (the quantity predicted by the map of eq. 18).

The stability chart of traveling waves over ``(nu, c)`` registers its observable
in :mod:`nanoptera.sweeps.wave_stability`.

Observables are looked up by name in :data:`OBSERVABLES`; a sweep ships the
:class:`Observable` object itself to its workers, so an observable registered
with :func:`register_observable` in a module that the workers can import (or
pickle by value) runs on any cluster.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

import numpy as np

from nanoptera._validation import check_choice, check_int, check_real, check_tolerance
from nanoptera.lattice import METHOD_NAMES

from .grid import IMPACT_AXES
from .status import PointStatus

__all__ = [
    "RunSettings", "PointResult", "Field", "Observable", "OBSERVABLES",
    "register_observable", "get_observable",
]


@dataclass(frozen=True)
class RunSettings:
    """How each run of a sweep is set up and integrated (validated, immutable).

    Parameters
    ----------
    n_beads : int
        N, the number of outer beads (eq. 30: 125).
    n_plain : int
        Beads 1..n_plain carry no resonator (eq. 30: 40, the interface is bead 41).
    v0 : float
        Impulse ``X_1'(0)`` of eq. (31); with ``v0 = 1`` the swept ``eps`` is eps~ of eq. (32).
    method : str
        Lattice integrator, one of :data:`nanoptera.lattice.METHOD_NAMES`.
    rtol, atol : float
        Tolerances of the adaptive method (ignored by fixed-step methods).
    dt : float or None
        Step of the fixed-step methods.
    t_max : float
        Safety horizon: a run that has not settled by then is reported as ``"not_settled"``.
    """

    n_beads: int = 125
    n_plain: int = 40
    v0: float = 1.0
    method: str = "dop853"
    rtol: float = 1e-8
    atol: float = 1e-10
    dt: float | None = None
    t_max: float = 5000.0

    def __post_init__(self):
        check_int("n_beads", self.n_beads, 2, 1_000_000)
        check_int("n_plain", self.n_plain, 0, self.n_beads - 1)
        check_real("v0", self.v0, 0.0, math.inf, lo_open=True, hi_open=True)
        check_choice("method", self.method, METHOD_NAMES)
        check_tolerance("rtol", self.rtol)
        check_tolerance("atol", self.atol)
        if self.dt is not None:
            check_real("dt", self.dt, 0.0, math.inf, lo_open=True, hi_open=True)
        check_real("t_max", self.t_max, 0.0, math.inf, lo_open=True, hi_open=True)

    def as_attrs(self) -> dict:
        """Plain values for HDF5 attributes / JSON (``dt`` None -> NaN)."""
        return {
            "n_beads": int(self.n_beads), "n_plain": int(self.n_plain), "v0": float(self.v0),
            "method": str(self.method), "rtol": float(self.rtol), "atol": float(self.atol),
            "dt": float("nan") if self.dt is None else float(self.dt), "t_max": float(self.t_max),
        }

    @classmethod
    def from_attrs(cls, attrs) -> "RunSettings":
        dt = float(attrs["dt"])
        return cls(n_beads=int(attrs["n_beads"]), n_plain=int(attrs["n_plain"]), v0=float(attrs["v0"]),
                   method=str(attrs["method"]), rtol=float(attrs["rtol"]), atol=float(attrs["atol"]),
                   dt=None if math.isnan(dt) else dt, t_max=float(attrs["t_max"]))


@dataclass(frozen=True)
class PointResult:
    """One point of a sweep.

    ``status`` is a :class:`~nanoptera.sweeps.status.PointStatus` (``"settled"``,
    ``"undefined"``, ``"not_settled"``, or the integrator's failure; ``"computed"`` or
    ``"wave_failed"`` for a wave's stability); ``value`` is NaN when the observable could
    not be computed. ``fields`` holds the observable's other per-point values by the
    names of its :attr:`Observable.fields` (a missing one is stored as its fill value).
    """

    value: float
    status: PointStatus
    n_rhs: int = 0
    wall_s: float = 0.0
    fields: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Field:
    """A per-point value an observable returns beside its main one (an HDF5 dataset of its own).

    Parameters
    ----------
    name : str
        Dataset name (a Python identifier, not one of the store's own fields).
    dtype : str
        NumPy dtype; fixed-length byte strings (``"S16"``) for text, so that storing a
        point rewrites raw data only (text longer than the width is cut).
    fill
        The value of a point not computed (or not returned).
    long_name, units : str
        The dataset's attributes (``units="1"``: dimensionless model units).
    """

    name: str
    dtype: str
    fill: Any
    long_name: str
    units: str = "1"

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ValueError(f"field name must be a Python identifier; got {self.name!r}")
        np.dtype(self.dtype)

    def empty(self, shape) -> np.ndarray:
        """An array of ``shape`` filled with :attr:`fill`."""
        return np.full(shape, self.fill, dtype=np.dtype(self.dtype))

    def coerce(self, value):
        """``value`` as stored (text encoded as UTF-8 and cut to the width)."""
        dt = np.dtype(self.dtype)
        if dt.kind == "S":
            raw = value.encode("utf-8", "replace") if isinstance(value, str) else bytes(value)
            return raw[:dt.itemsize]
        return value


@dataclass(frozen=True)
class Observable:
    """A named function of a grid point's two parameters returning one float (and companions).

    Parameters
    ----------
    name : str
        Registry key, used as the HDF5 dataset attribute and CLI ``--observable``.
    func : callable
        ``func(a, b, settings) -> PointResult`` of the grid's outer and inner parameters;
        module level (picklable).
    description : str
        One line for ``--help`` and the HDF5 file.
    warmup : callable, optional
        ``warmup(settings)``: compile/load the kernels once per worker process, so that
        compilation is not charged to the first point (default: none).
    axes : (Axis, Axis)
        The plane it is defined on (default the impact problem's ``(eps, nu)``).
    settings_type : type
        The frozen settings dataclass shared by all points (``as_attrs()``, ``from_attrs``);
        default :class:`RunSettings`.
    fields : tuple of Field
        Per-point values returned beside ``value`` (in :attr:`PointResult.fields`).
    """

    name: str
    func: Callable[[float, float, Any], PointResult]
    description: str = ""
    warmup: Callable[[Any], None] | None = None
    axes: tuple = IMPACT_AXES
    settings_type: type = RunSettings
    fields: tuple = ()

    def __call__(self, a: float, b: float, settings) -> PointResult:
        return self.func(float(a), float(b), settings)

    def warm(self, settings: RunSettings) -> None:
        if self.warmup is not None:
            self.warmup(settings)


OBSERVABLES: dict[str, Observable] = {}


def register_observable(obs: Observable) -> Observable:
    """Add ``obs`` to :data:`OBSERVABLES` (a name may be registered once)."""
    if obs.name in OBSERVABLES and OBSERVABLES[obs.name] is not obs:
        raise ValueError(f"observable {obs.name!r} is already registered")
    OBSERVABLES[obs.name] = obs
    return obs


def get_observable(name) -> Observable:
    """The registered observable called ``name`` (an :class:`Observable` passes through)."""
    if isinstance(name, Observable):
        return name
    check_choice("observable", name, OBSERVABLES)
    return OBSERVABLES[name]


# --------------------------------------------------------------------------- lattice
def _chain_and_impulse(eps: float, nu: float, s: RunSettings):
    from nanoptera.lattice import Chain, InitialState

    chain = Chain(n_beads=s.n_beads, n_plain=s.n_plain, eps=eps, nu=nu)
    return chain, InitialState.impulse(chain, s.v0)


def _integrator_kwargs(s: RunSettings) -> dict:
    kw = {"method": s.method}
    if s.method == "dop853":
        kw.update(rtol=s.rtol, atol=s.atol)
    elif s.dt is not None:
        kw["dt"] = s.dt
    return kw


def _v_last_max(eps: float, nu: float, s: RunSettings) -> PointResult:
    from nanoptera.lattice import LastBeadMaxVelocity, LastBeadSettled, simulate

    chain, initial = _chain_and_impulse(eps, nu, s)
    t0 = time.perf_counter()
    res = simulate(chain, s.t_max, initial=initial, record=(LastBeadMaxVelocity(),),
                   stop=LastBeadSettled(), **_integrator_kwargs(s))
    wall = time.perf_counter() - t0
    value = float(np.asarray(res.records["v_last_max"]).reshape(-1)[0]) if res.success else math.nan
    return PointResult(value=value, status=PointStatus.of_run(res.status), n_rhs=int(res.n_rhs), wall_s=wall)


def _warm_lattice(s: RunSettings) -> None:
    """One short run per method so that numba has compiled/loaded every kernel used."""
    from nanoptera.lattice import LastBeadMaxVelocity, LastBeadSettled, simulate

    chain, initial = _chain_and_impulse(0.05, 0.5, RunSettings(n_beads=8, n_plain=4, v0=s.v0,
                                                                method=s.method, rtol=s.rtol,
                                                                atol=s.atol, dt=s.dt))
    simulate(chain, 1.0, initial=initial, record=(LastBeadMaxVelocity(),), stop=LastBeadSettled(),
             **_integrator_kwargs(s))


V_LAST_MAX = register_observable(Observable(
    name="v_last_max",
    func=_v_last_max,
    description="V_N: maximal velocity of the last bead after detachment (Fig. 5), not normalized",
    warmup=_warm_lattice,
))


def _primary_peaks(eps: float, nu: float, s: RunSettings, max_peaks: int = 4):
    from nanoptera.lattice import LastBeadSettled, PrimaryPeaks, simulate

    chain, initial = _chain_and_impulse(eps, nu, s)
    t0 = time.perf_counter()
    res = simulate(chain, s.t_max, initial=initial, record=(PrimaryPeaks(max_peaks=max_peaks),),
                   stop=LastBeadSettled(), **_integrator_kwargs(s))
    return res, time.perf_counter() - t0


def _region2(res, n_plain: int) -> np.ndarray:
    """Region 2 contacts (0-based) by ``nanoptera.lattice.diagnostics.region2_end``:
    from the first contact between two resonator beads up to (excluding) the first
    contact where the secondary hump exceeds the primary one (or the chain's end)."""
    from nanoptera.lattice.diagnostics import region2_end

    end = region2_end(res, n_plain)
    n_contacts = np.asarray(res.records["primary_amplitude"]).size
    return np.arange(n_plain, n_contacts if end < 0 else end)


def _region2_length(eps: float, nu: float, s: RunSettings) -> PointResult:
    res, wall = _primary_peaks(eps, nu, s)
    if not res.success:
        return PointResult(math.nan, PointStatus.of_run(res.status), int(res.n_rhs), wall)
    c = _region2(res, s.n_plain)
    return PointResult(float(c.size), PointStatus.of_run(res.status), int(res.n_rhs), wall)


def _decay_rate(eps: float, nu: float, s: RunSettings) -> PointResult:
    res, wall = _primary_peaks(eps, nu, s)
    if not res.success:
        return PointResult(math.nan, PointStatus.of_run(res.status), int(res.n_rhs), wall)
    from nanoptera.lattice.diagnostics import primary_pulse

    c = _region2(res, s.n_plain)
    amp = primary_pulse(res)[0][c]
    status = PointStatus.of_run(res.status)
    if c.size < 3 or not np.all(amp > 0):  # no rate over fewer than 3 contacts
        undefined = PointStatus.UNDEFINED if status.success else status
        return PointResult(math.nan, undefined, int(res.n_rhs), wall)
    slope = np.polyfit(c.astype(float), np.log(amp), 1)[0]
    return PointResult(float(-slope), status, int(res.n_rhs), wall)


REGION2_LENGTH = register_observable(Observable(
    name="region2_length",
    func=_region2_length,
    description="number of resonator contacts over which the primary pulse stays the largest hump (Region 2)",
    warmup=_warm_lattice,
))

DECAY_RATE = register_observable(Observable(
    name="decay_rate",
    func=_decay_rate,
    description="-d ln(primary strain amplitude)/d(contact) fitted over Region 2 (cf. eq. 18)",
    warmup=_warm_lattice,
))
