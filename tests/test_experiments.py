"""Autonomous catching, the experiments' counting, the loop policy and ``reproduce`` end to end."""

from __future__ import annotations

import io
import json
import math

import numpy as np
import pytest
from helpers import demonstrate_and_train

from vrcatch_web import cli, control, experiments, kinematics, reproduce, world
from vrcatch_web.experiments import AutonomousResult, coverage

SC = world.DEFAULT_SCENARIO
T_CATCH = 0.75


def _point_on_flight(velocity: np.ndarray, t: float = T_CATCH) -> np.ndarray:
    return world.ballistic_position(SC.start, velocity, t, SC.gravity)


def _side(velocity: np.ndarray, t: float = T_CATCH) -> np.ndarray:
    """Unit vector perpendicular to the flight at time t."""
    v = world.ballistic_velocity(velocity, t, SC.gravity)
    side = np.cross(v, [0.0, 0.0, 1.0])
    return side / np.linalg.norm(side)


@pytest.fixture(scope="module")
def reachable_throws() -> world.Throws:
    th = world.sample_throws(np.random.default_rng(5), 40, SC)
    points = _point_on_flight(th.velocity)
    from vrcatch_web import kinematics

    ok = kinematics.reachable(points) & kinematics.reachable(
        points + 0.06 * np.array([_side(v) for v in th.velocity])
    )
    keep = np.flatnonzero(ok)[:4]
    assert keep.size == 4
    return world.Throws(th.start[keep], th.velocity[keep], th.seeds[keep])


def test_coverage_hand_worked() -> None:
    assert coverage(838, 1000, 82) == pytest.approx(838 / 918)  # the paper's Table 3: 91.3 %
    assert coverage(93, 100) == 0.93
    assert math.isnan(coverage(0, 5, 5))
    with pytest.raises(ValueError, match="unreachable <= throws"):
        coverage(1, 5, 6)


def test_autonomous_rule_hand_worked(reachable_throws) -> None:
    """Four throws, one prediction each: on the flight (caught), 4 cm beside it (inside the 5 cm
    sphere: caught), 6 cm beside it (missed), and on the flight but far outside the workspace."""
    v = reachable_throws.velocity
    targets = np.array(
        [
            _point_on_flight(v[0]),
            _point_on_flight(v[1]) + 0.04 * _side(v[1]),
            _point_on_flight(v[2]) + 0.06 * _side(v[2]),
            _point_on_flight(v[3], 0.05),  # 20 cm after the launch: 3 m from the robot
        ]
    )
    result = experiments.autonomous_catches(lambda s, vel: targets, SC.start, v, SC, outside="miss")
    np.testing.assert_array_equal(result.caught, [True, True, False, False])
    np.testing.assert_array_equal(result.target_reachable, [True, True, True, False])
    assert np.all(result.enters_workspace)
    assert list(result.outcomes) == ["caught", "caught", "missed", "missed"]
    # caught on entering the sphere, a little before the ball reaches the point itself
    assert 0.6 < result.catch_time[0] < T_CATCH
    assert result.catch_time[1] > result.catch_time[0] - 0.05


def test_experiment2_counting_hand_worked() -> None:
    """6 throws: 2 whose trajectory never enters the workspace (one of them still grazes a
    reachable target), 3 caught, 1 missed with an unreachable prediction."""
    n = 6
    result = AutonomousResult(
        start=np.zeros((n, 3)),
        velocity=np.zeros((n, 3)),
        target=np.zeros((n, 3)),
        target_reachable=np.array([True, True, True, False, True, True]),
        gripper=np.zeros((n, 3)),
        enters_workspace=np.array([True, True, True, True, False, False]),
        caught=np.array([True, True, True, False, False, True]),
        catch_time=np.zeros(n),
    )
    summary = experiments.summarise_experiment2(result)
    assert (summary.throws, summary.grasps, summary.unreachable) == (6, 4, 2)
    assert summary.coverage == pytest.approx(4 / 4)
    assert summary.unreachable_targets == 1
    assert summary.grasps_of_unreachable == 1
    # the second reading: 1 prediction outside, so 5 reachable throws with 4 grasps
    assert summary.unreachable_prediction == 1 and summary.grasps_prediction_reading == 4
    assert summary.coverage_prediction_reading == pytest.approx(4 / 5)
    assert summary.grasps_of_projected == 0


