"""The stability chart of traveling waves over (nu, c): which canonical-tail waves a chain keeps.

A sweep of the observable ``growth_rate`` (:mod:`nanoptera.sweeps.wave_stability`) over
a ``nu x c`` grid, read back as a :class:`StabilityChart`: per point the verdict (stable,
reentry, core_unstable, tail_unstable, or no verdict where the point failed), the growth
rate per time unit, the largest multiplier, the tail-to-core ratio, N and the message.

The anti-resonance curves are where the tail wavenumber k0 = sqrt(1 + 1/nu)/c (the real
root of the linear symbol of eqs. (35)-(36), ``nanoptera.waves.symbol.k0``) equals 2 pi n:
the wave has no tail there (a solitary wave of the locally resonant chain),

    c_n(nu) = sqrt(1 + 1/nu) / (2 pi n),    n = 1, 2, ...
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nanoptera._validation import check_int

from .grid import Grid
from .status import PointStatus
from .wave_stability import VERDICT_CODES, ChartSettings

__all__ = ["StabilityChart", "stability_chart", "antiresonance_c", "chart_grid"]


def antiresonance_c(nu, n: int = 1) -> np.ndarray:
    """The speed c_n(nu) = sqrt(1 + 1/nu)/(2 pi n) at which the tail wavenumber is 2 pi n.

    Parameters
    ----------
    nu : array_like
        Mass ratios > 0 (``inf`` is returned for nu = 0: the Hertz chain has no tail).
    n : int >= 1
        The anti-resonance's order.

    Returns
    -------
    ndarray
        c_n for each nu.

    Examples
    --------
    >>> round(float(antiresonance_c(0.05, 1)), 6)
    0.72934
    """
    n = check_int("n", n, 1, 10_000)
    nu = np.asarray(nu, dtype=float)
    with np.errstate(divide="ignore"):
        return np.sqrt(1.0 + 1.0 / nu) / (2.0 * math.pi * n)


def chart_grid(nu, c) -> Grid:
    """The ``nu x c`` grid of a chart (nu >= 0 outer, c > 0 inner)."""
    return Grid.waves(nu, c)


def _text(a) -> np.ndarray:
    """Stored byte strings as Python strings (object array of the same shape)."""
    a = np.asarray(a)
    out = np.empty(a.shape, dtype=object)
    for idx, v in np.ndenumerate(a):
        out[idx] = v.decode("utf-8", "replace") if isinstance(v, bytes) else str(v)
    return out


@dataclass(frozen=True)
class StabilityChart:
    """The verdicts and growth rates of the canonical-tail waves over a ``nu x c`` grid.

    Attributes
    ----------
    nu, c : ndarray
        The axes (arrays below are ``(len(nu), len(c))``).
    verdict : ndarray of str
        ``stable``, ``reentry``, ``core_unstable``, ``tail_unstable``; ``""`` where the point
        failed or is not done.
    growth_rate, max_multiplier, tail_over_core, ring_growth, open_growth : ndarray
        Per time unit (NaN where not computed); growth and max |mu| of ``settings.geometry``.
    n_sites : ndarray of int
        The ring's N (0 where not computed).
    status, message : ndarray of str
        The point's :class:`~nanoptera.sweeps.status.PointStatus` value and why.
    done : ndarray of bool
    settings : ChartSettings
    check_verdict, check_growth, check_n_sites : ndarray
        The verdict, growth and N in the check box (``settings.check_L_target``; ``""``,
        NaN, 0 where not checked).
    """

    nu: np.ndarray
    c: np.ndarray
    verdict: np.ndarray
    growth_rate: np.ndarray
    max_multiplier: np.ndarray
    tail_over_core: np.ndarray
    ring_growth: np.ndarray
    open_growth: np.ndarray
    n_sites: np.ndarray
    status: np.ndarray
    message: np.ndarray
    done: np.ndarray
    settings: ChartSettings
    check_verdict: np.ndarray = None
    check_growth: np.ndarray = None
    check_n_sites: np.ndarray = None

    @classmethod
    def from_arrays(cls, grid: Grid, values, status_codes, fields: dict, done, settings) -> "StabilityChart":
        """From the arrays of a sweep (value = growth rate, the fields of ``growth_rate``)."""
        if grid.names != ("nu", "c"):
            raise ValueError(f"a stability chart needs a (nu, c) grid; got ({', '.join(grid.names)})")
        done = np.asarray(done, dtype=bool)
        verdict = np.where(done, _text(fields["verdict"]), "")
        return cls(nu=np.asarray(grid.nu), c=np.asarray(grid.c), verdict=verdict.astype(object),
                   growth_rate=np.where(done, values, np.nan),
                   max_multiplier=np.asarray(fields["max_multiplier"], dtype=float),
                   tail_over_core=np.asarray(fields["tail_over_core"], dtype=float),
                   ring_growth=np.asarray(fields["ring_growth"], dtype=float),
                   open_growth=np.asarray(fields["open_growth"], dtype=float),
                   n_sites=np.asarray(fields["n_sites"], dtype=int), status=PointStatus.names(status_codes),
                   message=_text(fields["message"]), done=done, settings=settings,
                   check_verdict=np.where(done, _text(fields["check_verdict"]), "").astype(object),
                   check_growth=np.asarray(fields["check_growth"], dtype=float),
                   check_n_sites=np.asarray(fields["check_n_sites"], dtype=int))

    @classmethod
    def from_sweep(cls, res) -> "StabilityChart":
        """From a :class:`~nanoptera.sweeps.engine.SweepResult` of ``growth_rate``."""
        if res.observable != "growth_rate":
            raise ValueError(f"a stability chart needs observable 'growth_rate'; got {res.observable!r}")
        return cls.from_arrays(res.grid, res.values, res.point_status, res.fields, res.done, res.settings)

    @classmethod
    def from_store(cls, path) -> "StabilityChart":
        """From a sweep file of ``growth_rate`` (complete or not)."""
        from .store import load

        d = load(path)
        if d.observable != "growth_rate":
            raise ValueError(f"{path}: a stability chart needs observable 'growth_rate'; got {d.observable!r}")
        return cls.from_arrays(d.grid, d.value, d.status, d.fields, d.done, d.settings)

    @property
    def verdict_code(self) -> np.ndarray:
        """Index of each verdict in :data:`~nanoptera.sweeps.wave_stability.VERDICT_CODES` (-1: none)."""
        out = np.full(self.verdict.shape, -1, dtype=int)
        for k, name in enumerate(VERDICT_CODES):
            out[self.verdict == name] = k
        return out

    @property
    def failed(self) -> np.ndarray:
        """Points done whose wave or spectrum failed."""
        return self.done & PointStatus.failed(
            np.vectorize(lambda s: PointStatus(s).code, otypes=[int])(self.status))

    @property
    def box_dependent(self) -> np.ndarray:
        """Points whose verdict differs in the check box (False where not checked)."""
        checked = (self.check_verdict != "") & (self.verdict != "")
        return checked & (self.check_verdict != self.verdict)

    def counts(self) -> dict:
        """Points per verdict, plus ``failed``, ``not_done`` and (with a check box) ``box_dependent``."""
        out = {name: int((self.verdict == name).sum()) for name in VERDICT_CODES}
        out["failed"] = int(self.failed.sum())
        out["not_done"] = int((~self.done).sum())
        if (self.check_verdict != "").any():
            out["box_dependent"] = int(self.box_dependent.sum())
        return out

    def antiresonances(self, n_max: int = 6) -> list[dict]:
        """The anti-resonance curves c_n(nu) that cross the chart's c range, n <= ``n_max``.

        Returns
        -------
        list of dict
            ``n``, ``nu`` (a fine grid over the chart's nu range, nu > 0) and ``c`` (c_n there),
            for each n whose curve enters [min c, max c].
        """
        lo = max(float(self.nu[0]), 1e-4 * max(float(self.nu[-1]), 1e-4))
        nu = np.linspace(lo, float(self.nu[-1]), 400) if self.nu[-1] > lo else np.array([lo])
        out = []
        for n in range(1, n_max + 1):
            c = antiresonance_c(nu, n)
            if np.any((c >= self.c[0]) & (c <= self.c[-1])):
                out.append({"n": n, "nu": nu, "c": c})
        return out

    def summary(self) -> dict:
        """JSON-ready: the axes, per-point arrays (nu outer, c inner) and the counts."""
        return {"nu": self.nu, "c": self.c, "verdict": self.verdict.tolist(), "growth_rate": self.growth_rate,
                "max_multiplier": self.max_multiplier, "tail_over_core": self.tail_over_core,
                "ring_growth": self.ring_growth, "open_growth": self.open_growth, "n_sites": self.n_sites,
                "point_status": self.status.tolist(), "message": self.message.tolist(),
                "check_verdict": self.check_verdict.tolist(), "check_growth": self.check_growth,
                "check_n_sites": self.check_n_sites,
                "counts": self.counts(), "settings": self.settings.as_attrs(),
                "antiresonances": [{"n": a["n"], "c_at_nu_max": float(a["c"][-1])} for a in self.antiresonances()]}

    def report(self) -> str:
        """The chart as text: counts, then one letter per point (nu down, c across; ``*`` after a
        letter: the verdict differs in the check box)."""
        letter = {"stable": "S", "reentry": "r", "core_unstable": "C", "tail_unstable": "T", "": "."}
        counts = self.counts()
        lines = [f"stability chart over {self.nu.size} x {self.c.size} (nu, c) points: "
                 + ", ".join(f"{k} {v}" for k, v in counts.items()),
                 "  S stable, r reentry, C core_unstable, T tail_unstable, x failed, . not done"
                 + (", * another verdict in the check box" if "box_dependent" in counts else ""),
                 "  nu \\ c  " + " ".join(f"{c:5.3g}" for c in self.c)]
        for i, nu in enumerate(self.nu):
            cells = (("x" if self.failed[i, j] else letter.get(self.verdict[i, j], "?"))
                     + ("*" if self.box_dependent[i, j] else "") for j in range(self.c.size))
            lines.append(f"  {nu:7.4g}  " + " ".join(f"{x:>5s}" for x in cells))
        return "\n".join(lines)


def stability_chart(nu, c, *, settings: ChartSettings | None = None, store=None, resume: bool = False,
                    client=None, scheduler=None, n_workers=None, chunk_size=None, progress=None,
                    on_start=None) -> tuple[StabilityChart, object]:
    """Compute the stability chart of the canonical-tail waves on the grid ``nu x c``.

    Parameters
    ----------
    nu, c : array_like
        Strictly increasing mass ratios (>= 0) and speeds (> 0).
    settings : ChartSettings, optional
        Box, grid spacing, geometry and integrator of every point.
    store, resume, client, scheduler, n_workers, chunk_size, progress, on_start
        As in :func:`~nanoptera.sweeps.engine.run_sweep`.

    Returns
    -------
    (StabilityChart, SweepResult)

    Examples
    --------
    >>> small = ChartSettings(sites=24, dx=0.05, tail=False)      # a quick look: a small ring
    >>> chart, res = stability_chart([0.05], [0.8, 1.5], settings=small, scheduler="serial")
    >>> chart.verdict.tolist()
    [['reentry', 'core_unstable']]
    """
    from .engine import run_sweep

    res = run_sweep(chart_grid(nu, c), "growth_rate", settings or ChartSettings(), store=store, resume=resume,
                    client=client, scheduler=scheduler, n_workers=n_workers, chunk_size=chunk_size,
                    progress=progress, on_start=on_start)
    return StabilityChart.from_sweep(res), res
