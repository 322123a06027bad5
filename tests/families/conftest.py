"""Shared small-grid settings for the family tests (a branch of ~60 points takes ~2 s)."""
from __future__ import annotations

import pytest

from nanoptera.families.trace import BoxOptions, default_options

#: N = 384 on L ~ 30 (dx ~ 0.08): the anti-resonance and the fold are resolved. The k0-referenced
#: box on purpose: its fold (a box artifact that moves with the box, docs/families.md "Folds") is
#: what the fold-passing tests need; the default tail-referenced box has none at c = 1
SMALL_BOX = BoxOptions(n_points=384, L_target=30.0, box_reference="k0")


@pytest.fixture(scope="session")
def small_box():
    return SMALL_BOX


@pytest.fixture(scope="session")
def nu_branch(tmp_path_factory):
    """The nu-branch at c = 1 from 0.02 through its first fold (stored in a file)."""
    from nanoptera.families.trace import trace

    path = tmp_path_factory.mktemp("fam") / "nu.h5"
    res = trace("nu", 0.02, 0.3, c=1.0, box=SMALL_BOX, options=default_options(max_steps=70), out=path,
                command="pytest")
    return res, path


@pytest.fixture(scope="session")
def tail_nu_branch(tmp_path_factory):
    """The c = 1 nu-branch from 0.02 to the bound 0.3 in the default (tail-referenced) box on the
    small grid: 51 points, no fold, tail up to 0.31 of the amplitude (stored in a file)."""
    from nanoptera.families.trace import trace

    path = tmp_path_factory.mktemp("tail") / "nu.h5"
    box = BoxOptions(n_points=384, L_target=30.0)
    res = trace("nu", 0.02, 0.3, c=1.0, box=box, out=path, command="pytest")
    return res, path
