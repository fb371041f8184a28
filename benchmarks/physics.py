"""Benchmark: the MuJoCo world beside the paper's model, on the same throws, in one run.

Two figures (issue 15):

* **one_throw_realtime_factor** -- one Experiment-2 throw, headless, one core (``threads=1``):
  simulated seconds / wall seconds of :func:`vrcatch_web.physics_mujoco.simulate_catches`
  (best of ``--repeats``).  Goal: at least 50x.  Beside it the paper model's factor for the same
  throw (the flight and the continuous grasp test of :func:`experiments.autonomous_catches`).
* **exp2_wall_s** -- 1,000 Experiment-2 throws of a small trained network through
  :func:`vrcatch_web.physics_mujoco.autonomous_physics` (``threads=1`` and ``--threads``):
  wall seconds.  Goal: under 30 s.  Beside it :func:`experiments.autonomous_catches` on the same
  throws, and the ratio.

The machine's load average is printed with the figures (a shared 2-core machine: its other
jobs slow both sides).  Prints a table and JSON (``--json PATH`` to write it).
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

# the small trained network of benchmarks/experiments.py (run as a script: its folder is on the
# path), so both benchmarks time the same model
from experiments import _model

from vrcatch_web import experiments, oracle, world
from vrcatch_web import physics_mujoco as pm


def _best(fn, repeats: int) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--throws", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--threads", type=int, default=2, help="rollout threads of the 2nd run")
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    sc = world.DEFAULT_SCENARIO
    load_before = os.getloadavg()

    # one throw: a reachable one, the realistic oracle's point as the gripper's
    throws = world.sample_throws(np.random.default_rng(3), 20, sc)
    found = oracle.oracle_catches(throws.start, throws.velocity, sc, mode="realistic")
    i = int(np.argmax(found.caught))
    p0, v0 = throws.start[i : i + 1], throws.velocity[i : i + 1]
    q, close = pm.catch_plan(p0, v0, found.catch_point[i : i + 1], sc)
    pm.build_model(sc)  # compiled once, outside the timing
    wall_one, run = _best(lambda: pm.simulate_catches(p0, v0, q, close, sc, threads=1), 5)
    sim_one = float(run.times[-1])
    point = found.catch_point[i : i + 1]
    wall_paper_one, _ = _best(
        lambda: experiments.autonomous_catches(lambda s, v: point, p0, v0, sc), 5
    )
    paper_sim = sc.max_flight_time  # the paper model steps the whole max_flight_time grid

    # 1,000 Experiment-2 throws
    model = _model(sc)
    exp2_throws = world.sample_throws(
        np.random.default_rng(7), args.throws, sc, require_reachable=False
    )
    wall_paper, result = _best(
        lambda: experiments.autonomous_catches(model, exp2_throws.start, exp2_throws.velocity, sc),
        args.repeats,
    )

    def physics(threads: int):
        return pm.autonomous_physics(
            result.start, result.velocity, result.gripper, sc, threads=threads
        )

    wall_mj1, run1 = _best(lambda: physics(1), 1)
    wall_mjn, runn = _best(lambda: physics(args.threads), 1)
    assert np.array_equal(run1.physical, runn.physical)
    table = pm.verdict_table(run1.sphere, run1.physical)
    out = {
        "one_throw_sim_s": sim_one,
        "one_throw_wall_s": wall_one,
        "one_throw_realtime_factor": sim_one / wall_one,
        "one_throw_paper_realtime_factor": paper_sim / wall_paper_one,
        "exp2_throws": args.throws,
        "exp2_wall_s": wall_mj1,
        f"exp2_wall_s_threads{args.threads}": wall_mjn,
        "exp2_paper_wall_s": wall_paper,
        "exp2_ratio_mujoco_to_paper": wall_mj1 / wall_paper,
        "exp2_sphere_vs_physical": table,
        "exp2_paper_grasps": int(result.caught.sum()),
        "mujoco_step_hz": 1.0 / pm.build_model(sc).opt.timestep,
        "load_average_before": load_before,
        "load_average_after": os.getloadavg(),
        "goals": {"one_throw_realtime_factor": ">= 50", "exp2_wall_s": "< 30"},
    }
    rows = [
        ("one throw, sim / wall (MuJoCo, 1 core)", f"{out['one_throw_realtime_factor']:.1f}x"),
        ("one throw, sim / wall (paper model)", f"{out['one_throw_paper_realtime_factor']:.0f}x"),
        (f"{args.throws} Exp-2 throws, MuJoCo, 1 thread", f"{wall_mj1:.2f} s"),
        (f"{args.throws} Exp-2 throws, MuJoCo, {args.threads} threads", f"{wall_mjn:.2f} s"),
        (f"{args.throws} Exp-2 throws, paper model", f"{wall_paper:.3f} s"),
        ("MuJoCo / paper model", f"{out['exp2_ratio_mujoco_to_paper']:.0f}x"),
        ("load average before / after", f"{load_before[0]:.1f} / {os.getloadavg()[0]:.1f}"),
    ]
    width = max(len(r[0]) for r in rows)
    for name, value in rows:
        print(f"{name:<{width}}  {value:>10}")
    text = json.dumps(out, indent=2)
    print(text)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            fh.write(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
