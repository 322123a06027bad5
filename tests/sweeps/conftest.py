import os
import signal
import socket
import subprocess
import sys
import time

import pytest


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _stop(procs, grace=10.0):
    for p in procs:
        if p.poll() is None:
            p.terminate()
    t0 = time.monotonic()
    for p in procs:
        try:
            p.wait(timeout=max(0.1, grace - (time.monotonic() - t0)))
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(timeout=10)


def _wait_for_cluster(addr, procs, log_dir, timeout):
    """Wait (at most ``timeout`` s) until the scheduler answers with two workers; fail at once,
    with the logs, if one of the processes exits (e.g. the port was taken meanwhile)."""
    from distributed import Client

    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        dead = [p.args[3] for p in procs if p.poll() is not None]
        if dead:
            break
        try:
            with Client(addr, timeout="5s", set_as_default=False) as c:
                c.wait_for_workers(2, timeout=max(1.0, min(10.0, deadline - time.monotonic())))
                return
        except (OSError, TimeoutError):
            continue
    logs = "\n".join(f"--- {f.name}\n{f.read_text()[-2000:]}" for f in sorted(log_dir.glob("*.log")))
    pytest.fail(f"dask scheduler + 2 workers at {addr} not up (exited: {dead or 'none'}) "
                f"within {timeout:g} s\n{logs}")


@pytest.fixture
def dask_two_workers(tmp_path):
    """A real `dask scheduler` and two `dask worker` processes on 127.0.0.1 (random ports).

    Yields the scheduler address; everything is stopped afterwards, whatever happened.
    """
    port = free_port()
    addr = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, OMP_NUM_THREADS="1", PYTHONUNBUFFERED="1")
    logs = []
    procs = []
    try:
        log = open(tmp_path / "scheduler.log", "w")
        logs.append(log)
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1",
             "--port", str(port), "--no-dashboard", "--dashboard-address", "127.0.0.1:0"],
            stdout=log, stderr=subprocess.STDOUT, env=env))
        for k in range(2):
            log = open(tmp_path / f"worker{k}.log", "w")
            logs.append(log)
            procs.append(subprocess.Popen(
                [sys.executable, "-m", "dask", "worker", addr, "--nthreads", "1",
                 "--nworkers", "1", "--no-nanny", "--no-dashboard", "--host", "127.0.0.1",
                 "--death-timeout", "60", "--name", f"w{k}"],
                stdout=log, stderr=subprocess.STDOUT, env=env))
        _wait_for_cluster(addr, procs, tmp_path, timeout=90.0)
        yield addr
    finally:
        # stop the workers first (SIGTERM: they close and say goodbye), then the scheduler
        _stop(procs[1:], grace=10.0)
        _stop(procs[:1], grace=10.0)
        for log in logs:
            log.close()


@pytest.fixture
def killable():
    """Start subprocesses in their own process group; kill the group (SIGKILL) at the end."""
    started = []

    def start(argv, **kw):
        p = subprocess.Popen(argv, start_new_session=True, **kw)
        started.append(p)
        return p

    yield start
    for p in started:
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        p.wait(timeout=30)
