"""Benchmarks of the traveling-wave solver -> docs/benchmarks/waves.md.

Sections (all by default; pick with --sections):

* end_to_end: ``solve_wave`` as a user calls it (seed, Newton, classification, real-space
             residual, tail fit) at N = 2^14, 2^16 (nu = 0.05, c = 1, L = 2 pi 87.5/k0) against
             its own Newton solve and against the numpy + scipy script a user would write
             (:func:`peer_script`: Petviashvili to 1e-4 on numpy FFTs, then
             ``scipy.optimize.newton_krylov`` to f_tol 1e-12), one thread each, interleaved,
             medians of 7, with the machine's load.
* trees:     (with ``--baseline DIR``) ``solve_wave`` of this tree against another source tree, in
             separate interpreters, alternated: the end-to-end case and three fallback cases.
* solvers:   run time to residual 1e-12 at N = 2^13 ... 2^16 (nu = 0.05, c = 1, L ~ 80):
             our Newton-Krylov (cold: nu = 0 seed + Newton; warm: from the nu = 0.049 wave),
             our Pego-English iteration, scipy.optimize.newton_krylov on the same residual
             written as a numpy user would (full periodic grid, numpy.fft, default options).
* fft:       one residual's transforms (a DCT-I pair on N/2+1 points, and rfft+irfft on N)
             with pyfftw, scipy.fft, numpy.fft.
* stress:    nu in [1e-4, 0.3] x c in [0.5, 3] x box phases: converged / failed / residuals;
             asserts no "converged" wave has a real-space residual above the tolerance.
* tails:     canonical tails (bounded minimization over the box phase), residue ratio,
             anti-resonance tails.
* box:       box independence (m vs 1.5 m) at fixed box phase, phi referred to k0 and to the
             measured tail wavenumber (``phase_reference="tail"``).
* spontaneous: the Fig. 16a lattice experiment, the emergent wave vs the computed waves.

Timings: the machine is shared; every timing is the minimum over ``--repeat`` runs in the
same process (ratios measured side by side), end_to_end the median. A run of some sections
replaces those sections of the output file and keeps the others.

Usage: python benchmarks/bench_waves.py [--quick] [--sections solvers fft ...] [--out FILE]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import re
import sys
import time
import warnings
from pathlib import Path

import numpy as np
from _report import write_sections

from nanoptera.waves import (
    NewtonOptions,
    WaveProblem,
    canonical_tail,
    newton_krylov,
    pego_english,
    residue_prediction,
    solve_wave,
    symbol,
)
from nanoptera.waves.fft import get_backend
from nanoptera.waves.seed import coarse_start
from nanoptera.waves.seed import solitary_seed as _solitary_seed
from nanoptera.waves.solve import RS_TOL

NU, C = 0.05, 1.0


def _best(f, repeat):
    best, out = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t0)
    return best, out


def numpy_user_residual(N, L, nu, c):
    """The residual as a numpy user writes it: full periodic grid, numpy.fft, no symmetry."""
    k = 2 * np.pi * np.fft.rfftfreq(N, d=L / N)
    a = nu * c * c * k * k
    M = (1 - a) / (1 + nu - a) * np.sinc(k / (2 * np.pi)) ** 2 / c ** 2

    def F(R):
        return R - np.fft.irfft(M * np.fft.rfft(np.maximum(R, 0) ** 1.5), N)

    return F


def peer_script(N, L, nu, c, f_tol=1e-12):
    """What a numpy + scipy user writes for the same wave: the full periodic grid, numpy.fft, the
    nu = 0 wave by Petviashvili's iteration to 1e-4, then ``scipy.optimize.newton_krylov`` at nu
    to ``f_tol``. Returns the profile (core at index 0)."""
    from scipy.optimize import newton_krylov as scipy_nk

    k = 2 * np.pi * np.fft.rfftfreq(N, d=L / N)
    h = np.sinc(k / (2 * np.pi)) ** 2

    def multiplier(nu_):
        a = nu_ * c * c * k * k
        return (1 - a) / (1 + nu_ - a) * h / c ** 2

    M0, M = multiplier(0.0), multiplier(nu)
    x = (np.arange(N) + N // 2) % N - N // 2
    R = 1.5 * c ** 4 * np.exp(-(x * L / N) ** 2 / 4)
    for _ in range(500):                       # Petviashvili: R <- (<R,R>/<R,MF>)^3 M F(R)
        MF = np.fft.irfft(M0 * np.fft.rfft(np.maximum(R, 0) ** 1.5), N)
        new = (np.dot(R, R) / np.dot(R, MF)) ** 3 * MF
        done = np.max(np.abs(new - R)) <= 1e-4 * np.max(np.abs(new))
        R = new
        if done:
            break
    return scipy_nk(lambda r: r - np.fft.irfft(M * np.fft.rfft(np.maximum(r, 0) ** 1.5), N), R, f_tol=f_tol)


def _load() -> str:
    return "load average " + ", ".join(f"{x:.2f}" for x in os.getloadavg())


def bench_end_to_end(sizes, lines, rounds=7):
    """solve_wave against its own Newton solves and against :func:`peer_script`, interleaved."""
    k0 = symbol.k0(NU, C)
    L = 2 * np.pi * 87.5 / k0
    p = {"nu": NU, "c": C}
    lines += ["## solve_wave end to end (nu = 0.05, c = 1, L = 2 pi 87.5/k0, tol = 1e-12)", "",
              f"One thread each (OMP/OPENBLAS/NUMBA_NUM_THREADS = {os.environ.get('OMP_NUM_THREADS', 'unset')}), "
              f"interleaved, medians of {rounds}; {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
              f"{_load()} at the start. `solve_wave`: the whole call as a user "
              "makes it (coarse-grid seed, Newton, classification, continuum amplitude, real-space residual, "
              "tail fit); `Newton`: `newton_krylov` from the nu = 0 seed on the requested grid (ready, on a "
              "ready problem: the solve without a coarse stage); `fine Newton`: the solve on the requested "
              "grid as `solve_wave` runs it, from a ready coarse-grid start; `script`: `peer_script` (numpy "
              "FFTs, Petviashvili to 1e-4, `scipy.optimize.newton_krylov` to f_tol 1e-12). Amplitudes: the "
              "wave's, the script's max R (both at xi = 0 by symmetry).", "",
              "`best`: the same ratios of the fastest of the rounds (closer to an idle machine).", "",
              "| N | solve_wave | Newton | solve_wave / Newton | fine Newton | script | script / solve_wave | "
              "best: solve_wave / Newton, script / solve_wave | amplitude difference | load after |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for N in sizes:
        prob = WaveProblem(N, L=L)
        seed = _solitary_seed(N, L, C, "pyfftw")
        start = coarse_start(N, L, NU, C, k0, NewtonOptions())
        runs = {"solve": lambda: solve_wave(NU, C, L=L, n_points=N, tol=1e-12),
                "newton": lambda: newton_krylov(prob, seed, p),
                "fine": lambda: newton_krylov(prob, start.u, p, start.fine_options(NewtonOptions())),
                "script": lambda: peer_script(N, L, NU, C)}
        out = {k: f() for k, f in runs.items()}    # plans, wisdom, imports
        times = {k: [] for k in runs}
        for _ in range(rounds):
            for k, f in runs.items():
                t0 = time.perf_counter()
                out[k] = f()
                times[k].append(time.perf_counter() - t0)
        med = {k: float(np.median(v)) for k, v in times.items()}
        best = {k: min(v) for k, v in times.items()}
        w = out["solve"]
        assert w.converged, w.message
        d_amp = abs(w.amplitude - float(np.max(out["script"]))) / w.amplitude
        lines.append(f"| {N} | {med['solve'] * 1e3:.1f} ms | {med['newton'] * 1e3:.1f} ms | "
                     f"{med['solve'] / med['newton']:.2f} | {med['fine'] * 1e3:.1f} ms | "
                     f"{med['script'] * 1e3:.0f} ms | "
                     f"{med['script'] / med['solve']:.1f}x | {best['solve'] / best['newton']:.2f}, "
                     f"{best['script'] / best['solve']:.1f}x | {d_amp:.1e} | {_load()} |")
        print(lines[-1], flush=True)
    lines.append("")


_TREE_TIMES = """
import json, sys, time
import numpy as np
from nanoptera.waves import solve_wave
L = 2 * np.pi * 87.5 / np.sqrt(21.0)
out = {}
for N in (16384, 65536):
    solve_wave(0.05, 1.0, n_points=N, L=L)
    ts = []
    for _ in range(7):
        t = time.perf_counter()
        w = solve_wave(0.05, 1.0, n_points=N, L=L)
        ts.append(time.perf_counter() - t)
    out[f"N = {N}"] = (float(np.median(ts)), w.amplitude, w.status)
