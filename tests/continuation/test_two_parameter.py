"""Two-parameter continuation: the fold curve of the cusp x^3 - mu x - lam = 0 against its
closed form 27 lam^2 = 4 mu^3, the cusp as a fold of the fold curve, and event curves (a
crossing line; loci of minima against closed forms and an independent dense solve)."""
import dataclasses

import numpy as np
import pytest

from continuation import (ContinuationOptions, Event, EventCurveProblem, FoldProblem,
                          NewtonOptions, Status, continuation, continue_event, continue_fold)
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
    np.testing.assert_allclose(cusp.dres_dp(Uc, {"mu": 1.1}, "mu"), [-0.7, -1.3, 0.0], rtol=0, atol=1e-9)


def test_event_curve_crossing_is_a_line():
    """x = 1/2 on x^3 - mu x - lam = 0 is the line lam = 1/8 - mu/2."""
    ev = Event("x_half", lambda u, p: u[0], level=0.5)
    br = continuation(Cusp(), [-1.2], {"lam": -1.0, "mu": 1.0}, "lam", options=OPTS, events=[ev])
    pt = br.special("event", "x_half")[0]
    assert abs(pt.param("lam") - (0.125 - 0.5 * 1.0)) < 1e-10
    o = ContinuationOptions(ds=0.05, ds_max=0.1, max_steps=40, p_min=0.0, p_max=2.0, newton=NOPT)
    curve = continue_event(Cusp(), pt, ev, "lam", "mu", options=o)
    assert curve.status == Status.P_BOUND, curve.message
    np.testing.assert_allclose(curve["lam"], 0.125 - 0.5 * curve["mu"], rtol=0, atol=1e-10)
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
    np.testing.assert_allclose(curve["lam"], mu**3 - mu**2, rtol=0, atol=1e-10)   # achieved 3e-13


class Bratu2(Bratu):
    """Bratu with a second parameter: ``u'' + lam e^u + mu u = 0``."""

    def residual(self, u, p):
        return super().residual(u, p) + p["mu"] * u

    def jvp(self, u, p, v):
        return super().jvp(u, p, v) + p["mu"] * v

    def dres_dp(self, u, p, name):
        return u.copy() if name == "mu" else np.exp(u)

    def jacobian_diagonal(self, u, p):
        return p["lam"] * np.exp(u) + p["mu"]


N2, MID = 21, 10


def bratu2_fn(u, p):
    """exp(u_m) - e^(1 + mu) u_m: along a lam-branch (u_m increasing) its minimum is u_m = 1 + mu."""
    return np.exp(u[MID]) - np.exp(1.0 + p["mu"]) * u[MID]


def bratu2_dense_reference(mu, u, lam):
    """(u, lam) with F(u, lam; mu) = 0 and u_m = 1 + mu by a dense Newton solve (no tangent, no
    event machinery), from the guess (u, lam)."""
    pb = Bratu2(N2)
    D2 = (np.diag(-2 * np.ones(N2)) + np.diag(np.ones(N2 - 1), 1)
          + np.diag(np.ones(N2 - 1), -1)) / pb.h**2
    u = np.array(u, dtype=float)
    for _ in range(30):
        R = np.concatenate([D2 @ u + lam * np.exp(u) + mu * u, [u[MID] - 1.0 - mu]])
        K = np.zeros((N2 + 1, N2 + 1))
        K[:N2, :N2] = D2 + np.diag(lam * np.exp(u) + mu)
        K[:N2, N2], K[N2, MID] = np.exp(u), 1.0
        d = np.linalg.solve(K, -R)
        u, lam = u + d[:N2], lam + d[N2]
        if np.max(np.abs(d)) < 1e-14:
            break
    return u, lam