def test_second_reading_counts_predictions_outside_whatever_the_outside_mode() -> None:
    """3 throws: caught with the prediction inside, caught by the projected gripper, missed by
    a gripper out of play.  Both readings of "unreachable" side by side."""
    result = AutonomousResult(
        start=np.zeros((3, 3)),
        velocity=np.zeros((3, 3)),
        target=np.zeros((3, 3)),
        target_reachable=np.array([True, False, False]),
        gripper=np.array([[0.0, 0, 0], [0.1, 0, 0], [np.nan] * 3]),
        enters_workspace=np.array([True, True, False]),
        caught=np.array([True, True, False]),
        catch_time=np.zeros(3),
    )
    s = experiments.summarise_experiment2(result, "project")
    assert (s.grasps, s.unreachable, s.coverage) == (2, 1, 1.0)
    assert (s.unreachable_prediction, s.grasps_prediction_reading) == (2, 1)
    assert s.coverage_prediction_reading == pytest.approx(1 / 1)
    assert s.grasps_of_projected == 1 and s.unreachable_targets == 1
    d = s.to_dict()
    assert d["outside"] == "project" and d["unreachable_prediction"] == 2
    for key in ("throws", "grasps", "unreachable", "unreachable_prediction"):
        assert type(d[key]) is int
    with pytest.raises(ValueError, match="outside: one of"):
        experiments.summarise_experiment2(result, "wrap")


def test_unreachable_trajectory_is_counted_unreachable() -> None:
    # straight up and down: the ball never comes near the robot
    v = np.array([[0.0, 0.0, 3.0]])
    result = experiments.autonomous_catches(lambda s, vel: np.array([[0.5, 0, 0.8]]), SC.start, v)
    assert not result.enters_workspace[0] and not result.caught[0]
    summary = experiments.summarise_experiment2(result)
    assert summary.unreachable == 1 and math.isnan(summary.coverage)


def test_policy_in_the_control_loop_agrees_with_the_batch(reachable_throws) -> None:
    """The same predictions through the real control loop (NetworkPolicy) and batched."""
    v = reachable_throws.velocity
    offsets = np.array([0.0, 0.03, 0.06, 0.0])
    table = {
        tuple(v[i]): _point_on_flight(v[i], 0.05 if i == 3 else T_CATCH) + offsets[i] * _side(v[i])
        for i in range(4)
    }

    class Model:
        n_inputs = 3

        def predict(self, velocities: np.ndarray) -> np.ndarray:
            return np.array([table[tuple(row)] for row in np.atleast_2d(velocities)])

    batch = experiments.autonomous_catches(Model(), SC.start, v, SC, outside="miss")
    policy = experiments.NetworkPolicy(Model(), SC, outside="miss")
    clock = control.SimClock()
    records = []
    device = experiments.simulated.SimulatedOperator(clock=clock)
    device.connect()
    loop = control.ControlLoop(SC, device, clock=clock, policy=policy, on_throw_end=records.append)
    for i in range(4):
        loop.submit(control.ThrowCommand(velocity=v[i]))
        loop.run_until_idle(max_time=5.0)
    outcomes = [r.outcome for r in records]
    assert outcomes == list(batch.outcomes)
    assert policy.unreachable_targets == 1 and policy.targets == 4
    for r, t in zip(records, batch.catch_time, strict=True):
        if r.outcome == "caught":
            assert r.catch_time == pytest.approx(t, abs=1e-9)


