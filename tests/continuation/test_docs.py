"""The runnable examples of docs/continuation.md and the package doctests run."""
import doctest
import importlib
import re
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[2] / "docs" / "continuation.md"


def test_user_guide_examples_run(capsys):
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(), re.S)
    runnable = [b for b in blocks if "import numpy" in b]
    assert len(runnable) >= 2
    for code in runnable:
        exec(compile(code, str(DOC), "exec"), {})
    assert "fold" in capsys.readouterr().out


@pytest.mark.parametrize("mod", ["driver", "newton", "switching", "checks", "events", "branch"])
def test_doctests(mod):
    m = importlib.import_module(f"continuation.{mod}")
    assert doctest.testmod(m).failed == 0
