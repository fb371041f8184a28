"""Train the paper's 3-8-3 network on demonstrations, then let the robot catch alone.

Records demonstrations with the simulated operator (batched, :func:`fast_demonstrations`: the
same catches as through the control loop, tested), trains the network the paper's way
(back-propagation, learning rate 0.2, sigmoid units; here a short run, ``--iterations``), and
runs Experiment 2: new throws, the gripper closed at the network's prediction, coverage as the
paper defines it (catches over throws that enter the workspace).

    .venv/bin/python examples/04_train_and_catch_alone.py --sessions-dir /tmp/sessions
"""

from __future__ import annotations

import argparse
from pathlib import Path

from vrcatch_web import experiments, learning


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--catches", type=int, default=150)
    parser.add_argument("--trials", type=int, default=100)
    parser.add_argument("--iterations", type=int, default=5000, help="NI (paper: 86,000)")
    parser.add_argument("--session", default="example-train")
    parser.add_argument("--sessions-dir", type=Path, default=Path("sessions"))
    args = parser.parse_args()

    experiments.fast_demonstrations(
        args.catches, seed=0, session=args.session, sessions_dir=args.sessions_dir
    )
    dataset = learning.Dataset.from_sessions([args.session], sessions_dir=args.sessions_dir)
    split = dataset.split(args.trials, n_test_sets=0, seed=0)
    settings = learning.TrainSettings(mode="faithful", max_iterations=args.iterations, seed=0)
    model = learning.train(dataset, split, learning.domains_for(dataset), settings)
    m = model.metrics
    print(
        f"trained on {split.learn.size} catches: E = {m.error:.4f}, NI = {m.iterations:,} "
        f"({model.ni_description}), EQMA = {m.eqma_m:.3f} m"
    )
    result = experiments.experiment2(model, n=200, seed=1)
    print(
        f"Experiment 2: {result.grasps} caught of {result.throws} throws, "
        f"{result.unreachable} never enter the workspace -> coverage {100 * result.coverage:.1f} %"
    )


if __name__ == "__main__":
    main()
