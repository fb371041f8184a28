"""``vrcatch-web serve`` as a user runs it (issue 13): a host it cannot serve on, a taken port,
Ctrl-C from a terminal.  Real subprocesses, real sockets, real signals."""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import sys
from pathlib import Path

import pytest
from helpers import WAIT, terminal_sigint

from vrcatch_web import cli
from vrcatch_web.app.browser import free_port

ROOT = Path(__file__).resolve().parent.parent


def start_serve(tmp_path: Path, *args: str) -> tuple[subprocess.Popen, list[str]]:
    """``vrcatch-web serve ARGS`` in a process group of its own (as a terminal's foreground job);
    returns it and its stdout lines up to the one with the URL."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen(
        [sys.executable, "-m", "vrcatch_web.cli", "serve", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tmp_path,
        env=env,
        start_new_session=True,
        preexec_fn=terminal_sigint,
    )
    lines: list[str] = []
    while not lines or "open http://" not in lines[-1]:
        line = proc.stdout.readline()
        if not line:
            proc.wait(WAIT)
            raise AssertionError(f"serve ended before its URL: {proc.stderr.read()}")
        lines.append(line)
    return proc, lines


def stop_with_ctrl_c(proc: subprocess.Popen) -> tuple[str, str]:
    """Ctrl-C as a terminal sends it: SIGINT to the whole foreground group (app and loop)."""
    try:
        os.killpg(proc.pid, signal.SIGINT)
        return proc.communicate(timeout=WAIT)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(WAIT)


@pytest.mark.parametrize(
    ("host", "reason"),
    [("999.1.1.1", "cannot be resolved"), ("192.0.2.1", "not an address of this machine")],
)
def test_a_host_it_cannot_serve_on_fails_at_once_naming_it(
    tmp_path: Path, capsys, host: str, reason: str
) -> None:
    argv = ["serve", "--host", host, "--port", str(free_port()), "--sessions-dir", str(tmp_path)]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err
    assert host in err and reason in err


def test_a_taken_port_is_reported_with_the_port_used(tmp_path: Path) -> None:
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        proc, lines = start_serve(tmp_path, "--port", str(port), "--sessions-dir", "s")
        _, err = stop_with_ctrl_c(proc)
    used = int(re.search(r"http://127\.0\.0\.1:(\d+)", lines[-1]).group(1))
    assert used != port
    assert f"port {port} is taken; serving on port {used} instead" in "".join(lines)
    assert proc.returncode == 0, err


def test_ctrl_c_stops_serve_without_a_traceback_from_the_loop_process(tmp_path: Path) -> None:
    proc, _ = start_serve(tmp_path, "--port", str(free_port()), "--sessions-dir", "s")
    _, err = stop_with_ctrl_c(proc)
    assert proc.returncode == 0, err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
