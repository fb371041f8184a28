"""One point of a study beyond the paper: coverage for a given number of demonstrations.

A study (:data:`studies.STUDIES`) is a grid of points, each a pure function of its parameters
and seed: simulated demonstrations, the network trained, Experiment 2's coverage, and the
analytic oracle's coverage as the ceiling.  Here one point of ``min-demos`` (N catches to learn
from) is evaluated directly, then the same study is run at a small size with
:func:`studies.run_study`, which writes its JSON, CSV and plot.

    .venv/bin/python examples/05_study_point.py --out /tmp/study
"""

from __future__ import annotations

import argparse
from pathlib import Path

from vrcatch_web import studies


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=30, help="catches to learn from")
    parser.add_argument("--throws", type=int, default=200, help="Experiment 2 throws")
    parser.add_argument("--out", type=Path, default=Path("results/example-study"))
    args = parser.parse_args()

    study = studies.STUDIES["min-demos"]
    (point,) = study.points(1, {"ns": [args.n], "throws": args.throws})
    result = study.evaluate(point)
    print(f"{point.key}:")
    for name, value in result.items():
        if isinstance(value, (int, float)):
            print(f"  {name} = {value}")

    run = studies.run_study(
        "min-demos", args.out, seeds=1, options={"ns": [5, args.n], "throws": args.throws}
    )
    print(f"run_study: {run.computed} points computed, {run.reused} reused in {run.seconds:.1f} s")
    for kind, path in run.files.items():
        print(f"  {kind}: {path}")


if __name__ == "__main__":
    main()
