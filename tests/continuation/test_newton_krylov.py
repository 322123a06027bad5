"""The one Newton–Krylov solver (continuation.NewtonKrylov): convergence order measured from the
residual history, every failure status with its message, option validation, and the two
front ends (continuation.newton, nanoptera.waves.newton_krylov) being the same solver."""
import dataclasses
import math

import numpy as np
import pytest

from continuation import NewtonKrylov, NewtonOptions, NewtonResult, NewtonStatus, Status, newton
from continuation.examples import Bratu


class Cubic:
    """F(u) = A (u - u*) + (u^3 - u*^3): known root u*, Jacobian A + 3 diag(u^2)."""

    def __init__(self, n=30, seed=3):
        rng = np.random.default_rng(seed)
        self.A = np.eye(n) * 3 + rng.standard_normal((n, n)) / np.sqrt(n)
        self.star = rng.uniform(0.5, 1.5, n)

    def residual(self, u, p): return self.A @ (u - self.star) + u**3 - self.star**3
    def jvp(self, u, p, v): return self.A @ v + 3 * u**2 * v
    def dres_dp(self, u, p, name): return np.zeros_like(u)
    def inner(self, a, b): return float(np.dot(a, b))


class Scalar:
    """A one-unknown problem from a function and its derivative."""

    def __init__(self, f, df):
        self.f, self.df = f, df

    def residual(self, u, p): return self.f(u)
    def jvp(self, u, p, v): return self.df(u) * v
    def dres_dp(self, u, p, name): return np.zeros_like(u)
    def inner(self, a, b): return float(np.dot(a, b))


def orders(r, floor=1e-13):
    """Convergence orders log(r_{k+1}/r_k) / log(r_k/r_{k-1}) above the roundoff floor."""
    r = [x for x in r if x > floor]
    return [math.log(r[k + 1] / r[k]) / math.log(r[k] / r[k - 1]) for k in range(1, len(r) - 1)]


@pytest.mark.parametrize("method,solver", [
    (NewtonKrylov(), "dense"),
    (NewtonKrylov(), "gmres"),
    (NewtonKrylov(forcing="eisenstat-walker", line_search=True), "gmres"),
])
def test_quadratic_convergence_order_from_the_residual_history(method, solver):
    pb = Cubic()
    opts = NewtonOptions(tol=1e-13, max_iter=20, linear_solver=solver,
                         krylov_rtol=1e-1 if method.forcing == "eisenstat-walker" else 1e-14)
    r = method.solve(pb, pb.star + 0.4, {}, opts)
    assert r.converged and r.status == "converged" and r.status is NewtonStatus.CONVERGED
    np.testing.assert_allclose(r.u, pb.star, rtol=1e-12)
    q = orders(r.residual_norms)
    assert len(q) >= 2
    assert 1.7 < q[-1] < 2.6, (q, r.residual_norms)      # quadratic in the asymptotic regime
    assert r.n_newton == len(r.residual_norms) - 1 and r.wall_s > 0
    assert (r.n_krylov > 0) == (solver == "gmres")


def test_fixed_loose_forcing_is_only_linear_and_eisenstat_walker_repairs_it():
    pb = Cubic()
    loose = NewtonOptions(tol=1e-12, max_iter=40, krylov_rtol=0.3)
    fixed = NewtonKrylov().solve(pb, pb.star + 0.4, {}, loose)
    ew = NewtonKrylov(forcing="eisenstat-walker").solve(pb, pb.star + 0.4, {}, loose)
    assert fixed.converged and ew.converged
    assert max(orders(fixed.residual_norms)[-3:]) < 1.4     # eta = 0.3 each step: linear
    assert orders(ew.residual_norms)[-1] > 1.7
    assert ew.n_newton < fixed.n_newton


