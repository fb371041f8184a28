"""The soak benchmark for 30 s (issue 13): loop kills, page reloads in Chromium, throws all the
while; the outcomes it reports must hold (the loss bound and the memory bound)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

pytestmark = [pytest.mark.browser, pytest.mark.slow, pytest.mark.timeout(1800)]


def test_a_30_s_soak_loses_at_most_one_throw_per_kill_and_does_not_grow(tmp_path: Path) -> None:
    out = tmp_path / "soak.json"
    proc = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "soak.py"), "--seconds", "30", "--json", out],
        env=dict(os.environ, PYTHONPATH=str(ROOT)),
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=1500,
    )
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-4000:]
    result = json.loads(out.read_text())
    # every scheduled kill happened and the loop came back each time
    assert result["kills"] >= 2 and result["restarts"] == result["kills"]
    assert result["reloads"] >= 2 and result["reloads_reconnected"] == result["reloads"]
    assert result["idle_at_end"] and result["clients_at_end"] == 1
    # the loss bound: only the throw in flight at a kill, and every loss is accounted for
    started, recorded, lost = (
        result[k] for k in ("throws_started", "throws_recorded", "throws_lost")
    )
    assert recorded > 0
    assert started - recorded == lost <= result["kills"]
    # the memory bound, stated by the benchmark
    assert result["rss_growth_mb"] <= result["rss_growth_bound_mb"]
    assert "Traceback" not in proc.stderr, proc.stderr[-4000:]
