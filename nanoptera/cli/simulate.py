"""``nanoptera simulate``: one impact run of the mass-in-mass chain (eq. (30), the impact problem; Sec. IV)."""
from __future__ import annotations

import argparse

from nanoptera.lattice import METHOD_NAMES

from ._common import add_alias, add_progress, compile_note, time_bar

_HELP = """Simulate the impact of bead 1 (X_1'(0) = V0, the kick of eq. (31)) on the locally
resonant chain (eq. (30), the impact problem): beads 1..K plain, K+1..N with a resonator (eps = kappa~, mass ratio nu).
Records the first strain peak of every contact and the largest velocity of the last
bead, both located on the integrator's dense output.

Accuracy of the defaults (DOP853, rtol 1e-12, atol 1e-14), measured for N=125, K=40,
V0=1 at 8 points (eps, nu) in [0.01, 1] x [0.004, 1] against rtol 3e-14: v_last_max to
<= 8.1e-9 relative (paper's case eps=0.05, nu=0.128: 9e-10), primary peak amplitudes to
<= 7.5e-10 relative, primary times to <= 1.3e-8 absolute. See docs/lattice.md. Each command's
default lattice tolerance is chosen for its use and stated with its error in --help and in
--json ('tolerance'; nanoptera.lattice.accuracy)."""


