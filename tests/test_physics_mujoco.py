"""MuJoCo physics beside the paper's sphere: free flight, the driven arm, physical catches."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

from vrcatch_web import kinematics, oracle, robot_model, timing, world
from vrcatch_web import physics_mujoco as pm

SC = world.DEFAULT_SCENARIO
DRAG = world.Scenario.from_dict({**SC.to_dict(), "drag": 0.02})
#: throws sideways from the launch point: they stay > 2.5 m from the arm
SIDEWAYS = np.array([[0.0, 2.0, 3.0], [0.0, -1.5, 4.0], [0.3, 1.0, 2.5]])
NEVER = np.full(len(SIDEWAYS), np.nan)


@pytest.mark.parametrize(("scenario", "tolerance"), [(SC, 1e-6), (DRAG, 1e-3)])
def test_free_flight_matches_the_paper_model(scenario, tolerance):
    """Arm still, gripper open: the ball follows world.simulate_flight (exactly without drag,
    thanks to the half-step start; within 1 mm with drag) until it lands."""
    start = np.broadcast_to(scenario.start, SIDEWAYS.shape)
    still = np.full((len(SIDEWAYS), 6), np.nan)
    run = pm.simulate_catches(start, SIDEWAYS, still, NEVER, scenario)
    ref, _ = world.simulate_flight(start, SIDEWAYS, run.times, scenario)
    land = world.landing_time(start, SIDEWAYS, scenario)
    before = run.times[None, :] < land[:, None] - scenario.physics_dt
    err = np.linalg.norm(run.ball - ref, axis=-1)[before]
    assert before.sum() > 300
    assert err.max() < tolerance
    # and the arm held still where the kinematics put it
    home = kinematics.fk_tcp(kinematics.HOME_Q)[:3, 3]
    assert np.abs(run.tcp - home).max() < 1e-3
    assert not run.touch.any() and not run.sphere.any() and not run.physical.any()


def test_drag_slows_the_ball_as_the_scenario_says():
    """The drag is the scenario's: without it the MuJoCo ball would be centimetres off."""
    start = np.broadcast_to(SC.start, SIDEWAYS.shape)
    still = np.full((len(SIDEWAYS), 6), np.nan)
    run = pm.simulate_catches(start, SIDEWAYS, still, NEVER, DRAG, duration=0.5)
    no_drag, _ = world.simulate_flight(start, SIDEWAYS, run.times, SC)
    assert np.linalg.norm(run.ball[:, -1] - no_drag[:, -1], axis=-1).min() > 0.01


def test_ball_bounces_off_the_floor_like_a_tennis_ball():
    """The documented contact gives the ITF rebound: dropped from 2.54 m, back up 1.35-1.47 m
    (+- 10 cm for the soft-contact model)."""
    drop = np.array([[3.0, 0.0, 2.54 + pm.PhysicsParams().ball_radius]])
    still = np.full((1, 6), np.nan)
    run = pm.simulate_catches(drop, np.zeros((1, 3)), still, [np.nan], SC, duration=2.0)
    z = run.ball[0, :, 2] - pm.PhysicsParams().ball_radius
    first_low = int(np.argmax(z < 0.01))
    rebound = z[first_low:].max()
    assert 1.25 < rebound < 1.57


def _waiting_catches(n: int = 5, seed: int = 1):
    """Throws of the scenario straight into a gripper already waiting (no lag) on each one's
    flight, 0.1 s after the oracle's first reachable point, its axis along the incoming ball
    (throws where the IK had to tilt the gripper away from the ball are left out)."""
    throws = world.sample_throws(np.random.default_rng(seed), 4 * n, SC)
    orc = oracle.oracle_catches(throws.start, throws.velocity, SC, mode="ideal")
    start, velocity = throws.start[orc.caught], throws.velocity[orc.caught]
    t = orc.catch_time[orc.caught] + 0.1
    target = np.array(
        [
            world.simulate_flight(s, v, np.array([ti]), SC)[0][0]
            for s, v, ti in zip(start, velocity, t, strict=True)
        ]
    )
    q, close = pm.catch_plan(start, velocity, target, SC)
    _, v_arrive = pm.arrival_times(start, velocity, target, SC)
    axis = kinematics.fk_tcp(np.nan_to_num(q))[:, :3, 2]
    facing = np.sum(axis * -v_arrive, axis=1) / np.linalg.norm(v_arrive, axis=1) > np.cos(0.01)
    keep = np.flatnonzero(facing & ~np.isnan(q[:, 0]))[:n]
    assert len(keep) == n
    return start[keep], velocity[keep], q[keep], close[keep]


