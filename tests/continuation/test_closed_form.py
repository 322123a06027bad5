"""Branches known in closed form: circle (two folds), parabola; natural vs arclength,
milestones, bounds, events, round trip (step rejection: test_failures.py)."""
import dataclasses
import math

import numpy as np
import pytest

from continuation import (Branch, ContinuationOptions, Event, Natural, NewtonOptions,
                          PseudoArclength, Status, continuation)
from continuation.examples import Circle

TIGHT = NewtonOptions(tol=1e-13, krylov_rtol=1e-13)
OPTS = ContinuationOptions(ds=0.05, ds_max=0.2, max_steps=80, newton=TIGHT)


class Parabola:
    """p = u^2 (fold at p = 0, u = 0) in the parameter p."""

    def residual(self, u, p): return u**2 - p["p"]
    def jvp(self, u, p, v): return 2 * u * v
    def dres_dp(self, u, p, name): return -np.ones_like(u)
    def inner(self, a, b): return float(np.dot(a, b))


@pytest.mark.parametrize("alg", [PseudoArclength("secant"), PseudoArclength("tangent"),
                                 PseudoArclength("secant", theta=0.2)])
def test_circle_through_both_folds(alg):
    br = continuation(Circle(), [1.0], {"p": 0.0}, "p", algorithm=alg,
                      options=dataclasses.replace(OPTS, max_steps=200, p_min=-2.0, p_max=2.0),
                      callback=lambda b: len(b.folds) >= 2 and b["p"][-1] > 0)
    u = np.array([br.solution(i)[0] for i in range(len(br))])
    np.testing.assert_allclose(u**2 + br["p"]**2, 1.0, rtol=0, atol=1e-12)
    folds = br.folds
    assert len(folds) >= 2
    assert abs(folds[0].param("p") - 1.0) < 1e-10 and abs(folds[1].param("p") + 1.0) < 1e-10
    assert all(sp.tolerance_reached and abs(sp.u[0]) < 1e-5 for sp in folds)
    # index: first point past the fold; the fold test changes sign across it
    i = folds[0].index
    assert br["fold_test"][i - 1] * br["fold_test"][i] < 0
    # the circle closes at its first point (p = 0) before the callback's p > 0 comes
    assert br.status == Status.CLOSED_LOOP and br.success and abs(br["p"][-1]) < 1e-12


def test_parabola_fold_and_records():
    br = continuation(Parabola(), [1.0], {"p": 1.0}, "p",
                      options=dataclasses.replace(OPTS, ds=-0.05, p_max=1.0 + 1e-12,
                                                  p_min=-1.0),
                      monitors={"u": lambda u, p: u[0]})
    assert br.status == Status.P_BOUND
    np.testing.assert_allclose(br["u"] ** 2, br["p"], rtol=0, atol=1e-12)
    assert len(br.folds) == 1 and abs(br.folds[0].param("p")) < 1e-12
    assert br["u"][-1] < 0 and abs(br["p"][-1] - (1.0 + 1e-12)) == 0.0   # landed on p_max
    for col in ("p", "s", "ds", "n_newton", "n_krylov", "norm", "fold_test", "bp_test", "u"):
        assert br[col].shape == (len(br),)
    assert np.all(np.diff(br["s"]) > 0)


def test_natural_stops_at_fold_arclength_passes():
    o = dataclasses.replace(OPTS, ds=0.05, ds_min=1e-6, max_steps=100, p_max=1.5)
    nat = continuation(Circle(), [0.0 + 1.0], {"p": 0.0}, "p", algorithm=Natural(), options=o)
    assert nat.status == Status.STEP_TOO_SMALL
    assert 0.99 < nat["p"][-1] < 1.0 and "ds_min" in nat.message and "p=" in nat.message
    arc = continuation(Circle(), [1.0], {"p": 0.0}, "p", options=dataclasses.replace(o, max_steps=30))
    assert len(arc.folds) == 1 and np.any(np.array([arc.solution(i)[0] for i in range(len(arc))]) < 0)


def test_natural_constant_predictor_and_work_counts():
    o = dataclasses.replace(OPTS, ds=0.1, ds_max=0.1, max_steps=5, detect_branch_points=False)
    br = continuation(Circle(), [1.0], {"p": 0.0}, "p", algorithm=Natural("constant"), options=o)
    np.testing.assert_allclose(br["p"], 0.1 * np.arange(6), rtol=0, atol=1e-15)
    assert np.all(br["n_newton"][1:] >= 2) and np.all(br["n_newton"][1:] <= 6)


def test_start_failure_is_reported():
    br = continuation(Circle(), [1.0], {"p": 2.0}, "p", options=OPTS)   # no real solution
    assert br.status == Status.START_FAILED and len(br) == 0 and "start" in br.message


