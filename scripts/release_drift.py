"""Why released large-tail nanopterons drift on the lattice (docs/waves.md, "Release of large-tail waves").

Reproduces the evidence in ~1-2 minutes (2 cores): a c = 1 nu-branch in the tail-referenced box
(the small grid of the test fixture, N = 384, L_target = 30), points nu ~ 0.212 (tail 0.092 of the
core) and nu ~ 0.26 (tail 0.19) re-converged on 8 N (:func:`nanoptera.families.release.refined_wave`),
released with :func:`nanoptera.waves.release.release_state` on a short layout (no extra beads
ahead: ``ahead = 0``) and with more beads ahead / behind, other windows, tighter rtol,
and with the initial data perturbed by 1e-8 in a random direction.

Run from the repo root: ``python scripts/release_drift.py``.
"""
from __future__ import annotations

import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from nanoptera.families.release import refined_wave  # noqa: E402
from nanoptera.families.store import read_branch  # noqa: E402
from nanoptera.families.trace import BoxOptions, trace  # noqa: E402
from nanoptera.lattice import EnergyCheckpoints, PrimaryPeaks, Snapshots, simulate  # noqa: E402
from nanoptera.waves import verify  # noqa: E402
from nanoptera.waves import release as rel  # noqa: E402


def keep_back(w, chain, s, j0, T):
    """The state with the back tail kept too: R(-xi) = R(xi) continued periodically (like the
    front tail) to the chain's start, tapered over its first T contacts."""
    n = chain.n_beads
    xi = np.arange(n - 1) - float(j0)
    r, r1, q, q1 = rel._site_values(w, np.abs(xi), "keep")
    sg = np.where(xi < 0, -1.0, 1.0)
    win = np.where(xi < 0, rel.window(xi, j0 + 1.0, T), rel.window(xi, (n - 2 - j0) + 1.0, T))
    strains = (win * r, -w.c * win * sg * r1, win * q, -w.c * win * sg * q1)

    def cum(a):
        out = np.zeros(n)
        out[:-1] = np.cumsum(a[::-1])[::-1]
        return out

    return type(s)(*(cum(a) for a in strains))


def run(w, t_end=100.0, W=None, T=10.0, behind=0, ahead=0, rtol=1e-11, pert=0.0, seed=0, back="truncate"):
    """The release on the chain of the old ``verify`` layout plus ``behind``/``ahead`` beads."""
    W = W or min(w.L / 2, 60.0)
    travel = int(math.ceil(w.c * t_end))
    j0 = int(math.ceil(W)) + 5 + behind
    n = j0 + travel + int(math.ceil(W)) + 10 + int(math.ceil(T)) + ahead
    chain, s = rel.release_state(w, n, j0, W, T, "keep")
    if back == "keep":
        s = keep_back(w, chain, s, j0, T)
    if pert:
        rng = np.random.default_rng(seed)
        for a in ("X", "V", "x", "v"):
            arr = getattr(s, a)
            arr += pert * np.max(np.abs(arr)) * rng.standard_normal(arr.shape)
    times = tuple(np.linspace(0.0, t_end, 41))
    r = simulate(chain, t_end, initial=s, rtol=rtol, atol=1e-14,
                 record=(PrimaryPeaks(max_peaks=1, threshold=0.5 * w.amplitude), Snapshots(times),
                         EnergyCheckpoints(times)))
    pa = np.asarray(r.records["primary_amplitude"])
    pt = np.asarray(r.records["primary_time"])
    jj = np.arange(j0 + 3, j0 + travel - 3)
    return dict(t=pt[jj], d=np.abs(pa[jj] - w.amplitude) / w.amplitude, r=r, j0=j0, n=n,
                S=np.asarray(r.records["snapshot_strain"]), ts=np.asarray(r.records["snapshot_t"]))


def onset(o, th=1e-4):
    i = np.nonzero(o["d"] > th)[0]
    return float(o["t"][i[0]]) if len(i) else math.nan


def core_difference(a, b, w):
    """max |Delta_a - Delta_b| over |j - (j0 + c t)| <= 10, relative to the amplitude, per snapshot."""
    out = []
    for i, t in enumerate(a["ts"]):
        jc = int(round(a["j0"] + w.c * t))
        out.append(np.max(np.abs(a["S"][i, jc - 10:jc + 11] - b["S"][i, jc - 10:jc + 11])) / w.amplitude)
    return np.array(out)


