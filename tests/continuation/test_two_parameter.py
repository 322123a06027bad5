"""Two-parameter continuation: the fold curve of the cusp x^3 - mu x - lam = 0 against its
closed form 27 lam^2 = 4 mu^3, the cusp as a fold of the fold curve, and event curves."""
import dataclasses

import numpy as np
import pytest

from continuation import (ContinuationOptions, Event, FoldProblem, NewtonOptions, Status,
                          continuation, continue_event, continue_fold)
from continuation.examples import Bratu, Cusp

NOPT = NewtonOptions(tol=1e-12, krylov_rtol=1e-12)
OPTS = ContinuationOptions(ds=0.05, ds_max=0.1, max_steps=100, p_min=-1.0, p_max=1.0, newton=NOPT)


def cusp_folds():
    br = continuation(Cusp(), [-1.2], {"lam": -1.0, "mu": 1.0}, "lam", options=OPTS)
    assert len(br.folds) == 2
    lam_f = 2 / (3 * np.sqrt(3))
    for f in br.folds:
        assert abs(abs(f.param("lam")) - lam_f) < 1e-12
        assert abs(f.u[0] ** 2 - 1 / 3) < 1e-7
    return br


@pytest.mark.parametrize("direction", [-1, 1])
def test_cusp_fold_curve_closed_form(direction):
    fold = cusp_folds().folds[0]
    o = ContinuationOptions(ds=direction * 0.02, ds_max=0.05, max_steps=200, p_min=-0.5,
                            p_max=1.5, newton=NOPT)
    fc = continue_fold(Cusp(), fold, "lam", "mu", options=o)
    assert fc.status == Status.P_BOUND, fc.message
    mu, lam = fc["mu"], fc["lam"]
    assert np.max(np.abs(27 * lam**2 - 4 * mu**3)) < 1e-10
    assert np.all(mu >= -1e-12)
    ext = FoldProblem(Cusp(), "lam", fold.tangent_u)
    for i in (0, len(fc) - 1):
        x, phi, lam_i = ext.split(fc.solution(i))
        assert abs(3 * x[0] ** 2 - fc["mu"][i]) < 1e-9        # J = 3x^2 - mu = 0 on the curve
    if direction < 0:    # towards mu = 0: through the cusp onto the other half of the curve
        cusps = fc.folds
        assert len(cusps) == 1 and abs(cusps[0].param("mu")) < 1e-10
        assert lam.min() < -0.1 and lam.max() > 0.1


