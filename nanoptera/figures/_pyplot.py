"""One way to get ``matplotlib.pyplot`` for writing figure files, and one way to write them."""
from __future__ import annotations

import sys
from pathlib import Path


def pyplot():
    """Return ``matplotlib.pyplot``, on the Agg backend unless pyplot is already in use.

    Command-line and batch runs draw off-screen (Agg); an interactive session that has
    already imported pyplot (a notebook, IPython) keeps its own backend.
    """
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save(fig, path, dpi: int = 110) -> Path:
    """Write ``fig`` to ``path``, close it (a batch of figures must not pile up open) and return the path."""
    path = Path(path)
    fig.savefig(path, dpi=dpi)
    pyplot().close(fig)
    return path
