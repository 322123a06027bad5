"""nanoptera.waves.newton_krylov is continuation.NewtonKrylov with the wave settings: relative
sup norm, Eisenstat-Walker forcing, line search, and the collapse-to-zero reject hook."""
import numpy as np
import pytest

import continuation
from nanoptera.waves import NewtonOptions, NewtonResult, WaveProblem, newton_krylov
from nanoptera.waves.newton import STATUS_MESSAGES, relative_sup_norm
from nanoptera.waves.solve import STATUS


@pytest.fixture(scope="module")
def small():
    prob = WaveProblem(512, L=40.0)
    p = {"nu": 0.0, "c": 1.0}
    return prob, p, prob.grid(p)


def test_converges_in_the_relative_sup_norm(small):
    prob, p, x = small
    r = newton_krylov(prob, 1.5 * np.exp(-x**2), p, NewtonOptions(tol=1e-12))
    assert isinstance(r, NewtonResult) and isinstance(r, continuation.NewtonResult)
    assert r.converged and r.status == "converged" and r.residual_norm < 1e-12
    G = prob.residual(r.u, p)
    assert r.residual_norm == pytest.approx(np.max(np.abs(G)) / np.max(np.abs(r.u)), rel=1e-12)
    assert r.residual_norm == relative_sup_norm(G, r.u)
    with pytest.warns(DeprecationWarning, match="residual_norm"):
        assert r.residual == r.residual_norm        # the former name, deprecated
    assert r.n_newton == len(r.residual_norms) - 1 and 0 < r.n_newton <= 6 and r.n_krylov > 0
    assert np.max(r.u) > 1.0                               # the solitary wave, not zero


def test_collapse_to_zero_is_its_own_status(small):
    prob, p, x = small
    r = newton_krylov(prob, 0.01 * np.exp(-x**2), p)      # below the wave: Newton goes to u = 0
    assert r.status == "collapsed" and not r.converged
    assert "collapsed to the zero solution" in r.message and "collapse_ratio" in r.message
    assert np.max(np.abs(r.u)) <= 1e-6 * 0.01
    # the same start with the hook disabled (ratio ~ 0) ends at the zero solution instead
    z = newton_krylov(prob, 0.01 * np.exp(-x**2), p, NewtonOptions(collapse_ratio=1e-300, max_iter=3))
    assert z.status == "max_iter" and np.max(np.abs(z.u)) < 1e-8


def test_max_iter_and_every_status_is_known_to_solve_wave(small):
    prob, p, x = small
    r = newton_krylov(prob, 1.5 * np.exp(-x**2), p, NewtonOptions(max_iter=1, tol=1e-13))
    assert r.status == "max_iter" and "not converged in 1 iterations" in r.message
    assert set(STATUS_MESSAGES) <= set(STATUS)
    assert {s.value for s in continuation.NewtonStatus} - {"rejected"} <= set(STATUS_MESSAGES)


@pytest.mark.parametrize("kwargs,name", [
    ({"forcing": "ew"}, "forcing"), ({"line_search": 1}, "line_search"), ({"min_step": 2.0}, "min_step"),
    ({"precondition": "no"}, "precondition"), ({"collapse_ratio": 0.0}, "collapse_ratio")])
def test_bad_options_name_the_option(kwargs, name):
    with pytest.raises(ValueError, match=name):
        NewtonOptions(**kwargs)


def test_options_of_the_wrong_layer_are_refused(small):
    prob, p, x = small
    with pytest.raises(ValueError, match="options"):
        newton_krylov(prob, np.exp(-x**2), p, continuation.NewtonOptions())
