"""Bratu benchmark for the generic ``continuation`` package.

The 1-D Bratu problem ``u'' + lam e^u = 0`` (second-order differences, ``n`` unknowns) is
continued by pseudo-arclength from ``lam = 1`` on the lower branch, round the fold, back to the
bound ``lam = 1`` on the upper branch, with folds and (matrix-free, bordered) branch points
monitored. Two preconditioners supplied by the problem: the exact tridiagonal Jacobian
(banded LU, O(n)) and the frozen Laplacian. Reported: points, wall time and cost per step,
Newton / GMRES iterations per step, special points found, and the located fold against the
continuum value (the discretization error, O(h^2)).

Run ``python benchmarks/bench_continuation.py`` (writes ``docs/benchmarks/continuation.md``).
"""
from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from continuation import ContinuationOptions, NewtonOptions, continuation  # noqa: E402
from continuation.examples import BRATU_FOLD, Bratu  # noqa: E402

OUT = Path(__file__).resolve().parents[1] / "docs" / "benchmarks" / "continuation.md"
#: leading error coefficient of the discrete fold, lam_n = lam* - C h^2 + O(h^4), fitted from
#: n = 20..320 in tests/continuation/test_bratu.py's setting (C h^2 at n = 320: 1.82810)
H2_COEFF = 1.82810


def tolerance(n: int) -> float:
    """About 30x the roundoff floor of the residual, ~ 6e-16 n^2 (entries scale as 1/h^2)."""
    return max(1e-10, 2e-14 * n**2)


def run(n: int, exact: bool, repeat: int = 1, bp: bool = True) -> dict:
    pb = Bratu(n, exact_preconditioner=exact)
    opts = ContinuationOptions(ds=0.1, ds_min=1e-8, ds_max=0.5, max_steps=400, p_min=1.0,
                               p_max=4.0, bp_method="bordered", detect_branch_points=bp,
                               save_solutions=False,
                               newton=NewtonOptions(tol=tolerance(n), krylov_rtol=max(1e-8, 1e-16 * n**2),
                                                    krylov_maxiter=400, krylov_restart=100,
                                                    max_iter=12))
    best = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        br = continuation(pb, np.zeros(n), {"lam": 1.0}, "lam", options=opts)
        wall = time.perf_counter() - t0
        if best is None or wall < best[0]:
            best = (wall, br)
    wall, br = best
    steps = len(br) - 1
    folds = [f.param("lam") for f in br.folds]
    return {"n": n, "precond": "banded LU (exact)" if exact else "Laplacian (frozen)",
            "bp_test": f"bordered, k={opts.bp_vectors}" if bp else "off",
            "points": len(br), "steps": steps, "wall_s": wall, "ms_per_step": 1e3 * wall / max(steps, 1),
            "us_per_step_per_unknown": 1e6 * wall / max(steps, 1) / n,
            "newton_per_step": br.info.get("newton_total", 0) / max(steps, 1),
            "krylov_per_step": br.info.get("krylov_total", 0) / max(steps, 1),
            "locate_krylov": br.info.get("locate_krylov", 0),
            "rejected": br.info["n_rejected"], "folds": folds,
            "bps": len(br.branch_points) if bp else "–", "status": br.status, "message": br.message,
            "fold_err": abs(folds[0] - BRATU_FOLD) if folds else float("nan"),
            "fold_vs_h2": (folds[0] - (BRATU_FOLD - H2_COEFF / (n + 1) ** 2)) if folds else float("nan"),
            "tol": tolerance(n)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1000, 10000, 100000])
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    rows = []
    for exact, bp in ((True, True), (False, True), (True, False)):
        for n in args.sizes:
            r = run(n, exact, args.repeat, bp)
            rows.append(r)
            print(f"n={n:>7} {r['precond']:<20} bp={r['bp_test']:<14} steps={r['steps']:>4} wall={r['wall_s']:.2f}s "
                  f"{r['ms_per_step']:.2f} ms/step newton/step={r['newton_per_step']:.2f} "
                  f"krylov/step={r['krylov_per_step']:.2f} folds={r['folds']} bps={r['bps']} "
                  f"status={r['status']}", flush=True)
    lines = [
        "# Continuation benchmark: 1-D Bratu",
        "",
        "`python benchmarks/bench_continuation.py` — pseudo-arclength (secant) from `lam = 1` on the",
        "lower branch round the fold back to the bound `lam = 1` on the upper branch; folds and",
        "matrix-free (block-bordered, `bp_vectors` k = 3: 3k GMRES solves per point) branch-point test",
        "monitored, or switched off to show the corrector's own cost; GMRES on the bordered system with",
        "the problem's preconditioner in the bordering preconditioner (GMRES rtol max(1e-8, 1e-16 n²),",
        "above the floor ε·cond). Newton tolerance ~30x the residual's roundoff floor",
        "(`max(1e-10, 2e-14 n^2)`, the residual scales as 1/h^2).",
        f"Machine: {platform.processor() or platform.machine()}, 1 thread, shared with other jobs (timings noisy).",
        "",
        "| n | preconditioner | BP test | steps | wall (s) | ms / step | µs / step / unknown | Newton / step | GMRES it. / step | GMRES it. locating | rejected | folds found | BPs found | located fold − λ* | located − (λ* − C h²) | status |",
        "|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|",
    ]
    for r in rows:
        folds = ", ".join(f"{f:.10f}" for f in r["folds"]) or "–"
        lines.append(f"| {r['n']} | {r['precond']} | {r['bp_test']} | {r['steps']} | {r['wall_s']:.2f} | "
                     f"{r['ms_per_step']:.2f} | {r['us_per_step_per_unknown']:.3f} | "
                     f"{r['newton_per_step']:.2f} | {r['krylov_per_step']:.1f} | {r['locate_krylov']} | {r['rejected']} | "
                     f"{folds} | {r['bps']} | {r['fold_err']:.2e} | {r['fold_vs_h2']:.1e} | {r['status']} |")
    lines += ["", "Wall time includes everything (corrector, tangents, test functions, locating the",
              "fold, which the 'GMRES it. locating' column counts separately; the GMRES iterations per",
              "step include the branch-point test's). λ* = 3.513830719125162",
              "is the continuum fold: `located fold − λ*` is the O(h²) discretization error; the next",
              "column subtracts its leading term C h² (C = 1.82810, fitted at n ≤ 320), leaving the",
              "location + O(h⁴) + roundoff error (the Newton tolerance is loose at n = 10⁵, 2e-4, because",
              "the residual's roundoff floor is ~6e-16 n²). Location alone is checked to 1e-10 against",
              "an independent dense extended-system solve in `tests/continuation/test_bratu.py`.",
              "Status 1 = landed on the bound λ = 1 on the upper branch. The rows with the branch-point",
              "test off give the corrector's own cost; the difference is the matrix-free test (3k = 9",
              "bordered GMRES solves per point, plus its share of the location), which no longer loses",
              "branch points (tests/continuation/test_branch_points.py, Allen–Cahn) but is the larger cost.",
              ""]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
