"""Record a session with the simulated operator, through the real control loop.

:func:`experiments.record_demonstrations` throws balls at the simulated demonstrator through the
same :class:`~vrcatch_web.control.ControlLoop` and session recorder the browser app uses (a
simulated clock, so it runs as fast as the machine allows), until it has caught ``--grasps``.
The session is a folder of plain files (``meta.json``, ``throws.jsonl``; docs/formats.md), read
back here with :func:`sessions.load_session`.

    .venv/bin/python examples/03_record_session.py --grasps 20 --sessions-dir /tmp/sessions
"""

from __future__ import annotations

import argparse
from pathlib import Path

from vrcatch_web import experiments, sessions


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grasps", type=int, default=20)
    parser.add_argument("--session", default="example-demos")
    parser.add_argument("--sessions-dir", type=Path, default=Path("sessions"))
    args = parser.parse_args()

    summary = experiments.record_demonstrations(
        args.grasps,
        seed=0,
        session=args.session,
        sessions_dir=args.sessions_dir,
        progress=lambda caught, throws: print(
            f"\r{caught} caught of {throws} throws", end="", flush=True
        ),
    )
    print(f"\n{summary.grasps} catches in {summary.throws} throws, {summary.seconds:.1f} s")
    session = sessions.load_session(args.session, sessions_dir=args.sessions_dir)
    inputs, outputs = sessions.caught_pairs(session)
    print(f"{session.path}: {len(session.throws)} throws, {len(inputs)} catches to learn from")
    print(
        f"first catch: velocity {inputs[0].round(3).tolist()} m/s -> gripper "
        f"{outputs[0].round(3).tolist()} m"
    )


if __name__ == "__main__":
    main()
