"""Convergence orders, conservation laws and agreement with scipy's DOP853."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from nanoptera.lattice import (DOP853, Chain, EnergyCheckpoints, InitialState, Snapshots, Verlet,
                               Yoshida4, Yoshida6, simulate)
from nanoptera.lattice.reference import numpy_rhs

T = 1.0
CASES = [(DOP853, [0.5, 0.25, 0.125]), (Verlet, [0.05, 0.025, 0.0125, 0.00625]),
         (Yoshida4, [0.2, 0.1, 0.05, 0.025]), (Yoshida6, [0.5, 0.25, 0.125, 0.0625])]


@pytest.fixture(scope="module")
def reference(compressed):
    chain, init = compressed
    r = simulate(chain, T, initial=init, record=[Snapshots(np.linspace(0, T, 51))],
                 rtol=1e-13, atol=1e-15)
    assert np.nanmin(r["snapshot_strain"]) > 0.5   # contacts stay closed: smooth RHS
    return r.final_state.to_flat(chain)


@pytest.mark.parametrize("cls, steps", CASES, ids=[c[0].name for c in CASES])
def test_convergence_order(compressed, reference, cls, steps):
    chain, init = compressed
    errs = []
    for h in steps:
        r = simulate(chain, T, initial=init, record=[], method=cls(dt=h))
        assert r.success
        errs.append(np.max(np.abs(r.final_state.to_flat(chain) - reference)))
    slope = np.polyfit(np.log(steps), np.log(errs), 1)[0]
    assert abs(slope - cls.order) < 0.3, (errs, slope)


DENSE_CASES = [(DOP853, [0.5, 0.25, 0.125]), (Yoshida4, [0.1, 0.05, 0.025]),
               (Yoshida6, [0.2, 0.1, 0.05, 0.025])]


@pytest.mark.parametrize("cls, steps", DENSE_CASES, ids=[c[0].name for c in DENSE_CASES])
def test_dense_output_order(compressed, cls, steps):
    """States read off the continuous extension between step ends (t = 0.33, 0.71 are
    inside a step for every dt) converge with order min(order, dense_order + 1): measured
    DOP853 8.5, Yoshida4 4.0, Yoshida6 4.1 (the cubic Hermite interpolant limits it)."""
    chain, init = compressed
    rec = [Snapshots([0.33, 0.71])]
    ref = simulate(chain, T, initial=init, record=rec, rtol=1e-13, atol=1e-15)
    errs = []
    for h in steps:
        r = simulate(chain, T, initial=init, record=rec, method=cls(dt=h))
        errs.append(max(np.max(np.abs(r[k] - ref[k])) for k in ("snapshot_X", "snapshot_V")))
    slope = np.polyfit(np.log(steps), np.log(errs), 1)[0]
    assert slope > min(cls.order, cls.dense_order + 1) - 0.5, (errs, slope)


def _impulse_run(method, dt, t_end=150.0):
    chain = Chain(n_beads=60, n_plain=20, eps=0.05, nu=0.128)
    times = np.linspace(0, t_end, 31)
    r = simulate(chain, t_end, record=[EnergyCheckpoints(times)], method=method, dt=dt)
    e = r["energy"]
    return r, np.max(np.abs(e - e[0])) / e[0], np.max(np.abs(r["momentum"] - r["momentum"][0]))


# max relative energy error over t <= 150 on the impact problem (V0 = 1).  Measured:
# verlet dt 0.02: 2.0e-5, dt 0.1: 4.3e-4; yoshida4 dt 0.05: 3.9e-6, dt 0.2: 2.2e-4;
# yoshida6 dt 0.1: 1.7e-5, dt 0.3: 3.8e-4 (contact opening/closing is non-smooth, so the
# small-dt error is not purely C dt^order).
@pytest.mark.parametrize("method, dt, bound, dt_bad", [("verlet", 0.02, 5e-5, 0.1),
                                                       ("yoshida4", 0.05, 1e-5, 0.2),
                                                       ("yoshida6", 0.1, 5e-5, 0.3)])
def test_symplectic_energy_bound(method, dt, bound, dt_bad):
    r, de, dm = _impulse_run(method, dt)
    assert r.success and de < bound
    assert dm < 1e-12
    _, de_bad, _ = _impulse_run(method, dt_bad)        # the bound is not vacuous
    assert de_bad > bound


def test_dop853_energy_tolerance_proportional():
    chain = Chain(n_beads=60, n_plain=20)
    drift = []
    for rtol in (1e-7, 1e-11):
        r = simulate(chain, 150.0, record=[], rtol=rtol, atol=rtol * 1e-2)
        assert abs(r.momentum_final - r.momentum_initial) < 1e-12
        drift.append(r.energy_relative_drift)
    assert drift[1] < 3e-8          # the bound that holds at rtol 1e-11 ...
    assert drift[0] > 3e-8          # ... fails at rtol 1e-7


def test_agrees_with_scipy_dop853():
    chain = Chain(n_beads=30, n_plain=8, eps=0.2, nu=0.5)
    init = InitialState.impulse(chain, 1.0)
    t_end = 15.0
    ref = solve_ivp(numpy_rhs(chain), (0, t_end), init.to_flat(chain), method="DOP853",
                    rtol=1e-12, atol=1e-14)
    r = simulate(chain, t_end, initial=init, record=[], rtol=1e-12, atol=1e-14)
    assert np.max(np.abs(r.final_state.to_flat(chain) - ref.y[:, -1])) < 1e-9
    # same controller: accepted and rejected step counts close to scipy's (scipy evaluates
    # f twice before the first step and 12 times per attempted step).  Measured: 257/89
    # against scipy's 247/82; to t = 60: 1803/1044 against 1805/1044.
    accepted = ref.t.size - 1
    rejected = (ref.nfev - 2) // 12 - accepted
    assert abs(r.n_steps - accepted) <= 0.05 * accepted
    assert abs(r.n_rejected - rejected) <= 0.15 * rejected + 5


def test_dense_output_samples_match_step_ends():
    """Snapshots on the 7th-order dense output agree with runs that end at those times."""
    chain = Chain(n_beads=30, n_plain=8, eps=0.2, nu=0.5)
    times = [3.3, 7.77, 12.1]
    r = simulate(chain, 13.0, record=[Snapshots(times)], rtol=1e-12, atol=1e-14)
    for k, t in enumerate(times):
        e = simulate(chain, t, record=[], rtol=1e-12, atol=1e-14)
        assert np.max(np.abs(r["snapshot_X"][k] - e.final_state.X)) < 1e-10
        assert np.max(np.abs(r["snapshot_V"][k] - e.final_state.V)) < 1e-10


def test_general_exponent_and_scattered_mask_agree_with_scipy():
    """p = 2 and resonators on non-contiguous beads (the general rhs path)."""
    chain = Chain(n_beads=12, p=2.0, eps=0.3, nu=0.7,
                  resonators=[1, 0, 1, 1, 0, 0, 1, 0, 1, 1, 0, 1])
    init = InitialState.impulse(chain, 1.3)
    ref = solve_ivp(numpy_rhs(chain), (0, 10.0), init.to_flat(chain), method="DOP853",
                    rtol=1e-12, atol=1e-14)
    r = simulate(chain, 10.0, initial=init, record=[])
    assert np.max(np.abs(r.final_state.to_flat(chain) - ref.y[:, -1])) < 1e-9
    assert abs(r.momentum_final - r.momentum_initial) < 1e-13
    assert r.energy_relative_drift < 1e-10


def test_pi_controller_trades_rejections_for_steps():
    """The PI (Gustafsson) step control (``DOP853(beta > 0)``, Hairer's DOP853 option)
    on the Hertz chain with resonators, against beta = 0 (scipy's controller, the default)
    at the same rtol: it halves the rejections per accepted step but takes more accepted
    steps, so the work (rhs evaluations) stays within 10% and it was not adopted
    (docs/lattice.md).  Measured (N = 60, t = 150): rtol 1e-8 rejected/accepted 0.86 ->
    0.50, rhs 28983 -> 28523, V_N error 1.3e-6 -> 7.6e-7; rtol 1e-10 0.76 -> 0.47,
    64639 -> 66691, 1.1e-7 -> 9.2e-9."""
    from nanoptera.lattice import DOP853, LastBeadMaxVelocity

    chain = Chain(n_beads=60, n_plain=20, eps=0.05, nu=0.128)
    rec = [LastBeadMaxVelocity()]
    ref = simulate(chain, 150.0, record=rec, rtol=1e-13, atol=1e-15)["v_last_max"]
    for rtol in (1e-8, 1e-10):
        runs = {}
        for beta in (None, 0.0, 0.08):
            method = DOP853(rtol, rtol * 1e-2) if beta is None else DOP853(rtol, rtol * 1e-2, beta=beta)
            r = simulate(chain, 150.0, record=rec, method=method)
            assert r.success
            runs[beta] = (r.n_steps, r.n_rejected, r.n_rhs, abs(r["v_last_max"] / ref - 1))
        assert runs[None] == runs[0.0]          # the default is beta = 0 (scipy's controller)
        (a0, r0, f0, e0), (a1, r1, f1, e1) = runs[0.0], runs[0.08]
        assert r1 / a1 < 0.7 * (r0 / a0)        # rejections per accepted step: -30% at least
        assert a1 > a0                          # ... paid for with more accepted steps
        assert abs(f1 / f0 - 1) < 0.1           # same work within 10%
        assert e1 < 10 * e0 + 1e-9              # V_N error within a factor 10


@pytest.mark.parametrize("kw, name", [({"beta": -0.01}, "beta"), ({"beta": 0.3}, "beta"),
                                      ({"safety": 1.0}, "safety"), ({"min_factor": 1.0}, "min_factor"),
                                      ({"max_factor": 1.0}, "max_factor")])
def test_step_control_options_validated(kw, name):
    from nanoptera.lattice import DOP853

    with pytest.raises(ValueError, match=name):
        DOP853(**kw)
