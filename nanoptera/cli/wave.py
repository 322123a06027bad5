"""``nanoptera wave``: compute one traveling wave (and optionally its canonical tail and release).

Examples::

    nanoptera wave --nu 0.05 --c 1 --json
    nanoptera wave --nu 0.2 --c 1 --L 120 --dx 0.01 --json
    nanoptera wave --nu 0.1 --c 1 --wavelengths 40 --box-phase 0.3 --canonical-tail --json
    nanoptera wave --nu 0.1 --c 1 --wavelengths 40 --box-phase 0.3 --phase-reference tail --json
    nanoptera wave --nu 0.05 --c 1 --verify --t-end 200 --plot wave.png
    nanoptera wave --nu 0.10245 --c 2.19459 --cores 2 --wavelengths 12 --tail behind --json
"""
from __future__ import annotations

import math
import sys
import time
import warnings

from ._common import StageBar, add_progress, compile_note


def _tolerance_help() -> str:
    from ._tolerance import RELEASE_RUN, wave_help

    return wave_help(1e-12) + " The release of --verify: " + RELEASE_RUN + "."


def register(subparsers) -> None:
    p = subparsers.add_parser("wave", help="traveling wave (nanopteron) of the mass-in-mass chain",
                              description="Solve eqs. (35)-(38) (kappa = 1), the advance-delay equations of a "
                                          "traveling wave and their Fourier form, for the wave of speed c. "
                                          + _tolerance_help())
    p.add_argument("--nu", type=float, required=True, help="mass ratio nu >= 0")
    p.add_argument("--c", type=float, required=True, help="wave speed c > 0")
    box = p.add_mutually_exclusive_group()
    box.add_argument("--wavelengths", type=int, default=None, help="box of M tail wavelengths (+ box phase)")
    box.add_argument("--L", type=float, default=None, help="box length instead of --wavelengths")
    p.add_argument("--box-phase", type=float, default=0.5, help="box phase phi in (0, 1) (default 0.5)")
    p.add_argument("--phase-reference", default="k0", choices=("k0", "tail"),
                   help="count --wavelengths/--box-phase in wavelengths of k0 (default) or of the measured tail")
    p.add_argument("--dx", type=float, default=None, help="grid spacing (default: amplitude converged to 1e-8)")
    p.add_argument("--tol", type=float, default=1e-12,
                   help="Newton tolerance: relative residual target (default 1e-12; the amplitude is then "
                        "accurate to 5x the residual reached)")
    p.add_argument("--backend", default="pyfftw", choices=("pyfftw", "scipy", "numpy"))
    p.add_argument("--cores", type=int, default=1, help="humps of the wave (>= 1; 2: two-hump wave)")
    p.add_argument("--separation", type=float, default=2.0, help="distance of the seeded humps (default 2)")
    p.add_argument("--tail", default="both", choices=("both", "behind"),
                   help="'behind': also the causal wave (tail behind only), its wake and decay per site")
    p.add_argument("--canonical-tail", action="store_true", help="minimize the tail over the box phase")
    p.add_argument("--verify", action="store_true", help="release the wave on the lattice")
    p.add_argument("--t-end", type=float, default=200.0, help="release run time (default 200)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    p.add_argument("--plot", metavar="FILE.png", default=None,
                   help="draw Figs. 1 and 2 for this wave into a .png (runs the lattice release of --verify "
                        "to --t-end for the second panel)")
    add_progress(p)
    p.add_argument("--overwrite", action="store_true", help="replace an existing --plot file")
    from ._units import add_units_arguments
    add_units_arguments(p, eps=True)
    from ._common import add_allow_large
    add_allow_large(p)
    p.set_defaults(func=run)


def _stages(args) -> list[str]:
    """What ``wave`` does, in order (the stages of its progress bar)."""
    return (["solve"] + (["canonical tail"] if args.canonical_tail else [])
            + (["release"] if args.verify or args.plot else []))


def run(args) -> int:
    stages = StageBar(args, _stages(args), "wave")
    try:
        return _run(args, stages)
    finally:
        stages.close()