def test_fold_problem_derivatives_against_exact_jacobian():
    """FoldProblem's matrix-free jvp (second derivative by a central difference of jvp) against
    the exact extended Jacobian of Bratu, [[J, 0, e^u], [lam diag(e^u phi), J, e^u phi],
    [0, h l^T, 0]], and its dres_dp in the free parameter against the exact one for the cusp."""
    n = 30
    pb = Bratu(n)
    h = pb.h
    x = h * np.arange(1, n + 1)
    u, phi, lam = 1.2 * np.sin(np.pi * x), np.sin(np.pi * x) + 0.1 * x, 3.3
    ext = FoldProblem(pb, "lam", np.sin(np.pi * x))
    U = ext.join(u, phi, lam)
    D2 = (np.diag(-2 * np.ones(n)) + np.diag(np.ones(n - 1), 1) + np.diag(np.ones(n - 1), -1)) / h**2
    e = np.exp(u)
    J = D2 + lam * np.diag(e)
    K = np.zeros((2 * n + 1, 2 * n + 1))
    K[:n, :n], K[:n, 2 * n] = J, e
    K[n:2 * n, :n], K[n:2 * n, n:2 * n], K[n:2 * n, 2 * n] = lam * np.diag(e * phi), J, e * phi
    K[2 * n, n:2 * n] = h * ext.ell
    for V in np.random.default_rng(0).standard_normal((3, 2 * n + 1)):
        exact = K @ V
        assert np.linalg.norm(ext.jvp(U, {}, V) - exact) < 1e-9 * np.linalg.norm(exact)
    R = ext.residual(U, {})
    np.testing.assert_allclose(R[:n], D2 @ u + lam * e, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(R[n:2 * n], J @ phi, rtol=1e-12, atol=1e-9)
    cusp = FoldProblem(Cusp(), "lam", np.array([1.0]))
    Uc = cusp.join(np.array([0.7]), np.array([1.3]), 0.2)
    np.testing.assert_allclose(cusp.dres_dp(Uc, {"mu": 1.1}, "mu"), [-0.7, -1.3, 0.0], atol=1e-9)


def test_event_curve_crossing_is_a_line():
    """x = 1/2 on x^3 - mu x - lam = 0 is the line lam = 1/8 - mu/2."""
    ev = Event("x_half", lambda u, p: u[0], level=0.5)
    br = continuation(Cusp(), [-1.2], {"lam": -1.0, "mu": 1.0}, "lam", options=OPTS, events=[ev])
    pt = br.special("event", "x_half")[0]
    assert abs(pt.param("lam") - (0.125 - 0.5 * 1.0)) < 1e-10
    o = ContinuationOptions(ds=0.05, ds_max=0.1, max_steps=40, p_min=0.0, p_max=2.0, newton=NOPT)
    curve = continue_event(Cusp(), pt, ev, "lam", "mu", options=o)
    assert curve.status == Status.P_BOUND, curve.message
    np.testing.assert_allclose(curve["lam"], 0.125 - 0.5 * curve["mu"], atol=1e-10)
    assert curve["mu"][-1] == 2.0


def test_event_curve_minimum():
    """Locus of the minimum along lam-branches of a monitored quantity g = (x - mu)^2 on the
    upper branch of x^3 - mu x - lam = 0: the minimum is where x = mu, so lam = mu^3 - mu^2."""
    ev = Event("closest", lambda u, p: (u[0] - p["mu"]) ** 2, kind="minimum")
    o = ContinuationOptions(ds=0.05, ds_max=0.1, max_steps=80, p_min=-2.0, p_max=3.0, newton=NOPT)
    br = continuation(Cusp(), [1.6], {"lam": 1.6**3 - 1.2 * 1.6, "mu": 1.2}, "lam",
                      options=dataclasses.replace(o, ds=-0.05), events=[ev])
    pt = br.special("event", "closest")[0]
    assert abs(pt.param("lam") - (1.2**3 - 1.2**2)) < 1e-7
    curve = continue_event(Cusp(), pt, ev, "lam", "mu",
                           options=dataclasses.replace(o, p_min=1.0, p_max=1.5, max_steps=30))
    assert curve.success, curve.message
    mu = curve["mu"]
    np.testing.assert_allclose(curve["lam"], mu**3 - mu**2, atol=1e-6)


def test_unknown_parameter_names_rejected():
    from continuation import switch_branch
    fold = cusp_folds().folds[0]
    with pytest.raises(ValueError, match="free_param must be one of"):
        continue_fold(Cusp(), fold, "lam", "nu", options=OPTS)
    with pytest.raises(ValueError, match="free_param must differ"):
        continue_fold(Cusp(), fold, "lam", "lam", options=OPTS)
    with pytest.raises(ValueError, match="param must be one of"):
        continue_fold(Cusp(), fold, "lambda", "mu", options=OPTS)
    ev = Event("x", lambda u, p: u[0])
    with pytest.raises(ValueError, match="param must be one of"):
        continue_event(Cusp(), fold, ev, "mu", "kappa", options=OPTS)
    with pytest.raises(ValueError, match="param must be one of"):
        switch_branch(Cusp(), dataclasses.replace(fold, kind="bp", data={"null_u": fold.u,
                                                                        "null_p": 0.0}), "nu")
