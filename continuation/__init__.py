"""continuation: generic matrix-free numerical continuation.

Never imports ``nanoptera``. Problems implement :class:`continuation.protocol.Problem`.
"""
from .protocol import Problem, Params

__all__ = ["Problem", "Params"]
