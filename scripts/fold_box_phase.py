"""Why the fold of the c = 1 nu-branch moves with the box (docs/families.md, "Folds").

Natural continuation in nu with :func:`nanoptera.waves.solve_wave` at fixed wavelength count m
and box phase 1/2, the box phase referenced to k0 (as the family problem does) or to the
measured tail (``phase_reference="tail"``), in two boxes (m = 21, L ~ 40; m = 42, L ~ 80).
Prints amplitude, tail amplitude and the tail phase the box holds. ~10 s.

    python scripts/fold_box_phase.py
"""
from __future__ import annotations

import numpy as np

from nanoptera.waves import solve_wave

NUS = np.concatenate([np.arange(0.10, 0.14, 0.01), np.arange(0.14, 0.1601, 0.0025)])


def main() -> int:
    for ref in ("k0", "tail"):
        for m, n_points in ((21, 1024), (42, 2048)):
            seed = None
            for nu in NUS:
                w = solve_wave(float(nu), 1.0, wavelengths=m, box_phase=0.5, phase_reference=ref,
                               n_points=n_points, seed=seed, homotopy=False, warn=False)
                print(f"{ref:4s} m={m} nu={nu:.4f} {w.status:18s} {w.kind:10s} amplitude={w.amplitude:.7f} "
                      f"tail={w.tail_amplitude:.5e} L={w.L:.3f} tail_box_phase={w.tail_box_phase:.3f}", flush=True)
                if w.status != "converged":
                    break
                seed = w.u
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