def test_fingers_closing_on_time_hold_the_ball_and_closing_late_do_not():
    start, velocity, q, close = _waiting_catches()
    on_time = pm.simulate_catches(start, velocity, q, close, SC, q0=q)
    assert on_time.physical.all()
    assert on_time.sphere.all()
    # held: after the hold the ball is still in the gripper, against the palm (48.5 mm below
    # the tcp: palm 82 mm below it, plus the ball's radius), off the floor
    end = np.floor(on_time.hold_start / SC.physics_dt).astype(int) + 120
    rows = np.arange(len(start))
    assert np.linalg.norm(on_time.ball[rows, end] - on_time.tcp[rows, end], axis=-1).max() < 0.055
    late = pm.simulate_catches(start, velocity, q, close + 0.15, SC, q0=q)
    assert not late.physical.any()
    # the ball hit the gripper and went off: it ends out of the gripper, over 10 cm from the tcp
    assert (np.linalg.norm(late.ball[:, -1] - late.tcp[:, -1], axis=-1) > 0.1).all()


def test_a_ball_at_the_edge_of_the_sphere_is_a_sphere_catch_but_misses_the_pads():
    """45 mm beside the tcp along the pads' width (tool x): inside the 5 cm sphere, beside the
    22 mm wide pads."""
    start, velocity, q, close = _waiting_catches(n=3)
    tool_x = kinematics.fk_tcp(q)[:, :3, 0]
    run = pm.simulate_catches(start + 0.045 * tool_x, velocity, q, close, SC, q0=q)
    assert run.sphere.all()
    assert not run.physical.any()
    assert not run.touch.all(axis=-1).any()


def _moved_sideways(q: np.ndarray, d: float) -> np.ndarray:
    """The joints of the gripper poses of ``q`` (N, 6) moved ``d`` back along their own x (the
    faces' width): the ball that flew through the tcp now passes ``d`` off-centre."""
    pose = kinematics.fk_tcp(q)
    moved = pose[:, :3, 3] - d * pose[:, :3, 0]
    return kinematics.ik_position(moved, q, orientation=pose[:, :3, :3])


def _longest_run(mask: np.ndarray) -> np.ndarray:
    """The longest run of consecutive True (N,) along the last axis of ``mask`` (N, T)."""
    best = np.zeros(len(mask), dtype=int)
    count = np.zeros(len(mask), dtype=int)
    for k in range(mask.shape[1]):
        count = np.where(mask[:, k], count + 1, 0)
        best = np.maximum(best, count)
    return best


def test_a_ball_slipping_out_past_the_faces_edge_is_not_caught():
    """The waiting gripper moved sideways along the faces' width: 15 mm off-centre the ball's
    centre stays over the 40 mm wide faces, it is held and is still in the gripper 1 s after
    the hold; 25 mm off, both fingers touch it for longer than hold_time while the grip squeezes
    it out past the faces' edge, and it ends far from the gripper: no physical catch."""
    start, velocity, q, close = _waiting_catches()
    need = int(np.ceil(pm.PhysicsParams().hold_time / SC.physics_dt - 1e-9))
    for offset, held in ((0.015, True), (0.025, False)):
        moved = _moved_sideways(q, offset)
        run = pm.simulate_catches(start, velocity, moved, close, SC, q0=moved, duration=2.5)
        assert run.sphere.all()
        assert (_longest_run(run.touch.all(axis=-1)) > need).all()
        assert (run.physical == held).all(), (offset, run.physical)
        away = np.linalg.norm(run.ball[:, -1] - run.tcp[:, -1], axis=-1)
        assert (away < 0.055).all() if held else (away > 0.1).all()