def test_milestones_hit_exactly():
    ms = (0.05, 0.3, 0.77)
    o = dataclasses.replace(OPTS, ds=0.13, ds_max=0.13, max_steps=40, milestones=ms)
    br = continuation(Circle(), [1.0], {"p": 0.0}, "p", options=o,
                      callback=lambda b: len(b.folds) > 0)
    hits = [m for m in ms if np.any(br["p"] == m)]
    assert hits == list(ms)
    sps = br.special("milestone")
    assert [sp.param("p") for sp in sps] == list(ms)
    assert all(br["p"][sp.index] == sp.param("p") and sp.tolerance_reached for sp in sps)
    np.testing.assert_allclose(br.solution(sps[0].index)[0], math.sqrt(1 - 0.05**2), rtol=0, atol=1e-12)


def test_events_crossing_minimum_and_stop():
    evs = [Event("u_half", lambda u, p: u[0], level=0.5),
           Event("u_min", lambda u, p: u[0], kind="minimum"),
           Event("p_max", lambda u, p: p["p"], kind="maximum")]
    o = dataclasses.replace(OPTS, max_steps=300, ds_max=0.1)
    br = continuation(Circle(), [1.0], {"p": 0.0}, "p", options=o, events=evs,
                      callback=lambda b: len(b.special("event", "u_min")) > 0)
    half = br.special("event", "u_half")
    assert abs(half[0].param("p") - math.sqrt(0.75)) < 1e-10 and half[0].tolerance_reached
    umin = br.special("event", "u_min")[0]
    assert abs(umin.param("p")) < 1e-7 and abs(umin.u[0] + 1.0) < 1e-12
    pmax = br.special("event", "p_max")[0]
    assert abs(pmax.param("p") - 1.0) < 1e-10
    # kinds do not mix: the maximum of p is not reported as a minimum
    assert all(abs(sp.param("p")) < 1e-6 for sp in br.special("event", "u_min"))
    stop = continuation(Circle(), [1.0], {"p": 0.0}, "p", options=o,
                        events=[Event("u_half", lambda u, p: u[0], level=0.5, stop=True)])
    assert stop.status == Status.EVENT_STOP and abs(stop.events[0].param("p") - math.sqrt(0.75)) < 1e-10


def test_save_rules_and_round_trip():
    o = dataclasses.replace(OPTS, max_steps=12, save_solutions=5, milestones=(0.5,))
    br = continuation(Circle(), [1.0], {"p": 0.0}, "p", options=o,
                      events=[Event("u_half", lambda u, p: u[0], level=0.9)],
                      monitors={"u": lambda u, p: u[0]})
    assert sorted(br.solutions) == [0, 5, 10, 12]
    d = br.to_dict()
    assert isinstance(d["records"]["p"], np.ndarray) and d["solutions"].shape == (4, 1)
    again = Branch.from_dict(d)
    assert again == br and again.special_points == br.special_points
    kinds = {sp.kind: sp.param("p") for sp in again.special_points}
    assert kinds["milestone"] == 0.5 and abs(kinds["event"] - math.sqrt(1 - 0.81)) < 1e-10
    for i in br.solutions:
        np.testing.assert_array_equal(again.solution(i), br.solution(i))
    again.append({"p": 9.0})
    assert again != br
    picked = continuation(Circle(), [1.0], {"p": 0.0}, "p",
                          options=dataclasses.replace(o, save_solutions=lambda i, u, p: u[0] < 0.9))
    assert picked.solutions and all(picked.solutions[i][0] < 0.9 for i in picked.solutions)


def test_resume_with_initial_tangent():
    o = dataclasses.replace(OPTS, max_steps=60)
    first = continuation(Circle(), [1.0], {"p": 0.0}, "p", options=o,
                         callback=lambda b: len(b.folds) == 1 and b.folds[0].index + 2 < len(b))
    assert len(first.folds) == 1
    tail = continuation(Circle(), first.solution(-1), first.point_params(len(first) - 1), "p",
                        options=dataclasses.replace(o, ds=first.info["last_ds"], max_steps=5),
                        initial_tangent=(first.info["last_tangent_u"], first.info["last_tangent_p"]))
    # continues in the same direction: u keeps decreasing, no second fold at p = 1
    u = np.array([tail.solution(i)[0] for i in range(len(tail))])
    assert np.all(np.diff(u) < 0) and not any(abs(f.param("p") - 1) < 1e-3 for f in tail.folds)


def test_natural_milestones_events_and_no_saved_solutions():
    o = dataclasses.replace(OPTS, ds=-0.15, ds_max=0.15, max_steps=5, milestones=(-0.5,),
                            save_solutions=False)
    br = continuation(Circle(), [1.0], {"p": 0.0}, "p", algorithm=Natural(), options=o,
                      events=[Event("u", lambda u, p: u[0], level=0.9)])
    assert np.any(br["p"] == -0.5) and np.all(np.diff(br["p"]) < 0)
    assert abs(br.events[0].param("p") + math.sqrt(1 - 0.81)) < 1e-10
    assert br.solutions == {} and br.events[0].u is not None


