"""The integrator names are spelled in three places on purpose (the CLI parsers must not import
the numba lattice just to build --help); this keeps the copies equal to the lattice's own table."""
import argparse

from nanoptera.cli import simulate as cli_simulate
from nanoptera.lattice.simulate import METHODS as LATTICE_METHODS
from nanoptera.sweeps.observables import METHODS as SWEEP_METHODS


def test_integrator_names_agree_everywhere():
    parser = argparse.ArgumentParser()
    cli_simulate.register(parser.add_subparsers())
    sim = parser._subparsers._group_actions[0].choices["simulate"]
    (method,) = [a for a in sim._actions if a.dest == "method"]
    assert set(method.choices) == set(LATTICE_METHODS) == set(SWEEP_METHODS)
