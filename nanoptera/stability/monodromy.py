"""The Floquet (monodromy) operator of a traveling wave: M = Shift^-1 Phi(1/c).

On the ring of N contacts the wave returns shifted by one site after T = 1/c, so the
linearization is T-periodic up to the shift and its Floquet multipliers are the
eigenvalues of M = Shift^-1 Phi(T), Phi the fundamental matrix of the variational
equation (:mod:`._kernels`). Growth per time unit: c log|mu|.

The open (cut) chain removes the contact farthest from the core (xi = N/2): the chain of
N - 1 contacts has free ends, and in the co-moving frame material leaves at the back end
and enters unperturbed at the front, M_open = P Shift^-1 Phi_open(T) (P: the perturbation
of the contact leaving is discarded, the one entering is zero). What travels through the
far field without growing leaves; nothing re-enters. Ring-only growth is re-entry.

State order (rows): r_0..r_{n-1}, d_0..d_{n-1}, r'_0.., d'_0.. (nu = 0: r, r' only).
"""
from __future__ import annotations

import numpy as np

from .._validation import check_choice
from . import _kernels
from .integrator import RK4, RK8, schedule
from .sites import WaveOnSites

__all__ = ["Monodromy", "GEOMETRIES"]

GEOMETRIES = ("ring", "open")
#: half-width (contacts) of the window on which a unit perturbation is carried over one period;
#: measured spread (nu = 0.2, c = 1): 1e-9 of its peak 6 contacts away, 1e-24 at 9
WINDOW = 12
#: a windowed column whose window edges carry more than this (relative) is carried in full
EDGE_TOL = 1e-15


