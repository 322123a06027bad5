"""The ``"tolerance"`` record of each command's JSON: the tolerances used and the errors they
buy (the policy: docs/tolerances.md).

Every record is a flat dict: the tolerances by the names of the options or keywords that set
them, and the errors they buy as keys ending in ``_error`` (relative, None where not bounded).
"""
from __future__ import annotations

import math

__all__ = ["trace_tolerance", "antiresonance_tolerance", "release_tolerance", "stability_tolerance",
           "map_tolerance", "chart_tolerance", "wave_help", "stability_help", "trace_help", "STABILITY_HELP", "RELEASE_HELP", "RELEASE_RUN"]


def _newton_errors(residuals) -> dict:
    """The Newton errors bought by the largest residual reached over a set of waves."""
    from nanoptera.waves.accuracy import AMPLITUDE_PER_RESIDUAL, TAIL_PER_RESIDUAL

    finite = [float(r) for r in residuals if math.isfinite(float(r))]
    worst = max(finite) if finite else None
    return {"max_residual": worst,
            "newton_amplitude_error": None if worst is None else AMPLITUDE_PER_RESIDUAL * worst,
            "newton_tail_error": None if worst is None else TAIL_PER_RESIDUAL * worst}


def trace_tolerance(options, records) -> dict:
    """A branch: the corrector's Newton tolerance, the event location tolerance, and the errors
    the largest residual reached along the branch buys (amplitude, tail; relative to the amplitude)."""
    out = {"newton_tol": options.newton.tol, "locate_tol": options.locate_tol,
           "locate_arclength_error": options.locate_tol}
    out.update(_newton_errors(records.get("residual", ())))
    return out


def antiresonance_tolerance(result, options=None) -> dict:
    """The search's branch (``options``: those passed to the search; None: the families'
    defaults, which it uses): its corrector and location tolerances and the errors they buy."""
    from nanoptera.families.trace import default_options

    out = trace_tolerance(options or default_options(), result.trace.branch.records)
    out["tolerance_reached"] = bool(result.tolerance_reached)
    return out


def release_tolerance() -> dict:
    """The lattice run of a release (:func:`nanoptera.waves.verify`'s defaults) and its checks."""
    import inspect

    from nanoptera.lattice.accuracy import tolerance_record
    from nanoptera.waves import verify
    from nanoptera.waves.release import ReleaseTolerances

    sig = inspect.signature(verify).parameters
    checks = ReleaseTolerances()
    out = tolerance_record(sig["rtol"].default, sig["atol"].default, bound=True)
    out.update({"speed_tol": checks.speed, "amplitude_tol": checks.amplitude, "profile_tol": checks.profile})
    return out


def stability_tolerance(summaries, options, c: float) -> dict:
    """A Floquet spectrum: the growth that counts (``growth_tol``), the integration, and the
    error of this run measured on its translation mode (a multiplier exactly 1):
    ``multiplier_error = ||M y' - y'|| / ||y'||`` (largest over ``summaries``, the spectra's
    summaries) and the growth error it buys, ``c * multiplier_error`` per time unit."""
    fl = options.floquet
    errs = [s["checks"]["translation"] for s in summaries
            if isinstance(s, dict) and isinstance(s.get("checks"), dict) and "translation" in s["checks"]]
    err = max(errs) if errs else None
    return {"growth_tol": options.growth_tol, "method": fl.method, "steps_per_period": fl.steps_per_period,
            "min_steps": fl.min_steps, "arnoldi_tol": fl.arnoldi_tol, "neutral_radius": fl.neutral_radius,
            "multiplier_error": err, "growth_error": None if err is None else c * err}


def chart_tolerance(settings, multiplier_errors=()) -> dict:
    """A stability chart (:class:`~nanoptera.sweeps.ChartSettings`): the growth that counts, the
    integrator, and the largest translation-mode error over its points where they were kept."""
    import numpy as np

    errs = np.asarray(multiplier_errors, dtype=float).ravel()
    errs = errs[np.isfinite(errs)]
    err = float(errs.max()) if errs.size else None
    return {"growth_tol": settings.growth_tol, "method": settings.method, "dx": settings.dx,
            "multiplier_error": err, "growth_error": None}


def map_tolerance(compare: bool, rtol: float, atol: float) -> dict:
    """The reduced models are iterated exactly (no tolerance); ``--compare`` adds the lattice run's."""
    from nanoptera.lattice.accuracy import tolerance_record

    out = tolerance_record(rtol, atol) if compare else tolerance_record(None, None)
    out["reductions"] = "iterated exactly (closed-form maps, no tolerance)"
    return out


def wave_help(tol: float) -> str:
    """The tolerance sentence of ``wave --help``."""
    from nanoptera.waves.accuracy import accuracy_note

    return accuracy_note(tol) + "; stated in --json as 'tolerance'."


_TRACE_HELP = ("Tolerances: the corrector's {newton} (RMS residual of the spectral system); each point's "
               "amplitude is then accurate to 5x, its tail to 2x (of the amplitude) the relative residual "
               "it reached (measured, docs/tolerances.md); events and folds are located to 1e-10 in "
               "arclength; stated in --json as 'tolerance'.")


def trace_help(newton: str = "--newton-tol") -> str:
    """The tolerance sentence of ``trace --help`` (``newton``: how the corrector tolerance is set)."""
    return _TRACE_HELP.format(newton=newton)


#: the release's lattice run and its checks (the defaults of nanoptera.waves.verify)
RELEASE_RUN = ("the lattice run at rtol 1e-11, atol 1e-14 (V_N to < 5.5e-7, primary peaks to < 1.5e-8 "
               "relative), far below the release checks (speed 1e-4, amplitude 1e-3, profile 1e-2)")
RELEASE_HELP = "Tolerances: " + RELEASE_RUN + "; stated in --json as 'tolerance'."
STABILITY_HELP = ("Tolerances: a multiplier counts as growing when its growth per time unit exceeds "
                  "--growth-tol; the run's own integration error is measured on the translation mode "
                  "(a multiplier exactly 1) and stated in --json as 'tolerance' (multiplier_error, "
                  "growth_error = c x multiplier_error).")


def stability_help() -> str:
    """The tolerance paragraph of ``stability --help`` and ``stability-chart --help``."""
    import textwrap

    return textwrap.fill(STABILITY_HELP, 88)