def test_reproduce_small_end_to_end(tmp_path, capsys) -> None:
    out = tmp_path / "rep"
    code = cli.main(
        [
            "reproduce",
            "--out",
            str(out),
            "--seed",
            "3",
            "--grasps",
            "60",
            "--trials",
            "20",
            "10",
            "--test-sets",
            "2",
            "--test-size",
            "20",
            "--experiment2-throws",
            "100",
            "--mode",
            "fast",
            "--max-iterations",
            "300",
        ]
    )
    assert code == 0
    results = json.loads((out / "results.json").read_text())
    demos = results["demonstrations"]
    assert demos["grasps"] == 60 and demos["throws"] >= 60
    assert demos["ratio"] == pytest.approx(60 / demos["throws"])
    assert [s["trials"] for s in results["studies"]] == [20, 10]
    for study in results["studies"]:
        assert set(study["training"]) >= {"E", "NI", "EQMA"}
        sets = study["experiment1"]
        assert [r["set"] for r in sets] == ["learn", "test1", "test2"]
        assert sets[0]["EQMT"] is None and sets[1]["EQMT"] > 0
        assert sets[0]["throws"] == study["trials"] and sets[1]["throws"] == 20
        for r in sets:
            assert r["coverage"] == pytest.approx(r["grasps"] / r["throws"])
        e2 = study["experiment2"]
        assert e2["throws"] == 100
        assert e2["coverage"] == pytest.approx(e2["grasps"] / (e2["throws"] - e2["unreachable"]))
    for name in ("report.md", "coverage.png", "catches.png"):
        assert (out / name).stat().st_size > 0
    assert (out / "sessions" / "demo-s3" / "meta.json").exists()
    meta = json.loads((out / "sessions" / "demo-s3" / "meta.json").read_text())
    assert meta["simulated"] is True
    printed = capsys.readouterr().out
    assert "Experiment 1, 20 trials" in printed and "paper" in printed
    # the paper ran 100 and 50 trials only: its columns are blank here (they showed its
    # 100-trial numbers as this study's "paper")
    assert reproduce.paper_numbers(100) is reproduce.PAPER[100]
    rows1, rows2 = reproduce.study_tables(results["studies"][0])
    assert all((r[2], r[5], r[7]) == ("/", "-", "-") for r in rows1)
    assert (rows2[0][2], rows2[0][4], rows2[0][6]) == ("-", "-", "-")
    assert reproduce.workspace_tables(results["studies"][0])[3][-1][1:5] == ["-"] * 4
    assert "(paper 0.049)" not in printed and "(86,000)" not in printed
    # issue 12, item 16: in an 80-column terminal every header word is whole
    from rich.console import Console

    narrow = Console(width=80, record=True, file=io.StringIO())
    reproduce.print_results(results, narrow)
    text = narrow.export_text()
    assert "\u2026" not in text  # rich's ellipsis: a word cut
    assert max(len(line) for line in text.splitlines()) <= 80
    for word in ("set of", "EQMT", "throws", "JL/proj", "T/proj", "JL/miss", "T/miss", "unreach."):
        assert word in text, word
    assert "(pred.)" in text and "caught" in text
    # both workspaces, side by side: the default under the keys, the torus beside it
    for study in results["studies"]:
        assert study["workspace"] == "joint-limits" and study["scaling"]["output_domain"] == (
            "trajectories"
        )
        torus = study["other_workspaces"]["torus"]
        assert [r["set"] for r in torus["experiment1"]] == ["learn", "test1", "test2"]
        assert torus["experiment2"]["throws"] == 100
        # the torus contains the joint-limited workspace: never more unreachable throws
        assert torus["experiment2"]["unreachable"] <= study["experiment2"]["unreachable"]
    assert set(results["meets_paper_bar_by_workspace"]) == {"joint-limits", "torus"}
    # both outside readings: "project" (the default) at the top, "miss" beside it, each with
    # both workspaces, every count an integer
    assert results["config"]["outside"] == "project"
    assert set(results["meets_paper_bar_by_reading"]) == {
        "joint-limits/project", "torus/project", "joint-limits/miss", "torus/miss"
    }  # fmt: skip
    for study in results["studies"]:
        assert study["outside"] == "project"
        miss = study["other_outside"]["miss"]
        parts = {
            ("project", "joint-limits"): study,
            ("project", "torus"): study["other_workspaces"]["torus"],
            ("miss", "joint-limits"): miss,
            ("miss", "torus"): miss["other_workspaces"]["torus"],
        }
        for (outside, _), part in parts.items():
            e2 = part["experiment2"]
            assert e2["outside"] == outside
            for key in ("throws", "grasps", "unreachable", "unreachable_prediction"):
                assert type(e2[key]) is int
            assert e2["coverage_prediction_reading"] == pytest.approx(
                e2["grasps_prediction_reading"] / (e2["throws"] - e2["unreachable_prediction"])
            )
            for r in part["experiment1"]:
                assert r["outside"] == outside and type(r["unreachable_prediction"]) is int
        for workspace in ("joint-limits", "torus"):
            proj = parts["project", workspace]["experiment2"]
            mis = parts["miss", workspace]["experiment2"]
            # the prediction reading does not depend on the mode; projection only adds catches
            assert proj["unreachable_prediction"] == mis["unreachable_prediction"]
            assert proj["unreachable"] == mis["unreachable"]
            assert proj["grasps"] == mis["grasps"] + proj["grasps_of_projected"]
            assert mis["grasps_of_projected"] == 0
    report = (out / "report.md").read_text()
    assert "coverage (torus/project)" in report and "paper (torus)" in report
    assert "joint-limits/miss" in report and "unreachable (prediction)" in report
    assert "T/proj" in printed and "JL/miss" in printed


