"""Benchmark: Experiment 2 (1,000 autonomous throws) batched vs stepped through the control loop.

Both sides run in this process on the same throws and the same network:

* **batched** -- :func:`vrcatch_web.experiments.experiment2`'s work: the C3 test, one network
  call, one reachability call and the continuous grasp test for all throws at once;
* **loop** -- every throw launched in the real :class:`~vrcatch_web.control.ControlLoop` with the
  network as its policy, stepped at the physics rate on a simulated clock (no sleeping).  The loop
  is timed on ``--loop-throws`` of them (default 100) and extrapolated to 1,000.

The batch is also timed with the paper's torus as the workspace (``workspace="torus"``).
Also: the demonstrations (throws until 600 catches) through the loop vs the batched
``--fast-demos`` path, timed on ``--demo-grasps`` catches.  Outcomes are compared (they must
agree).  Prints a table and JSON (``--json PATH`` to write it).  Goal: batch under 0.5 s.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from vrcatch_web import control, experiments, learning, world
from vrcatch_web.inputs.simulated import SimulatedOperator


def _model(scenario: world.Scenario) -> learning.TrainedModel:
    demos = experiments.fast_demonstrations(300, seed=0, scenario=scenario)
    dataset = learning.Dataset.from_arrays(
        demos.velocities[demos.caught], demos.catch_tcp[demos.caught]
    )
    split = dataset.split(100, n_test_sets=1, test_size=100, seed=0)
    return learning.train(
        dataset,
        split,
        learning.domains_for(dataset, scenario),
        learning.TrainSettings(mode="fast", seed=0),
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--throws", type=int, default=1000)
    parser.add_argument("--loop-throws", type=int, default=100)
    parser.add_argument("--demo-grasps", type=int, default=30)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    sc = world.DEFAULT_SCENARIO
    model = _model(sc)
    throws = world.sample_throws(np.random.default_rng(7), args.throws, sc, require_reachable=False)

    batch_times = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        result = experiments.autonomous_catches(model, throws.start, throws.velocity, sc)
        batch_times.append(time.perf_counter() - t0)
    batch = min(batch_times)
    torus_times = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        torus = experiments.autonomous_catches(
            model, throws.start, throws.velocity, sc, workspace="torus"
        )
        torus_times.append(time.perf_counter() - t0)
    batch_torus = min(torus_times)

    n_loop = min(args.loop_throws, args.throws)
    clock = control.SimClock()
    device = SimulatedOperator(clock=clock)
    device.connect()
    records: list = []
    loop = control.ControlLoop(
        sc,
        device,
        clock=clock,
        policy=experiments.NetworkPolicy(model, sc),
        on_throw_end=records.append,
    )
    t0 = time.perf_counter()
    for i in range(n_loop):
        loop.submit(control.ThrowCommand(velocity=throws.velocity[i], start=throws.start[i]))
        loop.run_until_idle(max_time=sc.max_flight_time + 1.0)
    loop_seconds = time.perf_counter() - t0
    ticks = loop.stats.ticks
    agree = [r.outcome for r in records] == list(result.outcomes[:n_loop])
    loop_1000 = loop_seconds * args.throws / n_loop

    t0 = time.perf_counter()
    demo_loop = experiments.record_demonstrations(args.demo_grasps, seed=1)
    demo_loop_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    demo_fast = experiments.fast_demonstrations(args.demo_grasps, seed=1)
    demo_fast_s = time.perf_counter() - t0
    demo_agree = bool(np.array_equal(demo_loop.caught, demo_fast.caught))

    out = {
        "experiment2_throws": args.throws,
        "batch_seconds": batch,
        "batch_seconds_all": batch_times,
        "batch_torus_seconds": batch_torus,
        "coverage_torus": experiments.summarise_experiment2(torus).coverage,
        "loop_throws_timed": n_loop,
        "loop_seconds": loop_seconds,
        "loop_ticks": ticks,
        "loop_ms_per_tick": 1e3 * loop_seconds / max(ticks, 1),
        "loop_seconds_extrapolated": loop_1000,
        "speedup": loop_1000 / batch,
        "outcomes_agree": agree,
        "coverage": experiments.summarise_experiment2(result).coverage,
        "demo_grasps": args.demo_grasps,
        "demo_throws": demo_loop.throws,
        "demo_loop_seconds": demo_loop_s,
        "demo_fast_seconds": demo_fast_s,
        "demo_speedup": demo_loop_s / demo_fast_s,
        "demo_outcomes_agree": demo_agree,
        "demo_loop_seconds_for_600": demo_loop_s * 600 / args.demo_grasps,
        "goal_batch_under_s": 0.5,
    }
    print(f"{'':34s}{'seconds':>10s}")
    print(f"{'Exp. 2 batched (' + str(args.throws) + ' throws)':34s}{batch:10.3f}")
    print(f"{'Exp. 2 batched, torus workspace':34s}{batch_torus:10.3f}")
    print(f"{'Exp. 2 loop (' + str(n_loop) + ' throws)':34s}{loop_seconds:10.3f}")
    print(f"{'Exp. 2 loop, extrapolated':34s}{loop_1000:10.3f}   x{out['speedup']:.0f}")
    print(f"{'demos loop (' + str(args.demo_grasps) + ' catches)':34s}{demo_loop_s:10.3f}")
    print(f"{'demos fast (same throws)':34s}{demo_fast_s:10.3f}   x{out['demo_speedup']:.0f}")
    print(f"outcomes agree: experiment 2 {agree}, demonstrations {demo_agree}")
    print(json.dumps(out, indent=2))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=2)
    return 0 if agree and demo_agree else 1


if __name__ == "__main__":
    raise SystemExit(main())
