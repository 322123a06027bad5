"""``nanoptera trace | antiresonance | verify | plot``: nanopteron families (Sec. V of the paper).

* ``trace``: a branch in nu at fixed c (``--param nu --c C``) or in c at fixed nu
  (``--param c --nu NU``) by pseudo-arclength continuation, folds passed, tail extrema
  located, every point appended to an HDF5 family file (``--out``; ``--resume`` continues it).
* ``antiresonance``: one anti-resonance located as a minimum of the computed tail.
* ``verify``: stored points released on the lattice (:func:`nanoptera.waves.verify`).
* ``plot``: amplitude and tail amplitude along a stored branch, special points marked.
"""
from __future__ import annotations

import argparse
import math
import shlex
import sys
import textwrap

from ._common import add_progress, add_quiet

_TRACE_HELP = """Trace a nanopteron family by pseudo-arclength continuation of eq. (37), the
Fourier form of the traveling-wave equations (box following
the tail: m wavelengths + box phase, re-boxed when L leaves its window). Folds are passed and
located; extrema and zeros of the computed tail are located as events (tail_minimum = the
anti-resonances). Each point is appended to --out as it is accepted (a killed run leaves every
earlier point readable; --resume continues from the last one). See docs/families.md."""


def _add_box_args(p, *, newton: bool = True) -> None:
    """The box options; ``newton``: also --newton-tol (a command whose corrector takes it)."""
    g = p.add_argument_group("box and tolerances")
    g.add_argument("--n-points", type=int, default=1024, help="full grid size N (even; default 1024)")
    g.add_argument("--L-target", type=float, default=40.0, dest="L_target",
                   help="box length aimed at when (re)boxing (default 40)")
    g.add_argument("--box-phase", type=float, default=0.5, help="box phase phi in (0, 1) (default 0.5)")
    if newton:
        g.add_argument("--newton-tol", type=float, default=1e-11,
                       help="corrector tolerance (RMS residual; default 1e-11)")
    g.add_argument("--backend", default="pyfftw", choices=["pyfftw", "scipy", "numpy"], help="FFT backend")


