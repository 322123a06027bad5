"""``continuation`` side by side with AUTO-07p on three of AUTO's demo problems.

* ``ab`` – the A -> B reaction in a stirred tank (2 ODEs; beta = 3, B = 14 and 17),
  steady states in the Damkoehler number D from 0 to 0.5: folds and Hopf points;
* ``exp`` – the Bratu problem ``u'' + lam e^u = 0``, ``u(0) = u(1) = 0``, from ``lam = 0``
  round its fold: AUTO by orthogonal collocation (NTST = 40, NCOL = 4: 322 unknowns),
  ``continuation`` by second differences (``examples.Bratu``, n = 400, banded
  preconditioner), with and without the matrix-free branch-point test;
* ``enz`` – two coupled enzyme cells (rho = 100, kappa = 1, mu = 0), the symmetric branch in
  s0 from 0 to 60: two folds and two pitchforks.

Special points are compared with closed forms (``ab``: folds at ``c u1^2 - c u1 + 1 = 0``,
``c = B / (1 + beta)``, Hopf where trace J = 0 with det J > 0; ``exp``: the continuum fold
``lam* = 3.513830719125...``; ``enz``: on ``s_1 = s_2 = s``, ``s0 = s + rho R(s)``, folds where
``rho R'(s) = -1`` and pitchforks where ``rho R'(s) = -3``). Times per step: AUTO's process
CPU time minus that of the same run with one step (start-up, reading and writing files),
divided by the steps; ``continuation``'s CPU time and wall time per step, one thread; the
fastest of ``--repeat`` interleaved runs. AUTO-07p is found as ``/usr/lib/auto-07p`` (Debian
``auto-07p``) or ``$AUTO_DIR``, with ``gfortran`` and ``make``; without them the AUTO columns
say so and only ``continuation`` runs.

Run ``python benchmarks/bench_auto.py`` (writes ``docs/benchmarks/auto.md``).
"""
from __future__ import annotations

import argparse
import math
import os
import platform
import re
import resource
import shutil
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from scipy.optimize import brentq  # noqa: E402

from continuation import ContinuationOptions, NewtonOptions, continuation  # noqa: E402
from continuation.examples import AB, BRATU_FOLD, Bratu, Enzyme  # noqa: E402

OUT = Path(__file__).resolve().parents[1] / "docs" / "benchmarks" / "auto.md"
DENSE = NewtonOptions(linear_solver="dense")

# -- the three problems for AUTO (written here from the equations above) ----------------------
def fortran(func: str, start: str, bcnd: str = "", local: str = "") -> str:
    """An AUTO user file: FUNC (the right-hand side ``func``), STPNT (``start``), BCND (``bcnd``
    for a boundary-value problem) and the empty ICND, FOPT, PVLS."""
    six = " " * 6

    def sub(head, decl, body):
        lines = [f"SUBROUTINE {head}", "IMPLICIT NONE", *decl, *body.strip().splitlines(), "END"]
        return "".join(f"{six}{ln.strip()}\n" for ln in lines)

    out = sub("FUNC(NDIM,U,ICP,PAR,IJAC,F,DFDU,DFDP)",
              ["INTEGER NDIM, IJAC, ICP(*)",
               "DOUBLE PRECISION U(NDIM), PAR(*), F(NDIM), DFDU(*), DFDP(*)" + local], func)
    out += sub("STPNT(NDIM,U,PAR,T)", ["INTEGER NDIM", "DOUBLE PRECISION U(NDIM), PAR(*), T"],
               start)
    if bcnd:
        out += sub("BCND(NDIM,PAR,ICP,NBC,U0,U1,FB,IJAC,DBC)",
                   ["INTEGER NDIM, ICP(*), NBC, IJAC",
                    "DOUBLE PRECISION PAR(*), U0(NDIM), U1(NDIM), FB(NBC), DBC(*)"], bcnd)
    else:
        out += f"{six}SUBROUTINE BCND\n{six}END\n"
    return out + "".join(f"{six}SUBROUTINE {name}\n{six}END\n" for name in ("ICND", "FOPT", "PVLS"))


