"""Release stored family points on the lattice (the propagation checks of :func:`nanoptera.waves.verify`)."""
from __future__ import annotations

import math
import time

import numpy as np

from .._validation import check_int, check_real
from .store import read_branch

__all__ = ["verify_family", "stored_wave", "refined_wave", "REFINE_FACTORS"]

#: allowed grid refinement factors of :func:`refined_wave` (spectral interpolation doubles N)
REFINE_FACTORS = (1, 2, 4, 8, 16)
#: Newton tolerance of the refined point (RMS residual of eq. (37), as along the branch)
REFINE_TOL = 1e-11


def stored_wave(stored, index: int):
    """The :class:`nanoptera.waves.Wave` of stored solution ``index`` (a row of
    ``stored.solutions``), rebuilt by one Newton check in its own box (same N, m, phi; for a
    branch with ``box_reference="tail"`` the stored box length L)."""
    from ..waves import solve_wave

    point = int(stored.solutions["point"][index])
    u = np.asarray(stored.solutions["u"][index], dtype=float)
    rec = {k: v[point] for k, v in stored.records.items()}
    params = dict(stored.attrs.get("params", {}))
    params[stored.param] = rec[stored.param]
    grid = stored.attrs.get("grid", {})
    tail = grid.get("box_reference") == "tail"  # U = (R on the half grid, s = L/L0)
    if tail:
        u = u[:-1]
    N = int(grid.get("n_points", 2 * (u.size - 1)))
    if tail:  # its own box is the stored length L (solve_wave's secant on L may fail where the branch did not)
        return point, rec, solve_wave(float(params["nu"]), float(params["c"]), L=float(rec["L"]), n_points=N,
                                      seed=u, homotopy=False, warn=False)
    return point, rec, solve_wave(float(params["nu"]), float(params["c"]), wavelengths=int(rec["wavelengths"]),
                                  box_phase=float(stored.attrs.get("box_phase", 0.5)), n_points=N, seed=u,
                                  homotopy=False, warn=False)


def refined_wave(stored, index: int, refine: int):
    """Stored solution ``index`` re-converged on a grid ``refine`` times finer, in the same box.

    The stored half-grid profile is carried to ``refine * N`` points by spectral interpolation
    (:func:`nanoptera.waves.interp.refine`, zero-padded cosine coefficients, applied
    log2(refine) times) and re-converged by Newton: for a branch with ``box_reference="tail"``
    as a :class:`~nanoptera.families.tailbox.TailBoxProblem` of the same m, phi, hold and fit
    window (the same xi: window index times ``refine``), so that the box again holds m + phi
    *measured* tail wavelengths on the fine grid (the unknown s, hence L, is re-converged
    too); for a k0 box with the same m + phi wavelengths 2 pi/k0. The wave is then rebuilt by
    :func:`nanoptera.waves.solve_wave` in that box (its Newton check and real-space residual).

    Why: the real-space residual of a large tail converges only like dx^1.7 (the kinks of
    R_+^{3/2}), so points whose tail exceeds ~0.08 of the amplitude fail the wave check
    (``rs_tol`` = 1e-4) at the branch's N = 1024 (docs/families.md, "Release").

    Returns
    -------
    point, rec, wave, info
        ``info``: ``refine``, ``n_points`` (the fine N), ``newton_status``, ``n_newton``,
        ``L`` (fine box), ``L_change`` (relative to the stored L), ``amplitude_change`` and
        ``tail_change`` (relative, fine wave against the stored record).
    """
    from continuation import NewtonOptions, newton

    from ..waves import solve_wave
    from ..waves.interp import refine as refine2
    from .tailbox import TailBoxProblem

    refine = int(check_int("refine", refine, 1))
    if refine not in REFINE_FACTORS:
        raise ValueError(f"refine must be one of {REFINE_FACTORS}; got {refine!r}")
    point = int(stored.solutions["point"][index])
    rec = {k: v[point] for k, v in stored.records.items()}
    params = dict(stored.attrs.get("params", {}))
    params[stored.param] = rec[stored.param]
    p = {"nu": float(params["nu"]), "c": float(params["c"])}
    grid = stored.attrs.get("grid", {})
    tail = grid.get("box_reference") == "tail"
    U = np.asarray(stored.solutions["u"][index], dtype=float)
    u = U[:-1] if tail else U
    N = int(grid.get("n_points", 2 * (u.size - 1)))
    m = int(rec["wavelengths"])
    phi = float(stored.attrs.get("box_phase", 0.5))
    backend = grid.get("backend", "pyfftw")
    for _ in range(int(round(math.log2(refine)))):
        u = refine2(u, backend)
    Nf = refine * N
    info = {"refine": refine, "n_points": Nf}
    if tail:
        hold = "tail" if rec.get("tail_hold", 1.0) else "k0"
        prob = TailBoxProblem(Nf, m, window=int(rec["tail_window"]) * refine, box_phase=phi, hold=hold,
                              param=stored.param, backend=backend)
        r = newton(prob, prob.join(u, float(U[-1])), p, NewtonOptions(tol=REFINE_TOL, max_iter=20,
                                                                      krylov_rtol=1e-12, krylov_maxiter=400,
                                                                      krylov_restart=80))
        info.update(newton_status=r.status, n_newton=int(r.n_newton))
        u, s = prob.split(r.u)
        L = prob.L_of(p, s)
        wave = solve_wave(p["nu"], p["c"], L=L, n_points=Nf, seed=u, homotopy=False, warn=False)
    else:
        wave = solve_wave(p["nu"], p["c"], wavelengths=m, box_phase=phi, n_points=Nf, seed=u, homotopy=False,
                          warn=False)
        L = wave.L
        info.update(newton_status=wave.status, n_newton=None)
    info.update(L=L, L_change=L / float(rec["L"]) - 1.0,
                amplitude_change=wave.amplitude / float(rec["amplitude"]) - 1.0,
                tail_change=(wave.tail_amplitude / float(rec["tail_amplitude"]) - 1.0
                             if rec["tail_amplitude"] > 0 else math.nan),
                real_space_residual=float(wave.real_space_residual))
    return point, rec, wave, info


