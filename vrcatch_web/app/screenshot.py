"""Regenerate the user guide's screenshot: ``python -m vrcatch_web.app.screenshot docs/img/app.png``.

Starts the real app on a free port with the simulated operator (so the picture shows catches),
lets it demonstrate a few throws, then photographs the page in headless Chromium while a ball is
in flight.  Needs ``/usr/bin/chromium``.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from vrcatch_web import control
from vrcatch_web.app.browser import free_port, launch_chromium
from vrcatch_web.app.server import CatchApp


def take(
    out: Path, *, throws: int = 8, seed: int = 4, width: int = 1400, height: int = 860
) -> Path:
    """Run the app, demonstrate ``throws`` throws with the simulated operator, photograph it."""
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as tmp:
        app = CatchApp(
            port=free_port(),
            input_spec=f"simulated:seed={seed}",
            sessions_dir=Path(tmp) / "sessions",
            seed=seed,
        )
        app.start()
        try:
            with sync_playwright() as p:
                browser = launch_chromium(p)
                page = browser.new_page(viewport={"width": width, "height": height})
                page.goto(app.url)
                page.get_by_role("button", name="Throw", exact=True).wait_for(timeout=60_000)
                time.sleep(2.0)
                app.loop.submit(control.AutoThrow(throws, pause=0.3))
                deadline = time.monotonic() + 120
                while app.loop.counters["throws"] < throws - 1 and time.monotonic() < deadline:
                    time.sleep(0.1)
                # the last throw: wait until the ball is about to meet the gripper
                while time.monotonic() < deadline:
                    frame = app.loop.latest
                    flying = frame.mode == "flight" and frame.ball is not None
                    if flying and abs(frame.ball[0] - frame.tcp[0]) < 0.9:
                        break
                    time.sleep(0.005)
                close = page.locator(".mantine-Notification-closeButton")
                for i in range(close.count()):  # the "software WebGL" notice of headless Chromium
                    close.nth(i).click()
                time.sleep(1.0)
                page.screenshot(path=str(out))
                browser.close()
        finally:
            app.stop()
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, nargs="?", default=Path("docs/img/app.png"))
    parser.add_argument("--throws", type=int, default=8)
    parser.add_argument("--seed", type=int, default=4)
    args = parser.parse_args(argv)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    print(take(args.out, throws=args.throws, seed=args.seed))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
