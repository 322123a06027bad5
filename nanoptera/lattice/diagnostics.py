"""Diagnostics of the impact experiments (Sec. IV, Figs. 3-5, 16a/b) from recorded runs.

All functions work on the records of :func:`nanoptera.lattice.simulate` (or on plain
arrays), never on full time histories unless a time series is the input.

Definitions
-----------
primary pulse
    per contact, the first maximum of the strain Delta_j above the peak threshold
    (``PrimaryPeaks``; default 1e-6 of the impact strain scale V0^(4/5)).
secondary hump
    per contact, the largest of the later recorded maxima (columns 1.. of
    ``peak_amplitudes``; ``PrimaryPeaks(max_peaks=K)`` keeps the first K maxima).
Region 2 end (Fig. 4)
    the first contact ``j >= n_plain`` (0-based; contact ``n_plain`` joins the first two
    beads with a resonator in the paper's setup) at which the secondary hump exceeds the
    primary one.
V_N (Sec. IV D)
    the maximal velocity of the last bead (``LastBeadMaxVelocity``).
"""
from __future__ import annotations

import math

import numpy as np

from .._validation import check_array, check_int, check_real

__all__ = ["primary_pulse", "secondary_hump", "region2_end", "v_last_max",
           "pulse_speed_amplitude", "tail_frequency", "hertz_ratio"]


def _records(obj):
    return obj.records if hasattr(obj, "records") else obj


def primary_pulse(result) -> tuple[np.ndarray, np.ndarray]:
    """Per-contact primary amplitude A_j and arrival (first-peak) time (Fig. 3).

    Parameters
    ----------
    result : SimulationResult or dict
        A run (or its ``records``) that recorded ``PrimaryPeaks``.

    Returns
    -------
    amplitude, time : ndarray, shape (n_contacts,)
        First strain maximum of each contact and its time; NaN where the pulse never
        produced a peak above the threshold.

    Examples
    --------
    >>> from nanoptera.lattice import Chain, PrimaryPeaks, simulate
    >>> a, t = primary_pulse(simulate(Chain(n_beads=20, n_plain=20), 30.0, record=[PrimaryPeaks()]))
    >>> bool(0.7 < a[10] < 0.8 and t[10] > 0)
    True
    """
    r = _records(result)
    return np.asarray(r["primary_amplitude"]), np.asarray(r["primary_time"])


def secondary_hump(result) -> tuple[np.ndarray, np.ndarray]:
    """Per contact, amplitude and time of the largest maximum after the first (Fig. 4).

    Parameters
    ----------
    result : SimulationResult or dict
        A run that recorded ``PrimaryPeaks(max_peaks=K)`` with K >= 2.

    Returns
    -------
    amplitude, time : ndarray, shape (n_contacts,)
        NaN where no later maximum was recorded (or K = 1).
    """
    r = _records(result)
    amp = np.asarray(r["peak_amplitudes"], dtype=float)
    tim = np.asarray(r["peak_times"], dtype=float)
    nc = amp.shape[0]
    if amp.shape[1] < 2:
        return np.full(nc, np.nan), np.full(nc, np.nan)
    later = np.where(np.isfinite(amp[:, 1:]), amp[:, 1:], -np.inf)
    k = np.argmax(later, axis=1)
    a = later[np.arange(nc), k]
    t = tim[np.arange(nc), 1 + k]
    bad = ~np.isfinite(a)
    a[bad] = np.nan
    t[bad] = np.nan
    return a, t


def region2_end(result, n_plain: int) -> int:
    """Contact index (0-based) where Region 2 ends: the first contact ``j >= n_plain`` whose
    secondary hump exceeds its primary peak (Fig. 4); -1 if that never happens.

    Contact ``n_plain`` joins beads ``n_plain`` and ``n_plain + 1`` (0-based), the first
    two beads that both carry a resonator in the paper's setup.

    Parameters
    ----------
    result : SimulationResult or dict
        A run that recorded ``PrimaryPeaks(max_peaks=K)``, K >= 2.
    n_plain : int
        Number of leading beads without a resonator (>= 0).

    Returns
    -------
    int
        For the paper's case (eps~ = 0.05, nu = 0.128, K = 40): 56.
    """
    n_plain = check_int("n_plain", n_plain, 0, None)
    a1, _ = primary_pulse(result)
    a2, _ = secondary_hump(result)
    for j in range(n_plain, a1.size):
        if np.isfinite(a2[j]) and (not np.isfinite(a1[j]) or a2[j] > a1[j]):
            return j
    return -1


def v_last_max(result) -> float:
    """V_N: the largest velocity of the last bead over the run (Sec. IV D).

    Parameters
    ----------
    result : SimulationResult or dict
        A run that recorded ``LastBeadMaxVelocity``.

    Returns
    -------
    float
    """
    return float(_records(result)["v_last_max"])