def test_no_physical_catch_once_the_ball_has_reached_the_floor():
    """A gripper waiting just over the floor on the ball's bounce: both fingers hold the ball
    off the floor for over hold_time, but after its first floor contact, where the paper's rule
    and the loop end the throw: no physical catch (nor a sphere catch)."""
    v0 = np.array([[-3.0, 0.0, 3.0], [-3.2, 0.0, 3.5]])
    s0 = np.broadcast_to(SC.start, v0.shape)
    home = np.array([0.0, -np.pi / 2, np.pi / 2, 0.0, np.pi / 2, 0.0])
    free = pm.simulate_catches(s0, v0, np.full((2, 6), np.nan), NEVER[:2], SC, q0=home)
    radius = pm.PhysicsParams().ball_radius
    bounce = np.argmax(free.ball[..., 2] < SC.floor_z + radius + 0.002, axis=1)
    k = bounce + 6  # 25 ms after the bounce, on the way up
    rows = np.arange(2)
    point = free.ball[rows, k]
    v_up = (free.ball[rows, k + 1] - free.ball[rows, k - 1]) / (2 * SC.physics_dt)
    q = kinematics.ik_position(point, kinematics.HOME_Q, approach=-v_up)
    close = k * SC.physics_dt - pm.closing_lead()
    run = pm.simulate_catches(s0, v0, q, close, SC, q0=q)
    floor = run.ball[..., 2] <= SC.floor_z + radius + 0.005
    first = np.argmax(floor, axis=1)
    after = run.touch.all(axis=-1) & ~floor & (np.arange(len(run.times)) > first[:, None])
    need = int(np.ceil(pm.PhysicsParams().hold_time / SC.physics_dt - 1e-9))
    assert (_longest_run(after) >= need).all()  # held after the bounce
    assert not run.physical.any() and not run.sphere.any()


def test_the_physical_rule_tick_by_tick():
    """physical_verdicts on made-up ticks: the arm still at home, the ball against the palm
    between both touched fingers from tick 10 on (tick k: the interval from tick k-1 to k).
    The hold starts at tick 9, the start of its first tick; a ball past the faces' edge, a
    floor contact before the hold, or a close command given during the first tick move or
    cancel it."""
    dt, n_t = SC.physics_dt, 200
    times = dt * np.arange(n_t)
    pose = kinematics.fk_tcp(kinematics.HOME_Q)
    x_half, z_low, z_high = pm.finger_faces(SC)
    assert (x_half, z_low, z_high) == pytest.approx((0.02, -0.082, 0.025))
    palm = pose[:3, 3] - 0.0485 * pose[:3, 2]
    q = np.broadcast_to(kinematics.HOME_Q, (1, n_t, 6))
    touch = np.zeros((1, n_t, 2), dtype=bool)
    touch[0, 10:] = True
    params = pm.PhysicsParams()

    def verdict(ball, closing_from=0):
        closing = (np.arange(n_t) >= closing_from)[None, :]
        caught, start = pm.physical_verdicts(touch, closing, ball, q, times, SC, params)
        return bool(caught[0]), start[0]

    ball = np.broadcast_to(palm, (1, n_t, 3)).copy()
    assert verdict(ball) == (True, pytest.approx(9 * dt))
    # told to close at tick 9's end: tick 10 was not closed at its start, the hold starts at 10
    assert verdict(ball, closing_from=10) == (True, pytest.approx(10 * dt))
    for sideways, held in ((0.015, True), (0.025, False)):
        assert verdict(ball + sideways * pose[:3, 0])[0] == held
    on_tips = palm + (z_high + 0.0485 + 0.005) * pose[:3, 2]  # centre beyond the fingertips
    assert not verdict(np.broadcast_to(on_tips, (1, n_t, 3)))[0]
    bounced = ball.copy()
    bounced[0, 5, 2] = SC.floor_z + params.ball_radius  # on the floor before the hold
    assert not verdict(bounced)[0]


