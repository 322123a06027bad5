"""``continuation`` is generic: importing and running it never imports ``nanoptera`` (nor
matplotlib), and no module of the package names it."""
import ast
import subprocess
import sys
from pathlib import Path

PKG = Path(__file__).resolve().parents[2] / "continuation"

SCRIPT = """
import sys
import numpy as np
import continuation
from continuation import continuation as run, switch_branch, continue_fold, ContinuationOptions
from continuation.examples import Bratu, Cusp, Pitchfork
import continuation.checks, continuation.twoparam, continuation.switching, continuation._bp
run(Bratu(120), np.zeros(120), {"lam": 0.0}, "lam",
    options=ContinuationOptions(ds=0.2, ds_max=0.5, max_steps=5, bp_method="bordered"))
o = ContinuationOptions(ds=0.05, ds_max=0.1, max_steps=20, p_max=0.5)
bp = run(Pitchfork(2), np.zeros(2), {"p": -0.3}, "p", options=o).branch_points[0]
switch_branch(Pitchfork(2), bp, "p", options=o)
bad = sorted(m for m in sys.modules if m.split(".")[0] in ("nanoptera", "matplotlib"))
print("BAD", bad)
"""


def test_running_continuation_never_imports_nanoptera():
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                         cwd=PKG.parent, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "BAD []" in out.stdout, out.stdout


def test_no_module_of_the_package_imports_nanoptera():
    files = sorted(PKG.glob("*.py"))
    assert len(files) >= 10
    for f in files:
        for node in ast.walk(ast.parse(f.read_text(), str(f))):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom) and not node.level
                     else [])
            assert not any(n.split(".")[0] == "nanoptera" for n in names), (f.name, names)