def pulse_speed_amplitude(times, amplitudes, contacts=None) -> tuple[float, float]:
    """Speed (contacts per unit time) and mean amplitude of a propagating pulse.

    The speed is ``1/slope`` of the least-squares line of arrival time against contact
    index over ``contacts`` (default: all with a finite arrival time).

    Parameters
    ----------
    times, amplitudes : array_like, shape (n_contacts,)
        Arrival (first-peak) times and amplitudes, e.g. from :func:`primary_pulse`.
    contacts : array_like of int, optional
        Contacts to fit (at least 2, with finite times and amplitudes).

    Returns
    -------
    speed, amplitude : float

    Examples
    --------
    >>> c, a = pulse_speed_amplitude([0.0, 2.0, 4.0], [1.0, 1.0, 1.0])
    >>> round(c, 12), a
    (0.5, 1.0)
    """
    t = np.asarray(times, dtype=float)
    a = np.asarray(amplitudes, dtype=float)
    c = np.flatnonzero(np.isfinite(t)) if contacts is None else np.asarray(contacts, dtype=int)
    if c.size < 2:
        raise ValueError("contacts must select at least 2 contacts with a finite arrival time")
    if not (np.all(np.isfinite(t[c])) and np.all(np.isfinite(a[c]))):
        raise ValueError("contacts must select contacts with finite arrival times and amplitudes")
    slope = np.polyfit(c.astype(float), t[c], 1)[0]
    return float(1.0 / slope), float(np.mean(a[c]))


def hertz_ratio(times, amplitudes, contacts) -> float:
    """Amplitude / speed^4 of a solitary pulse (constant for the Hertz chain, c ~ A^(1/4)).

    Parameters are those of :func:`pulse_speed_amplitude`; returns a float.
    """
    c, a = pulse_speed_amplitude(times, amplitudes, contacts)
    return a / c ** 4


def tail_frequency(t, signal, t_start: float | None = None, t_stop: float | None = None) -> float:
    """Dominant angular frequency of an oscillation (e.g. the tail behind the pulse, Fig. 16).

    The signal on ``[t_start, t_stop]`` (uniformly sampled) is detrended; the peak of its
    Hann-windowed periodogram gives a first estimate, refined by a least-squares fit of
    ``a cos(w t) + b sin(w t) + c + d t`` (variable projection, golden-section in w).
    Compare with ``Chain.omega_tail = sqrt(eps (1 + 1/nu))``.

    Parameters
    ----------
    t, signal : array_like
        Uniformly spaced sample times and the sampled signal (e.g. ``velocity_t`` and a
        column of ``velocity`` from ``BeadVelocities``).
    t_start, t_stop : float, optional
        Window to analyse (default: all samples; at least 16 samples inside).

    Returns
    -------
    float
        Angular frequency.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(0, 100, 0.1)
    >>> round(tail_frequency(t, np.sin(0.7 * t + 0.3)), 8)
    0.7
    """
    t = check_array("t", t)
    y = check_array("signal", signal, shape=t.shape)
    lo = t[0] if t_start is None else check_real("t_start", t_start)
    hi = t[-1] if t_stop is None else check_real("t_stop", t_stop)
    m = (t >= lo) & (t <= hi)
    t, y = t[m], y[m]
    if t.size < 16:
        raise ValueError("signal must have at least 16 samples in [t_start, t_stop]")
    dt = np.diff(t)
    if np.max(np.abs(dt - dt[0])) > 1e-9 * max(1.0, abs(dt[0])):
        raise ValueError("t must be uniformly spaced")
    tc = t - t.mean()
    y = y - np.polyval(np.polyfit(tc, y, 1), tc)
    n = 8 * t.size
    spec = np.abs(np.fft.rfft(y * np.hanning(t.size), n))
    w = 2 * np.pi * np.fft.rfftfreq(n, dt[0])
    k = int(np.argmax(spec[1:])) + 1
    w0 = w[k]
    dw = w[1] - w[0]

    def resid(om):
        A = np.column_stack([np.cos(om * tc), np.sin(om * tc), np.ones_like(tc), tc])
        coef, *_ = np.linalg.lstsq(A, y, rcond=None)
        r = y - A @ coef
        return float(r @ r)

    a, b = max(w0 - 2 * dw, 1e-12), w0 + 2 * dw
    g = (math.sqrt(5) - 1) / 2
    c1, c2 = b - g * (b - a), a + g * (b - a)
    f1, f2 = resid(c1), resid(c2)
    for _ in range(200):
        if b - a < 1e-13 * w0:
            break
        if f1 < f2:
            b, c2, f2 = c2, c1, f1
            c1 = b - g * (b - a)
            f1 = resid(c1)
        else:
            a, c1, f1 = c1, c2, f2
            c2 = a + g * (b - a)
            f2 = resid(c2)
    return float(0.5 * (a + b))