F90 = {
    "ab": fortran("""
        X = PAR(1) * (1 - U(1)) * EXP(U(2))
        F(1) = -U(1) + X
        F(2) = -U(2) + PAR(2) * X - PAR(3) * U(2)""", """
        PAR(1) = 0
        PAR(2) = {B}
        PAR(3) = 3
        U(1) = 0
        U(2) = 0""", local=", X"),
    "exp": fortran("""
        F(1) = U(2)
        F(2) = -PAR(1) * EXP(U(1))""", """
        PAR(1) = 0
        U(1) = 0
        U(2) = 0""", bcnd="""
        FB(1) = U0(1)
        FB(2) = U1(1)"""),
    "enz": fortran("""
        R1 = U(1) / (1 + U(1) + PAR(4) * U(1)**2)
        R2 = U(2) / (1 + U(2) + PAR(4) * U(2)**2)
        F(1) = (PAR(1) - U(1)) + (U(2) - U(1)) - PAR(3) * R1
        F(2) = (PAR(1) + PAR(2) - U(2)) + (U(1) - U(2)) - PAR(3) * R2""", """
        PAR(1) = 0
        PAR(2) = 0
        PAR(3) = 100
        PAR(4) = 1
        U(1) = 0
        U(2) = 0""", local=", R1, R2"),
}
CONSTANTS = {
    "ab": "NDIM=2, IPS=1, IRS=0, ILP=1\nICP=[1]\nNTST=50, NCOL=4, IAD=3, ISP=1, ISW=1, IPLT=0,"
          " NBC=0, NINT=0\nNMX={nmx}, NPR=1000, MXBF=10, IID=0, ITMX=8, ITNW=5, NWTN=3, JAC=0\n"
          "EPSL=1e-07, EPSU=1e-07, EPSS=1e-05\nDS=0.01, DSMIN=0.001, DSMAX=0.05, IADS=1\n"
          "RL0=-0.01, RL1=0.5, A0=0, A1=100\nTHL={{}}, THU={{}}\n",
    "exp": "NDIM=2, IPS=4, IRS=0, ILP=1\nICP=[1]\nNTST=40, NCOL=4, IAD=3, ISP=1, ISW=1, IPLT=0,"
           " NBC=2, NINT=0\nNMX={nmx}, NPR=1000, MXBF=10, IID=0, ITMX=8, ITNW=5, NWTN=3, JAC=0\n"
           "EPSL=1e-07, EPSU=1e-07, EPSS=1e-04\nDS=0.1, DSMIN=0.001, DSMAX=0.5, IADS=1\n"
           "RL0=-0.01, RL1=4, A0=0, A1=20\nTHL={{}}, THU={{}}\n",
    "enz": "NDIM=2, IPS=1, IRS=0, ILP=1\nICP=[1]\nNTST=50, NCOL=4, IAD=3, ISP=1, ISW=1, IPLT=0,"
           " NBC=0, NINT=0\nNMX={nmx}, NPR=1000, MXBF=0, IID=0, ITMX=8, ITNW=5, NWTN=3, JAC=0\n"
           "EPSL=1e-07, EPSU=1e-07, EPSS=1e-04\nDS=0.5, DSMIN=0.001, DSMAX=1.0, IADS=1\n"
           "RL0=-0.01, RL1=60, A0=0, A1=100\nTHL={{}}, THU={{}}\n",
}
#: AUTO's point types in fort.7 (algebraic problems: 1, 2, 3; boundary-value problems: 6, 5)
AUTO_TYPES = {1: "bp", 2: "fold", 3: "hopf", 5: "fold", 6: "bp"}


def auto_dir():
    """AUTO-07p's directory, or None (with the reason) when it cannot be run here."""
    d = Path(os.environ.get("AUTO_DIR", "/usr/lib/auto-07p"))
    missing = [w for w in ("gfortran", "make") if shutil.which(w) is None]
    if not (d / "cmds" / "cmds.make").exists():
        return None, f"AUTO-07p not found ({d}; Debian: apt-get install auto-07p)"
    if missing:
        return None, f"AUTO-07p found but {', '.join(missing)} missing"
    return d, ""