# a point above the robot's shoulder: inside the paper's torus (tcp tool length), but the arm
# cannot put its tcp there inside the joint limits
ABOVE_HEAD = np.array([0.1, 0.0, 1.42])


def _through(point: np.ndarray, t: float) -> np.ndarray:
    """The initial velocity from the scenario's start that puts the ball centre on ``point`` at
    time ``t`` (parabola, no drag)."""
    return (point - SC.start - 0.5 * SC.gravity * t * t) / t


def test_reproduce_loop_default_and_fast_demos_option_give_the_same_catches(tmp_path) -> None:
    # the default steps the demonstrations through the control loop; --fast-demos (batched)
    # must give the same throws and catches, so the same learning set and the same tables
    config = dict(
        seed=5,
        grasps=22,
        trials=(10,),
        test_sets=1,
        test_size=10,
        experiment2_throws=40,
        train_mode="fast",
        max_iterations={10: 50},
    )
    assert reproduce.ReproduceConfig().fast_demos is False
    runs = {}
    for fast in (False, True):
        out = tmp_path / ("fast" if fast else "loop")
        runs[fast] = reproduce.reproduce(out, reproduce.ReproduceConfig(fast_demos=fast, **config))
        meta = json.loads((out / "sessions" / "demo-s5" / "meta.json").read_text())
        assert meta["extra"]["demonstration_path"] == ("fast" if fast else "loop")
    loop_run, fast_run = runs[False], runs[True]
    for key in ("throws", "grasps", "ratio"):
        assert loop_run["demonstrations"][key] == fast_run["demonstrations"][key]
    assert loop_run["studies"][0]["experiment2"] == fast_run["studies"][0]["experiment2"]
    args = cli.build_parser().parse_args(["reproduce", "--out", "x", "--fast-demos"])
    assert args.fast_demos


