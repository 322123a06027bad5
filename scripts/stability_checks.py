"""Measurements of docs/validation/stability.md (prints markdown tables; ~5 min on 2 cores).

Sections: the Hertz re-entry law; the integrator's convergence; the c = 1 branch points in two
boxes, two grids and two integration tolerances; released waves on the lattice (free-end chain,
nanoptera.simulate) with and without a 1e-8 perturbation, the distance's exponential rate
against the Floquet growth.

Usage: python scripts/stability_checks.py [hertz] [integrator] [branch] [release]
"""
from __future__ import annotations

import math
import sys
import time

import numpy as np

from nanoptera.stability import FloquetOptions, Monodromy, RK4, RK8, StabilityOptions, WaveOnSites, floquet, \
    stability, wave_on_sites
from nanoptera.stability.rebox import wave_in_sites


def hertz():
    print("| N | ring max abs(mu) | N log abs(mu) / log(0.58 N) | open max abs(mu) (16 / 4 steps) |")
    print("|---|---|---|---|")
    for N in (20, 40, 80, 160):
        w, s = wave_on_sites(0.0, 1.0, N)
        r = floquet(s, "ring")
        o = floquet(s, "open", FloquetOptions(steps_per_period=16, min_steps=4))
        print(f"| {N} | {r.max_multiplier:.6f} | {N * math.log(r.max_multiplier) / math.log(0.58 * N):.4f} | "
              f"{o.max_multiplier:.7f} |")


def integrator():
    print("| wave | method | steps per kink interval | steps | max entry change vs 4 steps (rk8) | max abs(mu) |")
    print("|---|---|---|---|---|---|")
    for nu, N in ((0.05, None), (0.2, 64)):
        w, s = wave_on_sites(nu, 1.0, N)
        ref = Monodromy(s, "ring", RK8(8, 4)).propagate(np.eye(4 * s.n_sites))
        for meth in (RK8(8, 1), RK8(8, 2), RK8(8, 3), RK4(24, 3), RK4(24, 6), RK4(24, 12)):
            mono = Monodromy(s, "ring", meth)
            P = mono.propagate(np.eye(mono.dim))
            mu = np.linalg.eigvals(mono.shift_back(P))
            print(f"| nu = {nu}, N = {s.n_sites} | {meth.name} | {meth.min_steps} | {mono.schedule.n_steps} | "
                  f"{np.max(np.abs(P - ref)):.1e} | {np.max(np.abs(mu)):.7f} |")


def branch():
    from nanoptera.families import read_branch
    from nanoptera.families.release import refined_wave

    st = read_branch("data/families_nu_c1.h5")
    print("| nu | box (N, shift) | grid | integration | verdict | ring growth | open growth (core share) | tail growth |")
    print("|---|---|---|---|---|---|---|---|")
    for idx in (7, 8, 9, 10, 13):
        _, rec, w, _ = refined_wave(st, idx, 2)
        for max_shift, dxf, opts, what in ((8, 1, FloquetOptions(), "default"), (8, 0.5, FloquetOptions(), "default"),
                                           (8, 1, FloquetOptions().refined(2), "2x steps"),
                                           (3, 1, FloquetOptions(), "default")):
            wi, info = wave_in_sites(w, max_shift=max_shift, dx=w.dx * dxf)
            if not wi.converged:
                print(f"| {w.nu:.4f} | {info['N']} | | | {wi.status} | | | |")
                continue
            r = stability(WaveOnSites.from_wave(wi), wi, options=StabilityOptions(floquet=opts))
            tg = r.tail.growth_rate if r.tail is not None else math.nan
            print(f"| {w.nu:.4f} | {info['N']}, {info['shift_wavelengths']:+d} | dx = {wi.dx:.4f} | {what} | "
                  f"{r.verdict} | {r.ring.growth_rate:.4f} | {r.open.growth_rate:.4f} "
                  f"({r.open.leading_core_fraction:.0%}) | {tg:.4f} |", flush=True)


