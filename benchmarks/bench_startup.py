"""Start-up of the command line and the first compile of the lattice kernels -> docs/benchmarks/startup.md.

Sections (all by default; pick with --sections):

* cli:      wall time of ``nanoptera --help`` and ``nanoptera wave --nu 0.05 --c 1 --json`` in a
            fresh interpreter, warm (byte code, FFTW wisdom and numba cache in place: each command
            run once before timing), medians of ``--repeat`` interleaved runs, against the same
            commands on a ``--baseline`` source tree (e.g. an older checkout) where given; and
            what the wave command imports.
* compile:  the first ``nanoptera simulate --json`` with an empty numba cache (``NUMBA_CACHE_DIR``
            a fresh temporary folder, as in a fresh clone): its wall time, the time numba spent
            compiling (numba's compile events, the outermost ones summed) and the second run.

Every row states the machine's load average. Usage::

    python benchmarks/bench_startup.py [--sections cli compile] [--baseline DIR] [--repeat 7]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _report import write_sections

ROOT = Path(__file__).resolve().parents[1]
CLI = ("import sys; from nanoptera.cli import main; sys.exit(main(sys.argv[1:]))")
COMMANDS = {"nanoptera --help": ["--help"], "nanoptera wave --nu 0.05 --c 1 --json": ["wave", "--nu", "0.05", "--c",
                                                                                      "1", "--json"]}
IMPORTED = ("import json, sys\nfrom nanoptera.cli import main\nimport contextlib, io\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n    main(['wave', '--nu', '0.05', '--c', '1', '--json'])\n"
            "print(json.dumps(sorted({m.split('.')[0] for m in sys.modules})))")
COMPILE = """
import json, time
t0 = time.perf_counter()
from numba.core import event
spans = []
class Compiles(event.Listener):
    depth = 0
    def on_start(self, e):
        Compiles.depth += 1
        if Compiles.depth == 1:
            self.t = (time.perf_counter(), time.process_time())
    def on_end(self, e):
        Compiles.depth -= 1
        if Compiles.depth == 0:
            spans.append((time.perf_counter() - self.t[0], time.process_time() - self.t[1]))
event.register("numba:compile", Compiles())
import contextlib, io
from nanoptera.cli import main
with contextlib.redirect_stdout(io.StringIO()):
    main(["simulate", "--json"])
print(json.dumps({"wall": time.perf_counter() - t0, "compile": sum(s[0] for s in spans),
                  "compile_cpu": sum(s[1] for s in spans), "n": len(spans)}))
"""


HEAVY = ("dask", "distributed", "h5py", "matplotlib", "numba", "scipy", "pyfftw")


def _load() -> str:
    return ", ".join(f"{x:.2f}" for x in os.getloadavg())


def _env(src: Path | None, **extra) -> dict:
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", NUMBA_NUM_THREADS="1", **extra)
    if src is not None:
        env["PYTHONPATH"] = str(src)
    return env


def _run(code: str, args=(), env=None) -> tuple[float, str]:
    t0 = time.perf_counter()
    # not run from the checkout: python -c puts the working folder first on sys.path
    p = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, env=env, timeout=900,
                       cwd=tempfile.gettempdir())
    dt = time.perf_counter() - t0
    if p.returncode not in (0, 2):   # --help exits with 0, a bare call with 2
        raise RuntimeError(p.stderr[-2000:])
    return dt, p.stdout


def bench_cli(lines, repeat: int, baseline: Path | None, label: str):
    trees = {"this tree": None} | ({label: baseline} if baseline else {})
    lines += ["## Command line start (warm)", "",
              f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}. Fresh interpreter per run, one thread "
              f"each, interleaved, medians of {repeat}; each command "
              "run once before timing (byte code, FFTW wisdom, caches in place). Load average "
              f"{_load()} at the start.", "",
              "| command | " + " | ".join(trees) + " | load after |", "|---|" + "---|" * len(trees) + "---|"]
    for name, args in COMMANDS.items():
        for src in trees.values():
            _run(CLI, args, _env(src))
        times = {t: [] for t in trees}
        for _ in range(repeat):
            for t, src in trees.items():
                times[t].append(_run(CLI, args, _env(src))[0])
        lines.append(f"| `{name}` | " + " | ".join(f"{statistics.median(v):.2f} s" for v in times.values())
                     + f" | {_load()} |")
        print(lines[-1], flush=True)
    mods = json.loads(_run(IMPORTED, env=_env(None))[1].strip().splitlines()[-1])
    if baseline:
        base_mods = json.loads(_run(IMPORTED, env=_env(baseline))[1].strip().splitlines()[-1])
    heavy = [m for m in HEAVY if m in mods]
    lines += ["", f"Top-level packages the wave command imports, of {', '.join(HEAVY)}: "
              f"{', '.join(heavy) or 'none'}"
              + (f" ({label}: {', '.join(m for m in HEAVY if m in base_mods) or 'none'})" if baseline else "")
              + ".", ""]


def bench_compile(lines, repeat: int, baseline: Path | None, label: str):
    trees = {"this tree": None} | ({label: baseline} if baseline else {})
    lines += ["## First compile of `nanoptera simulate --json`", "",
              f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}. Empty numba cache (`NUMBA_CACHE_DIR` a new "
              "temporary folder: a fresh clone), one thread, the trees alternated. `compile`: time inside numba's "
              "outermost compile events; `compile CPU`: the process's CPU time inside them (what the compile "
              "costs, less sensitive than wall time to other jobs on a shared machine); `second run`: the same "
              "command again with that cache (loads the compiled kernels).", "",
              "| tree | wall | compile | compile CPU | outermost compiles | second run wall | load before | load after |",
              "|---|---|---|---|---|---|---|---|"]
    for _ in range(repeat):
        for name, src in trees.items():
            with tempfile.TemporaryDirectory() as cache:
                before = _load()
                first = json.loads(_run(COMPILE, env=_env(src, NUMBA_CACHE_DIR=cache))[1].strip().splitlines()[-1])
                second = json.loads(_run(COMPILE, env=_env(src, NUMBA_CACHE_DIR=cache))[1].strip().splitlines()[-1])
            lines.append(f"| {name} | {first['wall']:.1f} s | {first['compile']:.1f} s | "
                         f"{first['compile_cpu']:.1f} s | {first['n']} | "
                         f"{second['wall']:.1f} s | {before} | {_load()} |")
            print(lines[-1], flush=True)
    lines.append("")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sections", nargs="*", default=["cli", "compile"])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--compile-repeat", type=int, default=2)
    ap.add_argument("--baseline", type=Path, default=None, help="another source tree to time the same commands on")
    ap.add_argument("--baseline-label", default="baseline", help="the column name of --baseline")
    ap.add_argument("--out", default=str(ROOT / "docs" / "benchmarks" / "startup.md"))
    args = ap.parse_args(argv)
    lines = ["# Start-up benchmarks", "",
             f"Generated by `python benchmarks/bench_startup.py` on {platform.processor() or platform.machine()}, "
             f"Python {sys.version.split()[0]}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; "
             f"{os.cpu_count()} cores shared with other jobs (load averages in the rows).", ""]
    if "cli" in args.sections:
        bench_cli(lines, args.repeat, args.baseline, args.baseline_label)
    if "compile" in args.sections:
        bench_compile(lines, args.compile_repeat, args.baseline, args.baseline_label)
    write_sections(Path(args.out), lines)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
