"""continuation: generic matrix-free numerical continuation.

Never imports ``nanoptera``. Problems implement :class:`continuation.protocol.Problem`.
See ``docs/continuation.md`` for the user guide.
"""
from .protocol import Problem, Params
from .options import NewtonOptions, ContinuationOptions
from .algorithms import ContinuationAlgorithm, Natural, PseudoArclength
from .events import Event
from .branch import Branch, SpecialPoint
from .status import Status, StatusEnum
from .newton import NewtonKrylov, NewtonResult, NewtonStatus, newton
from .driver import BranchIterator, continuation
from .steps import adapted_step, rejected_step
from .context import Context, Point
from .switching import switch_branch
from .twoparam import (FoldProblem, EventCurveProblem, CrossingCurveProblem, ExtremumCurveProblem,
                       continue_fold, continue_event)
from .checks import JvpCheck, check_jvp
from .spectrum import ArnoldiSpectrum, DenseSpectrum, ProblemSpectrum, Spectrum
from ._linalg import Operator, gmres

__all__ = ["Problem", "Params", "NewtonOptions", "ContinuationOptions", "Natural",
           "PseudoArclength", "Event", "Branch", "SpecialPoint", "Status", "StatusEnum", "NewtonResult",
           "NewtonKrylov", "NewtonStatus", "newton", "continuation", "switch_branch",
           "FoldProblem", "EventCurveProblem", "CrossingCurveProblem", "ExtremumCurveProblem", "continue_fold", "continue_event", "JvpCheck", "check_jvp", "Operator", "gmres",
           "Spectrum", "DenseSpectrum", "ArnoldiSpectrum", "ProblemSpectrum",
           "ContinuationAlgorithm", "BranchIterator", "Context", "Point", "adapted_step",
           "rejected_step"]