def test_a_step_target_is_reached_no_faster_than_the_speed_limits():
    step = kinematics.HOME_Q + np.array([1.2, 0.4, -0.6, 0.8, 0.0, 1.0])
    far = np.array([[3.5, 3.0, 1.2]])
    run = pm.simulate_catches(far, [[0.0, 2.0, 0.0]], step[None], [np.nan], SC, duration=1.5)
    q = run.q[0]
    speed = np.abs(np.diff(q, axis=0)) / SC.physics_dt
    assert (speed <= 1.02 * kinematics.VELOCITY_LIMITS).all()
    near = np.all(np.abs(q - step) < 0.01, axis=1)
    assert near.any()
    t_reached = run.times[int(np.argmax(near))]
    t_min = float(timing.move_time(kinematics.HOME_Q, step))
    assert t_min - SC.physics_dt <= t_reached < t_min + 0.2


def test_synchronised_profile_respects_the_limits():
    q0 = kinematics.HOME_Q
    q1 = q0 + np.array([2.0, -0.3, 0.5, 0.0, 1.0, -2.0])
    t = np.linspace(-0.1, 1.5, 16001)
    q = timing.synchronised_profile(q0, q1, t)
    v = np.diff(q, axis=0) / np.diff(t)[:, None]
    assert (np.abs(v) <= kinematics.VELOCITY_LIMITS * (1 + 1e-9)).all()
    a = np.diff(v, axis=0) / np.diff(t)[1:, None]
    assert (np.abs(a) <= timing.acceleration_limits() * 1.01).all()
    assert np.allclose(q[0], q0) and np.allclose(q[-1], q1)
    arrive = t[int(np.argmax(np.all(np.abs(q - q1) < 1e-12, axis=1)))]
    assert arrive >= float(timing.move_time(q0, q1)) - 1e-3


def test_fingers_close_at_the_gripper_speed():
    t = np.linspace(0.0, 1.0, 1001)
    ref = pm.finger_reference([0.2, np.nan], t)
    assert (ref[1] == robot_model.GRIPPER_OPEN).all()
    speed = np.abs(np.diff(ref[0])) / np.diff(t)
    assert speed.max() == pytest.approx(robot_model.GRIPPER_SPEED)
    closed_at = t[int(np.argmax(ref[0] == robot_model.GRIPPER_CLOSED))]
    assert closed_at == pytest.approx(
        0.2 + robot_model.GRIPPER_OPEN / robot_model.GRIPPER_SPEED, abs=2e-3
    )


