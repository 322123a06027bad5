"""Anti-resonances located on the computed tail, compared afterwards with nu_n(c)."""
from __future__ import annotations

import numpy as np
import pytest

from nanoptera.families.antiresonance import ROUND_OFF_LIMITED, antiresonance_curve, locate_antiresonance, nu_formula
from nanoptera.families.trace import BoxOptions

BOX = BoxOptions(n_points=384, L_target=30.0)


def test_n1_at_c1_located_as_event():
    r = locate_antiresonance(1, 1.0, box=BOX)
    assert r.found and r.tolerance_reached
    assert r.formula == pytest.approx(1.0 / (4 * np.pi ** 2 - 1), rel=1e-15)
    # achieved ~1e-13; asserted 1e-9 (the location tolerance is 1e-10 in arclength)
    assert abs(r.relative_error) < 1e-9
    assert r.tail_amplitude < 1e-15 * r.amplitude
    assert r.max_tail_in_window > 1e-6


def test_n2_at_c1_round_off_limited():
    # the n = 2 tail peaks at ~3e-12 of the amplitude in its window and dips through the
    # round-off level at the double zero: located (was "not found") to the ~1e-5 that allows
    r = locate_antiresonance(2, 1.0)
    assert r.found and r.status == "located", r.message
    assert r.formula == pytest.approx(1.0 / (16 * np.pi ** 2 - 1), rel=1e-15)
    assert abs(r.relative_error) < 5e-5   # achieved 8e-8..1.2e-5 (default box, various steps)
    # round-off limited: the tail stays below ROUND_OFF_LIMITED of the amplitude in the window
    # (a structured fact of the result; the message tells the user the accuracy to expect)
    assert r.max_tail_in_window / r.amplitude < ROUND_OFF_LIMITED and "round-off limited" in r.message
    assert 1e-13 < r.max_tail_in_window / r.amplitude < 1e-10


def test_n2_at_c05_found():
    # nu_2(0.5) = nu_1(1); with ~10 points across the window (ds allowed to grow 20x, tried
    # while fixing n = 2 at c = 1) this round-off-level minimum was stepped over
    r = locate_antiresonance(2, 0.5)
    assert r.found, r.message
    assert abs(r.nu - 1.0 / (4 * np.pi ** 2 - 1)) / r.nu < 1e-5   # achieved 4e-7


@pytest.mark.slow
def test_n3_at_c1_is_below_round_off():
    # the tail of the c = 1 wave near k0 = 6 pi is below 1e-17 of the amplitude everywhere:
    # no minimum can be resolved in double precision and none is reported
    r = locate_antiresonance(3, 1.0, box=BOX)
    assert not r.found and r.status == "not_found" and "round-off" in r.message


def test_antiresonance_curve_follows_formula():
    cr = antiresonance_curve(1, 1.0, 0.9, box=BOX, max_steps=8)
    assert cr.branch.success, cr.branch.message
    assert cr.c.min() == pytest.approx(0.9) and cr.c.size >= 3
    # the curve comes from d(tail)/d nu = 0 only; compared with nu_1(c) along its length
    assert cr.max_relative_error < 1e-8   # achieved ~1e-10 (corrector tolerance 1e-12)
    assert np.all(cr.branch["tail_amplitude"] < 1e-12)


def test_formula_validation():
    with pytest.raises(ValueError, match="n must be"):
        nu_formula(0, 1.0)
    with pytest.raises(ValueError, match="c must be in"):
        nu_formula(1, 0.1)  # 2 pi c <= 1: no anti-resonance
