"""Option sets and driver arguments are validated when built."""
import dataclasses
import math

import numpy as np
import pytest

from continuation import (ContinuationOptions, Event, NewtonOptions, Natural, PseudoArclength,
                          continuation)
from continuation.examples import Circle


@pytest.mark.parametrize("kwargs, match", [
    (dict(ds_min=0.2, ds_max=0.1, ds=0.15), "ds_max"),
    (dict(ds=0.5, ds_max=0.1), r"\|ds\|"),
    (dict(ds=1e-9, ds_min=1e-8), r"\|ds\|"),
    (dict(ds_min=0.0), "ds_min"),
    (dict(ds_min=-1e-3), "ds_min"),
    (dict(max_steps=-1), "max_steps"),
    (dict(max_steps=2.5), "max_steps"),
    (dict(p_min=1.0, p_max=0.0), "p_max"),
    (dict(p_min=0.0, p_max=1.0, milestones=(2.0,)), "milestones"),
    (dict(bp_method="svd"), "bp_method"),
    (dict(bp_vectors=1), "bp_vectors"),
    (dict(locate_tol=0.0), "locate_tol"),
    (dict(ds_grow=0.5), "ds_grow"),
    (dict(ds_shrink=1.5), "ds_shrink"),
    (dict(max_turn=0.0), "max_turn"),
    (dict(save_solutions=-2), "save_solutions"),
    (dict(newton="fast"), "newton"),
    (dict(ds=math.nan), "ds"),
    (dict(events=(lambda u, p: 0.0,)), "Event"),
    (dict(progress="yes"), "progress"),
    (dict(events=(Event("a", lambda u, p: 0.0), Event("a", lambda u, p: 1.0))), "unique"),
])
def test_bad_continuation_options(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ContinuationOptions(**kwargs)


@pytest.mark.parametrize("kwargs, match", [
    (dict(tol=0.0), "tol"), (dict(tol=2.0), "tol"), (dict(max_iter=0), "max_iter"),
    (dict(krylov_rtol=1.0), "krylov_rtol"), (dict(krylov_maxiter=0), "krylov_maxiter"),
    (dict(linear_solver="lu"), "linear_solver"), (dict(divergence_factor=0.5), "divergence_factor"),
    (dict(step_tol=-1.0), "step_tol"),
])
def test_bad_newton_options(kwargs, match):
    with pytest.raises(ValueError, match=match):
        NewtonOptions(**kwargs)


def test_replace_revalidates_and_negative_ds_allowed():
    o = ContinuationOptions(ds=-0.05, ds_max=0.1)
    assert o.ds == -0.05
    with pytest.raises(ValueError, match="ds"):
        dataclasses.replace(o, ds_max=0.01)
    assert ContinuationOptions(milestones=(0.5, 0.1, 0.5)).milestones == (0.1, 0.5)


def test_algorithm_and_event_validation():
    with pytest.raises(ValueError, match="tangent"):
        PseudoArclength(tangent="chord")
    with pytest.raises(ValueError, match="theta"):
        PseudoArclength(theta=1.0)
    with pytest.raises(ValueError, match="predictor"):
        Natural(predictor="quadratic")
    with pytest.raises(ValueError, match="kind"):
        Event("e", lambda u, p: 0.0, kind="zero")
    with pytest.raises(ValueError, match="fn"):
        Event("e", 3.0)
    with pytest.raises(ValueError, match="name"):
        Event("", lambda u, p: 0.0)


def test_driver_rejects_bad_arguments():
    pb = Circle()
    with pytest.raises(ValueError, match="param must be one of"):
        continuation(pb, [1.0], {"p": 0.0}, "q")
    with pytest.raises(ValueError, match="p_min, p_max"):
        continuation(pb, [1.0], {"p": 0.0}, "p", options=ContinuationOptions(p_min=0.5))
    with pytest.raises(ValueError, match="u0"):
        continuation(pb, [np.nan], {"p": 0.0}, "p")
    with pytest.raises(ValueError, match="unique"):
        ev = Event("a", lambda u, p: u[0])
        continuation(pb, [1.0], {"p": 0.0}, "p", events=[ev, ev])
    with pytest.raises(ValueError, match="problem"):
        continuation(object(), [1.0], {"p": 0.0}, "p")
    with pytest.raises(ValueError, match="algorithm"):
        continuation(pb, [1.0], {"p": 0.0}, "p", algorithm="arclength")
    with pytest.raises(ValueError, match="monitors"):
        continuation(pb, [1.0], {"p": 0.0}, "p", monitors={"m": 1.0})


def test_algorithms_are_an_open_protocol():
    """A new algorithm is any object with the protocol's members (here natural continuation
    re-implemented outside the package); the driver is not edited for it."""
    import numpy as np
    from continuation import ContinuationAlgorithm, Natural, continuation
    from continuation.examples import Circle

    class Hooks:                               # not a subclass: the hooks of Natural
        name, theta, corrector, predictor = "mine", 0.5, None, "constant"
        step_direction = Natural.step_direction
        correct = Natural.correct
        orientation = Natural.orientation
        bracket_direction = Natural.bracket_direction
        step_length = Natural.step_length

    alg = Hooks()
    assert isinstance(alg, ContinuationAlgorithm)
    br = continuation(Circle(), [1.0], {"p": 0.0}, "p", algorithm=alg,
                      options=ContinuationOptions(ds=0.1, ds_max=0.1, max_steps=5))
    assert br.info["algorithm"] == "mine" and len(br) == 6
    assert np.allclose([br.solution(i)[0] ** 2 + br["p"][i] ** 2 for i in range(6)], 1.0)
    with pytest.raises(ValueError, match="lacks"):
        continuation(Circle(), [1.0], {"p": 0.0}, "p", algorithm=object())


def test_every_status_has_its_message():
    from continuation import NewtonStatus, Status, StatusEnum
    from continuation.newton import NEWTON_MESSAGES
    assert issubclass(Status, StatusEnum) and issubclass(NewtonStatus, StatusEnum)
    assert NEWTON_MESSAGES == {s: s.message for s in NewtonStatus}
    assert all(s.message and isinstance(s.success, bool) for s in Status)
    assert {s for s in Status if not s.success} == {Status.STEP_TOO_SMALL, Status.START_FAILED}
    assert NewtonStatus("max_iter").message.startswith("max_iter") and not NewtonStatus.MAX_ITER.success
    assert repr(NewtonStatus.CONVERGED) == "'converged'" and NewtonStatus.CONVERGED.success


def test_status_is_its_string_and_reads_the_integers_of_older_branches():
    import json

    from continuation import Branch, Status
    # the integer codes of branches stored before the statuses were strings
    old = {0: "steps_done", 1: "reached_bound", 2: "event_stop", 3: "stopped_by_callback", 4: "closed_loop",
           -1: "step_too_small", -2: "start_failed"}
    assert {k: Status(k).value for k in old} == old and set(old.values()) == {s.value for s in Status}
    b = Branch("p", {"p": 0.0}, status=-1)
    assert b.status is Status.STEP_TOO_SMALL and not b.success
    assert json.dumps({"status": b.status}) == '{"status": "step_too_small"}' and str(b.status) == "step_too_small"
    d = b.to_dict()
    assert d["status"] == "step_too_small" and Branch.from_dict(d) == b
    assert Branch.from_dict({**d, "status": -1}) == b  # a dict of an older branch
    b.status = 1
    assert b.status == "reached_bound" and b.success
    with pytest.raises(ValueError):
        Status(7)
