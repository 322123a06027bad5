"""Machine settings in one place: FFTW threads, planning rigor, wisdom file.

Every numerical module that plans FFTs reads its settings from :func:`get`.
Defaults can be overridden by environment variables (read once, at first use)
or programmatically with :func:`set`::

    NANOPTERA_FFTW_THREADS   int >= 1              (default 1)
    NANOPTERA_FFTW_PLANNER   FFTW_ESTIMATE | FFTW_MEASURE | FFTW_PATIENT | FFTW_EXHAUSTIVE
                                                   (default FFTW_MEASURE)
    NANOPTERA_FFTW_WISDOM    path of the pickled wisdom file, or "" to disable
                                                   (default ~/.cache/nanoptera/fftw_wisdom.pkl)

Examples
--------
>>> from nanoptera import config
>>> config.get().fftw_threads >= 1
True
"""
from __future__ import annotations

import dataclasses
import os
from pathlib import Path

from ._validation import check_choice, check_int

__all__ = ["MachineSettings", "get", "set", "PLANNER_RIGORS"]

PLANNER_RIGORS = ("FFTW_ESTIMATE", "FFTW_MEASURE", "FFTW_PATIENT", "FFTW_EXHAUSTIVE")


@dataclasses.dataclass(frozen=True)
class MachineSettings:
    """FFT machine settings (frozen, validated).

    Parameters
    ----------
    fftw_threads : int
        Threads used by pyfftw plans (>= 1).
    fftw_planner : str
        FFTW planning rigor, one of :data:`PLANNER_RIGORS`.
    wisdom_path : str
        File where FFTW wisdom is loaded from and saved to; ``""`` disables wisdom.
    """

    fftw_threads: int = 1
    fftw_planner: str = "FFTW_MEASURE"
    wisdom_path: str = str(Path.home() / ".cache" / "nanoptera" / "fftw_wisdom.pkl")

    def __post_init__(self):
        object.__setattr__(self, "fftw_threads", check_int("fftw_threads", self.fftw_threads, 1, 1024))
        check_choice("fftw_planner", self.fftw_planner, PLANNER_RIGORS)
        if not isinstance(self.wisdom_path, str):
            raise ValueError(f"wisdom_path must be a string path (or ''); got {self.wisdom_path!r}")


def _from_environment() -> MachineSettings:
    kw = {}
    if "NANOPTERA_FFTW_THREADS" in os.environ:
        kw["fftw_threads"] = check_int("NANOPTERA_FFTW_THREADS", int(os.environ["NANOPTERA_FFTW_THREADS"]), 1)
    if "NANOPTERA_FFTW_PLANNER" in os.environ:
        kw["fftw_planner"] = os.environ["NANOPTERA_FFTW_PLANNER"]
    if "NANOPTERA_FFTW_WISDOM" in os.environ:
        kw["wisdom_path"] = os.environ["NANOPTERA_FFTW_WISDOM"]
    return MachineSettings(**kw)


_current: MachineSettings | None = None


def get() -> MachineSettings:
    """Return the current settings (environment overrides applied at first call)."""
    global _current
    if _current is None:
        _current = _from_environment()
    return _current


def set(**changes) -> MachineSettings:  # noqa: A001 - deliberate, mirrors get()
    """Replace some settings, e.g. ``config.set(fftw_threads=2)``; returns the new settings.

    Plans built before the change keep their settings; backends created afterwards
    (``nanoptera.waves.fft.get_backend(..., fresh=True)``) use the new ones.
    """
    global _current
    _current = dataclasses.replace(get(), **changes)
    return _current
