"""The ``primitives`` command line: built-in commands plus those other packages plug in."""

from __future__ import annotations

import argparse
import os
import sys
from importlib.metadata import entry_points

from primitives.runs.lifecycle import RunInUseError

COMMAND_GROUP = "diffdrive_primitives.commands"
"""Entry-point group through which other packages (the composer) add subcommands."""


def build_parser() -> argparse.ArgumentParser:
    """The full parser: this package's commands, then every plugged-in one."""
    from primitives.cli import catalog, export, select, sweep, train

    parser = argparse.ArgumentParser(prog="primitives", description="Train, export, compose and inspect skills.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in (train, export, select, catalog, sweep):
        module.add_parsers(sub)
    for ep in sorted(entry_points(group=COMMAND_GROUP), key=lambda e: e.name):
        ep.load()(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run one command; a user error prints one line and exits 2."""
    os.environ.setdefault("RERUN_ANALYTICS", "0")
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ValueError, FileNotFoundError, FileExistsError, PermissionError, RunInUseError) as error:
        print(f"primitives {args.command}: error: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"primitives {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