@pytest.mark.parametrize("complex_ok", [True, False])
def test_event_curve_minimum_against_dense_reference(complex_ok):
    """The locus of minima of exp(u_m) - e^(1+mu) u_m along lam-branches of Bratu2 is the curve
    u_m = 1 + mu on F = 0; each point of the continued curve against a dense Newton solve of
    that (independent) system, with the complex step and (fn casting to float) without it."""
    fn = bratu2_fn if complex_ok else (lambda u, p: float(bratu2_fn(u, p)))
    ev = Event("um", fn, kind="minimum")
    pb = Bratu2(N2, exact_preconditioner=False)
    o = ContinuationOptions(ds=0.2, ds_max=0.5, max_steps=50, p_min=0.0, p_max=4.0, newton=NOPT)
    br = continuation(pb, np.zeros(N2), {"lam": 0.0, "mu": 0.0}, "lam", options=o, events=[ev])
    pt = br.special("event", "um")[0]
    oc = ContinuationOptions(ds=0.02, ds_max=0.05, max_steps=20, p_min=0.0, p_max=0.1, newton=NOPT)
    curve = continue_event(pb, pt, ev, "lam", "mu", options=oc)
    assert curve.status == Status.P_BOUND, curve.message
    assert curve.info["event_derivative"] == ("complex-step" if complex_ok else "difference")
    ext = EventCurveProblem(pb, ev, "lam")
    for i in range(len(curve)):
        u, lam = ext.split(curve.solution(i))
        u_ref, lam_ref = bratu2_dense_reference(curve["mu"][i], u, lam)
        # achieved 2e-13 in both modes (the nested-GMRES system of before: 2e-11)
        assert abs(lam - lam_ref) < 1e-11 and np.max(np.abs(u - u_ref)) < 1e-11
        t_u, t_p = ext.tangent(curve.solution(i))     # a unit tangent of the lam-branch
        assert abs(pb.inner(t_u, t_u) + t_p**2 - 1.0) < 1e-10