class Monodromy:
    """Monodromy-vector products and the dense monodromy of one wave in one geometry.

    Parameters
    ----------
    sites : WaveOnSites
    geometry : {"ring", "open"}
    method : RK4 or RK8
        Fixed-step integrator synchronised to the kinks (:mod:`.integrator`).

    Attributes
    ----------
    n : int
        Contacts of the chain (N on the ring, N - 1 open).
    dim : int
        4 n (2 n for nu = 0).
    site_index : ndarray
        Ring site of each chain contact (the open chain starts behind the cut).
    n_products : int
        Columns propagated so far (one product = one column over one period).
    """

    def __init__(self, sites: WaveOnSites, geometry: str = "ring", method: RK4 | None = None):
        self.sites = sites
        self.geometry = check_choice("geometry", geometry, GEOMETRIES)
        self.method = method if method is not None else RK8()
        N = sites.n_sites
        if self.geometry == "ring":
            self.site_index = np.arange(N)
        else:
            cut = N // 2
            self.site_index = (cut + 1 + np.arange(N - 1)) % N
        self.n = int(self.site_index.shape[0])
        self.has_d = sites.nu > 0
        self.rows = 2 * self.n if self.has_d else self.n
        self.dim = 2 * self.rows
        self.schedule = schedule(sites.kink_times(), sites.period, self.method)
        table = sites.coefficient_table(self.schedule.t)
        self.table = np.ascontiguousarray(table[:, self.site_index])
        self.n_products = 0
        self._A = np.ascontiguousarray(self.method.A, dtype=float)
        self._B = np.ascontiguousarray(self.method.B, dtype=float)
        self._inv_nu = 1.0 / sites.nu if self.has_d else 0.0

    # ------------------------------------------------------------------ products
    def propagate(self, Y: np.ndarray) -> np.ndarray:
        """Phi(T) Y for the columns of Y (dim x k), without the shift."""
        Y = np.asarray(Y, dtype=float)
        one = Y.ndim == 1
        Y = Y.reshape(self.dim, -1)
        U = np.array(Y[:self.rows].T, order="C")  # copies, one row per column: the kernel works in place
        V = np.array(Y[self.rows:].T, order="C")
        self._kernel(U, V, np.empty(0, np.int64), 0)
        out = np.concatenate([U.T, V.T])
        self.n_products += Y.shape[1]
        return out[:, 0] if one else out

    def _kernel(self, U, V, start, width):
        S = self._B.shape[0]
        r = U.shape[1]
        _kernels.propagate(U, V, self.table, self.schedule.sigma, self.schedule.h, self._A, self._B, self.n,
                           self.has_d, self._inv_nu, self.geometry == "ring", start, np.empty((S, r)),
                           np.empty((S, r)), np.empty(r), np.empty(r), np.empty(width))

    def propagate_units(self) -> np.ndarray:
        """Phi(T) (all dim unit columns), each carried on the window of 2 WINDOW + 1 contacts around
        its own: over one period a perturbation spreads by a few contacts, so the rest of the chain
        is zero to round-off. A column whose window edges are reached (above EDGE_TOL of its peak)
        is carried on the whole chain instead."""
        n, w = self.n, 2 * WINDOW + 1
        if w >= n:
            return self.propagate(np.eye(self.dim))
        half = self.rows // n  # position blocks: r (and d)
        cols = np.arange(self.dim)
        site, block = cols % n, cols // n
        ring = self.geometry == "ring"
        start = (site - WINDOW) % n if ring else np.clip(site - WINDOW, 0, n - w)
        pos = (site - start) % n
        U = np.zeros((self.dim, half * w))
        V = np.zeros((self.dim, half * w))
        b = block % half
        U[cols[block < half], (b * w + pos)[block < half]] = 1.0
        V[cols[block >= half], (b * w + pos)[block >= half]] = 1.0
        self._kernel(U, V, start.astype(np.int64), w)
        self.n_products += self.dim
        idx = (start[:, None] + np.arange(w)[None, :]) % n
        out = np.zeros((self.dim, self.dim))
        peak = np.maximum(np.abs(U).max(axis=1), np.abs(V).max(axis=1))
        edge = np.zeros(self.dim)
        for k in range(half):
            blk = slice(k * w, (k + 1) * w)
            out[k * n + idx, cols[:, None]] = U[:, blk]
            out[self.rows + k * n + idx, cols[:, None]] = V[:, blk]
            for m, inner in ((0, ring | (start > 0)), (w - 1, ring | (start < n - w))):  # chain ends are exact
                e = np.maximum(np.abs(U[:, k * w + m]), np.abs(V[:, k * w + m]))
                edge = np.maximum(edge, np.where(inner, e, 0.0))
        bad = np.nonzero(edge > EDGE_TOL * peak)[0]
        if bad.size:
            out[:, bad] = self.propagate(np.eye(self.dim)[:, bad])
        return out

    def shift_back(self, Y: np.ndarray) -> np.ndarray:
        """Shift^-1 (ring) or P Shift^-1 (open) on the rows of each of the 4 (or 2) blocks."""
        Y = np.asarray(Y)
        one = Y.ndim == 1
        Z = Y.reshape(self.dim // self.n, self.n, -1)
        if self.geometry == "ring":
            out = np.roll(Z, -1, axis=1)
        else:
            out = np.zeros_like(Z)
            out[:, :-1] = Z[:, 1:]
        out = out.reshape(self.dim, -1)
        return out[:, 0] if one else out

    def apply(self, Y: np.ndarray) -> np.ndarray:
        """M Y (the monodromy applied to a vector or to the columns of a matrix)."""
        return self.shift_back(self.propagate(Y))

    def dense(self) -> np.ndarray:
        """The dim x dim monodromy matrix (dim columns propagated, :meth:`propagate_units`)."""
        return self.shift_back(self.propagate_units())

    def operator(self):
        """M as a ``scipy.sparse.linalg.LinearOperator`` (for Arnoldi)."""
        from scipy.sparse.linalg import LinearOperator

        return LinearOperator((self.dim, self.dim), matvec=self.apply, matmat=self.apply, dtype=float)

    # ------------------------------------------------------------------ the wave in this geometry
    def to_chain(self, y_sites: np.ndarray) -> np.ndarray:
        """A ring-site state vector (4N or 2N) restricted/reordered to this chain's contacts."""
        Z = np.asarray(y_sites).reshape(self.dim // self.n, self.sites.n_sites)
        return Z[:, self.site_index].reshape(-1)

    def site_positions(self) -> np.ndarray:
        """xi of each chain contact at t = 0 (the core at 0, behind negative)."""
        N = self.sites.n_sites
        i = self.site_index.astype(float)
        return np.where(i < N / 2, i, i - N)
