"""The small reference branch in data/ (made by scripts/trace_families.py), re-traced and compared."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from nanoptera.families.store import load_branch, read_branch
from nanoptera.families.trace import BoxOptions, default_options, trace

REF = Path(__file__).resolve().parents[2] / "data" / "families_reference.h5"


@pytest.mark.skipif(not REF.exists(), reason="data/families_reference.h5 missing (run scripts/trace_families.py)")
def test_reference_branch_reproduced():
    ref = load_branch(REF, "reference")
    st = read_branch(REF, "reference")
    assert st.complete and st.attrs["grid"]["n_points"] == 384
    box = BoxOptions(**st.attrs["options"]["box"])
    res = trace("nu", 0.02, 0.3, c=1.0, box=box, options=default_options(max_steps=40))
    b = res.branch
    assert len(b) == len(ref)
    for key in ("nu", "amplitude", "L", "s"):
        np.testing.assert_allclose(b[key], ref[key], rtol=1e-8, err_msg=key)
    # the tail spans 1e-17..1e-1: relative where it is clear of round-off
    big = ref["tail_amplitude"] > 1e-12
    np.testing.assert_allclose(b["tail_amplitude"][big], ref["tail_amplitude"][big], rtol=1e-6)
    assert [sp.name for sp in b.special_points] == [sp.name for sp in ref.special_points]
    for x, y in zip(b.special_points, ref.special_points):
        assert x.param("nu") == pytest.approx(y.param("nu"), rel=1e-9)
