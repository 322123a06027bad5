"""The tail-referenced family box (TailBoxProblem): exact jvp, the solution of
solve_wave(phase_reference="tail"), box independence, no box-made fold, bad input."""
from __future__ import annotations

import math

import numpy as np
import pytest

from continuation import NewtonOptions, newton
from nanoptera.families import BoxOptions, TailBoxProblem, default_options, tail_wavenumber, trace
from nanoptera.families.tailbox import window_start
from nanoptera.waves import solve_wave

C = 1.0
TIGHT = NewtonOptions(tol=1e-12, max_iter=20, krylov_rtol=1e-13, krylov_maxiter=400, krylov_restart=80)


def _tail_wave(nu, m, N):
    w = solve_wave(nu, C, wavelengths=m, box_phase=0.5, n_points=N, phase_reference="tail", warn=False)
    assert w.converged and w.phase_reference == "tail"
    assert abs(w.L * w.tail_wavenumber / (2 * math.pi) - (m + 0.5)) < 1e-8   # the box holds m + 1/2 tail periods
    return w


@pytest.fixture(scope="module")
def point():
    """(problem, U, p, wave): the solve_wave tail-referenced wave at nu = 0.12 (m = 11, N = 512,
    L ~ 22, dx ~ 0.043) as the unknown U = (u, s) of the tail-box problem."""
    nu, m, N = 0.12, 11, 512
    w = _tail_wave(nu, m, N)
    p = {"nu": nu, "c": C}
    prob = TailBoxProblem(N, m, window=window_start(w.L, N))
    return prob, prob.join(w.u, w.L / prob.L0(p)), p, w


@pytest.mark.parametrize("hold", ["tail", "k0"])
def test_jvp_against_central_difference(point, hold):
    prob, U, p, _ = point
    prob = prob.with_hold(hold)
    rng = np.random.default_rng(3)
    V = rng.standard_normal(U.size)
    V[-1] = 0.7
    jv = prob.jvp(U, p, V)
    h = 1e-6
    fd = (prob.residual(U + h * V, p) - prob.residual(U - h * V, p)) / (2 * h)
    # measured 5e-10 (u block) and 2e-10 (phase row); the difference quotient's own error is O(h^2)
    assert np.max(np.abs(fd - jv)[:-1]) < 1e-7 * np.max(np.abs(jv[:-1]))
    assert abs(fd[-1] - jv[-1]) < 1e-7 * max(abs(jv[-1]), 1.0)
    for name in ("nu", "c"):
        q1, q0 = {**p, name: p[name] + h}, {**p, name: p[name] - h}
        fdp = (prob.residual(U, q1) - prob.residual(U, q0)) / (2 * h)
        assert np.max(np.abs(fdp - prob.dres_dp(U, p, name))) < 1e-7 * np.max(np.abs(fdp))


