"""Benchmark of the stability chart -> docs/benchmarks/chart.md.

Measures (on whatever machine runs it; the load average is recorded because the
development machine is shared):

1. the cost of one point by the ring's size: the wave solve and the spectra (ring, open
   chain and, where the ring grows, the periodic tail alone), in-process, one thread;
2. a 10 x 8 chart (nu 0.02..0.3, c 0.8..1.6, the defaults) through the embedded
   LocalCluster: wall time, cost per point on its worker (wall and CPU), and what the
   cluster's start and the kernels' warm-up add;
3. with ``--store FILE``: the cost of a chart computed before, read from its file (per-point
   wall and CPU seconds, and the span of the times at which its points were stored).

Usage: OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 NUMBA_NUM_THREADS=1 \
       python benchmarks/bench_chart.py [--no-chart] [--store FILE.h5] [--out docs/benchmarks/chart.md]
"""
from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _report import write_sections  # noqa: E402

#: points of the per-point table: a small tail, a core mode, a large unstable tail
POINTS = ((0.05, 1.0), (0.2, 0.8), (0.25, 1.4))


def loadavg() -> str:
    try:
        return "%.2f / %.2f / %.2f" % os.getloadavg()
    except OSError:
        return "n/a"


def per_point_table() -> list[str]:
    from nanoptera.stability import stability, wave_on_sites
    from nanoptera.sweeps import ChartSettings

    wave_on_sites(0.1, 1.0, 16, dx=0.05)  # compile/load the kernels outside the timings
    lines = [f"## One point by the ring's size (in-process, one thread; load average {loadavg()})", "",
             "| L_target | (nu, c) | N | wave solve (s) | spectra (s) | verdict | growth |",
             "|---|---|---|---|---|---|---|"]
    for target in (40, 48, 64):
        opts = ChartSettings(L_target=target).options()
        for nu, c in POINTS:
            t0 = time.perf_counter()
            wave, sites = wave_on_sites(nu, c, L_target=target)
            t1 = time.perf_counter()
            if sites is None:
                lines.append(f"| {target} | ({nu}, {c}) | - | {t1 - t0:.2f} | - | wave failed | - |")
                continue
            r = stability(sites, wave, options=opts)
            t2 = time.perf_counter()
            lines.append(f"| {target} | ({nu}, {c}) | {sites.n_sites} | {t1 - t0:.2f} | {t2 - t1:.2f} | "
                         f"{r.verdict} | {r.growth_rate:.4f} |")
    lines += ["", f"load average at the end: {loadavg()}", ""]
    return lines


def _cells(chart, w) -> tuple[str, str, str]:
    """The per-point wall cell, the N range and the outcome of a chart (table cells)."""
    counts = ", ".join(f"{k} {v}" for k, v in chart.counts().items() if v)
    n = chart.n_sites[chart.n_sites > 0]
    return f"{statistics.median(w):.2f} ({w.min():.2f}-{w.max():.2f})", f"{int(n.min())}-{int(n.max())}", counts


def chart_table() -> list[str]:
    from nanoptera.sweeps import stability_chart

    nu, c = np.linspace(0.02, 0.3, 10), np.linspace(0.8, 1.6, 8)
    before = loadavg()
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        chart, res = stability_chart(nu, c, store=Path(d) / "chart.h5")
        wall = time.perf_counter() - t0
    w = res.run_wall_s[res.done]
    cpu = res.run_cpu_s[res.done]
    busy = float(np.nansum(w)) / max(res.n_workers, 1)
    per_point, sites, counts = _cells(chart, w)
    return [f"## A 10 x 8 chart (nu 0.02..0.3, c 0.8..1.6, defaults: N near 48, dx 0.025, rk8)", "",
            f"`stability_chart(np.linspace(0.02, 0.3, 10), np.linspace(0.8, 1.6, 8), store=...)`, "
            f"{res.where}; load average {before} at the start, {loadavg()} at the end.", "",
            "| points | wall (s) | per point on its worker: wall median (min-max) | CPU median | "
            "workers busy (s) | start, warm-up, overhead (s) | N | outcome |",
            "|---|---|---|---|---|---|---|---|",
            f"| {res.grid.size} | {wall:.1f} | {per_point} | {statistics.median(cpu):.2f} | {busy:.1f} | "
            f"{wall - busy:.1f} | {sites} | {counts} |", ""]


def stored_table(path) -> list[str]:
    """The cost of a chart read from its file."""
    from nanoptera.sweeps import StabilityChart, load

    d = load(path)
    chart = StabilityChart.from_store(path)
    w, cpu = d.wall_s[d.done], d.cpu_s[d.done]
    span = float(np.nanmax(d.computed_at) - np.nanmin(d.computed_at))
    per_point, sites, counts = _cells(chart, w)
    return [f"## A stored chart ({d.grid.size} points, {chart.nu.size} x {chart.c.size})", "",
            f"`{Path(path).name}`: nu {chart.nu[0]:g}..{chart.nu[-1]:g}, c {chart.c[0]:g}..{chart.c[-1]:g}, "
            f"settings {chart.settings.as_attrs()}; {d.sessions} session(s).", "",
            "| points | per point on its worker: wall median (min-max) | CPU median (sum) | "
            "first to last point stored (s) | N | outcome |",
            "|---|---|---|---|---|---|",
            f"| {d.grid.size} | {per_point} | {statistics.median(cpu):.2f} ({cpu.sum():.0f}) | {span:.0f} | "
            f"{sites} | {counts} |", ""]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-chart", action="store_true", help="no 10 x 8 chart")
    ap.add_argument("--store", default=None, help="also report the cost of this stored chart")
    ap.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "docs/benchmarks/chart.md"))
    args = ap.parse_args()
    head = ["# Benchmarks: the stability chart", "",
            f"`python benchmarks/bench_chart.py` ({platform.processor() or platform.machine()}, "
            f"{os.cpu_count()} cores seen; one thread per process)", ""]
    lines = head + per_point_table()
    if not args.no_chart:
        lines += chart_table()
    if args.store:
        lines += stored_table(args.store)
    write_sections(Path(args.out), lines)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
