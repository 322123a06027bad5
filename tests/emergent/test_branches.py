"""Two-hump branches through nanoptera.families: the tail zero found by the families' own event."""
import pytest

from nanoptera.families.options import BoxOptions
from nanoptera.families.problem import FamilyProblem
from nanoptera.families.trace import default_options, trace
from nanoptera.waves.multihump import solve_multihump

NU = 0.10245


def test_two_hump_c_branch_has_its_tail_zero_at_c_star():
    """Pseudo-arclength in c from a two-hump start (k0 box, N = 1536): the 'tail_zero' event of the
    fitted far field lands on c* of the residue coefficient (two methods, two grids)."""
    mh = solve_multihump(NU, 2.10, wavelengths=12, n_points=1536)
    assert mh.converged and mh.n_humps == 2
    fam = FamilyProblem(mh.wave.N, 12, box_phase=0.5, param="c")
    res = trace("c", 2.10, 2.26, nu=NU, box=BoxOptions(n_points=mh.wave.N, L_target=mh.wave.L, box_reference="k0"),
                start_solution=(fam, mh.wave.u), options=default_options(max_steps=60))
    zeros = [e["value"] for e in res.summary()["events"] if e["name"] == "tail_zero"]
    assert len(zeros) == 1
    # a second method: regula falsi on the residue coefficient of the profile (m = 12, dx = 0.02);
    # the two agree to 5e-9 (measured), 1e-6 allows for the grids' difference (N = 1536 here)
    from nanoptera.waves.multihump import tail_zero

    assert zeros[0] == pytest.approx(tail_zero(NU, 2.1, 2.3).c, abs=1e-6)