def test_verdict_table_and_bad_input():
    table = pm.verdict_table([True, True, False, False, True], [True, False, True, False, False])
    assert table == {"throws": 5, "both": 1, "sphere_only": 2, "physical_only": 1, "neither": 1}
    with pytest.raises(ValueError, match="sphere and physical"):
        pm.verdict_table([True], [True, False])
    with pytest.raises(ValueError, match="hold_time"):
        pm.PhysicsParams(hold_time=0.0)
    with pytest.raises(ValueError, match="velocity"):
        pm.simulate_catches(SC.start, [[1.0, np.nan, 0.0]], [[0.0] * 6], [0.1], SC)
    with pytest.raises(ValueError, match="q_target must be"):
        pm.simulate_catches(SC.start, [[1.0, 0.0, 0.0]], [[0.0] * 5], [0.1], SC)
    with pytest.raises(ValueError, match="close_time must be"):
        pm.simulate_catches(SC.start, [[1.0, 0.0, 0.0]], [[0.0] * 6], [0.1, 0.2], SC)


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("pad_friction", float("nan"), "pad_friction must be finite"),
        ("ball_friction", -0.5, "ball_friction must be >= 0"),
        ("arm_damping_ratio", -1.0, "arm_damping_ratio must be >= 0"),
        ("substeps", True, "substeps must be an integer"),
        ("close_advance", "0.01", "close_advance must be a number"),
        ("ball_mass", True, "ball_mass must be a number"),
        ("ball_restitution", "0.7", "ball_restitution must be a number"),
        ("ball_radius", 0.2, "ball_radius must be < 0.05 m"),
        ("hold_time", 1e9, r"hold_time must be <= 60 s"),
    ],
)
def test_physics_params_refuse_what_no_model_can_be(field, value, message):
    """A ValueError naming the field, before any MJCF is written (not a bare TypeError, nor
    MuJoCo's XML parser, nor a NaN in the XML, nor a ball wider than the open gripper)."""
    with pytest.raises(ValueError, match=f"PhysicsParams.{message}"):
        pm.PhysicsParams(**{field: value})
    # the edges that are models: no friction, no damping
    pm.PhysicsParams(ball_friction=0.0, pad_friction=0.0, arm_damping_ratio=0.0)


def test_the_model_follows_the_urdf():
    """The MuJoCo tcp is where the kinematics put it, for a few poses."""
    import mujoco

    model = pm.build_model(SC)
    data = mujoco.MjData(model)
    rng = np.random.default_rng(3)
    lo, hi = kinematics.JOINT_LIMITS[:, 0], kinematics.JOINT_LIMITS[:, 1]
    for q in rng.uniform(lo, hi, size=(5, 6)):
        for j, name in enumerate(robot_model.ARM_JOINTS):
            data.qpos[model.joint(name).qposadr[0]] = q[j]
        mujoco.mj_kinematics(model, data)
        assert np.allclose(
            data.site(robot_model.TCP_LINK).xpos, kinematics.fk_tcp(q)[:3, 3], atol=1e-9
        )


