"""Probe the toolkit's fault handling and write the table of docs/validation/faults.md.

Categories: bad command-line inputs, bad API calls, SIGKILLs with --resume, Dask faults on a
loopback cluster, damaged files, concurrent writers, numerical stress. A probe is *clean*
when it ends within its time limit with the documented exit code (0 success, 1 computed but
failed its check, 2 bad input, 3 no scheduler) and, for a failure, one line on stderr (API:
a ``ValueError`` of one line); a store probe also needs every stored point to survive and
the damaged file to stay unmodified.

Usage::

    nice python scripts/fault_probe.py [--out docs/validation/faults.md]   # ~5 min on 2 cores
"""
from __future__ import annotations

import argparse
import hashlib
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

PY = [sys.executable, "-m", "nanoptera"]
ENV = dict(os.environ, OMP_NUM_THREADS="1", NUMBA_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
SMALL = ["--n-points", "384", "--L-target", "30"]
RESULTS: list[tuple[str, str, bool, str]] = []


def record(category: str, name: str, ok: bool, detail: str) -> None:
    RESULTS.append((category, name, bool(ok), detail))
    print(f"[{'clean' if ok else 'FAULT'}] {category}: {name}: {detail}", flush=True)


def cli(argv, timeout=60.0, cwd=None):
    t0 = time.monotonic()
    try:
        r = subprocess.run(PY + argv, capture_output=True, text=True, timeout=timeout, env=ENV, cwd=cwd)
    except subprocess.TimeoutExpired:
        return None, [], time.monotonic() - t0
    err = [line for line in r.stderr.strip().splitlines() if line and ": warning: " not in line]
    return r.returncode, err, time.monotonic() - t0


def probe_cli(category, name, argv, code, timeout=60.0):
    rc, err, wall = cli(argv, timeout)
    one = code == 0 or len(err) == 1
    record(category, name, rc == code and one, f"exit {rc} (want {code}), {len(err)} stderr lines, {wall:.1f} s"
           + (f": {err[-1][:110]}" if err else ""))


def sha(p) -> str:
    return hashlib.sha256(Path(p).read_bytes()).hexdigest()


# --------------------------------------------------------------------------- categories
BAD_CLI = [
    ("simulate --beads 1", ["simulate", "--beads", "1"]),
    ("simulate --beads 1e9", ["simulate", "--beads", "1e9"]),
    ("simulate --beads 1000000000", ["simulate", "--beads", "1000000000"]),
    ("simulate --t-end -1", ["simulate", "--t-end", "-1"]),
    ("simulate --v0 nan", ["simulate", "--v0", "nan"]),
    ("simulate --rtol 0", ["simulate", "--rtol", "0"]),
    ("simulate --plot x.txt", ["simulate", "--plot", "x.txt"]),
    ("wave --c 0", ["wave", "--nu", "0.05", "--c", "0"]),
    ("wave --c 1e6", ["wave", "--nu", "0.05", "--c", "1e6"]),
    ("wave --L 1e9", ["wave", "--nu", "0.05", "--c", "1", "--L", "1e9"]),
    ("wave --dx 1e-9", ["wave", "--nu", "0.05", "--c", "1", "--dx", "1e-9"]),
    ("wave --wavelengths 1000000", ["wave", "--nu", "0.05", "--c", "1", "--wavelengths", "1000000"]),
    ("wave --box-phase 1", ["wave", "--nu", "0.05", "--c", "1", "--box-phase", "1"]),
    ("trace --param x", ["trace", "--param", "x", "--start", "0", "--stop", "1", "--c", "1"]),
    ("trace --n-points 1000000000", ["trace", "--param", "nu", "--start", "0.02", "--stop", "0.1", "--c", "1",
                                     "--n-points", "1000000000"]),
    ("trace --max-steps 0", ["trace", "--param", "nu", "--start", "0.02", "--stop", "0.1", "--c", "1",
                             "--max-steps", "0"]),
    ("trace --max-steps -1", ["trace", "--param", "nu", "--start", "0.02", "--stop", "0.1", "--c", "1",
                              "--max-steps", "-1"]),
    ("trace --name a/b", ["trace", "--param", "nu", "--start", "0.02", "--stop", "0.1", "--c", "1",
                          "--out", "{tmp}/a.h5", "--name", "a/b"]),
    ("trace --out t.txt", ["trace", "--param", "nu", "--start", "0.02", "--stop", "0.1", "--c", "1",
                           "--out", "{tmp}/t.txt"]),
    ("antiresonance --newton-tol 0", ["antiresonance", "--newton-tol", "0"]),
    ("antiresonance --n 0", ["antiresonance", "--n", "0"]),
    ("verify missing.h5", ["verify", "{tmp}/missing.h5"]),
    ("plot --out x.txt", ["plot", "{tmp}/missing.h5", "--out", "{tmp}/x.txt"]),
    ("map --nu 0", ["map", "--nu", "0"]),
    ("map --n-contacts 1000000000", ["map", "--n-contacts", "1000000000"]),
    ("sweep --eps 1:0:3", ["sweep", "--eps", "1:0:3", "--nu", "0.5"]),
    ("sweep --store r.csv", ["sweep", "--eps", "0.1", "--nu", "0.5", "--store", "{tmp}/r.csv"]),
    ("sweep --scheduler tcp://127.0.0.1:99999", ["sweep", "--eps", "0.1", "--nu", "0.5", "--scheduler",
                                                  "tcp://127.0.0.1:99999"]),
    ("attenuation-map --n 1", ["attenuation-map", "--out", "{tmp}/m.png", "--n", "1"]),
    ("check missing.h5", ["check", "{tmp}/missing.h5"]),
]


def bad_cli(tmp):
    for name, argv in BAD_CLI:
        probe_cli("bad CLI input", name, [a.format(tmp=tmp) for a in argv], 2)


def bad_api():
    from nanoptera.families.store import BranchWriter, read_branch
    from nanoptera.lattice import Chain, simulate
    from nanoptera.sweeps import Grid, run_sweep
    from nanoptera.waves import solve_wave, verify

    calls = [
        ("solve_wave(0.05, 1, L=1e12)", lambda: solve_wave(0.05, 1.0, L=1e12)),
        ("solve_wave(0.05, 1, dx=1e-12)", lambda: solve_wave(0.05, 1.0, dx=1e-12)),
        ("solve_wave(0.05, 1, n_points=7)", lambda: solve_wave(0.05, 1.0, n_points=7)),
        ("solve_wave(-1, 1)", lambda: solve_wave(-1.0, 1.0)),
        ("verify(None)", lambda: verify(None)),
        ("simulate(None, 1)", lambda: simulate(None, 1.0)),
        ("simulate(Chain(), -1)", lambda: simulate(Chain(), -1.0)),
        ("simulate(Chain(), 1, method='rk4')", lambda: simulate(Chain(), 1.0, method="rk4")),
        ("read_branch(missing)", lambda: read_branch("/nonexistent/f.h5")),
        ("BranchWriter(name='a/b')", lambda: BranchWriter(tempfile.mktemp(suffix=".h5"), "a/b", param="nu")),
        ("run_sweep(grid=None)", lambda: run_sweep(None)),
        ("run_sweep(scheduler='tcp://h:99999')", lambda: run_sweep(Grid([0.1], [0.5]), scheduler="tcp://h:99999")),
        ("Grid([], [0.5])", lambda: Grid([], [0.5])),
    ]
    for name, call in calls:
        t0 = time.monotonic()
        try:
            call()
            ok, detail = False, "no error"
        except ValueError as exc:
            ok, detail = "\n" not in str(exc), f"ValueError: {str(exc)[:100]}"
        except Exception as exc:  # noqa: BLE001
            ok, detail = False, f"{type(exc).__name__}: {str(exc)[:100]}"
        record("bad API call", name, ok and time.monotonic() - t0 < 5, detail)


def _trace_argv(path, *extra):
    return ["trace", "--param", "nu", "--start", "0.005", "--stop", "0.3", "--c", "1", "--out", str(path),
            *SMALL, *extra]


def _wait_points(path, n, proc, limit=120.0):
    from nanoptera.families.store import read_branch

    t0 = time.monotonic()
    while time.monotonic() - t0 < limit and proc.poll() is None:
        try:
            if read_branch(path).n_points >= n:
                return True
        except (ValueError, OSError):
            pass
        time.sleep(0.1)
    return False


def kills(tmp):
    from nanoptera.families.store import read_branch
    from nanoptera.sweeps import load

    path = tmp / "k.h5"
    p = subprocess.Popen(PY + _trace_argv(path, "--max-steps", "40"), env=ENV, stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)
    got = _wait_points(path, 5, p)
    p.kill()
    p.wait()
    n = read_branch(path).n_points
    rc, err, _ = cli(_trace_argv(path, "--max-steps", "40", "--resume"), 300)
    b = read_branch(path)
    record("SIGKILL", "trace killed, then --resume", got and rc == 0 and b.complete and b.n_points >= n,
           f"{n} points at the kill, {b.n_points} after --resume (exit {rc})")
    out = tmp / "s.h5"
    argv = ["sweep", "--eps", "0.02:0.5:4", "--nu", "0.05:0.9:4", "--store", str(out), "--scheduler", "serial",
            "--chunk-size", "1", "--quiet", "--n-beads", "60", "--n-plain", "20"]
    p = subprocess.Popen(PY + argv, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    t0 = time.monotonic()
    k = 0
    while time.monotonic() - t0 < 120 and p.poll() is None and k < 3:
        try:
            k = int(load(out).done.sum())
        except (ValueError, OSError):
            pass
        time.sleep(0.05)
    p.kill()
    p.wait()
    k = int(load(out).done.sum())
    rc, err, _ = cli(argv + ["--resume"], 300)
    d = load(out)
    record("SIGKILL", "sweep killed, then --resume", rc == 0 and d.done.all() and (d.attempts == 1).all(),
           f"{k} of 16 stored at the kill; after --resume {int(d.done.sum())} of 16, each computed once (exit {rc})")


class Banner:
    """A loopback service that talks first."""

    def __init__(self, text: bytes):
        self.srv = socket.socket()
        self.srv.bind(("127.0.0.1", 0))
        self.srv.listen(4)
        self.srv.settimeout(0.2)
        self.text, self.stop, self.conns = text, threading.Event(), []
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()
        self.address = f"tcp://127.0.0.1:{self.srv.getsockname()[1]}"

    def _serve(self):
        while not self.stop.is_set():
            try:
                c, _ = self.srv.accept()
            except OSError:
                continue
            c.sendall(self.text)
            self.conns.append(c)

    def close(self):
        self.stop.set()
        self.thread.join(2)
        for c in self.conns:
            c.close()
        self.srv.close()


def _free_port() -> int:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def dask_faults(tmp):
    base = ["sweep", "--eps", "0.1,0.2", "--nu", "0.5,0.6", "--quiet", "--n-beads", "40", "--n-plain", "10"]
    for label, text in (("SSH banner", b"SSH-2.0-OpenSSH_9.6\r\n"), ("HTTP reply", b"HTTP/1.1 400 Bad Request\r\n\r\n")):
        b = Banner(text)
        try:
            probe_cli("Dask fault", f"--scheduler at a service that talks first ({label})",
                      base + ["--scheduler", b.address, "--connect-timeout", "3"], 3)
        finally:
            b.close()
    probe_cli("Dask fault", "--scheduler port 99999", base + ["--scheduler", "tcp://127.0.0.1:99999"], 2, 10)
    probe_cli("Dask fault", "--scheduler with nothing listening",
              base + ["--scheduler", f"tcp://127.0.0.1:{_free_port()}", "--connect-timeout", "2"], 3, 20)
    # a real scheduler on loopback: no worker, then workers and the scheduler killed mid-sweep
    port = _free_port()
    sched = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                              "--port", str(port), "--no-dashboard"], env=ENV, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL, start_new_session=True)
    address = f"tcp://127.0.0.1:{port}"
    try:
        time.sleep(4)
        probe_cli("Dask fault", "scheduler without any live worker (--no-worker-timeout 5)",
                  base + ["--scheduler", address, "--no-worker-timeout", "5", "--store", str(tmp / "nw.h5")], 3, 60)
        from nanoptera.sweeps import load

        for label, victim, limit in (("every worker killed mid-sweep", "worker", 60),
                                     ("scheduler killed mid-sweep", "scheduler", 90)):
            worker = _start_worker(address)
            out = tmp / f"{victim}.h5"
            argv = PY + ["sweep", "--eps", "0.02:0.5:5", "--nu", "0.05:0.9:5", "--quiet", "--chunk-size", "1",
                         "--scheduler", address, "--no-worker-timeout", "5", "--out", str(out)]
            p = subprocess.Popen(argv, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            _until_stored(out, 2, p)
            os.killpg((worker if victim == "worker" else sched).pid, signal.SIGKILL)
            ok, detail = _expect_exit(p, 3, limit)
            record("Dask fault", label, ok and load(out).done.sum() >= 2, detail)
        os.killpg(worker.pid, signal.SIGKILL)
    finally:
        for proc in (sched,):
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass


def _start_worker(address: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
                             "--no-nanny", "--no-dashboard"], env=ENV, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)


