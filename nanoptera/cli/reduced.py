"""``nanoptera map``: the reduced models of Section III (and, with --compare, the lattice)."""
from __future__ import annotations

import argparse
import math

from ._common import add_alias, add_quiet, compile_note

#: the lattice tolerance of --compare (nanoptera.lattice.accuracy: the errors it buys are far below
#: the reduced models' errors against the lattice, 1e-3 and more)
COMPARE_RTOL, COMPARE_ATOL = 1e-10, 1e-12


def register(subparsers) -> None:
    from nanoptera.lattice.accuracy import accuracy_note

    p = subparsers.add_parser(
        "map", help="primary-pulse decay predicted by the nonlinear map and long-wave laws",
        description="Predict the primary pulse amplitudes in the resonator region with the "
                    "reductions of Section III of the paper (eq. (18), the nonlinear map; (19), the homogenized "
                    "map; (22), its long-wave law; (25), (26), the map for comparable masses and its closed "
                    "form); with --compare, run the impact problem of eq. (30) on the lattice and report "
                    "per-contact errors. Default lattice tolerance (each command's chosen for its use, its error "
                    "measured against rtol 3e-14; stated in --json as 'tolerance'): "
                    + accuracy_note(COMPARE_RTOL, COMPARE_ATOL) + ".")
    p.add_argument("--eps", type=float, default=0.05, help="rescaled coupling eps~ (>= 0)")
    p.add_argument("--nu", type=float, default=0.05, help="mass ratio nu (> 0)")
    p.add_argument("--n-contacts", type=int, default=60,
                   help="resonator contacts to predict (>= 1; with --compare at most n_beads - n_plain - 1)")
    p.add_argument("--peak0", type=float, default=None,
                   help="interface peak strain to start from (default: measured with --compare, "
                        "else the peak of the unit-impulse solitary wave, 0.7423)")
    add_alias(p, "--a0", "peak0", type=float)
    p.add_argument("--compare", action="store_true", help="run the lattice and compare")
    p.add_argument("--n-beads", type=int, default=125, help="lattice length for --compare (eq. (30), the impact problem)")
    p.add_argument("--n-plain", type=int, default=40, help="plain beads before the interface (--compare)")
    p.add_argument("--json", action="store_true", help="one JSON object on stdout")
    add_quiet(p)
    from ._common import add_allow_large
    add_allow_large(p)
    p.set_defaults(func=run)


#: Peak strain of the solitary wave formed by a unit impulse (measured on the lattice, the kick of eq. (31)).
UNIT_IMPULSE_PEAK = 0.7423


#: cost of one contact over all the reductions (measured: the nonlinear map alone takes 35 us and
#: 9 bytes a contact; the others, the JSON or the printed row, more)
MAP_SECONDS_PER_CONTACT = 2e-4
MAP_BYTES_PER_CONTACT = 2000.0


def _check_args(args: argparse.Namespace) -> None:
    """Bad input -> ValueError naming the option and its range (main() prints it, exit code 2)."""
    from nanoptera._validation import check_budget, check_int, check_real

    check_real("--eps", args.eps, 0.0, math.inf, hi_open=True)
    check_real("--nu", args.nu, 0.0, math.inf, lo_open=True, hi_open=True)
    n = check_int("--n-contacts", args.n_contacts, 1)
    check_budget("--n-contacts", n, nbytes=MAP_BYTES_PER_CONTACT * n, seconds=MAP_SECONDS_PER_CONTACT * n,
                 what="every reduction iterated over each contact, one printed row per contact")
    if args.peak0 is not None:
        if args.compare:
            raise ValueError("--peak0 cannot be combined with --compare (the lattice gives the interface peak)")
        check_real("--peak0", args.peak0, 0.0, math.inf, lo_open=True, hi_open=True)
    if args.compare:
        n_beads = check_int("--n-beads", args.n_beads, 8)
        n_plain = check_int("--n-plain", args.n_plain, 2, n_beads - 5)
        check_int("--n-contacts", args.n_contacts, 1, n_beads - n_plain - 1)


def run(args: argparse.Namespace) -> int:
    from nanoptera.lattice.accuracy import tolerance_record
    from nanoptera.reduced import REDUCTIONS, compare_to_lattice, map_constants, predict

    from ._common import emit_json

    _check_args(args)
    c = map_constants("cos4")
    out = {"eps": args.eps, "nu": args.nu, "n_contacts": args.n_contacts,
           "ansatz": {k: c.as_dict()[k] for k in ("B", "alpha", "f1", "f2", "f3", "g1000")},
           "ansatz_exact": {k: v for k, v in map_constants("exact").as_dict().items() if k != "kind"},
           "ansatz_paper": {k: v for k, v in map_constants("paper").as_dict().items() if k != "kind"}}
    if args.compare:
        compile_note(args.quiet)
        cmp = compare_to_lattice(args.eps, args.nu, n_beads=args.n_beads, n_plain=args.n_plain,
                                 n_contacts=args.n_contacts, rtol=COMPARE_RTOL, atol=COMPARE_ATOL)
        peak0 = float(cmp.lattice_peak[0])
        preds = cmp.predictions
        out.update({"lattice": {"peak": cmp.lattice_peak, "region2_length": cmp.region2_length,
                                "region2_ended": cmp.region2_ended, "wall_s": cmp.lattice_wall_s,
                                "status": cmp.status, "message": cmp.message,
                                "tolerance": tolerance_record(COMPARE_RTOL, COMPARE_ATOL)},
                    "errors": cmp.errors, "summary": cmp.summary})
    else:
        peak0 = UNIT_IMPULSE_PEAK if args.peak0 is None else args.peak0
        preds = predict(peak0, args.eps, args.nu, args.n_contacts)
    out["peak0"] = peak0
    from ._tolerance import map_tolerance

    out["tolerance"] = map_tolerance(args.compare, COMPARE_RTOL, COMPARE_ATOL)
    out["predictions"] = {k: {"description": REDUCTIONS[k], **v.as_dict()} for k, v in preds.items()}
    # a failed lattice run is reported in the output and in the exit code
    exit_code = 1 if args.compare and not cmp.status.success else 0
    if args.json:
        emit_json(out)
        return exit_code
    a = out["ansatz"]
    print(f"cos4 ansatz: B = {a['B']:.6f}  alpha = {a['alpha']:.6f}  f1 = {a['f1']:.6f}  "
          f"f2 = {a['f2']:.6f}  f3 = {a['f3']:.6f}  g1000 = {a['g1000']:.6f}")
    print(f"eps = {args.eps:g}  nu = {args.nu:g}  interface peak = {peak0:.6f}")
    names = list(preds)
    print("contact " + " ".join(f"{n:>11s}" for n in names) + ("     lattice" if args.compare else ""))
    for j in range(args.n_contacts + 1 if not args.compare else len(cmp.contacts)):
        row = " ".join(f"{preds[n].peak[j]:11.6f}" for n in names)
        lat = f" {cmp.lattice_peak[j]:11.6f}" if args.compare else ""
        print(f"{j:7d} {row}{lat}")
    if args.compare:
        print(f"Region 2: contacts 1..{cmp.region2_length}"
              + ("" if cmp.region2_ended else " (did not end)"))
        for n, s in cmp.summary.items():
            print(f"  {n:11s} max |err| = {s['max']:.4f}  mean |err| = {s['mean']:.4f}")
        if exit_code:
            print(f"lattice run failed: {cmp.message}")
    return exit_code
