"""Newton–Krylov corrector, GMRES and the bordering preconditioner, check_jvp."""
import numpy as np
import pytest

from continuation import NewtonOptions, NewtonResult, check_jvp, newton
from continuation import _linalg
from continuation.examples import Bratu, Pitchfork
from continuation.newton import Arclength, bordered_jacobian


class Linear:
    """F = A u - p b with a fixed nonsymmetric A (exact solution u = p A^-1 b)."""

    def __init__(self, n=40, seed=1):
        rng = np.random.default_rng(seed)
        self.A = np.eye(n) * 4 + rng.standard_normal((n, n)) / np.sqrt(n)
        self.b = rng.standard_normal(n)

    def residual(self, u, p): return self.A @ u - p["p"] * self.b
    def jvp(self, u, p, v): return self.A @ v
    def dres_dp(self, u, p, name): return -self.b
    def inner(self, a, b): return float(np.dot(a, b))


@pytest.mark.parametrize("solver", ["gmres", "dense"])
def test_newton_linear_exact_in_one_step(solver):
    pb = Linear()
    r = newton(pb, np.zeros(40), {"p": 2.0}, NewtonOptions(linear_solver=solver, tol=1e-11, krylov_rtol=1e-14))
    assert isinstance(r, NewtonResult) and r.converged and r.status == "converged"
    np.testing.assert_allclose(r.u, 2.0 * np.linalg.solve(pb.A, pb.b), rtol=1e-11)
    assert r.n_newton == 1 and len(r.residual_norms) == 2
    assert (r.n_krylov > 0) == (solver == "gmres")


def test_newton_quadratic_convergence_on_bratu():
    r = newton(Bratu(200), np.zeros(200), {"lam": 3.0}, NewtonOptions(tol=1e-9))
    assert r.converged and r.n_newton <= 6
    q = r.residual_norms
    # quadratic: log r_{k+1} / log r_k -> 2 (once in the asymptotic regime)
    assert q[-1] < 1e-9 and q[-2] < 1e-3 and q[-1] < 10 * q[-2] ** 1.7


def test_newton_failure_is_reported_not_raised():
    class NoRoot:
        def residual(self, u, p): return u**2 + 1.0
        def jvp(self, u, p, v): return 2 * u * v
        def dres_dp(self, u, p, name): return np.zeros_like(u)
        def inner(self, a, b): return float(np.dot(a, b))

    r = newton(NoRoot(), np.array([0.3]), {"p": 0.0}, NewtonOptions(max_iter=8))
    assert not r.converged and r.status in ("max_iter", "diverged", "non_finite") and r.message
    with pytest.raises(ValueError, match="options"):
        newton(NoRoot(), np.array([0.3]), {"p": 0.0}, options={"tol": 1e-3})


def test_bordered_corrector_satisfies_constraint():
    pb = Pitchfork(3, 0.0)
    u0 = np.array([0.5, 0.125, 0.3125])
    u0[1:] = pb.a * 0.25
    du, dl = np.array([1.0, 0, 0]), 0.0
    con = Arclength(u0, 0.25, du, dl, 0.1, 0.5)
    r = newton(pb, u0 + 0.1 * du, {"p": 0.25}, NewtonOptions(tol=1e-12), param="p", constraint=con)
    assert r.converged
    assert abs(r.u[0] - (0.5 + 0.2)) < 1e-12          # 0.5 * (u0 - 0.5) = 0.1
    assert abs(r.params["p"] - 0.7**2) < 1e-12


def test_gmres_against_direct_and_bordering_preconditioner_exact():
    pb = Bratu(60)
    u = np.linspace(0, 1, 60) * (1 - np.linspace(0, 1, 60))
    p = {"lam": 2.0}
    A = bordered_jacobian(pb, u, p, "lam", np.sin(np.arange(60.0)), 0.7, 0.5)
    M = _linalg.dense_matrix(A)
    rhs = np.cos(np.arange(61.0))
    x, it, conv, rel = _linalg.gmres(A, rhs, 1e-12, 100, 30)
    np.testing.assert_allclose(x, np.linalg.solve(M, rhs), rtol=1e-9, atol=1e-12)
    assert conv and it <= 2                          # exact banded preconditioner + bordering
    z = A.psolve(rhs)
    np.testing.assert_allclose(M @ z, rhs, rtol=0, atol=1e-9 * np.abs(M).max())
    # unpreconditioned full GMRES still solves it (n iterations)
    A.psolve = lambda r: r
    x2, it2, conv2, _ = _linalg.gmres(A, rhs, 1e-10, 2000, 61)
    assert conv2 and it2 > it
    np.testing.assert_allclose(x2, x, rtol=1e-6, atol=1e-9)


def test_check_jvp_catches_wrong_derivatives():
    pb = Bratu(50)
    u = 0.3 * np.sin(np.pi * np.linspace(0, 1, 50))
    good = check_jvp(pb, u, {"lam": 1.5})
    assert good.ok(1e-7) and good.jvp_error < 1e-7 and good.dres_dp_errors["lam"] < 1e-7

    class Wrong(Bratu):
        def jvp(self, u, p, v):
            return super().jvp(u, p, v) * (1 + 1e-3)

        def dres_dp(self, u, p, name):
            return np.exp(u) + 1e-2

    bad = check_jvp(Wrong(50), u, {"lam": 1.5})
    assert bad.jvp_error > 1e-4 and bad.dres_dp_errors["lam"] > 1e-3 and not bad.ok(1e-6)
    with pytest.raises(ValueError, match="v must have shape"):
        check_jvp(pb, u, {"lam": 1.5}, v=np.ones(3))
