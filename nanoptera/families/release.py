"""Release stored family points on the lattice (the propagation checks of the waves issue)."""
from __future__ import annotations

import math
import time

import numpy as np

from .._validation import check_int, check_real
from .store import read_branch

__all__ = ["verify_family", "stored_wave"]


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


def verify_family(path, *, name: str | None = None, every: int = 10, t_end: float = 100.0) -> dict:
    """Release every ``every``-th stored solution of a branch with :func:`nanoptera.waves.verify`.

    Returns
    -------
    dict
        ``param``, ``name``, ``points`` (one dict per released point: point index, parameters,
        amplitude, tail amplitude and the release summary, or ``error``), ``all_passed``,
        ``wall_s``.
    """
    from ..waves import verify

    t0 = time.perf_counter()
    every = check_int("every", every, 1)
    t_end = check_real("t_end", t_end, 0.0, math.inf, lo_open=True, hi_open=True)
    b = read_branch(path, name)
    n_sol = len(b.solutions.get("point", []))
    if n_sol == 0:
        raise ValueError(f"branch {b.name!r} in {path} stores no solutions to release")
    picks = list(range(0, n_sol, every))
    if picks[-1] != n_sol - 1:
        picks.append(n_sol - 1)
    rows = []
    for j in picks:
        try:
            point, rec, wave = stored_wave(b, j)
        except ValueError as exc:  # e.g. a box the wave solver rejects
            rows.append({"point": int(b.solutions["point"][j]), "error": str(exc)})
            continue
        row = {"point": point, b.param: rec[b.param], "amplitude": rec["amplitude"],
               "tail_amplitude": rec["tail_amplitude"], "wave_status": wave.status}
        if not wave.converged:
            row["error"] = f"stored solution did not pass the wave check: {wave.message}"
        else:
            row.update(verify(wave, t_end=t_end).summary())
        rows.append(row)
    return {"param": b.param, "name": b.name, "points": rows,
            "all_passed": all(r.get("release_passed", False) for r in rows),
            "wall_s": time.perf_counter() - t0}
