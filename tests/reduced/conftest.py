"""Fixtures for the reduced-model tests.

``unit_profile`` is the exact unit-speed solitary profile. It comes from the
traveling-wave solver (``solve_wave(0, 1)``) when that is importable and
converged; otherwise from an independent Petviashvili iteration written here,
used only as a test oracle. ``oracle_profile`` is always the Petviashvili one.
"""
from __future__ import annotations

import numpy as np
import pytest

from nanoptera.reduced import ansatz as _ansatz
from nanoptera.reduced.ansatz import ExactProfile


def petviashvili(c: float = 1.0, L: float = 40.0, N: int = 2048, tol: float = 1e-13, maxit: int = 500):
    """Unit-speed strain solitary wave of the Hertz chain: c^2 R'' = Delta_2 (R^{3/2}) (Fourier)."""
    x = (np.arange(N) - N // 2) * (L / N)
    k = 2 * np.pi * np.fft.fftfreq(N, d=L / N)
    sym = np.ones(N) / c ** 2
    nz = k != 0
    sym[nz] = (np.sin(k[nz] / 2) / (k[nz] / 2)) ** 2 / c ** 2
    R = 1.5 * np.exp(-x ** 2)
    for _ in range(maxit):
        Nl = np.clip(R, 0, None) ** 1.5
        Rh, Nh = np.fft.fft(R), np.fft.fft(Nl)
        M = np.sum(np.abs(Rh) ** 2) / np.real(np.sum(np.conj(Rh) * sym * Nh))
        Rn = np.real(np.fft.ifft(M ** 3 * sym * Nh))
        err = np.max(np.abs(Rn - R))
        R = Rn
        if err < tol:
            break
    return x, R


@pytest.fixture(scope="session")
def oracle_profile() -> ExactProfile:
    x, R = petviashvili()
    return ExactProfile.from_samples(x, R, source="test oracle (Petviashvili)")


_EXACT_PROFILE = _ansatz.exact_profile     # the real one (solve_wave(0, 1)), before any patching


@pytest.fixture(scope="session")
def solver_profile() -> ExactProfile:
    """The profile from ``solve_wave(0, 1)``, no fallback: a broken solver fails the tests that use it."""
    return _EXACT_PROFILE()


@pytest.fixture(scope="session")
def unit_profile(oracle_profile) -> ExactProfile:
    """The solver's profile where it works, else the oracle (so the other tests still run)."""
    try:
        return _EXACT_PROFILE()
    except Exception:  # waves capability broken: test_solver_profile_agrees_with_oracle reports it
        return oracle_profile


@pytest.fixture(autouse=True)
def _profile_source(monkeypatch, unit_profile):
    """Make ``ansatz="exact"/"cos4"`` resolve to ``unit_profile`` (the solver's when usable)."""
    monkeypatch.setattr(_ansatz, "exact_profile", lambda: unit_profile)
