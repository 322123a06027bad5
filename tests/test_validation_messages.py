"""nanoptera's input checks say what continuation's say (one wording for one failure; an infinite
bound written as an open end, ``[2, inf)``)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from continuation import _checks
from nanoptera import _validation as v


def _message(fn, *args, **kw):
    with pytest.raises(ValueError) as e:
        fn(*args, **kw)
    return str(e.value)


@pytest.mark.parametrize("value, lo, hi, kw", [(2.0, 0.0, 1.0, {}), (0.0, 0.0, 1.0, {"lo_open": True}),
                                               (1.0, 0.0, 1.0, {"hi_open": True}), (-3.0, -1.0, 1.0, {}),
                                               (-1.0, 0.0, math.inf, {}), (0.0, 0.0, math.inf, {"lo_open": True}),
                                               (2.0, -math.inf, 1.0, {}), ("a", 0.0, 1.0, {}),
                                               (math.nan, 0.0, math.inf, {"lo_open": True}), (math.inf, 0.0, 1.0, {})])
def test_real_out_of_range(value, lo, hi, kw):
    assert _message(v.check_real, "x", value, lo, hi, **kw) == _message(_checks.real, "x", value, lo, hi, **kw)


@pytest.mark.parametrize("value, hi", [(7, 5), (-1, 5), (-1, None)])
def test_integer_out_of_range(value, hi):
    assert _message(v.check_int, "n", value, 0, hi) == _message(_checks.integer, "n", value, 0, hi)


def test_choice():
    args = ("method", "rk4", ("dop853", "verlet"))
    assert _message(v.check_choice, *args) == _message(_checks.choice, *args)


@pytest.mark.parametrize("value", ["a", math.nan, math.inf])
def test_not_a_finite_number_names_the_range(value):
    msg = _message(v.check_real, "nu", value, 0.0, math.inf, lo_open=True)
    assert msg.startswith("nu must be a finite real number in (0, inf); got ")


def test_an_infinite_bound_is_an_open_end():
    assert "[2, inf)" in _message(v.check_int, "n_beads", 1, 2)
    assert "[0, inf)" in _message(v.check_real, "t", -1.0, 0.0, math.inf)


@pytest.mark.parametrize("value", [np.float64(-1.0), np.int64(-1)])
def test_a_numpy_scalar_is_quoted_as_its_number(value):
    msg = _message(v.check_real, "c", value, 0.0, 10.0, lo_open=True)
    assert msg == "c must be in (0, 10]; got -1.0" or msg == "c must be in (0, 10]; got -1"
    assert msg == _message(_checks.real, "c", value, 0.0, 10.0, lo_open=True)
