"""The amplitude and tail errors of a traveling wave at Newton tolerances 1e-6 ... 1e-12, against
the same wave (same box, same grid) solved to 1e-14 (the factors of nanoptera.waves.accuracy;
docs/validation/tolerances.md)::

    python scripts/wave_tolerance_errors.py
"""
import warnings

from nanoptera.waves import solve_wave

warnings.simplefilter("ignore")
POINTS = [(0.0, 1.0), (0.05, 1.0), (0.1, 1.0), (0.2, 1.0)]
worst = [0.0, 0.0]
print("| nu | c | tol | residual reached | amplitude error | error / residual | tail error / amplitude | error / residual |")
print("|---|---|---|---|---|---|---|---|")
for nu, c in POINTS:
    ref = solve_wave(nu, c, tol=1e-14)
    box = {"L": ref.L} if nu == 0 else {"wavelengths": ref.wavelengths}
    for tol in (1e-6, 1e-8, 1e-10, 1e-12):
        w = solve_wave(nu, c, tol=tol, dx=ref.dx, **box)
        ea = abs(w.amplitude / ref.amplitude - 1)
        et = abs(w.tail_amplitude - ref.tail_amplitude) / ref.amplitude
        worst = [max(worst[0], ea / w.residual), max(worst[1], et / w.residual)]
        print(f"| {nu:g} | {c:g} | {tol:g} | {w.residual:.1e} | {ea:.1e} | {ea / w.residual:.2f} | {et:.1e} | "
              f"{et / w.residual:.2f} |", flush=True)
print(f"\nlargest amplitude error / residual {worst[0]:.2f}, tail error / residual {worst[1]:.2f}")
