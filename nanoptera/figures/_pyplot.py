"""One way to get ``matplotlib.pyplot`` for writing figure files."""
from __future__ import annotations

import sys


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