def main():
    t0 = time.perf_counter()
    path = Path(tempfile.mkdtemp()) / "nu.h5"
    trace("nu", 0.02, 0.3, c=1.0, box=BoxOptions(n_points=384, L_target=30.0), out=path, command="release_drift")
    st = read_branch(path)
    nus = st.records["nu"][st.solutions["point"]]
    waves = {}
    for nu in (0.212, 0.26):
        _, _, w, info = refined_wave(st, int(np.argmin(np.abs(nus - nu))), 8)
        waves[nu] = w
        print(f"wave nu = {w.nu:.4f}: {w.status}, N = {w.N}, L = {w.L:.3f}, amplitude {w.amplitude:.6f}, "
              f"tail/core {w.tail_amplitude / w.amplitude:.4f}, k_tail {w.tail_wavenumber:.9f}, "
              f"sinusoid k {w.tail.wavenumber:.9f}, v bound {rel.disturbance_speed(w):.3f}")
    w = waves[0.212]
    print("\n(a)/(b) nu = 0.212, t_end = 100: setup variations (old verify layout + ahead/behind beads)")
    print("| variation | n_beads | onset t (drift > 1e-4) | drift t < 50 | drift t < 100 | energy drift "
          "| momentum drift |")
    print("|---|---|---|---|---|---|---|")
    rows = [("old layout", {}), ("W = 16", dict(W=16)), ("W = 21", dict(W=21)), ("T = 5", dict(T=5)),
            ("+60 behind", dict(behind=60)), ("+60 ahead", dict(ahead=60)), ("rtol 1e-13", dict(rtol=1e-13)),
            ("back tail kept", dict(back="keep")), ("back kept, +60 behind", dict(back="keep", behind=60)),
            ("t_end = 140", dict(t_end=140))]
    base = None
    for name, kw in rows:
        o = run(w, **kw)
        base = base or o
        r = o["r"]
        print(f"| {name} | {o['n']} | {onset(o):.0f} | {o['d'][o['t'] < 50].max():.1e} | "
              f"{o['d'][o['t'] < 100].max():.1e} | {r.energy_relative_drift:.1e} | "
              f"{abs(r.momentum_final / r.momentum_initial - 1):.1e} |", flush=True)
    # the defect from the chain's end: where the old and the long chain first differ, seen from the end
    b = run(w, ahead=120)
    nc = base["S"].shape[1]  # contacts of the old chain
    end = nc - 1
    fr = np.array([end - np.nonzero(np.abs(base["S"][i] - b["S"][i, :nc]) > 1e-6 * w.amplitude)[0][0]
                   for i in range(len(base["ts"]))], dtype=float)
    sel = (base["ts"] > 10) & (base["ts"] < 70)
    v = np.polyfit(base["ts"][sel], fr[sel], 1)[0]
    print(f"defect from the chain's end runs back at {v:.3f} sites/time unit "
          f"(bound {rel.disturbance_speed(w):.3f});"
          f" it meets the core at t = {(end - base['j0']) / (w.c + v):.1f} (old layout; drift onset "
          f"{onset(base):.0f})")
    print("\n(c) growth of a 1e-8 random perturbation of the initial data (core, |j - s| <= 10), chain +120 ahead")
    for nu, wv in waves.items():
        ref = run(wv, ahead=120)
        for kw in (dict(seed=1), dict(seed=2), dict(seed=2, W=18), dict(seed=3, behind=40), dict(seed=4, back="keep")):
            ref_kw = {k: x for k, x in kw.items() if k != "seed"}
            r0 = run(wv, ahead=120, **ref_kw) if ref_kw else ref
            p = run(wv, ahead=120, pert=1e-8, **kw)
            cd = core_difference(p, r0, wv)
            ts = p["ts"]
            s = (ts >= 10) & (ts <= 45)
            g = np.polyfit(ts[s], np.log(cd[s]), 1)[0]
            print(f"nu = {nu}: {kw}: rate {g:.3f}/time unit; core difference t=0 {cd[0]:.1e}, t=50 "
                  f"{cd[20]:.1e}, t=100 {cd[-1]:.1e}; unperturbed onset {onset(r0):.0f}", flush=True)
    print("\nnu = 0.212 to t_end = 200 on a chain 200 beads longer ahead (no chain-end defect)")
    b = run(w, t_end=200.0, ahead=200)
    t, d = b["t"], b["d"]
    print("drift: " + " ".join(f"t={x:.0f} {d[np.abs(t - x).argmin()]:.1e}" for x in (50, 100, 150, 195))
          + f"; growth rate t = 100-200: {np.polyfit(t[t > 100], np.log(d[t > 100]), 1)[0]:.3f}")
    for seed in (1, 2):
        p = run(w, t_end=200.0, ahead=200, pert=1e-8, seed=seed)
        cd = core_difference(p, b, w)
        ts = p["ts"]
        print(f"1e-8 perturbation, seed {seed}: core difference t=0 {cd[0]:.1e}, t=100 {cd[20]:.1e}, t=200 "
              f"{cd[-1]:.1e}; rate t = 100-200 {np.polyfit(ts[ts >= 100], np.log(cd[ts >= 100]), 1)[0]:.3f}",
              flush=True)
    print("\nfixed verify (chain ahead + ceil(v_bound t_end)), and the tail period k_tail vs the sinusoid's")
    orig = rel.tail_period
    for label, tp in (("k_tail", orig), ("sinusoid", lambda wv: 2 * math.pi / wv.tail.wavenumber)):
        rel.tail_period = tp
        for te in (100.0, 200.0):
            r = verify(w, t_end=te)
            print(f"{label}: nu = 0.212, t_end = {te:.0f}: passed {r.passed}, speed error {r.speed_error:.1e}, "
                  f"drift {r.amplitude_drift:.2e}, profile {r.profile_error:.1e}, n_beads {r.n_beads}", flush=True)
    rel.tail_period = orig
    print(f"total {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
