"""Benchmarks of nanoptera.stability -> docs/benchmarks/stability.md.

* dense:   the dense Floquet spectrum (monodromy, 4N columns, + LAPACK eig) of rings of N = 64 and
           256 sites (nu = 0.2, c = 1), wave solve timed apart; medians of 3.
* krylov:  the 10 leading multipliers at N = 1024 (nu = 0): the open chain by blocked Krylov in the
           weighted norm (nanoptera.stability.krylov), the ring's re-entry band dense (dim 2N = 2048);
           Krylov against the dense spectrum of the same monodromy at N = 256-400.
* branch:  the stored c = 1 branch (data/families_nu_c1.h5, 14 points), as `nanoptera stability FILE`.

Single-threaded (OMP/OpenBLAS/numba one thread each); the load average is printed with each table.

Usage: OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 NUMBA_NUM_THREADS=1 python benchmarks/bench_stability.py
       [--sections dense krylov branch] [--out docs/benchmarks/stability.md]
"""
from __future__ import annotations

import argparse
import math
import os
import shutil
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
from _report import write_sections


def _load() -> str:
    return " / ".join(f"{x:.2f}" for x in os.getloadavg())


def dense(lines):
    from nanoptera.stability import FloquetOptions, floquet, wave_on_sites

    lines += ["## Dense spectrum (nu = 0.2, c = 1, ring)", "",
              "| N | dim | wave solve (s) | steps per period | spectrum, median of 3 (s) | max abs(mu) | goal |",
              "|---|---|---|---|---|---|---|"]
    floquet(wave_on_sites(0.0, 1.0, 20)[1], "ring")  # compile
    for N, goal in ((64, 0.5), (256, 10.0)):
        t = time.perf_counter()
        w, s = wave_on_sites(0.2, 1.0, N)
        tw = time.perf_counter() - t
        ts, sp = [], None
        for _ in range(3):
            t = time.perf_counter()
            sp = floquet(s, "ring", FloquetOptions(solver="dense"))
            ts.append(time.perf_counter() - t)
        lines.append(f"| {N} | {4 * N} | {tw:.2f} | {sp.n_steps} | {statistics.median(ts):.2f} "
                     f"({min(ts):.2f}-{max(ts):.2f}) | {sp.max_multiplier:.6f} | <= {goal:g} |")
    lines += ["", f"load average (1/5/15 min) at the end: {_load()}", ""]


def _ritz_rows(lines, sp, k=10):
    lines += ["| j | mu | abs(mu) | residual | converged |", "|---|---|---|---|---|"]
    for j in range(min(k, sp.multipliers.shape[0])):
        z = sp.multipliers[j]
        res = f"{sp.residuals[j]:.1e}" if j < sp.residuals.shape[0] else ""
        conv = ("yes" if sp.converged[j] else "no") if j < sp.converged.shape[0] else ""
        lines.append(f"| {j + 1} | {z.real:.9f} {z.imag:+.9f}i | {abs(z):.9f} | {res} | {conv} |")
    lines.append("")


def krylov(lines):
    from nanoptera.stability import FloquetOptions, floquet, wave_on_sites
    from nanoptera.stability.verdict import REENTRY_CONSTANT

    lines += ["## The 10 leading multipliers at N = 1024 (nu = 0, c = 1)", ""]
    floquet(wave_on_sites(0.0, 1.0, 20)[1], "open", FloquetOptions(solver="krylov"))  # compile
    t = time.perf_counter()
    w, s = wave_on_sites(0.0, 1.0, 1024)
    tw = time.perf_counter() - t
    op = floquet(s, "open", FloquetOptions(solver="krylov"))
    lines += [f"Open chain, `solver=\"krylov\"` (weight a = 0.2, block 16, 8 periods per iteration): "
              f"{op.wall_s:.1f} s (wave {tw:.2f} s), {op.n_products} column-periods, status `{op.status}`: "
              f"{op.message}", ""]
    _ritz_rows(lines, op)
    ring = floquet(s, "ring", FloquetOptions(solver="dense"))
    law = math.exp(math.log(REENTRY_CONSTANT * 1024) / 1024)
    mu = np.abs(ring.multipliers)
    lines += [f"Ring, `solver=\"dense\"` (dim 2048): {ring.wall_s:.1f} s; max abs(mu) = {mu[0]:.7f} "
              f"(re-entry law exp(log(0.58 N)/N) = {law:.7f}); {int(np.sum(mu > mu[0] - 1e-3))} multipliers within "
              f"1e-3 of it, {int(np.sum(mu > 1 + 1e-3))} outside 1 + 1e-3: the leading set is the re-entry band", ""]
    _ritz_rows(lines, ring)
    short = floquet(s, "ring", FloquetOptions(solver="krylov"))
    lines += [f"Ring, `solver=\"krylov\"` ({short.wall_s:.1f} s): status `{short.status}`: {short.message}", ""]
    lines += ["### Krylov against the dense spectrum of the same monodromy (open chain)", "",
              "| wave | N | dense (s) | krylov (s) | column-periods | status | converged Ritz values | their distance "
              "to the dense spectrum | largest other dense abs(mu) |", "|---|---|---|---|---|---|---|---|---|"]
    for nu, N in ((0.0, 400), (0.2101, 256)):
        w, s = wave_on_sites(nu, 1.0, N)
        dn = floquet(s, "open", FloquetOptions(solver="dense"))
        kr = floquet(s, "open", FloquetOptions(solver="krylov"))
        conv = kr.multipliers[:kr.converged.shape[0]][kr.converged]
        near = [int(np.argmin(np.abs(dn.multipliers - z))) for z in conv]
        dist = max((abs(dn.multipliers[j] - z) for j, z in zip(near, conv)), default=math.nan)
        other = np.abs(np.delete(dn.multipliers, near))
        vals = ", ".join(f"{z.real:.8f}{z.imag:+.8f}i" for z in conv)
        lines.append(f"| nu = {nu:g} | {N} | {dn.wall_s:.1f} | {kr.wall_s:.1f} | {kr.n_products} | `{kr.status}` | "
                     f"{vals} | {dist:.1e} | {other.max():.4f} |")
    lines += ["", f"load average at the end: {_load()}", ""]


def branch(lines):
    from nanoptera.cli import main

    tmp = Path(tempfile.mkdtemp()) / "fam.h5"
    shutil.copy("data/families_nu_c1.h5", tmp)
    t = time.perf_counter()
    main(["stability", str(tmp)])
    wall = time.perf_counter() - t
    lines += ["## The stored c = 1 branch (14 points, `nanoptera stability FILE`, refine 2)", "",
              f"wall {wall:.1f} s (goal <= 120 s); load average at the end: {_load()}", ""]


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--sections", nargs="+", default=["dense", "krylov", "branch"])
    ap.add_argument("--out", default="docs/benchmarks/stability.md")
    a = ap.parse_args()
    lines = ["# Benchmarks: nanoptera.stability", "",
             f"`python benchmarks/bench_stability.py` (shared 2-core machine, one thread each; load average "
             f"at the start {_load()})", ""]
    for name in a.sections:
        globals()[name](lines)
    write_sections(Path(a.out), lines)   # the sections run replace theirs; the others are kept
    print("\n".join(lines))
