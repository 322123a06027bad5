"""``nanoptera stability-chart``: the verdicts of the canonical-tail waves over a (nu, c) grid.

Examples
--------
::

    nanoptera stability-chart --nu 0.02:0.3:10 --c 0.8:1.6:8 --store chart.h5 --plot chart.png
    nanoptera stability-chart --nu 0.02:0.3:10 --c 0.8:1.6:8 --store chart.h5 --resume   # after a kill
    nanoptera stability-chart --nu 0.05,0.2 --c 0.9,1.2 --json --quiet
    nanoptera stability-chart ... --scheduler tcp://10.0.0.5:8786                      # a real cluster
"""
from __future__ import annotations

import argparse
import sys

from ._common import check_store_name, emit_json

_HELP = """The Floquet verdict of the canonical-tail traveling wave (eqs. (35)-(36)) at every
(nu, c) of a grid: the wave solved in a box of N sites (N near --L-target holding m + 1/2
tail wavelengths), its multipliers on the ring and the open chain and, where the ring
grows, those of its periodic tail alone. Verdicts: stable, reentry (ring-only growth
through the far field), core_unstable, tail_unstable; a wave that does not converge is a
failed point. Runs on Dask like `nanoptera sweep` and stores every point in a resumable
HDF5 file; --plot draws the verdicts and growth rates with the anti-resonance curves
c_n(nu) = sqrt(1 + 1/nu)/(2 pi n). Ranges are start:stop:count (inclusive), a value, or
v1,v2,... See docs/stability.md."""

#: said once on stderr before a chart first compiles the Floquet kernels on a machine
COMPILE_NOTE = "compiling the Floquet kernels, once per machine, about 10 s"


def _kernels_compiled() -> bool:
    """Whether every stability kernel is compiled in this process or held by numba's on-disk
    cache for the current source (a first chart then compiles nothing)."""
    from numba.core.registry import CPUDispatcher

    from nanoptera.stability import _kernels

    for kernel in vars(_kernels).values():
        if not isinstance(kernel, CPUDispatcher) or kernel.signatures:
            continue
        try:
            if not kernel._cache._cache_file._load_index():   # numba's cache index of the kernel
                return False
        except Exception:   # another numba: no way to tell, assume it is compiled
            continue
    return True


def compile_note(quiet: bool, *, stream=None) -> bool:
    """Say :data:`COMPILE_NOTE` on stderr if the Floquet kernels are not compiled yet."""
    if quiet or _kernels_compiled():
        return False
    print(COMPILE_NOTE, file=stream or sys.stderr, flush=True)
    return True


def register(subparsers) -> None:
    from ._tolerance import stability_help
    from .stability import add_box_options
    from .sweep import add_execution_options

    p = subparsers.add_parser("stability-chart", help="stability verdicts of traveling waves over a (nu, c) grid",
                              description=_HELP + "\n\n" + stability_help(),
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--nu", required=True, help="mass ratios nu >= 0, e.g. 0.02:0.3:10")
    p.add_argument("--c", required=True, help="wave speeds c > 0, e.g. 0.8:1.6:8")
    p.add_argument("--store", default=None, metavar="FILE.h5",
                   help="HDF5 file for the results (needed for --resume); the chart is also printed as a table "
                        "unless --json")
    p.add_argument("--resume", action="store_true", help="continue --store, skipping stored points")
    p.add_argument("--plot", metavar="FILE.png", default=None,
                   help="draw the verdicts and growth rates with the anti-resonance curves")
    p.add_argument("--overwrite", action="store_true", help="replace an existing --plot file (--resume does too)")
    p.add_argument("--json", action="store_true",
                   help="print the axes and per-point arrays (nu outer, c inner) as JSON")
    w = p.add_argument_group("waves and spectra")
    add_box_options(w)
    w.add_argument("--growth-tol", type=float, default=5e-3,
                   help="growth per time unit that counts as unstable (default 5e-3)")
    w.add_argument("--no-tail", action="store_true",
                   help="skip the periodic tail's own spectrum (faster; no tail_unstable verdict)")
    w.add_argument("--check-L-target", type=float, default=None, dest="check_L_target",
                   help="solve and analyse each wave again in a box near this many sites and store that "
                        "verdict too (whether it holds in another N; about twice the cost)")
    add_execution_options(p)
    p.set_defaults(func=run)


def _settings(args):
    from nanoptera.sweeps import ChartSettings

    return ChartSettings(sites=args.sites, L_target=args.L_target, dx=args.dx, geometry=args.geometry,
                         method=args.method, growth_tol=args.growth_tol, tail=not args.no_tail,
                         check_L_target=args.check_L_target)


def run(args) -> int:
    from nanoptera._validation import check_out_path
    from nanoptera.sweeps import WAVE_AXES, Grid
    from nanoptera.sweeps.chart import StabilityChart

    from .sweep import _run

    grid = Grid.from_ranges(args.nu, args.c, axes=WAVE_AXES)
    settings = _settings(args)
    if args.resume and args.store is None:
        raise ValueError("--resume needs --store FILE.h5")
    check_store_name("store", args.store)
    if args.plot:
        check_out_path("plot", args.plot, suffix=".png", exist_ok=args.overwrite or args.resume)
    res = _run(args, grid, "growth_rate", settings, args.store, "stability chart", note=compile_note)
    chart = StabilityChart.from_sweep(res)
    plot = None
    if args.plot:
        from nanoptera.figures.stability_chart import plot_stability_chart

        plot = str(plot_stability_chart(chart, args.plot, overwrite=True))
    if args.json:
        out = chart.summary()
        out.update(status=res.status, success=res.success, message=res.message, n_computed=res.n_computed,
                   n_skipped=res.n_skipped, n_failed=res.n_failed, wall_s=res.wall_s, where=res.where,
                   chunk_size=res.chunk_size, cost_per_point_s=res.cost_per_run_s,
                   cpu_per_point_s=res.cpu_per_run_s, store=args.store, plot=plot)
        from ._tolerance import chart_tolerance

        out["tolerance"] = chart_tolerance(settings)
        emit_json(out)
    else:
        stored = f"; stored in {args.store}" if args.store else ""
        drawn = f"; drawn in {plot}" if plot else ""
        print(chart.report(), file=sys.stdout)
        if not args.quiet:
            print(f"{res.message}{stored}{drawn}", file=sys.stderr)
    return 0 if res.status != "interrupted" else 1
