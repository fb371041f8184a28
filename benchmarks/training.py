"""Benchmark of the training modes on 100 patterns at the paper's NI = 86,000, in the three NI
units of faithful mode, against baselines measured in the same run:

* ``presentation``: 86,000 per-pattern presentations (compiled loop), against a plain torch
  per-pattern loop and the numpy reference loop (``learning._sgd_presentations``);
* ``epoch``: 86,000 epochs of 100 patterns (8.6 M presentations), against the numpy reference
  timed on a shorter run and extrapolated per presentation;
* ``batch``: 86,000 full-batch gradient steps on E, against a numpy full-batch step timed on a
  shorter run and extrapolated per step;
* fast mode (L-BFGS, Adam) trained to the presentation run's EQMA.

Data: 600 catches from the default scenario, the "catch" being the ball's position 50 ms after
its trajectory first enters the reachable workspace (a smooth stand-in for a demonstrator).

    .venv/bin/python benchmarks/training.py [--repeats 3] [--json out.json]

Prints a table and a JSON object.  Times are wall-clock (``seconds``) and the process's CPU time
(``cpu_seconds``: the loops are single-threaded, so on a shared machine this is the time on one
core).  Goals: presentation < 2 s and fast < 0.2 s (issue 5); 86,000 epochs <= 5 s on one core
(issue 11).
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
    weights = learning.Network(3, 8, 3)
    weights.init_parameters(np.random.default_rng(0))
    net = weights.to_torch()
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


def numpy_reference_seconds(x: np.ndarray, s: np.ndarray, presentations: int) -> float:
    """CPU seconds of the numpy reference per-pattern loop for ``presentations`` presentations."""
    net = learning.Network(3, 8, 3)
    net.init_parameters(np.random.default_rng(0))
    a, b = net.packed()
    xb = np.hstack([x, np.ones((len(x), 1))])
    order = np.resize(np.arange(len(x)), presentations)
    start = time.process_time()
    learning._sgd_presentations(a, b, xb[order], s[order], learning.PAPER_LEARNING_RATE)
    return time.process_time() - start


def numpy_batch_seconds(x: np.ndarray, s: np.ndarray, steps: int) -> float:
    """CPU seconds of ``steps`` full-batch gradient steps on E written in vectorised numpy (the
    alternative to the compiled batch loop)."""
    net = learning.Network(3, 8, 3)
    net.init_parameters(np.random.default_rng(0))
    a, b = net.packed()
    xb = np.hstack([x, np.ones((len(x), 1))])
    ones = np.ones((len(x), 1))
    lr = learning.PAPER_LEARNING_RATE
    start = time.process_time()
    for _ in range(steps):
        h = 1.0 / (1.0 + np.exp(-(xb @ a.T)))
        hb = np.hstack([h, ones])
        y = 1.0 / (1.0 + np.exp(-(hb @ b.T)))
        d2 = (y - s) * y * (1.0 - y)
        d1 = (d2 @ b[:, :-1]) * h * (1.0 - h)
        b -= lr * (d2.T @ hb)
        a -= lr * (d1.T @ xb)
    return time.process_time() - start


def timed_train(*args: object, **kwargs: object) -> tuple[object, float]:
    """:func:`train` and the CPU seconds it took."""
    start = time.process_time()
    model = train(*args, **kwargs)
    return model, time.process_time() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--baseline-presentations", type=int, default=3000)
    parser.add_argument(
        "--reference-presentations",
        type=int,
        default=100_000,
        help="presentations of the numpy reference loop timed (extrapolated to 8.6 M)",
    )
    parser.add_argument(
        "--reference-steps", type=int, default=2_000, help="numpy full-batch steps timed"
    )
    parser.add_argument("--json", default=None, help="also write the JSON here")
    args = parser.parse_args()

    dataset = demonstration_data()
    split = dataset.split(100, seed=0)
    scaling = learning.domains_for(dataset)

    # one-time cost: the first torch.optim optimiser imports torch._dynamo
    cold = time.perf_counter()
    train(dataset, split, scaling, TrainSettings(mode="fast", max_iterations=5))
    cold = time.perf_counter() - cold
    # one-time cost: numba and the compiled kernels (from numba's cache, or compiled)
    kernels_cold = time.perf_counter()
    from vrcatch_web import learning_kernels  # noqa: F401

    kernels_cold = time.perf_counter() - kernels_cold

    by_unit = {
        unit: [
            timed_train(
                dataset,
                split,
                scaling,
                TrainSettings(ni_unit=unit, max_iterations=learning.PAPER_NI),
            )
            for _ in range(args.repeats)
        ]
        for unit in learning.NI_UNITS
    }
    faithful = [model for model, _ in by_unit["presentation"]]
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
    per_presentation = (
        numpy_reference_seconds(x, s, args.reference_presentations) / args.reference_presentations
    )
    per_numpy_step = numpy_batch_seconds(x, s, args.reference_steps) / args.reference_steps
    epoch_presentations = learning.PAPER_NI * int(split.learn.size)

    def summary(models: list, cpu: list[float] | None = None) -> dict:
        secs = [m.metrics.seconds for m in models]
        m = models[0].metrics
        return {
            "seconds_min": min(secs),
            "seconds_median": statistics.median(secs),
            **(
                {"cpu_seconds_min": min(cpu), "cpu_seconds_median": statistics.median(cpu)}
                if cpu
                else {}
            ),
            "ni": m.iterations,
            "E": m.error,
            "eqma": m.eqma,
            "eqma_m": m.eqma_m,
            "eqmt": list(m.eqmt),
            "eqmt_m": list(m.eqmt_m),
            "stop_reason": m.stop_reason,
        }

    units = {
        unit: summary([m for m, _ in runs], [c for _, c in runs]) for unit, runs in by_unit.items()
    }
    faithful_s = units["presentation"]
    reference = {
        "numpy_per_pattern_cpu_seconds_per_presentation": per_presentation,
        "presentations_timed": args.reference_presentations,
        "numpy_seconds_for_86000_presentations_extrapolated": per_presentation * learning.PAPER_NI,
        "numpy_seconds_for_86000_epochs_extrapolated": per_presentation * epoch_presentations,
        "numpy_batch_cpu_seconds_per_step": per_numpy_step,
        "steps_timed": args.reference_steps,
        "numpy_seconds_for_86000_batch_steps_extrapolated": per_numpy_step * learning.PAPER_NI,
    }
    speedups = {
        "presentation_vs_numpy_reference": reference[
            "numpy_seconds_for_86000_presentations_extrapolated"
        ]
        / units["presentation"]["cpu_seconds_median"],
        "epoch_vs_numpy_reference": reference["numpy_seconds_for_86000_epochs_extrapolated"]
        / units["epoch"]["cpu_seconds_median"],
        "batch_vs_numpy_batch": reference["numpy_seconds_for_86000_batch_steps_extrapolated"]
        / units["batch"]["cpu_seconds_median"],
    }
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
        "ni_units": units,
        "numpy_reference_same_run": reference,
        "compiled_speedup_same_run": speedups,
        "kernel_import_seconds": kernels_cold,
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
        "goals": {"faithful_seconds": 2.0, "fast_seconds": 0.2, "epoch_86000_seconds": 5.0},
    }

    rows = [
        ("presentation: 86,000 presentations", units["presentation"]),
        ("epoch: 86,000 epochs of 100", units["epoch"]),
        ("batch: 86,000 full-batch steps", units["batch"]),
        ("fast L-BFGS to same EQMA", result["fast"]["lbfgs"]),
        ("fast Adam to same EQMA", result["fast"]["adam"]),
    ]
    print(
        f"{'run':36} {'NI':>8} {'median s':>9} {'min s':>7} {'cpu s':>7} {'E':>8} "
        f"{'EQMA':>7} {'EQMA m':>7}"
    )
    for name, r in rows:
        cpu = f"{r['cpu_seconds_median']:>7.3f}" if "cpu_seconds_median" in r else f"{'':>7}"
        print(
            f"{name:36} {r['ni']:>8,} {r['seconds_median']:>9.3f} {r['seconds_min']:>7.3f} "
            f"{cpu} {r['E']:>8.4f} {r['eqma']:>7.4f} {r['eqma_m']:>7.4f}"
        )
    extrapolated = [
        ("baseline torch per-pattern, 86,000", baseline_86k),
        (
            "numpy reference, 86,000 presentations",
            reference["numpy_seconds_for_86000_presentations_extrapolated"],
        ),
        (
            "numpy reference, 86,000 epochs",
            reference["numpy_seconds_for_86000_epochs_extrapolated"],
        ),
        (
            "numpy full batch, 86,000 steps",
            reference["numpy_seconds_for_86000_batch_steps_extrapolated"],
        ),
    ]
    for name, seconds in extrapolated:
        print(f"{name:36} {'':>8} {seconds:>9.3f} (extrapolated from a shorter run)")
    print(
        f"compiled vs numpy (CPU time, same run): presentation "
        f"{speedups['presentation_vs_numpy_reference']:.1f}x, epoch "
        f"{speedups['epoch_vs_numpy_reference']:.1f}x, batch "
        f"{speedups['batch_vs_numpy_batch']:.1f}x; presentation is "
        f"{result['faithful_speedup_vs_torch_per_pattern']:.1f}x faster than plain torch; "
        f"L-BFGS takes {result['fast_fraction_of_faithful']['lbfgs']:.3f} of the presentation "
        f"time; first optimiser import {cold:.2f} s, kernels {kernels_cold:.2f} s (once per process)"
    )
    text = json.dumps(result, indent=1)
    print(text)
    if args.json:
        with open(args.json, "w") as fh:
            fh.write(text + "\n")


if __name__ == "__main__":
    main()
