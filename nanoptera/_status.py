"""One shape for every status of a nanoptera result: :class:`StatusEnum`.

Each result type (a lattice run, a wave solve, a traced branch, a sweep, a reduced-model
prediction) has a status enum derived from :class:`StatusEnum`: its members *are* strings (the
value written to JSON and compared in code, ``res.status == "reached_t_end"``), and each carries
the user-facing message of its table and whether it counts as success. Results hold
``status`` (a member), ``message`` (the member's message, possibly with details such as the time
reached) and ``success`` (``status.success``). The base is :class:`continuation.StatusEnum`,
which the continuation package's own ``Status`` (why a branch ended) shares.

"""
from __future__ import annotations

from continuation.status import StatusEnum

__all__ = ["StatusEnum"]
