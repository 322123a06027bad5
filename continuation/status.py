"""Statuses of results: :class:`StatusEnum`, a string-valued enum with a message table, and
:class:`Status`, why a branch ended.

A member *is* its string (``branch.status == "reached_bound"``, and ``json.dumps`` writes the
string), and carries the user-facing message of its table and whether it counts as success.
The packages built on :mod:`continuation` derive their result statuses from the same base.

Examples
--------
>>> class Demo(StatusEnum):
...     DONE = "done", "reached the end", True
...     FAILED = "failed", "gave up", False
>>> Demo.DONE == "done", Demo("failed").message, Demo.FAILED.success
(True, 'gave up', False)
>>> import json; json.dumps({"status": Demo.DONE})
'{"status": "done"}'
"""
from __future__ import annotations

import enum
import numbers

__all__ = ["StatusEnum", "Status"]


class StatusEnum(str, enum.Enum):
    """A string-valued status with a message table (members ``NAME = value, message, success``).

    Attributes
    ----------
    value : str
        The status as it appears in JSON, HDF5 attributes and on the command line.
    message : str
        One line for a user, saying what the status means.
    success : bool
        Whether a result with this status holds what was asked for.
    """

    def __new__(cls, value: str, message: str = "", success: bool = False):
        obj = str.__new__(cls, value)
        obj._value_ = value
        obj.message = message
        obj.success = bool(success)
        return obj

    def __str__(self) -> str:
        return self.value

    def __format__(self, spec: str) -> str:
        return format(self.value, spec)

    @classmethod
    def table(cls) -> dict:
        """``{value: message}`` of every member (for docs and ``--help``)."""
        return {m.value: m.message for m in cls}


class Status(StatusEnum):
    """Why a branch ended (``Branch.status``).

    ``Status(k)`` also reads the integer a branch stored before the statuses were strings
    (0 ``MAX_STEPS``, 1 ``P_BOUND``, 2 ``EVENT_STOP``, 3 ``CALLBACK_STOP``, 4 ``CLOSED_LOOP``,
    -1 ``STEP_TOO_SMALL``, -2 ``START_FAILED``).

    Examples
    --------
    >>> str(Status.P_BOUND), Status.P_BOUND.success, Status(-1) is Status.STEP_TOO_SMALL
    ('reached_bound', True, True)
    """

    MAX_STEPS = "steps_done", "max_steps accepted steps were done", True
    P_BOUND = "reached_bound", "the branch landed on p_min or p_max", True
    EVENT_STOP = "event_stop", "an event with stop=True was located", True
    CALLBACK_STOP = "stopped_by_callback", "the callback returned True", True
    CLOSED_LOOP = "closed_loop", "the branch returned to its first point in the same direction", True
    STEP_TOO_SMALL = "step_too_small", "every step down to ds_min was rejected", False
    START_FAILED = "start_failed", "the starting point could not be corrected or its tangent computed", False

    @classmethod
    def _missing_(cls, value):
        if isinstance(value, numbers.Integral) and not isinstance(value, bool):
            return _OF_INTEGER.get(int(value))
        return None


#: the integers of branches stored before the statuses were strings
_OF_INTEGER = {0: Status.MAX_STEPS, 1: Status.P_BOUND, 2: Status.EVENT_STOP, 3: Status.CALLBACK_STOP,
               4: Status.CLOSED_LOOP, -1: Status.STEP_TOO_SMALL, -2: Status.START_FAILED}
