"""Input checks shared by every public entry point.

Each check raises ``ValueError`` with a message that names the parameter and
the allowed range, e.g. ``nu must be in (0, inf); got -1``.
"""
from __future__ import annotations

import contextlib
import contextvars
import functools
import math
import os
import warnings
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["check_finite", "check_real", "check_int", "check_array", "check_tolerance", "check_choice",
           "check_out_path", "check_out_dir", "check_budget", "allow_large", "machine_memory",
           "MEMORY_FRACTION", "MAX_SECONDS", "WARN_SECONDS", "LargeRequestWarning"]

#: how to ask for an existing output file to be replaced (said when one is refused)
OVERWRITE_HINT = "pass --overwrite (overwrite=True) to replace it"


def _fmt_interval(lo: float, hi: float, lo_open: bool, hi_open: bool) -> str:
    left = "(" if lo_open or math.isinf(lo) else "["
    right = ")" if hi_open or math.isinf(hi) else "]"
    return f"{left}{lo:g}, {hi:g}{right}"


def _shown(value: Any) -> str:
    """``value`` as an error message quotes it: numpy scalars as the plain number they hold."""
    if isinstance(value, np.generic):
        value = value.item()
    return repr(value)


def check_finite(name: str, value: Any) -> float:
    """Return ``value`` as a float, raising if it is not a finite real number."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a finite real number; got {_shown(value)}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be a finite real number; got {_shown(value)}")
    return x


def check_real(name: str, value: Any, lo: float = -math.inf, hi: float = math.inf,
               *, lo_open: bool = False, hi_open: bool = False) -> float:
    """Return ``value`` as a finite float inside the stated interval.

    Examples
    --------
    >>> check_real("nu", 0.1, 0.0, math.inf, lo_open=True)
    0.1
    """
    interval = _fmt_interval(lo, hi, lo_open, hi_open)
    try:
        x = float(value)
    except (TypeError, ValueError):
        x = math.nan
    if not math.isfinite(x):   # the wording of continuation's checks, with the allowed range
        raise ValueError(f"{name} must be a finite real number in {interval}; got {_shown(value)}")
    bad_lo = x <= lo if lo_open else x < lo
    bad_hi = x >= hi if hi_open else x > hi
    if bad_lo or bad_hi:
        raise ValueError(f"{name} must be in {interval}; got {_shown(value)}")
    return x


def check_int(name: str, value: Any, lo: int | None = None, hi: int | None = None) -> int:
    """Return ``value`` as an int inside ``[lo, hi]`` (either bound may be None)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        if isinstance(value, (float, np.floating)) and float(value).is_integer():
            value = int(value)
        else:
            raise ValueError(f"{name} must be an integer; got {_shown(value)}")
    v = int(value)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        lo_s = "-inf" if lo is None else str(lo)
        hi_s = "inf" if hi is None else str(hi)
        left = "(" if lo is None else "["
        right = ")" if hi is None else "]"
        raise ValueError(f"{name} must be an integer in {left}{lo_s}, {hi_s}{right}; got {_shown(value)}")
    return v


def check_array(name: str, value: Any, *, shape: tuple | None = None, dtype=float) -> np.ndarray:
    """Return a contiguous copy of ``value`` with finite entries (and the given shape)."""
    a = np.ascontiguousarray(value, dtype=dtype)
    if shape is not None and a.shape != tuple(shape):
        raise ValueError(f"{name} must have shape {tuple(shape)}; got {a.shape}")
    if a.dtype.kind in "fc" and not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must contain only finite values (found NaN or inf)")
    return a


def check_tolerance(name: str, value: Any) -> float:
    """Relative/absolute tolerances live in the open interval (0, 1)."""
    return check_real(name, value, 0.0, 1.0, lo_open=True, hi_open=True)


def check_choice(name: str, value: Any, choices) -> Any:
    """Return ``value`` if it is one of ``choices`` (listed in their order; a set sorted)."""
    if value not in choices:
        listed = list(choices) if isinstance(choices, (list, tuple)) else sorted(map(str, choices))
        raise ValueError(f"{name} must be one of {listed}; got {_shown(value)}")
    return value


def check_out_path(name: str, path: Any, *, exist_ok: bool = False, hint: str = OVERWRITE_HINT,
                   suffix: str | None = None) -> Path:
    """Return ``path`` as a file that may be written, checked before any computation.

    The one output-path check of the package: the file must not be a directory, must
    end in ``suffix`` (if given, case-insensitive), and must not exist unless
    ``exist_ok`` (the caller then appends to it, or replaces it because the user asked);
    missing parent directories are created.

    Parameters
    ----------
    name : str
        The parameter, first word of every message (the command line turns it into its
        option, e.g. ``--out``).
    path : str or path-like
    exist_ok : bool
        Accept an existing file (default False: an existing output is never truncated).
    hint : str
        How to ask for an existing file to be used, appended to that message
        (default :data:`OVERWRITE_HINT`; a resumable store says ``--resume``).
    suffix : str, optional
        Required extension, e.g. ``".png"``.

    Raises
    ------
    ValueError
        Naming ``name``: wrong suffix, a directory, an existing file without
        ``exist_ok``, or a directory that cannot be created or written.

    Examples
    --------
    >>> import tempfile, os
    >>> d = tempfile.mkdtemp()
    >>> check_out_path("out", os.path.join(d, "new", "f.png"), suffix=".png").parent.is_dir()
    True
    """
    if not isinstance(path, (str, os.PathLike)) or not os.fspath(path):
        raise ValueError(f"{name} must be a file path; got {path!r}")
    p = Path(path)
    if p.is_dir():
        raise ValueError(f"{name} must be a file path, not a directory; got {str(path)!r}")
    if suffix is not None and p.suffix.lower() != suffix.lower():
        raise ValueError(f"{name} must name a {suffix} file; got {str(path)!r}")
    if p.exists() and not exist_ok:
        raise ValueError(f"{name} {str(path)!r} already exists; {hint}")
    _make_dir(name, path, p.parent)
    return p