def test_workspace_tests_differ_where_the_joint_limits_bite() -> None:
    wobble = ABOVE_HEAD + np.random.default_rng(0).uniform(-0.01, 0.01, (20, 3))
    assert experiments.in_workspace(wobble, SC, "torus").all()
    assert not experiments.in_workspace(wobble, SC, "joint-limits").any()
    front = np.array([0.6, 0.0, 0.7])
    assert experiments.in_workspace(front, SC, "torus") and experiments.in_workspace(front, SC)
    assert not experiments.in_workspace(np.array([np.nan, 0, 0]), SC, "torus")
    with pytest.raises(ValueError, match="workspace: one of"):
        experiments.in_workspace(front, SC, "sphere")


def test_torus_option_counting_hand_worked() -> None:
    """3 throws: A passes exactly through ABOVE_HEAD (the prediction), B flies away from the
    robot, C passes exactly through a point in front of the robot (the prediction).

    joint-limits: A's prediction is outside the workspace (a miss), B unreachable, C caught:
    1 grasp / (3 - 1) = 50 %.  torus: A's prediction is reachable, so A is caught too:
    2 / (3 - 1) = 100 %."""
    front = np.array([0.6, 0.0, 0.7])
    velocity = np.array([_through(ABOVE_HEAD, 0.8), [3.0, 0.0, 3.0], _through(front, 0.7)])
    targets = np.array([ABOVE_HEAD, ABOVE_HEAD, front])
    model = lambda start, vel: targets  # noqa: E731
    assert experiments.trajectory_enters(SC.start, velocity, SC, "torus").tolist() == [
        True,
        False,
        True,
    ]
    expected = {"joint-limits": (1, 1, 0.5, 1), "torus": (2, 1, 1.0, 0)}
    for workspace, (grasps, unreachable, cov, outside) in expected.items():
        result = experiments.autonomous_catches(
            model, SC.start, velocity, workspace=workspace, outside="miss"
        )
        summary = experiments.summarise_experiment2(result, "miss")
        assert (summary.throws, summary.grasps, summary.unreachable) == (3, grasps, unreachable)
        assert summary.coverage == pytest.approx(cov)
        assert summary.unreachable_targets == outside
        assert result.caught.tolist() == [workspace == "torus", False, True]
    # the loop policy applies the same test
    assert np.allclose(
        experiments.NetworkPolicy(model, SC, workspace="torus").target(SC.start, velocity[0]),
        ABOVE_HEAD,
    )
    with pytest.raises(experiments.UnreachableTarget, match="joint-limits"):
        experiments.NetworkPolicy(model, SC, outside="miss").target(SC.start, velocity[0])


def test_demo_command_records_through_the_loop(tmp_path) -> None:
    from vrcatch_web.sessions import load_session

    code = cli.main(
        [
            "demo",
            "--operator",
            "simulated",
            "--grasps",
            "3",
            "--session",
            "sim",
            "--sessions-dir",
            str(tmp_path),
            "--seed",
            "1",
        ]
    )
    assert code == 0
    session = load_session("sim", sessions_dir=tmp_path)
    assert session.meta["simulated"] is True
    caught = [t for t in session.throws if t.outcome == "caught"]
    assert len(caught) == 3 and session.throws[-1].outcome == "caught"
    assert all(t.controller == "operator" for t in session.throws)
    assert session.meta["recorded"]["catch_with"] == ["gripper"]
    # joints recorded by the loop (the fast path would leave them NaN)
    assert np.all(np.isfinite(session.throws[0].series["q"]))
    assert cli.main(["demo", "--grasps", "3", "--session", "../x"]) == 2


