"""The ``ligsim`` command line: wires public functions together, nothing more.

Each command group lives in its own module exposing ``register(subparsers)``; a command's
handler returns an exit code. Errors a user can cause print one clear line, no traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from ligsim._errors import LigError

__all__ = ["main"]

#: Command modules, each with ``register(subparsers)``.
COMMANDS = ("ligsim.cli.model_cmd", "ligsim.cli.run_cmd", "ligsim.cli.torque_cmd",
            "ligsim.cli.reproduce_cmd", "ligsim.cli.fit_cmd")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every command registered."""
    parser = argparse.ArgumentParser(
        prog="ligsim", description="Ligament-level joint biomechanics."
    )
    parser.add_argument("--version", action="version", version=_version())
    sub = parser.add_subparsers(dest="command", required=True)
    for name in COMMANDS:
        importlib.import_module(name).register(sub)
    return parser


def _version() -> str:
    from ligsim import __version__

    return f"ligsim {__version__}"


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``ligsim`` console script."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.handler(args) or 0)
    except (LigError, FileExistsError, FileNotFoundError) as exc:
        print(f"ligsim: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
