"""WaveProblem: the Problem protocol, exact jvp and dres_dp (central differences, dense Jacobian)."""
import numpy as np
import pytest

from continuation.protocol import Problem
from nanoptera.waves import WaveProblem, symbol
from nanoptera.waves.problem import BoxLengthProblem


def _central_dres_dp(prob, u, p, name, eps=1e-6):
    """dG/dp[name] by a central difference of the residual (the independent reference)."""
    q1, q2 = dict(p), dict(p)
    q1[name] += eps
    q2[name] -= eps
    return (prob.residual(u, q1) - prob.residual(u, q2)) / (2 * eps)


def _profile(prob, p):
    x = prob.grid(p)
    u = 1.6 * np.exp(-x ** 2 / 3) - 0.02 * np.cos(2.9 * x)  # has R < 0 parts (the kink of R_+)
    small = np.abs(u) < 1e-2  # keep grid values away from the kink so differences see one branch
    u[small] = np.where(u[small] >= 0, 1e-2, -1e-2)
    return u


@pytest.fixture(params=["follow", "fixed"])
def prob(request):
    if request.param == "follow":
        return WaveProblem(96, wavelengths=8, box_phase=0.37, backend="numpy")
    return WaveProblem(96, L=20.0, backend="numpy")


P = {"nu": 0.08, "c": 1.1}


def test_is_a_problem(prob):
    assert isinstance(prob, Problem)


def test_jvp_against_central_difference(prob):
    u = _profile(prob, P)
    v = np.random.default_rng(1).standard_normal(u.size)
    for eps in (1e-5, 1e-6):
        fd = (prob.residual(u + eps * v, P) - prob.residual(u - eps * v, P)) / (2 * eps)
        assert np.max(np.abs(fd - prob.jvp(u, P, v))) < 1e-6


def test_jvp_against_dense_jacobian(prob):
    u = _profile(prob, P)
    n = u.size
    eps = 1e-6
    J = np.empty((n, n))
    for i in range(n):
        e = np.zeros(n)
        e[i] = eps
        J[:, i] = (prob.residual(u + e, P) - prob.residual(u - e, P)) / (2 * eps)
    Jv = np.column_stack([prob.jvp(u, P, np.eye(n)[i]) for i in range(n)])
    assert np.max(np.abs(J - Jv)) < 1e-7
    # the jacobian_operator shortcut is the same operator
    op = prob.jacobian_operator(u, P)
    v = np.random.default_rng(2).standard_normal(n)
    assert np.allclose(op(v), J @ v, atol=1e-7)


@pytest.mark.parametrize("name", ["nu", "c"])
def test_dres_dp_against_central_difference(prob, name):
    u = _profile(prob, P)
    fd = _central_dres_dp(prob, u, P, name)
    an = prob.dres_dp(u, P, name)
    assert np.max(np.abs(fd - an)) < 1e-7 * max(1.0, np.max(np.abs(an)))


def test_box_follows_tail():
    prob = WaveProblem(96, wavelengths=8, box_phase=0.37)
    for p in ({"nu": 0.05, "c": 1.0}, {"nu": 0.2, "c": 1.4}):
        assert prob.L(p) * symbol.k0(p["nu"], p["c"]) / (2 * np.pi) == pytest.approx(8.37, rel=1e-14)
    with pytest.raises(ValueError, match="nu"):
        prob.L({"nu": 0.0, "c": 1.0})


@pytest.mark.parametrize("name", ["nu", "c"])
def test_dL_dp_against_central_difference(prob, name):
    eps = 1e-6
    q1, q2 = dict(P), dict(P)
    q1[name] += eps
    q2[name] -= eps
    fd = (prob.L(q1) - prob.L(q2)) / (2 * eps)
    assert prob.dL_dp(P, name) == pytest.approx(fd, rel=1e-7, abs=1e-12)


def test_inner_is_mean_over_full_box():
    prob = WaveProblem(64, L=20.0)
    a = np.random.default_rng(3).standard_normal(33)
    full = np.concatenate([a[:0:-1], a[:-1]])
    assert prob.inner(a, a) == pytest.approx(np.mean(full ** 2), rel=1e-13)


def test_bad_construction():
    with pytest.raises(ValueError, match="n_points"):
        WaveProblem(63, L=20.0)
    with pytest.raises(ValueError, match="exactly one"):
        WaveProblem(64)
    with pytest.raises(ValueError, match="name"):
        WaveProblem(64, L=20.0).dres_dp(np.zeros(33), P, "L")


def test_symbol_residue_and_antiresonance():
    nu, c = 0.07, 1.2
    k0 = symbol.k0(nu, c)
    r = symbol.pole_residue(nu, c)
    for d in (1e-5, -1e-5):
        assert symbol.multiplier(k0 + d, nu, c) * d == pytest.approx(r, rel=1e-3)
    nu1 = symbol.nu_antiresonance(1, 1.0)
    assert symbol.k0(nu1, 1.0) == pytest.approx(2 * np.pi, rel=1e-14)
    assert symbol.pole_residue(nu1, 1.0) < 1e-30
    # S has no pole where M_R vanishes (nu c^2 k^2 = 1)
    kz = 1 / np.sqrt(nu) / c
    assert abs(symbol.multiplier(kz, nu, c)) < 1e-14 and np.isfinite(symbol.multiplier_S(kz, nu, c))


@pytest.mark.parametrize("name", ["nu", "c", "box_scale"])
def test_box_length_problem_dres_dp_against_central_difference(name):
    prob = BoxLengthProblem(96, 20.0, backend="numpy")
    p = dict(P, box_scale=1.07)
    u = _profile(prob, p)
    fd = _central_dres_dp(prob, u, p, name)
    an = prob.dres_dp(u, p, name)
    assert np.max(np.abs(an)) > 1e-3  # not a vacuous comparison
    assert np.max(np.abs(fd - an)) < 1e-7 * max(1.0, np.max(np.abs(an)))


def test_box_length_problem_geometry():
    prob = BoxLengthProblem(96, 20.0, backend="numpy")
    assert isinstance(prob, Problem)
    p = dict(P, box_scale=1.25)
    assert prob.L(p) == 25.0 and prob.grid(p)[1] == pytest.approx(25.0 / 96, rel=1e-15)
    fixed = WaveProblem(96, L=25.0, backend="numpy")
    u = _profile(fixed, P)
    assert np.array_equal(prob.residual(u, p), fixed.residual(u, P))
    with pytest.raises(ValueError, match="box_scale"):
        prob.L(dict(P, box_scale=0.0))