def test_the_scenario_names_its_physics(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('physics = "mujoco"\n')
    scenario = world.load_scenario(path)
    assert scenario.physics == "mujoco"
    assert scenario.to_dict()["physics"] == "mujoco"
    assert world.Scenario.from_dict(scenario.to_dict()) == scenario
    assert "physics" not in SC.to_dict() and SC.physics == "paper"
    path.write_text('physics = "bullet"\n')
    with pytest.raises(ValueError, match="'physics'"):
        world.load_scenario(path)


def test_experiment2_through_physics_gives_both_verdicts():
    """An oracle-driven "model" through Experiment 2: the 2x2 tables add up, the paper's model
    credits at least the catches the fingers hold, and some throws are held."""
    from vrcatch_web import experiments

    def model(start, velocity):
        found = oracle.oracle_catches(start, velocity, SC, mode="realistic")
        return np.where(np.isnan(found.catch_point), SC.start, found.catch_point)

    exp2 = experiments.experiment2(model, SC, n=24, seed=5)
    cache: dict = {}
    report = pm.physics_report([], exp2, SC, oracle_cache=cache)
    for name in ("experiment2", "oracle"):
        table = report[name]["sphere_vs_physical"]
        assert sum(table[k] for k in ("both", "sphere_only", "physical_only", "neither")) == 24
        assert table["both"] > 0
        paper = report[name]["paper_model_vs_physical"]
        assert paper["both"] + paper["sphere_only"] == report[name]["paper_model_grasps"]
    assert report["experiment2"]["paper_model_grasps"] == exp2.grasps
    # the oracle's table depends on the throws only: a second study reuses it
    again = pm.physics_report([], exp2, SC, oracle_cache=cache)
    assert again["oracle"] is report["oracle"] and len(cache) == 1
    assert again["experiment2"] == report["experiment2"]


def test_reproduce_prints_the_physics_tables():
    from vrcatch_web import reproduce

    table = {"throws": 10, "both": 4, "sphere_only": 3, "physical_only": 1, "neither": 2}
    part = {"sphere_vs_physical": table, "paper_model_vs_physical": table}
    study = {"physics": {"hold_time": 0.5, "params": {}, "experiment2": part}}
    header, rows = reproduce.physics_tables(study)
    assert header[3:] == ["both", "sphere only", "physical only", "neither"]
    assert rows == [
        ["experiment2", "sphere (MuJoCo)", "10", "4", "3", "1", "2"],
        ["experiment2", "paper model", "10", "4", "3", "1", "2"],
    ]
    assert reproduce.physics_tables({}) == (header, [])


@pytest.mark.slow
def test_reproduce_with_mujoco_physics_writes_the_tables(tmp_path):
    """`reproduce --physics mujoco` end to end at a small size: every study has the three 2x2
    tables, the report shows them, the demonstrations stay on the paper model."""
    import dataclasses
    import json

    from vrcatch_web import cli, reproduce

    config = reproduce.ReproduceConfig(
        seed=5,
        grasps=22,
        trials=(10,),
        test_sets=1,
        test_size=10,
        experiment2_throws=20,
        fast_demos=True,
        train_mode="fast",
        max_iterations={10: 50},
    )
    scenario = dataclasses.replace(SC, physics="mujoco")
    results = reproduce.reproduce(tmp_path, config, scenario)
    physics = results["studies"][0]["physics"]
    assert physics["experiment1"]["sphere_vs_physical"]["throws"] == 20  # learn 10 + test 10
    assert physics["experiment2"]["sphere_vs_physical"]["throws"] == 20
    assert physics["oracle"]["paper_model_grasps"] > 0
    assert results["scenario"]["physics"] == "mujoco"
    assert "sphere (MuJoCo)" in (tmp_path / "report.md").read_text()
    meta = json.loads((tmp_path / "sessions" / "demo-s5" / "meta.json").read_text())
    assert "scenario" in meta and "physics" not in meta["scenario"]  # the paper model's
    args = cli.build_parser().parse_args(["reproduce", "--out", "x", "--physics", "mujoco"])
    assert args.physics == "mujoco"


def test_reproduce_can_record_its_demonstrations_through_mujoco(tmp_path):
    """`reproduce --demo-physics mujoco`: the demonstrations step the control loop in MuJoCo, the
    session says physics: mujoco, the learning set is its physical catches; refused with
    --fast-demos."""
    import json

    from vrcatch_web import cli, reproduce, sessions

    with pytest.raises(ValueError, match="drop --fast-demos"):
        reproduce.ReproduceConfig(fast_demos=True, demo_physics="mujoco")
    with pytest.raises(ValueError, match="demo_physics"):
        reproduce.ReproduceConfig(demo_physics="bullet")
    config = reproduce.ReproduceConfig(
        seed=3,
        grasps=8,
        trials=(5,),
        test_sets=1,
        test_size=3,
        experiment2_throws=10,
        train_mode="fast",
        max_iterations={5: 30},
        demo_physics="mujoco",
    )
    results = reproduce.reproduce(tmp_path, config, SC)
    assert results["config"]["demo_physics"] == "mujoco"
    assert results["scenario"].get("physics", "paper") == "paper"  # the experiments' world
    meta = json.loads((tmp_path / "sessions" / "demo-s3" / "meta.json").read_text())
    assert meta["physics"] == "mujoco"
    records = sessions.load_session(tmp_path / "sessions" / "demo-s3").throws
    caught = [r for r in records if r.outcome == "caught"]
    assert len(caught) == 8 == results["demonstrations"]["grasps"]
    assert all(r.extra["physical_caught"] for r in caught)
    assert "mujoco world model" in (tmp_path / "report.md").read_text()
    args = cli.build_parser().parse_args(["reproduce", "--out", "x", "--demo-physics", "mujoco"])
    assert args.demo_physics == "mujoco"
