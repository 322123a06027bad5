"""`nanoptera figures --quick` makes every discovered figure and the captions index."""
import json
import subprocess
import sys

import pytest

from nanoptera.figures import discover

OURS = ("fig3", "fig4", "fig5", "fig6", "fig16a", "fig16b", "fig22")


def test_our_figures_are_discovered_with_captions():
    figures, captions = discover()
    for name in OURS:
        assert name in figures and name in captions and len(captions[name]) > 20


@pytest.mark.timeout(600)
def test_figures_quick_makes_every_listed_file(tmp_path):
    out = tmp_path / "figs"
    r = subprocess.run([sys.executable, "-m", "nanoptera", "figures", "--out", str(out), "--quick",
                        "--json", "--quiet"], capture_output=True, text=True, timeout=590)
    report = json.loads(r.stdout.strip().splitlines()[-1])
    assert report["failed"] == {}, report["failed"]
    assert r.returncode == 0, r.stderr[-2000:]
    figures, _ = discover()
    assert sorted(report["made"]) == sorted(figures)
    for name, files in report["files"].items():
        for f in files:
            p = out / f
            assert p.is_file() and p.stat().st_size > 10_000, p       # a real PNG, not a stub
    for name in OURS:
        assert (out / f"{name}.png").is_file()
    captions = (out / "captions.md").read_text()
    for name in figures:
        assert f"| {name} |" in captions
