"""The ``nanoptera`` command line.

Each capability contributes its subcommands from its own module in this
package: a module ``nanoptera.cli.<name>`` defines ``register(subparsers)``,
which adds one or more parsers and sets ``func`` (a callable taking the parsed
arguments and returning an exit code).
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
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except ValueError as exc:  # bad input: one clear line, exit code 2
        print(f"nanoptera {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
