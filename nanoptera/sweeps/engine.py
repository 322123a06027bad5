"""Chunked execution of a sweep on Dask (or in-process), with an HDF5 store.

A sweep evaluates one :class:`~nanoptera.sweeps.observables.Observable` at every
point of a :class:`~nanoptera.sweeps.grid.Grid`. Pending points are cut into
chunks of consecutive flat indices; each chunk is one Dask task that runs its
points one after the other in a worker process and returns only the numbers
(value, status, n_rhs, wall and CPU time, the observable's own fields). As each chunk comes back it is written to the
store and flushed, so a killed sweep keeps every chunk that had returned.

Where the work runs (``scheduler``):

``None`` (default)
    An embedded ``dask.distributed.LocalCluster`` of worker *processes*, one per
    usable core (``dask.system.CPU_COUNT``: CPU affinity and cgroup quotas, so a
    2-core container on a large host gets 2), one thread each, started and stopped
    by the sweep.
``"tcp://HOST:PORT"``
    An existing Dask scheduler (``dask scheduler`` + ``dask worker``, dask-jobqueue...);
    connection gives up after ``connect_timeout`` seconds with ``ConnectionError``.
``"serial"``
    In this process, no Dask (debugging, per-run cost measurements).

or pass a ``dask.distributed.Client`` as ``client`` (it is used, not closed).

Every worker compiles/loads the numba kernels once (``Observable.warm``) before
its first point, so compilation is not charged to a point and every worker runs
the same machine code: results are bit-for-bit independent of where a point ran.
"""
from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from nanoptera._validation import check_int, check_real

from .cluster import (NO_WORKER_TIMEOUT, ClusterLostError, _check_scheduler, _Cluster, _gather, _local_cluster,
                      connect)
from .grid import Grid
from .observables import Observable, get_observable
from .points import PointArrays, outcome
from .status import PointStatus, SweepStatus

__all__ = ["SweepResult", "run_sweep", "compute_chunk", "default_chunk_size", "connect", "ClusterLostError",
           "NO_WORKER_TIMEOUT"]



@dataclass(frozen=True)
class SweepResult:
    """Outcome of :func:`run_sweep`; 2-D arrays have the grid's shape (inner axis fastest).

    Attributes
    ----------
    grid : Grid
        The swept points.
    observable : str
        Name of the observable.
    settings : RunSettings or the observable's settings type
        Shared by all points (chain, impulse and integrator for the impact observables).
    values : ndarray
        The observable (NaN where a run failed or the point is not done).
    point_status : ndarray of int8
        The :class:`~nanoptera.sweeps.status.PointStatus` code of each point
        (:meth:`point_statuses` gives the strings).
    n_rhs : ndarray of int64
        Right-hand-side evaluations per run.
    run_wall_s, run_cpu_s : ndarray
        Wall-clock and CPU seconds of each run on its worker (NaN where not done).
    done : ndarray of bool
        Points that are stored / computed.
    n_computed, n_skipped : int
        Points computed in this call; points found already stored and skipped.
    n_failed : int
        Points whose run failed or did not settle (``undefined`` points are not failures).
    n_undefined : int
        Points where the run settled but the observable is undefined (value NaN).
    wall_s : float
        Wall-clock time of the call (cluster start included).
    warmup_s : float
        Largest per-worker compile/load time of this call.
    chunk_size, n_chunks : int
        Points per task and number of tasks of this call.
    n_workers : int
        Worker processes the sweep ran on (1 for ``"serial"``).
    where : str
        ``"serial"``, ``"LocalCluster(k processes)"``, the scheduler address or
        ``"client ADDRESS"``.
    status : SweepStatus
        ``"complete"``, ``"failed_runs"`` or ``"interrupted"``.
    message : str
        One line saying what happened.
    store : str or None
        The HDF5 file, if any.
    fields : dict of ndarray
        The observable's other per-point values (:attr:`Observable.fields`), by name.
    """

    grid: Grid
    observable: str
    settings: object
    values: np.ndarray
    point_status: np.ndarray
    n_rhs: np.ndarray
    run_wall_s: np.ndarray
    run_cpu_s: np.ndarray
    done: np.ndarray
    n_computed: int
    n_skipped: int
    n_failed: int
    wall_s: float
    warmup_s: float
    chunk_size: int
    n_chunks: int
    n_workers: int
    where: str
    status: SweepStatus
    message: str
    store: str | None = None
    n_undefined: int = 0
    fields: dict = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.status.success

    def point_statuses(self) -> np.ndarray:
        """The :class:`~nanoptera.sweeps.status.PointStatus` strings of the points."""
        return PointStatus.names(self.point_status)

    @property
    def cost_per_run_s(self) -> float:
        """Mean wall-clock seconds of one run on its worker (compilation excluded)."""
        w = self.run_wall_s[self.done & np.isfinite(self.run_wall_s)]
        return float(w.mean()) if w.size else math.nan

    @property
    def cpu_per_run_s(self) -> float:
        """Mean CPU seconds of one run (what the run costs without competing load)."""
        w = self.run_cpu_s[self.done & np.isfinite(self.run_cpu_s)]
        return float(w.mean()) if w.size else math.nan


