"""``vrcatch-web sessions list|show NAME|repair NAME|export NAME...|rerun NAME|compare NAME...``:
the recorded sessions."""

from __future__ import annotations

import argparse
import logging
from pathlib import Path
from typing import Any

from vrcatch_web.commands import escape
from vrcatch_web.defaults import DEFAULT_SESSIONS_DIR

DESCRIPTION = (
    "List, inspect or repair the recorded sessions of --sessions-dir.  A session lives in "
    "sessions/<name>/: meta.json (what it was recorded with), throws.jsonl (one JSON line per "
    "finished throw, fsynced when the throw ends) and .lock (held by the one process writing "
    "it).  A damaged session is listed as damaged, with the file and the reason.  repair drops a "
    "torn last line and removes an unfinished creation.  Symlinks inside a session folder are "
    "refused, never followed.  export NAME... --format lerobot --out DIR writes the sessions' "
    "throws as one LeRobotDataset v3.0 folder (one episode per throw; needs pyarrow, the "
    "lerobot extra).  rerun NAME --out FILE.rrd writes one session as a rerun recording (the "
    "ball, tcp, hand, grip and outcome of every throw; needs rerun-sdk, the rerun extra).  "
    "compare NAME... gives, per input source (mouse, patriot, webxr -- its controller and a "
    "tracked hand apart --, simulated, ...), the operator's catch ratio with its Wilson 95 % "
    "interval, reaction time, hand path length, peak speed, the catch-point spread of similar "
    "throws and the coverage of the paper's network trained on the source's catches, with its "
    "Wilson interval (docs/webxr.md); --plot FILE draws the ratios and coverages.  The formats "
    "are documented in docs/formats.md."
)


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``vrcatch-web sessions list|show NAME|repair NAME|export NAME...|rerun NAME``."""
    parser = subparsers.add_parser(
        "sessions",
        help="list, inspect, repair or export recorded sessions (LeRobot, rerun)",
        description=DESCRIPTION,
    )
    parser.add_argument("action", choices=("list", "show", "repair", "export", "rerun", "compare"))
    parser.add_argument(
        "name",
        nargs="*",
        help="session name (one for show / repair / rerun; show also takes a folder path); "
        "export and compare take one or more",
    )
    parser.add_argument("--sessions-dir", type=Path, default=DEFAULT_SESSIONS_DIR)
    parser.add_argument(
        "--format",
        choices=("lerobot",),
        default="lerobot",
        help="export format: LeRobotDataset v3.0 (the one there is)",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=None,
        help="export: the dataset folder (new or empty); rerun: the recording (a new FILE.rrd)",
    )
    parser.add_argument(
        "--plot",
        type=Path,
        default=None,
        metavar="FILE",
        help="compare: a PNG of the ratios and coverages",
    )
    parser.add_argument(
        "--no-coverage",
        action="store_true",
        help="compare: leave out the coverage of a network trained on each source's catches "
        "(one training per source)",
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """List, show or repair; 1 on a session error, 2 on a missing NAME."""
    from rich.table import Table

    from vrcatch_web import sessions
    from vrcatch_web.commands import report_console

    console = report_console(soft_wrap=True)  # paths in messages stay whole, for copy and paste
    if args.action == "list":
        if not Path(args.sessions_dir).is_dir():
            if Path(args.sessions_dir).exists():
                console.print(
                    f"[red]--sessions-dir {escape(args.sessions_dir)}: is not a folder[/red]"
                )
                return 1
            console.print(
                f"no sessions: {args.sessions_dir} does not exist (serve and demo create it "
                "with their first session)"
            )
            return 0
        table = Table(title=f"sessions in {args.sessions_dir}")
        for column in ("name", "throws", "created", "problem"):
            table.add_column(column)
        for info in sessions.list_sessions(args.sessions_dir):
            problem = f"damaged: {info.problem}" if info.damaged else ""
            table.add_row(info.name, str(info.throws), info.created or "", problem)
        console.print(table)
        return 0
    if not args.name:
        console.print(f"[red]sessions {args.action}: give a session NAME[/red]")
        return 2
    if args.action == "export":
        return _export(args, console)
    if args.action == "rerun":
        return _rerun(args, console)
    if args.action == "compare":
        return _compare(args, console)
    if len(args.name) > 1:
        console.print(f"[red]sessions {args.action}: give one session NAME[/red]")
        return 2
    name = args.name[0]
    try:
        if args.action == "show":
            where = Path(name) if "/" in name else name  # a folder path or a name
            session = sessions.load_session(where, args.sessions_dir)
            counts = {o: sum(r.outcome == o for r in session.throws) for o in sessions.OUTCOMES}
            table = Table(title=f"session {session.name}")
            table.add_column("field")
            table.add_column("value")
            meta = session.meta
            for key in ("created", "software_version", "input", "time_scale", "simulated"):
                table.add_row(key, str(meta[key]))
            table.add_row("catch_with", str(meta["catch_with"]))
            table.add_row("physics", str(meta["physics"]))
            for key in sessions.RECORDED_KEYS:
                values = meta["recorded"][key]
                if len(values) > 1:  # the meta's single value does not tell it all
                    table.add_row(f"recorded {key}", ", ".join(map(str, values)))
            table.add_row("throws", str(len(session.throws)))
            for outcome, n in counts.items():
                table.add_row(outcome, str(n))
            demos = sum(r.controller == "operator" for r in session.throws)
            table.add_row("demonstrations (operator)", str(demos))
            if demos:
                table.add_row("demonstrations by source", _sources_cell(session.throws))
            table.add_row("robot alone (policy)", str(len(session.throws) - demos))
            caught = len(sessions.caught_records(session))
            table.add_row("caught demonstrations (data set)", str(caught))
            if meta["physics"] == "mujoco":  # both verdicts of each throw (docs/physics.md)
                sphere = sum(bool(r.extra.get("sphere_caught")) for r in session.throws)
                table.add_row("sphere catches (paper's rule, same run)", str(sphere))
            console.print(table)
            for message in session.dropped:
                console.print(f"[yellow]dropped: {escape(message)}[/yellow]")
        else:  # repair
            if not sessions.session_path(name, args.sessions_dir).is_dir():
                console.print(f"[red]session {name!r} does not exist in {args.sessions_dir}[/red]")
                return 1
            # what it repairs is printed here once, not also as the library's logged warnings
            quiet = logging.getLogger(sessions.__name__)
            level = quiet.level
            quiet.setLevel(logging.ERROR)
            try:
                repaired = sessions.repair_session(name, args.sessions_dir)
            finally:
                quiet.setLevel(level)
            for message in repaired or ["nothing to repair"]:
                console.print(message)
    except (
        sessions.SessionError,
        sessions.SessionLockedError,
        ValueError,
        OSError,
    ) as exc:
        console.print(f"[red]{escape(exc)}[/red]")
        return 1
    return 0


def _export(args: argparse.Namespace, console: Any) -> int:
    """Write the sessions as a LeRobotDataset; 1 on a session or format error, 2 without --out."""
    from vrcatch_web import lerobot, sessions

    if args.out is None:
        console.print("[red]sessions export: give --out DIR, the dataset folder[/red]")
        return 2
    names = [Path(n) if "/" in n else n for n in args.name]  # folder paths or names
    try:
        summary = lerobot.export_sessions(names, args.out, sessions_dir=args.sessions_dir)
    except (sessions.SessionError, ValueError, OSError, ImportError) as exc:
        console.print(f"[red]{escape(exc)}[/red]")
        return 1
    console.print(
        f"{summary.episodes} episodes (throws), {summary.frames} frames from "
        f"{', '.join(summary.sessions)} written to {summary.root} (LeRobotDataset v3.0)"
    )
    return 0


def _rerun(args: argparse.Namespace, console: Any) -> int:
    """Write one session as a rerun recording; 1 on a session or file error, 2 on bad usage."""
    from vrcatch_web import rerun_export, sessions

    if len(args.name) != 1 or args.out is None:
        console.print("[red]sessions rerun: give one session NAME and --out FILE.rrd[/red]")
        return 2
    name = args.name[0]
    where = Path(name) if "/" in name else name  # a folder path or a name
    try:
        summary = rerun_export.export_rrd(where, args.out, sessions_dir=args.sessions_dir)
    except (sessions.SessionError, ValueError, OSError, ImportError) as exc:
        console.print(f"[red]{escape(exc)}[/red]")
        return 1
    console.print(
        f"{summary.throws} throws ({summary.samples} control ticks) of session {summary.session} "
        f"written to {summary.path}; open it with: rerun {summary.path}"
    )
    return 0


def _sources_cell(throws: list[Any]) -> str:
    """The operator's throws per input source, as ``sessions compare`` makes its rows of them
    (``webxr controller/right: 40, webxr hand/right: 12``); a malformed record says what is
    wrong in the cell, and the rest of the session still shows."""
    from collections import Counter

    from vrcatch_web import interfaces

    try:
        by_source = Counter(interfaces.source_of(r) for r in throws if r.controller == "operator")
    except ValueError as bad:
        return f"[red]{escape(bad)}[/red]"
    return ", ".join(f"{source}: {n}" for source, n in sorted(by_source.items()))


def _compare(args: argparse.Namespace, console: Any) -> int:
    """``sessions compare NAME...``: one row per input source; 1 on a session error."""
    from rich.table import Table

    from vrcatch_web import interfaces, sessions

    try:
        if args.plot is not None:
            from vrcatch_web.files import check_figure_format, check_writable

            check_writable(check_figure_format(args.plot, "--plot"), "--plot")
        rows = interfaces.compare(
            args.name,
            args.sessions_dir,
            coverage=not args.no_coverage,
            progress=lambda source: (
                console.print(f"{source}: training its network ...")
                if not args.no_coverage
                else None
            ),
        )
    except (sessions.SessionError, sessions.SessionLockedError, ValueError, OSError) as exc:
        console.print(f"[red]{escape(exc)}[/red]")
        return 1
    for title, columns, cells, note in interfaces.tables(rows, not args.no_coverage):
        table = Table(title=title)
        for column in columns:
            table.add_column(column)
        for row in cells:
            table.add_row(*row)
        console.print(table)
        console.print(note)
    if args.plot is not None and rows:
        from vrcatch_web.files import save_figure

        try:
            save_figure(interfaces.comparison_figure(rows), args.plot)
        except (OSError, RuntimeError, ValueError) as exc:  # e.g. .pgf without LaTeX
            console.print(f"[red]--plot {escape(args.plot)}: not written ({escape(exc)})[/red]")
            return 1
        console.print(f"plot: {args.plot}")
    return 0
