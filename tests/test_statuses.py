"""One status vocabulary: every result enum of nanoptera has the StatusEnum shape, and
docs/statuses.md lists every member (``python -P tests/test_statuses.py`` rewrites its tables)."""
from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from continuation import NewtonStatus, Status
from nanoptera._status import StatusEnum
from nanoptera.families.status import AntiresonanceStatus, TraceStatus
from nanoptera.lattice.status import LatticeStatus
from nanoptera.reduced.status import ReducedStatus
from nanoptera.sweeps.status import PointStatus, SweepStatus

DOC = Path(__file__).resolve().parents[1] / "docs" / "statuses.md"
#: (enum, where it appears)
ENUMS = ((Status, "`Branch.status` (`continuation.continuation`, `BranchIterator`)"),
         (NewtonStatus, "`NewtonResult.status` (`continuation.newton`, `nanoptera.waves.newton_krylov`)"),
         (LatticeStatus, "`SimulationResult.status` (`nanoptera simulate`)"),
         (PointStatus, "`SweepResult.point_statuses()`, `PointResult.status`, the `point_status` of `sweep --json`"),
         (SweepStatus, "`SweepResult.status` (`nanoptera sweep`, `attenuation-map`)"),
         (TraceStatus, "`TraceResult.status`, a stored branch's `status` (`nanoptera trace`)"),
         (AntiresonanceStatus, "`AntiresonanceResult.status` (`nanoptera antiresonance`)"),
         (ReducedStatus, "`MapResult`, `FoundationResult`, `Comparison` (`nanoptera map`)"))
BEGIN, END = "<!-- status tables: begin -->", "<!-- status tables: end -->"


def tables() -> str:
    out = []
    for cls, where in ENUMS:
        out += [f"### `{cls.__module__.rsplit('.', 1)[0]}.{cls.__name__}`", "", f"In {where}.", "",
                "| status | success | meaning |", "| --- | --- | --- |"]
        out += [f"| `{m.value}` | {'yes' if m.success else 'no'} | {m.message} |" for m in cls]
        out.append("")
    return "\n".join(out)


def test_every_result_enum_has_the_shape():
    for cls, _ in ENUMS:
        assert issubclass(cls, StatusEnum) and issubclass(cls, str)
        for m in cls:
            assert re.fullmatch(r"[a-z][a-z0-9_]*", m.value) and m.message and isinstance(m.success, bool)
            assert json.loads(json.dumps({"status": m})) == {"status": m.value} and cls(m.value) is m


def test_a_word_means_one_thing_across_the_enums():
    """A status value shared by two enums is a success in both or in neither."""
    seen = {}
    for cls, _ in ENUMS:
        for m in cls:
            assert seen.setdefault(m.value, m.success) == m.success, m.value


def test_every_driver_status_is_a_branch_status():
    """Each continuation.Status is the TraceStatus of the same string and success, and back."""
    for st in Status:
        t = TraceStatus.of_branch(st)
        assert t == st and t.success == st.success and t.driver_status is st
    for t in TraceStatus:  # the ends only the families know map to a driver status of the same success
        assert t.driver_status.success == t.success


def test_the_docs_list_every_status():
    text = DOC.read_text()
    assert BEGIN in text and END in text
    assert text.split(BEGIN)[1].split(END)[0].strip() == tables().strip(), \
        "docs/statuses.md is out of date: run python -P tests/test_statuses.py"


if __name__ == "__main__":
    text = DOC.read_text()
    head, rest = text.split(BEGIN)
    DOC.write_text(head + BEGIN + "\n" + tables() + "\n" + END + rest.split(END)[1])
    print(f"wrote {DOC}")