def test_experiments_tab_runs_both_experiments(tmp_path) -> None:
    """The tab on a real viser server, driven server-side: tables, plot and scene nodes."""
    import viser

    from vrcatch_web.app.experiments_tab import build_experiments_tab
    from vrcatch_web.sessions import load_session

    _, model = demonstrate_and_train(tmp_path, "tab", grasps=50, seed=2, tests=2, iters=200)
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        tab = server.gui.add_tab_group().add_tab("Experiments")
        loaded: list = [None]
        panel = build_experiments_tab(
            server, tab, get_model=lambda: loaded[0], scenario=SC, sessions_dir=tmp_path
        )
        panel.run(1)
        assert "no model loaded" in (panel.error or "")
        loaded[0] = model
        panel.run(1)
        assert panel.error is None
        rows = panel.results["experiment1"]
        assert [r.set for r in rows] == ["learn", "test1", "test2"]
        assert "| test2 |" in panel.table.content and panel.plot.visible
        # every reading side by side, the chosen one (the defaults) shown and drawn
        assert "Reading shown: joint-limits / project" in panel.table.content
        by_reading = panel.results["experiment1_by_reading"]
        assert set(by_reading) == {
            (w, o) for w in experiments.WORKSPACES for o in experiments.OUTSIDE_MODES
        }
        assert rows is by_reading[("joint-limits", "project")]
        for key, part in by_reading.items():
            assert f"| {reproduce._short_label(f'{key[0]} / {key[1]}')} |" in panel.table.content
            assert [r.outside for r in part] == [key[1]] * 3
        panel.outside.value = "miss"
        panel.n_throws.value = 120
        assert panel.start(2)
        panel.wait(60)
        assert panel.error is None and panel.results["experiment2"].throws == 120
        assert panel.results["experiment2"].outside == "miss"
        assert "Reading shown: joint-limits / miss" in panel.table.content
        assert "unr. pred." in panel.table.content
        assert len(panel.results["experiment2_by_reading"]) == 4
        assert panel.progress.value == 100.0
        # the demonstrations used seed 2, the tab's default: Experiment 2 must still be new throws
        demonstrated = {
            tuple(t.velocity) for t in load_session("tab", sessions_dir=tmp_path).throws
        }
        thrown = {tuple(v) for v in panel.results["experiment2"].result.velocity}
        assert demonstrated and not (demonstrated & thrown)
        assert panel._paths is not None and panel._targets is not None
        assert panel.stop_button.disabled  # only while a run goes

        def stop_pressed_at_the_start():  # Stop, pressed as the run takes the model
            assert not panel.stop_button.disabled
            panel._stop.set()
            return model

        panel.get_model = stop_pressed_at_the_start
        before = panel.results["experiment2"]
        panel.run(2)  # 20,000 throws ran four readings, over a minute, with no way to stop
        assert panel.error is None and panel.status.content == (
            "Stopped: Experiment 2 after 0 of its 4 readings."
        )
        assert panel.results["experiment2"] is before and panel.stop_button.disabled
        panel.get_model = lambda: model
        panel.run(2)  # the next run is not stopped by the last one's Stop
        assert panel.error is None and "Experiment 2 done" in panel.status.content
    finally:
        server.stop()


def test_experiment1_refuses_a_dataset_other_than_the_models(tmp_path) -> None:
    from vrcatch_web import learning

    dataset, model = demonstrate_and_train(tmp_path, "own", grasps=40, seed=4, tests=1, iters=50)
    assert len(experiments.experiment1(model, dataset, SC)) == 2
    order = np.arange(len(dataset))[::-1]
    shuffled = learning.Dataset.from_arrays(dataset.inputs[order], dataset.outputs[order])
    with pytest.raises(ValueError, match="not the one the model was trained on"):
        experiments.experiment1(model, shuffled, SC)


def _beyond_the_reach(extra: float) -> tuple[np.ndarray, np.ndarray]:
    """A point ``extra`` m beyond the full stretch, in front of and above the shoulder, and
    where the gripper goes for it (the radial projection)."""
    m = SC.kinematic_model
    centre = np.array([m.shoulder_offset, 0.0, m.base_height])
    reach = m.upper_arm + np.hypot(
        m.forearm + m.wrist_to_flange + kinematics.TCP_OFFSET, m.elbow_offset
    )
    u = np.array([0.8, 0.0, 0.6])
    target = centre + (reach + extra) * u
    boundary, inside = world.gripper_target(target, SC)
    assert not inside
    # on the line to the shoulder, at the workspace's edge: within 2 mm of the full stretch
    np.testing.assert_allclose(boundary, centre + np.dot(boundary - centre, u) * u, atol=1e-9)
    assert reach - 0.002 <= np.dot(boundary - centre, u) <= reach
    return target, boundary