for nu, c, kw in ((0.2, 1.0, dict(L=120.0, dx=0.01)), (0.3, 3.0, {}), (0.1, 1.0, dict(wavelengths=42, box_phase=0.75))):
    t = time.perf_counter()
    w = solve_wave(nu, c, warn=False, **kw)
    out[f"nu = {nu}, c = {c} {kw or 'default box'} (fallbacks)"] = (time.perf_counter() - t, w.amplitude, w.status)
print(json.dumps(out))
"""


def bench_trees(lines, baseline: Path, label: str, rounds=2):
    """solve_wave of this tree against another source tree, each in its own interpreter, alternated
    (the first round of each plans FFTs and fills caches and is not reported)."""
    import subprocess
    import tempfile

    def run(src):
        env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", NUMBA_NUM_THREADS="1")
        if src is not None:
            env["PYTHONPATH"] = str(src)
        p = subprocess.run([sys.executable, "-c", _TREE_TIMES], capture_output=True, text=True, env=env,
                           cwd=tempfile.gettempdir(), timeout=900)
        return json.loads(p.stdout.strip().splitlines()[-1])

    got = {"this tree": [], label: []}
    for _ in range(rounds + 1):
        for name, src in (("this tree", None), (label, baseline)):
            got[name].append(run(src))
    lines += [f"## solve_wave, this tree and {label}", "",
              f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {_load()}. Each tree in its own interpreter, "
              f"alternated, {rounds} rounds after one that fills the caches; N = 2^14, 2^16: medians of 7 calls "
              "(nu = 0.05, c = 1, L = 2 pi 87.5/k0); the fallback cases: one call each. Best of the rounds.", "",
              f"| case | this tree | {label} | ratio | amplitudes | status |", "|---|---|---|---|---|---|"]
    for case in got["this tree"][0]:
        a = min(r[case][0] for r in got["this tree"][1:])
        b = min(r[case][0] for r in got[label][1:])
        amp_a, amp_b = got["this tree"][-1][case][1], got[label][-1][case][1]
        lines.append(f"| {case} | {a * 1e3:.1f} ms | {b * 1e3:.1f} ms | {b / a:.2f} | "
                     f"{abs(amp_a - amp_b) / amp_b:.1e} apart | {got['this tree'][-1][case][2]} / "
                     f"{got[label][-1][case][2]} |")
        print(lines[-1], flush=True)
    lines.append("")


def bench_solvers(sizes, repeat, lines):
    from scipy.optimize import newton_krylov as scipy_nk

    m = int(round(80 * symbol.k0(NU, C) / (2 * np.pi)))
    L = 2 * np.pi * (m + 0.5) / symbol.k0(NU, C)
    p = {"nu": NU, "c": C}
    lines += ["## Solvers: time to residual 1e-12 (nu = 0.05, c = 1, "
              f"L = {L:.3f} = {m}.5 tail wavelengths)", "",
              "Residual: ||G||_inf/||R||_inf of the spectral system (scipy: the same, on its full grid). "
              "`NK` and `scipy` start from the same seed (the nu = 0 solitary wave, Pego-English to 1e-8); "
              "`NK cold` adds the seed's own cost; `NK warm` starts from the nu = 0.049 wave. "
              "Methods are run round-robin; each time is the minimum over the repeats (5 samples per round "
              "for our solvers, 1 for scipy).", "",
              "| N | NK from seed | Newton / GMRES its | NK cold (seed + NK) | NK warm | warm its | Pego-English "
              "| PE its | scipy newton_krylov | scipy residual | scipy / NK | scipy / NK cold |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for N in sizes:
        prob = WaveProblem(N, L=L)
        prob.residual(np.zeros(prob.n), p)  # plan
        seed = _solitary_seed(N, L, C, "pyfftw")
        near = newton_krylov(prob, seed, {"nu": 0.049, "c": C}).u
        F = numpy_user_residual(N, L, NU, C)
        full0 = np.roll(np.concatenate([seed[:0:-1], seed[:-1]]), -(N // 2))  # core at index 0
        amp = float(newton_krylov(prob, seed, p).u[0])

        def sc():
            try:
                return scipy_nk(F, full0, f_tol=1e-12 * amp, maxiter=60)
            except Exception as exc:  # NoConvergence carries the last iterate
                return exc.args[0] if exc.args and isinstance(exc.args[0], np.ndarray) else full0

        runs = {
            "nk": lambda: newton_krylov(prob, seed, p),
            "cold": lambda: newton_krylov(prob, _solitary_seed(N, L, C, "pyfftw"), p),
            "warm": lambda: newton_krylov(prob, near, p),
            "pe": lambda: pego_english(prob, seed, p, tol=1e-12, max_iter=20000),
            "scipy": sc,
        }
        best = {k: math.inf for k in runs}
        out = {}
        for _ in range(repeat):
            for k, f in runs.items():
                for _ in range(1 if k == "scipy" else 5):  # short runs: more samples against load spikes
                    t0 = time.perf_counter()
                    out[k] = f()
                    best[k] = min(best[k], time.perf_counter() - t0)
        x_sc = out["scipy"]
        res_sc = float(np.max(np.abs(F(x_sc)))) / float(np.max(np.abs(x_sc)))
        r_nk, r_w, r_pe = out["nk"], out["warm"], out["pe"]
        lines.append(f"| {N} | {best['nk']:.4f} | {r_nk.n_newton} / {r_nk.n_krylov} | {best['cold']:.4f} | "
                     f"{best['warm']:.4f} | {r_w.n_newton} / {r_w.n_krylov} | {best['pe']:.4f} | {r_pe.n_iter} | "
                     f"{best['scipy']:.3f} | {res_sc:.1e} | {best['scipy'] / best['nk']:.0f}x | "
                     f"{best['scipy'] / best['cold']:.0f}x |")
        print(lines[-1], flush=True)
    lines.append("")


def bench_fft(sizes, repeat, lines):
    lines += ["## FFT backends (time per residual's transforms; minimum over repeats)", "",
              "pyfftw DCT-I pair = `cosine_filter` (both transforms on one plan, multiplier in place).", "",
              "| N | pyfftw DCT-I pair | scipy DCT-I pair | numpy (rfft of even ext.) pair | pyfftw rfft+irfft | "
              "scipy rfft+irfft | numpy rfft+irfft |", "|---|---|---|---|---|---|---|"]
    for N in sizes:
        x = np.random.default_rng(0).standard_normal(N // 2 + 1)
        y = np.random.default_rng(1).standard_normal(N)
        row = [str(N)]
        for kind in ("dct", "r"):
            for name in ("pyfftw", "scipy", "numpy"):
                b = get_backend(name)
                if kind == "dct":
                    sym = np.ones_like(x) / N
                    b.cosine_filter(x, sym)
                    t, _ = _best(lambda: [b.cosine_filter(x, sym) for _ in range(20)], repeat)
                else:
                    b.irfft(b.rfft(y), N)
                    t, _ = _best(lambda: [b.irfft(b.rfft(y), N) for _ in range(20)], repeat)
                row.append(f"{t / 20 * 1e3:.3f} ms")
        lines.append("| " + " | ".join(row) + " |")
        print(lines[-1], flush=True)
    lines.append("")


ADVICE = re.compile(r"try wavelengths=(\d+), box_phase=([0-9.]+), or phase_reference='tail' "
                    r"with wavelengths=(\d+), box_phase=([0-9.]+)")


def _quiet_solve(*args, **kw):
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        w = solve_wave(*args, **kw)
    return w, time.perf_counter() - t0


def _genuine(w):
    """A converged wave checked again: real-space residual and kind (no false convergence)."""
    return w.real_space_residual <= RS_TOL and w.kind in ("solitary", "nanopteron") and w.residual <= 1e-12


def bench_stress(nus, cs, phis, lines):
    lines += ["## Stress sweep", "",
              f"Default grids and boxes (L ~ 80, dx <= 0.025 and >= 24 points per tail wavelength); "
              f"real-space residual tolerance {RS_TOL:g}. `s`: wall time of the call (grid refinement "
              "included).", "",
              "| nu | c | box phase | N | status | kind | residual | real-space residual | tail/core | s |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    bad, failed, times, conv = [], [], [], []
    counts = {}
    for nu in nus:
        for c in cs:
            for phi in phis:
                try:
                    w, dt = _quiet_solve(nu, c, box_phase=phi)
                except ValueError as exc:
                    lines.append(f"| {nu:g} | {c:g} | {phi:g} | - | refused | - | - | - | - | {exc} |")
                    continue
                times.append(dt)
                counts[w.status] = counts.get(w.status, 0) + 1
                if w.converged:
                    conv.append(w)
                    if not _genuine(w):
                        bad.append((nu, c, phi))
                else:
                    failed.append((nu, c, phi, w))
                lines.append(f"| {nu:g} | {c:g} | {phi:g} | {w.N} | {w.status} | {w.kind} | {w.residual:.1e} | "
                             f"{w.real_space_residual:.1e} | {w.tail_amplitude / w.amplitude:.2e} | {dt:.2f} |")
                print(lines[-1], flush=True)
    t = np.array(times)
    lines += ["", f"Counts: {counts}. Converged waves failing the real-space residual / kind check: "
              f"{len(bad)} {bad}. "
              f"Time per case: median {np.median(t):.2f} s, mean {t.mean():.2f} s, max {t.max():.2f} s, total "
              f"{t.sum():.1f} s. Largest residual of a converged wave {max(w.residual for w in conv):.1e}, largest "
              f"real-space residual {max(w.real_space_residual for w in conv):.1e}.", ""]
    if failed:
        lines += ["### The failures and their advice", "",
                  "Each failure's message names its class and two boxes that hold the wave (a k0 box inside the "
                  "range of boxes the continuation passed through, and a tail-referenced box: the measured tail "
                  "phase of the continuation's start); both are solved here. `fold at`: m + phi (k0 wavelengths) "
                  "where the family continued from the start box folds; `held`: measured tail wavelengths in the "
                  "requested box.", "",
                  "| nu | c | box phase | status | fold at (m + phi) | held | advised k0 box | status, rs, s "
                  "| advised tail box | status, rs, s |", "|---|---|---|---|---|---|---|---|---|---|"]
        for nu, c, phi, w in failed:
            fold = re.search(r"folds at L = \S+ \(m \+ phi = ([0-9.]+)", w.message)
            held = re.search(r"holds ~([0-9.]+) measured", w.message)
            row = [f"{nu:g}", f"{c:g}", f"{phi:g}", w.status, fold.group(1) if fold else "-",
                   held.group(1) if held else "-"]
            adv = ADVICE.search(w.message)
            if adv:
                m, ph, mt, pht = adv.groups()
                a, ta = _quiet_solve(nu, c, wavelengths=int(m), box_phase=float(ph))
                b, tb = _quiet_solve(nu, c, wavelengths=int(mt), box_phase=float(pht), phase_reference="tail")
                for x in (a, b):
                    if x.converged and not _genuine(x):
                        bad.append((nu, c, phi, "advice"))
                row += [f"({m}, {ph})", f"{a.status}, {a.real_space_residual:.1e}, {ta:.2f}",
                        f"({mt}, {pht})", f"{b.status}, {b.real_space_residual:.1e}, {tb:.2f}"]
            else:
                row += ["-"] * 4
            lines.append("| " + " | ".join(row) + " |")
            print(lines[-1], flush=True)
        lines += ["", "Message of the first failure: `" + failed[0][3].message + "`", ""]
    assert not bad, bad


def bench_tails(lines, quick):
    lines += ["## Canonical tails (c = 1) and the residue cross-check", "",
              "Canonical tail: minimum over the box phase (scipy minimize_scalar, bounded, xatol 1e-4). "
              "Predicted: r |int F cos(k0 xi) dxi| with r = h(k0)/(2 c^4 k0) the residue of M_R at k0.", "",
              "| nu | m | canonical tail | at box phase | predicted (residue) | ratio | solves | s |",
              "|---|---|---|---|---|---|---|---|"]
    cases = [(0.03, 40), (0.05, 58), (0.05, 87), (0.1, 40), (0.1, 60), (0.2, 30)]
    if quick:
        cases = cases[:2]
    for nu, m in cases:
        t0 = time.perf_counter()
        ct = canonical_tail(nu, 1.0, wavelengths=m)
        lines.append(f"| {nu:g} | {m} | {ct.amplitude:.10e} | {ct.box_phase:.5f} | {ct.predicted:.6e} | "
                     f"{ct.ratio:.5f} | {ct.n_solves} | {time.perf_counter() - t0:.1f} |")
        print(lines[-1], flush=True)
    lines += ["", "### Anti-resonance (c = 1, L = 80)", "",
              "| n | nu_n | tail at 0.9 nu_n | tail at nu_n | tail at 1.1 nu_n | tail at 1.25 nu_n | predicted at nu_n |",
              "|---|---|---|---|---|---|---|"]
    for n in (1, 2, 3):
        nun = symbol.nu_antiresonance(n, 1.0)
        tails = []
        for f in (0.9, 1.0, 1.1, 1.25):
            w = solve_wave(nun * f, 1.0, L=80.0)
            tails.append(w.tail_amplitude)
            if f == 1.0:
                pred = residue_prediction(w.xi_half, w.u, nun, 1.0)
        lines.append(f"| {n} | {nun:.6f} | " + " | ".join(f"{t:.2e}" for t in tails) + f" | {pred:.1e} |")
        print(lines[-1], flush=True)
    lines.append("")


def bench_box(lines, quick):
    lines += ["## Box independence at fixed box phase: phi referred to k0 vs to the measured tail", "",
              "Tail amplitude for m and 1.5 m wavelengths at the same phi (c = 1). `k0`: L = 2 pi (m + phi)/k0; "
              "`tail`: L = 2 pi (m + phi)/k_tail solved self-consistently (`phase_reference=\"tail\"`). "
              "'phase seen by the tail' is frac(k_tail L / 2 pi) of the two boxes.", "",
              "| nu | m | phi | reference | status (m, 1.5m) | tail amplitude (m) | relative difference "
              "| phase seen by the tail (m, 1.5m) |", "|---|---|---|---|---|---|---|---|"]
    cases = [(0.05, 58, 0.5), (0.05, 58, 0.3), (0.1, 40, 0.3), (0.1, 40, 0.5), (0.1, 40, 0.7), (0.2, 30, 0.3),
             (0.2, 30, 0.5), (0.2, 30, 0.7)]
    if quick:
        cases = cases[:3]
    for nu, m, phi in cases:
        for ref in ("k0", "tail"):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                a = solve_wave(nu, 1.0, wavelengths=m, box_phase=phi, phase_reference=ref)
                b = solve_wave(nu, 1.0, wavelengths=3 * m // 2, box_phase=phi, phase_reference=ref)
            diff = abs(a.tail_amplitude - b.tail_amplitude) / b.tail_amplitude
            lines.append(f"| {nu:g} | {m} | {phi:g} | {ref} | {a.status}, {b.status} | {a.tail_amplitude:.8e} | "
                         f"{diff:.1e} | {a.tail_box_phase:.4f}, {b.tail_box_phase:.4f} |")
            print(lines[-1], flush=True)
    lines.append("")


def bench_spontaneous(lines):
    from scipy.optimize import minimize_scalar

    from nanoptera.lattice import Chain, PrimaryPeaks, Snapshots, simulate
    from nanoptera.lattice.diagnostics import pulse_speed_amplitude
    from nanoptera.waves import interp

    eps, nu = 0.105, 0.10245
    chain = Chain(n_beads=400, n_plain=40, eps=eps, nu=nu)
    r = simulate(chain, 600.0, record=(PrimaryPeaks(max_peaks=1),), rtol=1e-11, atol=1e-14)
    T, A = r.records["primary_time"], r.records["primary_amplitude"]
    cs = np.arange(200, 221)
    ct, at = pulse_speed_amplitude(T, A, cs)
    drift = (A[220] - A[200]) / A[200]
    c = ct / math.sqrt(eps)
    amp = at / eps ** 2
    lines += ["## Spontaneous nanopteron (Fig. 16a: eps~ = 0.105, nu = 0.10245, resonators from bead 41)", "",
              f"Lattice (eq. 32 units), contacts 200-220: speed {ct:.6f}, amplitude {at:.6f} "
              f"(change over the 20 contacts {drift:.1e}).",
              f"kappa = 1 units (t = s / sqrt(eps), Delta = eps^2 R, so c = c~/sqrt(eps), R = Delta~/eps^2; "
              f"checked by the tail frequency sqrt(eps (1 + 1/nu)) -> sqrt(1 + 1/nu)): c = {c:.6f}, "
              f"amplitude {amp:.5f}, amplitude/c^4 = {amp / c ** 4:.5f} (Hertz nu = 0: 1.48736). "
              f"k0 = {symbol.k0(nu, c):.4f} (tail wavelength {2 * math.pi / symbol.k0(nu, c):.2f} sites).", "",
              "| box (m, phase) | status | amplitude | amplitude/c^4 | tail/core | lattice/computed amplitude - 1 "
              "| core profile error (|xi| <= 1) |", "|---|---|---|---|---|---|---|"]
    t_snap = float(T[210])
    snap = simulate(chain, t_snap, record=(Snapshots((t_snap,)),), rtol=1e-11, atol=1e-14)
    strain = snap.records["snapshot_strain"][0] / eps ** 2
    j = np.arange(strain.size)
    for m, phi in ((6, 0.2), (6, 0.5), (10, 0.2), (10, 0.5), (15, 0.2)):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            w = solve_wave(nu, c, wavelengths=m, box_phase=phi)
        Y = interp.coefficients(w.u)

        def err(s):
            sel = np.abs(j - s) <= 1
            return float(np.sum((strain[sel] - interp.evaluate(Y, w.L, j[sel] - s)) ** 2))

        s = minimize_scalar(err, bounds=(208.0, 212.0), method="bounded").x
        sel = np.abs(j - s) <= 1
        prof = float(np.max(np.abs(strain[sel] - interp.evaluate(Y, w.L, j[sel] - s)))) / w.amplitude
        lines.append(f"| ({m}, {phi}) | {w.status} | {w.amplitude:.4f} | {w.amplitude / c ** 4:.4f} | "
                     f"{w.tail_amplitude / w.amplitude:.3f} | {amp / w.amplitude - 1:+.3f} | {prof:.3f} |")
        print(lines[-1], flush=True)
    lines += ["", "Lattice strains (kappa = 1 units) around the core at t = T_210: " +
              ", ".join(f"{jj - 210:+d}: {strain[jj]:.3f}" for jj in range(204, 214)), ""]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--sections", nargs="*",
                    default=["end_to_end", "solvers", "fft", "stress", "tails", "box", "spontaneous"])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--baseline", type=Path, default=None,
                    help="another source tree: the section 'trees' times solve_wave there and here")
    ap.add_argument("--baseline-label", default="baseline")
    ap.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "docs" / "benchmarks" / "waves.md"))
    args = ap.parse_args(argv)
    sizes = [2 ** 13, 2 ** 14] if args.quick else [2 ** 13, 2 ** 14, 2 ** 15, 2 ** 16]
    lines = ["# Traveling-wave solver benchmarks", "",
             f"Generated by `python benchmarks/bench_waves.py{' --quick' if args.quick else ''}` on "
             f"{platform.processor() or platform.machine()}, Python {sys.version.split()[0]}, "
             f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}. Shared 2-core machine (other jobs running): "
             f"timings are minima over {args.repeat} repeats, compare ratios within a row.", ""]
    if "end_to_end" in args.sections:
        bench_end_to_end([2 ** 14, 2 ** 16], lines)
    if "trees" in args.sections and args.baseline is not None:
        bench_trees(lines, args.baseline, args.baseline_label)
    if "solvers" in args.sections:
        bench_solvers(sizes, args.repeat, lines)
    if "fft" in args.sections:
        bench_fft(sizes, args.repeat, lines)
    if "stress" in args.sections:
        nus = (1e-4, 0.01, 0.3) if args.quick else (1e-4, 1e-3, 0.01, 0.03, 0.1, 0.2, 0.3)
        cs = (0.5, 3.0) if args.quick else (0.5, 1.0, 2.0, 3.0)
        bench_stress(nus, cs, (0.25, 0.5, 0.75), lines)
    if "tails" in args.sections:
        bench_tails(lines, args.quick)
    if "box" in args.sections:
        bench_box(lines, args.quick)
    if "spontaneous" in args.sections:
        bench_spontaneous(lines)
    write_sections(Path(args.out), lines)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
