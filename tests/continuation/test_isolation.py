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
from continuation import Event, NewtonKrylov, NewtonOptions, PseudoArclength, continue_event
oc = ContinuationOptions(ds=0.05, ds_max=0.1, max_steps=60, p_min=-1.0, p_max=1.0)
fold = run(Cusp(), np.array([-1.2]), {"lam": -1.0, "mu": 1.0}, "lam", options=oc).folds[0]
continue_fold(Cusp(), fold, "lam", "mu", options=ContinuationOptions(ds=0.02, max_steps=3))
ev = Event("m", lambda u, p: (u[0] - p["mu"]) ** 2, kind="minimum")
o2 = ContinuationOptions(ds=-0.05, ds_max=0.1, max_steps=80, p_min=-2.0, p_max=3.0)
pt = run(Cusp(), np.array([1.6]), {"lam": 1.6**3 - 1.92, "mu": 1.2}, "lam", options=o2,
         events=[ev]).special("event", "m")[0]
continue_event(Cusp(), pt, ev, "lam", "mu", options=ContinuationOptions(ds=0.05, max_steps=3),
               algorithm=PseudoArclength(corrector=NewtonKrylov(forcing="eisenstat-walker",
                                                                line_search=True)))
bad = sorted(m for m in sys.modules if m.split(".")[0] in ("nanoptera", "matplotlib"))
print("BAD", bad)
"""


def test_running_continuation_never_imports_nanoptera():
    out = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                         cwd=PKG.parent, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "BAD []" in out.stdout, out.stdout


def _imported_names(tree):
    """Module names imported anywhere in ``tree``: import statements (also inside functions) and
    dynamic imports ``importlib.import_module("...")`` / ``__import__("...")`` of a constant."""
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and not node.level:
            yield node.module or ""
        elif isinstance(node, ast.Call) and node.args and isinstance(node.args[0], ast.Constant):
            f = node.func
            name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", "")
            if name in ("import_module", "__import__") and isinstance(node.args[0].value, str):
                yield node.args[0].value


def test_no_module_of_the_package_imports_nanoptera():
    files = sorted(PKG.glob("*.py"))
    assert len(files) >= 10
    for f in files:
        names = list(_imported_names(ast.parse(f.read_text(), str(f))))
        assert not any(n.split(".")[0] == "nanoptera" for n in names), (f.name, names)


def test_the_import_scan_sees_every_form():
    """The scan above can fail: each way of importing nanoptera is seen."""
    for src in ("import nanoptera", "from nanoptera.waves import x",
                "def f():\n    import nanoptera.lattice as L",
                "import importlib\nimportlib.import_module('nanoptera.waves')",
                "__import__('nanoptera')"):
        assert any(n.split(".")[0] == "nanoptera" for n in _imported_names(ast.parse(src))), src
    assert not list(_imported_names(ast.parse("from . import _linalg")))
