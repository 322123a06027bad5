"""Where the chunks of a sweep run: a remote Dask scheduler, an embedded LocalCluster, or this process.

:func:`connect` probes and connects to a running scheduler (bounded by a timeout as a
whole); :func:`_gather` fetches results as they finish and tells a lost cluster
(:class:`ClusterLostError`) from a slow one; :class:`_Cluster` is what one sweep runs on
and owns.
"""
from __future__ import annotations

import logging
import re
import time
from dataclasses import dataclass

from nanoptera._validation import check_real

__all__ = ["connect", "ClusterLostError", "NO_WORKER_TIMEOUT"]

#: seconds a sweep waits with points pending and no live worker before it stops (the default)
NO_WORKER_TIMEOUT = 60.0


class ClusterLostError(ConnectionError):
    """The scheduler went away, or no worker was alive for too long, during a sweep
    (the points stored so far are kept; ``--resume`` continues)."""


_SCHEDULER_RE = re.compile(r"^(tcp|tls|inproc|ucx|ws|wss)://[^\s:/]+(:\d+)?$|^[^\s:/]+:\d+$")


def _check_scheduler(address: str) -> str:
    if not isinstance(address, str) or not _SCHEDULER_RE.match(address.strip()):
        raise ValueError(f"--scheduler must be 'serial' or an address like tcp://HOST:PORT; got {address!r}")
    a = address.strip()
    port = a.rsplit(":", 1)[1] if a.count(":") >= (2 if "://" in a else 1) else None
    if port is not None and not 1 <= int(port) <= 65535:
        raise ValueError(f"--scheduler port must be in [1, 65535]; got {int(port)} in {address!r}")
    return a if "://" in a else "tcp://" + a


async def _identity(address: str, timeout: float) -> dict:
    """The scheduler's ``identity`` reply (one round trip on a fresh comm)."""
    from distributed.comm import connect as comm_connect

    comm = await comm_connect(address, timeout=timeout)
    try:
        await comm.write({"op": "identity", "reply": True})
        return await comm.read()
    finally:
        comm.abort()


def _probe_scheduler(address: str, timeout: float) -> dict:
    """``_identity`` bounded by ``timeout`` as a whole, in a thread of its own (so that it also
    works where an event loop is already running, e.g. Jupyter)."""
    import asyncio
    from concurrent.futures import ThreadPoolExecutor

    def run():
        return asyncio.run(asyncio.wait_for(_identity(address, timeout), timeout))

    with ThreadPoolExecutor(1) as pool:
        return pool.submit(run).result()


