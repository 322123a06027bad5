"""``nanoptera sweep`` and ``nanoptera attenuation-map``.

Examples
--------
::

    nanoptera sweep --eps 0.01:1:100 --nu 0.01:1:100 --observable v_last_max --store map.h5
    nanoptera sweep --eps 0.01:1:100 --nu 0.01:1:100 --store map.h5 --resume   # after a kill
    nanoptera sweep --eps 0.05 --nu 0.05,0.9 --json --quiet
    nanoptera sweep ... --scheduler tcp://10.0.0.5:8786                         # a real cluster
    nanoptera attenuation-map --out fig5.png --store map.h5
"""
from __future__ import annotations

import argparse
import sys

from ._common import add_alias, check_store_name as _check_store_name, compile_note, emit_json


def _add_run_options(p: argparse.ArgumentParser, *, rtol: float | None = None, atol: float | None = None) -> None:
    """The run and execution options; ``rtol``/``atol``: the command's defaults (RunSettings' if None)."""
    from nanoptera.lattice import METHOD_NAMES
    from nanoptera.sweeps.observables import RunSettings

    d = RunSettings()
    g = p.add_argument_group("runs")
    g.add_argument("--method", default=d.method, choices=METHOD_NAMES, help="lattice integrator (default %(default)s)")
    g.add_argument("--rtol", type=float, default=None, help=f"relative tolerance (default {rtol or d.rtol:g})")
    g.add_argument("--atol", type=float, default=None, help=f"absolute tolerance (default {atol or d.atol:g})")
    g.add_argument("--dt", type=float, default=None, help="step of the fixed-step methods")
    g.add_argument("--n-beads", type=int, default=d.n_beads, help="N (default %(default)s)")
    g.add_argument("--n-plain", type=int, default=d.n_plain, help="beads without resonator (default %(default)s)")
    g.add_argument("--v0", type=float, default=d.v0, help="impulse X_1'(0) (default %(default)s)")
    g.add_argument("--t-max", type=float, default=d.t_max, help="safety horizon of each run (default %(default)s)")
    add_execution_options(p)


def add_execution_options(p: argparse.ArgumentParser) -> None:
    """Where a sweep runs (``--scheduler``, ``--n-workers``, ...) and ``--quiet``."""
    from nanoptera.sweeps.engine import NO_WORKER_TIMEOUT

    x = p.add_argument_group("execution")
    x.add_argument("--scheduler", default=None,
                   help="tcp://HOST:PORT of a running Dask scheduler, or 'serial' (default: a local "
                        "cluster of worker processes on all usable cores)")
    x.add_argument("--n-workers", type=int, default=None,
                   help="processes of the local cluster (default: the usable cores, dask.system.CPU_COUNT)")
    add_alias(x, "--workers", "n_workers", type=int)
    x.add_argument("--chunk-size", type=int, default=None, help="points per Dask task (default: automatic)")
    x.add_argument("--connect-timeout", type=float, default=5.0,
                   help="seconds to wait for --scheduler (default %(default)s)")
    x.add_argument("--no-worker-timeout", type=float, default=NO_WORKER_TIMEOUT,
                   help="stop (exit code 3, stored points kept) after this many seconds with points pending "
                        "and no live worker or no reachable scheduler (default %(default)s)")
    x.add_argument("--quiet", action="store_true", help="no progress bar")


#: how the default lattice tolerance of a command is chosen (said in --help)
_TOLERANCE_POLICY = ("Default lattice tolerance (each command's chosen for its use, its error measured "
                     "against rtol 3e-14; stated in --json as 'tolerance')")


def _tolerance(settings) -> dict:
    """The tolerance of the runs and the error it buys (JSON)."""
    from nanoptera.lattice.accuracy import tolerance_record

    if settings.method != "dop853":
        return tolerance_record(None, None)
    return tolerance_record(settings.rtol, settings.atol)


def _settings(args, *, rtol=None, atol=None):
    from nanoptera.sweeps.observables import RunSettings

    d = RunSettings()
    return RunSettings(n_beads=args.n_beads, n_plain=args.n_plain, v0=args.v0, method=args.method,
                       rtol=args.rtol if args.rtol is not None else (rtol or d.rtol),
                       atol=args.atol if args.atol is not None else (atol or d.atol),
                       dt=args.dt, t_max=args.t_max)


