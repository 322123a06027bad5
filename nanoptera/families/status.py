"""Why a traced or stored branch ended: :class:`TraceStatus`.

The value is what ``TraceResult.status``, ``nanoptera trace --json`` and the ``status``
attribute of a branch in a family file hold. Files written before the statuses were strings
hold an integer; :meth:`TraceStatus.from_stored` reads both.
"""
from __future__ import annotations

from continuation.status import Status

from .._status import StatusEnum

__all__ = ["TraceStatus", "AntiresonanceStatus"]


class TraceStatus(StatusEnum):
    """Status of a branch of a family (``TraceResult.status``, ``StoredBranch.status``).

    The successes are the ends a user asked for or that end a family of nanopterons:
    ``reached_bound``, ``steps_done``, ``event_stop``, ``max_tail``, ``periodic`` (the tail
    reached ``PERIODIC_RATIO`` of the amplitude), ``uniform_strain`` (no core, no tail left),
    ``stopped_by_callback``, ``closed_loop``. The failures say where the continuation could not go on.
    """

    REACHED_BOUND = "reached_bound", "reached the bound of the parameter range", True
    STEPS_DONE = "steps_done", "the requested max_steps steps were done", True
    EVENT_STOP = "event_stop", "an event with stop=True was located", True
    MAX_TAIL = "max_tail", "the tail amplitude exceeded max_tail", True
    PERIODIC = "periodic", "the wave became periodic (tail as large as PERIODIC_RATIO of the amplitude)", True
    UNIFORM_STRAIN = "uniform_strain", "the branch reached the uniform-strain solution", True
    STOPPED_BY_CALLBACK = "stopped_by_callback", "stopped by the callback", True
    CLOSED_LOOP = "closed_loop", "the branch returned to its first point (a closed loop)", True
    STALLED = "stalled", "the same fold was located three times in a row", False
    STEP_TOO_SMALL = "step_too_small", "the corrector failed for every step down to ds_min", False
    START_FAILED = "start_failed", "Newton did not converge at the starting point", False
    REBOX_FAILED = "rebox_failed", "re-boxing the last point failed", False
    HOLD_FAILED = "hold_failed", "switching the box to the tail hold failed", False
    INTERRUPTED = "interrupted", "the run that wrote the branch did not close it", False

    @classmethod
    def of_branch(cls, status) -> "TraceStatus":
        """The status of a :class:`continuation.Branch` (a ``continuation.Status``, whose
        strings are members of this vocabulary; an integer of older stored branches too)."""
        if isinstance(status, cls):
            return status
        if isinstance(status, str) and status in cls._value2member_map_:
            return cls(status)
        return cls(Status(status).value)

    @property
    def driver_status(self) -> Status:
        """The nearest :class:`continuation.Status` (what ``TraceResult.branch.status`` holds)."""
        return Status(_TO_DRIVER.get(self, self.value))

    @classmethod
    def from_stored(cls, value, message: str = "") -> "TraceStatus":
        """The status of a stored branch: a string, or the integer of older files (whose
        message tells the stop rules apart)."""
        if isinstance(value, bytes):
            value = value.decode()
        if isinstance(value, str):
            return cls.STEPS_DONE if value == "max_steps" else cls(value)
        code = int(value)
        if code == -100:
            return cls.INTERRUPTED
        if code == 3:
            for prefix, status in _OLD_STOPS:
                if message.startswith(prefix):
                    return status
            return cls.STOPPED_BY_CALLBACK
        if code == -1 and message.startswith("stalled"):
            return cls.STALLED
        if code == -2 and "re-boxing" in message:
            return cls.REBOX_FAILED
        if code == -2 and "tail hold" in message:
            return cls.HOLD_FAILED
        return _OLD_CODES.get(code, cls.INTERRUPTED)


#: the driver's status of the branch ends that only the families know (a stop rule is a callback)
_TO_DRIVER = {TraceStatus.MAX_TAIL: Status.CALLBACK_STOP, TraceStatus.PERIODIC: Status.CALLBACK_STOP,
              TraceStatus.UNIFORM_STRAIN: Status.CALLBACK_STOP, TraceStatus.STALLED: Status.STEP_TOO_SMALL,
              TraceStatus.REBOX_FAILED: Status.START_FAILED, TraceStatus.HOLD_FAILED: Status.START_FAILED,
              TraceStatus.INTERRUPTED: Status.START_FAILED}
_OLD_CODES = {0: TraceStatus.STEPS_DONE, 1: TraceStatus.REACHED_BOUND, 2: TraceStatus.EVENT_STOP,
              -1: TraceStatus.STEP_TOO_SMALL, -2: TraceStatus.START_FAILED}
_OLD_STOPS = (("tail amplitude exceeded", TraceStatus.MAX_TAIL), ("the tail reached", TraceStatus.PERIODIC),
              ("the branch reached the uniform-strain", TraceStatus.UNIFORM_STRAIN))


class AntiresonanceStatus(StatusEnum):
    """Status of :func:`~nanoptera.families.locate_antiresonance`."""

    LOCATED = "located", "the minimum of the computed tail amplitude was located", True
    NOT_FOUND = "not_found", "no minimum of the tail amplitude above the round-off floor in the window", False
    BRANCH_FAILED = "branch_failed", "the nu-branch over the window failed", False
