"""The ``nanoptera`` command line.

Each capability contributes its subcommands from its own module in this
package: a module ``nanoptera.cli.<name>`` defines ``register(subparsers)``,
which adds one or more parsers and sets ``func`` (a callable taking the parsed
arguments and returning an exit code). A ``ValueError`` raised by ``func`` is
printed as one line, its leading parameter name told as the option the user typed
(see :func:`nanoptera.cli._common.name_the_option`; a parser adds names that are not
its options' ``dest`` with ``set_defaults(option_of={"n_beads": "--beads"})``), and
exits with code 2.
"""
from __future__ import annotations

import argparse
import importlib
import sys

# modules that contribute subcommands, in the order they are listed in --help
_MODULES = ("simulate", "wave", "families", "reduced", "sweep", "figures")


def build_parser() -> argparse.ArgumentParser:
    from nanoptera import __version__

    parser = argparse.ArgumentParser(
        prog="nanoptera",
        description="Traveling waves in locally resonant granular crystals.",
    )
    parser.add_argument("--version", action="version", version=f"nanoptera {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in _MODULES:
        try:
            module = importlib.import_module(f"nanoptera.cli.{name}")
        except ModuleNotFoundError as exc:  # a capability not built yet
            if exc.name == f"nanoptera.cli.{name}":
                continue
            raise
        module.register(sub)
    from ._common import option_names

    for p in sub.choices.values():  # each subcommand's names for its error messages
        p.set_defaults(option_of={**option_names(p), **(p.get_default("option_of") or {})})
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except ValueError as exc:  # bad input: one clear line naming the option, exit code 2
        from ._common import name_the_option

        msg = name_the_option(str(exc), getattr(args, "option_of", None) or {})
        print(f"nanoptera {args.command}: error: {msg}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
