"""Continuation algorithms as small objects consumed by :func:`continuation.continuation`.

An algorithm decides the predictor and the constraint closing the corrector:

* :class:`Natural` – the parameter is stepped, ``u`` is corrected at fixed parameter
  (cannot pass folds: the step shrinks and the branch ends there);
* :class:`PseudoArclength` – the step is along a unit direction ``d`` in ``(u, p)`` (the secant
  through the last two points, or the tangent), and the corrector solves the bordered system
  ``F(u, p) = 0``, ``theta <u - u_k, d_u> + (1 - theta) (p - p_k) d_p = ds``.
"""
from __future__ import annotations

from dataclasses import dataclass

from . import _checks

__all__ = ["Natural", "PseudoArclength"]


@dataclass(frozen=True)
class Natural:
    """Natural-parameter continuation: ``p_{k+1} = p_k + ds``, Newton in ``u`` from ``u_k``.

    Parameters
    ----------
    predictor : {"constant", "tangent"}
        Initial guess ``u_k`` or ``u_k + ds du/dp`` (the tangent is computed anyway).
    """

    predictor: str = "tangent"

    def __post_init__(self):
        _checks.choice("predictor", self.predictor, ("constant", "tangent"))

    @property
    def name(self) -> str:
        """Label recorded in ``Branch.info["algorithm"]``."""
        return "natural"


@dataclass(frozen=True)
class PseudoArclength:
    """Pseudo-arclength continuation (Keller).

    Parameters
    ----------
    tangent : {"secant", "tangent"}
        Predictor direction: the secant through the last two points (the first step uses the
        tangent), or the tangent from a bordered linear solve at the last point.
    theta : float
        Weight in (0, 1) of the ``u`` part in the arclength inner product
        ``<(a, alpha), (b, beta)> = theta inner(a, b) + (1 - theta) alpha beta``.
    """

    tangent: str = "secant"
    theta: float = 0.5

    def __post_init__(self):
        _checks.choice("tangent", self.tangent, ("secant", "tangent"))
        _checks.real("theta", self.theta, 0.0, 1.0, lo_open=True, hi_open=True)

    @property
    def name(self) -> str:
        """Label recorded in ``Branch.info["algorithm"]``."""
        return f"pseudo-arclength ({self.tangent})"