def connect(address: str, timeout: float = 5.0):
    """A ``dask.distributed.Client`` for a running scheduler.

    The scheduler is probed first with one ``identity`` round trip bounded by ``timeout``
    as a whole: ``Client(timeout=...)`` alone waits forever on a port that accepts the
    connection but never answers (another service, a proxy).

    Parameters
    ----------
    address : str
        ``tcp://HOST:PORT`` (or ``HOST:PORT``; other Dask protocols accepted).
    timeout : float
        Seconds to wait for the scheduler, in (0, 600].

    Returns
    -------
    distributed.Client
        Not set as the default client; the caller closes it.

    Raises
    ------
    ValueError
        Malformed address or timeout (the message names ``--scheduler``/``connect_timeout``).
    ConnectionError
        No Dask scheduler answered within ``timeout`` seconds.
    """
    from distributed import Client

    address = _check_scheduler(address)
    timeout = check_real("connect_timeout", timeout, 0.0, 600.0, lo_open=True)
    def no_answer(exc):
        return ConnectionError(f"--scheduler {address}: no Dask scheduler answered within "
                               f"{timeout:g} s ({type(exc).__name__}{': ' + str(exc) if str(exc) else ''})")

    try:
        ident = _probe_scheduler(address, timeout)
    except (OSError, TimeoutError) as exc:  # distributed raises OSError("Timed out ...")
        raise no_answer(exc) from None
    except Exception as exc:  # noqa: BLE001 - a service that talks first (SSH, HTTP) is read as garbage
        raise ConnectionError(f"--scheduler {address}: the server there is not a Dask scheduler (its reply "
                              f"could not be read as one: {type(exc).__name__})") from None
    if not isinstance(ident, dict) or ident.get("type") != "Scheduler":
        raise ConnectionError(f"--scheduler {address}: the server there is not a Dask scheduler "
                              f"(identity {str(ident)[:80]!r})")
    try:
        return Client(address, timeout=f"{timeout}s", set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise no_answer(exc) from None


def _lost_errors() -> tuple:
    """The exceptions by which a future tells that its cluster (not its task) failed."""
    import asyncio
    import concurrent.futures

    from distributed.comm.core import CommClosedError
    from distributed.scheduler import KilledWorker

    return (asyncio.CancelledError, concurrent.futures.CancelledError, CommClosedError, KilledWorker,
            OSError, TimeoutError)


def _has_workers(client) -> bool:
    """Whether the client's scheduler answers and has at least one worker."""
    if client.status != "running":
        return False
    try:
        return bool(client.scheduler_info(n_workers=-1).get("workers"))
    except Exception:  # noqa: BLE001 - any failure to ask is "none known alive"
        return False


def _result(fut, client, *, where: str, no_worker_timeout: float, poll: float):
    """``fut.result()``, which waits for ever when the worker holding a finished result died
    and no worker is left to recompute it: asked every ``poll`` seconds, given up (with
    :class:`ClusterLostError`) after ``no_worker_timeout`` seconds without a live worker."""
    idle_since = None
    while True:
        try:
            return fut.result(timeout=poll)
        except TimeoutError:
            if _has_workers(client):
                idle_since = None
            elif idle_since is None:
                idle_since = time.monotonic()
            elif time.monotonic() - idle_since > no_worker_timeout:
                raise ClusterLostError(f"no live Dask worker at {where} (or its scheduler unreachable) for "
                                       f"{no_worker_timeout:g} s while a result was fetched; stopped") from None


def _gather(client, futures, on_result, *, where: str, no_worker_timeout: float, poll: float = 1.0) -> None:
    """Call ``on_result(future, result)`` as each future finishes, in this thread.

    Results are fetched here, not by a background gather: a Ctrl-C then leaves nothing in
    flight to fail noisily while the cluster shuts down.

    Raises
    ------
    ClusterLostError
        The scheduler went away, a task's workers kept dying, or no worker was alive (or the
        scheduler reachable) for ``no_worker_timeout`` seconds while futures were pending.
    """
    from distributed import as_completed

    lost = _lost_errors()
    finished = as_completed(futures, loop=client.loop)
    n_left, idle_since, asked = len(futures), None, time.monotonic()
    while n_left:
        done = finished.next_batch(block=False)
        if not done:
            time.sleep(0.02)
            if time.monotonic() - asked < poll:
                continue
            asked = time.monotonic()
        n_left -= len(done)
        for fut in done:
            try:
                out = _result(fut, client, where=where, no_worker_timeout=no_worker_timeout, poll=poll)
            except ClusterLostError:
                raise
            except lost as exc:
                why = "its scheduler went away" if client.status != "running" else type(exc).__name__
                raise ClusterLostError(f"the Dask cluster at {where} failed a task: {why}") from None
            on_result(fut, out)
            fut.release()
        if done or _has_workers(client):
            idle_since = None
        elif idle_since is None:
            idle_since = time.monotonic()
        elif time.monotonic() - idle_since > no_worker_timeout:
            raise ClusterLostError(f"no live Dask worker at {where} (or its scheduler unreachable) for "
                                   f"{no_worker_timeout:g} s with {n_left} tasks pending; stopped")


def _local_cluster(n_workers: int):
    from distributed import Client, LocalCluster

    # dashboard_address=None still binds the scheduler's HTTP server to :8787 (a second sweep on
    # the machine then warns and moves); a random loopback port collides with nothing
    cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                           dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR)
    return cluster, Client(cluster, set_as_default=False)


@dataclass
class _Cluster:
    """Where the chunks of one sweep run: the client (None in this process) and what the sweep owns."""

    client: object = None
    where: str = "serial"
    workers: int = 1
    own_client: object = None
    own_cluster: object = None

    @classmethod
    def start(cls, scheduler, client, n_workers, connect_timeout) -> "_Cluster":
        """Connect to ``scheduler``, use ``client`` or start a LocalCluster (``"serial"``: none)."""
        if scheduler == "serial":
            return cls()
        if client is None and scheduler is not None:
            client = connect(scheduler, connect_timeout)
            c = cls(client, scheduler, own_client=client)
        elif client is None:
            from dask.system import CPU_COUNT   # honours CPU affinity and cgroup quotas

            workers = n_workers or CPU_COUNT
            own_cluster, client = _local_cluster(workers)
            return cls(client, f"LocalCluster({workers} processes)", workers, client, own_cluster)
        else:
            c = cls(client, f"client {client.scheduler.address}")
        c.workers = max(1, len(client.scheduler_info(n_workers=-1).get("workers", {})))
        return c

    def close(self) -> None:
        if self.own_client is not None:
            self.own_client.close()
        if self.own_cluster is not None:
            self.own_cluster.close()
