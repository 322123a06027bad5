"""1-D Bratu u'' + lam e^u = 0: the located fold of the discretized problem against an
independent dense Newton solve of the fold's extended system, and its second-order
convergence to the continuum fold lam* = 3.513830719125..."""
import dataclasses

import numpy as np
import pytest

from continuation import (ContinuationOptions, NewtonOptions, PseudoArclength, Status,
                          continuation)
from continuation.examples import BRATU_FOLD, Bratu

OPTS = ContinuationOptions(ds=0.2, ds_max=0.5, max_steps=80, p_min=0.0, p_max=4.0,
                           detect_branch_points=False, save_solutions=False,
                           newton=NewtonOptions(tol=1e-9, krylov_rtol=1e-12, step_tol=1e-14))


def dense_fold(n):
    """Newton on F = 0, J phi = 0, l.phi = 1 with the exact dense Jacobian, started from the
    continuum fold profile u = -2 ln(cosh(theta (x - 1/2) / 2) / cosh(theta / 4))."""
    h = 1.0 / (n + 1)
    x = h * np.arange(1, n + 1)
    D2 = (np.diag(-2 * np.ones(n)) + np.diag(np.ones(n - 1), 1) + np.diag(np.ones(n - 1), -1)) / h**2
    theta = 4.798714560
    u = -2 * np.log(np.cosh(theta * (x - 0.5) / 2) / np.cosh(theta / 4))
    phi = np.sin(np.pi * x)
    ell = phi / np.linalg.norm(phi)
    phi = phi / (ell @ phi)
    lam = 3.5
    for _ in range(30):
        e = np.exp(u)
        J = D2 + lam * np.diag(e)
        G = np.concatenate([D2 @ u + lam * e, J @ phi, [ell @ phi - 1]])
        if np.linalg.norm(G) < 1e-9:
            break
        K = np.zeros((2 * n + 1, 2 * n + 1))
        K[:n, :n] = J
        K[:n, 2 * n] = e
        K[n:2 * n, :n] = lam * np.diag(e * phi)
        K[n:2 * n, n:2 * n] = J
        K[n:2 * n, 2 * n] = e * phi
        K[2 * n, n:2 * n] = ell
        d = np.linalg.solve(K, -G)
        u, phi, lam = u + d[:n], phi + d[n:2 * n], lam + d[2 * n]
    assert np.linalg.norm(G) < 1e-9
    return lam


def test_continuum_fold_constant():
    """lam* from the closed-form continuum branch u = -2 ln(cosh(t (x - 1/2) / 2) / cosh(t / 4)),
    lam(t) = t^2 / (2 cosh^2(t / 4)): its maximum, where (t / 4) tanh(t / 4) = 1."""
    from scipy.optimize import brentq
    t = brentq(lambda t: (t / 4) * np.tanh(t / 4) - 1, 1.0, 10.0, xtol=1e-15)
    assert abs(t ** 2 / (2 * np.cosh(t / 4) ** 2) - BRATU_FOLD) < 1e-14
    assert abs(t - 4.798714560) < 1e-8          # the profile parameter dense_fold starts from


def located_fold(n, opts=OPTS):
    br = continuation(Bratu(n), np.zeros(n), {"lam": 0.0}, "lam", options=opts,
                      callback=lambda b: len(b.folds) > 0)
    assert br.status == Status.CALLBACK_STOP, br.message
    fold = br.folds[0]
    assert fold.tolerance_reached
    return fold.param("lam"), br


@pytest.mark.parametrize("n", [50, 200])
def test_bratu_fold_matches_dense_extended_system(n):
    lam, br = located_fold(n)
    lam_dense = dense_fold(n)
    assert abs(lam - lam_dense) < 1e-10
    # the banded preconditioner is exact: about one GMRES iteration per linear solve
    assert br.info["krylov_total"] <= 4 * br.info["newton_total"] + 4 * len(br)


def test_bratu_fold_converges_at_second_order():
    ns = np.array([20, 40, 80, 160, 320])
    errs = np.array([abs(located_fold(n)[0] - BRATU_FOLD) for n in ns])
    h = 1.0 / (ns + 1)
    slope = np.polyfit(np.log(h), np.log(errs), 1)[0]
    assert 1.95 < slope < 2.05, (slope, errs)
    assert np.all(np.diff(errs) < 0)


@pytest.mark.parametrize("n, method, tangent", [(50, "dense", "secant"),
                                                (300, "bordered", "secant"),
                                                (300, "bordered", "tangent")])
def test_bratu_has_no_branch_point_round_its_fold(n, method, tangent):
    """Bratu's branch is a single curve (no branch point): neither the dense determinant nor the
    matrix-free bordered test may report one, all the way round the fold up the upper branch."""
    o = dataclasses.replace(OPTS, detect_branch_points=True, bp_method=method, max_steps=40)
    br = continuation(Bratu(n), np.zeros(n), {"lam": 0.0}, "lam", options=o,
                      algorithm=PseudoArclength(tangent))
    assert br.success, br.message
    assert len(br.folds) == 1 and not br.branch_points
    assert abs(br.folds[0].param("lam") - dense_fold(n)) < 1e-10
    assert br["lam"][-1] < 0.01 and br["norm"][-1] > 5      # far up the upper branch
    if method == "dense":      # det A keeps its sign at the fold (A is regular there)
        assert np.all(br["bp_test"] > 0)


def test_bratu_fold_order_on_finer_grids_and_large_n():
    ns = np.array([160, 320, 640, 1280, 2560])
    errs = np.array([abs(located_fold(n)[0] - BRATU_FOLD) for n in ns])
    slope = np.polyfit(np.log(1.0 / (ns + 1)), np.log(errs), 1)[0]
    assert 1.98 < slope < 2.02, (slope, errs)
    o = dataclasses.replace(OPTS, detect_branch_points=True, bp_method="bordered",
                            newton=NewtonOptions(tol=2e-6, krylov_rtol=1e-8))
    lam, br = located_fold(10000, o)
    assert not br.branch_points and abs(lam - (BRATU_FOLD - 1.8281 / 10001**2)) < 1e-9
