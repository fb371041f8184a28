"""``vrcatch-web patriot-emulator``: a Polhemus PATRIOT on a pseudo-terminal."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from vrcatch_web.commands import number_in

# the emulator's bounds (vrcatch_web.inputs.emulator is not imported before the command runs)
MAX_RATE = 1000.0
MAX_RESET_DELAY = 60.0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``patriot-emulator`` to the ``vrcatch-web`` command."""
    parser = subparsers.add_parser(
        "patriot-emulator",
        help="emulate a Polhemus PATRIOT on a pseudo-terminal",
        description="Open a pseudo-terminal that behaves like a PATRIOT tracker and print its "
        "path; then run e.g. `vrcatch-web serve --input patriot:PATH`.",
    )
    parser.add_argument(
        "--rate", type=number_in(1.0, MAX_RATE), default=60.0, help="output rate, Hz (1-1000)"
    )
    parser.add_argument("--stations", type=int, choices=(1, 2), default=1)
    parser.add_argument(
        "--link", type=Path, default=None, help="keep a symlink at this path pointing to the pty"
    )
    parser.add_argument(
        "--reset-delay",
        type=number_in(0.0, MAX_RESET_DELAY),
        default=1.0,
        help="seconds a Ctrl-Y warm reset takes (0-60)",
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the emulator until Ctrl-C."""
    from vrcatch_web.inputs.emulator import PatriotEmulator

    try:
        emulator = PatriotEmulator(
            rate=args.rate, stations=args.stations, link=args.link, reset_delay=args.reset_delay
        )
        path = emulator.start()
    except ValueError as exc:
        print(f"patriot-emulator: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # no pty left, or the link cannot be made (permissions, a long name)
        what = f"a pty and the link {args.link}" if args.link else "a pty"
        print(f"patriot-emulator: cannot create {what}: {exc}", file=sys.stderr)
        return 2
    shown = f"{args.link} -> {path}" if args.link else path
    print(f"PATRIOT emulator on {shown} ({args.stations} station(s), {args.rate:g} Hz)")
    print(
        f"try: vrcatch-web serve --input patriot:{args.link or path}   (Ctrl-C stops)", flush=True
    )
    try:
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        pass
    finally:
        emulator.stop()
    return 0
