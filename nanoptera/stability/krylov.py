"""The leading Floquet multipliers of a long chain from blocked monodromy products.

Matrix-free: a block of ``block`` perturbations is carried through ``periods`` periods per
iteration (one kernel call per period for the whole block), re-orthonormalised after each
period, and a Rayleigh-Ritz step on the first period of each iteration gives the Ritz pairs
(mu, v) and their residuals ||M v - mu v|| / ||v|| (orthogonal iteration on M^p with
Rayleigh-Ritz on M; Stewart's SRRIT). A Ritz value converges at the rate (|mu_{b+1}| / |mu|)^p per iteration,
b = ``block``: p periods per iteration separate |mu| = 1.04 from 1.001 where one does not.

**What "leading" means.** On the open chain the far field carries perturbations backward
through the co-moving frame and out at the back: that part of M is a transport (nilpotent on
a finite chain) whose pseudo-spectrum fills a disk of radius close to 1, where no Ritz value
converges. In the exponentially weighted norm ||v||_a = ||e^{a xi} v|| (Friesecke and Pego's
weighted spaces; xi the contact's position, the core at 0, ahead positive) one period of
transport by a site multiplies a far-field perturbation by e^{-a}: the operator
M_a = W M W^{-1} has the same eigenvalues as M, and over a vacuum far field (F' = 0 there:
the solitary waves) its transport part has norm e^{-a} per period. The *leading multipliers*
are then the point spectrum outside that essential disk |mu| <= e^{-a}: the neutral
translation/speed pair and any core mode. The residuals are measured in the weighted norm
(the eigenpair is exact for an operator within that distance of M_a).

On the ring nothing leaves: the far field brings perturbations back round (re-entry), and a
long ring's leading multipliers are the re-entry band, ~N multipliers spread round a circle
of radius close to N log|mu| = log(0.58 N) for the Hertz wave, which no Krylov method
separates in fewer than ~N periods per vector; there the result reports the Ritz values and residuals it
has, with status ``not_converged`` (after a single iteration when the budget allows fewer
periods per vector than a round trip).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from .monodromy import Monodromy

__all__ = ["RitzResult", "leading_multipliers", "AMPLIFICATION"]

#: how far a multiplier just outside the essential disk must have risen over it
AMPLIFICATION = 1e8
#: iterations without a halving of the unconverged residuals after which the iteration stops
STALL = 6


@dataclasses.dataclass(frozen=True)
class RitzResult:
    """Ritz pairs of the monodromy (sorted by decreasing modulus).

    Attributes
    ----------
    values : ndarray (complex), shape (block,)
    vectors : ndarray (complex), shape (dim, block)
        Unit vectors of the *unweighted* state (rows r, d, r', d').
    residuals : ndarray
        ||M_a x - mu x|| / ||x|| in the weighted norm (x = W v).
    converged : ndarray of bool
        residual <= tol |mu|.
    essential_radius : float
        e^{-a} when the far field is a vacuum (exactly F' = 0 there), else nan.
    n_products, iterations : int
    status, message : str
        ``ok``: every Ritz value among the ``n_wanted`` leading ones outside the essential disk
        converged; ``stalled``: some converged, the residuals of the others stopped falling
        (a continuous spectrum of the far field that the weight does not remove, e.g. a
        nanopteron's tail); ``not_converged``: the product budget ran out first.
    """

    values: np.ndarray
    vectors: np.ndarray
    residuals: np.ndarray
    converged: np.ndarray
    essential_radius: float
    n_products: int
    iterations: int
    status: str
    message: str


def _weight(mono: Monodromy, a: float) -> np.ndarray:
    xi = mono.site_positions()
    return np.tile(np.exp(a * (xi - xi.max())), mono.dim // mono.n)  # <= 1: nothing overflows


def _ritz(Q, Y):
    """Rayleigh-Ritz of M on span(Q) (Q orthonormal, Y = M Q): values, vectors, residuals."""
    H = Q.T @ Y
    theta, S = np.linalg.eig(H)
    S = S / np.linalg.norm(S, axis=0)
    order = np.argsort(-np.abs(theta), kind="stable")
    theta, S = theta[order], S[:, order]
    X = Q @ S
    R = Y @ S - X * theta
    return theta, X, np.linalg.norm(R, axis=0)


def _vacuum_far_field(mono: Monodromy) -> bool:
    """True when every contact farther than N/4 from the core stays uncompressed over the period
    (F' = 0 there, to 1e-6 of its peak): a vacuum far field, whose weighted transport has norm
    e^{-a} per period. A nanopteron's tail compresses contacts everywhere: False."""
    active = mono.table.max(axis=0) > 1e-6 * mono.table.max()
    return bool(np.all(np.abs(mono.site_positions()[active]) <= mono.sites.n_sites / 4))


def leading_multipliers(mono: Monodromy, n_wanted: int, *, block: int, periods: int, weight: float,
                        tol: float, max_products: int, margin: float = 0.1, seed: int = 12345) -> RitzResult:
    """Ritz pairs of M (in the weighted norm of ``weight``) by orthogonal iteration on M^p.

    Parameters
    ----------
    mono : Monodromy
    n_wanted : int
        Leading multipliers that must converge (those outside the essential disk).
    block : int > n_wanted
        Columns carried together.
    periods : int >= 1
        Periods (products) per iteration.
    weight : float >= 0
        a of the weight e^{a xi} (0: the plain norm).
    tol : float
        Residual (weighted, relative) at which a Ritz pair has converged.
    max_products : int
        Budget of column-periods.
    margin : float > 0
        With an essential disk, iterate at least until a multiplier outside (1 + margin) e^{-a}
        has been lifted by AMPLIFICATION over the essential part: no point spectrum there is
        missed.

    Returns
    -------
    RitzResult
    """
    w = _weight(mono, weight)
    ess = math.exp(-weight) if (weight > 0 and mono.geometry == "open" and _vacuum_far_field(mono)) else math.nan

    def apply(X):
        return w[:, None] * mono.apply(X / w[:, None])

    if mono.geometry == "ring" and max_products // block < mono.sites.n_sites:
        # nothing comes back round within the budget: the ring would show no more than the open
        # chain does (better, in its weighted norm); one iteration, reported as not converged
        max_products = min(max_products, periods * block)
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.standard_normal((mono.dim, block)))
    min_periods = math.ceil(math.log(AMPLIFICATION) / math.log1p(margin)) if math.isfinite(ess) else 0
    used, it, done_periods, history, stalled = 0, 0, 0, [], False
    while True:
        it += 1
        Y = apply(Q)
        used += block
        done_periods += 1
        theta, X, res = _ritz(Q, Y)
        conv = res <= tol * np.maximum(np.abs(theta), 1e-300)
        wanted = np.arange(theta.shape[0]) < n_wanted
        if math.isfinite(ess):
            wanted &= np.abs(theta) > ess
        done = bool(np.all(conv[wanted])) and done_periods >= min_periods
        open_res = res[wanted & ~conv]
        history.append(float(np.max(open_res)) if open_res.size else 0.0)
        # the unconverged leading Ritz values do not improve (a factor 2 in STALL iterations):
        # they belong to a continuous part of the spectrum that the weight has not removed
        stalled = (not done and done_periods >= min_periods and len(history) > STALL
                   and history[-1] > 0.5 * history[-1 - STALL] and np.any(conv[:n_wanted]))
        if done or stalled or used + periods * block > max_products:
            break
        Z = Y
        for _ in range(periods - 1):
            Z, _ = np.linalg.qr(Z)
            Z = apply(Z)
            used += block
            done_periods += 1
        Q, _ = np.linalg.qr(Z)
    status, msg = _outcome(mono, "ok" if done else ("stalled" if stalled else "not_converged"), theta, res, conv,
                           n_wanted, tol, ess, used, done_periods)
    return RitzResult(values=theta, vectors=_unweighted(X, w), residuals=res, converged=conv, essential_radius=ess,
                      n_products=used, iterations=it, status=status, message=msg)


def _unweighted(X, w):
    """Unit vectors v = W^-1 x. Entries of the weighted vectors below round-off carry no
    information: they are zeroed before the weight is taken off (it would lift them by up to
    e^{a N})."""
    X = np.where(np.abs(X) > 1e-13 * np.max(np.abs(X), axis=0), X, 0.0)
    V = X / w[:, None]
    return V / np.linalg.norm(V, axis=0)


def _outcome(mono, status, theta, res, conv, n_wanted, tol, ess, used, done_periods):
    """The status's message."""
    n_conv = int(np.sum(conv[:n_wanted]))
    where = (f"; {int(np.sum(np.abs(theta[:n_wanted]) <= ess))} of the {n_wanted} leading Ritz values lie in the "
             f"essential disk |mu| <= {ess:.4f} (the far field's weighted transport), not point spectrum"
             if math.isfinite(ess) else "")
    others = res[:n_wanted][~conv[:n_wanted]]
    worst = f"{np.max(others):.1e}" if others.size else "-"
    if status == "ok":
        return status, f"{n_conv} of the {n_wanted} leading Ritz pairs converged (residual <= {tol:g}){where}"
    if status == "stalled":
        return status, (f"{n_conv} of the {n_wanted} leading Ritz pairs converged (residual <= {tol:g}) within {used} "
                        f"products; the residuals of the others stopped falling (largest {worst}): they lie in a "
                        f"continuous part of the spectrum (the far field's, in the weighted norm), not point spectrum")
    msg = (f"{n_conv} of the {n_wanted} leading Ritz pairs converged within {used} products "
           f"(residual <= {tol:g}; largest residual among the others {worst}){where}")
    if mono.geometry == "ring" and done_periods < mono.sites.n_sites:
        msg += (f"; a ring's leading set is its re-entry band, which needs more than a round trip "
                f"({mono.sites.n_sites} periods) per vector to show (done: {done_periods})")
    return status, msg
