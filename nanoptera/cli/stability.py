"""``nanoptera stability``: Floquet stability of one traveling wave, or of every point of a stored branch.

Examples::

    nanoptera stability --nu 0 --c 1 --sites 20 --json
    nanoptera stability --nu 0.05 --c 1 --geometry open --json
    nanoptera stability data/families_nu_c1.h5 --points 8 --no-write --json
"""
from __future__ import annotations

import argparse

_HELP = """Floquet multipliers of a traveling wave on a ring of N sites (eigenvalues of
Shift^-1 Phi(1/c)) and on the open (cut) chain, the periodic tail's own spectrum, and a
verdict: stable, reentry (ring-only growth through the far field), core_unstable or
tail_unstable. With FILE (a family file of `nanoptera trace`): every stored point, written
to the group /stability/<branch> of that file. See docs/stability.md."""


def add_box_options(p) -> None:
    """The wave's box and grid, the spectrum reported and the monodromy's integrator
    (``--sites``, ``--L-target``, ``--dx``, ``--geometry``, ``--method``)."""
    p.add_argument("--sites", type=int, default=None,
                   help="ring of N sites, the wave's box L = N (default: chosen by the tail near --L-target)")
    p.add_argument("--L-target", type=float, default=48.0, dest="L_target", help="box aimed at (default 48)")
    p.add_argument("--dx", type=float, default=0.025, help="grid spacing of the wave (default 0.025)")
    p.add_argument("--geometry", default="ring", help="spectrum reported: ring (default) or open")
    p.add_argument("--method", default="rk8", help="integrator: rk8 (default) or rk4")


