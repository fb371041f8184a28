"""Render the robot in a live viser server through headless Chromium and save a PNG.

    python urdf/kr6/render_preview.py                      # docs/img/robot.png (DOC_Q, open)
    python urdf/kr6/render_preview.py --out /tmp/a.png --q 0 -1.2 1.9 0 0.9 0 --closed

The server binds to 127.0.0.1 on a free port; Chromium is the system one (/usr/bin/chromium).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from vrcatch_web import robot_model
from vrcatch_web.app.browser import free_port, launch_chromium

REPO = Path(__file__).resolve().parents[2]
#: the pose of docs/img/robot.png: turned toward the camera, reaching forward and down
DOC_Q = (-0.75, -1.15, 1.25, 0.0, 1.3, 0.85)


_HIDE_OVERLAYS = """
.mantine-Notifications-root, .mantine-Notification-root, .mantine-Paper-root { display: none !important; }
"""


def _settled_screenshot(page, settle: float, timeout: float) -> bytes:
    """A screenshot once the view has stopped changing."""
    time.sleep(settle)
    deadline = time.monotonic() + timeout
    previous = page.screenshot()
    while True:
        time.sleep(0.5)
        current = page.screenshot()
        if current == previous or time.monotonic() > deadline:
            return current
        previous = current


def render(
    out: Path,
    q: np.ndarray,
    grip_closed: bool = False,
    model: str = "kr6_r900_sixx",
    camera: tuple[float, float, float] = (1.45, -1.3, 1.05),
    look_at: tuple[float, float, float] = (0.25, 0.1, 0.5),
    size: tuple[int, int] = (1000, 700),
    fov_deg: float = 40.0,
    settle: float = 1.5,
    timeout: float = 30.0,
) -> Path:
    """Screenshot of the robot at configuration ``q`` in a real viser scene, written to ``out``.

    Waits at least ``settle`` seconds for the meshes to arrive and render, then until two
    screenshots half a second apart are identical (at most ``timeout`` seconds, which also
    bounds each browser action: a loaded machine can take more than 30 s for one screenshot).
    """
    import viser
    from playwright.sync_api import sync_playwright
    from viser.extras import ViserUrdf

    port = free_port()
    server = viser.ViserServer(host="127.0.0.1", port=port, verbose=False)
    try:
        server.gui.configure_theme(show_logo=False)
        server.scene.add_grid("/ground", width=3.0, height=3.0, cell_size=0.1, section_size=0.5)
        server.initial_camera.position = camera
        server.initial_camera.look_at = look_at
        server.initial_camera.up = (0.0, 0.0, 1.0)
        server.initial_camera.fov = np.deg2rad(fov_deg)
        urdf = ViserUrdf(
            server, robot_model.load_urdf(robot_model.urdf_path(model)), root_node_name="/robot"
        )
        urdf.update_cfg(robot_model.configuration(q, grip_closed))
        with sync_playwright() as pw:
            browser = launch_chromium(pw)
            page = browser.new_page(viewport={"width": size[0], "height": size[1]})
            page.set_default_timeout(max(timeout, 30.0) * 1000)
            page.goto(f"http://127.0.0.1:{port}/")
            page.wait_for_selector("canvas")
            # only the 3D view: hide the control panel and the software-WebGL notice
            page.add_style_tag(content=_HIDE_OVERLAYS)
            image = _settled_screenshot(page, settle, timeout)
            out.parent.mkdir(parents=True, exist_ok=True)
            out.write_bytes(image)
            browser.close()
    finally:
        server.stop()
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=REPO / "docs" / "img" / "robot.png")
    parser.add_argument("--q", type=float, nargs=6, default=list(DOC_Q), metavar="A")
    parser.add_argument("--closed", action="store_true", help="draw the gripper closed")
    parser.add_argument("--model", default="kr6_r900_sixx", choices=sorted(robot_model.URDF_FILES))
    parser.add_argument("--camera", type=float, nargs=3, default=(1.45, -1.3, 1.05))
    parser.add_argument("--look-at", type=float, nargs=3, default=(0.25, 0.1, 0.5))
    args = parser.parse_args(argv)
    path = render(
        args.out,
        np.asarray(args.q),
        args.closed,
        args.model,
        tuple(args.camera),
        tuple(args.look_at),
    )
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