def test_eisenstat_walker_saves_gmres_iterations_on_bratu():
    pb = Bratu(400, exact_preconditioner=False)               # frozen Laplacian: GMRES works
    u0 = np.zeros(400)
    tight = newton(pb, u0, {"lam": 3.0}, NewtonOptions(tol=1e-9, krylov_rtol=1e-12))
    ew = newton(pb, u0, {"lam": 3.0}, NewtonOptions(tol=1e-9, krylov_rtol=1e-1),
                method=NewtonKrylov(forcing="eisenstat-walker"))
    assert tight.converged and ew.converged
    np.testing.assert_allclose(ew.u, tight.u, rtol=0, atol=1e-9)
    assert ew.n_krylov < tight.n_krylov and ew.n_newton <= tight.n_newton + 2


def test_max_iter_status_and_message():
    # double root: Newton converges only linearly (halving), so 5 steps cannot reach 1e-10
    r = newton(Scalar(lambda u: u**2, lambda u: 2 * u), np.array([1.0]), {},
               NewtonOptions(tol=1e-10, max_iter=5, linear_solver="dense"))
    assert r.status == "max_iter" and not r.converged and r.n_newton == 5
    assert "not converged in 5 iterations" in r.message and "tol 1e-10" in r.message
    np.testing.assert_allclose(r.residual_norms, 0.25 ** np.arange(6))


def test_diverged_status_and_message():
    # F = atan(u): from |u0| > 1.39 full Newton steps grow without bound (3 -> -9.5 -> 124),
    # |F| from 1.249 to 1.563 > 1.2 x 1.249 at the second iterate
    r = newton(Scalar(np.arctan, lambda u: 1 / (1 + u**2)), np.array([3.0]), {},
               NewtonOptions(max_iter=30, linear_solver="dense", divergence_factor=1.2))
    assert r.status == "diverged" and not r.converged and r.n_newton == 2 and r.u[0] > 100
    assert r.message.startswith("diverged: residual 1.56 > 1.2 x 1.25")
    # ... and the line search turns the same start into convergence
    ok = NewtonKrylov(line_search=True).solve(
        Scalar(np.arctan, lambda u: 1 / (1 + u**2)), np.array([3.0]), {},
        NewtonOptions(max_iter=30, linear_solver="dense", divergence_factor=1.2))
    assert ok.converged and abs(ok.u[0]) < 1e-10


def test_line_search_failure_status_and_message():
    # F = u^2 + 1 has no real root; from u = 0.3 the steps 1 and 1/2 both raise |F|
    pb = Scalar(lambda u: u**2 + 1, lambda u: 2 * u)
    r = NewtonKrylov(line_search=True, min_step=0.3).solve(
        pb, np.array([0.3]), {}, NewtonOptions(linear_solver="dense"))
    assert r.status == "line_search_failed" and not r.converged
    assert "line search" in r.message and "min_step 0.3" in r.message
    assert r.u[0] == 0.3 and r.n_newton == 1                   # iterate unchanged
    assert list(r.residual_norms) == [1.09, 1.09]


@pytest.mark.filterwarnings("ignore::scipy.linalg.LinAlgWarning")   # the singular case
def test_non_finite_status_and_messages():
    log = Scalar(lambda u: np.log(u) - 1.0, lambda u: 1.0 / u)   # root e; u0 = 10 overshoots to < 0
    with np.errstate(invalid="ignore"):
        r = newton(log, np.array([10.0]), {}, NewtonOptions(linear_solver="dense"))
        assert r.status == "non_finite" and r.message == "non-finite residual" and r.n_newton == 1
        ok = NewtonKrylov(line_search=True).solve(log, np.array([10.0]), {},
                                                  NewtonOptions(linear_solver="dense"))
    assert ok.converged and abs(ok.u[0] - math.e) < 1e-12       # backtracking keeps u > 0

    def raising(u):
        if u[0] <= 0:
            raise FloatingPointError("log of a non-positive number")
        return np.log(u) - 1.0

    r = newton(Scalar(raising, lambda u: 1.0 / u), np.array([10.0]), {},
               NewtonOptions(linear_solver="dense"))
    assert r.status == "non_finite" and "FloatingPointError: log of a non-positive" in r.message
    # a singular Jacobian gives non-finite linear-solve values
    r = newton(Scalar(lambda u: u**2 - 1, lambda u: 2 * u), np.array([0.0]), {},
               NewtonOptions(linear_solver="dense"))
    assert r.status == "non_finite" and "linear solve" in r.message and r.n_newton == 0