def test_tail_wavenumber_of_a_pure_sinusoid():
    N, j0 = 512, 100
    t = np.arange(N // 2 + 1) / N
    u = 0.3 + 0.02 * np.cos(131.7 * t - 0.4)
    kap, grad = tail_wavenumber(u, j0, N, 130.0, gradient=True)
    assert abs(kap - 131.7) < 1e-11
    assert np.all(grad[:j0] == 0.0)
    # kappa does not see an offset, nor a change of the amplitude
    assert abs(np.dot(grad, np.ones_like(u))) < 1e-8 and abs(np.dot(grad, u - 0.3)) < 1e-6


def _period_kappa(u, N, xi_far, L):
    """Independent k_tail L: 2 pi over the spacing (in t = xi/L) of the far-field maxima of the
    trigonometric interpolant of the even profile (maxima in [xi_far, L - xi_far], refined by
    Newton on R'(t) = 0, spacing by least squares on their positions). No fit of a waveform."""
    R = np.concatenate([u, u[-2:0:-1]])                      # full periodic grid, t_j = j/N
    a = np.fft.rfft(R).real / N                              # even: cosine coefficients
    w = np.full(a.size, 2.0)
    w[0] = w[-1] = 1.0
    q = 2 * np.pi * np.arange(a.size)
    t = np.arange(N) / N
    i = np.where((R[1:-1] > R[:-2]) & (R[1:-1] >= R[2:]))[0] + 1
    tm = t[i][(t[i] >= xi_far / L) & (t[i] <= 1 - xi_far / L)]
    for _ in range(8):
        d1 = -(w * a * q * np.sin(np.outer(tm, q))).sum(axis=1)
        d2 = -(w * a * q * q * np.cos(np.outer(tm, q))).sum(axis=1)
        tm = tm - d1 / d2
    k = np.arange(tm.size) - (tm.size - 1) / 2
    return 2 * np.pi / (np.dot(k, tm) / np.dot(k, k))


def test_tail_wavenumber_of_a_nonlinear_wave_train():
    """A periodic but non-sinusoidal train over a window of a non-integer number of periods: the
    harmonic fit recovers kappa to 1e-9 (a single sinusoid was off by 4e-3, 3e-5 relative)."""
    N, j0 = 1024, 150
    t = np.arange(N // 2 + 1) / N
    for kap in (131.7, 133.3):
        u = 0.3 + 0.05 * (1 + 0.5 * np.cos(kap * t - 0.4)) ** 1.5
        assert abs(tail_wavenumber(u, j0, N, 130.0) - kap) < 1e-8        # measured 8e-10
        assert abs(tail_wavenumber(u, j0, N, 130.0, harmonics=1) - kap) > 1e-3


def test_solution_holds_the_measured_period(point):
    """Newton on (u, s) from the k0 box lands on a box of m + phi tail *periods*, measured
    independently (spacing of the far-field maxima). solve_wave(phase_reference="tail") holds the
    same wave-train wavenumber (waves.tails.fit_wave_train; the single sinusoid of
    waves.tails.fit_tail is 1.3e-6 off the period): the same box and wave."""
    prob, U_ref, p, w = point
    k0_wave = solve_wave(p["nu"], C, wavelengths=prob.wavelengths, box_phase=0.5, n_points=prob.N, warn=False)
    r = newton(prob, prob.lift(k0_wave.u), p, TIGHT)
    assert r.converged and r.n_newton <= 6
    u, s = prob.split(r.u)
    target = 2 * math.pi * (prob.wavelengths + 0.5)
    L = prob.L_of(p, s)
    mo = prob.monitors(r.u, p)
    assert abs(mo["tail_wavenumber"] * mo["L"] - target) < 1e-9
    # the maxima are those of the trigonometric interpolant, as accurate as the grid solves the
    # equations off the grid: the error is stated in units of the wave's real-space residual
    # (2.1e-5 here; measured 0.011 and 0.002 of it; at N = 1024: 0.0002 and 0.001)
    off_grid = w.real_space_residual
    for xi_far in (6.0, 8.0):   # L ~ 23.6: 3-4 maxima on each side of L/2
        assert abs(_period_kappa(u, prob.N, xi_far, L) / target - 1) / off_grid < 0.1
    assert abs(_period_kappa(w.u, prob.N, 8.0, w.L) / target - 1) / off_grid < 0.1   # solve_wave's
    assert abs(L / w.L - 1) < 1e-9 and np.max(np.abs(u - w.u)) < 1e-9 * np.max(u)  # measured 1e-11, 3e-11
    assert s < 1.0  # the measured tail is shorter than 2 pi/k0 (k_tail > k0)


@pytest.mark.parametrize("nu, amp_tol, tail_tol", [(0.10, 1e-6, 3e-5), (0.14, 2e-6, 2e-4)])
def test_box_independence(nu, amp_tol, tail_tol):
    """m and 2m + 1 wavelengths (same dx) give the same wave; the k0 box does not (its tail phase drifts).

    Measured (m = 11 / 23, L ~ 22 / 45): amplitude 1.1e-7, tail 6.0e-6 at nu = 0.1; 2.4e-7, 4.0e-5
    at nu = 0.14 (with the single-sinusoid wavenumber fit: 2.2e-6, 3.9e-5; 4.0e-5, 4.6e-4); the
    k0 boxes of the same m: 9.2e-4 and 1.8e-2."""
    p = {"nu": nu, "c": C}
    out = {}
    for m, N in ((11, 512), (23, 1024)):
        w = solve_wave(nu, C, wavelengths=m, box_phase=0.5, n_points=N, warn=False)  # k0 box
        prob = TailBoxProblem(N, m, window=window_start(w.L, N))
        r = newton(prob, prob.lift(w.u), p, TIGHT)
        assert r.converged
        mo = prob.monitors(r.u, p)
        out[m] = (mo["amplitude"], mo["tail_amplitude"], w.amplitude)
    (a1, t1, k1), (a2, t2, k2) = out[11], out[23]
    assert abs(a2 / a1 - 1) < amp_tol and abs(t2 / t1 - 1) < tail_tol
    assert abs(k2 / k1 - 1) > 100 * abs(a2 / a1 - 1)   # the k0 boxes differ by much more


@pytest.fixture(scope="module")
def tail_branch():
    box = BoxOptions(n_points=512, L_target=30.0, box_reference="tail")
    return trace("nu", 0.1, 0.2, c=C, box=box, options=default_options(max_steps=60))


def test_tail_box_branch_has_no_fold_where_the_k0_box_folds(tail_branch):
    """N = 512, L_target = 30: the k0 box folds at nu = 0.166 (0.1555 from nu = 0.02); held to the
    measured tail the branch runs on to the bound nu = 0.2 without a fold."""
    res = tail_branch
    assert res.status == "reached_bound" and "bound" in res.message, res.message
    assert res.summary()["folds"] == []
    rec = res.branch.records
    assert np.all(np.diff(rec["nu"]) > 0)
    assert np.all(rec["tail_hold"] == 1.0)          # the tail is large from the start: held to it
    kap = np.asarray(rec["tail_wavenumber"]) * np.asarray(rec["L"])
    assert np.max(np.abs(kap - 2 * math.pi * (np.asarray(rec["wavelengths"]) + 0.5))) < 1e-8
    k0box = trace("nu", 0.1, 0.2, c=C, box=BoxOptions(n_points=512, L_target=30.0, box_reference="k0"),
                  options=default_options(max_steps=60), with_tail_events=False)
    folds = k0box.summary()["folds"]
    assert len(folds) == 1
    # the located fold against a second method: the vertex of the parabola nu(s) through the three
    # points around the largest nu of the branch. The fold is the branch's largest nu, and the
    # parabola misses it by the cubic term, a fraction ~ ds |d3nu/ds3| / |d2nu/ds2| << 1 of the drop
    # |a| ds^2 over the stencil (0.013 of it here); bound: 0.1 of it
    rec = k0box.branch.records
    nu, arc = np.asarray(rec["nu"]), np.asarray(rec["s"])
    k = int(np.argmax(nu))
    assert 0 < k < nu.size - 1 and folds[0] >= nu[k]
    a, b, c = np.polyfit(arc[k - 1:k + 2] - arc[k], nu[k - 1:k + 2], 2)
    ds = max(arc[k + 1] - arc[k], arc[k] - arc[k - 1])
    assert a < 0 and abs(folds[0] - (c - b * b / (4 * a))) < 0.1 * abs(a) * ds ** 2


def test_tail_box_hold_switch_and_store(tmp_path):
    """From a small tail the branch is held at k0 (s = 1) and switched to the tail once the tail
    exceeds TAIL_HOLD_MIN of the amplitude; the store keeps U = (u, s) and resume continues it."""
    box = BoxOptions(n_points=384, L_target=30.0, box_reference="tail")
    path = tmp_path / "t.h5"
    res = trace("nu", 0.04, 0.2, c=C, box=box, options=default_options(max_steps=5), out=path,
                with_tail_events=False)
    rec = res.branch.records
    hold = np.asarray(rec["tail_hold"])
    assert hold[0] == 0.0 and hold[-1] == 1.0 and rec["box_scale"][0] == 1.0
    i = int(np.argmax(hold))
    assert rec["tail_amplitude"][i - 1] > 1e-4 * rec["amplitude"][i - 1]
    from nanoptera.families import read_branch
    st = read_branch(path, res.name)
    assert st.solutions["u"].shape[1] == 384 // 2 + 2 and st.attrs["grid"]["box_reference"] == "tail"
    more = trace("nu", 0.04, 0.2, c=C, box=box, options=default_options(max_steps=9), out=path,
                 resume=True, with_tail_events=False)
    assert len(more.branch) > len(res.branch) and np.all(np.asarray(more.branch.records["tail_hold"])[i:] == 1.0)
    # the resumed branch is the uninterrupted one (same box, hold and fit window from the records)
    whole = trace("nu", 0.04, 0.2, c=C, box=box, options=default_options(max_steps=9), with_tail_events=False)
    assert len(whole.branch) == len(more.branch)
    for col in ("nu", "amplitude", "tail_amplitude", "box_scale"):
        a, b = np.asarray(whole.branch.records[col]), np.asarray(more.branch.records[col])
        assert np.max(np.abs(a - b)) < 1e-7 * np.max(np.abs(a)), col


@pytest.mark.parametrize("kw, match", [
    (dict(hold="L"), "hold must be one of"),
    (dict(window=0), "window must be"),
    (dict(window=10_000), "window must be"),
    (dict(wavelengths=0), "wavelengths must be"),
])
def test_bad_input(kw, match):
    args = dict(n_points=256, wavelengths=5, window=40)
    args.update(kw)
    with pytest.raises(ValueError, match=match):
        TailBoxProblem(args.pop("n_points"), args.pop("wavelengths"), **args)


def test_bad_box_reference():
    with pytest.raises(ValueError, match="box_reference must be one of"):
        BoxOptions(box_reference="pole")


def test_residual_is_nan_outside_the_admissible_scale(point):
    prob, U, p, _ = point
    V = U.copy()
    V[-1] = 3.0
    assert np.all(np.isnan(prob.residual(V, p)))


def test_real_space_residual_is_the_waves_one():
    """FamilyProblem.real_space_residual is Wave.real_space_residual (off the grid, relative to
    max R_+^{3/2}); the on-grid number is grid_residual (smaller)."""
    from nanoptera.families import FamilyProblem

    nu, m, N = 0.05, 20, 512
    w = solve_wave(nu, C, wavelengths=m, box_phase=0.5, n_points=N, warn=False)
    fam = FamilyProblem(N, m)
    p = {"nu": nu, "c": C}
    assert abs(fam.L(p) / w.L - 1) < 1e-14
    rs = fam.real_space_residual(w.u, p)
    assert abs(rs / w.real_space_residual - 1) < 1e-6
    assert fam.grid_residual(w.u, p) < rs
    mo = fam.monitors(w.u, p, extra=True)
    assert mo["real_space_residual"] == rs and "grid_residual" in mo


def test_cli_box_reference(capsys):
    import json

    from nanoptera.cli import main

    argv = ["trace", "--param", "nu", "--start", "0.1", "--stop", "0.12", "--c", "1", "--max-steps", "4",
            "--n-points", "384", "--L-target", "30", "--json"]
    assert main([*argv, "--box-reference", "tail"]) == 0
    s = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert s["points"] >= 2 and s["folds"] == []
    assert main([*argv, "--box-reference", "pole"]) == 2
    assert "box_reference must be one of" in capsys.readouterr().err


def _period_held(nu, u, L, m, N, xi_far=6.0):
    """Independent tail-held box: secant on L for kappa_period(u(L)) = 2 pi (m + 1/2), u(L) by
    Newton on eq. (37) in the fixed box L (no fit, no bordered system). -> (u, L, updates)."""
    from nanoptera.waves.problem import WaveProblem

    p = {"nu": nu, "c": C}
    target = 2 * math.pi * (m + 0.5)
    prev = None
    for it in range(12):
        r = newton(WaveProblem(N, L=L), u, p, TIGHT)
        assert r.converged, (nu, L)
        u = r.u
        g = _period_kappa(u, N, xi_far, L) - target
        if abs(g) < 1e-9 * target:
            return u, L, it
        L_new = L * (1 + g / target) if prev is None else L - g * (L - prev[0]) / (g - prev[1])
        prev, L = (L, g), L_new
    raise AssertionError(f"secant on L did not converge at nu = {nu}")


def test_no_fold_by_an_independent_period_held_solver():
    """Natural continuation of the period-held box (maxima spacing, secant on L) through the k0-box
    folds (nu = 0.1468..0.1555), up and down: both directions converge at every nu, agree, and
    agree with TailBoxProblem; L(nu) has no turning point (a fold would stop one direction or send
    it to another branch). m = 11, N = 512 (L ~ 25)."""
    m, N = 11, 512
    nus = np.round(np.arange(0.140, 0.1701, 0.005), 10)
    w = solve_wave(nus[0], C, wavelengths=m, box_phase=0.5, n_points=N, phase_reference="tail", warn=False)
    up, u, L = [], w.u, w.L
    for nu in nus:
        u, L, _ = _period_held(float(nu), u, L, m, N)
        up.append((u, L))
    down = []
    for nu in nus[::-1]:
        u, L, _ = _period_held(float(nu), u, L, m, N)
        down.append((u, L))
    down = down[::-1]
    Ls = np.array([x[1] for x in up])
    for (u1, L1), (u2, L2) in zip(up, down):
        assert abs(L1 / L2 - 1) < 1e-9 and np.max(np.abs(u1 - u2)) < 1e-7 * np.max(u1)
    dL = np.diff(Ls)
    assert np.all(dL > 0) and np.max(np.abs(np.diff(dL))) < 0.1 * np.min(dL)   # smooth (measured 0.032)
    for nu, (u, L) in zip(nus[::3], up[::3]):
        p = {"nu": float(nu), "c": C}
        prob = TailBoxProblem(N, m, window=window_start(L, N))
        r = newton(prob, prob.join(u, L / prob.L0(p)), p, TIGHT)
        assert r.converged
        # the two definitions of the tail's wavenumber (harmonic fit on j >= j0, maxima spacing from
        # xi = 6) in this small box: L 6e-8..3.4e-7, amplitude 1.6e-7..2.3e-6 (nu = 0.14..0.17)
        assert abs(prob.L(p, r.u) / L - 1) < 1e-6 and abs(np.max(r.u[:-1]) / np.max(u) - 1) < 5e-6
