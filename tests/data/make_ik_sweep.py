"""Write tests/data/ik_sweep.npz: 20,000 single-point ``ik_position`` requests and answers.

The points (what tests/test_kinematics.py replays): the control-loop benchmark's sweeping hand
and a wider circle (q_ref carried from solve to solve, as the loop does), points near the edge
of the reach (random or home q_ref), random configurations' tcp moved a little (their q as
q_ref) and points uniform in the workspace box (home or random q_ref).  ``answers`` are the
one-point answers of the kinematics module given (default: the repository's), ``rev`` says
which.  Usage: ``python tests/data/make_ik_sweep.py [--module PATH --rev REV]``.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
from pathlib import Path

import numpy as np

OUT = Path(__file__).with_name("ik_sweep.npz")


def load(path: str | None):  # type: ignore[no-untyped-def]
    if path is None:
        from vrcatch_web import kinematics

        return kinematics
    spec = importlib.util.spec_from_file_location("kinematics_sweep", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def sweep(k) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(2026)
    m = k.DEFAULT_MODEL
    lim = m.limits
    points, refs = [], []
    ref = k.HOME_Q
    for i in range(1, 6001):  # benchmarks/control_loop.py SweepingHand, then a wider circle
        a = i * 0.01
        if i <= 3000:
            p = np.array([0.6 + 0.15 * np.cos(a), 0.25 * np.sin(a), 0.7 + 0.1 * np.sin(2 * a)])
        else:
            p = np.array([0.45 + 0.35 * np.cos(a), 0.45 * np.sin(a), 0.5 + 0.3 * np.sin(2 * a)])
        points.append(p)
        refs.append(ref)
        q = k.ik_position(p, ref)
        ref = ref if np.isnan(q[0]) else q
    shoulder = np.array([m.shoulder_offset, 0.0, m.base_height])
    reach = m.upper_arm + np.hypot(m.forearm, m.elbow_offset) + m.wrist_to_flange + k.TCP_OFFSET
    d = rng.normal(size=(6000, 3))
    edge = shoulder + d / np.linalg.norm(d, axis=1, keepdims=True) * rng.uniform(
        0.75 * reach, reach, (6000, 1)
    )
    edge_refs = rng.uniform(lim[:, 0], lim[:, 1], (6000, 6))
    edge_refs[::4] = k.HOME_Q
    q = rng.uniform(lim[:, 0], lim[:, 1], (4000, 6))
    near = k.fk_tcp(q)[:, :3, 3] + rng.normal(0.0, 0.03, (4000, 3))
    box = rng.uniform([-1.2, -1.2, -0.6], [1.2, 1.2, 1.5], (4000, 3))
    box_refs = rng.uniform(lim[:, 0], lim[:, 1], (4000, 6))
    box_refs[::2] = k.HOME_Q
    points = np.concatenate([np.array(points), edge, near, box])
    refs = np.concatenate([np.array(refs), edge_refs, q, box_refs])
    answers = np.array([k.ik_position(p, r) for p, r in zip(points, refs, strict=True)])
    return points, refs, answers


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--module", default=None, help="kinematics.py to take the answers from")
    parser.add_argument("--rev", default="working tree", help="what --module is (recorded)")
    args = parser.parse_args()
    points, refs, answers = sweep(load(args.module))
    np.savez_compressed(OUT, points=points, refs=refs, answers=answers, rev=np.array(args.rev))
    print(f"{OUT}: {len(points)} points, {int(np.isnan(answers[:, 0]).sum())} NaN ({args.rev})")


if __name__ == "__main__":
    main()