def test_a_prediction_3cm_beyond_the_reach_catches_under_project_and_misses_under_miss() -> None:
    target, boundary = _beyond_the_reach(0.03)
    inside = np.array([0.6, 0.1, 0.7])
    # A passes through the boundary point (3 cm from the prediction), B through a prediction
    # inside the workspace
    velocity = np.array([_through(boundary, 0.8), _through(inside, 0.8)])
    table = {tuple(velocity[0]): target, tuple(velocity[1]): inside}

    def model(start: np.ndarray, vel: np.ndarray) -> np.ndarray:
        return np.array([table[tuple(row)] for row in np.atleast_2d(vel)])

    assert np.linalg.norm(target - boundary) == pytest.approx(0.03, abs=0.002)
    for outside, caught in (("project", [True, True]), ("miss", [False, True])):
        result = experiments.autonomous_catches(model, SC.start, velocity, outside=outside)
        assert result.caught.tolist() == caught, outside
        assert result.target_reachable.tolist() == [False, True]
        np.testing.assert_array_equal(result.gripper[1], inside)  # inside: where it is
        summary = experiments.summarise_experiment2(result, outside)
        assert summary.unreachable_prediction == 1  # whatever the mode
        assert summary.grasps_of_projected == (outside == "project")
    projected = experiments.autonomous_catches(model, SC.start, velocity).gripper[0]
    np.testing.assert_allclose(projected, boundary, atol=1e-12)
    # the loop's policy gives the same point, and counts it
    policy = experiments.NetworkPolicy(model, SC)
    np.testing.assert_array_equal(policy.target(SC.start, velocity[0]), projected)
    assert (policy.unreachable_targets, policy.projected_targets) == (1, 1)
    np.testing.assert_array_equal(policy.target(SC.start, velocity[1]), inside)
    assert (policy.targets, policy.unreachable_targets, policy.projected_targets) == (2, 1, 1)
    with pytest.raises(experiments.UnreachableTarget, match="outside=miss"):
        experiments.NetworkPolicy(model, SC, outside="miss").target(SC.start, velocity[0])
    with pytest.raises(ValueError, match="outside: one of"):
        experiments.NetworkPolicy(model, SC, outside="clip")
    with pytest.raises(ValueError, match="outside: one of"):
        experiments.autonomous_catches(model, SC.start, velocity, outside="clip")


