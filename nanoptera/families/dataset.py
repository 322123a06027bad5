"""One stored branch as a tidy :class:`xarray.Dataset`.

Layout of the Dataset that :func:`open_dataset` returns::

    dims     point (n), solution (m), unknown (n_u), node (n_prof), special (k)
    coords   point (point), <param> (point): the continuation parameter (nu or c),
             point_of_solution (solution), xi (solution, node),
             special_kind, special_name, special_point (special)
    data     every record column (point); u (solution, unknown); R, S (solution, node);
             special_<column> (special), special_u, special_tangent_u (special, unknown)
    attrs    the fixed parameters (e.g. c = 1.0), status, message, complete, and the
             branch's metadata (grid, lattice, tolerances, options as JSON text)

Every variable carries ``units`` and ``long_name``.  The model is dimensionless (kappa = 1,
unit masses, unit contact stiffness: eqs. (33)-(36) of the paper), so lengths, strains and
speeds have units ``"1"``; box lengths are counted in lattice sites.
"""
from __future__ import annotations

import json
from typing import Any

import numpy as np

from .store import list_branches, read_branch
from .store.meta import (COLUMN_META, described, describe, profile_note, profile_stride,
                         unknowns_text)

__all__ = ["open_dataset", "COLUMN_META"]


def _global_attrs(b) -> dict[str, Any]:
    out: dict[str, Any] = {"title": f"nanopteron family branch {b.name!r}", "branch": b.name,
                           "continuation_parameter": b.param, "status": str(b.status.value),
                           "message": str(b.message), "complete": int(b.complete)}
    for key, value in (b.attrs.get("fixed") or {}).items():
        out[key] = float(value)
    for key, value in b.attrs.items():
        if key in ("fixed", "complete"):
            continue
        if isinstance(value, (dict, list, tuple)) or value is None:
            value = json.dumps(value)
        elif isinstance(value, (bool, np.bool_)):
            value = int(value)
        out.setdefault(key, value)
    return out


def _solution_vars(b, grid: dict) -> tuple[dict, dict]:
    sol = b.solutions
    if not sol or "point" not in sol:
        return {}, {}
    coords = {"point_of_solution": ("solution", np.asarray(sol["point"]), describe("point_of_solution"))}
    data = {}
    n_prof = next((v.shape[1] for k, v in sol.items() if k in ("xi", "R", "S")), None)
    stride = profile_stride(grid, n_prof) if n_prof else None
    if stride:
        coords["node"] = ("node", stride * np.arange(n_prof), describe("node"))
    for key, value in sol.items():
        if key == "point":
            continue
        if key == "xi":
            coords["xi"] = (("solution", "node"), value, describe("xi"))
            continue
        dim = "unknown" if key in ("u", "tangent_u") else "node"
        attrs = describe(key)
        if key == "u":
            attrs["layout"] = unknowns_text(grid, value.shape[1])
            note = profile_note(value.shape[1], n_prof, stride)
            if note:
                attrs["note"] = note
        data[key] = (("solution", dim), value, attrs)
    return coords, data


def _special_vars(b) -> tuple[dict, dict]:
    sp = b.special
    if not sp or "kind" not in sp:
        return {}, {}
    coords = {"special_kind": ("special", np.asarray(sp["kind"], dtype=str), describe("kind")),
              "special_name": ("special", np.asarray(sp["name"], dtype=str), describe("name")),
              "special_point": ("special", np.asarray(sp["point"]), describe("special_point"))}
    data = {}
    for key, value in sp.items():
        if key in ("kind", "name", "point"):
            continue
        if key == "data":
            data["special_data"] = ("special", np.asarray(value, dtype=str), describe("data"))
            continue
        dims = ("special", "unknown") if np.ndim(value) == 2 else ("special",)
        meta = describe(key)
        data[f"special_{key}"] = (dims, value, described(f"{meta['long_name']} at the located special point",
                                                         meta["units"]))
    return coords, data


def open_dataset(path, name: str | None = None):
    """Read one stored branch of a family file as a tidy :class:`xarray.Dataset`.

    Parameters
    ----------
    path : str or path-like
        A family file (HDF5, schema ``nanoptera.families/2`` or the first, ``/1``).
    name : str, optional
        The branch (a group under ``/branches``); default the only (or the first, in sorted
        order, of several) stored branch.

    Returns
    -------
    xarray.Dataset
        Dimension ``point`` with the continuation parameter (``nu`` or ``c``, eqs. (35)-(36))
        as a coordinate and every record column as a variable; stored solutions along
        ``solution`` (``point_of_solution`` maps each to its point; ``xi`` is the grid of each
        profile); special points along ``special``.  Fixed parameters, ``status``,
        ``message`` and ``complete`` are attributes.  Values are the committed ones that
        :func:`nanoptera.families.read_branch` returns, unchanged.

    Raises
    ------
    ValueError
        If ``path`` is no family file or ``name`` is not a branch in it (the message lists them).
    ImportError
        If xarray is not installed.

    Examples
    --------
    Three steps of the c = 1 branch on a small grid (N = 384, tail box: u holds R at the
    N/2 + 1 half-grid nodes and the box scale):

    >>> from nanoptera.families import BoxOptions, default_options, open_dataset, trace
    >>> res = trace("nu", 0.02, 0.3, c=1.0, box=BoxOptions(n_points=384, L_target=30.0),
    ...             options=default_options(max_steps=3), out="nu.h5")
    >>> ds = open_dataset("nu.h5")
    >>> dict(ds.sizes)
    {'point': 4, 'solution': 4, 'node': 193, 'unknown': 194, 'special': 1}
    >>> ds["amplitude"].attrs["long_name"], ds["nu"].dims, ds.attrs["c"], ds.attrs["status"]
    ('strain amplitude R_max', ('point',), 1.0, 'steps_done')
    """
    try:
        import xarray as xr
    except ImportError as exc:
        raise ImportError("nanoptera.families.open_dataset needs xarray: pip install xarray") from exc
    if name is None:
        names = list_branches(path)
        name = names[0] if names else None
    b = read_branch(path, name)
    n = b.n_points
    grid = b.attrs.get("grid") or {}
    coords: dict[str, Any] = {"point": ("point", np.arange(n), describe("point"))}
    data: dict[str, Any] = {}
    for key, value in b.records.items():
        target = coords if key == b.param else data
        target[key] = ("point", np.asarray(value), describe(key))
    for part in (_solution_vars(b, grid), _special_vars(b)):
        coords.update(part[0])
        data.update(part[1])
    return xr.Dataset(data, coords=coords, attrs=_global_attrs(b))
