"""``vrcatch-web demo`` and ``vrcatch-web reproduce``: headless demonstrations and the paper's
experiments end to end."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from vrcatch_web.commands import SCENARIO_HELP, count_arg, escape, natural_arg, seed_arg
from vrcatch_web.defaults import (
    DEFAULT_OUTSIDE,
    DEFAULT_WORKSPACE,
    NI_UNITS,
    OUTPUT_DOMAINS,
    OUTSIDE_MODES,
    PHYSICS_MODES,
    WORKSPACES,
)

#: how long ``reproduce --seed 0`` takes, as measured for docs/user-guide.md ("Command line")
REPRODUCE_TIME = (
    "How long: on this project's 2-core machine under a minute when it is otherwise idle (57 s "
    "wall, docs/results.md); with two busy loops (python3 -c 'while 1: "
    "pass') beside it 96 s, 54 s of them the loop demonstrations; --fast-demos "
    "computes the same catches batched (docs/user-guide.md)."
)


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``vrcatch-web demo`` and ``vrcatch-web reproduce``."""
    demo = subparsers.add_parser(
        "demo",
        help="record demonstrations headless with the simulated operator",
        description="Throw balls at the simulated operator through the control loop (simulated "
        "clock, no sleeping) until it has caught --grasps of them, recording a session.  Run "
        "again on an existing session of the same run (same --seed, --scenario, --catch-with, "
        "--fast-demos or not), e.g. after a kill, it resumes it up to --grasps, continuing the "
        "throw seeds exactly: the session ends as if the run had never stopped.",
    )
    demo.add_argument("--operator", choices=("simulated",), default="simulated")
    demo.add_argument(
        "--grasps", type=count_arg, default=600, help="catches to record (paper: 600)"
    )
    demo.add_argument(
        "--session",
        required=True,
        metavar="NAME",
        help="session to record into: a new one, or an existing one of the same run to resume",
    )
    demo.add_argument("--sessions-dir", type=Path, default=Path("sessions"))
    demo.add_argument(
        "--seed", type=seed_arg, default=0, help="seed of the throws and the operator"
    )
    demo.add_argument("--scenario", type=Path, default=None, help=SCENARIO_HELP)
    demo.add_argument(
        "--max-throws",
        type=count_arg,
        default=None,
        help="stop after this many throws at the latest",
    )
    demo.add_argument(
        "--fast-demos",
        action="store_true",
        help="compute the same throws batched instead of stepping the control loop",
    )
    demo.add_argument(
        "--catch-with",
        choices=("gripper", "hand"),
        default="gripper",
        help="what the detection sphere follows: the gripper's tcp (default) or the operator's "
        "hand, even where the arm cannot follow it (control loop only, not --fast-demos)",
    )
    demo.add_argument(
        "--physics",
        choices=PHYSICS_MODES,
        default=None,
        help="world model the demonstrations run in: the paper's (detection sphere) or MuJoCo "
        "(the arm driven within the KR6's limits, the fingers closing at the gripper's speed; "
        "a catch is the ball held between both fingers, and each throw records both verdicts; "
        "control loop only, not --fast-demos; the session's meta says physics: mujoco). "
        "Default: the scenario's physics key, paper (docs/physics.md)",
    )
    demo.set_defaults(func=run_demo)

    rep = subparsers.add_parser(
        "reproduce",
        help="run the paper's experiments end to end (headless)",
        description="Simulated demonstrations until 600 catches, training with 100 and 50 "
        "trials, Experiments 1 and 2 for both; tables beside the paper's numbers, "
        "DIR/results.json, DIR/report.md and PNG plots.  " + REPRODUCE_TIME,
    )
    rep.add_argument("--out", type=Path, required=True, metavar="DIR")
    rep.add_argument("--seed", type=seed_arg, default=None, help="the run's seed (default 0)")
    rep.add_argument(
        "--seeds",
        default=None,
        metavar="LIST",
        help="several seeds, e.g. 0-4 or 0,2,5: each seed's run in DIR/seed-S, and DIR/results.json "
        "adds a 'seeds' block (every cell's mean and spread over the seeds, the pooled Wilson 95 %% "
        "interval, a verdict per reading); a seed already done in DIR is read back",
    )
    rep.add_argument("--grasps", type=count_arg, default=600)
    rep.add_argument("--trials", type=count_arg, nargs="+", default=[100, 50])
    rep.add_argument("--test-sets", type=natural_arg, default=5)
    rep.add_argument("--test-size", type=count_arg, default=100)
    rep.add_argument("--experiment2-throws", type=count_arg, default=1000)
    rep.add_argument("--mode", choices=("faithful", "fast"), default="faithful")
    rep.add_argument(
        "--max-iterations",
        type=count_arg,
        default=None,
        help="NI limit for every study (default in faithful mode: the paper's NI for each "
        "number of trials, 86,000 for 100 and 137,000 for 50, as train uses)",
    )
    rep.add_argument(
        "--ni-unit",
        choices=NI_UNITS,
        default=None,
        help="what one NI counts in faithful mode: a full-batch gradient step on E (batch, the "
        "default), a pass of per-pattern updates over the learning set (epoch), or one "
        "per-pattern update (presentation)",
    )
    rep.add_argument("--scenario", type=Path, default=None, help=SCENARIO_HELP)
    rep.add_argument(
        "--physics",
        choices=PHYSICS_MODES,
        default=None,
        help="world model of the experiments: the paper's (detection sphere) or MuJoCo beside "
        "it, with the 2x2 tables sphere catch / physical catch (default: the scenario's "
        "physics key, paper; needs the physics extra; docs/physics.md)",
    )
    rep.add_argument(
        "--demo-physics",
        choices=PHYSICS_MODES,
        default="paper",
        help="world model the demonstrations are recorded in: the paper's (the default, "
        "whatever --physics says: the operator's catches judged by the detection sphere) or "
        "MuJoCo (a catch is the ball held between both fingers; the session's meta says "
        "physics: mujoco; not with --fast-demos; docs/physics.md)",
    )
    rep.add_argument(
        "--output-domain",
        choices=OUTPUT_DOMAINS,
        default="trajectories",
        help="output scaling: the box of the reachable points the throws can cross (default) or "
        "the cube around the whole reach torus (the old scaling)",
    )
    rep.add_argument(
        "--workspace",
        choices=WORKSPACES,
        default=DEFAULT_WORKSPACE,
        help="reachability test reported under the issue's keys (the other is reported too)",
    )
    rep.add_argument(
        "--outside",
        choices=OUTSIDE_MODES,
        default=DEFAULT_OUTSIDE,
        help="a prediction outside the workspace: the gripper at the nearest reachable point "
        "(project) or a miss; reported under the issue's keys (the other is reported too)",
    )
    rep.add_argument(
        "--fast-demos",
        action="store_true",
        help="compute the demonstrations batched (a few seconds) instead of stepping them through "
        "the control loop and the recorder (the default, about 35 s for 600 catches on an idle machine); the same "
        "catches (tested), but the session's joint series is NaN",
    )
    # the loop is the default now; the old flag is still accepted
    rep.add_argument("--loop-demos", action="store_true", help=argparse.SUPPRESS)
    rep.set_defaults(func=run_reproduce)


