"""The ``nanoptera`` command line.

Each capability contributes its subcommands from its own module in this
package: a module ``nanoptera.cli.<name>`` defines ``register(subparsers)``,
which adds one or more parsers and sets ``func`` (a callable taking the parsed
arguments and returning an exit code). A ``ValueError`` raised by ``func`` is
printed as one line, its leading parameter name told as the option the user typed
(see :func:`nanoptera.cli._common.name_the_option`; a parser adds names that are not
its options' ``dest`` with ``set_defaults(option_of={"store": "--out"})``), and
exits with code 2.

A call imports only the module of its subcommand: the top-level help lists every
subcommand from :data:`_COMMANDS` (name -> module, one-line summary), so that
``nanoptera --help`` imports none of them and ``nanoptera wave`` not the sweep stack.
"""
from __future__ import annotations

import argparse
import importlib
import sys

# modules that contribute subcommands, in the order they are listed in --help
_MODULES = ("simulate", "wave", "families", "reduced", "sweep", "figures", "check", "stability", "chart")

#: subcommand -> (module, the one-line summary of --help), in the order of _MODULES. A module of
#: _MODULES whose subcommands are not listed here is imported for every parser; list them here
#: to load it only when one of its subcommands runs (tests/test_cli_startup.py checks the summaries)
_COMMANDS = {
    "simulate": ("simulate", "simulate an impact on the locally resonant chain"),
    "wave": ("wave", "traveling wave (nanopteron) of the mass-in-mass chain"),
    "trace": ("families", "trace a nanopteron family (continuation in nu or c)"),
    "antiresonance": ("families", "locate an anti-resonance on the computed tail"),
    "verify": ("families", "release stored family points on the lattice"),
    "plot": ("families", "plot a stored family (amplitude and tail amplitude)"),
    "map": ("reduced", "primary-pulse decay predicted by the nonlinear map and long-wave laws"),
    "sweep": ("sweep", "one observable over an (eps, nu) grid, on Dask, stored in HDF5"),
    "attenuation-map": ("sweep", "Fig. 5: V_N(eps~, nu) normalized, minima located"),
    "figures": ("figures", "regenerate the paper's figures as PNG files"),
    "check": ("check", "check that a family or sweep file is intact"),
    "stability": ("stability", "Floquet stability of a traveling wave or of a stored branch"),
    "stability-chart": ("chart", "stability verdicts of traveling waves over a (nu, c) grid"),
}


#: the end of ``nanoptera --help``: what every command's result says, and its exit codes


def _load(name: str):
    """The subcommand module ``nanoptera.cli.<name>``, or None for a capability not built yet."""
    try:
        return importlib.import_module(f"nanoptera.cli.{name}")
    except ModuleNotFoundError as exc:
        if exc.name == f"nanoptera.cli.{name}":
            return None
        raise


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The argument parser: every subcommand (``command=None``), or the full parser of
    ``command`` alone with every other subcommand listed by name and summary only (its module
    not imported)."""
    return _parser(None if command is None else {_COMMANDS[command][0]})


#: the exit codes of every subcommand (printed by ``nanoptera --help``)
EXIT_CODES = """exit codes:
  0  success
  1  computed, but the result failed its check (a wave not converged, a release
     that failed, a run that blew up, a damaged store found by `check`)
  2  bad input, told in one line: an option out of range, a request beyond this
     machine's memory or time budget (--allow-large overrides), an input file that
     is missing, damaged or not a nanoptera store, an output another process writes
  3  the Dask scheduler unreachable, or the cluster lost during a sweep (the points
     stored so far are kept; --resume continues)"""


#: the text after the subcommands in ``nanoptera --help``
EPILOG = """results:
  a computed result in --json has "status" (a string; docs/statuses.md lists them
  all), "message" (one line) and "success"; its keys are the Python names.

""" + EXIT_CODES


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (then exit code 2)."""

    def error(self, message):  # noqa: D102 - argparse's hook
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _warn_in_one_line(command: str):
    def show(message, category, filename, lineno, file=None, line=None):
        print(f"nanoptera {command}: warning: {message}", file=file or sys.stderr)
    return show


def _parser(load: set[str] | None) -> argparse.ArgumentParser:
    """The parser with the subcommand modules ``load`` (None: all) registered in full; the
    subcommands of the other modules of :data:`_COMMANDS` are listed by summary only."""
    from nanoptera import __version__

    parser = _Parser(
        prog="nanoptera",
        description="Traveling waves in locally resonant granular crystals.",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"nanoptera {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    listed = {module for module, _ in _COMMANDS.values()}
    for name in _MODULES:
        if name in listed and load is not None and name not in load:
            for cmd, (module, summary) in _COMMANDS.items():
                if module == name:
                    sub.add_parser(cmd, help=summary, add_help=False)
            continue
        module = _load(name)
        if module is not None:
            module.register(sub)
    from ._common import option_names

    for p in sub.choices.values():  # each subcommand's names for its error messages
        p.set_defaults(option_of={**option_names(p), **(p.get_default("option_of") or {})})
    return parser


def _command_of(argv: list[str]) -> str | None:
    """The subcommand named by ``argv`` if it is one of :data:`_COMMANDS` (the top-level
    options take no values, so it is the first word that is not an option)."""
    for word in argv:
        if word == "--":
            return None
        if not word.startswith("-"):
            return word if word in _COMMANDS else None
    return None


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    command = _command_of(argv)
    parser = _parser(set() if command is None else {_COMMANDS[command][0]})
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    import warnings

    from nanoptera._validation import allow_large

    try:
        with warnings.catch_warnings(), allow_large(bool(getattr(args, "allow_large", False))):
            warnings.showwarning = _warn_in_one_line(args.command)
            return int(args.func(args) or 0)
    except ValueError as exc:  # bad input: one clear line naming the option, exit code 2
        from ._common import name_the_option

        msg = name_the_option(str(exc), getattr(args, "option_of", None) or {})
        print(f"nanoptera {args.command}: error: {msg}", file=sys.stderr)
        return 2
    except ConnectionError as exc:  # no scheduler, or the cluster lost: exit code 3
        print(f"nanoptera {args.command}: error: {exc}", file=sys.stderr)
        return 3
    except MemoryError:
        print(f"nanoptera {args.command}: error: out of memory; ask for a smaller size (a grid, a chain, "
              f"a number of points)", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
