"""Parameter grids of a sweep: two named axes, each with its physical range.

A sweep evaluates its observable at every point of a rectangular grid
``outer[i] x inner[j]`` (``inner`` varies fastest when points are flattened). Each
axis is an :class:`Axis`: a name (the HDF5 dimension and the command-line option),
a description and the range its values must lie in. The impact problem sweeps the
``(eps, nu)`` plane (:data:`IMPACT_AXES`: the coupling ``eps`` is the ``eps~`` of
eq. (32) when the impulse is ``V0 = 1``, ``nu`` the mass ratio of eq. (2)); the
stability chart of traveling waves sweeps ``(nu, c)`` (:data:`WAVE_AXES`).

Ranges are written ``start:stop:count`` (inclusive, ``count`` evenly spaced
points), a single value, or a comma-separated list of values.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from nanoptera._validation import check_int, check_real

__all__ = ["Axis", "IMPACT_AXES", "WAVE_AXES", "AXES", "PHYSICAL_RANGES", "Grid", "parse_range"]


@dataclass(frozen=True)
class Axis:
    """One swept parameter: its name, what it is, and the range its values must lie in.

    Parameters
    ----------
    name : str
        A Python identifier: the HDF5 dimension, the attribute of :class:`Grid` and the
        command-line option ``--name``.
    long_name : str
        What the parameter is (the ``long_name`` of its HDF5 dimension scale).
    lo, hi : float
        The physical range.
    lo_open, hi_open : bool
        Whether the bounds themselves are excluded.

    Examples
    --------
    >>> Axis("c", "wave speed c").check("--c", 1.2)
    1.2
    """

    name: str
    long_name: str
    lo: float = 0.0
    hi: float = math.inf
    lo_open: bool = True
    hi_open: bool = True

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ValueError(f"axis name must be a Python identifier; got {self.name!r}")

    def check(self, option: str, value) -> float:
        """``value`` as a float, or a ``ValueError`` naming ``option`` and the range."""
        return check_real(option, value, self.lo, self.hi, lo_open=self.lo_open, hi_open=self.hi_open)


#: the impact problem's plane: eps~ of eq. (32) and the mass ratio (both > 0)
IMPACT_AXES = (Axis("eps", "coupling eps~ (eq. 32)"), Axis("nu", "mass ratio nu (eq. 2)"))
#: the traveling waves' plane: the mass ratio (>= 0: nu = 0 is the plain Hertz chain) and the speed,
#: within the wave solver's ranges (nu <= 100, c <= 10)
WAVE_AXES = (Axis("nu", "mass ratio nu (eq. 2)", 0.0, 100.0, lo_open=False, hi_open=False),
             Axis("c", "wave speed c (eqs. 35-36)", 0.0, 10.0, hi_open=False))
#: the impact axes by name (the default of :func:`parse_range`)
AXES = {a.name: a for a in IMPACT_AXES}
#: physical range of each impact parameter: (lo, hi, lo_open, hi_open)
PHYSICAL_RANGES = {a.name: (a.lo, a.hi, a.lo_open, a.hi_open) for a in IMPACT_AXES}

#: most points on one axis (a guard against typing 1e6 by mistake)
MAX_AXIS_POINTS = 100_000
#: most points of a grid (the per-point arrays of a sweep stay below ~1 GB)
MAX_POINTS = 10_000_000


def parse_range(text: str, *, option: str = "--eps", name: str | None = None,
                axis: Axis | None = None) -> np.ndarray:
    """Parse ``start:stop:count`` (inclusive), ``v`` or ``v1,v2,...`` into values.

    Parameters
    ----------
    text : str
        The range as typed on the command line.
    option : str
        The option name quoted in error messages (e.g. ``"--eps"``).
    name : {"eps", "nu"}, optional
        The impact parameter, for the range check; default ``option`` without dashes.
    axis : Axis, optional
        The axis whose range is checked (instead of ``name``).

    Returns
    -------
    numpy.ndarray
        Strictly increasing float64 values (``numpy.linspace`` for a range).

    Raises
    ------
    ValueError
        Malformed text, ``count < 1``, ``stop < start``, decreasing lists, or a value
        outside the physical range; the message names ``option``.

    Examples
    --------
    >>> parse_range("0.1:0.3:3").tolist()
    [0.1, 0.2, 0.3]
    >>> parse_range("0.05,0.9", option="--nu").tolist()
    [0.05, 0.9]
    """
    if axis is None:
        name = name or option.lstrip("-")
        if name not in AXES:
            raise ValueError(f"unknown sweep parameter {name!r}; expected one of {sorted(AXES)}")
        axis = AXES[name]
    if not isinstance(text, str) or not text.strip():
        raise ValueError(f"{option} must be start:stop:count, a value or a list v1,v2,...; got {text!r}")
    text = text.strip()
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise ValueError(f"{option} must be start:stop:count (three fields); got {text!r}")
        try:
            start, stop = float(parts[0]), float(parts[1])
            count_f = float(parts[2])
        except ValueError:
            raise ValueError(f"{option} must be start:stop:count with numbers; got {text!r}") from None
        if not count_f.is_integer():
            raise ValueError(f"{option}: count must be an integer >= 1; got {parts[2]!r}")
        count = check_int(f"{option} count", int(count_f), 1, MAX_AXIS_POINTS)
        start = check_real(f"{option} start", start)
        stop = check_real(f"{option} stop", stop)
        if count == 1 and stop != start:
            raise ValueError(f"{option}: a range of one point needs start == stop; got {text!r}")
        if count > 1 and not stop > start:
            raise ValueError(f"{option}: stop must be greater than start; got {text!r}")
        start = axis.check(f"{option} start", start)
        stop = axis.check(f"{option} stop", stop)
        return np.array([start]) if count == 1 else np.linspace(start, stop, count)
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise ValueError(f"{option} must be start:stop:count, a value or a list v1,v2,...; got {text!r}") from None
    return _check_axis(option, axis, values)


def _check_axis(option: str, axis: Axis, values) -> np.ndarray:
    a = np.asarray(values, dtype=float).ravel()
    if a.size == 0:
        raise ValueError(f"{option} must hold at least one point; got none")
    if a.size > MAX_AXIS_POINTS:
        raise ValueError(f"{option} must hold at most {MAX_AXIS_POINTS} points; got {a.size}")
    for v in a:
        axis.check(option, v)
    if a.size > 1 and not np.all(np.diff(a) > 0):
        raise ValueError(f"{option} values must be strictly increasing; got {a.tolist()}")
    return a


@dataclass(frozen=True)
class Grid:
    """A rectangular grid ``outer x inner`` of two named parameters (validated, immutable).

    Parameters
    ----------
    outer, inner : array_like
        Strictly increasing values inside each axis's range.
    axes : (Axis, Axis)
        What the two parameters are (default :data:`IMPACT_AXES`: eps~ of eq. 32 and the
        mass ratio nu). Each axis's values are also the grid's attribute of that name
        (``grid.eps``, ``grid.nu``; ``grid.nu``, ``grid.c`` for :data:`WAVE_AXES`).

    Notes
    -----
    Points are numbered in C order: ``k = i * len(inner) + j`` for ``(outer[i], inner[j])``,
    i.e. the inner axis varies fastest.

    Examples
    --------
    >>> g = Grid([0.1, 0.2], [0.5, 0.6, 0.7])
    >>> g.shape, g.size, g.point(4), g.names
    ((2, 3), 6, (0.2, 0.6), ('eps', 'nu'))
    >>> Grid([0.0, 0.1], [1.0], axes=WAVE_AXES).c.tolist()
    [1.0]
    """

    outer: np.ndarray = field(repr=False)
    inner: np.ndarray = field(repr=False)
    axes: tuple = IMPACT_AXES

    def __post_init__(self):
        axes = tuple(self.axes)
        if len(axes) != 2 or not all(isinstance(a, Axis) for a in axes) or axes[0].name == axes[1].name:
            raise ValueError(f"axes must be two Axis objects of different names; got {self.axes!r}")
        outer = _check_axis(axes[0].name, axes[0], self.outer)
        inner = _check_axis(axes[1].name, axes[1], self.inner)
        if outer.size * inner.size > MAX_POINTS:
            raise ValueError(f"--{axes[0].name} x --{axes[1].name} must hold at most {MAX_POINTS} points; got "
                             f"{outer.size} x {inner.size} = {outer.size * inner.size}")
        outer.setflags(write=False)
        inner.setflags(write=False)
        object.__setattr__(self, "outer", outer)
        object.__setattr__(self, "inner", inner)
        object.__setattr__(self, "axes", axes)

    def __getattr__(self, name: str):
        # only reached for names that are not fields: the axes by their names
        if not name.startswith("_") and "axes" in self.__dict__:
            for axis, values in zip(self.__dict__["axes"], (self.__dict__["outer"], self.__dict__["inner"])):
                if axis.name == name:
                    return values
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    @classmethod
    def impact(cls, eps, nu) -> "Grid":
        """The impact problem's grid ``eps x nu`` (:data:`IMPACT_AXES`)."""
        return cls(eps, nu, axes=IMPACT_AXES)

    @classmethod
    def waves(cls, nu, c) -> "Grid":
        """The traveling waves' grid ``nu x c`` (:data:`WAVE_AXES`: nu >= 0, c > 0)."""
        return cls(nu, c, axes=WAVE_AXES)

    @classmethod
    def from_ranges(cls, outer: str, inner: str, axes: tuple = IMPACT_AXES) -> "Grid":
        """Build from the command-line texts of the two axes (``--eps`` and ``--nu`` by default)."""
        a, b = axes
        return cls(parse_range(outer, option=f"--{a.name}", axis=a),
                   parse_range(inner, option=f"--{b.name}", axis=b), axes=axes)

    @property
    def names(self) -> tuple[str, str]:
        """The names of the two axes, outer first."""
        return (self.axes[0].name, self.axes[1].name)

    @property
    def shape(self) -> tuple[int, int]:
        return (self.outer.size, self.inner.size)

    @property
    def size(self) -> int:
        return self.outer.size * self.inner.size

    def point(self, k: int) -> tuple[float, float]:
        """``(outer, inner)`` values of flat point index ``k`` (inner fastest)."""
        i, j = divmod(int(k), self.inner.size)
        return float(self.outer[i]), float(self.inner[j])

    def points(self, indices=None) -> np.ndarray:
        """``(k, 2)`` array of ``(outer, inner)`` values for flat indices (default: all)."""
        idx = np.arange(self.size) if indices is None else np.asarray(indices, dtype=np.int64)
        i, j = np.divmod(idx, self.inner.size)
        return np.column_stack([self.outer[i], self.inner[j]])

    def same_as(self, other: "Grid") -> bool:
        """Whether ``other`` has the same axis names and the same values."""
        return (self.names == other.names and self.shape == other.shape
                and np.array_equal(self.outer, other.outer) and np.array_equal(self.inner, other.inner))

    def __repr__(self) -> str:
        def ax(a):
            return f"{a[0]:g}" if a.size == 1 else f"{a[0]:g}..{a[-1]:g} ({a.size})"
        return f"Grid({self.names[0]}={ax(self.outer)}, {self.names[1]}={ax(self.inner)})"