def test_reject_hook_status_and_message():
    # F = u^3 - u: from u0 = 0.2 Newton goes to the root 0, which the hook refuses
    pb = Scalar(lambda u: u**3 - u, lambda u: 3 * u**2 - 1)
    seen = []

    def near_zero(u, p):
        seen.append(float(u[0]))
        return f"|u| = {abs(u[0]):.1e} < 1e-3" if abs(u[0]) < 1e-3 else None

    opts = NewtonOptions(tol=1e-14, linear_solver="dense")
    free = newton(pb, np.array([0.2]), {}, opts)
    assert free.converged and abs(free.u[0]) < 1e-14
    r = newton(pb, np.array([0.2]), {}, opts, method=NewtonKrylov(reject=near_zero))
    assert r.status == "rejected" and r.status is NewtonStatus.REJECTED and not r.converged
    assert r.message.startswith(f"iterate {r.n_newton} rejected: |u| = ") and abs(r.u[0]) < 1e-3
    assert seen[0] == 0.2 and len(seen) == r.n_newton + 1          # every iterate, first included
    named = newton(pb, np.array([0.2]), {}, opts,
                   method=NewtonKrylov(reject=near_zero, reject_status="collapsed"))
    assert named.status == "collapsed" and named.n_newton == r.n_newton
    # the hook sees every accepted iterate, the converged one included: a full step onto a
    # refused root is rejected, not "converged" (with and without the line search)
    lin = Scalar(lambda u: 2 * u, lambda u: 2 + 0 * u)       # one Newton step lands on 0 exactly
    for ls in (False, True):
        hit = NewtonKrylov(reject=near_zero, line_search=ls).solve(lin, np.array([1.0]), {}, opts)
        assert hit.u[0] == 0.0 and hit.status == "rejected" and not hit.converged, hit.message
        assert hit.n_newton == 1 and hit.message.startswith("iterate 1 rejected")
    # ... also when convergence comes from the step criterion (a residual floor of 1e-9 > tol:
    # F = 2u +- 1e-9, steps of 1.5e-9 < step_tol); the hook refuses any iterate but the first
    floor = Scalar(lambda u: 2 * u + np.where(u > 0, 1e-9, -1e-9), lambda u: 2 + 0 * u)
    o = NewtonOptions(tol=1e-12, linear_solver="dense", step_tol=1e-6)
    free = NewtonKrylov(reject=lambda u, p: None).solve(floor, np.array([1e-9]), {}, o)
    assert free.converged and "step criterion" in free.message and free.n_newton == 1
    moved = NewtonKrylov(reject=lambda u, p: "moved" if u[0] != 1e-9 else None).solve(
        floor, np.array([1e-9]), {}, o)
    assert moved.status == "rejected" and moved.message == "iterate 1 rejected: moved"


def test_custom_norm_is_the_convergence_criterion():
    pb = Cubic()
    sup = lambda F, u: float(np.max(np.abs(F))) / float(np.max(np.abs(u)))  # noqa: E731
    r = newton(pb, pb.star + 0.4, {}, NewtonOptions(tol=1e-6, krylov_rtol=1e-12),
               method=NewtonKrylov(norm=sup))
    assert r.converged
    assert r.residual_norms[-1] == pytest.approx(sup(pb.residual(r.u, {}), r.u), rel=1e-12)
    assert r.residual_norms[-1] <= 1e-6 < r.residual_norms[-2]


def test_status_is_a_string():
    r = newton(Scalar(lambda u: u**2, lambda u: 2 * u), np.array([1.0]), {},
               NewtonOptions(tol=1e-10, max_iter=3, linear_solver="dense"))
    assert isinstance(r.status, str) and str(r.status) == "max_iter" and f"{r.status}" == "max_iter"
    assert repr(r.status) == "'max_iter'" and {"max_iter": 1}[r.status] == 1
    assert r.status == NewtonStatus.MAX_ITER and r.status != 1  # names, not integer codes