# --------------------------------------------------------------------------- worker side
_WARMED: dict[tuple, float] = {}


def _ensure_warm(obs: Observable, settings) -> float:
    key = (obs.name, getattr(settings, "method", None))
    if key not in _WARMED:
        t0 = time.perf_counter()
        obs.warm(settings)
        _WARMED[key] = time.perf_counter() - t0
        return _WARMED[key]
    return 0.0


def compute_chunk(obs: Observable, settings, points: np.ndarray) -> dict:
    """Evaluate ``obs`` at ``points`` in this process (the body of one Dask task).

    Parameters
    ----------
    obs : Observable
        What to compute per point.
    settings
        The observable's settings (:class:`RunSettings` for the impact observables).
    points : array_like, shape (k, 2)
        ``(outer, inner)`` rows (``(eps, nu)`` for the impact problem).

    Returns
    -------
    dict
        Per-point arrays ``value``, ``status`` (int8 :class:`~nanoptera.sweeps.status.PointStatus` codes), ``n_rhs``,
        ``wall_s``, ``cpu_s`` (CPU time of the calling thread, insensitive to other load),
        one array per :attr:`Observable.fields`, plus ``warmup_s`` (compile/load time spent
        before the first point in this process, 0 after the first chunk) and ``worker``
        (the process id).
    """
    warm = _ensure_warm(obs, settings)
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    k = pts.shape[0]
    out = {"value": np.full(k, np.nan), "status": np.zeros(k, dtype=np.int8),
           "n_rhs": np.zeros(k, dtype=np.int64), "wall_s": np.zeros(k), "cpu_s": np.zeros(k)}
    out.update({f.name: f.empty(k) for f in obs.fields})
    for m in range(k):
        t0 = time.perf_counter()
        c0 = time.thread_time()
        r = obs(pts[m, 0], pts[m, 1], settings)
        out["cpu_s"][m] = time.thread_time() - c0
        out["value"][m] = r.value
        out["status"][m] = PointStatus(r.status).code
        out["n_rhs"][m] = r.n_rhs
        for f in obs.fields:
            if f.name in r.fields:
                out[f.name][m] = f.coerce(r.fields[f.name])
        out["wall_s"][m] = time.perf_counter() - t0
    out["warmup_s"] = warm
    out["worker"] = os.getpid()
    return out


# --------------------------------------------------------------------------- client side
def default_chunk_size(n_pending: int, n_workers: int, *, max_chunk: int = 32,
                       chunks_per_worker: int = 8) -> int:
    """Points per task: enough tasks to balance the load (``chunks_per_worker`` per worker),
    few enough points per task that a killed sweep loses little (``max_chunk``).

    Examples
    --------
    >>> default_chunk_size(10_000, 2), default_chunk_size(9, 2), default_chunk_size(100, 2)
    (32, 1, 7)
    """
    if n_pending <= 0:
        return 1
    return int(max(1, min(max_chunk, math.ceil(n_pending / (max(1, n_workers) * chunks_per_worker)))))


