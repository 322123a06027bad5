"""The adaptive Dormand-Prince 8(5,3) integrator (DOP853) with 7th-order dense output."""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from scipy.integrate._ivp import dop853_coefficients as _c

from .._validation import check_int, check_real, check_tolerance

__all__ = ["DOP853"]


@dataclass(frozen=True)
class DOP853:
    """Explicit Runge-Kutta of order 8 with embedded 5th/3rd-order error estimators.

    Hairer's step-size control exactly as scipy's ``DOP853``: the error norm combines
    the E5 and E3 estimates, ``err = h |e5|^2 / sqrt(n (|e5|^2 + 0.01 |e3|^2))`` with
    weights ``atol + rtol max(|y|, |y_new|)``; new step ``h * min(10, max(0.2,
    0.9 err^(-1/8)))`` (no growth right after a rejection); initial step by Hairer's
    heuristic.  The 12th stage f(t+h, y_new) (FSAL) has zero weight in the error estimate
    and is computed for accepted steps only (scipy computes it for rejected ones too).
    The tableau (``A, B, C, E3, E5, D``) is scipy's.  Dense output: the 7th-order
    continuous extension (3 extra stages, computed only in steps where an observer needs
    it).  The kernel uses the second-order structure (dX/dt = V): the position parts of
    the stages are combined from the accelerations through ``A^2`` (the Nystrom form of the
    same tableau, equal up to round-off), which halves the stored stages and their memory
    traffic (14-15% less time per rhs on the paper's chain; docs/lattice.md).

    On the Hertz chain about 0.7-0.86 steps are rejected per accepted one (contacts opening
    and closing make the error estimate jump).  Hairer's PI (Gustafsson) step control
    (``beta`` 0.04-0.08) halves that rate but takes as many more accepted steps: the number
    of rhs evaluations stays within -3.5% .. +6% of this controller's, so it was not adopted
    (measured in docs/lattice.md, section Integrators).

    Parameters
    ----------
    rtol, atol : float
        Relative and absolute tolerances in (0, 1).  Defaults 1e-12, 1e-14: on 8 points
        (eps~, nu) of the paper's setup V_N is then right to <= 8.1e-9 relative, the primary
        peak amplitudes to <= 7.5e-10 and their times to <= 1.3e-8 (against rtol 3e-14;
        docs/lattice.md).  The contact law is not smooth where contacts open and close, so
        the error is not proportional to rtol: rtol 1e-10 gives errors up to 2.6e-7.
    dt : float, optional
        If given: fixed steps of about ``dt`` (``t_end / ceil(t_end/dt)``) and no error
        control (used to measure the convergence order).
    first_step : float, optional
        Initial step size (default: Hairer's heuristic).
    max_steps : int
        Run fails (status -3) after this many steps.
    beta : float in [0, 0.2]
        Hairer's PI step control exponent (``beta`` of his DOP853 code); 0 (default) is the
        controller above, scipy's.  0.04-0.08 halves the rejections on the Hertz chain at
        about the same cost.
    safety : float in (0, 1)
        Safety factor of the step proposal (default 0.9).
    min_factor, max_factor : float
        Bounds of the step change per step, ``0 < min_factor < 1 < max_factor``
        (defaults 0.2 and 10, scipy's; Hairer's code uses 1/3 and 6).
    """

    rtol: float = 1e-12
    atol: float = 1e-14
    dt: float | None = None
    first_step: float | None = None
    max_steps: int = 50_000_000
    beta: float = 0.0
    safety: float = 0.9
    min_factor: float = 0.2
    max_factor: float = 10.0

    name: ClassVar[str] = "dop853"
    order: ClassVar[int] = 8
    error_estimator_order: ClassVar[int] = 7
    dense_order: ClassVar[int] = 7
    A: ClassVar[np.ndarray] = np.ascontiguousarray(_c.A, dtype=np.float64)
    B: ClassVar[np.ndarray] = np.ascontiguousarray(_c.B, dtype=np.float64)
    C: ClassVar[np.ndarray] = np.ascontiguousarray(_c.C, dtype=np.float64)
    E3: ClassVar[np.ndarray] = np.ascontiguousarray(_c.E3, dtype=np.float64)
    E5: ClassVar[np.ndarray] = np.ascontiguousarray(_c.E5, dtype=np.float64)
    D: ClassVar[np.ndarray] = np.ascontiguousarray(_c.D, dtype=np.float64)

    def __post_init__(self):
        object.__setattr__(self, "rtol", check_tolerance("rtol", self.rtol))
        object.__setattr__(self, "atol", check_tolerance("atol", self.atol))
        if self.dt is not None:
            object.__setattr__(self, "dt", check_real("dt", self.dt, 0.0, np.inf, lo_open=True, hi_open=True))
        if self.first_step is not None:
            object.__setattr__(self, "first_step",
                               check_real("first_step", self.first_step, 0.0, np.inf, lo_open=True, hi_open=True))
        object.__setattr__(self, "max_steps", check_int("max_steps", self.max_steps, 1, None))
        object.__setattr__(self, "beta", check_real("beta", self.beta, 0.0, 0.2))
        object.__setattr__(self, "safety", check_real("safety", self.safety, 0.0, 1.0, lo_open=True, hi_open=True))
        object.__setattr__(self, "min_factor",
                           check_real("min_factor", self.min_factor, 0.0, 1.0, lo_open=True, hi_open=True))
        object.__setattr__(self, "max_factor",
                           check_real("max_factor", self.max_factor, 1.0, np.inf, lo_open=True, hi_open=True))
