"""The paper's figures, regenerated from nothing.

Every module ``nanoptera/figures/fig_<topic>.py`` contributes a dict ``FIGURES``
mapping a paper figure name (``"fig3"``, ``"fig16a"``...) to a function
``make(out_dir: pathlib.Path, quick: bool) -> list[pathlib.Path]`` that writes
PNG files named after the figure and returns their paths, and a dict
``CAPTIONS`` with one line per figure (what it shows, how it compares with the
paper). This package is the only place that imports matplotlib.
"""
from __future__ import annotations

import importlib
import pkgutil
from pathlib import Path
from typing import Callable

FigureMaker = Callable[[Path, bool], "list[Path]"]


def discover() -> tuple[dict[str, FigureMaker], dict[str, str]]:
    """Collect ``FIGURES`` and ``CAPTIONS`` from every ``fig_*`` module."""
    figures: dict[str, FigureMaker] = {}
    captions: dict[str, str] = {}
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if not info.name.startswith("fig_"):
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        for name, maker in getattr(module, "FIGURES", {}).items():
            if name in figures:
                raise RuntimeError(f"figure {name!r} defined twice (in {info.name})")
            figures[name] = maker
        captions.update(getattr(module, "CAPTIONS", {}))
    return figures, captions