def _expect_exit(p: subprocess.Popen, code: int, limit: float) -> tuple[bool, str]:
    """Whether ``p`` ends within ``limit`` s with ``code`` and one line on stderr, and what it did."""
    t0 = time.monotonic()
    try:
        _, err = p.communicate(timeout=limit)
    except subprocess.TimeoutExpired:
        p.kill()
        return False, f"still waiting after {limit:g} s"
    lines = [x for x in err.strip().splitlines() if ": warning: " not in x]
    return (p.returncode == code and len(lines) == 1,
            f"exit {p.returncode} after {time.monotonic() - t0:.1f} s: {lines[-1][:110] if lines else ''}")


def _until_stored(path, n, proc, limit=120.0):
    import h5py

    t0 = time.monotonic()
    while time.monotonic() - t0 < limit and proc.poll() is None:
        try:
            with h5py.File(path, "r", locking=False) as f:
                if int(f["done"][()].sum()) >= n:
                    return
        except (OSError, KeyError):
            pass
        time.sleep(0.1)


def _damage(p: Path, how: str) -> None:
    size = p.stat().st_size
    rng = np.random.default_rng(7)
    with open(p, "r+b") as fh:
        if how.startswith("truncated to"):
            fh.truncate(size * int(how.split()[-1][:-1]) // 100)
        elif how == "garbage at offset 96":
            fh.seek(96)
            fh.write(rng.integers(0, 256, 4096, dtype=np.uint8).tobytes())
        elif how == "4 KB garbage in the middle":
            fh.seek(size // 2)
            fh.write(rng.integers(0, 256, 4096, dtype=np.uint8).tobytes())
        elif how == "zeroed tail":
            fh.seek(size - size // 4)
            fh.write(bytes(size // 4))
    if how == "not HDF5":
        p.write_bytes(b"nu,amplitude\n0.1,1.5\n" * 100)


DAMAGE = ["truncated to 10%", "truncated to 50%", "truncated to 99%", "garbage at offset 96",
          "4 KB garbage in the middle", "zeroed tail", "not HDF5"]


def damaged(tmp):
    fam = tmp / "family.h5"
    rc, _, _ = cli(_trace_argv(fam, "--max-steps", "30"), 300)
    sweep = tmp / "sweep.h5"
    sweep_argv = ["sweep", "--eps", "0.1,0.2", "--nu", "0.5,0.6", "--scheduler", "serial", "--quiet",
                  "--n-beads", "40", "--n-plain", "10", "--out", str(sweep)]
    cli(sweep_argv, 120)
    for how in DAMAGE:
        p = tmp / "d.h5"
        shutil.copy(fam, p)
        _damage(p, how)
        before = sha(p)
        for label, argv, code in (("plot", ["plot", str(p), "--out", str(tmp / "d.png")], 2),
                                  ("verify", ["verify", str(p), "--every", "100", "--t-end", "5"], 2),
                                  ("trace --resume", _trace_argv(p, "--resume", "--max-steps", "31"), 2),
                                  ("check", ["check", str(p)], 1)):
            rc, err, wall = cli(argv, 120)
            lines_ok = len(err) >= 1 if label == "check" else len(err) == 1  # check lists every damaged dataset
            record("damaged file", f"family {how}: {label}", rc == code and lines_ok and sha(p) == before,
                   f"exit {rc}, {len(err)} lines, file {'unchanged' if sha(p) == before else 'MODIFIED'}"
                   + (f": {err[-1][:90]}" if err else ""))
    for how in DAMAGE + ["missing eps"]:
        p = tmp / "ds.h5"
        shutil.copy(sweep, p)
        if how == "missing eps":
            import h5py
            with h5py.File(p, "r+") as f:
                del f[f.attrs["observable"]].attrs["DIMENSION_LIST"]
                del f["eps"]
        else:
            _damage(p, how)
        before = sha(p)
        argv = sweep_argv[:-1] + [str(p), "--resume"]
        for label, a, code in (("sweep --resume", argv, 2), ("check", ["check", str(p)], 1)):
            rc, err, wall = cli(a, 120)
            lines_ok = len(err) >= 1 if label == "check" else len(err) == 1
            record("damaged file", f"sweep {how}: {label}", rc == code and lines_ok and sha(p) == before,
                   f"exit {rc}, {len(err)} lines, file {'unchanged' if sha(p) == before else 'MODIFIED'}"
                   + (f": {err[-1][:90]}" if err else ""))


def concurrency(tmp):
    from nanoptera.families.store import read_branch

    for label, extra in (("a second trace, --name other", ["--name", "other"]), ("trace --resume", ["--resume"]),
                         ("trace --overwrite", ["--overwrite"])):
        path = tmp / f"c{len(RESULTS)}.h5"
        first = subprocess.Popen(PY + _trace_argv(path, "--max-steps", "25"), env=ENV, stdout=subprocess.DEVNULL,
                                 stderr=subprocess.PIPE, text=True)
        _wait_points(path, 3, first)
        rc, err, _ = cli(_trace_argv(path, "--max-steps", "25", *extra), 120)
        _, ferr = first.communicate(timeout=300)
        b = read_branch(path, "nu_c=1")
        ok = rc == 2 and len(err) == 1 and "process" in err[0] and first.returncode == 0 and b.complete \
            and b.n_points == 26
        record("concurrency", f"trace running + {label}", ok,
               f"second: exit {rc}: {err[-1][:80] if err else ''}; first: exit {first.returncode}, "
               f"{b.n_points} of 26 points kept")
    ok_runs = 0
    for trial in range(3):
        out = tmp / f"race{trial}.h5"
        argv = PY + ["sweep", "--eps", "0.1,0.2", "--nu", "0.5,0.6,0.7", "--scheduler", "serial", "--quiet",
                     "--n-beads", "40", "--n-plain", "10", "--out", str(out)]
        ps = [subprocess.Popen(argv, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
              for _ in range(2)]
        codes = [q.wait(timeout=300) for q in ps]
        from nanoptera.sweeps import load
        d = load(out)
        ok_runs += sorted(codes) == [0, 2] and d.done.all() and d.sessions == 1
    record("concurrency", "two sweeps creating the same --store (3 trials)", ok_runs == 3,
           f"{ok_runs} of 3 trials: one exit 0 with the whole grid, one exit 2")


def numerics():
    for name, argv, code in (
            ("simulate --method verlet --dt 50", ["simulate", "--method", "verlet", "--dt", "50"], 1),
            ("simulate --method verlet --dt 1", ["simulate", "--method", "verlet", "--dt", "1"], 1),
            ("simulate --t-end 5 --dt 100 (DOP853, fixed step)", ["simulate", "--t-end", "5", "--dt", "100"], 1),
            ("simulate --t-end 5 --v0 1e200", ["simulate", "--t-end", "5", "--v0", "1e200"], 2),
            ("simulate defaults", ["simulate"], 0)):
        rc, err, wall = cli(argv, 120)
        record("numerical stress", name, rc == code and (code == 0 or len(err) <= 1),
               f"exit {rc} (want {code}), {wall:.1f} s" + (f": {err[-1][:100]}" if err else ""))
    box_artifact()


def box_artifact():
    """``wave --box-phase 1e-9``: the near-resonance warning must be in the result, not only on stderr."""
    import json

    r = subprocess.run(PY + ["wave", "--nu", "0.05", "--c", "1", "--box-phase", "1e-9", "--json"],
                       capture_output=True, text=True, timeout=120, env=ENV)
    out = json.loads(r.stdout.strip().splitlines()[-1])
    warned = any("box artifact" in w for w in out.get("warnings", []))
    code = 0 if out.get("status") == "converged" else 1
    record("numerical stress", "wave --box-phase 1e-9 (warning in the JSON)", warned and r.returncode == code,
           f"exit {r.returncode}, status {out.get('status')}, warnings in the result: {warned}")


def write_table(path: Path) -> None:
    cats = list(dict.fromkeys(c for c, *_ in RESULTS))
    lines = ["| category | probes | clean | not clean |", "|---|---:|---:|---|"]
    for c in cats:
        rows = [r for r in RESULTS if r[0] == c]
        bad = [r[1] for r in rows if not r[2]]
        lines.append(f"| {c} | {len(rows)} | {len(rows) - len(bad)} | {'; '.join(bad) or '-'} |")
    detail = ["| category | probe | clean | outcome |", "|---|---|---|---|"]
    detail += [f"| {c} | {n} | {'yes' if ok else 'no'} | {d.replace('|', '/')} |" for c, n, ok, d in RESULTS]
    table = "\n".join([BEGIN, "", *lines, "", *detail, "", END])
    text = path.read_text() if path.exists() else f"{BEGIN}\n{END}\n"
    head, _, rest = text.partition(BEGIN)
    _, _, tail = rest.partition(END)
    path.write_text(head + table + tail)


BEGIN = "<!-- probe table: written by scripts/fault_probe.py -->"
END = "<!-- end of the probe table -->"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=None, help="markdown file for the tables (default: print only)")
    ap.add_argument("--only", default=None, help="comma-separated categories: cli,api,kill,dask,damage,conc,num")
    args = ap.parse_args(argv)
    only = set((args.only or "cli,api,kill,dask,damage,conc,num").split(","))
    tmp = Path(tempfile.mkdtemp(prefix="nanoptera-probe-"))
    try:
        for key, fn in (("cli", lambda: bad_cli(tmp)), ("api", bad_api), ("kill", lambda: kills(tmp)),
                        ("dask", lambda: dask_faults(tmp)), ("damage", lambda: damaged(tmp)),
                        ("conc", lambda: concurrency(tmp)), ("num", numerics)):
            if key in only:
                fn()
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if args.out:
        write_table(Path(args.out))
    n_bad = sum(not ok for *_, ok, _ in [(r[0], r[1], r[2], r[3]) for r in RESULTS])
    print(f"{len(RESULTS) - n_bad} of {len(RESULTS)} probes clean")
    return 0 if n_bad == 0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