def register(subparsers) -> None:
    from ._tolerance import RELEASE_HELP, trace_help

    p = subparsers.add_parser("trace", help="trace a nanopteron family (continuation in nu or c)",
                              description=_TRACE_HELP + "\n\n" + textwrap.fill(trace_help(), 88), formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--param", required=True, help="continuation parameter: nu or c")
    p.add_argument("--start", type=float, required=True, help="first value of the parameter")
    p.add_argument("--stop", type=float, required=True, help="the branch ends when it reaches this value")
    p.add_argument("--c", type=float, default=None, help="fixed speed (for --param nu)")
    p.add_argument("--nu", type=float, default=None, help="fixed mass ratio (for --param c)")
    p.add_argument("--out", default=None, metavar="FILE.h5", help="family file (points appended as they come)")
    p.add_argument("--name", default=None, help="branch name in the file (default nu_c=<c> / c_nu=<nu>)")
    p.add_argument("--resume", action="store_true", help="continue the stored branch from its last point")
    p.add_argument("--overwrite", action="store_true", help="replace a stored branch of the same name")
    p.add_argument("--ds", type=float, default=0.004, help="first arclength step (default 0.004)")
    p.add_argument("--ds-min", type=float, default=1e-7, help="smallest step before giving up (default 1e-7)")
    p.add_argument("--ds-max", type=float, default=0.02, help="largest step (default 0.02)")
    p.add_argument("--max-steps", type=int, default=400, help="continuation steps at most (default 400)")
    p.add_argument("--max-tail", type=float, default=None, help="end the branch when the tail amplitude exceeds this")
    p.add_argument("--profile-stride", type=int, default=1, help="store every k-th grid point of R, S (default 1)")
    p.add_argument("--canonical-every", type=int, default=0,
                   help="record the canonical tail (min over the box phase; ~a dozen solves) every K-th point")
    p.add_argument("--progress", action="store_true",
                   help="show the progress bar even when stderr is not a terminal (default: on a terminal, "
                        "after 2 s)")
    add_quiet(p)
    p.add_argument("--box-reference", default="tail",
                   help="what the box holds m + phi wavelengths of: tail (the measured tail wavenumber, the box "
                        "length solved with the branch; default: box independent, no fold at c = 1 to nu = 0.3) "
                        "or k0 (2 pi/k0, k0 the pole of eq. (37); cheaper, but its c = 1 fold is a box artifact)")
    p.add_argument("--stability", action="store_true",
                   help="Floquet stability of the wave at every point (open chain and tail alone, "
                        "docs/stability.md): n_unstable and the leading exponents as columns, stability "
                        "changes as special points; seconds per point")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    _add_box_args(p)
    from ._common import add_allow_large
    add_allow_large(p)
    p.set_defaults(func=run_trace)

    a = subparsers.add_parser("antiresonance", help="locate an anti-resonance on the computed tail",
                              description="Trace the nu-branch at speed c over [0.7, 1.4] nu_n(c) (the formula "
                                          "only brackets the search) and locate the minimum of the computed "
                                          "tail amplitude as an event; compare with nu_n(c) = 1/(4 pi^2 n^2 c^2 - 1). "
                                          + trace_help("tolerance 1e-11"))
    a.add_argument("--c", type=float, default=1.0, help="wave speed (default 1)")
    a.add_argument("--n", type=int, default=1, help="anti-resonance index n >= 1 (default 1)")
    a.add_argument("--json", action="store_true", help="print one JSON object")
    _add_box_args(a, newton=False)  # its corrector tolerance is set by the search itself
    from ._common import add_allow_large
    add_allow_large(a)
    a.set_defaults(func=run_antiresonance)

    v = subparsers.add_parser("verify", help="release stored family points on the lattice",
                              description="Release every K-th stored point of a family file on the lattice "
                                          "(nanoptera.waves.verify) and report speed, amplitude drift, "
                                          "co-moving profile error and tail persistence for each. " + RELEASE_HELP)
    v.add_argument("file", metavar="FILE.h5")
    v.add_argument("--name", default=None, help="branch (default: the only one in the file)")
    v.add_argument("--every", type=int, default=10, help="release every K-th stored solution (default 10)")
    v.add_argument("--t-end", type=float, default=100.0, help="lattice run length (default 100)")
    v.add_argument("--refine", type=int, default=1,
                   help="re-converge each point on a grid K times finer in the same box (K in 1, 2, 4, 8, 16; "
                        "tail box: the same m + phi measured wavelengths, L re-converged) and release that wave "
                        "(default 1: the stored grid). Large tails need it: at c = 1, nu >= 0.21 the stored "
                        "N = 1024 is under-resolved in the real-space residual")
    v.add_argument("--json", action="store_true", help="print one JSON object")
    add_progress(v)
    v.set_defaults(func=run_verify)

    q = subparsers.add_parser("plot", help="plot a stored family (amplitude and tail amplitude)",
                              description="Amplitude and tail amplitude along the branch (log scale), folds and "
                                          "tail events marked.")
    q.add_argument("file", metavar="FILE.h5")
    q.add_argument("--out", required=True, metavar="FIG.png")
    q.add_argument("--name", default=None, help="branch (default: every branch in the file)")
    q.add_argument("--overwrite", action="store_true", help="replace an existing FIG.png")
    q.add_argument("--json", action="store_true", help="print one JSON object")
    q.set_defaults(func=run_plot)


def _box(args):
    from nanoptera.families.trace import BoxOptions

    return BoxOptions(n_points=args.n_points, L_target=args.L_target, box_phase=args.box_phase,
                      backend=args.backend, box_reference=getattr(args, "box_reference", "tail"))


def _options(args, **kw):
    import dataclasses

    from nanoptera._validation import check_tolerance
    from nanoptera.families.trace import default_options

    base = default_options()
    newton = dataclasses.replace(base.newton, tol=check_tolerance("newton_tol", args.newton_tol))
    return default_options(newton=newton, **kw)


def run_trace(args) -> int:
    from nanoptera._validation import check_choice, check_int
    from nanoptera.cli._common import emit_json
    from nanoptera.families.trace import trace

    param = check_choice("param", args.param, ("nu", "c"))
    other = "c" if param == "nu" else "nu"
    if getattr(args, param) is not None:
        raise ValueError(f"--{param} is the continuation parameter; give --{other} (the fixed one) instead")
    _check_output(args)
    check_int("max_steps", args.max_steps, 1)  # the same range for 0 and -1
    opts = _options(args, ds=args.ds, ds_min=args.ds_min, ds_max=args.ds_max, max_steps=args.max_steps,
                    progress=True if args.progress else (False if args.quiet else None))
    if getattr(args, "stability", False):  # Floquet multipliers at every point (seconds each)
        import dataclasses

        from nanoptera.stability.monitor import FloquetMonitor

        opts = dataclasses.replace(opts, stability=FloquetMonitor())
    command = "nanoptera " + " ".join(shlex.quote(x) for x in sys.argv[1:]) if sys.argv else "nanoptera trace"
    res = trace(param, args.start, args.stop, nu=args.nu, c=args.c, options=opts, box=_box(args),
                out=args.out, name=args.name, resume=args.resume, overwrite=args.overwrite,
                command=command, max_tail=args.max_tail, profile_stride=args.profile_stride,
                canonical_every=args.canonical_every)
    s = res.summary()
    from ._tolerance import trace_tolerance

    s["tolerance"] = trace_tolerance(opts, res.branch.records)
    if args.json:
        emit_json(s)
    else:
        print(f"{s['points']} points, {param} in [{s['range'][0]:.6g}, {s['range'][1]:.6g}], "
              f"{s['n_segments']} boxes, {s['wall_s']:.2f} s: {s['message']}")
        for f in s["folds"]:
            print(f"  fold at {param} = {f:.12g}")
        for e in s["events"]:
            print(f"  {e['type']} at {param} = {e['value']:.12g}")
        if args.out:
            print(f"stored in {args.out} (branch {s['name']!r})")
    return 0 if res.success else 1


def _check_output(args) -> None:
    """--out and --name, checked before any computation (a file another writer holds is refused)."""
    from nanoptera._storefile import check_not_busy
    from nanoptera.cli._common import check_store_name
    from nanoptera.families.store import check_branch_name

    if args.name is not None:
        check_branch_name(args.name)
    if args.out is not None:
        check_store_name("out", args.out)
        check_not_busy(args.out)


def run_antiresonance(args) -> int:
    from nanoptera.cli._common import emit_json
    from nanoptera.families.antiresonance import locate_antiresonance

    r = locate_antiresonance(args.n, args.c, box=_box(args))
    s = r.summary()
    from ._tolerance import antiresonance_tolerance

    s["tolerance"] = antiresonance_tolerance(r)
    if args.json:
        emit_json(s)
    else:
        if r.found:
            print(f"anti-resonance n={r.n} at c={r.c:g}: nu = {r.nu:.15g} (tail amplitude {r.tail_amplitude:.3g}, "
                  f"amplitude {r.amplitude:.9g}); formula {r.formula:.15g}, relative error {r.relative_error:.2e}")
        else:
            print(r.message)
    return 0 if r.found else 1


#: the grid refinement advised when a point fails on the stored grid
ADVISED_REFINE = 8


def _verdict(row: dict, refine: int) -> str:
    """What ``verify`` says of one point: passed, or which check failed (value and tolerance)
    and what may help."""
    if row.get("release_passed"):
        return "passed"
    advice = (f"; a finer grid may pass: --refine {ADVISED_REFINE}" if refine < ADVISED_REFINE
              else f" (on a grid {refine} times finer)")
    if "error" in row:
        return f"not released: {row['error']}{advice if row.get('wave_status') == 'under_resolved' else ''}"
    failed = [f"{name} {c['value']:.2e} > {c['tolerance']:.2e}"
              for name, c in row.get("release_checks", {}).items() if not c["ok"]]
    what = ", ".join(failed) if failed else "the lattice run failed before t_end"
    return f"failed the release check: {what}{advice}"


def run_verify(args) -> int:
    from nanoptera._validation import check_int, check_real
    from nanoptera.cli._common import bar_of, compile_note, emit_json
    from nanoptera.families.release import verify_family

    every = check_int("every", args.every, 1)
    t_end = check_real("t_end", args.t_end, 0.0, math.inf, lo_open=True, hi_open=True)
    bar = bar_of(args, 0, "verify", unit="point")

    def progress(done, total):
        if done == 0:  # the file is read and checked: the first release compiles the kernels
            compile_note(args.quiet)
        bar.total = total
        bar.update(done - bar.n)

    try:
        out = verify_family(args.file, name=args.name, every=every, t_end=t_end, refine=args.refine,
                            progress=progress)
    finally:
        bar.close()
    from ._tolerance import release_tolerance

    out["tolerance"] = release_tolerance()
    if args.json:
        emit_json(out)
    else:
        for row in out["points"]:
            if out["param"] not in row:  # the wave could not be rebuilt at all
                print(f"point {row['point']:4d}: not released ({row['error']})")
                continue
            verdict = _verdict(row, out["refine"])
            ref = row.get("refined")
            grid = (f" [N = {ref['n_points']}: residual {row['real_space_residual']:.1e}, L {ref['L_change']:+.1e}, "
                    f"amplitude {ref['amplitude_change']:+.1e}, tail {ref['tail_change']:+.1e}]") if ref else ""
            print(f"point {row['point']:4d} {out['param']}={row[out['param']]:.6g}{grid}: speed error "
                  f"{row.get('release_speed_error', math.nan):.2e}, amplitude drift "
                  f"{row.get('release_amplitude_drift', math.nan):.2e}: {verdict}")
    return 0 if out["all_passed"] else 1


def run_plot(args) -> int:
    from nanoptera.cli._common import emit_json
    from nanoptera.figures.family import plot_family

    path = plot_family(args.file, args.out, name=args.name, overwrite=args.overwrite)
    if args.json:
        emit_json({"out": str(path)})
    else:
        print(f"wrote {path}")
    return 0
