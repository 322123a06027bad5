"""Parameter sweeps on Dask, stored in HDF5: the impact problem (Sec. IV, Fig. 5) and the
stability chart of traveling waves.

A sweep evaluates one named observable (:data:`OBSERVABLES`: ``v_last_max``,
``region2_length``, ``decay_rate`` over a :class:`Grid` of ``(eps, nu)``;
``growth_rate`` over ``(nu, c)``), runs chunks of points on Dask (embedded
LocalCluster, a remote scheduler, or a passed ``Client``) and stores each finished
chunk in a resumable HDF5 file.

Examples
--------
>>> from nanoptera.sweeps import Grid, parse_range
>>> Grid(parse_range("0.01:1:100"), parse_range("0.01:1:100", option="--nu")).shape
(100, 100)
"""
from .attenuation import AttenuationMap, attenuation_map, find_minima
from .dataset import open_dataset
from .engine import SweepResult, compute_chunk, connect, default_chunk_size, run_sweep
from .chart import StabilityChart, antiresonance_c, stability_chart
from .grid import IMPACT_AXES, WAVE_AXES, Axis, Grid, parse_range
from .observables import (OBSERVABLES, Field, Observable, PointResult, RunSettings, get_observable,
                          register_observable)
from .status import PointStatus, SweepStatus
from .store import SweepData, SweepStore, load
from .wave_stability import WAVE_STABILITY, ChartSettings

__all__ = [
    "Grid", "parse_range", "RunSettings", "PointResult", "Observable", "OBSERVABLES",
    "register_observable", "get_observable", "SweepResult", "run_sweep", "compute_chunk",
    "connect", "default_chunk_size", "SweepStore", "SweepData", "load", "open_dataset",
    "attenuation_map", "AttenuationMap", "find_minima", "PointStatus", "SweepStatus",
    "Axis", "IMPACT_AXES", "WAVE_AXES", "Field", "ChartSettings", "WAVE_STABILITY",
    "StabilityChart", "stability_chart", "antiresonance_c",
]

