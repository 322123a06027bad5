"""Faults of the execution environment end in one line and the documented exit code:
a --scheduler that is not a Dask scheduler, an invalid port, a cluster without a live
worker (which must not wait forever)."""
from __future__ import annotations

import logging
import socket
import threading

import pytest

from nanoptera.cli import main
from nanoptera.sweeps import Grid, run_sweep
from nanoptera.sweeps.engine import ClusterLostError

SWEEP = ["sweep", "--eps", "0.1", "--nu", "0.5,0.6", "--quiet", "--n-beads", "20", "--n-plain", "5"]


@pytest.fixture
def banner_server():
    """A loopback service that talks first (like SSH) and then keeps the connection open."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(4)
    srv.settimeout(0.2)
    stop = threading.Event()
    conns = []

    def serve():
        while not stop.is_set():
            try:
                c, _ = srv.accept()
            except OSError:
                continue
            c.sendall(b"SSH-2.0-OpenSSH_9.6 nanoptera-test\r\n" + b"\xff" * 64)
            conns.append(c)

    t = threading.Thread(target=serve, daemon=True)
    t.start()
    yield f"tcp://127.0.0.1:{srv.getsockname()[1]}"
    stop.set()
    t.join(2)
    for c in conns:
        c.close()
    srv.close()


def _one_line(capsys, rc, code):
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == code and len(err) == 1, err
    return err[0]


@pytest.mark.timeout(60)  # it used to wait for ever
def test_a_service_that_talks_first_is_not_a_scheduler(banner_server, capsys, tmp_path):
    rc = main([*SWEEP, "--scheduler", banner_server, "--connect-timeout", "3", "--store", str(tmp_path / "s.h5")])
    line = _one_line(capsys, rc, 3)
    assert "not a Dask scheduler" in line


def test_invalid_port_is_bad_input_at_once(capsys):
    rc = main([*SWEEP, "--scheduler", "tcp://127.0.0.1:99999"])
    line = _one_line(capsys, rc, 2)
    assert "--scheduler" in line and "65535" in line


@pytest.mark.timeout(60)  # it used to wait for ever
def test_a_cluster_without_workers_stops_with_a_message(tmp_path, capsys):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=0, processes=False, protocol="tcp://", host="127.0.0.1",
                                  scheduler_port=0, dashboard_address="127.0.0.1:0",
                                  silence_logs=logging.CRITICAL) as cluster:  # no log lines in later tests
        with pytest.raises(ClusterLostError, match="no live Dask worker.*for 2 s"):
            run_sweep(Grid([0.1], [0.5, 0.6]), scheduler=cluster.scheduler_address, no_worker_timeout=2,
                      store=tmp_path / "s.h5")
        rc = main([*SWEEP, "--scheduler", cluster.scheduler_address, "--no-worker-timeout", "1",
                   "--store", str(tmp_path / "t.h5")])
        line = _one_line(capsys, rc, 3)
        assert "0 of 2 points stored" in line and "--resume" in line


# --------------------------------------------------------------------------- size budgets
def test_sizes_beyond_the_machine_are_refused_before_allocating():
    from nanoptera.waves import solve_wave

    for kw, name in ((dict(L=1e12), "^L = "), (dict(dx=1e-12), "^dx = "), (dict(n_points=10**10), "^n_points = ")):
        with pytest.raises(ValueError, match=name + ".*TB of memory.*--allow-large"):
            solve_wave(0.05, 1.0, **kw)


@pytest.mark.parametrize("argv, option", [
    (["simulate", "--beads", "1000000000"], "--n-beads"),
    (["wave", "--nu", "0.05", "--c", "1", "--L", "1e9"], "--L"),
    (["wave", "--nu", "0.05", "--c", "1", "--dx", "1e-9"], "--dx"),
    (["wave", "--nu", "0.05", "--c", "1", "--wavelengths", "1000000"], "--wavelengths"),
    (["wave", "--nu", "0.05", "--c", "1e6"], "--c"),
    (["trace", "--param", "nu", "--start", "0.02", "--stop", "0.1", "--c", "1", "--n-points", "1000000000"],
     "--n-points"),
    (["map", "--n-contacts", "1000000000"], "--n-contacts"),
])
def test_cli_sizes_refused_with_the_estimate(capsys, argv, option):
    line = _one_line(capsys, main(argv), 2)
    assert line.split(": error: ")[1].startswith(option) and "memory" in line and "--allow-large" in line


def test_allow_large_lifts_the_budget():
    from nanoptera._validation import allow_large, check_budget, machine_memory

    with pytest.raises(ValueError, match="memory"):
        check_budget("n", 1, nbytes=machine_memory())
    with allow_large():
        check_budget("n", 1, nbytes=machine_memory(), seconds=1e9 / 1e9)


def test_a_slow_default_grid_is_warned_about_with_its_time():
    from nanoptera._validation import LargeRequestWarning
    from nanoptera.waves.box import Box

    with pytest.warns(LargeRequestWarning, match=r"N = 307200 .* will take at least about"):
        box = Box.make(1e-6, 1.0)
    assert box.N == 307200


def test_messages_name_the_option(capsys):
    a = _one_line(capsys, main(["trace", "--param", "nu", "--start", "0.02", "--stop", "0.1", "--c", "1",
                                "--max-steps", "0"]), 2)
    b = _one_line(capsys, main(["trace", "--param", "nu", "--start", "0.02", "--stop", "0.1", "--c", "1",
                                "--max-steps", "-1"]), 2)
    assert a.replace("got 0", "") == b.replace("got -1", "") and "[1, inf)" in a
    with pytest.raises(SystemExit) as e:  # antiresonance's search sets its own corrector tolerance
        main(["antiresonance", "--newton-tol", "0"])
    assert e.value.code == 2


def test_verify_of_no_wave_is_a_value_error():
    from nanoptera.waves import verify

    with pytest.raises(ValueError, match="^wave must be a Wave"):
        verify(None)


def test_a_box_artifact_warning_is_in_the_result(capsys):
    import json

    rc = main(["wave", "--nu", "0.05", "--c", "1", "--box-phase", "1e-9", "--json"])
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert any("box artifact" in w for w in out["warnings"]) and rc == (0 if out["status"] == "converged" else 1)
