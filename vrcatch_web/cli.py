"""The ``vrcatch-web`` command: one sub-command per job, registered by :mod:`vrcatch_web.commands`.

Each entry of :data:`~vrcatch_web.commands.COMMANDS` names a light module exposing
``register(subparsers)``, which adds its sub-parser and sets ``func`` (called with the parsed
arguments, returning an exit code); the handler imports the library when it runs, so building
the parser imports no torch, viser, matplotlib or numba.  A bare ``vrcatch-web`` runs ``serve``.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from vrcatch_web import __version__
from vrcatch_web.commands import COMMANDS

__all__ = ["COMMANDS", "build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    """The full argument parser with every registered sub-command."""
    parser = argparse.ArgumentParser(
        prog="vrcatch-web",
        description="Teach a KUKA KR6 to catch a thrown ball by demonstration (browser UI).",
    )
    parser.add_argument("--version", action="version", version=f"vrcatch-web {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module_name in COMMANDS:
        importlib.import_module(module_name).register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script."""
    args_list = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    if not args_list or (
        args_list[0].startswith("-") and args_list[0] not in ("-h", "--help", "--version")
    ):
        args_list = ["serve", *args_list]
    args = parser.parse_args(args_list)
    return int(args.func(args) or 0)


if __name__ == "__main__":
    raise SystemExit(main())