def _grazing_model(start: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    """A stand-in network: the ball's position 0.72 s after the launch, pushed up to 8 cm
    outwards (a deterministic function of the velocity), so that many predictions fall just
    outside the workspace, as the trained network's do for throws that graze it."""
    point = world.ballistic_position(start, velocity, 0.72, SC.gravity)
    push = 0.08 * (0.5 + 0.5 * np.sin(7.0 * velocity[..., :1] + 3.0 * velocity[..., 2:]))
    return point + push * np.array([0.0, 0.0, 1.0])


@pytest.mark.parametrize("outside", ["project", "miss"])
def test_the_loop_and_the_batch_give_the_same_catches_on_hundreds_of_throws(outside) -> None:
    """The batched autonomous mode and the ControlLoop with NetworkPolicy (SimClock, headless
    steps) on 240 throws: the same outcome, catch time and count of predictions outside."""
    throws = world.sample_throws(np.random.default_rng(11), 240, SC)
    batch = experiments.autonomous_catches(
        _grazing_model, throws.start, throws.velocity, SC, outside=outside
    )
    policy = experiments.NetworkPolicy(_grazing_model, SC, outside=outside)
    clock = control.SimClock()
    records = []
    device = experiments.simulated.SimulatedOperator(clock=clock)
    device.connect()
    loop = control.ControlLoop(SC, device, clock=clock, policy=policy, on_throw_end=records.append)
    for start, velocity in zip(throws.start, throws.velocity, strict=True):
        loop.submit(control.ThrowCommand(velocity=velocity, start=start))
        while loop.busy:
            loop.step()
    assert [r.outcome for r in records] == list(batch.outcomes)
    outside_count = int((~batch.target_reachable).sum())
    assert policy.unreachable_targets == outside_count
    projected_caught = int((batch.caught & ~batch.target_reachable).sum())
    # the case is exercised: predictions outside, caught and missed throws
    assert outside_count >= 30 and 30 <= batch.caught.sum() <= 220
    if outside == "project":
        assert policy.projected_targets == outside_count and projected_caught >= 10
    else:
        assert policy.projected_targets == 0 and projected_caught == 0
    for r, t in zip(records, batch.catch_time, strict=True):
        if r.outcome == "caught":
            assert r.catch_time == pytest.approx(t, abs=1e-9)


#: docs/results.md, "Regression guard": this configuration of the default reading gave these
#: coverages; coverage is deterministic given the seed, so a drop of more than the margin is a
#: change of behaviour (the margin allows for floating-point differences between machines)
GUARD_COVERAGE = {"learn": 1.00, "test1": 0.92, "test2": 0.96, "experiment2": 0.896}
GUARD_MARGIN = 0.03


@pytest.mark.slow
def test_the_default_reading_keeps_the_coverage_docs_results_gives(tmp_path) -> None:
    config = reproduce.ReproduceConfig(
        seed=0, grasps=300, trials=(100,), test_sets=2, test_size=100, experiment2_throws=500,
        fast_demos=True,
    )  # fmt: skip
    # the default reading: NI as full-batch steps, projection onto the joint-limited workspace
    assert (config.ni_unit, config.outside, config.workspace) == (
        "batch", "project", "joint-limits"
    )  # fmt: skip
    study = reproduce.reproduce(tmp_path, config)["studies"][0]
    assert study["training"]["NI"] == 86_000
    got = {r["set"]: r["coverage"] for r in study["experiment1"]}
    got["experiment2"] = study["experiment2"]["coverage"]
    for key, documented in GUARD_COVERAGE.items():
        assert got[key] >= documented - GUARD_MARGIN, (key, got[key], documented)


@pytest.mark.parametrize("size", [(7.0, 3.2), (4.0, 2.6)])  # reproduce's file, the panel's chart
def test_coverage_figure_legend_covers_no_bar(size: tuple[float, float]) -> None:
    """Issue 12, item 16: the legend sits where no bar is, inside the figure."""
    from matplotlib.transforms import Bbox

    sets = ["learn", "test1", "test2", "test3", "test4", "test5"]
    studies = [
        {
            "trials": trials,
            "experiment1": [{"set": s, "coverage": c} for s in sets],
            "experiment2": {"coverage": c},
        }
        for trials, c in ((100, 0.99), (50, 0.97))  # tall bars, up to the top right
    ]
    fig = reproduce.coverage_figure(studies, width=size[0], height=size[1])
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    (ax,) = fig.axes
    # the axes' legend or the figure's (drawn below the axes)
    (legend_artist,) = [a for a in (ax.get_legend(), *fig.legends) if a is not None]
    legend = legend_artist.get_window_extent(renderer)
    # the drawn part of each bar: a bar starts at 0, below the axes' lower limit
    bars = [Bbox.intersection(p.get_window_extent(renderer), ax.bbox) for p in ax.patches]
    assert len(bars) == 2 * (len(sets) + 1) and all(b is not None for b in bars)
    assert not any(legend.overlaps(bar) for bar in bars)
    whole = fig.bbox
    assert whole.x0 <= legend.x0 and legend.x1 <= whole.x1 and whole.y0 <= legend.y0
