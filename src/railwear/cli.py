"""The ``railwear`` command line: one command with subcommands.

Each subcommand lives in the module of the physics it exposes and provides
``register(subparsers)``; this module only collects them, so that areas of the code can add
commands without touching each other. An :class:`~railwear.errors.InputError` is printed as a
one-line message (exit status 2), never as a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import re
import signal
import sys
import threading

from railwear import __version__
from railwear.errors import InputError, SolverError

#: Modules that provide ``register(subparsers)``; each registers one or more subcommands.
COMMAND_MODULES: list[str] = [
    "railwear.contact.cli",
    "railwear.dynamics.cli",
    "railwear.study.cli",
    "railwear.contact.creep_cli",
]


class OneLineParser(argparse.ArgumentParser):
    """argparse with its errors in one line (the input rule: a clear one-line message naming
    the field, exit 2), not the usage block followed by the message."""

    def error(self, message: str):  # type: ignore[override]
        print(f"{self.prog}: error: {message} (see {self.prog} --help)", file=sys.stderr)
        sys.exit(2)


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="railwear",
        description="Wheel-rail contact, vehicle-track simulation and track layout optimisation "
        "for minimum wheel wear.",
    )
    parser.add_argument("--version", action="version", version=f"railwear {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    sub.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


_NEGATIVE_VALUE = re.compile(r"^-([0-9.]|inf)")


def _join_negative_values(argv: list[str]) -> list[str]:
    """Let ``--y-mm -10:10:0.5`` mean ``--y-mm=-10:10:0.5``: argparse would otherwise read a
    value that starts with '-' but is not a plain number as an option. No option of railwear
    starts with '-' and a digit, so this cannot swallow an option."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        tok = argv[i]
        if (tok.startswith("--") and "=" not in tok and i + 1 < len(argv)
                and _NEGATIVE_VALUE.match(argv[i + 1])):
            out.append(f"{tok}={argv[i + 1]}")
            i += 2
            continue
        out.append(tok)
        i += 1
    return out


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = parser.parse_args(_join_negative_values(argv))
    except SystemExit as exc:  # a usage error (one line, OneLineParser), --help, --version
        return int(exc.code or 0) if not isinstance(exc.code, str) else 2
    old_term = None
    if threading.current_thread() is threading.main_thread():
        # SIGTERM ends a command as Ctrl-C does: one line, exit 130 (the study commands install
        # their own stop handlers on top; a simulation defers both to a safe point)
        old_term = signal.signal(signal.SIGTERM, signal.default_int_handler)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print(f"railwear {args.command}: interrupted", file=sys.stderr)
        return 130
    except InputError as exc:
        print(f"railwear {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except SolverError as exc:
        print(f"railwear {args.command}: {exc}", file=sys.stderr)
        return 1
    except FileNotFoundError as exc:
        print(f"railwear {args.command}: error: file not found: {exc.filename}", file=sys.stderr)
        return 2
    finally:
        if old_term is not None:
            signal.signal(signal.SIGTERM, old_term)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
