"""A sweep file as a tidy :class:`xarray.Dataset`: :func:`open_dataset`.

Layout of the Dataset::

    dims     eps (n_eps), nu (n_nu)  (a stability chart: nu (n_nu), c (n_c))
    coords   eps, nu: the grid (eps~ of eq. (32), the mass ratio nu)
    data     <observable> (eps, nu): e.g. v_last_max or decay_rate, NaN where not done;
             done (bool), status (the point status as a string: "settled", "undefined",
             "not_settled", ..., "not_run"), n_rhs, wall_s, cpu_s, attempts, session,
             computed_at (eps, nu); the observable's other fields (a chart's verdict and
             message as strings, max_multiplier, tail_over_core, ...)
    attrs    format, format_version, observable, observable_description, the run settings
             (n_beads, n_plain, v0, method, rtol, atol, dt, t_max), sessions, nanoptera_version

Every variable carries ``units`` and ``long_name`` (the model is dimensionless: ``"1"``;
``"s"`` for the seconds of ``wall_s``, ``cpu_s`` and ``computed_at``).  Files of format
version 1, whose observable is stored as ``/value``, give the same Dataset.
"""
from __future__ import annotations

import numpy as np

from .status import PointStatus
from .store import FIELDS, VALUE, SweepStore

__all__ = ["open_dataset"]


def open_dataset(path):
    """Read a sweep file (:mod:`nanoptera.sweeps.store`) as a tidy :class:`xarray.Dataset`.

    Parameters
    ----------
    path : str or path-like
        A sweep file written by :func:`~nanoptera.sweeps.run_sweep` or ``nanoptera sweep --store``.

    Returns
    -------
    xarray.Dataset
        The observable as a variable of its own name over ``(eps, nu)``, the per-point
        bookkeeping beside it (``status`` as strings), the run settings as attributes.

    Raises
    ------
    ValueError
        If ``path`` does not exist.
    StoreDamagedError
        If it is no sweep file or a dataset cannot be read.
    ImportError
        If xarray is not installed.

    Examples
    --------
    >>> import os, tempfile
    >>> from nanoptera.sweeps import Grid, RunSettings, SweepStore, open_dataset
    >>> p = os.path.join(tempfile.mkdtemp(), "s.h5")
    >>> SweepStore.create(p, Grid([0.1, 0.2], [0.5]), "v_last_max", RunSettings()).close()
    >>> ds = open_dataset(p)
    >>> ds["v_last_max"].dims, ds["v_last_max"].attrs["units"], str(ds["status"].values[0, 0])
    (('eps', 'nu'), '1', 'not_run')
    """
    try:
        import xarray as xr
    except ImportError as exc:
        raise ImportError("nanoptera.sweeps.open_dataset needs xarray: pip install xarray") from exc
    with SweepStore.open(path) as st:
        d = st.read()
        dims = d.grid.names
        coords = {k: (k, getattr(d.grid, k), st.described(k)) for k in dims}
        data = {}
        for key in FIELDS:
            values, attrs = getattr(d, key), st.described(key)
            if key == "status":
                values = PointStatus.names(values).astype(str)
                attrs = {"long_name": "status of the point's run", "units": "1"}
            data[d.observable if key == VALUE else key] = (dims, values, attrs)
        for key, values in d.fields.items():
            if values.dtype.kind == "S":   # fixed-width UTF-8 text
                values = np.char.decode(values, "utf-8", "replace").astype(str)
            data[key] = (dims, values, st.described(key))
        attrs = dict(d.attrs)
    return xr.Dataset(data, coords=coords, attrs=attrs)