def _picks(b, path, every: int, points) -> list:
    """The rows of the stored solutions to release: ``points`` (checked), else every
    ``every``-th and the last."""
    n_sol = len(b.solutions.get("point", []))
    if n_sol == 0:
        raise ValueError(f"branch {b.name!r} in {path} stores no solutions to release")
    if points is not None:
        return [check_int("points", j, 0, n_sol - 1) for j in points]
    picks = list(range(0, n_sol, every))
    if picks[-1] != n_sol - 1:
        picks.append(n_sol - 1)
    return picks


def _released_row(b, j: int, refine: int, t_end: float) -> dict:
    """The row of :func:`verify_family` for the stored solution ``j``: the point, its wave
    (refined if ``refine > 1``) and the summary of its release, or ``error``."""
    from ..waves import verify

    t1 = time.perf_counter()
    info = None
    try:
        if refine > 1:
            point, rec, wave, info = refined_wave(b, j, refine)
        else:
            point, rec, wave = stored_wave(b, j)
    except ValueError as exc:  # e.g. a box the wave solver rejects
        return {"point": int(b.solutions["point"][j]), "error": str(exc)}
    row = {"point": point, b.param: rec[b.param], "amplitude": rec["amplitude"],
           "tail_amplitude": rec["tail_amplitude"], "wave_status": wave.status,
           "real_space_residual": float(wave.real_space_residual)}
    if info is not None:
        row["refined"] = info
    if not wave.converged:
        row["error"] = (f"{'stored' if info is None else 'refined'} solution did not pass the wave check: "
                        f"{wave.message}")
    else:
        row.update(verify(wave, t_end=t_end).summary())
    row["wall_s"] = time.perf_counter() - t1
    return row


def verify_family(path, *, name: str | None = None, every: int = 10, t_end: float = 100.0,
                  refine: int = 1, points=None, progress=None) -> dict:
    """Release every ``every``-th stored solution of a branch with :func:`nanoptera.waves.verify`.

    Parameters
    ----------
    path : path of a family file
    name : str, optional
        Branch (default: the only one in the file).
    every : int >= 1
        Release every ``every``-th stored solution (and the last).
    t_end : float > 0
        Lattice run length.
    refine : {1, 2, 4, 8, 16}
        With ``refine > 1`` each point is first re-converged on a grid ``refine`` times finer
        in the same box (:func:`refined_wave`: for a tail box the same m + phi measured
        wavelengths, L re-converged) and the refined wave is released; its row gains
        ``refined`` (the grid, Newton, L/amplitude/tail changes, real-space residual).
    points : sequence of int, optional
        Release these rows of the stored solutions instead of every ``every``-th.
    progress : callable, optional
        ``progress(done, total)`` before the first point and after each (e.g. a progress bar).

    Returns
    -------
    dict
        ``param``, ``name``, ``points`` (one dict per released point: point index, parameters,
        amplitude, tail amplitude and the release summary, or ``error``), ``all_passed``,
        ``refine``, ``wall_s``.
    """
    t0 = time.perf_counter()
    every = check_int("every", every, 1)
    t_end = check_real("t_end", t_end, 0.0, math.inf, lo_open=True, hi_open=True)
    refine = check_int("refine", refine, 1)
    if refine not in REFINE_FACTORS:
        raise ValueError(f"refine must be one of {REFINE_FACTORS}; got {refine!r}")
    b = read_branch(path, name)
    picks = _picks(b, path, every, points)
    if progress is not None and not callable(progress):
        raise ValueError(f"progress must be a callable or None; got {progress!r}")
    rows = []
    for j in picks:
        if progress is not None:
            progress(len(rows), len(picks))
        rows.append(_released_row(b, j, refine, t_end))
    if progress is not None:
        progress(len(rows), len(picks))
    return {"param": b.param, "name": b.name, "points": rows, "refine": refine,
            "all_passed": all(r.get("release_passed", False) for r in rows),
            "wall_s": time.perf_counter() - t0}
