"""``vrcatch-web study NAME``: a study beyond the paper, run as a resumable parallel sweep
(``--backend loky|dask|ray``, through joblib; ``--scheduler ADDRESS`` for a cluster).

Each study is its own sub-parser, so ``study NAME --help`` says what that study sweeps by
default, how long its default run takes and what it writes.  The defaults quoted here are
literals (importing :mod:`vrcatch_web.studies` would load torch); ``tests/test_cli.py`` checks
that they equal :data:`vrcatch_web.studies.STUDIES`.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any, NamedTuple, NoReturn

from vrcatch_web.commands import escape
from vrcatch_web.defaults import DEFAULT_STUDY_BACKEND, PHYSICS_MODES, STUDY_BACKENDS


class StudyHelp(NamedTuple):
    """What ``study NAME --help`` says about one study."""

    summary: str
    sweep: str  # the option --values overrides (a key of the study's defaults)
    values: tuple[Any, ...]  # its default values
    seeds: int  # default seeds per point
    points: int  # points of the default run
    seconds: int  # wall time of the default run, --jobs 2 (measured, docs/studies.md)
    inside: str = ""  # what each point sweeps inside itself, if anything


#: per study, in the order of :data:`vrcatch_web.studies.STUDIES`
STUDY_HELP: dict[str, StudyHelp] = {
    "min-demos": StudyHelp(
        "coverage of Experiment 2 against the number of trials N; the smallest N whose Wilson "
        "95 % lower bound reaches 90 %",
        "ns",
        (5, 10, 20, 30, 50, 100, 200),
        10,
        70,
        69,
    ),
    "sampling": StudyHelp(
        "learning sets chosen at random, equally distributed (Sobol, Latin hypercube) or by "
        "active learning (an ensemble's disagreement picks the next throws)",
        "strategies",
        ("random", "sobol", "lhs", "active"),
        5,
        20,
        392,
        "each point also sweeps the learning-set sizes 10, 20, 30, 50, 100",
    ),
    "variable-start": StudyHelp(
        "constraint C1 lifted (start drawn in a box, 6 inputs): trials needed for 90 % beside "
        "the paper's 2,500-10,000",
        "ns",
        (50, 100, 200, 500, 1000, 2500),
        3,
        18,
        18,
    ),
    "sphere": StudyHelp(
        "coverage against the detection-sphere radius (100 trials)",
        "detection_radii",
        (0.02, 0.03, 0.04, 0.05, 0.075, 0.1),
        5,
        30,
        33,
    ),
    "ceiling": StudyHelp(
        "the oracle and the learned model (100 trials), ideal and realistic arm timing, against "
        "the observation delay",
        "delays",
        (0.0, 0.1, 0.2, 0.3, 0.4),
        10,
        10,
        20,
        "each point evaluates every delay (one point per seed)",
    ),
}


#: the learners and samplings of ``min-demos --learner/--sampling`` (literals, as above;
#: tests/test_cli.py checks them against vrcatch_web.learners.LEARNERS and studies.SAMPLINGS)
LEARNERS = ("paper", "wide", "two-layer", "ensemble", "gp", "knn")
SAMPLINGS = ("random", "sobol", "lhs", "gp-variance")


def _names(choices: tuple[str, ...]) -> Any:
    """An argparse type: comma-separated names out of ``choices``, or ``all``."""

    def parse(text: str) -> list[str]:
        names = [p.strip() for p in text.split(",") if p.strip()]
        if names == ["all"]:
            return list(choices)
        bad = [n for n in names if n not in choices]
        if bad or not names:
            raise argparse.ArgumentTypeError(
                f"{', '.join(bad) or repr(text)}: choose from {', '.join(choices)} or all"
            )
        return names

    return parse


def _parse_values(text: str) -> list[Any]:
    """``--values``: comma-separated numbers (ints stay ints) or names."""
    values: list[Any] = []
    for part in filter(None, (p.strip() for p in text.split(","))):
        try:
            number = float(part)
            values.append(int(number) if number.is_integer() and "." not in part else number)
        except ValueError:
            values.append(part)
    if not values:
        raise argparse.ArgumentTypeError(f"expected a comma-separated list, got {text!r}")
    return values


def describe(name: str) -> str:
    """The description of ``study NAME --help``: the sweep, the time, the files."""
    h = STUDY_HELP[name]
    values = ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in h.values)
    inside = f"  {h.inside[0].upper()}{h.inside[1:]}." if h.inside else ""
    return (
        f"{h.summary}.  Sweeps by default {h.sweep} = {values} (--values replaces them), "
        f"{h.seeds} seeds each (--seeds): {h.points} points.{inside}  "
        f"The default run took {h.seconds} s "
        "with --jobs 2 on this project's shared 2-core machine (measured, docs/studies.md); "
        "finished points are kept and a rerun reuses them.  Writes DIR/points/*.json (one per "
        f"point), DIR/{name}.json (summary and rows), DIR/{name}.csv and DIR/{name}.png."
    )


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``vrcatch-web study NAME``, one sub-parser per study."""
    parser = subparsers.add_parser(
        "study",
        help="run a study beyond the paper (min-demos, sampling, variable-start, sphere, ceiling)",
        description="Run a study as a resumable parallel sweep; writes JSON, CSV and a PNG plot.  "
        "`vrcatch-web study NAME --help` says what NAME sweeps, how long it takes and what it "
        "writes.",
    )
    options = argparse.ArgumentParser(add_help=False)
    options.add_argument(
        "--seeds", type=int, default=None, help="seeds per point (default: the study's)"
    )
    options.add_argument(
        "--jobs",
        type=int,
        default=max(1, os.cpu_count() or 1),
        help="worker processes of --backend loky (default: all cores; dask and ray use every "
        "worker of their cluster)",
    )
    options.add_argument(
        "--backend",
        choices=STUDY_BACKENDS,
        default=DEFAULT_STUDY_BACKEND,
        help="where the points run, through joblib: loky (default: --jobs processes here), "
        "dask (the workers of the scheduler at --scheduler; pip install 'vrcatch_web[cluster]') "
        "or ray (the Ray cluster at --scheduler, or a local one; needs ray)",
    )
    options.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="the cluster's address for --backend dask (tcp://HOST:8786) or ray (HOST:6379)",
    )
    options.add_argument("--out", type=Path, required=True, help="output directory")
    options.add_argument(
        "--values",
        type=_parse_values,
        default=None,
        help="override the swept values, comma-separated (e.g. 5,10,20)",
    )
    options.add_argument(
        "--throws", type=int, default=None, help="Experiment 2 throws per point (default 1000)"
    )
    options.add_argument(
        "--physics",
        choices=PHYSICS_MODES,
        default=None,
        help="mujoco: also run each point's Experiment-2 throws through MuJoCo and report the "
        "physical catches (pooled, Wilson 95 %%) beside the sphere's (min-demos, "
        "variable-start, sphere; needs the physics extra; about 26 s more per 1,000 throws; "
        "docs/physics.md)",
    )
    names = parser.add_subparsers(dest="name", metavar="NAME", required=True, help="the study")
    for name in sorted(STUDY_HELP):
        sub = names.add_parser(
            name,
            parents=[options],
            help=STUDY_HELP[name].summary.split(";")[0].replace("%", "%%"),  # argparse formats help
            description=describe(name),
        )
        if name == "min-demos":
            sub.add_argument(
                "--learner",
                type=_names(LEARNERS),
                default=None,
                metavar="NAME[,NAME]",
                help="learners side by side, on the same demonstrations and Experiment-2 throws, "
                f"with the fidelity defaults (projection, batch NI): {', '.join(LEARNERS)} or "
                "all (docs/studies.md); without it, the paper's network in fast mode",
            )
            sub.add_argument(
                "--sampling",
                type=_names(SAMPLINGS),
                default=None,
                metavar="NAME[,NAME]",
                help="how the demonstrations are chosen (with --learner; default random): "
                f"{', '.join(SAMPLINGS)} or all",
            )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the study, print its table and the files written."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn
    from rich.table import Table

    from vrcatch_web import studies
    from vrcatch_web.commands import report_console

    study = studies.STUDIES[args.name]

    def refuse(message: str) -> NoReturn:
        print(f"vrcatch-web study: error: {message}", file=sys.stderr)
        raise SystemExit(2)

    if args.out.exists() and not args.out.is_dir():
        refuse(f"--out {args.out}: exists and is not a folder")
    options: dict[str, Any] = {}
    if args.values is not None:
        key = study.sweep[0] if study.sweep else ("delays" if args.name == "ceiling" else None)
        if key is None:
            refuse(f"study {args.name}: --values has nothing to sweep")
        options[key] = args.values
    if args.throws is not None:
        if args.throws < 1:
            refuse("--throws must be >= 1")
        options["throws"] = args.throws
    if args.physics is not None:
        options["physics"] = args.physics
    learner = getattr(args, "learner", None)
    sampling = getattr(args, "sampling", None)
    if sampling is not None and learner is None:
        refuse("--sampling needs --learner (the learners side by side)")
    if learner is not None:
        options["learners"] = learner
        options["samplings"] = sampling or ["random"]
    if args.seeds is not None and args.seeds < 1:
        refuse("--seeds must be >= 1")
    if args.jobs < 1:
        refuse("--jobs must be >= 1")
    if args.backend == "dask" and args.scheduler is None:
        refuse("--backend dask needs --scheduler ADDRESS (a dask scheduler, tcp://HOST:8786)")
    if args.scheduler is not None and args.backend == "loky":
        refuse("--scheduler is for --backend dask or ray")
    console = Console(stderr=True)
    with Progress(
        "[progress.description]{task.description}",
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=console,
    ) as progress:
        task = progress.add_task(f"study {args.name}", total=None)

        def on_progress(done: int, total: int, point: Any) -> None:
            progress.update(task, completed=done, total=total)

        streams: list[Any] = []

        def on_streams(done: int, total: int) -> None:  # the GP-variance streams, first
            if not streams:
                streams.append(progress.add_task("GP-variance streams (one per seed)", total=total))
            progress.update(streams[0], completed=done, total=total)

        try:
            result = studies.run_study(
                args.name,
                args.out,
                seeds=args.seeds,
                jobs=args.jobs,
                options=options,
                on_progress=on_progress,
                on_streams=on_streams,
                backend=args.backend,
                scheduler=args.scheduler,
            )
        except (ValueError, OSError) as exc:
            console.print(f"[red]error:[/red] {escape(exc)}")
            return 2
        except KeyboardInterrupt:  # Ctrl-C: the finished points are on disk, say so
            kept = len(list((Path(args.out) / "points").glob("*.json")))
            console.print(
                f"[yellow]stopped (Ctrl-C):[/yellow] {kept} point(s) kept in "
                f"{escape(Path(args.out) / 'points')}; the same command reuses the ones it "
                "asks for and computes the rest"
            )
            return 130
    header, rows = studies.table_rows(result.summary)
    table = Table(title=f"{study.title} ({result.summary['seeds']} seeds)")
    for column in header:
        table.add_column(column)
    for row in rows:
        table.add_row(*row)
    out = report_console()
    out.print(table)
    for key, value in result.summary.items():
        if key.startswith("smallest"):
            out.print(f"{key}: {value}")
    for why in result.not_reused:
        console.print(f"[yellow]{escape(why)}[/yellow]")
    out.print(
        f"{result.computed} points computed, {result.reused} reused, "
        f"{result.seconds:.1f} s; wrote " + ", ".join(str(p) for p in result.files.values())
    )
    return 0