def _check_run_args(obs, grid, settings, no_worker_timeout, chunk_size, n_workers, scheduler, client, resume,
                    store, progress, on_start):
    """The checked arguments of :func:`run_sweep` (settings defaulted, the grid on the observable's axes)."""
    settings = settings if settings is not None else obs.settings_type()
    if not isinstance(settings, obs.settings_type):
        raise ValueError(f"settings must be a {obs.settings_type.__name__}; got {type(settings).__name__}")
    if not isinstance(grid, Grid):
        raise ValueError(f"grid must be a Grid; got {type(grid).__name__}")
    names = tuple(a.name for a in obs.axes)
    if grid.names != names:
        raise ValueError(f"grid: observable {obs.name!r} is defined on ({', '.join(names)}); "
                         f"got a grid of ({', '.join(grid.names)})")
    if grid.axes != tuple(obs.axes):  # the observable's ranges hold
        grid = Grid(grid.outer, grid.inner, axes=obs.axes)
    no_worker_timeout = check_real("no_worker_timeout", no_worker_timeout, 0.0, 86400.0, lo_open=True)
    if chunk_size is not None:
        chunk_size = check_int("chunk_size", chunk_size, 1, 1_000_000)
    if n_workers is not None:
        n_workers = check_int("n_workers", n_workers, 1, 4096)
    if scheduler is not None and scheduler != "serial":
        scheduler = _check_scheduler(scheduler)
    if client is not None and scheduler is not None:
        raise ValueError("pass either client or scheduler, not both")
    if resume and store is None:
        raise ValueError("resume=True needs a store (--store FILE)")
    for name, hook in (("progress", progress), ("on_start", on_start)):
        if hook is not None and not callable(hook):
            raise ValueError(f"{name} must be a callable or None; got {hook!r}")
    return grid, settings, no_worker_timeout, chunk_size, n_workers, scheduler


def _run_chunks(cluster: _Cluster, obs, settings, grid: Grid, chunks, absorb, *, no_worker_timeout: float,
                kept: Callable[[], str]) -> None:
    """Compute ``chunks`` (arrays of flat indices) and hand each result to ``absorb(idx, out)``."""
    if cluster.client is None:
        for idx in chunks:
            absorb(idx, compute_chunk(obs, settings, grid.points(idx)))
        return
    client = cluster.client
    token = f"{os.getpid()}-{time.time_ns()}"
    futures, index_of = [], {}
    for c, idx in enumerate(chunks):
        fut = client.submit(compute_chunk, obs, settings, grid.points(idx), pure=False,
                            key=f"nanoptera-sweep-{token}-{c}")
        futures.append(fut)
        index_of[fut.key] = idx
    try:
        _gather(client, futures, lambda fut, out: absorb(index_of[fut.key], out),
                where=cluster.where, no_worker_timeout=no_worker_timeout)
    except ClusterLostError as exc:
        raise ClusterLostError(f"{exc}; {kept()}") from None
    finally:
        try:
            client.cancel(futures)
        except Exception:  # noqa: BLE001 - the scheduler may be gone
            pass


class _Absorber:
    """Takes each finished chunk: into the point arrays, then the store, then the progress hook."""

    def __init__(self, pts: PointArrays, st, progress):
        self.pts, self.st, self.progress = pts, st, progress
        self.warmup = 0.0
        self.n_computed = 0

    def __call__(self, idx, out) -> None:
        self.pts.absorb(idx, out)
        self.warmup = max(self.warmup, float(out["warmup_s"]))
        if self.st is not None:
            self.st.write(idx, out)
        self.n_computed += idx.size
        if self.progress is not None:
            self.progress(int(idx.size))