def register(subparsers) -> None:
    from ._tolerance import stability_help

    p = subparsers.add_parser("stability", help="Floquet stability of a traveling wave or of a stored branch",
                              description=_HELP + "\n\n" + stability_help(),
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("file", nargs="?", default=None, metavar="FILE.h5",
                   help="family file: analyse its stored points (instead of --nu/--c)")
    p.add_argument("--nu", type=float, default=None, help="mass ratio nu >= 0 (one wave)")
    p.add_argument("--c", type=float, default=None, help="wave speed c > 0 (one wave)")
    add_box_options(p)
    p.add_argument("--steps-per-period", type=int, default=None, help="steps of a kink-free period")
    p.add_argument("--min-steps", type=int, default=None, help="steps per kink interval")
    p.add_argument("--solver", default="auto", help="auto (default: dense up to 400 sites, krylov above), dense, krylov or arnoldi")
    p.add_argument("--n-leading", type=int, default=10, help="leading multipliers wanted from krylov/arnoldi (default 10)")
    p.add_argument("--growth-tol", type=float, default=5e-3, help="growth per time unit that counts (default 5e-3)")
    p.add_argument("--name", default=None, help="branch in FILE (default: the only one)")
    p.add_argument("--refine", type=int, default=2, help="grid refinement of stored points (default 2)")
    p.add_argument("--points", default=None, help="stored solutions to analyse, e.g. 3,8,10 (default all)")
    p.add_argument("--no-write", action="store_true", help="do not write the results into FILE")
    p.add_argument("--overwrite", action="store_true", help="replace stored results of the branch (or --plot)")
    p.add_argument("--plot", metavar="FILE.png", default=None,
                   help="draw the multipliers with the unit circle (one wave)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    from ._common import add_progress

    add_progress(p)
    p.set_defaults(func=run, option_of={"floquet": "--method"})


def _options(args):
    from nanoptera.stability import FloquetOptions, StabilityOptions

    fl = FloquetOptions(method=args.method, steps_per_period=args.steps_per_period, min_steps=args.min_steps,
                        solver=args.solver, n_leading=args.n_leading)
    return StabilityOptions(floquet=fl, growth_tol=args.growth_tol)


def run(args) -> int:
    from nanoptera._validation import check_choice, check_out_path, check_real
    from nanoptera.cli._common import emit_json

    check_choice("geometry", args.geometry, ("ring", "open"))
    opts = _options(args)
    if args.file is not None:
        if args.nu is not None or args.c is not None:
            raise ValueError("--nu and --c must not be given with FILE (the stored points carry them)")
        return _run_file(args, opts)
    if args.nu is None or args.c is None:
        raise ValueError("--nu and --c are required without FILE")
    check_real("nu", args.nu, 0.0, 100.0)
    check_real("c", args.c, 0.0, 10.0, lo_open=True)
    if args.plot:
        check_out_path("plot", args.plot, exist_ok=args.overwrite, suffix=".png")
    from nanoptera.stability import stability_of

    r = stability_of(args.nu, args.c, args.sites, geometry=args.geometry, options=opts, L_target=args.L_target,
                     dx=args.dx)
    out = r.summary()
    from ._tolerance import stability_tolerance

    out["tolerance"] = stability_tolerance([out.get("ring"), out.get("open")], opts, args.c)
    if args.plot and r.status == "ok":
        from nanoptera.figures.spectrum import plot_spectrum

        out["plot"] = str(plot_spectrum(r, args.plot, overwrite=args.overwrite))
    if args.json:
        emit_json(out)
    else:
        for key in ("nu", "c", "n_sites", "geometry", "verdict", "max_multiplier", "growth_rate", "tail_over_core",
                    "status", "message", "wall_s"):
            print(f"{key:16s} {out[key]}")
    return 0 if r.status == "ok" else 1


def _print_row(args, param: str, row: dict) -> None:
    """One analysed point on stdout (text output only)."""
    if not args.json:
        print(f"point {row['point']:4d}  {param} = {row[param]:.5f}  N = {row['n_sites']:4d}  "
              f"{row['verdict'] or row['status']:14s} growth {row['growth_rate']:.4g}  "
              f"tail/core {row['tail_over_core']:.3g}", flush=True)


def _run_file(args, opts) -> int:
    import math
    import time

    from nanoptera._validation import check_int
    from nanoptera.cli._common import emit_json
    from nanoptera.families import read_branch
    from nanoptera.families.release import refined_wave
    from nanoptera.stability.branch import check_writable, point_row, write_stability

    t0 = time.perf_counter()
    stored = read_branch(args.file, args.name)
    n = len(stored.solutions["point"])
    points = range(n)
    if args.points:
        try:
            points = [int(x) for x in args.points.split(",")]
        except ValueError:
            raise ValueError(f"points must be comma-separated integers; got {args.points!r}") from None
        points = [check_int("points", p, 0, n - 1) for p in points]
    if not args.no_write:
        check_writable(args.file, stored.name, args.overwrite)
    rows = []
    from ._common import bar_of

    bar = bar_of(args, len(points), "stability", unit="point")
    try:
        for j in points:
            point, rec, wave, _ = refined_wave(stored, j, args.refine)
            row = point_row(point, stored.param, rec[stored.param], rec["amplitude"], wave, opts)
            rows.append(row)
            bar.update(1)
            _print_row(args, stored.param, row)
    finally:
        bar.close()
    if not args.no_write:
        write_stability(args.file, stored.name, stored.param, rows, refine=args.refine, options=opts)
    wall = time.perf_counter() - t0
    keys = ("point", stored.param, "n_sites", "verdict", "status", "growth_rate", "ring_growth", "open_growth",
            "tail_growth", "max_multiplier", "tail_over_core", "message")
    if args.json:
        from ._tolerance import stability_tolerance

        # the rows keep no structure checks: multiplier_error is not measured here (None)
        emit_json({"branch": stored.name, "param": stored.param, "wall_s": wall, "written": not args.no_write,
                   "tolerance": stability_tolerance(rows, opts, math.nan),
                   "points": [{k: row[k] for k in keys} for row in rows]})
    else:
        print(f"{len(rows)} points in {wall:.1f} s" + ("" if args.no_write else f", written to {args.file}"))
    return 0 if all(r["status"] == "ok" for r in rows) else 1
