"""Grid refinement of the default grid: halve dx until the amplitude settles.

The default dx = min(0.025, lambda0/24) converges the amplitude to 1e-8 only while the tail is
small: the kinks of R_+^{3/2} at the tail's zero crossings make the convergence algebraic, with a
constant that grows with the tail (measured at c = 1, errors against dx/8: tail/core 1.8e-2
(nu = 0.3): 5.5e-9; 4.8e-2 (nu = 0.2): 2.8e-8, dx/2: 8.2e-9).
"""
from __future__ import annotations

import dataclasses
import time
import typing

from .wave import Wave

__all__ = ["refine_default_grid", "needs_refinement", "REFINE_TAIL_RATIO", "AMPLITUDE_GRID_RTOL",
           "MAX_REFINEMENTS"]

#: default grid: waves with tail/core above this are refined until the amplitude settles
REFINE_TAIL_RATIO = 0.03
#: default grid: relative change of the amplitude under halving dx that ends the refinement
AMPLITUDE_GRID_RTOL = 1e-8
#: default grid: at most this many halvings of dx
MAX_REFINEMENTS = 3
#: what can be refined: a wave on its grid, whether or not its real-space residual passed
USABLE = ("converged", "under_resolved")


def needs_refinement(wave: Wave) -> bool:
    """A usable nanopteron whose tail exceeds :data:`REFINE_TAIL_RATIO` of the core."""
    return (wave.status in USABLE and wave.kind == "nanopteron"
            and wave.tail_amplitude > REFINE_TAIL_RATIO * wave.amplitude)


def refine_default_grid(wave: Wave, finer: typing.Callable[[Wave], Wave], t0: float) -> Wave:
    """Default grid, large tails: re-solve on 2N, 4N, ... points until the amplitude settles.

    Waves with tail/core > :data:`REFINE_TAIL_RATIO` (converged, or under-resolved in the
    real-space residual) are re-solved on grids of twice the points (``finer(wave)``, seeded by
    spectral interpolation, :func:`~nanoptera.waves.interp.refine`) until two successive
    amplitudes agree to :data:`AMPLITUDE_GRID_RTOL`, at most :data:`MAX_REFINEMENTS` times; the
    finest usable wave is returned, ``path`` says what was done (and if the agreement was not
    reached).

    Parameters
    ----------
    wave : Wave
        The wave on the default grid.
    finer : callable
        ``finer(wave) -> Wave``: the same problem on 2 ``wave.N`` points, seeded by ``wave``.
    t0 : float
        ``time.perf_counter()`` at the start of the call (for ``wall_s``).

    Returns
    -------
    Wave
    """
    if not needs_refinement(wave):
        return wave
    path = list(wave.path)
    start = wave.start   # the finer grids start from the coarser wave; the route is the first grid's
    n_newton, n_krylov = wave.n_newton_total, wave.n_krylov_total
    unsettled = None   # why the amplitude is not known to be grid-converged, if it is not
    for _ in range(MAX_REFINEMENTS):
        fine = finer(wave)
        n_newton += fine.n_newton_total
        n_krylov += fine.n_krylov_total
        if fine.status not in USABLE or fine.kind != "nanopteron":
            unsettled = f"grid refinement: N = {fine.N} {fine.status}; N = {wave.N} kept"
            path.append(unsettled)
            break
        change = abs(fine.amplitude - wave.amplitude) / fine.amplitude
        path.append(f"grid refinement: N = {wave.N} -> {fine.N}, amplitude change {change:.2e}")
        wave = fine
        if wave.converged and change <= AMPLITUDE_GRID_RTOL:
            break
    else:
        unsettled = (f"grid refinement: amplitude change {change:.2e} still above "
                     f"{AMPLITUDE_GRID_RTOL:g} after {MAX_REFINEMENTS} doublings")
        path.append(unsettled)
    message = wave.message if unsettled is None else f"{wave.message}; amplitude not grid-converged ({unsettled})"
    return dataclasses.replace(wave, path=tuple(path), n_newton_total=n_newton, n_krylov_total=n_krylov,
                               message=message, wall_s=time.perf_counter() - t0, start=start)