def _run(args, stages: StageBar) -> int:
    from nanoptera._validation import check_out_path, check_real
    from nanoptera.cli._common import emit_json
    from nanoptera.waves import canonical_tail, solve_wave

    t0 = time.perf_counter()
    if args.units == "si":     # the bead and eps are checked before the solve
        from ._units import setup_from_args
        if args.eps is None:
            raise ValueError("eps must be given with --units si (the coupling of the physical chain, > 0)")
        setup = setup_from_args(args, eps=check_real("eps", args.eps, 0.0, math.inf, lo_open=True, hi_open=True),
                                nu=args.nu)
    if args.verify or args.plot:  # fail on a bad --t-end or --plot before the solve, not after it
        check_real("t_end", args.t_end, 0.0, math.inf, lo_open=True, hi_open=True)
    if args.plot:
        check_out_path("plot", args.plot, exist_ok=args.overwrite, suffix=".png")
    with warnings.catch_warnings(record=True) as caught, stages.stage("solve"):  # told on stderr, kept
        warnings.simplefilter("always")
        wave = solve_wave(args.nu, args.c, wavelengths=args.wavelengths, box_phase=args.box_phase, L=args.L,
                          dx=args.dx, tol=args.tol, backend=args.backend, phase_reference=args.phase_reference,
                          cores=args.cores, separation=args.separation, tail=args.tail)
    out = wave.summary()
    from nanoptera.waves import RS_TOL
    from nanoptera.waves.accuracy import tolerance_record

    out["tolerance"] = tolerance_record(args.tol, RS_TOL, residual=wave.residual,
                                        real_space_residual=wave.real_space_residual,
                                        grid_default=args.dx is None)
    out["warnings"] = list(dict.fromkeys(str(w.message) for w in caught))
    for text in out["warnings"]:
        warnings.warn(text, stacklevel=1)
    if args.canonical_tail:
        with stages.stage("canonical tail"):
            ct = canonical_tail(args.nu, args.c, wavelengths=wave.wavelengths, dx=args.dx, tol=args.tol,
                                backend=args.backend, phase_reference=args.phase_reference)
        out.update({"canonical_tail_amplitude": ct.amplitude, "canonical_box_phase": ct.box_phase,
                    "canonical_tail_phase": ct.wave.tail_phase if ct.wave is not None else math.nan,
                    "canonical_tail_predicted": ct.predicted, "canonical_tail_ratio": ct.ratio,
                    "canonical_tail_status": ct.status})
    release = None
    if args.verify or args.plot:
        if wave.converged:
            from nanoptera.waves import verify

            if not args.quiet:
                why = "--verify" if args.verify else "--plot (Fig. 2 shows it)"
                print(f"releasing the wave on the lattice to t = {args.t_end:g} for {why}", file=sys.stderr)
                compile_note(False)
            with stages.stage("release"):
                release = verify(wave, t_end=args.t_end, progress=stages.time)
            if args.verify:
                from ._tolerance import release_tolerance

                out.update(release.summary())
                out["tolerance"]["release"] = release_tolerance()
        elif args.verify:
            out.update({"release_passed": False, "release_message": "wave not converged; not released"})
    if args.plot and release is not None:
        from nanoptera.figures.fig_waves import plot_wave

        out["plot"] = str(plot_wave(wave, release, args.plot))
    if args.units == "si":
        from ._units import wave_in_si
        out["si"] = wave_in_si(setup, out)
    out["wall_s"] = time.perf_counter() - t0
    if args.json:
        emit_json(out)
    else:
        for key in ("nu", "c", "L", "N", "wavelengths", "box_phase", "amplitude", "tail_amplitude", "tail_phase",
                    "residual", "real_space_residual", "kind", "status", "n_newton_total", "wall_s"):
            print(f"{key:22s} {out[key]}")
        for key in sorted(k for k in out if k.startswith(("canonical", "release", "one_sided", "n_humps", "hump_"))
                          and k != "release_checks"):
            print(f"{key:22s} {out[key]}")
        if "si" in out:
            from ._units import print_si
            print_si(out["si"])
    return 0 if wave.converged else 1
