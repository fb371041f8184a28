"""Benchmark of the training modes: the paper's NI = 86,000 per-pattern presentations on 100
patterns (faithful mode), against a plain torch per-pattern loop (the baseline, same run), and the
fast mode (L-BFGS, Adam) trained to the faithful mode's EQMA.

Data: 600 catches from the default scenario, the "catch" being the ball's position 50 ms after
its trajectory first enters the reachable workspace (a smooth stand-in for a demonstrator).

    .venv/bin/python benchmarks/training.py [--repeats 3] [--json out.json]

Prints a table and a JSON object.  Goals (issue 5): faithful < 2 s, fast < 0.2 s.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import time

import numpy as np
import torch

from vrcatch_web import learning, world
from vrcatch_web.learning import Dataset, TrainSettings, train


def demonstration_data(n: int = 600, seed: int = 0) -> Dataset:
    """n catches from the default scenario (velocity -> ball position shortly after entering reach)."""
    scenario = world.DEFAULT_SCENARIO
    throws = world.sample_throws(np.random.default_rng(seed), n, scenario)
    # 50 ms after entering reach, but never after the landing (the ball would be under the floor)
    t_catch = np.minimum(
        world.first_reachable_time(throws.start, throws.velocity, scenario) + 0.05,
        world.landing_time(throws.start, throws.velocity, scenario),
    )
    tcp = world.ballistic_position(throws.start, throws.velocity, t_catch, scenario.gravity)
    return Dataset.from_arrays(throws.velocity, tcp, scenario=scenario)


def cpu_name() -> str:
    """The CPU's model name (Linux), else the platform's machine string."""
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def torch_per_pattern_seconds(x: np.ndarray, s: np.ndarray, presentations: int) -> float:
    """Baseline: the same per-pattern SGD written the plain torch way (autograd, one step each)."""
    net = learning.Network(3, 8, 3)
    net.init_parameters(np.random.default_rng(0))
    xt, st = torch.from_numpy(x), torch.from_numpy(s)
    start = time.perf_counter()
    for k in range(presentations):
        i = k % len(xt)
        net.zero_grad()
        loss = 0.5 * torch.sum((net(xt[i]) - st[i]) ** 2)
        loss.backward()
        with torch.no_grad():
            for p in net.parameters():
                p -= 0.2 * p.grad
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--baseline-presentations", type=int, default=3000)
    parser.add_argument("--json", default=None, help="also write the JSON here")
    args = parser.parse_args()

    dataset = demonstration_data()
    split = dataset.split(100, seed=0)
    scaling = learning.domains_for(dataset)

    # one-time cost: the first torch.optim optimiser imports torch._dynamo
    cold = time.perf_counter()
    train(dataset, split, scaling, TrainSettings(mode="fast", max_iterations=5))
    cold = time.perf_counter() - cold

    faithful = [
        train(dataset, split, scaling, TrainSettings(max_iterations=learning.PAPER_NI))
        for _ in range(args.repeats)
    ]
    target = faithful[0].metrics.eqma
    fast = {
        opt: [
            train(
                dataset,
                split,
                scaling,
                TrainSettings(
                    mode="fast", fast_optimizer=opt, fast_target_eqma=target, max_iterations=20_000
                ),
            )
            for _ in range(args.repeats)
        ]
        for opt in ("lbfgs", "adam")
    }
    x = scaling.scale_inputs(dataset.inputs[split.learn])
    s = scaling.scale_outputs(dataset.outputs[split.learn])
    baseline = torch_per_pattern_seconds(x, s, args.baseline_presentations)
    baseline_86k = baseline * learning.PAPER_NI / args.baseline_presentations

    def summary(models: list) -> dict:
        secs = [m.metrics.seconds for m in models]
        m = models[0].metrics
        return {
            "seconds_min": min(secs),
            "seconds_median": statistics.median(secs),
            "ni": m.iterations,
            "E": m.error,
            "eqma": m.eqma,
            "eqma_m": m.eqma_m,
            "eqmt": list(m.eqmt),
            "eqmt_m": list(m.eqmt_m),
            "stop_reason": m.stop_reason,
        }

    faithful_s = summary(faithful)
    result = {
        "machine": {
            "cpu": cpu_name(),
            "cores": os.cpu_count(),
            "load_average_1min": os.getloadavg()[0],
            "python": platform.python_version(),
            "torch": torch.__version__,
            "numpy": np.__version__,
            "torch_threads": torch.get_num_threads(),
        },
        "patterns": int(split.learn.size),
        "faithful": faithful_s,
        "baseline_torch_per_pattern": {
            "presentations_timed": args.baseline_presentations,
            "seconds_for_86000_extrapolated": baseline_86k,
        },
        "faithful_speedup_vs_torch_per_pattern": baseline_86k / faithful_s["seconds_median"],
        "fast": {opt: summary(models) for opt, models in fast.items()},
        "fast_fraction_of_faithful": {
            opt: summary(models)["seconds_median"] / faithful_s["seconds_median"]
            for opt, models in fast.items()
        },
        "first_optimiser_import_seconds": cold,
        "goals": {"faithful_seconds": 2.0, "fast_seconds": 0.2},
    }

    rows = [
        ("faithful (numpy per-pattern)", faithful_s),
        ("fast L-BFGS to same EQMA", result["fast"]["lbfgs"]),
        ("fast Adam to same EQMA", result["fast"]["adam"]),
    ]
    print(f"{'run':32} {'NI':>8} {'median s':>9} {'min s':>7} {'EQMA':>7} {'EQMA m':>7}")
    for name, r in rows:
        print(
            f"{name:32} {r['ni']:>8,} {r['seconds_median']:>9.3f} {r['seconds_min']:>7.3f} "
            f"{r['eqma']:>7.4f} {r['eqma_m']:>7.4f}"
        )
    print(
        f"{'baseline torch per-pattern':32} {learning.PAPER_NI:>8,} {baseline_86k:>9.3f} (extrapolated)"
    )
    print(
        f"faithful is {result['faithful_speedup_vs_torch_per_pattern']:.1f}x faster than plain torch; "
        f"L-BFGS takes {result['fast_fraction_of_faithful']['lbfgs']:.3f} of the faithful time; "
        f"first optimiser import {cold:.2f} s (once per process)"
    )
    text = json.dumps(result, indent=1)
    print(text)
    if args.json:
        with open(args.json, "w") as fh:
            fh.write(text + "\n")


if __name__ == "__main__":
    main()
