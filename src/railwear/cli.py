"""The ``railwear`` command line: one command with subcommands.

Each subcommand lives in the module of the physics it exposes and provides
``register(subparsers)``; this module only collects them, so that areas of the code can add
commands without touching each other. An :class:`~railwear.errors.InputError` is printed as a
one-line message (exit status 2), never as a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from railwear import __version__
from railwear.errors import InputError

#: Modules that provide ``register(subparsers)``; each registers one or more subcommands.
COMMAND_MODULES: list[str] = [
    "railwear.contact.cli",
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="railwear",
        description="Wheel-rail contact, vehicle-track simulation and track layout optimisation "
        "for minimum wheel wear.",
    )
    parser.add_argument("--version", action="version", version=f"railwear {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except InputError as exc:
        print(f"railwear {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except FileNotFoundError as exc:
        print(f"railwear {args.command}: error: file not found: {exc.filename}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
