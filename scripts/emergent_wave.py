"""Which wave the impact distils (Fig. 16a and four more points): measurement, verdict, releases.

    nice python scripts/emergent_wave.py [--quick] [--out docs/validation/emergent.md]

1. The impact run of eq. 30-32 (V0 = 1, resonators from bead 41) at each point, the pulse
   measured over contacts 200-220 (:func:`nanoptera.emergent.measure_with_uncertainty`: a longer
   chain, a looser tolerance, windows 20 contacts earlier/later).
2. The candidates at the measured speed (:func:`nanoptera.emergent.verdict.candidates`) against
   the pulse (:func:`nanoptera.emergent.verdict.compare`).
3. The tail zero c*(nu) of the two-hump branch (:func:`nanoptera.waves.multihump.tail_zero_curve`).
4. The candidates of the paper's point released on the lattice for >= 200 time units.

Writes the markdown tables to ``--out`` and the numbers to the same name with ``.json``.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
import warnings
from pathlib import Path

import numpy as np

PAPER = (0.105, 0.10245)
OTHERS = [(0.09, 0.10245), (0.12, 0.10245), (0.105, 0.09), (0.105, 0.115)]
SINGLE = (0.105, 0.004)
CURVE_NUS = (0.08, 0.095, 0.11, 0.13)


def _f(x, spec=".4g"):
    return "–" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def measurement_section(points, lines, record):
    from nanoptera.emergent import measure_with_uncertainty

    lines += ["## 1. The pulse on the lattice (contacts 200-220, kappa = 1 units)", "",
              "Uncertainty: the largest change over a chain 80 beads longer and rtol 1e-9 (instead of 1e-11); "
              "'window' is the change from contacts 180-200 to 220-240, divided by 2 (the pulse still evolves "
              "along the chain: not an error, a drift).", "",
              "| eps~ | nu | c | front hump | back hump | separation | tail behind | omega behind (omega0) "
              "| tail ahead | decay front /site | decay back /site | -dlnE/dj | wake energy /site | E |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    out = {}
    for eps, nu in points:
        t0 = time.perf_counter()
        m, unc = measure_with_uncertainty(eps, nu)
        out[(eps, nu)] = m
        w0 = math.sqrt(1 + 1 / nu)

        def u(name, spec=".6g"):
            q = unc[name]
            return f"{format(q.value, spec)} ± {q.error:.1e} (w {q.variations['window']:+.1e})"
        lines.append(f"| {eps:g} | {nu:g} | {u('speed_k1')} | {u('front_amplitude_k1')} | {u('back_amplitude_k1')} "
                     f"| {u('separation', '.4f')} | {u('tail_behind_k1', '.4g')} | "
                     f"{u('tail_behind_frequency_k1', '.5f')} ({w0:.5f}) | {_f(m.tail_ahead * m.units['strain'], '.1e')} "
                     f"| {u('decay_front', '.3e')} | {u('decay_back', '.3e')} | {u('decay_energy', '.3e')} "
                     f"| {u('wake_energy_k1', '.4g')} | {m.energy * m.units['energy']:.6g} |")
        record["measurements"].append({"eps": eps, "nu": nu, **{k: v for k, v in m.summary().items()},
                                       "uncertainty": {k: {"value": q.value, "error": q.error,
                                                           "variations": q.variations} for k, q in unc.items()},
                                       "wall_s_total": time.perf_counter() - t0})
        print(lines[-1], flush=True)
    lines += ["", "Energy balance on the lattice itself: the pulse's energy loss per site, -dlnE/dj x E, against "
              "the wake energy per site left behind it:", "",
              "| eps~ | nu | -dE/dj | wake energy /site | ratio |", "|---|---|---|---|---|"]
    for (eps, nu), m in out.items():
        loss = m.decay_energy * m.energy * m.units["energy"]
        wake = m.wake_energy * m.units["energy"]
        lines.append(f"| {eps:g} | {nu:g} | {loss:.4g} | {wake:.4g} | {loss / wake:.3f} |")
    lines.append("")
    return out


def verdict_section(measured, lines, record, relax=True):
    from nanoptera.emergent.verdict import candidates, compare

    lines += ["## 2. Verdict: the pulse against the computed waves of its speed", "",
              "amplitude: the higher hump; profile: max |R_lattice - R_candidate| on |xi| <= 3 over the "
              "lattice's height, at the best shift; decay: -d ln E / dj per site (0 = steady); ratio: "
              "candidate / lattice decay.", ""]
    for (eps, nu), m in measured.items():
        t0 = time.perf_counter()
        rows = compare(m, candidates(nu, m.speed_k1, relax=relax))
        lines += [f"### eps~ = {eps:g}, nu = {nu:g}: c = {m.speed_k1:.6f}", "",
                  "| wave | status | amplitude | vs lattice | profile diff | tail behind | tail ahead | decay | ratio |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            if "amplitude" not in r:
                lines.append(f"| {r['name']} | {r['status'][:60]} | – | – | – | – | – | – | – |")
                continue
            lines.append(f"| {r['name']} | {r['status']} | {r['amplitude']:.6g} | {r['amplitude_error']:+.2e} | "
                         f"{r['profile_difference']:.2e} | {r['tail_behind']:.4g} | {r['tail_ahead']:.1e} | "
                         f"{r['decay_energy']:.3e} | {r['decay_ratio']:.3f} |")
        lines.append("")
        record["verdict"].append({"eps": eps, "nu": nu, "rows": rows, "wall_s": time.perf_counter() - t0})
        print("\n".join(lines[-len(rows) - 4:]), flush=True)
    from nanoptera.waves.multihump import solve_multihump
    from nanoptera.waves.onesided import causal_wake, wake_energy_per_site

    lines += ["### The wake: measured against the causal residue", "",
              "2 r |F_hat(k0)| of the lattice pulse's own core (|xi| < 8, asymmetric) and 2 |T| of the even "
              "two-hump core of the same speed, against the wake measured behind the pulse; and the energy "
              "decay e_w(wake)/E that each wake gives, against the measured -dlnE/dj.", "",
              "| eps~ | nu | wake measured | 2r|F_hat| (lattice core) | ratio | 2|T| (even core) | ratio | "
              "e_w(measured wake)/E / decay | e_w(2|T|)/E / decay |", "|---|---|---|---|---|---|---|---|---|"]
    for (eps, nu), m in measured.items():
        f = m.units["strain"]
        wm = m.tail_behind * f
        wl = causal_wake(m.xi, m.profile * f, nu, m.speed_k1)
        mh = solve_multihump(nu, m.speed_k1, wavelengths=12)
        we = 2 * abs(mh.tail_coefficient)
        k = mh.wave.tail_wavenumber
        E = m.energy * m.units["energy"]
        lines.append(f"| {eps:g} | {nu:g} | {wm:.4g} | {wl:.4g} | {wl / wm:.3f} | {we:.4g} | {we / wm:.3f} | "
                     f"{wake_energy_per_site(wm, nu, k) / E / m.decay_energy:.3f} | "
                     f"{wake_energy_per_site(we, nu, k) / E / m.decay_energy:.3f} |")
    lines.append("")
    print("\n".join(lines[-len(measured) - 1:]), flush=True)


def branch_section(nu, lines, record):
    from nanoptera.waves import symbol
    from nanoptera.waves.multihump import trace_branch

    down = trace_branch(nu, np.round(np.arange(2.2, 1.55, -0.1), 10))   # from the lattice's speed both ways
    up = trace_branch(nu, np.round(np.arange(2.3, 3.15, 0.1), 10), seed_wave=down[0])
    br = down[::-1] + up
    lines += [f"## 3. The two-hump branch at nu = {nu:g} (box 12 + 1/2 wavelengths, dx = 0.02)", "",
              "| c | status | amplitude | amplitude/c^4 | humps apart d | k0 d / pi | T (signed) | tail/core (box) "
              "| real-space residual |", "|---|---|---|---|---|---|---|---|---|"]
    for w in br:
        lines.append(f"| {w.wave.c:.2f} | {w.status} | {w.amplitude:.6g} | {w.amplitude / w.wave.c ** 4:.5f} | "
                     f"{w.separation:.4f} | {symbol.k0(nu, w.wave.c) * w.separation / math.pi:.4f} | "
                     f"{w.tail_coefficient:+.3e} | {w.wave.tail_amplitude / w.amplitude:.2e} | "
                     f"{w.wave.real_space_residual:.1e} |")
        record["branch"].append(w.summary())
    lines.append("")
    print("\n".join(lines[-len(br) - 2:]), flush=True)


def tail_zero_section(nus, measured, lines, record):
    from nanoptera.waves import symbol
    from nanoptera.waves.multihump import solve_multihump, tail_zero_curve

    nus = sorted(set(nus) | set(CURVE_NUS))
    start = PAPER[1]
    up = tail_zero_curve([n for n in nus if n >= start], 2.1, 2.3)
    down = tail_zero_curve([n for n in nus if n <= start][::-1], 2.1, 2.3)
    curve = sorted(down[1:] + up, key=lambda z: z.nu)
    lines += ["## 4. Tail zero of the two-hump branch: c*(nu)", "",
              "Signed tail coefficient T = r int F cos(k0 xi) of the even two-hump wave (box of 12 + 1/2 "
              "wavelengths) brought to zero in c (Illinois, |dc| < 1e-8), continued in nu.", "",
              "| nu | c* | amplitude | humps apart d | k0 d / pi | tail at c* | status |", "|---|---|---|---|---|---|---|"]
    for z in curve:
        w = z.wave
        lines.append(f"| {z.nu:g} | {z.c:.8f} | {w.amplitude:.6g} | {w.separation:.5f} | {z.k0_separation:.4f} | "
                     f"{w.wave.tail_amplitude:.1e} | {z.status} |")
        record["tail_zero"].append({"nu": z.nu, "c": z.c, "amplitude": w.amplitude, "separation": w.separation,
                                    "k0_separation": z.k0_separation, "status": z.status, "message": z.message})
    lines += ["", "Lattice pulses against the curve (T/A: the two-hump wave's tail coefficient at the pulse's "
              "speed over its amplitude):", "",
              "| eps~ | nu | c (lattice) | c*(nu) | c/c* - 1 | T/A at c | k0 d / pi (lattice d) |", "|---|---|---|---|---|---|---|"]
    zs = {round(z.nu, 10): z for z in curve if z.status == "converged"}
    for (eps, nu), m in measured.items():
        z = zs.get(round(nu, 10))
        mh = solve_multihump(nu, m.speed_k1, wavelengths=12)
        kd = symbol.k0(nu, m.speed_k1) * m.separation / math.pi
        cs = z.c if z else math.nan
        lines.append(f"| {eps:g} | {nu:g} | {m.speed_k1:.6f} | {_f(cs, '.6f')} | {_f(m.speed_k1 / cs - 1, '+.4f')} | "
                     f"{mh.tail_coefficient / mh.amplitude:+.2e} | {kd:.4f} |")
    lines.append("")
    print("\n".join(lines[-12:]), flush=True)
    return zs


def families_section(nu, c_lattice, c_star, lines, record):
    """Two-hump branches through nanoptera.families (pseudo-arclength, k0 box): the 'tail_zero' events."""
    from nanoptera.families.options import BoxOptions
    from nanoptera.families.problem import FamilyProblem
    from nanoptera.families.trace import default_options, trace
    from nanoptera.waves.multihump import solve_multihump

    lines += ["## 4b. The same through `nanoptera.families`", "",
              "Pseudo-arclength continuation (`families.trace`, k0 box of 12 + 1/2 wavelengths, N = 1536) "
              "from a two-hump start; the tail zero is the driver's `tail_zero` event of the fitted far field "
              "(not the residue coefficient).", "",
              "| branch | from | to | status | points | tail_zero event | expected | difference | wall s |",
              "|---|---|---|---|---|---|---|---|---|"]
    slope = None
    for param, start, stop, fixed in (("c", 2.10, 2.26, nu), ("nu", 0.095, 0.11, c_lattice)):
        t0 = time.perf_counter()
        mh = solve_multihump(nu if param == "c" else start, start if param == "c" else c_lattice, wavelengths=12,
                             n_points=1536)
        fam = FamilyProblem(mh.wave.N, 12, box_phase=0.5, param=param)
        kw = {"nu": fixed} if param == "c" else {"c": fixed}
        res = trace(param, start, stop, box=BoxOptions(n_points=mh.wave.N, L_target=mh.wave.L, box_reference="k0"),
                    start_solution=(fam, mh.wave.u), options=default_options(max_steps=120), **kw)
        zs = [e["value"] for e in res.summary()["events"] if e["name"] == "tail_zero"]
        if param == "c":
            expected, label = c_star, f"c*({nu:g}) = {c_star:.8f} (tail_zero)"
        else:  # the curve c*(nu) through the zero, linear between its neighbours in the table of section 4
            zs_curve = sorted((z["nu"], z["c"]) for z in record["tail_zero"] if z["status"] == "converged")
            lo = max((z for z in zs_curve if z[1] >= c_lattice), key=lambda z: z[0])
            hi = min((z for z in zs_curve if z[1] < c_lattice), key=lambda z: z[0])
            expected = lo[0] + (c_lattice - lo[1]) * (hi[0] - lo[0]) / (hi[1] - lo[1])
            label = f"nu on the c*(nu) table, linear: {expected:.6f}"
        z = zs[0] if zs else math.nan
        lines.append(f"| {param} ({'nu' if param == 'c' else 'c'} = {fixed:g}) | {start:g} | {stop:g} | "
                     f"{res.status} | {len(res.branch)} | {z:.10g} | {label} | {z - expected:+.1e} | "
                     f"{time.perf_counter() - t0:.1f} |")
        record["families"].append({"param": param, "fixed": fixed, "tail_zero": zs, "expected": expected,
                                   "status": str(res.status)})
    lines.append("")
    print("\n".join(lines[-4:]), flush=True)


def release_section(nu, c, c_star, lines, record, t_end=200.0):
    from nanoptera import solve_wave
    from nanoptera.emergent import measure_release
    from nanoptera.waves import verify
    from nanoptera.waves.multihump import solve_multihump
    from nanoptera.waves.onesided import one_sided_wave, wake_energy_per_site, with_one_sided

    lines += [f"## 5. Released on the lattice for {t_end:g} time units (nu = {nu:g}, c = {c:.6f})", "",
              "Symmetric waves: `verify` (front tail kept over the chain ahead, back tail cut at W): prediction "
              "steady. Cores released with both tails cut (`measure_release`, pulse measured over the 20 contacts "
              f"after c t = {c * t_end:.0f} sites): prediction the one-sided wave, losing energy at the rate of "
              "its wake e_w/E (first-order causal wave; leading order e_w(2|T|)/E in brackets).", "",
              "| released | prediction | speed error | amplitude drift | profile error | -dlnE/dj | wake behind | "
              "passed / status | wall s |", "|---|---|---|---|---|---|---|---|---|"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        one = solve_wave(nu, c, wavelengths=10, box_phase=0.5)
    two = [solve_multihump(nu, c * f, wavelengths=12) for f in (1 - 1e-3, 1.0, 1 + 1e-3)]
    star = solve_multihump(nu, c_star, wavelengths=20, box_phase=0.3)
    for name, w in (("symmetric 1-hump", one), ("symmetric 2-hump", two[1].wave),
                    ("solitary 2-hump at c*", star.wave)):
        if not w.converged:
            lines.append(f"| {name} | steady | – | – | – | – | – | {w.status} | – |")
            continue
        r = verify(w, t_end=t_end)
        lines.append(f"| {name} | steady | {r.speed_error:.1e} | {r.amplitude_drift:.1e} | {r.profile_error:.1e} | "
                     f"– | {_f(r.tail_persistence, '.3f')} (persistence) | {r.passed} | {r.wall_s:.1f} |")
        record["release"].append({"name": name, **{k: v for k, v in r.summary().items()}})
        print(lines[-1], flush=True)
    os2 = one_sided_wave(two[1].wave, family=(two[0].wave, two[2].wave))
    pred2 = wake_energy_per_site(os2.wake_amplitude, nu, os2.wake_wavenumber) / os2.energy
    pred2_lo = wake_energy_per_site(os2.wake_amplitude_leading, nu, os2.wake_wavenumber) / os2.energy
    pred1 = math.nan
    if one.converged:
        os1 = with_one_sided(one).one_sided
        if os1 is not None:
            pred1 = wake_energy_per_site(os1.wake_amplitude, nu, os1.wake_wavenumber) / os1.energy
    relax = int(round(c * t_end))
    for name, w, pred in (("2-hump core, tails cut", two[1].wave, pred2), ("2-hump core at c*, tails cut", star.wave, 0.0),
                          ("1-hump core, tails cut", one, pred1)):
        if not w.converged:
            continue
        early = measure_release(w, relax=40)
        late = measure_release(w, relax=relax)
        what = f"{pred:.3e}" + (f" (leading order {pred2_lo:.3e})" if w is two[1].wave else "")
        lines.append(f"| {name} | -dlnE/dj = {what} | {late.speed / w.c - 1:+.1e} | "
                     f"{max(late.front_amplitude, late.back_amplitude if math.isfinite(late.back_amplitude) else 0) / w.amplitude - 1:+.2e} | – | "
                     f"{early.decay_energy:.3e} (t ~ 20), {late.decay_energy:.3e} (t ~ {t_end:g}) | "
                     f"{late.tail_behind:.4g} | {late.status}; {'2 humps' if math.isfinite(late.separation) else '1 hump'}, "
                     f"d = {_f(late.separation, '.4f')} | {early.wall_s + late.wall_s:.1f} |")
        record["release"].append({"name": name, "prediction": pred, "early": early.summary(), "late": late.summary()})
        print(lines[-1], flush=True)
    lines.append("")


def verdict_summary(record) -> list[str]:
    """The verdict in words, from the numbers of the paper's point (goal: core within 1 %, decay within 10 %)."""
    v = next(r for r in record["verdict"] if (r["eps"], r["nu"]) == PAPER)
    rows = {r["name"]: r for r in v["rows"]}
    ok = [n for n, r in rows.items() if n != "lattice pulse" and "amplitude" in r
          and abs(r["amplitude_error"]) < 0.01 and r["profile_difference"] < 0.01 and abs(r["decay_ratio"] - 1) < 0.1]
    lat = rows["lattice pulse"]
    out = ["## Verdict (eps~ = 0.105, nu = 0.10245)", ""]
    out.append(f"Goal: a candidate whose core matches within 1 % and whose decay rate matches within 10 %. "
               f"Met by: {', '.join(ok) if ok else 'none'}.")
    for name in ("symmetric 1-hump", "symmetric 2-hump", "one-sided 2-hump", "relaxed 2-hump"):
        r = rows.get(name)
        if r is None or "amplitude" not in r:
            continue
        out.append(f"* {name}: amplitude {r['amplitude_error']:+.2e}, profile on |xi| <= 3 "
                   f"{r['profile_difference']:.2e}, tail behind {r['tail_behind']:.4g} (lattice "
                   f"{lat['tail_behind']:.4g}), ahead {r['tail_ahead']:.1e}, decay {r['decay_ratio']:.3f} x the lattice's "
                   f"{lat['decay_energy']:.3e} per site.")
    out.append("")
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="the paper's point only, no uncertainty variations")
    ap.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "docs" / "validation" / "emergent.md"))
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    points = [PAPER] if args.quick else [PAPER, *OTHERS, SINGLE]
    lines = ["# The wave the impact distils: measurements", "",
             f"Generated by `python scripts/emergent_wave.py{' --quick' if args.quick else ''}`. "
             "Lattice runs: DOP853, rtol 1e-11, "
             "atol 1e-14, 400 beads, beads 1-40 plain, impulse V0 = 1 on bead 1 (eq. (32) units); everything "
             "below in kappa = 1 units (c = c~/sqrt(eps~), R = Delta~/eps~^2, E = E~/eps~^5).", ""]
    record = {"measurements": [], "verdict": [], "branch": [], "tail_zero": [], "families": [], "release": []}
    measured = measurement_section(points, lines, record)
    two_hump = {k: m for k, m in measured.items() if math.isfinite(m.separation)}
    verdict_section(two_hump, lines, record)
    nus = sorted({nu for _, nu in two_hump})
    branch_section(PAPER[1], lines, record)
    zs = tail_zero_section(nus, two_hump, lines, record)
    m = measured[PAPER]
    families_section(m.nu, m.speed_k1, zs[round(m.nu, 10)].c, lines, record)
    release_section(m.nu, m.speed_k1, zs[round(m.nu, 10)].c, lines, record)
    lines[4:4] = verdict_summary(record)
    lines.append(f"Total {time.perf_counter() - t0:.0f} s.")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n")
    out.with_suffix(".json").write_text(json.dumps(record, indent=1, default=lambda o: float(o) if np.isscalar(o) else str(o)) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    sys.exit(main())
