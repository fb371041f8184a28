"""The ``vrcatch-web`` sub-commands, apart from the library (one module per command group).

Each module exposes ``register(subparsers)``, which adds its sub-parser(s) and sets ``func``
(called with the parsed arguments, returning an exit code).  A module imports only the standard
library and :mod:`vrcatch_web.defaults` at import time; its handler imports the library module
it drives when it runs, so ``vrcatch-web --help`` does not load torch, viser, matplotlib or
numba (``benchmarks/cli_startup.py`` measures it).
"""

from __future__ import annotations

import argparse
import math
from typing import Any

#: sub-command modules, in the order ``--help`` lists them
COMMANDS: tuple[str, ...] = (
    "vrcatch_web.commands.serve",
    "vrcatch_web.commands.patriot_emulator",
    "vrcatch_web.commands.train",
    "vrcatch_web.commands.sessions",
    "vrcatch_web.commands.reproduce",
    "vrcatch_web.commands.study",
)

#: the help of every ``--scenario`` flag that also takes a packaged scenario's name
SCENARIO_HELP = "scenario TOML file, or a packaged scenario's name: kr6_2 (the paper's arm)"

#: the width a command lays its tables out at when its output is a file or a pipe: rich's
#: default there is 80 columns, which cuts a wide table's cells ("0.21…"), a figure lost
PIPED_WIDTH = 200


def report_console(**options: Any) -> Any:
    """A rich ``Console(**options)`` for a command's tables: a terminal's own width, and at
    least :data:`PIPED_WIDTH` columns when written to a file or a pipe, so no cell is cut."""
    from rich.console import Console

    console = Console(**options)
    if not console.is_terminal:
        console.width = max(console.width, PIPED_WIDTH)
    return console


def escape(text: object) -> str:
    """``text`` (an error, a path) for a rich markup string: its ``[...]`` shown, not taken for
    a tag (rich dropped ``[lerobot]`` from an install hint)."""
    from rich.markup import escape as rich_escape

    return rich_escape(str(text))


def _integer_at_least(low: int) -> Any:
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be an integer >= {low}, got {text!r}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"must be an integer >= {low}, got {text!r}")
        return value

    parse.__name__ = f"integer >= {low}"
    return parse


def number_in(low: float, high: float) -> Any:
    """An argparse ``type=``: a finite number in ``[low, high]`` (``nan``, ``inf`` refused, naming
    the option, before anything runs)."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not low <= value <= high:  # also refuses NaN
            raise argparse.ArgumentTypeError(
                f"must be a number in [{low:g}, {high:g}], got {text!r}"
            )
        return value

    parse.__name__ = f"number in [{low:g}, {high:g}]"
    return parse


#: argparse ``type=`` for a seed (numpy takes no negative one), for a count that may be zero
#: (test sets) and for a count of at least one: a bad value is refused before anything runs,
#: naming the option
seed_arg = _integer_at_least(0)
natural_arg = _integer_at_least(0)
count_arg = _integer_at_least(1)