class _Progress:
    """A tqdm bar over the points of a sweep (rate and ETA), silent when disabled."""

    def __init__(self, enabled: bool, desc: str, note=compile_note):
        self.enabled = enabled
        self.desc = desc
        self.note = note
        self.bar = None

    def start(self, n_pending: int, n_skipped: int) -> None:
        # the sweep's inputs and store are checked by now: the first run compiles the kernels
        self.note(not self.enabled or not n_pending)
        if not self.enabled:
            return
        from tqdm import tqdm

        if n_skipped:
            print(f"{n_skipped} points already stored, {n_pending} to compute", file=sys.stderr)
        self.bar = tqdm(total=n_pending, desc=self.desc, unit="run", file=sys.stderr,
                        dynamic_ncols=True, smoothing=0.05)

    def update(self, n: int) -> None:
        if self.bar is not None:
            self.bar.update(n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _run(args, grid, observable, settings, store, desc, note=compile_note):
    """``run_sweep`` with the execution options of ``args``, a progress bar and ``note``
    (said before the first point, when the kernels are not compiled yet)."""
    from nanoptera._validation import check_real
    from nanoptera.sweeps import run_sweep

    # checked here for every scheduler (run_sweep reads it only when it connects to one)
    check_real("connect_timeout", args.connect_timeout, 0.0, 600.0, lo_open=True)
    if args.scheduler not in (None, "serial"):  # a bad address is told before anything else
        from nanoptera.sweeps.engine import _check_scheduler

        _check_scheduler(args.scheduler)
        _quiet_distributed()
    bar = _Progress(not args.quiet, desc, note)
    try:
        return run_sweep(grid, observable, settings, store=store, resume=args.resume,
                         scheduler=args.scheduler, n_workers=args.n_workers,
                         chunk_size=args.chunk_size, connect_timeout=args.connect_timeout,
                         no_worker_timeout=args.no_worker_timeout,
                         progress=bar.update, on_start=bar.start)
    finally:
        bar.close()


def _quiet_distributed() -> None:
    """No log records of Dask's client (nor of asyncio tasks it leaves pending) on stderr: a lost
    cluster is told in one line (exit 3)."""
    import logging

    import distributed  # noqa: F401 - importing it configures its loggers, which are then silenced

    for name in ["asyncio", "distributed", *[n for n in logging.root.manager.loggerDict if n.startswith("distributed.")]]:
        logging.getLogger(name).setLevel(logging.CRITICAL + 1)


def _cmd_sweep(args) -> int:
    from nanoptera.sweeps import Grid, get_observable

    obs = get_observable(args.observable)
    if tuple(a.name for a in obs.axes) != ("eps", "nu"):
        raise ValueError(f"--observable {obs.name} is defined on ({', '.join(a.name for a in obs.axes)}), not "
                         f"(eps, nu); use nanoptera stability-chart")
    grid = Grid.from_ranges(args.eps, args.nu)
    settings = _settings(args)
    if args.resume and args.store is None:
        raise ValueError("--resume needs --store FILE.h5")
    _check_store_name("store", args.store)
    try:
        res = _run(args, grid, obs, settings, args.store, f"sweep {obs.name}")
    except ConnectionError as exc:
        print(f"nanoptera sweep: error: {exc}", file=sys.stderr)
        return 3
    if args.json:
        emit_json({
            "observable": res.observable, "eps": grid.eps, "nu": grid.nu,
            "values": res.values.ravel(), "point_status": res.point_statuses().ravel(),
            "status": res.status, "success": res.success,
            "n_computed": res.n_computed, "n_skipped": res.n_skipped, "n_failed": res.n_failed,
            "n_undefined": res.n_undefined, "tolerance": _tolerance(settings),
            "wall_s": res.wall_s, "where": res.where, "chunk_size": res.chunk_size,
            "settings": settings.as_attrs(), "store": res.store, "message": res.message,
        })
    elif args.store:
        if not args.quiet:
            print(f"{res.message}; stored in {args.store}", file=sys.stderr)
    else:   # nothing stored, nothing printed as JSON: the results go to stdout
        print(summary(res))
    return 0 if res.status != "interrupted" else 1


#: a sweep without --store or --json prints every value up to this many points
SUMMARY_MAX_POINTS = 100


def summary(res) -> str:
    """The results of a sweep as text: status, counts, the range of the values and, for a
    small grid, every value (eps down, nu across)."""
    import numpy as np

    v = res.values
    finite = np.isfinite(v)
    lines = [f"{res.observable} on {v.shape[0]} x {v.shape[1]} (eps, nu) points: {res.status} -- {res.message}"]
    if finite.any():
        i, j = np.unravel_index(np.nanargmin(v), v.shape)
        k, m = np.unravel_index(np.nanargmax(v), v.shape)
        lines.append(f"  min {v[i, j]:.10g} at eps = {res.grid.eps[i]:g}, nu = {res.grid.nu[j]:g}; "
                     f"max {v[k, m]:.10g} at eps = {res.grid.eps[k]:g}, nu = {res.grid.nu[m]:g}")
    if res.n_undefined:
        lines.append(f"  undefined at {res.n_undefined} points (NaN)")
    if v.size <= SUMMARY_MAX_POINTS:
        lines.append("  eps \\ nu " + " ".join(f"{n:>12g}" for n in res.grid.nu))
        for a, row, st in zip(res.grid.eps, v, res.point_statuses()):
            cells = (f"{x:12.6g}" if np.isfinite(x) else f"{s:>12s}" for x, s in zip(row, st))
            lines.append(f"  {a:8g} " + " ".join(cells))
    else:
        lines.append(f"  ({v.size} values; store them with --store FILE.h5 or print them with --json)")
    return "\n".join(lines)


def _cmd_attenuation(args) -> int:
    from nanoptera._validation import check_int, check_out_path
    from nanoptera.sweeps import Grid, attenuation

    # --resume continues the same job: its map is redrawn from the (kept) store
    check_out_path("out", args.out, suffix=".png", exist_ok=args.overwrite or args.resume)
    settings = _settings(args, rtol=attenuation.MAP_RTOL, atol=attenuation.MAP_ATOL)
    if args.resume and args.store is None:
        raise ValueError("--resume needs --store FILE.h5")
    _check_store_name("store", args.store)
    n = check_int("--n", args.n, 2, 10_000)
    grid = Grid.from_ranges(args.eps or f"0.01:1:{n}", args.nu or f"0.01:1:{n}")  # = map_grid(n)
    for option, axis in (("--eps", grid.eps), ("--nu", grid.nu)):
        if axis.size < 2:
            raise ValueError(f"{option}: a contour map needs at least 2 points per axis; got {axis.size}")
    try:
        res = _run(args, grid, "v_last_max", settings, args.store, "attenuation map")
    except ConnectionError as exc:
        print(f"nanoptera attenuation-map: error: {exc}", file=sys.stderr)
        return 3
    amap = attenuation.AttenuationMap.from_sweep(res)
    from nanoptera.figures.fig_attenuation import plot_attenuation_map

    plot_attenuation_map(amap, args.out)
    summary = amap.summary()
    summary.update(tolerance=_tolerance(settings))
    summary.update(out=args.out, store=args.store, wall_s=res.wall_s, n_computed=res.n_computed,
                   n_skipped=res.n_skipped, cost_per_run_s=res.cost_per_run_s,
                   cpu_per_run_s=res.cpu_per_run_s, message=res.message)
    if args.json:
        emit_json(summary)
    else:
        print(amap.report(), file=sys.stderr if args.quiet else sys.stdout)
    return 0 if res.status != "interrupted" else 1


def register(subparsers) -> None:
    from nanoptera.lattice.accuracy import accuracy_note
    from nanoptera.sweeps.observables import OBSERVABLES

    p = subparsers.add_parser(
        "sweep", help="one observable over an (eps, nu) grid, on Dask, stored in HDF5",
        description="Run the impact problem (eqs. (30)-(31), rescaled by eq. (32)) at every (eps, nu) of a grid and "
                    "store one observable per run. Ranges are start:stop:count (inclusive), a "
                    "value, or v1,v2,... " + _TOLERANCE_POLICY + ": " + accuracy_note(1e-8, 1e-10) + ".")
    p.add_argument("--eps", required=True, help="eps~ values, e.g. 0.01:1:100")
    p.add_argument("--nu", required=True, help="nu values, e.g. 0.01:1:100")
    p.add_argument("--observable", default="v_last_max",
                   help=f"one of {', '.join(sorted(k for k, o in OBSERVABLES.items() if o.axes[0].name == 'eps'))} "
                        f"(default %(default)s)")
    p.add_argument("--store", default=None, metavar="FILE.h5",
                   help="HDF5 file for the results (needed for --resume); without --store or --json the "
                        "values are printed as a table (every value up to 100 points, else their range)")
    add_alias(p, "--out", "store")
    p.add_argument("--resume", action="store_true", help="continue --store, skipping stored points")
    p.add_argument("--json", action="store_true",
                   help="print eps, nu and values (flattened, nu varying fastest) as JSON")
    _add_run_options(p)
    p.set_defaults(func=_cmd_sweep)

    a = subparsers.add_parser(
        "attenuation-map", help="Fig. 5: V_N(eps~, nu) normalized, minima located",
        description="The attenuation map of Fig. 5: V_N over 0 < eps~, nu <= 1 for N = 125, "
                    "beads 1-40 plain, V0 = 1, normalized by its maximum, drawn as contours. "
                    + _TOLERANCE_POLICY + ": " + accuracy_note(1e-6, 1e-9) + " (the contours are 0.05 apart).")
    a.add_argument("--out", required=True, help="PNG file (created with its directory)")
    a.add_argument("--overwrite", action="store_true", help="replace an existing --out file (--resume does too)")
    a.add_argument("--n", type=int, default=100, help="points per axis on 0.01..1 (default %(default)s)")
    a.add_argument("--eps", default=None, help="override the eps~ range (start:stop:count)")
    a.add_argument("--nu", default=None, help="override the nu range (start:stop:count)")
    a.add_argument("--store", default=None, help="HDF5 file to keep (and --resume) the sweep")
    a.add_argument("--resume", action="store_true", help="continue --store, skipping stored points")
    a.add_argument("--json", action="store_true", help="print the minima and comparison as JSON")
    from nanoptera.sweeps.attenuation import MAP_ATOL, MAP_RTOL

    _add_run_options(a, rtol=MAP_RTOL, atol=MAP_ATOL)  # the map's tolerances (docs/sweeps.md)
    a.set_defaults(func=_cmd_attenuation)
