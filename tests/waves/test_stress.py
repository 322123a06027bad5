"""Stress: a small sweep over nu, c and box phases (the full sweep is benchmarks/bench_waves.py).

Every point records converged / failed and the residuals; no point may return a "converged"
wave whose real-space residual exceeds the tolerance, or a trivial wave as converged."""
import math
import warnings

from nanoptera.waves import RS_TOL as RS
from nanoptera.waves import solve_wave

POINTS = [(nu, c, phi) for nu in (1e-4, 0.05, 0.3) for c in (0.5, 3.0) for phi in (0.25, 0.75)]


def test_small_stress_sweep():
    records = []
    for nu, c, phi in POINTS:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            w = solve_wave(nu, c, box_phase=phi)
        records.append((nu, c, phi, w.status, w.kind, w.residual, w.real_space_residual))
        if w.converged:
            assert w.real_space_residual <= RS
            assert w.residual <= 1e-12
            assert w.kind in ("solitary", "nanopteron")
            assert math.isfinite(w.amplitude) and w.amplitude > 0
        else:
            assert w.status != "converged" and w.message
    n_conv = sum(r[3] == "converged" for r in records)
    assert n_conv >= len(POINTS) // 2, records