def _linear_rate(t, d, ref, t_min=10.0, linear=1e-3):
    """Exponential rate of the distance d(t) over its linear regime: t >= t_min (past the
    transient) and d <= ``linear`` times the unperturbed strain norm ``ref`` (before the
    perturbation saturates); returns (rate, t_first, t_last)."""
    sel = (t >= t_min) & (d <= linear * ref)
    return np.polyfit(t[sel], np.log(d[sel]), 1)[0], t[sel].min(), t[sel].max()


def _ring_random_rate(sites, t_end, t_min=10.0, seed=3):
    """The same experiment in the ring's linearization: a random strain perturbation carried by
    the monodromy (one product per period), the strain norm's rate fitted over t >= t_min."""
    m = Monodromy(sites, "ring")
    v = np.zeros(m.dim)
    v[:m.n] = np.random.default_rng(seed).standard_normal(m.n)
    norms = [np.linalg.norm(v[:m.n])]
    for _ in range(int(t_end * sites.c)):
        v = m.apply(v)
        norms.append(np.linalg.norm(v[:m.n]))
    t = np.arange(len(norms)) / sites.c
    sel = t >= t_min
    return np.polyfit(t[sel], np.log(np.asarray(norms)[sel]), 1)[0]


def release():
    """Released waves: lattice runs (free-end chain) of the wave and of the wave plus a random
    strain perturbation of size 1e-8 and 1e-7 on the kept part; the distance's exponential rate
    over its linear regime (t >= 10, distance <= 1e-3 of the strain norm)."""
    from nanoptera.families import read_branch
    from nanoptera.families.release import refined_wave
    from nanoptera.lattice import InitialState, Snapshots, simulate
    from nanoptera.waves.release import release_state

    st = read_branch("data/families_nu_c1.h5")
    print("| nu | Floquet: ring / open (core) / tail growth | lattice rate, perturbation 1e-8 (window) | "
          "1e-7 (window) | lattice / ring | ring, linear flow of a random strain perturbation, same fit |")
    print("|---|---|---|---|---|---|")
    for idx, t_end in ((8, 120.0), (10, 60.0), (13, 50.0)):
        _, rec, w, _ = refined_wave(st, idx, 2)
        wi, _ = wave_in_sites(w)
        r = stability(WaveOnSites.from_wave(wi), wi)
        W = min(wi.L / 2, 60.0)
        j0 = int(math.ceil(W)) + 5
        n_beads = j0 + int(math.ceil(wi.c * t_end)) + int(math.ceil(t_end)) + 80
        chain, s0 = release_state(wi, n_beads, j0, W, 10.0, "keep")
        y0 = s0.to_flat(chain)
        nb = chain.n_beads
        noise = np.cumsum(np.random.default_rng(3).standard_normal(nb)[::-1])[::-1]  # displacements: strain noise
        t = np.arange(0.0, t_end + 1e-9, 1.0)

        def run(eps):
            dy = np.zeros_like(y0)
            dy[:nb] = noise * eps
            sim = simulate(chain, t_end, initial=InitialState.from_flat(chain, y0 + dy), rtol=1e-12, atol=1e-15,
                           record=(Snapshots(tuple(t)),))
            return np.asarray(sim.records["snapshot_strain"])

        base = run(0.0)
        ref = np.linalg.norm(base, axis=1)
        cells = []
        for eps in (1e-8, 1e-7):
            rate, a, b = _linear_rate(t, np.linalg.norm(run(eps) - base, axis=1), ref)
            cells.append((rate, f"{rate:.4f} ({a:g}-{b:g})"))
        tg = r.tail.growth_rate if r.tail is not None else math.nan
        print(f"| {wi.nu:.4f} | {r.ring.growth_rate:.4f} / {r.open.growth_rate:.4f} ({r.open.leading_core_fraction:.0%})"
              f" / {tg:.4f} | {cells[0][1]} | {cells[1][1]} | {cells[0][0] / r.ring.growth_rate:.3f}, "
              f"{cells[1][0] / r.ring.growth_rate:.3f} | {_ring_random_rate(WaveOnSites.from_wave(wi), t_end):.4f} |",
              flush=True)


if __name__ == "__main__":
    which = sys.argv[1:] or ["hertz", "integrator", "branch", "release"]
    for name in which:
        t0 = time.perf_counter()
        print(f"\n## {name}\n")
        globals()[name]()
        print(f"\n({time.perf_counter() - t0:.0f} s)")