def test_start_on_a_bound_stepping_out_ends_at_once():
    o = dataclasses.replace(OPTS, p_min=0.0, max_steps=10)
    out = continuation(Circle(), [1.0], {"p": 0.0}, "p", options=dataclasses.replace(o, ds=-0.05))
    assert out.status == Status.P_BOUND and len(out) == 1 and "leaves" in out.message
    inward = continuation(Circle(), [1.0], {"p": 0.0}, "p", options=o)
    assert inward.status == Status.MAX_STEPS and len(inward) == 11 and np.all(inward["p"] >= 0)


def test_progress_bar_on_and_off(capsys):
    o = dataclasses.replace(OPTS, max_steps=5)
    for quiet in (False, None):          # None: only on a terminal (stderr here is not one)
        continuation(Circle(), [1.0], {"p": 0.0}, "p", options=dataclasses.replace(o, progress=quiet))
        assert capsys.readouterr().err == ""
    continuation(Circle(), [1.0], {"p": 0.0}, "p", options=dataclasses.replace(o, progress=True))
    err = capsys.readouterr().err
    assert "continuation in p" in err and "/5 [" in err


def test_step_adapts_to_the_corrector_work():
    """ds_{k+1} = clip(ds_k clip(newton_target / n_k, ds_shrink, ds_grow), ds_min, ds_max), with
    n_k the Newton iterations of step k, times ds_shrink for each rejected try (Bratu: quick
    steps grow to ds_max on the lower branch, the corrector fails near the fold and retries)."""
    from continuation.examples import Bratu
    o = ContinuationOptions(ds=0.05, ds_max=0.2, max_steps=30, newton_target=3, ds_grow=1.4,
                            ds_shrink=0.6, detect_branch_points=False,
                            newton=NewtonOptions(tol=1e-10))
    br = continuation(Bratu(40), np.zeros(40), {"lam": 0.0}, "lam", options=o)
    assert br.status == Status.MAX_STEPS and len(br) == 31 and len(br.folds) == 1
    ds, nit = br["ds"], br["n_newton"]
    pred = np.clip(ds[1:-1] * np.clip(3 / nit[1:-1], 0.6, 1.4), o.ds_min, o.ds_max)
    retries = np.log(ds[2:] / pred) / np.log(0.6)          # rejected tries before each step
    np.testing.assert_allclose(retries, np.round(retries), rtol=0, atol=1e-9)
    assert np.all(np.round(retries) >= 0)
    assert np.round(retries).sum() == br.info["n_rejected"] > 0
    assert np.any(ds[2:] > ds[1:-1]) and ds.max() == o.ds_max


def test_the_driver_takes_the_steps_of_the_public_step_rule():
    """continuation.adapted_step / rejected_step are the driver's own rule: each recorded step is
    adapted_step of the step before (times rejected_step for each rejected try), and the step the
    driver would take next (info["last_ds"], what a resumed trace of nanoptera.families starts
    with) is adapted_step of the last one."""
    from continuation import adapted_step, rejected_step
    from continuation.examples import Bratu
    o = ContinuationOptions(ds=0.05, ds_max=0.2, max_steps=30, newton_target=3, ds_grow=1.4,
                            ds_shrink=0.6, detect_branch_points=False,
                            newton=NewtonOptions(tol=1e-10))
    br = continuation(Bratu(40), np.zeros(40), {"lam": 0.0}, "lam", options=o)
    ds, nit = br["ds"], br["n_newton"]
    n_rejected = 0
    for k in range(1, len(br) - 1):
        step = adapted_step(ds[k], nit[k], o)
        while step > ds[k + 1] * (1 + 1e-12):
            step, n_rejected = rejected_step(step, o), n_rejected + 1
        assert step == pytest.approx(ds[k + 1], rel=1e-14), k
    assert n_rejected == br.info["n_rejected"] > 0
    assert br.info["last_ds"] == adapted_step(ds[-1], nit[-1], o)


def test_branch_iterator_is_the_driver_one_step_at_a_time():
    """Each next of BranchIterator is one accepted step; run to the end it gives the branch
    continuation() gives (same points, special points and status)."""
    from continuation import BranchIterator
    o = dataclasses.replace(OPTS, max_steps=40)
    it = BranchIterator(Circle(), [1.0], {"p": 0.0}, "p", options=o)
    pts = []
    for pt in it:
        pts.append(pt)
        assert len(it.branch) == len(pts) + 1 and it.branch["p"][-1] == pt.lam
    whole = continuation(Circle(), [1.0], {"p": 0.0}, "p", options=o)
    assert it.branch == whole and it.branch.status == whole.status
    assert len(pts) == len(whole) - 1 and next(it, None) is None
