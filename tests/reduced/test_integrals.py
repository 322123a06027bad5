"""f1, f2, f3, g1000 (eq. 13) and the resonator integral (eq. 17 -> 18)."""
import math

import numpy as np
import pytest

from nanoptera.reduced import (cos4_ansatz, cos4_closed_form, cosine_transform, eq18_resonator_term,
                               map_constants, paper_constants, resonator_integral,
                               resonator_integral_numeric)


@pytest.fixture(scope="module")
def shapes(unit_profile):
    return {"cos4": cos4_ansatz(unit_profile), "exact": unit_profile}


def test_quadrature_matches_closed_forms(shapes):
    c = map_constants(shapes["cos4"])
    ref = cos4_closed_form(c.alpha)
    for k in ("f1", "f2", "f3", "g1000"):
        assert getattr(c, k) == pytest.approx(ref[k], rel=1e-12)


def test_paper_constants_follow_from_its_alpha():
    # the printed f1, f2, f3, g1000 are the closed forms at alpha = 0.6446, rounded
    ref = cos4_closed_form(0.6446)
    c = paper_constants()
    for k in ("f1", "f2", "f3", "g1000"):
        assert getattr(c, k) == pytest.approx(ref[k], abs=6e-5)


@pytest.mark.parametrize("kind", ["cos4", "exact"])
def test_neighbour_integrals_cancel(shapes, kind):
    # f1 + f3 = 2 f2 for an even shape => -2 f2/f1 + mu = -1 exactly in eqs. (16)-(18)
    c = map_constants(shapes[kind])
    assert c.f1 + c.f3 == pytest.approx(2 * c.f2, rel=1e-12)
    assert -2 * c.f2 / c.f1 + c.mu == pytest.approx(-1.0, abs=1e-12)


def test_g1000_bracket_of_eq18_vanishes_for_cos4(shapes):
    c = map_constants(shapes["cos4"])
    assert 3 * math.pi / (16 * c.alpha) - c.g1000 == pytest.approx(0.0, abs=1e-14)


def test_exact_and_cos4_share_g1000_but_not_f(shapes):
    # equal areas => equal g1000; the 3/2-power integrals differ by ~2%
    ce, cc = map_constants(shapes["exact"]), map_constants(shapes["cos4"])
    assert ce.g1000 == pytest.approx(cc.g1000, rel=1e-12)
    assert ce.f1 / cc.f1 - 1 == pytest.approx(-0.0185, abs=1e-3)


@pytest.mark.parametrize("kind, rtol", [("cos4", 1e-9), ("exact", 2e-7)])
@pytest.mark.parametrize("omega0", [0.1, 0.5, 1.0, 2.0, 5.0])
@pytest.mark.parametrize("A", [0.3, 1.0, 2.0])
def test_resonator_integral_closed_form_vs_double_integral(shapes, kind, rtol, omega0, A):
    p = shapes[kind]
    closed = resonator_integral(omega0, A, p)
    numeric = resonator_integral_numeric(omega0, A, p)
    assert closed == pytest.approx(numeric, rel=rtol, abs=1e-11)


def test_printed_rational_term_is_the_cosine_transform(shapes):
    a = shapes["cos4"]
    om = np.array([0.07, 0.3, 0.9, 1.7, 3.3, 8.0])
    A = np.array([0.2, 0.5, 1.0, 1.3, 2.0, 0.9])
    lhs = eq18_resonator_term(om, A, a.alpha)
    rhs = A ** 0.75 * cosine_transform(om * A ** -0.25, a)
    assert np.allclose(lhs, rhs, rtol=1e-10, atol=1e-15)


def test_removable_poles_are_smooth(shapes):
    # K = 0 at omega0 = 2 alpha A^{1/4} and 4 alpha A^{1/4}: the transform is continuous there
    a = shapes["cos4"]
    c = map_constants(a)
    for beta in (2.0, 4.0):
        w = beta * a.alpha
        vals = [c.C(w * (1 + d)) for d in (-1e-7, 0.0, 1e-7)]
        assert abs(vals[0] - vals[1]) < 1e-7 and abs(vals[2] - vals[1]) < 1e-7
        assert cosine_transform(w, a) == pytest.approx(vals[1], rel=1e-12)


def test_exact_transform_table_vs_direct_sum(shapes):
    c = map_constants(shapes["exact"])
    W = np.linspace(0, 39.9, 157)
    table = np.array([c.C(w) for w in W])
    direct = c._table.direct(W)
    assert np.max(np.abs(table - direct)) < 1e-9
    assert c.C(0.0) == pytest.approx(c.g1000, rel=1e-12)


@pytest.mark.parametrize("om, A, name", [(0.0, 1.0, "omega0"), (1.0, 0.0, "A"), (1.0, -2.0, "A")])
def test_bad_input(om, A, name):
    with pytest.raises(ValueError, match=name):
        resonator_integral(om, A, "paper")
    with pytest.raises(ValueError, match=name):
        resonator_integral_numeric(om, A, "paper")
