"""The ``gyroqual`` command line. Each module in this package adds one or more subcommands.

A module defines ``register(subparsers)``, adding its parsers with ``set_defaults(func=...)``;
``func(args)`` returns the exit code. Bad input exits 2 with one line on stderr.

Only the module of the command given is imported (:data:`COMMANDS`), and a module imports
what its command runs inside the command's function, so ``gyroqual analyze --help`` loads
neither the web stack nor the analysis core.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

#: Subcommand -> the module of this package whose ``register`` adds it.
COMMANDS: dict[str, str] = {
    "access-table": "accounts",
    "analyze": "analyze",
    "create-user": "accounts",
    "dispatch": "requeue",
    "generated": "generated",
    "migrate": "db",
    "report": "report",
    "requeue-runs": "requeue",
    "seed-demo": "demo",
    "simulate": "simulate",
    "verify-audit": "audit",
    "verify-report": "report",
}


class CliError(Exception):
    """Bad input: printed as one line, exit 2."""


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser; with a known ``command``, only the module that registers it is imported."""
    parser = argparse.ArgumentParser(prog="gyroqual", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    # top-level help or an unknown command: every command, for the usage message
    modules = [COMMANDS[command]] if command in COMMANDS else sorted(set(COMMANDS.values()))
    for name in modules:
        importlib.import_module(f"{__name__}.{name}").register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(argv[0] if argv else None)
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except CliError as exc:
        print(f"gyroqual {args.command}: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
