"""Start-up time of ``vrcatch-web --help`` and ``vrcatch-web sessions list`` (issue 12, item 14).

Each command runs N times as a fresh interpreter (``python -m vrcatch_web.cli ...``), interleaved
with the baseline measured in the same run, ``python -c pass`` (the interpreter's own start-up),
so a busy machine slows both alike.  The goal is ``--help`` and ``sessions list`` under 0.5 s on
an idle machine; the ratios to the baseline say how much the command adds whatever the load.
Prints a table and, last, one JSON line.

    .venv/bin/python benchmarks/cli_startup.py [--runs 15]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from rich.console import Console
from rich.table import Table

GOAL_S = 0.5
LABELS = {
    "baseline_python_pass": "python -c pass",
    "help": "vrcatch-web --help",
    "sessions_list": "vrcatch-web sessions list",
}


def time_run(argv: list[str]) -> float:
    """Wall seconds of one fresh interpreter running ``argv``."""
    start = time.perf_counter()
    subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=15, help="runs of each command (N)")
    args = parser.parse_args()
    if args.runs < 1:
        parser.error(f"--runs must be >= 1, got {args.runs}")
    with tempfile.TemporaryDirectory() as empty:
        cases = {
            "baseline_python_pass": [sys.executable, "-c", "pass"],
            "help": [sys.executable, "-m", "vrcatch_web.cli", "--help"],
            "sessions_list": [
                sys.executable,
                "-m",
                "vrcatch_web.cli",
                "sessions",
                "list",
                "--sessions-dir",
                empty,
            ],
        }
        for argv in cases.values():  # warm the file cache once
            time_run(argv)
        times: dict[str, list[float]] = {name: [] for name in cases}
        for _ in range(args.runs):
            for name, argv in cases.items():
                times[name].append(time_run(argv))
    base = float(np.median(times["baseline_python_pass"]))
    result: dict[str, object] = {
        "runs": args.runs,
        "load_average_1min": os.getloadavg()[0],
        "cpu_count": os.cpu_count(),
        "goal_s": GOAL_S,
    }
    table = Table(title=f"vrcatch-web start-up, {args.runs} runs each (seconds)")
    for column in ("command", "p50", "p99", "max", "p50 / python -c pass", f"p50 < {GOAL_S} s"):
        table.add_column(column, justify="right" if column != "command" else "left")
    for name, values in times.items():
        v = np.asarray(values)
        p50, p99 = float(np.percentile(v, 50)), float(np.percentile(v, 99))
        result[name] = {
            "p50_s": p50,
            "p99_s": p99,
            "max_s": float(v.max()),
            "ratio_to_baseline_p50": p50 / base,
        }
        table.add_row(
            LABELS[name],
            f"{p50:.3f}",
            f"{p99:.3f}",
            f"{v.max():.3f}",
            f"{p50 / base:.1f}",
            "yes" if p50 < GOAL_S else "no",
        )
    Console().print(table)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
