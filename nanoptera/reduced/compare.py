"""Every reduction against the lattice: the impact experiment of eq. (30).

:func:`compare_to_lattice` runs the full mass-in-mass chain (``n_plain`` plain
beads, then resonators, unit impulse on bead 1: the rescaled model of eq. 32, so
``eps`` is eps~), extracts the primary peak strain at every contact of the
resonator region, finds where Region 2 ends (the first contact where a later hump
of the strain history overtakes the primary one) and starts each reduction from
the measured amplitude at the interface contact (between the last plain bead and
the first resonator bead). Contact ``j`` is counted from that interface (``j = 0``);
contact ``j = 1`` (lattice index ``n_plain``) is the first between two resonator beads.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._validation import check_int, check_real, check_tolerance
from .ansatz import get_profile
from .energy import energy_map
from .longwave import closed_form, long_wave
from .maps import MapResult, foundation_map, homogenized_map, nonlinear_map
from .status import ReducedStatus

__all__ = ["REDUCTIONS", "DEFAULT_REDUCTIONS", "predict", "Comparison", "compare_to_lattice"]

#: reduction name -> what it is (the names of :func:`predict` and :func:`compare_to_lattice`)
REDUCTIONS = {
    "eq18_cos4": "nonlinear map eq. (18), cos^4 ansatz with our B, alpha",
    "eq18_exact": "nonlinear map eq. (18) with the exact solitary profile (exact-profile map)",
    "eq18_paper": "nonlinear map eq. (18) with the paper's printed constants",
    "eq100": "homogenized map eq. (19), cos^4 (boundary-value solve)",
    "eq103": "long-wave ODE eq. (22), cos^4",
    "eq21": "nu = O(1) map eq. (25) (elastic foundation), cos^4",
    "eq22": "long-wave closed form eq. (26), cos^4",
    "energy": "energy-flux map (ours, not in the paper), exact profile",
}
DEFAULT_REDUCTIONS = tuple(REDUCTIONS)


def _check_reductions(reductions) -> tuple:
    names = (reductions,) if isinstance(reductions, str) else tuple(reductions)
    for name in names:
        if name not in REDUCTIONS:
            raise ValueError(f"reductions must be a subset of {sorted(REDUCTIONS)}; got {name!r}")
    return names


def predict(peak0: float, eps: float, nu: float, n_contacts: int,
            reductions=DEFAULT_REDUCTIONS) -> dict[str, MapResult]:
    """Run the chosen reductions from the interface peak strain ``peak0``.

    Parameters
    ----------
    peak0 : float
        Peak strain at the interface contact (``> 0``); each reduction starts from
        ``A0 = peak0 / B`` with the ``B`` of its own ansatz (eq. 10).
    eps, nu : float
        eps~ (``>= 0``) and the mass ratio (``> 0``).
    n_contacts : int
        Resonator contacts to predict (``>= 0``).
    reductions : sequence of str
        Names from :data:`REDUCTIONS` (default: all).

    Returns
    -------
    dict
        name -> :class:`~nanoptera.reduced.maps.MapResult` (predicted peak strains ``.peak``).

    Examples
    --------
    >>> r = predict(0.7423, 0.05, 0.05, 2, reductions=("eq18_paper",))
    >>> [round(float(x), 3) for x in r["eq18_paper"].peak]
    [0.742, 0.727, 0.712]
    """
    peak0 = check_real("peak0", peak0, 0.0, math.inf, lo_open=True)
    out = {}
    for name in _check_reductions(reductions):
        ansatz = name.split("_")[1] if name.startswith("eq18_") else ("exact" if name == "energy" else "cos4")
        A0 = peak0 / get_profile(ansatz).B
        if name.startswith("eq18_"):
            out[name] = nonlinear_map(A0, eps, nu, n_contacts, ansatz=ansatz)
        elif name == "eq100":
            out[name] = homogenized_map(A0, eps, nu, n_contacts)
        elif name == "eq103":
            out[name] = long_wave(A0, eps, nu, n_contacts)
        elif name == "eq21":
            out[name] = foundation_map(A0, eps, n_contacts, nu=nu)
        elif name == "eq22":
            out[name] = closed_form(A0, eps, n_contacts, nu=nu)
        elif name == "energy":
            out[name] = energy_map(A0, eps, nu, n_contacts, ansatz=ansatz)
    return out


@dataclass(frozen=True, eq=False)
class Comparison:
    """Lattice against the reductions for one parameter set.

    Attributes
    ----------
    contacts : ndarray
        ``0..n`` (0 = interface contact, lattice index ``n_plain - 1``).
    lattice_peak, lattice_time : ndarray
        Measured primary peak strain and its time at each contact.
    region2_length : int
        Contacts ``1..region2_length`` form Region 2 (single dominant hump).
    region2_ended : bool
        Whether the secondary hump overtook inside the recorded contacts.
    predictions : dict
        reduction name -> :class:`MapResult` (peak strains ``.peak``).
    errors : dict
        reduction name -> relative error ``pred/lattice - 1`` per contact.
    summary : dict
        reduction name -> ``{"max": .., "mean": .., "n": ..}`` of ``|error|`` over Region 2.
    """

    eps: float
    nu: float
    contacts: np.ndarray
    lattice_peak: np.ndarray
    lattice_time: np.ndarray
    region2_length: int
    region2_ended: bool
    predictions: dict
    errors: dict
    summary: dict
    lattice_wall_s: float
    status: ReducedStatus
    message: str
    simulation: object = field(repr=False, default=None)

    def as_dict(self) -> dict:
        return {
            "eps": self.eps, "nu": self.nu, "contacts": self.contacts,
            "lattice_peak": self.lattice_peak, "region2_length": self.region2_length,
            "region2_ended": self.region2_ended, "lattice_wall_s": self.lattice_wall_s,
            "status": self.status, "message": self.message,
            "predictions": {k: v.as_dict() for k, v in self.predictions.items()},
            "errors": self.errors, "summary": self.summary,
        }


def compare_to_lattice(eps: float, nu: float, *, n_beads: int = 125, n_plain: int = 40,
                       n_contacts: int | None = None, reductions=DEFAULT_REDUCTIONS,
                       t_end: float | None = None, rtol: float = 1e-10, atol: float = 1e-12,
                       max_peaks: int = 6, strain_every: float | None = None,
                       inner: bool = False) -> Comparison:
    """Run the impact experiment of eq. (30) and measure every reduction against it.

    Parameters
    ----------
    eps, nu : float
        eps~ (``>= 0``; rescaled coupling, unit impulse) and mass ratio (``> 0``).
    n_beads, n_plain : int
        Chain length and number of plain beads before the interface (paper: 125, 40).
    n_contacts : int, optional
        Resonator contacts to compare; default all but the last 3 (free-end effects).
    reductions : sequence of str
        Names from :data:`REDUCTIONS`.
    t_end : float, optional
        Simulation time; default ``1.6 n_beads + 20`` (the pulse slows as it decays).
    rtol, atol : float
        Lattice DOP853 tolerances, in ``(0, 1)``.
    max_peaks : int
        Strain maxima kept per contact (``2..64``); the Region-2 end is the first contact
        where a later one exceeds the primary peak (``nanoptera.lattice.diagnostics.region2_end``).
    strain_every : float, optional
        Also record the strain histories (and with ``inner`` the attachment strains)
        at the compared contacts every ``strain_every`` (for the figures).
    inner : bool
        Record the attachment strains d_j (eq. 5) too (needs ``strain_every``).

    Returns
    -------
    Comparison
        ``status = "lattice_failed"`` with a message if the lattice run failed or gave no
        interface peak; the predictions' own failures are in their ``status``.

    Examples
    --------
    >>> c = compare_to_lattice(0.01, 0.05, n_beads=60, n_plain=20)   # doctest: +SKIP
    >>> c.summary["eq18_cos4"]["max"] < 0.05                           # doctest: +SKIP
    True
    """
    from ..lattice.diagnostics import region2_end

    eps = check_real("eps", eps, 0.0, math.inf)
    nu = check_real("nu", nu, 0.0, math.inf, lo_open=True)
    reductions = _check_reductions(reductions)
    rtol, atol = check_tolerance("rtol", rtol), check_tolerance("atol", atol)
    max_peaks = check_int("max_peaks", max_peaks, 2, 64)   # >= 2: Region 2 ends on a later hump
    if strain_every is not None:
        strain_every = check_real("strain_every", strain_every, 0.0, math.inf, lo_open=True)
    elif inner:
        raise ValueError("inner=True needs strain_every (the attachment strains are sampled with the strains)")
    n_beads = check_int("n_beads", n_beads, 8)
    n_plain = check_int("n_plain", n_plain, 2, n_beads - 5)
    max_contacts = n_beads - n_plain - 1
    n = max_contacts - 3 if n_contacts is None else check_int("n_contacts", n_contacts, 1, max_contacts)
    t_end = 1.6 * n_beads + 20.0 if t_end is None else check_real("t_end", t_end, 0.0, math.inf, lo_open=True)
    contacts = np.arange(n_plain - 1, n_plain + n)
    sim = _impact_run(eps, nu, n_beads, n_plain, contacts, t_end, rtol, atol, max_peaks,
                      strain_every, inner)
    peaks = np.asarray(sim.records["peak_amplitudes"])[contacts]
    times = np.asarray(sim.records["peak_times"])[contacts, 0]
    lat = peaks[:, 0]
    # Region 2 end: first contact where the secondary hump exceeds the primary (lattice diagnostics)
    j_end = region2_end(sim, n_plain)
    ended = 0 <= j_end <= contacts[-1]
    L = int(j_end - n_plain) if ended else n
    status, msg = ((ReducedStatus.OK, "ok") if sim.success
                   else (ReducedStatus.LATTICE_FAILED, f"lattice run failed: {sim.message}"))
    if not np.isfinite(lat[0]):
        return Comparison(eps, nu, np.arange(n + 1), lat, times, 0, False, {}, {}, {},
                          sim.wall_s, ReducedStatus.LATTICE_FAILED,
                          "no primary peak at the interface contact", sim)
    preds = predict(float(lat[0]), eps, nu, n, reductions)
    errors, summary = _errors(preds, lat, L)
    if not ended:
        msg += f"; Region 2 did not end within {n} contacts"
    return Comparison(eps, nu, np.arange(n + 1), lat, times, L, ended, preds, errors, summary,
                      sim.wall_s, status, msg, sim)


def _impact_run(eps, nu, n_beads, n_plain, contacts, t_end, rtol, atol, max_peaks, strain_every,
                inner):
    """The lattice run of the impact experiment, recording the primary peaks (and the strains
    at ``contacts`` every ``strain_every``)."""
    from ..lattice import Chain, PrimaryPeaks, StrainSamples, simulate

    record = [PrimaryPeaks(max_peaks=max_peaks)]
    if strain_every is not None:
        record.append(StrainSamples(tuple(int(c) for c in contacts), strain_every, inner=inner))
    chain = Chain(n_beads=n_beads, n_plain=n_plain, eps=eps, nu=nu)
    return simulate(chain, t_end, record=tuple(record), rtol=rtol, atol=atol)


def _errors(preds: dict, lat: np.ndarray, L: int):
    """``(errors, summary)`` of :class:`Comparison`: each prediction's relative error per
    contact (0 at the interface, where the maps start from the lattice), and its ``|error|``
    over Region 2 (contacts ``1..L``)."""
    errors, summary = {}, {}
    for name, res in preds.items():
        err = res.peak / lat - 1.0
        err[0] = 0.0
        errors[name] = err
        e2 = np.abs(err[1:L + 1])
        summary[name] = {"max": float(np.max(e2)) if e2.size else math.nan,
                         "mean": float(np.mean(e2)) if e2.size else math.nan, "n": int(e2.size),
                         "flags": list(res.flags)}
    return errors, summary
