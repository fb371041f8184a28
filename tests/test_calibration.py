"""Workspace calibration: the solve, the map's file format, the default map and the guided tab."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import pytest
import viser
from helpers import wait_for

from vrcatch_web import kinematics
from vrcatch_web.app.browser import free_port
from vrcatch_web.app.calibration_tab import (
    CAPTURE_WINDOW,
    CalibrationProcedure,
    build_calibration_tab,
)
from vrcatch_web.calibration import (
    CALIBRATION_TARGETS,
    DEFAULT_REACH_CENTRE,
    DEFAULT_REACH_HALF_WIDTH,
    WorkspaceMap,
    default_workspace_map,
    solve_calibration,
)
from vrcatch_web.inputs.base import open_input
from vrcatch_web.inputs.emulator import PatriotEmulator


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return q * np.sign(np.linalg.det(q))


@pytest.mark.parametrize("seed", range(5))
def test_solve_recovers_a_similarity_transform(seed: int) -> None:
    rng = np.random.default_rng(seed)
    rotation, scale, translation = random_rotation(rng), rng.uniform(0.5, 2.0), rng.normal(size=3)
    tracker = rng.uniform(-0.5, 0.5, size=(6, 3))
    robot = scale * tracker @ rotation.T + translation
    result = solve_calibration(tracker, robot)
    np.testing.assert_allclose(result.workspace_map.rotation, rotation, atol=1e-9)
    np.testing.assert_allclose(result.workspace_map.translation, translation, atol=1e-9)
    assert result.workspace_map.scale == pytest.approx(scale)
    assert result.rms < 1e-9 and result.residuals.shape == (6,)


def test_solve_with_noise_reports_the_residual() -> None:
    rng = np.random.default_rng(1)
    tracker = rng.uniform(-0.4, 0.4, size=(8, 3))
    robot = default_workspace_map().apply(tracker) + rng.normal(scale=0.005, size=(8, 3))
    result = solve_calibration(tracker, robot)
    assert 0.001 < result.rms < 0.01
    assert result.max == pytest.approx(result.residuals.max())
    assert result.workspace_map.scale == pytest.approx(1.25, rel=0.02)
    rigid = solve_calibration(tracker, robot, with_scale=False)
    assert rigid.workspace_map.scale == 1.0 and rigid.rms > result.rms


def test_solve_refuses_too_few_or_collinear_points() -> None:
    with pytest.raises(ValueError, match="at least 3 points"):
        solve_calibration(np.zeros((2, 3)), np.zeros((2, 3)))
    line = np.outer(np.arange(4.0), [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="tracker_points are collinear"):
        solve_calibration(line, CALIBRATION_TARGETS[:4])
    with pytest.raises(ValueError, match="same shape"):
        solve_calibration(np.eye(3), CALIBRATION_TARGETS)
    with pytest.raises(ValueError, match="NaN"):
        solve_calibration([[np.nan, 0, 0], [1, 0, 0], [0, 1, 0]], np.eye(3))


def test_map_round_trips_through_json(tmp_path: Path) -> None:
    original = solve_calibration(np.eye(3) * 0.3 + 0.1, CALIBRATION_TARGETS[:3]).workspace_map
    path = original.save(tmp_path / "cal" / "lab.json", residual_rms=0.004)
    loaded = WorkspaceMap.load(path)
    np.testing.assert_allclose(loaded.rotation, original.rotation)
    np.testing.assert_allclose(loaded.translation, original.translation)
    assert loaded.scale == original.scale
    assert json.loads(path.read_text())["residual_rms"] == 0.004
    points = np.random.default_rng(0).normal(size=(4, 2, 3))
    np.testing.assert_allclose(loaded.inverse_apply(loaded.apply(points)), points)


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"rotation": np.eye(3).tolist(), "translation": [0, 0, 0]}, "missing field.*scale"),
        (
            {"rotation": np.diag([1, 1, -1]).tolist(), "translation": [0, 0, 0], "scale": 1},
            "proper rotation",
        ),
        (
            {"rotation": np.eye(3).tolist(), "translation": [0, 0], "scale": 1},
            "translation must have shape",
        ),
        (
            {"rotation": np.eye(3).tolist(), "translation": [0, 0, 0], "scale": -2},
            "scale must be in",
        ),
        (
            {"rotation": np.eye(3).tolist(), "translation": [0, 0, 0], "scale": "1"},
            "scale must be a number",
        ),
        ([1, 2, 3], "must be a JSON object"),
        # text, booleans and null where numbers belong are refused, not converted
        (
            {
                "rotation": [[True, False, False], [0, 1, 0], [0, 0, 1]],
                "translation": [0, 0, 0],
                "scale": 1,
            },
            r"rotation\[0\]\[0\] must be a number, got bool",
        ),
        (
            {
                "rotation": [[1, 0, 0], ["0", "1", "0"], [0, 0, 1]],
                "translation": [0, 0, 0],
                "scale": 1,
            },
            r"rotation\[1\]\[0\] must be a number, got str",
        ),
        (
            {"rotation": np.eye(3).tolist(), "translation": ["0.5", 0, 0], "scale": 1},
            r"translation\[0\] must be a number, got str '0.5'",
        ),
        (
            {"rotation": np.eye(3).tolist(), "translation": [0.5, False, 0.25], "scale": 1},
            r"translation\[1\] must be a number, got bool",
        ),
        (
            {"rotation": np.eye(3).tolist(), "translation": [0.5, None, 0.25], "scale": 1},
            r"translation\[1\] must be a number, got NoneType",
        ),
    ],
)
def test_malformed_map_files_are_refused_naming_the_field(tmp_path: Path, data, message) -> None:
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match=message):
        WorkspaceMap.load(path)
    path.write_text("{not json")
    with pytest.raises(ValueError, match=r"bad.json: not a readable JSON"):
        WorkspaceMap.load(path)


def test_a_map_file_that_is_not_text_or_nests_too_deep_is_refused_naming_it(tmp_path) -> None:
    """Both raised from the Calibrate tab's Load map (a bare UnicodeDecodeError, a
    RecursionError), which then said nothing."""
    path = tmp_path / "odd.json"
    path.write_bytes(b"\xff\xfe\x00binary")
    with pytest.raises(ValueError, match=r"odd.json: not a readable JSON workspace map"):
        WorkspaceMap.load(path)
    path.write_text("[" * 100_000)
    with pytest.raises(ValueError, match=r"odd.json: not a workspace map \(JSON nested too"):
        WorkspaceMap.load(path)


def test_default_map_axes_and_reach() -> None:
    m = default_workspace_map()
    # tracker z points down, robot z up; tracker x forward is robot x forward
    np.testing.assert_allclose(m.apply_rotation(np.eye(3)) @ [0, 0, 1], [0, 0, -1])
    np.testing.assert_allclose(m.rotation @ [1, 0, 0], [1, 0, 0])
    centre = m.apply(DEFAULT_REACH_CENTRE)
    assert kinematics.reachable(centre)
    # the comfortable reach cube mostly lands in the arm's workspace, and spans ~1 m of it
    grid = np.stack(np.meshgrid(*[np.linspace(-1, 1, 7)] * 3), -1).reshape(-1, 3)
    robot = m.apply(DEFAULT_REACH_CENTRE + DEFAULT_REACH_HALF_WIDTH * grid)
    assert kinematics.reachable(robot).mean() > 0.8
    assert np.ptp(robot, axis=0) == pytest.approx([1.0, 1.0, 1.0])
    assert np.all(kinematics.reachable(CALIBRATION_TARGETS))


def test_procedure_solves_after_the_last_target() -> None:
    truth = default_workspace_map()
    proc = CalibrationProcedure()
    tracker_points = truth.inverse_apply(CALIBRATION_TARGETS)
    for point in tracker_points[:-1]:
        assert proc.capture(point) is None
    proc.undo()
    proc.capture(tracker_points[-2])
    result = proc.capture(tracker_points[-1])
    assert proc.done and result is not None and result.rms < 1e-9
    with pytest.raises(ValueError, match="all targets are captured"):
        proc.capture(tracker_points[0])


def test_guided_tab_with_the_emulated_tracker_and_glove_button(tmp_path: Path) -> None:
    """The operator (scripted) holds the hand at each target and presses the glove button:
    emulator -> pty -> driver -> tab -> solved map, saved and loaded again."""
    rng = np.random.default_rng(3)
    truth = WorkspaceMap(random_rotation(rng), np.array([0.1, -0.2, 0.9]), 1.6)
    hand = {"p": np.array([0.45, 0.0, 0.0])}
    emulator = PatriotEmulator(reset_delay=0.05, rate=120.0, trajectory=lambda t: hand["p"])
    emulator.start()
    device = open_input(f"patriot:{emulator.path},hemisphere=+x")
    device.connect()
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    received = []
    try:
        cal = build_calibration_tab(
            server,
            server.gui.add_tab_group().add_tab("Calibrate"),
            get_tracker_sample=device.read,
            on_calibrated=received.append,
            calibration_dir=tmp_path,
        )
        cal.start()
        # tracker points where the operator's hand goes for each target (inside the +x hemisphere)
        tracker_points = truth.inverse_apply(CALIBRATION_TARGETS)
        tracker_points = tracker_points - tracker_points.mean(0) + [0.45, 0.0, 0.0]
        for i, point in enumerate(tracker_points):
            hand["p"] = point
            # the tab's capture window holds only samples at the new point (read after the
            # last release, so the tab has seen the button up: the press below is an edge)
            wait_for(lambda: window_at(cal, point), what=f"the tab's samples at target {i}")  # noqa: B023
            emulator.press()
            wait_for(lambda: cal.procedure.index > i, what=f"the capture of target {i}")  # noqa: B023
            emulator.release()
            assert cal.procedure.index == i + 1
        # (the capture counts the target, then solves and hands the map over)
        wait_for(lambda: bool(received), what="the solved map to be handed over")
        result = cal.procedure.result
        assert result is not None and result.rms < 0.002  # the float32 cm wire format
        np.testing.assert_allclose(
            received[-1].apply(tracker_points), CALIBRATION_TARGETS, atol=0.003
        )
        assert "Residual RMS" in cal.residuals.content
        cal.name.value = "lab"
        path = cal.save()
        assert path == tmp_path / "lab.json" and path.exists()
        cal.apply(default_workspace_map(), "default")
        loaded = cal.load()
        assert loaded is not None and received[-1] is loaded
        np.testing.assert_allclose(loaded.rotation, result.workspace_map.rotation, atol=1e-12)
        cal.name.value = "../etc"
        assert cal.save() is None and "Bad name" in cal.status.content
        # a folder that cannot be written: said in the tab (it raised out of the button)
        cal.name.value = "lab"
        cal.calibration_dir = tmp_path / "lab.json" / "maps"  # inside a file
        assert cal.save() is None and cal.status.content.startswith("**Cannot save**")
    finally:
        server.stop()
        device.disconnect()
        emulator.stop()


def window_at(cal, point: np.ndarray) -> bool:
    """The calibration tab's samples in its capture window are all at ``point`` (tracker m)."""
    now = time.monotonic()
    recent = [p for t, p in list(cal._recent) if now - t <= CAPTURE_WINDOW]
    return bool(recent) and all(np.allclose(p, point, atol=1e-4) for p in recent)