def _scenario_arg(path: Path | None, physics: str | None = None) -> Any:
    """The built-in scenario, or the one ``--scenario`` names; ``--physics`` overrides its
    world model."""
    from dataclasses import replace

    from vrcatch_web import world

    scenario = world.DEFAULT_SCENARIO if path is None else world.load_scenario(path)
    return scenario if physics is None else replace(scenario, physics=physics)


def run_demo(args: argparse.Namespace) -> int:
    """Record ``--grasps`` simulated catches into a new session (or resume one)."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    console = Console(stderr=True)
    try:
        scenario = _scenario_arg(args.scenario, args.physics)
        from vrcatch_web import experiments
        from vrcatch_web.sessions import validate_session_name

        validate_session_name(args.session)
        if args.fast_demos and args.catch_with != "gripper":
            raise ValueError(
                "--fast-demos computes gripper catches only; drop it to record with "
                f"--catch-with {args.catch_with} through the control loop"
            )
        fn = (
            experiments.fast_demonstrations
            if args.fast_demos
            else experiments.record_demonstrations
        )
        extra = {} if args.fast_demos else {"catch_with": args.catch_with}
        with Progress(
            TextColumn("[bold]demo[/bold] catches"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[throws]} throws"),
            TimeElapsedColumn(),
            console=console,
        ) as bar:
            task = bar.add_task("demo", total=args.grasps, throws=0)
            summary = fn(
                args.grasps,
                seed=args.seed,
                session=args.session,
                sessions_dir=args.sessions_dir,
                scenario=scenario,
                max_throws=args.max_throws,
                progress=lambda c, t: bar.update(task, completed=c, throws=t),
                **extra,
            )
    except (ValueError, OSError, RuntimeError) as exc:
        console.print(f"[red]error:[/red] {escape(exc)}")
        return 2
    console.print(
        f"session {summary.session}: {summary.throws} throws, {summary.grasps} caught "
        f"(ratio {summary.ratio:.3f}) in {summary.seconds:.1f} s ({summary.path} path)"
    )
    return 0


def run_reproduce(args: argparse.Namespace) -> int:
    """Run :func:`vrcatch_web.reproduce.reproduce` (or several seeds) and print the tables."""
    from vrcatch_web import reproduce
    from vrcatch_web.commands import report_console

    console = report_console()
    if args.seed is not None and args.seeds is not None:
        console.print("[red]error:[/red] give --seed or --seeds, not both (--seeds runs each)")
        return 2
    try:
        config = reproduce.ReproduceConfig(
            seed=0 if args.seed is None else args.seed,
            grasps=args.grasps,
            trials=tuple(args.trials),
            test_sets=args.test_sets,
            test_size=args.test_size,
            experiment2_throws=args.experiment2_throws,
            fast_demos=args.fast_demos and not args.loop_demos,
            demo_physics=args.demo_physics,
            train_mode=args.mode,
            max_iterations=(
                None
                if args.max_iterations is None
                else dict.fromkeys(args.trials, args.max_iterations)
            ),
            output_domain=args.output_domain,
            workspace=args.workspace,
            outside=args.outside,
            ni_unit=args.ni_unit,
        )
        scenario = _scenario_arg(args.scenario, args.physics)
        if args.seeds is not None:
            from vrcatch_web import multiseed

            seeds = multiseed.parse_seeds(args.seeds)
            results = multiseed.run_seeds(args.out, config, seeds, scenario, console=console)
        else:
            results = reproduce.reproduce(args.out, config, scenario, console=console)
    except (ValueError, OSError, RuntimeError) as exc:
        console.print(f"[red]error:[/red] {escape(exc)}")
        return 2
    if "seeds" in results:
        multiseed.print_seeds(results["seeds"], console)
        console.print(f"{args.out}/results.json, report.md, coverage-seeds.png written")
        return 0
    reproduce.print_results(results, console)
    console.print(
        f"{args.out}/results.json, report.md, coverage.png, catches.png written in "
        f"{results['seconds']['total']:.1f} s"
    )
    return 0
