"""MkDocs hooks of the documentation site.

* An API page names its package once, ``<!-- every public module of nanoptera.waves -->``, and
  the hook expands that into one mkdocstrings entry (``::: nanoptera.waves.solve``) per public
  module (a file not starting with ``_``) found at build time, so a new module is in the
  reference without editing the page.
* The docstrings' Sphinx roles (``:class:`Chain```) read as plain code: mkdocstrings renders
  them as the text ``:class:`` followed by ``<code>Chain</code>``; the role prefix (and a
  leading ``~``) is dropped.
"""
from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent
_MARKER = re.compile(r"<!-- every public module of ([\w.]+) -->")
_ROLE = re.compile(r":(?:py:)?(?:class|func|meth|mod|data|attr|exc|obj|const):(<code>)~?")


def public_modules(package: str) -> list[str]:
    """The public modules of ``package`` (its files and subpackages not starting with ``_``, a
    subpackage followed by its own modules), in name order."""
    folder = ROOT.joinpath(*package.split("."))
    out = []
    for p in sorted(folder.iterdir()) if folder.is_dir() else ():
        if p.name.startswith("_"):
            continue
        if p.suffix == ".py":
            out.append(f"{package}.{p.stem}")
        elif (p / "__init__.py").is_file():
            out += [f"{package}.{p.name}", *public_modules(f"{package}.{p.name}")]
    return out


def expand(markdown: str) -> str:
    """``markdown`` with each marker replaced by the entries of its package's public modules."""
    return _MARKER.sub(lambda m: "".join(f"::: {name}\n\n" for name in public_modules(m.group(1))), markdown)


def on_page_markdown(markdown, page, config, files):
    return expand(markdown)


def on_page_content(html, page, config, files):
    return _ROLE.sub(r"\1", html)
