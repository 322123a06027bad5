"""The integrator names are listed once (nanoptera.lattice.METHOD_NAMES, importable without numba);
the lattice's table, the integrators' own names and both command-line parsers follow it."""
import subprocess
import sys

from nanoptera.cli import build_parser
from nanoptera.lattice import METHOD_NAMES


def _choices(parser, command):
    sub = parser._subparsers._group_actions[0].choices[command]
    (method,) = [a for a in sub._actions if a.dest == "method"]
    return tuple(method.choices)


def test_integrator_names_agree_everywhere():
    from nanoptera.lattice import METHODS

    assert tuple(METHODS) == METHOD_NAMES
    assert all(cls.name == name for name, cls in METHODS.items())  # the class says its own name
    parser = build_parser()
    assert _choices(parser, "simulate") == _choices(parser, "sweep") == METHOD_NAMES


def _fresh_python(code: str) -> str:
    """stdout of ``code`` run in a new interpreter (nothing imported yet)."""
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    return p.stdout.strip()


def test_method_names_and_the_cli_parser_load_no_numba():
    # a bad --method is refused by the parser, before the lattice (numba) is imported
    assert _fresh_python("import sys; from nanoptera.cli import build_parser; build_parser(); "
                         "from nanoptera.lattice import METHOD_NAMES; print('numba' in sys.modules)") == "False"


def test_lattice_simulate_is_the_function_also_after_its_module_is_imported():
    # the function lives in nanoptera.lattice.simulation: no submodule shadows the public name
    assert _fresh_python("import nanoptera.lattice.simulation, inspect; from nanoptera.lattice import simulate; "
                         "import nanoptera.lattice as L; "
                         "print(inspect.isfunction(simulate), inspect.isfunction(L.simulate))") == "True True"
