"""The ``vrcatch-web`` sub-commands, apart from the library (one module per command group).

Each module exposes ``register(subparsers)``, which adds its sub-parser(s) and sets ``func``
(called with the parsed arguments, returning an exit code).  A module imports only the standard
library and :mod:`vrcatch_web.defaults` at import time; its handler imports the library module
it drives when it runs, so ``vrcatch-web --help`` does not load torch, viser, matplotlib or
numba (``benchmarks/cli_startup.py`` measures it).
"""

from __future__ import annotations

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
