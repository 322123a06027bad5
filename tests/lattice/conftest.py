import numpy as np
import pytest

from nanoptera.lattice import Chain, InitialState


@pytest.fixture(scope="session")
def compressed():
    """A short chain whose contacts all stay compressed over t in [0, 1] (smooth RHS),
    with a mixed resonator mask, for convergence orders."""
    n = 10
    mask = np.array([0, 1, 1, 0, 1, 1, 1, 0, 1, 1], bool)
    chain = Chain(n_beads=n, eps=0.3, nu=0.5, resonators=mask)
    j = np.arange(n - 1)
    d = 1.0 + 0.3 * np.sin(1.3 * j)
    X = np.concatenate([[0.0], -np.cumsum(d)])
    X -= X.mean()
    rng = np.random.default_rng(1)
    V = 0.2 * rng.standard_normal(n)
    init = InitialState(X, V, X + 0.1 * rng.standard_normal(n), V + 0.1 * rng.standard_normal(n))
    return chain, init