def run_sweep(grid: Grid, observable="v_last_max", settings=None, *,
              store=None, resume: bool = False, client=None, scheduler: str | None = None,
              n_workers: int | None = None, chunk_size: int | None = None,
              connect_timeout: float = 5.0, no_worker_timeout: float = NO_WORKER_TIMEOUT,
              progress: Callable[[int], None] | None = None,
              on_start: Callable[[int, int], None] | None = None) -> SweepResult:
    """Evaluate ``observable`` on every point of ``grid``; store and resume by point.

    Parameters
    ----------
    grid : Grid
        The points, on the observable's axes (``eps x nu`` for the impact observables, eps
        being eps~ of eq. 32 when ``settings.v0 == 1``; ``nu x c`` for ``growth_rate``).
    observable : str or Observable
        A name in :data:`~nanoptera.sweeps.observables.OBSERVABLES` (e.g. ``"v_last_max"``).
    settings : optional
        The observable's settings shared by all points (:class:`RunSettings`: chain size,
        impulse, integrator and tolerances; default: the settings type's defaults).
    store : path, optional
        HDF5 file (:mod:`nanoptera.sweeps.store`). A new file is created; an existing
        one is continued only with ``resume=True`` and only if it holds the same sweep;
        stored points are skipped, never recomputed or overwritten.
    client : dask.distributed.Client, optional
        Run on this client (not closed afterwards).
    scheduler : str, optional
        ``"tcp://HOST:PORT"`` of a running scheduler, or ``"serial"``; default: an
        embedded LocalCluster with ``n_workers`` processes (default: the usable cores,
        ``dask.system.CPU_COUNT``).
    chunk_size : int, optional
        Points per task (default :func:`default_chunk_size`).
    connect_timeout : float
        Seconds to wait for a remote scheduler before ``ConnectionError``.
    no_worker_timeout : float
        Seconds the sweep waits, with points pending, while the cluster has no live worker
        (or its scheduler cannot be reached) before it stops with :class:`ClusterLostError`
        (default :data:`NO_WORKER_TIMEOUT`); the points stored until then are kept.
    progress : callable, optional
        Called with the number of points finished, after each chunk is stored.
    on_start : callable, optional
        Called once as ``on_start(n_pending, n_skipped)`` before the first chunk.

    Returns
    -------
    SweepResult

    Examples
    --------
    >>> from nanoptera.sweeps import Grid, run_sweep
    >>> r = run_sweep(Grid([0.05], [0.05, 0.9]), "v_last_max", scheduler="serial")  # doctest: +SKIP
    >>> r.values.shape                                                                # doctest: +SKIP
    (1, 2)
    """
    from .store import SweepStore

    t_start = time.perf_counter()
    obs = get_observable(observable)
    grid, settings, no_worker_timeout, chunk_size, n_workers, scheduler = _check_run_args(
        obs, grid, settings, no_worker_timeout, chunk_size, n_workers, scheduler, client, resume, store,
        progress, on_start)
    pts = PointArrays(grid.shape, obs.fields)
    st = None if store is None else SweepStore.open_for_sweep(store, grid, obs, settings, resume=resume)
    cluster, interrupted = _Cluster(), False
    try:
        if st is not None:
            pts.load(st.read())
        pending = st.pending() if st is not None else np.arange(grid.size)
        n_skipped = grid.size - pending.size
        if pending.size:
            cluster = _Cluster.start(scheduler, client, n_workers, connect_timeout)
        csize = chunk_size or default_chunk_size(pending.size, cluster.workers)
        chunks = [pending[s:s + csize] for s in range(0, pending.size, csize)]
        if st is not None and chunks:
            st.begin_session()
        if on_start is not None:
            on_start(int(pending.size), int(n_skipped))
        absorb = _Absorber(pts, st, progress)
        try:
            _run_chunks(cluster, obs, settings, grid, chunks, absorb, no_worker_timeout=no_worker_timeout,
                        kept=lambda: _kept(pts, grid, store))
        except KeyboardInterrupt:
            interrupted = True
        finally:
            cluster.close()
    finally:
        if st is not None:
            st.close()
    return _outcome(grid, obs, settings, pts, absorb, cluster, store, interrupted=interrupted,
                    n_skipped=int(n_skipped), csize=int(csize), n_chunks=len(chunks),
                    wall_s=time.perf_counter() - t_start)


def _outcome(grid, obs, settings, pts: PointArrays, absorb: _Absorber, cluster: _Cluster, store, *,
             interrupted: bool, n_skipped: int, csize: int, n_chunks: int, wall_s: float) -> SweepResult:
    """The :class:`SweepResult` of a finished (or interrupted) sweep."""
    n_failed, n_undefined = pts.counts()
    code, msg = outcome(interrupted, n_failed, n_undefined, int(pts.done.sum()), grid.size, absorb.n_computed,
                        n_skipped, obs.name)
    return SweepResult(grid=grid, observable=obs.name, settings=settings, values=pts.values,
                       point_status=pts.status, n_rhs=pts.n_rhs, run_wall_s=pts.run_wall, run_cpu_s=pts.run_cpu,
                       done=pts.done, n_computed=absorb.n_computed, n_skipped=n_skipped, n_failed=n_failed,
                       wall_s=wall_s, warmup_s=absorb.warmup, chunk_size=csize, n_chunks=n_chunks,
                       n_workers=int(cluster.workers), where=cluster.where, status=code, message=msg,
                       n_undefined=n_undefined, store=None if store is None else str(store), fields=pts.fields)


def _kept(pts: PointArrays, grid: Grid, store) -> str:
    """What a lost cluster leaves behind (said in its error)."""
    n = int(pts.done.sum())
    if store is not None:
        return f"{n} of {grid.size} points stored in {store}; --resume continues"
    return f"{n} of {grid.size} points were done (not stored: no --store)"
