"""``vrcatch-web serve``: the browser app (the default command)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from vrcatch_web.commands import seed_arg
from vrcatch_web.defaults import DEFAULT_HOST, DEFAULT_PORT, MOUSE_TIME_SCALE, PHYSICS_MODES


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``serve`` to the ``vrcatch-web`` command."""
    p = subparsers.add_parser(
        "serve",
        help="start the browser app (the default command)",
        description="Start the viser app: the KR6, the hand and the ball in the browser.",
    )
    p.add_argument("--host", default=DEFAULT_HOST, help="address to bind (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=DEFAULT_PORT, help="port (default 8080)")
    p.add_argument(
        "--token",
        default=None,
        metavar="TOKEN",
        help="a browser must bring this token (in the printed URL) to get the scene and the "
        "panel; made up when --host is not loopback",
    )
    p.add_argument(
        "--input",
        default="mouse",
        metavar="SPEC",
        help="input device: mouse (default), patriot:PORT, simulated, replay:SESSION, webxr "
        "(a headset's browser opens the /xr page; docs/webxr.md)",
    )
    p.add_argument(
        "--xr-port",
        type=int,
        default=None,
        metavar="PORT",
        help="port of the WebXR page with --input webxr (default: the app's port + 1)",
    )
    p.add_argument(
        "--tls",
        action="store_true",
        help="serve the WebXR page over https/wss with a self-signed certificate (made once, "
        "kept in --tls-dir; a headset on the LAN needs it for WebXR).  The panel stays http",
    )
    p.add_argument(
        "--tls-dir",
        type=Path,
        default=Path("tls"),
        metavar="DIR",
        help="where --tls keeps its certificate and key (default ./tls)",
    )
    p.add_argument("--session", default=None, metavar="NAME", help="record into this session")
    p.add_argument("--scenario", type=Path, default=None, metavar="FILE", help="scenario TOML")
    p.add_argument("--sessions-dir", type=Path, default=Path("sessions"), metavar="DIR")
    p.add_argument("--models-dir", type=Path, default=Path("models"), metavar="DIR")
    p.add_argument(
        "--results-dir", type=Path, default=Path("results"), metavar="DIR", help="studies output"
    )
    p.add_argument(
        "--time-scale",
        type=float,
        default=None,
        metavar="X",
        help=f"ball flight speed factor 0.1..1 (default {MOUSE_TIME_SCALE} with the mouse, else 1)",
    )
    p.add_argument("--seed", type=seed_arg, default=None, help="seed of the random throws")
    p.add_argument(
        "--catch-with",
        choices=("gripper", "hand"),
        default="gripper",
        help="what the detection sphere follows: the gripper (default) or the operator's hand",
    )
    p.add_argument(
        "--physics",
        choices=PHYSICS_MODES,
        default=None,
        help="world model of the loop: the paper's (the arm on the IK at once, a catch the ball "
        "in the closed gripper's detection sphere) or MuJoCo (the arm driven within the KR6's "
        "limits, lagging the hand; a catch the ball held between both fingers; both verdicts "
        "recorded).  Default: the scenario's physics key, paper (docs/physics.md)",
    )
    p.set_defaults(func=serve)


def serve(args: argparse.Namespace) -> int:
    """Run the app until Ctrl-C."""
    if not 0 < args.port < 65536:
        print(f"vrcatch-web serve: --port must be 1..65535, got {args.port}", file=sys.stderr)
        return 2
    if args.xr_port is not None and not 0 < args.xr_port < 65536:
        print(f"vrcatch-web serve: --xr-port must be 1..65535, got {args.xr_port}", file=sys.stderr)
        return 2
    webxr = args.input.partition(":")[0] == "webxr"
    if (args.tls or args.xr_port is not None) and not webxr:
        print("vrcatch-web serve: --tls and --xr-port go with --input webxr", file=sys.stderr)
        return 2
    from vrcatch_web import control, sessions, world
    from vrcatch_web.app.server import CatchApp, is_loopback

    token = args.token
    if token is None and not is_loopback(args.host):
        import secrets

        token = secrets.token_urlsafe(16)
    try:
        scenario = (
            world.DEFAULT_SCENARIO if args.scenario is None else world.load_scenario(args.scenario)
        )
        if args.physics is not None:
            from dataclasses import replace

            scenario = replace(scenario, physics=args.physics)
        if args.time_scale is not None:
            control.SetTimeScale(args.time_scale)
        certificate = None
        if args.tls:
            from vrcatch_web.app import tls

            certificate = tls.ensure_certificate(args.tls_dir, tls.local_names(args.host))
        app = CatchApp(
            host=args.host,
            port=args.port,
            input_spec=args.input,
            session=args.session,
            scenario=scenario,
            sessions_dir=args.sessions_dir,
            models_dir=args.models_dir,
            results_dir=args.results_dir,
            time_scale=args.time_scale,
            seed=args.seed,
            catch_with=args.catch_with,
            token=token,
            xr_port=args.xr_port,
            ssl_context=None if certificate is None else certificate.ssl_context(),
        )
    except (
        ValueError,
        FileNotFoundError,
        FileExistsError,
        ConnectionError,
        OSError,
        sessions.SessionLockedError,
    ) as exc:
        print(f"vrcatch-web serve: {exc}", file=sys.stderr)
        return 2
    if not is_loopback(args.host):
        print(
            f"WARNING: serving on {args.host}: the panel has no login; whoever has the URL "
            "below (its token) can use the panel, which controls the session (throws, "
            "recording, sessions on disk).  From another machine, put this machine's address "
            "in place of 127.0.0.1 (twice).",
            file=sys.stderr,
        )
    try:
        app.start()
        if app.server.get_port() != app.requested_port:
            print(
                f"vrcatch-web: port {app.requested_port} is taken; serving on port "
                f"{app.server.get_port()} instead",
                flush=True,
            )
        print(f"vrcatch-web: open {app.url} in a browser (Ctrl-C to stop)", flush=True)
        if app.xr is not None:
            if certificate is not None:
                from vrcatch_web.app import tls

                print(tls.trust_steps(certificate, app.xr.url), flush=True)
            elif not is_loopback(args.host):
                print(
                    "WARNING: the WebXR page is plain http: a headset on the LAN offers no "
                    "WebXR there; restart with --tls (docs/webxr.md)",
                    file=sys.stderr,
                )
            print(f"vrcatch-web: WebXR page (open in the headset): {app.xr.url}", flush=True)
        app.wait()
    except KeyboardInterrupt:  # Ctrl-C before wait() took over: the same clean stop
        pass
    finally:
        app.stop()
    return 0