@pytest.mark.parametrize("complex_ok", [True, False])
def test_event_curve_problem_jacobian_against_exact(complex_ok):
    """EventCurveProblem's jvp and dres_dp against the exact Jacobian of (E1)-(E4) for Bratu2 with
    fn = exp(u_m) - e^(1+mu) u_m, and its cost: 4 jvp and at most 2 fn calls per product (the
    old system spent two inner GMRES solves per product)."""
    calls = {"jvp": 0, "fn": 0}

    class Counted(Bratu2):
        def jvp(self, u, p, v):
            calls["jvp"] += 1
            return super().jvp(u, p, v)

    def fn(u, p):
        calls["fn"] += 1
        return bratu2_fn(u, p) if complex_ok else float(bratu2_fn(u, p))

    n, pb = N2, Counted(N2)
    h, x = pb.h, pb.h * np.arange(1, N2 + 1)
    u, lam, mu = 1.1 * np.sin(np.pi * x), 3.2, 0.05
    t_u, t_p = np.sin(np.pi * x) + 0.2 * x, 0.3
    nt = np.sqrt(h * t_u @ t_u + t_p**2)
    t_u, t_p = t_u / nt, t_p / nt
    ext = EventCurveProblem(pb, Event("um", fn, kind="minimum"), "lam")
    U, p = ext.join(u, lam, t_u, t_p), {"mu": mu}
    D2 = (np.diag(-2 * np.ones(n)) + np.diag(np.ones(n - 1), 1) + np.diag(np.ones(n - 1), -1)) / h**2
    e = np.exp(u)
    J = D2 + np.diag(lam * e + mu)
    em = np.zeros(n)
    em[MID] = 1.0
    dphi, d2phi = np.exp(u[MID]) - np.exp(1 + mu), np.exp(u[MID])
    K = np.zeros((2 * n + 2, 2 * n + 2))          # unknowns (u, t_u, t_p, lam), rows (E1)-(E4)
    K[:n, :n], K[:n, -1] = J, e
    K[n:2 * n, :n] = np.diag(lam * e * t_u + e * t_p)
    K[n:2 * n, n:2 * n], K[n:2 * n, 2 * n], K[n:2 * n, -1] = J, e, e * t_u
    K[2 * n, n:2 * n], K[2 * n, 2 * n] = h * t_u, t_p
    K[-1, :n], K[-1, n:2 * n] = d2phi * t_u[MID] * em, dphi * em
    w = ext.tangent_scale                          # the tangent is stored times w
    scale = np.concatenate([np.ones(n), np.full(n + 1, 1 / w), [1.0]])
    ext.residual(U, p)                             # decides the complex step (one probe)
    assert ext.complex_step is complex_ok
    ext.jvp(U, p, np.ones(2 * n + 2))              # per-point data (cached)
    # the event row is divided by gamma, the size of its Jacobian row: between a twentieth of
    # and the dual norm of the exact row in the metric of inner (h on the u blocks, 1 on scalars)
    gam = ext.row_scale
    weights = np.concatenate([np.full(2 * n, h), [1.0, 1.0]])
    dual = np.sqrt(np.sum((K[-1] * scale) ** 2 / weights))
    assert 0.05 * dual < gam <= dual * (1 + 1e-4), (gam, dual)
    K[-1] /= gam
    # the g row: differences of step 1e-3 along t (O(h^2), a Jacobian error that only slows
    # Newton; achieved 1.2e-5 relative in both modes)
    rtol_g = 1e-4
    for V in np.random.default_rng(1).standard_normal((3, 2 * n + 2)):
        calls["jvp"] = calls["fn"] = 0
        got, exact = ext.jvp(U, p, V), K @ (scale * V)
        assert calls["jvp"] == 4 and calls["fn"] <= 2
        assert np.linalg.norm(got[:-1] - exact[:-1]) < 1e-7 * np.linalg.norm(exact[:-1])
        assert abs(got[-1] - exact[-1]) < rtol_g * np.abs(K[-1]).sum() * np.abs(scale * V).max()
    R = ext.residual(U, p)
    np.testing.assert_allclose(R[:n], D2 @ u + lam * e + mu * u, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(R[n:2 * n], J @ t_u + e * t_p, rtol=1e-12, atol=1e-9)
    assert abs(R[2 * n]) < 1e-13
    assert abs(R[-1] * gam - dphi * t_u[MID]) < (1e-14 if complex_ok else 1e-11)
    Fmu = ext.dres_dp(U, p, "mu")                  # (u, t_u, 0, -e^(1+mu) t_u[m])
    np.testing.assert_allclose(Fmu[:n], u, rtol=1e-12)
    np.testing.assert_allclose(Fmu[n:2 * n], t_u, rtol=1e-7)
    assert abs(Fmu[-1] * gam + np.exp(1 + mu) * t_u[MID]) < 1e-7


def test_event_curve_problem_options_rejected():
    ev = Event("x", lambda u, p: u[0] ** 2, kind="minimum")
    for kw, match in [({"derivative": "exact"}, "derivative must be one of"),
                      ({"g_step": 0.5}, "g_step must be in"), ({"eps": 0.0}, "eps must be in"),
                      ({"tangent_scale": 2.0}, "tangent_scale must be in"),
                      ({"newton_options": {}}, "newton_options must be a NewtonOptions")]:
        with pytest.raises(ValueError, match=match):
            EventCurveProblem(Cusp(), ev, "lam", **kw)
    strict = EventCurveProblem(Cusp(), Event("x", lambda u, p: float(u[0]) ** 2, kind="minimum"),
                               "lam", derivative="complex-step")
    with pytest.raises(ValueError, match="does not take a complex step"):
        strict.residual(strict.join([1.0], 0.0, [0.6], 0.8), {"mu": 1.0})
    with pytest.raises(ValueError, match="no tangent unknowns"):
        EventCurveProblem(Cusp(), Event("x", lambda u, p: u[0]), "lam").tangent(np.zeros(2))


def test_event_curve_problem_is_the_class_of_the_event_kind():
    """EventCurveProblem(...) makes the curve class of the event's kind; a class given an event
    of the other kind refuses it; the crossing kind has U = (u, lam), the extremum kinds
    U = (u, w t_u, w t_p, lam)."""
    from continuation import CrossingCurveProblem, ExtremumCurveProblem
    cross, ext = Event("x", lambda u, p: u[0]), Event("m", lambda u, p: u[0] ** 2, kind="minimum")
    a, b = EventCurveProblem(Cusp(), cross, "lam"), EventCurveProblem(Cusp(), ext, "lam")
    assert type(a) is CrossingCurveProblem and type(b) is ExtremumCurveProblem
    assert isinstance(a, EventCurveProblem) and isinstance(b, EventCurveProblem)
    assert a.start([1.0], {"lam": 0.5}).size == 2
    assert b.start([1.0], {"lam": 0.5}, [0.6], 0.8).size == 4
    with pytest.raises(ValueError, match="event must be of a kind"):
        CrossingCurveProblem(Cusp(), ext, "lam")
    with pytest.raises(ValueError, match="event must be of a kind"):
        ExtremumCurveProblem(Cusp(), cross, "lam")
    with pytest.raises(ValueError, match="event must be an Event"):
        EventCurveProblem(Cusp(), "x", "lam")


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


def test_two_parameter_options_rejected_by_name():
    """FoldProblem's eps and phi_ref, and continue_fold / continue_event's options and algorithm,
    raise ValueError naming them (before any work)."""
    fold = cusp_folds().folds[0]
    for kw, match in [({"eps": 0.0}, "eps must be in"), ({"eps": "small"}, "eps must be"),
                      ({"phi_ref": np.zeros(1)}, "phi_ref"),
                      ({"phi_ref": np.array([np.nan])}, "phi_ref")]:
        args = dict(phi_ref=fold.tangent_u)
        args.update(kw)
        with pytest.raises(ValueError, match=match):
            FoldProblem(Cusp(), "lam", **args)
    ev = Event("x_half", lambda u, p: u[0], level=0.5)
    for f, args in [(continue_fold, (fold, "lam", "mu")), (continue_event, (fold, ev, "lam", "mu"))]:
        with pytest.raises(ValueError, match="options must be a ContinuationOptions"):
            f(Cusp(), *args, options={"ds": 0.1})
        with pytest.raises(ValueError, match="algorithm must be"):
            f(Cusp(), *args, algorithm="arclength")
    with pytest.raises(ValueError, match="event must be an Event"):
        continue_event(Cusp(), fold, "x_half", "lam", "mu", options=OPTS)


@pytest.mark.parametrize("complex_ok", [True, False])
def test_event_curve_minimum_is_scale_invariant(complex_ok):
    """The cusp is homogeneous: u = s x, mu = s^2 M, lam = s^3 L maps x^3 - M x - L = 0 onto
    itself. The minimum of fn = e^(u/s) - e^(mu/s^2) u/s along lam-branches lies on x = M, i.e.
    L = M^3 - M^2. At s = 1e-2 every difference step must scale with the point: steps floored at
    1 (absolute below |x| = 1) gave 1.1e-5 in L with the difference and failed the complex-step
    probe (its reference difference was as wrong); at s = 1 the same test gives 5e-12."""
    s, M0, x0 = 1e-2, 1.2, 1.6

    def g(u, p):
        return np.exp(u[0] / s) - np.exp(p["mu"] / s**2) * (u[0] / s)

    ev = Event("closest", g if complex_ok else (lambda u, p: float(g(u, p))), kind="minimum")
    nopt = NewtonOptions(tol=1e-12 * s**3, krylov_rtol=1e-12)
    o = ContinuationOptions(ds=-0.05 * s, ds_min=1e-8 * s, ds_max=0.1 * s, max_steps=80,
                            p_min=-2.0 * s**3, p_max=3.0 * s**3, newton=nopt)
    br = continuation(Cusp(), [s * x0], {"lam": s**3 * (x0**3 - M0 * x0), "mu": s**2 * M0},
                      "lam", options=o, events=[ev])
    pt = br.special("event", "closest")[0]
    oc = dataclasses.replace(o, ds=0.05 * s**2, ds_max=0.1 * s**2, p_min=s**2, p_max=1.5 * s**2,
                             max_steps=10)
    curve = continue_event(Cusp(), pt, ev, "lam", "mu", options=oc)
    assert curve.success and len(curve) == 11, curve.message
    assert curve.info["event_derivative"] == ("complex-step" if complex_ok else "difference")
    M = curve["mu"] / s**2
    assert M[-1] - M[0] > 0.01
    np.testing.assert_allclose(curve["lam"] / s**3, M**3 - M**2, rtol=0, atol=1e-10)


def test_continue_event_passes_the_curve_options_on():
    """continue_event's eps, g_step, tangent_scale and derivative reach EventCurveProblem (checked
    there by name); derivative="difference" is honoured for an fn that takes the complex step."""
    ev = Event("closest", lambda u, p: (u[0] - p["mu"]) ** 2, kind="minimum")
    o = ContinuationOptions(ds=-0.05, ds_max=0.1, max_steps=80, p_min=-2.0, p_max=3.0, newton=NOPT)
    pt = continuation(Cusp(), [1.6], {"lam": 1.6**3 - 1.2 * 1.6, "mu": 1.2}, "lam", options=o,
                      events=[ev]).special("event", "closest")[0]
    for kw, match in [({"tangent_scale": 0.0}, "tangent_scale"), ({"g_step": 1.0}, "g_step"),
                      ({"eps": -1.0}, "eps"), ({"derivative": "exact"}, "derivative")]:
        with pytest.raises(ValueError, match=match):
            continue_event(Cusp(), pt, ev, "lam", "mu", options=o, **kw)
    oc = dataclasses.replace(o, ds=0.05, p_min=1.0, p_max=1.5, max_steps=30)
    curve = continue_event(Cusp(), pt, ev, "lam", "mu", options=oc, derivative="difference",
                           tangent_scale=0.5)
    assert curve.info["event_derivative"] == "difference" and curve.status == Status.P_BOUND
    mu = curve["mu"]
    np.testing.assert_allclose(curve["lam"], mu**3 - mu**2, rtol=0, atol=1e-10)
    t_u, t_p = EventCurveProblem(Cusp(), ev, "lam", tangent_scale=0.5).tangent(curve.solution(-1))
    assert abs(t_u[0] ** 2 + t_p**2 - 1) < 1e-10        # stored times 0.5, read back unit


@pytest.mark.parametrize("variant", ["abs", "sign", "vdot"])
def test_non_analytic_fn_is_not_complex_stepped(variant):
    """fn built from non-analytic operations (np.abs: Im = 0; np.sign(z) = z/|z|: Im wrong by
    half; np.vdot conjugates: Im of the wrong sign) takes complex arguments without complaint,
    so the complex step would be silently wrong: the "auto" probe must detect it and the curve
    must still match the independent dense solve (u_m > 0 on it, so the locus is u_m = 1 + mu)."""
    e = np.zeros(N2)
    e[MID] = 1.0
    um = {"abs": lambda u: np.abs(u[MID]), "sign": lambda u: np.sign(u[MID]) * u[MID],
          "vdot": lambda u: np.vdot(u, e)}[variant]
    ev = Event("um", lambda u, p: np.exp(um(u)) - np.exp(1.0 + p["mu"]) * um(u), kind="minimum")
    pb = Bratu2(N2)
    o = ContinuationOptions(ds=0.2, ds_max=0.5, max_steps=50, p_min=0.0, p_max=4.0, newton=NOPT)
    pt = continuation(pb, np.zeros(N2), {"lam": 0.0, "mu": 0.0}, "lam", options=o,
                      events=[ev]).special("event", "um")[0]
    oc = ContinuationOptions(ds=0.02, ds_max=0.05, max_steps=20, p_min=0.0, p_max=0.1, newton=NOPT)
    curve = continue_event(pb, pt, ev, "lam", "mu", options=oc)
    assert curve.status == Status.P_BOUND, curve.message
    assert curve.info["event_derivative"] == "difference"
    ext = EventCurveProblem(pb, ev, "lam")
    for i in (0, len(curve) - 1):
        u, lam = ext.split(curve.solution(i))
        u_ref, lam_ref = bratu2_dense_reference(curve["mu"][i], u, lam)
        assert abs(lam - lam_ref) < 1e-11 and np.max(np.abs(u - u_ref)) < 1e-11
    with pytest.raises(ValueError, match="does not take a complex step"):
        continue_event(pb, pt, ev, "lam", "mu", options=oc, derivative="complex-step")


def test_start_tangent_at_a_fold_of_the_branch():
    """EventCurveProblem.start without a tangent: at x = 1, mu = 3 the cusp's lam-branch has a
    fold (J = 3x^2 - mu = 0 exactly), so its unit tangent is (1, 0), where the
    normalization t_p = 1 (J t_u = -F_lam) would give (0, 1) and a residual of 1 in (E2); off the fold
    (x = 1.5) t is (1/J, 1) normalized, J = 3.75."""
    ext = EventCurveProblem(Cusp(), Event("m", lambda u, p: u[0] ** 2, kind="minimum"), "lam")
    U = ext.start(np.array([1.0]), {"lam": -2.0, "mu": 3.0})
    t_u, t_p = ext.tangent(U)
    assert abs(abs(t_u[0]) - 1.0) < 1e-12 and abs(t_p) < 1e-12
    assert np.max(np.abs(ext.residual(U, {"mu": 3.0})[:3])) < 1e-12       # (E1)-(E3)
    U = ext.start(np.array([1.5]), {"lam": 1.5**3 - 4.5, "mu": 3.0})
    t = np.array([1 / 3.75, 1.0]) / np.hypot(1 / 3.75, 1.0)
    t_u, t_p = ext.tangent(U)
    np.testing.assert_allclose([t_u[0], t_p], t, rtol=1e-12)


@pytest.mark.parametrize("a", [1e-9, 1.0, 1e6])
def test_event_row_is_independent_of_the_units_of_fn(a):
    """fn and a fn are the same event: the curve must not depend on a. Unscaled, the row (E4)
    = a D fn[t] (and fn - level for a crossing) met tol = 1e-12 with a = 1e-9 at the start
    point already: the curve was never corrected beyond the one-parameter location
    (8.9e-11 against the closed form instead of 5e-13)."""
    ev = Event("closest", lambda u, p: a * (np.exp(u[0]) - np.exp(p["mu"]) * u[0]), kind="minimum")
    o = ContinuationOptions(ds=-0.05, ds_max=0.1, max_steps=80, p_min=-2.0, p_max=3.0, newton=NOPT)
    pt = continuation(Cusp(), [1.6], {"lam": 1.6**3 - 1.2 * 1.6, "mu": 1.2}, "lam", options=o,
                      events=[ev]).special("event", "closest")[0]
    curve = continue_event(Cusp(), pt, ev, "lam", "mu",
                           options=dataclasses.replace(o, ds=0.05, p_min=1.0, p_max=1.5, max_steps=30))
    assert curve.status == Status.P_BOUND, curve.message
    mu = curve["mu"]
    np.testing.assert_allclose(curve["lam"], mu**3 - mu**2, rtol=0, atol=2e-12)   # a = 1: 5e-13
    cross = Event("x_half", lambda u, p: a * u[0], level=0.5 * a)
    br = continuation(Cusp(), [-1.2], {"lam": -1.0, "mu": 1.0}, "lam", options=OPTS, events=[cross])
    pt = br.special("event", "x_half")[0]
    pt = dataclasses.replace(pt, params={**pt.params, "lam": pt.params["lam"] + 1e-6})
    line = continue_event(Cusp(), pt, cross, "lam", "mu", options=ContinuationOptions(
        ds=0.05, ds_max=0.1, max_steps=40, p_min=1.0, p_max=2.0, newton=NOPT))
    assert line.status == Status.P_BOUND, line.message
    np.testing.assert_allclose(line["lam"], 0.125 - 0.5 * line["mu"], rtol=0, atol=1e-10)
