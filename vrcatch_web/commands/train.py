"""``vrcatch-web train``: the paper's network trained on recorded catches, a model file out."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from vrcatch_web.commands import count_arg, escape, natural_arg, seed_arg
from vrcatch_web.defaults import (
    DEFAULT_NI_UNIT,
    FAST_MAX_EVALUATIONS,
    NI_UNITS,
    OUTPUT_DOMAINS,
    PAPER_LEARNING_RATE,
    PAPER_NI,
    PAPER_NI_FIFTY,
)


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``vrcatch-web train``."""
    parser = subparsers.add_parser(
        "train",
        help="train the 3-8-3 network on recorded catches",
        description="Train the paper's network on the caught throws of one or more sessions, or "
        "of a LeRobotDataset folder they were exported to (--format lerobot --dataset DIR), and "
        "write a model file (JSON).",
    )
    parser.add_argument(
        "--session",
        action="append",
        metavar="NAME",
        help="session to learn from (repeat for several); with --format sessions",
    )
    parser.add_argument(
        "--format",
        choices=("sessions", "lerobot"),
        default="sessions",
        help="where the pairs come from: recorded sessions (--session, default) or a "
        "LeRobotDataset v3.0 folder written by 'sessions export' (--dataset)",
    )
    parser.add_argument(
        "--dataset",
        type=Path,
        default=None,
        metavar="DIR",
        help="LeRobotDataset folder to learn from; with --format lerobot (needs pyarrow)",
    )
    parser.add_argument("--sessions-dir", type=Path, default=Path("sessions"))
    parser.add_argument(
        "--trials",
        type=count_arg,
        default=100,
        help="learning set size (paper: 100, 50); the split needs --trials + --test-sets x "
        "--test-size catches (600 by default)",
    )
    parser.add_argument("--test-sets", type=natural_arg, default=5, help="number of test sets (5)")
    parser.add_argument(
        "--test-size", type=count_arg, default=100, help="catches per test set (100)"
    )
    parser.add_argument(
        "--seed", type=seed_arg, default=0, help="seed of the split, weights and order"
    )
    parser.add_argument("--mode", choices=("faithful", "fast"), default="faithful")
    parser.add_argument(
        "--ni-unit",
        choices=NI_UNITS,
        default=DEFAULT_NI_UNIT,
        help="what one NI counts in faithful mode: one full-batch gradient step on E (batch, "
        "default), one pass of per-pattern updates over the learning set (epoch), or one "
        "per-pattern update (presentation); see docs/learning.md",
    )
    parser.add_argument("--learning-rate", type=float, default=PAPER_LEARNING_RATE)
    parser.add_argument("--hidden", type=count_arg, default=8)
    parser.add_argument(
        "--max-iterations",
        type=count_arg,
        default=None,
        help=f"NI limit, in --ni-unit units (faithful default: the paper's NI for --trials, "
        f"{PAPER_NI:,} for 100 trials (Table 2), {PAPER_NI_FIFTY:,} for 50 or fewer (Table 4), "
        f"as reproduce uses; fast default {FAST_MAX_EVALUATIONS:,} evaluations)",
    )
    parser.add_argument("--target-error", type=float, default=None, help="stop when E <= this")
    parser.add_argument(
        "--with-start", action="store_true", help="6-input variant: start position + velocity"
    )
    parser.add_argument(
        "--output-domain",
        choices=OUTPUT_DOMAINS,
        default="trajectories",
        help="output scaling: the box of the reachable points the scenario's throws can cross "
        "(default) or the cube around the whole reach torus",
    )
    parser.add_argument(
        "--scenario", type=Path, default=None, help="scenario TOML (default: built-in)"
    )
    parser.add_argument(
        "--out", type=Path, default=None, help="model file (default models/NAME.json)"
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Train, print the paper's error table and write the model file."""
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn
    from rich.table import Table

    from vrcatch_web import files, learning
    from vrcatch_web.commands import report_console

    console = Console(stderr=True, soft_wrap=True)  # paths in messages stay whole
    try:
        scenario = None
        if args.scenario is not None:
            from vrcatch_web import world

            scenario = world.load_scenario(args.scenario)
        dataset, source_name = _read_dataset(args, learning)
        try:
            split = dataset.split(
                args.trials, n_test_sets=args.test_sets, test_size=args.test_size, seed=args.seed
            )
        except learning.NotEnoughCatchesError as exc:
            raise learning.split_advice(exc, args.trials, args.test_size) from None
        scaling = learning.domains_for(dataset, scenario, output_domain=args.output_domain)
        max_iterations = args.max_iterations
        if max_iterations is None and args.mode == "faithful":
            max_iterations = learning.paper_iterations(args.trials)
        settings = learning.TrainSettings(
            mode=args.mode,
            learning_rate=args.learning_rate,
            hidden=args.hidden,
            max_iterations=max_iterations,
            target_error=args.target_error,
            seed=args.seed,
            ni_unit=args.ni_unit,
        )
        out = args.out or Path("models") / (
            f"{source_name}-{args.mode}-n{args.trials}-s{args.seed}.json"
        )
        files.check_writable(out, "--out")  # now, not after the whole training
    except (ValueError, OSError, ImportError) as exc:
        console.print(f"[red]error:[/red] {escape(exc)}")
        return 2
    if args.mode == "faithful" and args.ni_unit == "batch" and split.learn.size > 100:
        console.print(
            f"[yellow]warning:[/yellow] --trials {split.learn.size} with --ni-unit batch: its "
            "step on E, a sum over the learning set, grows with the set and leaves the data on "
            "sets much larger than the paper's 100 (docs/learning.md: 48.9 cm EQMA at 200); "
            "--ni-unit epoch or presentation does not grow"
        )
    console.print(
        f"{len(dataset)} catches from {', '.join(s.name for s in dataset.sources)}"
        f"{f' (dataset {args.dataset})' if args.format == 'lerobot' else ''}: "
        f"learning set {split.learn.size}, "
        f"{len(split.tests)} test sets"
    )
    with Progress(
        TextColumn("[bold]train[/bold] {task.description}"),
        BarColumn(),
        TextColumn("NI {task.completed:,.0f}/{task.total:,.0f}"),
        TextColumn("E {task.fields[error]:.4f}"),
        TimeRemainingColumn(),
        console=console,
    ) as bar:
        described = f"{args.mode}, {args.ni_unit}" if args.mode == "faithful" else args.mode
        task = bar.add_task(described, total=settings.max_iterations, error=float("nan"))
        last = [0.0]

        def report(p: learning.TrainProgress) -> None:
            if p.elapsed - last[0] > 0.05 or p.iterations >= p.max_iterations:
                last[0] = p.elapsed
                bar.update(task, completed=p.iterations, error=p.error)

        try:
            model = learning.train(dataset, split, scaling, settings, progress=report)
        except ValueError as exc:
            console.print(f"[red]error:[/red] {escape(exc)}")
            return 2
        done = min(model.metrics.iterations, settings.max_iterations)
        bar.update(task, completed=done, error=model.metrics.error)
    try:
        model.save(out)
    except OSError as exc:
        console.print(f"[red]error:[/red] cannot write the model to {escape(out)}: {escape(exc)}")
        return 2
    m = model.metrics
    table = Table(
        caption=f"E = {m.error:.4f}   NI = {m.iterations:,} {model.ni_description}   "
        f"EQMA = {m.eqma:.3f}"
    )
    table.add_column("set of")
    table.add_column("EQM (scaled)", justify="right")
    table.add_column("EQM (m)", justify="right")
    table.add_column("n", justify="right")
    table.add_row("learn. (EQMA)", f"{m.eqma:.3f}", f"{m.eqma_m:.3f}", str(split.learn.size))
    for i, (scaled, metres) in enumerate(zip(m.eqmt, m.eqmt_m, strict=True), 1):
        table.add_row(
            f"test{i} (EQMT)", f"{scaled:.3f}", f"{metres:.3f}", str(split.tests[i - 1].size)
        )
    report_console().print(table)
    console.print(f"{m.seconds:.2f} s, stopped by {m.stop_reason}; model written to {out}")
    return 0


def _read_dataset(args: argparse.Namespace, learning: Any) -> tuple[Any, str]:
    """The training pairs the arguments name, and the name for the default model file."""
    if args.format == "lerobot":
        if args.dataset is None or args.session:
            raise ValueError("--format lerobot reads --dataset DIR (and takes no --session)")
        dataset = learning.Dataset.from_lerobot(args.dataset, include_start=args.with_start)
        return dataset, args.dataset.resolve().name
    if not args.session or args.dataset is not None:
        raise ValueError(
            "give --session NAME (or --format lerobot --dataset DIR for an exported dataset)"
        )
    dataset = learning.Dataset.from_sessions(
        args.session, sessions_dir=args.sessions_dir, include_start=args.with_start
    )
    return dataset, args.session[0]