class Auto:
    """Build one AUTO problem in a temporary folder, run it, parse fort.7."""

    def __init__(self, adir: Path, name: str, work: Path, **fmt):
        self.adir, self.name, self.work = adir, name, work / (name + "".join(
            f"_{k}{v}" for k, v in fmt.items()))
        self.work.mkdir()
        src = F90[name].replace("{B}", str(fmt.get("B", 0.0)))
        (self.work / f"{name}.f90").write_text(src)
        env = dict(os.environ, AUTO_DIR=str(adir))
        fflags = "-O2 -std=legacy"
        subprocess.run(["gfortran", *fflags.split(), "-c", f"{name}.f90", "-o", f"{name}.o"],
                       cwd=self.work, check=True, env=env)
        libs = sorted(str(p) for p in (adir / "lib").glob("*.o"))
        subprocess.run(["gfortran", "-fopenmp", f"{name}.o", "-o", f"{name}.exe", *libs],
                       cwd=self.work, check=True, env=env)

    def run(self, nmx: int):
        """``(CPU seconds of the process, parsed points)``: one run with NMX = nmx."""
        (self.work / "fort.2").write_text(CONSTANTS[self.name].format(nmx=nmx))
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run([f"./{self.name}.exe"], cwd=self.work, check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
        return cpu, self.parse()

    def parse(self):
        """Rows of fort.7: (point, type, parameter) for every point printed."""
        rows = []
        for line in (self.work / "fort.7").read_text().splitlines():
            f = line.split()
            if len(f) < 5 or f[0] == "0" or not re.fullmatch(r"-?\d+", f[1]):
                continue
            rows.append((abs(int(f[1])), int(f[2]), float(f[4].replace("D", "E"))))
        return rows


def auto_case(adir, name, work, repeat, nmx, **fmt):
    """AUTO's special points and its CPU time per step (the run's minus a one-step run's, the
    fastest of ``repeat``)."""
    a = Auto(adir, name, work, **fmt)
    walls, walls1 = [], []
    rows = []
    for _ in range(repeat):
        w, rows = a.run(nmx)
        w1, _ = a.run(1)
        walls.append(w)
        walls1.append(w1)
    steps = max(r[0] for r in rows) - 1 if rows else 0
    special = [(AUTO_TYPES[t], p) for _, t, p in rows if t in AUTO_TYPES]
    per_step = (min(walls) - min(walls1)) / max(steps - 1, 1)
    return {"steps": steps, "special": special, "ms": 1e3 * per_step,
            "run_ms": 1e3 * min(walls), "startup_ms": 1e3 * min(walls1)}


# -- continuation's runs -----------------------------------------------------------------------
def ours_ab(B):
    return continuation(AB(), [0.0, 0.0], {"D": 0.0, "B": B, "beta": 3.0}, "D",
                        options=ContinuationOptions(ds=0.01, ds_max=0.05, max_steps=400,
                                                    p_min=0.0, p_max=0.5, stability=True,
                                                    save_solutions=False, newton=DENSE))


def ours_exp(bp: bool, n: int = 400):
    return continuation(Bratu(n), np.zeros(n), {"lam": 0.0}, "lam", options=ContinuationOptions(
        ds=0.1, ds_max=0.5, max_steps=60, p_min=0.0, p_max=4.0, bp_method="bordered",
        detect_branch_points=bp, save_solutions=False,
        newton=NewtonOptions(tol=max(1e-10, 2e-14 * n**2), krylov_rtol=1e-8,
                             krylov_maxiter=400, krylov_restart=100, max_iter=12)))


def ours_enz():
    return continuation(Enzyme(), [0.0, 0.0], {"s0": 0.0, "mu": 0.0, "rho": 100.0, "kappa": 1.0},
                        "s0", options=ContinuationOptions(ds=0.5, ds_max=1.0, max_steps=400,
                                                          p_min=0.0, p_max=60.0,
                                                          save_solutions=False, newton=DENSE))


def timed(f, repeat):
    """``(branch, CPU ms per step, wall ms per step)``, the fastest of ``repeat`` runs."""
    cpu, wall, br = [], [], None
    for _ in range(repeat):
        c0, w0 = time.process_time(), time.perf_counter()
        br = f()
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
    steps = max(len(br) - 1, 1)
    return br, 1e3 * min(cpu) / steps, 1e3 * min(wall) / steps


# -- closed forms ------------------------------------------------------------------------------
def truth_ab(B, beta=3.0, d_max=0.5):
    pb, c = AB(), B / (1 + beta)
    folds = [AB.steady_state(x, B, beta)[1] for x in ((1 - math.sqrt(1 - 4 / c)) / 2,
                                                      (1 + math.sqrt(1 - 4 / c)) / 2)] if c > 4 else []

    def jac(x):
        u, D = AB.steady_state(x, B, beta)
        return pb.jacobian(u, {"D": D, "B": B, "beta": beta}), D

    xs = np.linspace(1e-4, 1 - 1e-4, 4001)
    tr = [np.trace(jac(x)[0]) for x in xs]
    hopf = []
    for i in range(len(xs) - 1):
        if np.sign(tr[i]) != np.sign(tr[i + 1]):
            x = brentq(lambda t: np.trace(jac(t)[0]), xs[i], xs[i + 1], xtol=1e-16, rtol=1e-15)
            J, D = jac(x)
            if np.linalg.det(J) > 0 and D < d_max:
                hopf.append(D)
    return {"fold": sorted(folds), "hopf": sorted(hopf)}


def truth_enz(rho=100.0, kappa=1.0):
    R = lambda s: s / (1 + s + kappa * s * s)                          # noqa: E731
    dR = lambda s: (1 - kappa * s * s) / (1 + s + kappa * s * s) ** 2    # noqa: E731
    out = {}
    for kind, level in (("fold", -1.0), ("bp", -3.0)):
        g = lambda s: rho * dR(s) - level                                # noqa: E731
        xs = np.linspace(0.01, 30, 30000)
        v = g(xs)
        out[kind] = sorted(s + rho * R(s) for s in (
            brentq(g, xs[i], xs[i + 1], xtol=1e-15) for i in range(len(xs) - 1)
            if np.sign(v[i]) != np.sign(v[i + 1])))
    return out


def errors(found, truth):
    """Largest relative error of found values (matched in order) against truth, and counts."""
    if len(found) != len(truth):
        return math.nan
    return max((abs(f - t) / abs(t) for f, t in zip(sorted(found), sorted(truth))), default=0.0)


def fmt_vals(vals):
    return ", ".join(f"{v:.10g}" for v in vals) or "–"


def measure(cases, adir, repeat: int) -> list:
    """One row per (demo, kind of special point): the closed form, ours, AUTO-07p's (if
    ``adir``) and their errors; the last row of each demo carries its steps and times."""
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for demo, truth, ours, spec in cases:
            br, cpu, wall = timed(ours, repeat)
            got = {k: [sp.params[br.param] for sp in br.special(k)] for k in ("fold", "bp", "hopf")}
            auto = None
            if adir is not None and spec is not None:
                try:
                    auto = auto_case(adir, spec[0], Path(tmp), repeat, spec[1], **spec[2])
                except (subprocess.CalledProcessError, OSError, ValueError) as e:
                    auto = {"error": f"{type(e).__name__}: {e}"}
            for kind in ("fold", "bp", "hopf"):
                t = truth.get(kind, [])
                ours_v = got[kind]
                if not t and not ours_v and not (auto and "special" in auto and any(
                        k == kind for k, _ in auto["special"])):
                    continue
                a_v = [p for k, p in auto["special"] if k == kind] if auto and "special" in auto else None
                rows.append({"demo": demo, "kind": kind, "truth": t, "ours": ours_v, "auto": a_v,
                             "err_ours": errors(ours_v, t) if t else math.nan,
                             "err_auto": errors(a_v, t) if t and a_v is not None else math.nan})
            rows[-1].update(steps=len(br) - 1, cpu=cpu, wall=wall, n=br.info["n"], auto_run=auto)
            print(demo, f"ours {len(br) - 1} steps {cpu:.3f} ms/step CPU {wall:.3f} wall;",
                  "AUTO", auto if auto is None or "error" in auto else
                  f"{auto['steps']} steps {auto['ms']:.3f} ms/step", flush=True)
    return rows


def report(rows, adir, why, load, repeat: int) -> list:
    """The lines of docs/benchmarks/auto.md."""
    lines = ["# `continuation` and AUTO-07p side by side", "",
             "`python benchmarks/bench_auto.py` — see its docstring for the setups. Relative errors",
             "against the closed forms (`ab`, `enz`) and against the continuum fold λ* (`exp`:",
             "AUTO's collocation converges to it; our second differences carry their O(h²)",
             "discretization error, 1.8 h² ≈ 1.1e-5 at n = 400, which is not a location error).",
             f"Machine: {platform.processor() or platform.machine()}, one thread, shared: load average"
             f" {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} (1/5/15 min) at the start.",
             "AUTO's time per step is the CPU time of its process minus that of a one-step run",
             "(start-up and file output), over the steps; ours is CPU time and wall time per step;",
             f"the fastest of {repeat} interleaved runs each (the machine is shared: wall",
             "times carry the other jobs' load, CPU times much less).", ""]
    if adir is None:
        lines += [f"**AUTO-07p not run: {why}.**", ""]
    lines += ["| demo | kind | closed form | continuation | rel. error | AUTO-07p | rel. error |",
              "|---|---|---|---|---:|---|---:|"]
    for r in rows:
        a = "–" if r["auto"] is None else fmt_vals(r["auto"])
        lines.append(f"| {r['demo']} | {r['kind']} | {fmt_vals(r['truth'])} | {fmt_vals(r['ours'])} | "
                     f"{r['err_ours']:.1e} | {a} | {r['err_auto']:.1e} |")
    lines += ["", "| demo | unknowns (ours) | steps (ours) | ms / step CPU (ours) | ms / step wall (ours) |"
              " unknowns (AUTO) | steps (AUTO) | ms / step CPU (AUTO) | AUTO run / start-up CPU (ms) |",
              "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        if "steps" not in r:
            continue
        a = r["auto_run"]
        if a is None or "error" in a:
            acols = "– | – | – | " + ("–" if a is None else a["error"])
        else:
            unk = {"exp": "322"}.get(r["demo"].split()[0], "2")
            acols = f"{unk} | {a['steps']} | {a['ms']:.3f} | {a['run_ms']:.1f} / {a['startup_ms']:.1f}"
        lines.append(f"| {r['demo']} | {r['n']} | {r['steps']} | {r['cpu']:.3f} | {r['wall']:.3f} | {acols} |")
    lines += ["", "Special points of AUTO are its LP (fold), BP and HB (Hopf) labels in `fort.7`; ours",
              "are `Branch.folds`, `branch_points` and `special('hopf')` (the spectral monitor, dense",
              "eigenvalues). `exp` runs different discretizations (AUTO: collocation, 322 unknowns;",
              "ours: finite differences, 400 unknowns, banded preconditioner, GMRES).", ""]
    return lines


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    adir, why = auto_dir()
    if adir is None:
        print(f"AUTO-07p skipped: {why}")
    load = os.getloadavg()
    cases = []          # (demo, kinds, truth, ours runner, auto spec)
    for B in (14.0, 17.0):
        cases.append((f"ab (B = {B:g})", truth_ab(B), lambda B=B: ours_ab(B), ("ab", 200, {"B": B})))
    cases.append(("exp (Bratu), BP test off", {"fold": [BRATU_FOLD]}, lambda: ours_exp(False),
                  ("exp", 60, {})))
    cases.append(("exp (Bratu), BP test on", {"fold": [BRATU_FOLD]}, lambda: ours_exp(True), None))
    cases.append(("enz (mu = 0)", truth_enz(), ours_enz, ("enz", 120, {})))
    rows = measure(cases, adir, args.repeat)
    lines = report(rows, adir, why, load, args.repeat)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
