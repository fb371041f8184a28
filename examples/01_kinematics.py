"""The KR6's kinematics: solve one IK and draw the reachable workspace in viser.

Solves the arm for one tcp position with :func:`kinematics.ik_position` (the orientation policy
the control loop uses), checks it with forward kinematics, and shows the arm in that pose with a
point cloud of the reachable workspace (points of the workspace box the tcp can reach inside the
joint limits).  Open the printed URL; Ctrl-C stops.  ``--seconds N`` stops after N seconds.

    .venv/bin/python examples/01_kinematics.py
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import viser
from viser.extras import ViserUrdf

from vrcatch_web import kinematics, robot_model


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=None, help="stop after this long")
    parser.add_argument("--port", type=int, default=8080)
    args = parser.parse_args()

    target = np.array([0.55, 0.20, 0.60])  # a tcp position in the base frame (metres)
    q = kinematics.ik_position(target, kinematics.HOME_Q)
    reached = kinematics.fk_tcp(q)[:3, 3]  # the tcp frame (4, 4): its position
    print(f"ik_position({target.tolist()}) -> q = {np.round(q, 4).tolist()} rad")
    print(
        f"fk_tcp(q) = {np.round(reached, 6).tolist()}, error {np.linalg.norm(reached - target):.2e} m"
    )

    rng = np.random.default_rng(0)
    box = rng.uniform([-1.0, -1.0, -0.3], [1.0, 1.0, 1.3], size=(20_000, 3))
    inside = box[kinematics.reachable(box)]
    print(f"{len(inside)} of {len(box)} box points are reachable")

    server = viser.ViserServer(host="127.0.0.1", port=args.port)
    urdf = ViserUrdf(server, robot_model.load_urdf(), root_node_name="/kr6")
    urdf.update_cfg(robot_model.configuration(q, grip_closed=False))
    server.scene.add_point_cloud(
        "/workspace", points=inside, colors=(90, 160, 230), point_size=0.01
    )
    server.scene.add_icosphere("/target", radius=0.03, color=(230, 80, 60), position=target)
    deadline = None if args.seconds is None else time.monotonic() + args.seconds
    try:
        while deadline is None or time.monotonic() < deadline:
            time.sleep(0.1)
    except KeyboardInterrupt:
        pass
    server.stop()


if __name__ == "__main__":
    main()
