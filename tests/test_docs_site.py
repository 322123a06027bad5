"""The documentation site builds with every warning an error (``mkdocs build --strict``).

A broken link, a page missing from the navigation, an API reference entry that names a
module that no longer exists or a docstring the numpy parser cannot read fails here.
Build it yourself with ``python -m mkdocs build --strict`` (``pip install -e ".[docs]"``);
``python -m mkdocs serve`` shows it at http://127.0.0.1:8000.
"""
from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MISSING = [m for m in ("mkdocs", "mkdocstrings", "mkdocstrings_handlers") if importlib.util.find_spec(m) is None]
pytestmark = pytest.mark.skipif(bool(MISSING), reason=f"the docs build needs the 'docs' extra "
                                f"(pip install -e '.[docs]'): missing {', '.join(MISSING)}")


def _nav_pages(text: str) -> set[str]:
    return set(re.findall(r":\s*([\w./-]+\.(?:md|ipynb))\s*$", text, flags=re.M))


def test_the_navigation_names_existing_pages():
    nav = _nav_pages((ROOT / "mkdocs.yml").read_text())
    assert {"index.md", "lattice.md", "api/waves.md"} <= nav
    missing = sorted(p for p in nav if not (ROOT / "docs" / p).is_file())
    assert not missing, f"mkdocs.yml's nav names pages that do not exist: {missing}"


def _hooks():
    spec = importlib.util.spec_from_file_location("mkdocs_hooks", ROOT / "mkdocs_hooks.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_package_has_an_api_page_that_lists_all_its_modules():
    hooks = _hooks()
    packages = ["continuation"] + [f"nanoptera.{p.name}" for p in sorted((ROOT / "nanoptera").iterdir())
                                   if (p / "__init__.py").is_file() and p.name != "cli"]
    pages = {p.name: p.read_text() for p in (ROOT / "docs" / "api").glob("*.md")}
    for package in packages:
        page = [t for t in pages.values() if f"<!-- every public module of {package} -->" in t]
        assert page, f"no page in docs/api/ says <!-- every public module of {package} -->"
        expanded = hooks.expand(page[0])
        folder = ROOT.joinpath(*package.split("."))
        modules = {p.stem for p in folder.glob("*.py") if not p.stem.startswith("_")}
        modules |= {p.parent.name for p in folder.glob("*/__init__.py") if not p.parent.name.startswith("_")}
        assert modules and all(f"::: {package}.{m}\n" in expanded for m in modules), package


def test_site_builds_strictly(tmp_path):
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}  # the theme's banner, not a warning of ours
    run = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
                         cwd=ROOT, capture_output=True, text=True, timeout=300, env=env)
    assert run.returncode == 0, run.stdout[-4000:] + run.stderr[-4000:]
    api = (tmp_path / "site" / "api" / "waves" / "index.html").read_text()
    assert 'id="nanoptera.waves.solve.solve_wave"' in api  # the reference shows the docstrings
    assert ":class:" not in api and ":func:" not in api      # Sphinx roles read as plain code