def register(subparsers) -> None:
    p = subparsers.add_parser("simulate", help="simulate an impact on the locally resonant chain",
                              description=_HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--n-beads", type=int, default=125, help="number of beads N (>= 2; default 125)")
    add_alias(p, "--beads", "n_beads", type=int)
    p.add_argument("--n-plain", type=int, default=40,
                   help="beads 1..K carry no resonator (0..N; default 40; K = N: plain Hertz chain)")
    add_alias(p, "--plain", "n_plain", type=int)
    p.add_argument("--eps", type=float, default=0.05, help="coupling eps >= 0 (default 0.05)")
    p.add_argument("--nu", type=float, default=0.128, help="mass ratio nu > 0 (default 0.128)")
    p.add_argument("--p", type=float, default=1.5, dest="p", help="contact exponent (default 1.5)")
    p.add_argument("--v0", type=float, default=1.0, help="impulse velocity of bead 1 (default 1)")
    p.add_argument("--t-end", type=float, default=400.0, help="final time (> 0; default 400)")
    p.add_argument("--method", default="dop853", choices=METHOD_NAMES,
                   help="integrator (default dop853)")
    p.add_argument("--rtol", type=float, default=None, help="DOP853 relative tolerance (default 1e-12)")
    p.add_argument("--atol", type=float, default=None, help="DOP853 absolute tolerance (default 1e-14)")
    p.add_argument("--dt", type=float, default=None,
                   help="step of the symplectic methods (default verlet 0.0005, yoshida4 0.01, "
                        "yoshida6 0.01); with dop853: fixed steps, no error control")
    p.add_argument("--stop-settled", action="store_true",
                   help="stop once the last bead's maximal velocity can no longer change")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plot", metavar="FILE.png", default=None,
                   help="draw the space-time plot of the strains (Fig. 3) or velocities (Fig. 16a) into a .png")
    p.add_argument("--overwrite", action="store_true", help="replace an existing --plot file")
    p.add_argument("--plot-field", choices=["strain", "velocity"], default="strain",
                   help="field of the space-time plot (default strain)")
    p.add_argument("--plot-every", type=float, default=0.25, help="sampling interval of the plot")
    add_progress(p)
    from ._units import add_units_arguments
    add_units_arguments(p)
    from ._common import add_allow_large
    add_allow_large(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from nanoptera._validation import check_out_path, check_real
    from nanoptera.cli._common import emit_json
    from nanoptera.lattice.accuracy import tolerance_record
    from nanoptera.lattice import (BeadVelocities, Chain, InitialState, LastBeadMaxVelocity,
                                   LastBeadSettled, PrimaryPeaks, StrainSamples, simulate)
    from nanoptera._validation import check_budget
    from nanoptera.lattice.simulation import check_step_budget, estimate_memory

    check_budget("n_beads", args.n_beads, nbytes=estimate_memory(args.n_beads, args.method))  # before any array
    chain = Chain(n_beads=args.n_beads, n_plain=args.n_plain, eps=args.eps, nu=args.nu, p=args.p)
    v0 = check_real("v0", args.v0, 0.0, float("inf"), lo_open=True, hi_open=True)
    setup = None
    if args.units == "si":     # the bead is checked before the run
        from ._units import setup_from_args
        setup = setup_from_args(args, eps=chain.eps, nu=chain.nu, v0=v0)
    record = [PrimaryPeaks(), LastBeadMaxVelocity()]
    if args.plot:
        check_out_path("plot", args.plot, exist_ok=args.overwrite, suffix=".png")
        every = check_real("plot_every", args.plot_every, 0.0, float("inf"), lo_open=True, hi_open=True)
        sampler = StrainSamples if args.plot_field == "strain" else BeadVelocities
        record.append(sampler(None, every=every))
    check_step_budget(chain, args.t_end, InitialState.impulse(chain, v0), method=args.method, rtol=args.rtol,
                      atol=args.atol, dt=args.dt)
    compile_note(args.quiet, method=args.method, samples=bool(args.plot))
    bar, progress = time_bar(args, args.t_end, "simulate")
    try:
        res = simulate(chain, args.t_end, initial=InitialState.impulse(chain, v0), record=record,
                       method=args.method, rtol=args.rtol, atol=args.atol, dt=args.dt,
                       stop=LastBeadSettled() if args.stop_settled else None, progress=progress)
    finally:
        bar.close()
    rec = res.records
    out = {
        "status": res.status,
        "message": res.message,
        "success": res.success,
        "t_final": res.t_final,
        "v_last_max": rec["v_last_max"],
        "t_last_max": rec["t_last_max"],
        "primary_amplitude": rec["primary_amplitude"],
        "primary_time": rec["primary_time"],
        "energy_initial": res.energy_initial,
        "energy_final": res.energy_final,
        "energy_relative_drift": res.energy_relative_drift,
        "momentum_drift": res.momentum_final - res.momentum_initial,
        "n_rhs": res.n_rhs,
        "n_steps": res.n_steps,
        "n_rejected": res.n_rejected,
        "wall_s": res.wall_s,
        "method": getattr(res.method, "name", str(args.method)),
        "tolerance": tolerance_record(*((res.method.rtol, res.method.atol) if args.method == "dop853"
                                        and not args.dt else (None, None))),
        "chain": {"n_beads": chain.n_beads, "n_plain": chain.n_plain, "eps": chain.eps,
                  "nu": chain.nu, "p": chain.p, "v0": v0},
    }
    if args.plot:
        _plot(args.plot, rec, chain, v0, args.plot_field)
        out["plot"] = args.plot
    if setup is not None:
        from ._units import simulate_in_si
        out["si"] = simulate_in_si(setup, out)
    if args.json:
        emit_json(out)
    else:
        print(f"{res.message}; t_final = {res.t_final:g}")
        print(f"v_last_max = {out['v_last_max']:.12g} at t = {out['t_last_max']:.6g}")
        print(f"energy relative drift = {out['energy_relative_drift']:.3e}; "
              f"{res.n_steps} accepted + {res.n_rejected} rejected steps, {res.n_rhs} rhs, {res.wall_s:.3f} s")
        if "si" in out:
            from ._units import print_si
            print_si(out["si"])
    return 0 if res.success else 1


def _plot(path, rec, chain, v0, field="strain"):
    from nanoptera.figures._pyplot import pyplot, save
    plt = pyplot()
    import numpy as np

    if field == "strain":
        t, z, n = rec["strain_t"], np.maximum(rec["strain"], 0.0), chain.n_contacts
        ylabel, label = "contact $i$ (between beads $i$, $i+1$)", r"strain $\Delta_i$"
    else:
        t, z, n = rec["velocity_t"], rec["velocity"], chain.n_beads
        ylabel, label = "bead $i$", r"velocity $X_{i,\tau}$"
    fig, ax = plt.subplots(figsize=(8, 5))
    im = ax.imshow(z.T, origin="lower", aspect="auto", cmap="viridis",
                   extent=(t[0], t[-1], 0.5, n + 0.5))
    if chain.n_plain < chain.n_beads:
        ax.axhline(chain.n_plain + 0.5, color="w", lw=0.8, ls="--")
    ax.set_xlabel(r"time $\tau$")
    ax.set_ylabel(ylabel)
    ax.set_title(rf"{label}; $N={chain.n_beads}$, $K={chain.n_plain}$, "
                 rf"$\varepsilon={chain.eps:g}$, $\nu={chain.nu:g}$, $V_0={v0:g}$")
    fig.colorbar(im, ax=ax, label=label)
    fig.tight_layout()
    save(fig, path, dpi=120)
