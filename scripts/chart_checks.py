"""Measurements of the stability chart in docs/validation/stability.md (prints markdown tables).

For chosen points of a stored chart (``nanoptera stability-chart ... --store FILE``): the
verdict and growth rates again with the chart's settings, in a larger box (``L_target`` 64:
another N and another box phase of the tail) and on a grid twice as fine (dx / 2), so that one
sees which verdicts hold.

Usage: python scripts/chart_checks.py FILE.h5 [nu,c nu,c ...]
"""
from __future__ import annotations

import dataclasses
import sys
import time

import numpy as np

from nanoptera.stability import stability, wave_on_sites
from nanoptera.sweeps import StabilityChart

#: default points: the noisy band of weak core modes, tail instabilities and the small-nu corner
POINTS = ((0.06, 1.2), (0.1, 1.0), (0.14, 0.85), (0.16, 0.9), (0.18, 0.7), (0.2, 0.7), (0.2, 1.0),
          (0.24, 1.0), (0.26, 1.0), (0.3, 1.0), (0.24, 1.5))


def one(nu, c, settings):
    wave, sites = wave_on_sites(nu, c, settings.sites, L_target=settings.L_target, dx=settings.dx)
    if sites is None:
        return "failed", float("nan"), float("nan"), 0
    r = stability(sites, wave, geometry=settings.geometry, options=settings.options())
    return r.verdict, r.ring.growth_rate, r.open.growth_rate, r.n_sites


def main(argv):
    chart = StabilityChart.from_store(argv[0])
    points = [tuple(float(x) for x in p.split(",")) for p in argv[1:]] or POINTS
    s = chart.settings
    variants = (("L_target 64", dataclasses.replace(s, L_target=64.0)), ("dx / 2", dataclasses.replace(s, dx=s.dx / 2)))
    print("| (nu, c) | chart: verdict (N), ring / open growth | " + " | ".join(f"{n}: verdict (N), ring / open"
                                                                      for n, _ in variants) + " |")
    print("|---|---|" + "---|" * len(variants))
    t0 = time.perf_counter()
    for nu, c in points:
        i, j = int(np.argmin(abs(chart.nu - nu))), int(np.argmin(abs(chart.c - c)))
        cells = [f"{chart.verdict[i, j] or chart.status[i, j]} ({chart.n_sites[i, j]}), "
                 f"{chart.ring_growth[i, j]:.4f} / {chart.open_growth[i, j]:.4f}"]
        for _, settings in variants:
            v, g_ring, g_open, n = one(chart.nu[i], chart.c[j], settings)
            cells.append(f"{v} ({n}), {g_ring:.4f} / {g_open:.4f}")
        print(f"| ({chart.nu[i]:g}, {chart.c[j]:g}) | " + " | ".join(cells) + " |", flush=True)
    print(f"\n{time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main(sys.argv[1:])