def test_front_ends_are_one_solver():
    pb = Bratu(100)
    opts = NewtonOptions(tol=1e-10)
    a = newton(pb, np.zeros(100), {"lam": 2.0}, opts)
    b = NewtonKrylov().solve(pb, np.zeros(100), {"lam": 2.0}, opts)
    assert type(a) is NewtonResult and a.status == b.status and a.n_krylov == b.n_krylov
    np.testing.assert_array_equal(a.residual_norms, b.residual_norms)
    waves = pytest.importorskip("nanoptera.waves")
    assert waves.NewtonResult is NewtonResult


@pytest.mark.parametrize("kwargs,name", [
    ({"forcing": "newton"}, "forcing"),
    ({"line_search": "yes"}, "line_search"),
    ({"min_step": 0.0}, "min_step"),
    ({"min_step": 1.0}, "min_step"),
    ({"min_step": "half"}, "min_step"),
    ({"norm": 2}, "norm"),
    ({"reject": "zero"}, "reject"),
    ({"reject_status": "converged"}, "reject_status"),
    ({"reject_status": "not a name"}, "reject_status"),
    ({"precondition": 1}, "precondition"),
    ({"verify_krylov": None}, "verify_krylov"),
])
def test_bad_options_name_the_option(kwargs, name):
    with pytest.raises(ValueError, match=name):
        NewtonKrylov(**kwargs)
    with pytest.raises(ValueError, match=name):
        dataclasses.replace(NewtonKrylov(), **kwargs)


def test_bad_arguments_of_solve_name_them():
    pb = Cubic()
    with pytest.raises(ValueError, match="options"):
        NewtonKrylov().solve(pb, pb.star, {}, {"tol": 1e-3})
    with pytest.raises(ValueError, match="method"):
        newton(pb, pb.star, {}, method="eisenstat-walker")
    with pytest.raises(ValueError, match="param"):
        from continuation.newton import Arclength
        newton(pb, pb.star, {"a": 1.0}, param="b", constraint=Arclength(pb.star, 0.0, pb.star, 1.0, 0.1))
    for bad in (-1, 1.5, True, 11):          # an int in [0, max_iter = 10]
        with pytest.raises(ValueError, match="min_iter"):
            NewtonKrylov().solve(pb, pb.star, {}, NewtonOptions(max_iter=10), min_iter=bad)
    with pytest.raises(ValueError, match="constraint"):
        newton(pb, pb.star, {"a": 1.0}, param="a", constraint=(pb.star, 0.0, pb.star, 1.0, 0.1))


def test_continuation_runs_with_an_eisenstat_walker_corrector():
    from continuation import ContinuationOptions, PseudoArclength, continuation

    pb = Bratu(200, exact_preconditioner=False)

    def run(corrector, krylov_rtol):
        opts = ContinuationOptions(ds=0.1, ds_max=0.5, max_steps=200, p_min=1.0, p_max=4.0,
                                   detect_branch_points=False,
                                   newton=NewtonOptions(tol=1e-9, krylov_rtol=krylov_rtol,
                                                        krylov_maxiter=400, krylov_restart=100))
        return continuation(pb, np.zeros(200), {"lam": 1.0}, "lam",
                            algorithm=PseudoArclength(corrector=corrector), options=opts)

    tight = run(None, 1e-12)
    ew = run(NewtonKrylov(forcing="eisenstat-walker"), 1e-2)
    assert tight.status == ew.status == Status.P_BOUND and len(tight.folds) == len(ew.folds) == 1
    assert abs(ew.folds[0].param("lam") - tight.folds[0].param("lam")) < 1e-10
    assert ew.info["krylov_total"] < 0.6 * tight.info["krylov_total"]
    with pytest.raises(ValueError, match="corrector"):
        PseudoArclength(corrector="eisenstat-walker")