def check_out_dir(name: str, path: Any) -> Path:
    """Return ``path`` as a directory to write files into, created (with its parents) if missing.

    Raises
    ------
    ValueError
        Naming ``name``, if the directory cannot be created (a file in the way, no
        permission) or written.
    """
    if not isinstance(path, (str, os.PathLike)) or not os.fspath(path):
        raise ValueError(f"{name} must be a directory path; got {path!r}")
    p = Path(path)
    _make_dir(name, path, p)
    return p


def _make_dir(name: str, path: Any, directory: Path) -> None:
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise ValueError(f"{name} {str(path)!r}: cannot create directory {str(directory)!r} "
                         f"(a file is in the way)") from None
    except OSError as exc:
        raise ValueError(f"{name} {str(path)!r}: cannot create directory {str(directory)!r} "
                         f"({exc.strerror or exc})") from None
    if not os.access(directory, os.W_OK | os.X_OK):
        raise ValueError(f"{name} {str(path)!r}: directory {str(directory)!r} is not writable")


# --------------------------------------------------------------------------- size budgets
#: a request may use at most this fraction of the machine's physical memory
MEMORY_FRACTION = 0.5
#: a request estimated to run longer than this (seconds) is refused
MAX_SECONDS = 3600.0
#: a request estimated to run longer than this (seconds) is warned about
WARN_SECONDS = 60.0

_LARGE = contextvars.ContextVar("nanoptera_allow_large", default=False)


class LargeRequestWarning(UserWarning):
    """A request that will take long (its estimated time is in the message)."""


@functools.lru_cache(maxsize=1)
def machine_memory() -> int:
    """Physical memory of this machine in bytes (the cgroup limit if that is smaller; read once)."""
    total = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    for limit in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            text = Path(limit).read_text().strip()
        except OSError:
            continue
        if text.isdigit():
            total = min(total, int(text))
    return int(total)


@contextlib.contextmanager
def allow_large(allowed: bool = True):
    """Within this context, :func:`check_budget` lets requests beyond the budgets run.

    Examples
    --------
    >>> with allow_large():
    ...     check_budget("n_points", 10**12, nbytes=8e12)
    """
    token = _LARGE.set(bool(allowed))
    try:
        yield
    finally:
        _LARGE.reset(token)


def _fmt_bytes(n: float) -> str:
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n / 1e3:.3g} kB"


def _fmt_seconds(t: float) -> str:
    if t >= 86400:
        return f"{t / 86400:.3g} days"
    if t >= 3600:
        return f"{t / 3600:.3g} h"
    if t >= 60:
        return f"{t / 60:.3g} min"
    return f"{t:.3g} s"


def check_budget(name: str, value: Any, *, nbytes: float = 0.0, seconds: float = 0.0, what: str = "") -> None:
    """Refuse, before anything is allocated, a request beyond this machine's budgets.

    ``nbytes`` and ``seconds`` are the caller's estimates for ``name = value``. More memory
    than :data:`MEMORY_FRACTION` of :func:`machine_memory`, or more time than
    :data:`MAX_SECONDS`, raises; more than :data:`WARN_SECONDS` warns
    (:class:`LargeRequestWarning`). Inside :func:`allow_large` (the command line's
    ``--allow-large``) nothing is refused.

    Raises
    ------
    ValueError
        Naming ``name``, the estimate and the budget.
    """
    budget = MEMORY_FRACTION * machine_memory()
    label = f"{name} = {value:g}" if isinstance(value, (int, float)) else f"{name} = {value!r}"
    label += f" ({what})" if what else ""
    large = _LARGE.get()
    if nbytes > budget and not large:
        raise ValueError(f"{label} needs about {_fmt_bytes(nbytes)} of memory, more than this machine can give "
                         f"({_fmt_bytes(budget)}: {MEMORY_FRACTION:g} of {_fmt_bytes(machine_memory())}); "
                         f"pass --allow-large (allow_large()) to try anyway")
    if seconds > MAX_SECONDS and not large:
        raise ValueError(f"{label} would take about {_fmt_seconds(seconds)} (the budget is "
                         f"{_fmt_seconds(MAX_SECONDS)}); pass --allow-large (allow_large()) to run it anyway")
    if seconds > WARN_SECONDS:
        warnings.warn(f"{label} will take at least about {_fmt_seconds(seconds)} (estimated from its size)",
                      LargeRequestWarning, stacklevel=3)
