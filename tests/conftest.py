"""Settings and oracles shared by the whole test suite.

``hertz_unit_wave``: the unit-speed strain solitary wave of the plain Hertz chain by an
independent Petviashvili iteration written here (numpy FFT only), a test oracle for the
lattice, the wave solver and the reduced models. ``small_family``: a family file of a short
c = 1 branch on a small grid, written by ``nanoptera trace`` (for the commands that read one).
"""
import os

import numpy as np
import pytest

# keep numerics single-threaded and deterministic in the test-suite
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("NUMBA_NUM_THREADS", "2")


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
def hertz_unit_wave():
    """(x, R): the unit-speed solitary wave (peak B = max R = 1.4874; converged to 1e-13)."""
    return petviashvili()


def _damage(path, how: str) -> None:
    """Damage the file ``path`` as named: ``truncateNN`` (keep NN % of it), ``offset96``
    (4 KB of random bytes from byte 96), ``zero-tail`` (its last quarter zeroed), ``not-hdf5``
    (replaced by text)."""
    size = os.path.getsize(path)
    if how == "not-hdf5":
        with open(path, "wb") as fh:
            fh.write(b"nu,amplitude\n0.1,1.5\n" * 100)
        return
    with open(path, "r+b") as fh:
        if how.startswith("truncate"):
            fh.truncate(size * int(how[8:]) // 100)
        elif how == "offset96":
            fh.seek(96)
            fh.write(np.random.default_rng(1).integers(0, 256, 4096, dtype=np.uint8).tobytes())
        elif how == "zero-tail":
            fh.seek(size - size // 4)
            fh.write(bytes(size // 4))
        else:
            raise ValueError(f"how must be truncateNN, offset96, zero-tail or not-hdf5; got {how!r}")


@pytest.fixture(scope="session")
def damage():
    """The function that damages a store file in one of the ways the fault tests use."""
    return _damage


@pytest.fixture(scope="session")
def small_family(tmp_path_factory):
    """A family file: two steps of the c = 1 branch from nu = 0.05 (N = 384, L ~ 30), every point stored."""
    from nanoptera.cli import main

    p = tmp_path_factory.mktemp("family") / "f.h5"
    assert main(["trace", "--param", "nu", "--start", "0.05", "--stop", "0.3", "--c", "1", "--max-steps", "2",
                 "--out", str(p), "--quiet", "--n-points", "384", "--L-target", "30"]) == 0
    return p
