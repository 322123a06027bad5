"""Why the fold of the c = 1 nu-branch moves with the box, and what is left of it when the box
holds the measured tail (docs/families.md, "Folds").

``natural`` (default, ~10 s): natural continuation in nu with :func:`nanoptera.waves.solve_wave`
at fixed wavelength count m and box phase 1/2, the box phase referenced to k0 (as the k0 family
problem does) or to the measured tail (``phase_reference="tail"``), in two boxes (m = 21,
L ~ 40; m = 42, L ~ 80). Prints amplitude, tail amplitude and the tail phase the box holds.

``arclength`` (~15 s): pseudo-arclength continuation of the tail-box problem
(:class:`nanoptera.families.TailBoxProblem`, L solved with the branch) from nu = 0.1 to 0.3 in
one box each: m = 21 (N = 1024), m = 42 (N = 2048, the same dx) and m = 21 (N = 2048, half the
dx: the grid error). Prints the folds found (dp/ds sign changes) and, at fixed nu (each value
re-solved by Newton from the nearest branch point), amplitude and tail amplitude in each box
and their relative differences.

    python scripts/fold_box_phase.py [natural] [arclength]
"""
from __future__ import annotations

import sys

import numpy as np

from nanoptera.waves import solve_wave

NUS = np.concatenate([np.arange(0.10, 0.14, 0.01), np.arange(0.14, 0.1601, 0.0025)])
#: boxes of the arclength comparison: (m, N)
BOXES = ((21, 1024), (42, 2048), (21, 2048))
COMPARE_NUS = np.round(np.arange(0.10, 0.3001, 0.02), 10)


def natural() -> None:
    for ref in ("k0", "tail"):
        for m, n_points in ((21, 1024), (42, 2048)):
            seed = None
            for nu in NUS:
                w = solve_wave(float(nu), 1.0, wavelengths=m, box_phase=0.5, phase_reference=ref,
                               n_points=n_points, seed=seed, homotopy=False, warn=False)
                print(f"{ref:4s} m={m} nu={nu:.4f} {w.status:18s} {w.kind:10s} amplitude={w.amplitude:.7f} "
                      f"tail={w.tail_amplitude:.5e} L={w.L:.3f} tail_box_phase={w.tail_box_phase:.3f}", flush=True)
                if w.status != "converged":
                    break
                seed = w.u


def tail_box_branch(m: int, N: int, nu0: float = 0.1, nu1: float = 0.3, c: float = 1.0):
    """Pseudo-arclength branch of the tail-box problem in one box; -> (problem, Branch, values at
    COMPARE_NUS: dict nu -> (amplitude, tail amplitude, L))."""
    from continuation import NewtonOptions, PseudoArclength, continuation, newton

    from nanoptera.families import TailBoxProblem, default_options
    from nanoptera.families.tailbox import window_start

    w = solve_wave(nu0, c, wavelengths=m, box_phase=0.5, n_points=N, phase_reference="tail", warn=False)
    p0 = {"nu": nu0, "c": c}
    prob = TailBoxProblem(N, m, window=window_start(w.L, N))
    U0 = prob.join(w.u, w.L / prob.L0(p0))
    mon = {k: (lambda k: (lambda U, p: prob.monitors(U, p)[k]))(k) for k in ("amplitude", "tail_amplitude", "L")}
    opt = default_options(p_min=nu0, p_max=nu1, max_steps=200, save_solutions=True)
    br = continuation(prob, U0, p0, "nu", algorithm=PseudoArclength(tangent="tangent"), options=opt, monitors=mon)
    nus = np.asarray(br.records["nu"])
    newton_opts = NewtonOptions(tol=1e-12, max_iter=20, krylov_rtol=1e-13, krylov_maxiter=400, krylov_restart=80)
    values = {}
    for nu in COMPARE_NUS:
        if not nus.min() - 1e-12 <= nu <= nus.max() + 1e-12:
            continue
        i = int(np.argmin(np.abs(nus - nu)))
        p = {"nu": float(nu), "c": c}
        r = newton(prob, br.solution(i), p, newton_opts)
        if r.converged:
            mo = prob.monitors(r.u, p)
            values[float(nu)] = (mo["amplitude"], mo["tail_amplitude"], mo["L"])
    return prob, br, values


def arclength() -> None:
    runs = {}
    for m, N in BOXES:
        prob, br, values = tail_box_branch(m, N)
        runs[(m, N)] = values
        print(f"tail box m={m} N={N}: {len(br)} points, nu in [{min(br.records['nu']):.6f}, "
              f"{max(br.records['nu']):.6f}], folds {[round(sp.param('nu'), 6) for sp in br.folds]}: {br.message}",
              flush=True)
    ref, other, fine = (runs[b] for b in BOXES)
    print("nu     amplitude(m=21)  tail(m=21)    L(m=21)   |m42-m21| amp  tail  |N2048-N1024| amp  tail")
    for nu in COMPARE_NUS:
        nu = float(nu)
        if nu not in ref:
            continue
        a, t, L = ref[nu]
        d = [abs(x[nu][0] / a - 1) if nu in x else np.nan for x in (other, fine)]
        e = [abs(x[nu][1] / t - 1) if nu in x else np.nan for x in (other, fine)]
        print(f"{nu:.2f}  {a:.9f}  {t:.6e}  {L:.4f}   {d[0]:.1e} {e[0]:.1e}   {d[1]:.1e} {e[1]:.1e}")


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parts = argv or ["natural"]
    for part in parts:
        if part not in ("natural", "arclength"):
            raise SystemExit(f"part must be one of ['natural', 'arclength']; got {part!r}")
    for part in parts:
        {"natural": natural, "arclength": arclength}[part]()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
