"""Tests of vrcatch_web.world: scenario files, flight, throws (C1-C3) and the swept grasp test."""

from __future__ import annotations

import dataclasses
import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vrcatch_web import kinematics, world
from vrcatch_web.world import DEFAULT_SCENARIO

S = DEFAULT_SCENARIO


def with_drag(k: float, **changes) -> world.Scenario:
    return dataclasses.replace(S, drag=k, **changes)


def random_throws(n: int, seed: int = 0, scenario: world.Scenario = S):
    rng = np.random.default_rng(seed)
    v = rng.uniform(scenario.velocity_min, scenario.velocity_max, (n, 3))
    return np.broadcast_to(scenario.start, v.shape).copy(), v


# --------------------------------------------------------------------------- scenario files
def test_default_scenario_is_the_packaged_file_and_round_trips():
    assert S.model in kinematics.MODELS
    assert S.physics_hz >= 200 and S.drag == 0.0
    assert S.to_dict() == world.Scenario.from_dict(S.to_dict()).to_dict()
    assert world.Scenario.from_dict(S.to_dict()) == S
    with pytest.raises(ValueError):  # arrays are read-only
        S.start[0] = 1.0


def test_load_scenario_reads_a_real_file_and_fills_left_out_keys(tmp_path: Path):
    path = tmp_path / "windy.toml"
    path.write_text('drag = 0.02\nstart = [2, 0.5, 1]\nmodel = "kr6_r700_sixx"\n')
    sc = world.load_scenario(path)
    assert sc.drag == 0.02 and sc.model == "kr6_r700_sixx"
    np.testing.assert_array_equal(sc.start, [2.0, 0.5, 1.0])
    np.testing.assert_array_equal(sc.velocity_min, S.velocity_min)
    assert sc.physics_hz == S.physics_hz


@pytest.mark.parametrize(
    ("text", "field", "words"),
    [
        ("spin = 3\n", "spin", "unknown field"),
        ('drag = "a lot"\n', "drag", "number"),
        ("drag = true\n", "drag", "number"),
        ("drag = -0.1\n", "drag", ">= 0"),
        ("drag = nan\n", "drag", "finite"),
        ("start = [1, 2]\n", "start", "3 numbers"),
        ('start = [1, 2, "3"]\n', "start", "3 numbers"),
        ("gravity = [0, 0, inf]\n", "gravity", "NaN or inf"),
        ("velocity_min = [0, 0, 5]\nvelocity_max = [1, 1, 4]\n", "velocity_min", "z component"),
        ("physics_hz = 100\n", "physics_hz", ">= 200"),
        ("scene_hz = 0\n", "scene_hz", "> 0"),
        ("ball_radius = 0\n", "ball_radius", "> 0"),
        ("detection_radius = -0.05\n", "detection_radius", "> 0"),
        ("workspace_step = 0\n", "workspace_step", "(0, max_flight_time]"),
        ("max_flight_time = -1\n", "max_flight_time", "> 0"),
        ('model = "kr16"\n', "model", "one of"),
        ("start = [3, 0, 0.01]\n", "start", "above the floor"),
        ("physics_hz = 1e12\n", "physics_hz", "<= 10000"),
        ("max_flight_time = 1e9\nworkspace_step = 1\n", "max_flight_time", "<= 60"),
        ("workspace_step = 1e-12\n", "workspace_step", ">= 0.0001"),
        ("detection_radius = 1e6\n", "detection_radius", "<= 1"),
        # a box of 1e300 overflowed the flight's squares: landing times came out wrong
        ("velocity_min = [-1e300, 0, 0]\n", "velocity_min", "within +-1000"),
        ("start = [3, 0, 5e3]\n", "start", "within +-1000"),
    ],
)
def test_bad_scenario_values_are_refused_naming_field_and_file(
    tmp_path: Path, text: str, field: str, words: str
):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ValueError) as info:
        world.load_scenario(path)
    message = str(info.value)
    assert f"'{field}'" in message
    assert str(path) in message
    assert words in message


def test_malformed_toml_is_refused_naming_the_file(tmp_path: Path):
    path = tmp_path / "broken.toml"
    path.write_text("drag = = 1\n")
    with pytest.raises(ValueError, match=r"broken\.toml.*not valid TOML"):
        world.load_scenario(path)
    path.write_bytes(b"\xff\xfedrag = 1\n")  # not UTF-8: a bare UnicodeDecodeError before
    with pytest.raises(ValueError, match=r"broken\.toml.*not valid TOML"):
        world.load_scenario(path)


def test_from_dict_validates_like_the_loader():
    bad = {**S.to_dict(), "ball_radius": "big"}
    with pytest.raises(ValueError, match="'ball_radius'"):
        world.Scenario.from_dict(bad)
    with pytest.raises(ValueError, match="unknown field 'colour'"):
        world.Scenario.from_dict({"colour": "red"})


# --------------------------------------------------------------------------- flight
def test_ballistic_closed_form_matches_hand_computation_and_broadcasts():
    p0 = np.array([[0.0, 0.0, 1.0], [1.0, 2.0, 3.0]])
    v0 = np.array([[1.0, 0.0, 2.0], [0.0, -1.0, 0.0]])
    g = np.array([0.0, 0.0, -10.0])
    p = world.ballistic_position(p0, v0, np.array([0.5, 1.0]), g)
    np.testing.assert_allclose(p, [[0.5, 0.0, 1.0 + 1.0 - 1.25], [1.0, 1.0, 3.0 - 5.0]])
    v = world.ballistic_velocity(v0, 1.0, g)
    np.testing.assert_allclose(v, [[1.0, 0.0, -8.0], [0.0, -1.0, -10.0]])
    with pytest.raises(ValueError, match="p0"):
        world.ballistic_position([0.0, np.nan, 0.0], v0[0], 1.0, g)
    with pytest.raises(ValueError, match="v0"):
        world.ballistic_velocity([1.0, 2.0], 1.0, g)


def test_drag_free_step_is_the_closed_form_exactly():
    p0, v0 = random_throws(50)
    p, v = p0, v0
    for _ in range(240):
        p, v = world.flight_step(p, v, S.physics_dt, S)
    np.testing.assert_allclose(p, world.ballistic_position(p0, v0, 1.0, S.gravity), atol=1e-12)
    np.testing.assert_allclose(v, world.ballistic_velocity(v0, 1.0, S.gravity), atol=1e-12)
    times = np.linspace(0.0, 1.5, 31)
    pos, _ = world.simulate_flight(p0, v0, times, S)
    assert pos.shape == (50, 31, 3)
    np.testing.assert_allclose(
        pos, world.ballistic_position(p0[:, None], v0[:, None], times, S.gravity)
    )


def test_rk4_with_tiny_drag_converges_to_the_closed_form():
    p0, v0 = random_throws(20, seed=1)
    times = np.linspace(0.0, 1.0, 11)
    exact, _ = world.simulate_flight(p0, v0, times, S)
    errors = []
    for k in (1e-2, 1e-3, 1e-4, 0.0):
        pos, _ = world.simulate_flight(p0, v0, times, with_drag(k if k else 1e-300))
        errors.append(np.max(np.abs(pos - exact)))
    # the drag effect is O(k): each tenfold smaller k gives a tenfold smaller difference ...
    assert 8 < errors[0] / errors[1] < 12 and 8 < errors[1] / errors[2] < 12
    # ... and the integrator itself is exact for constant acceleration
    assert errors[3] < 1e-12


def test_rk4_matches_the_one_dimensional_drag_solution():
    # without gravity, v' = -k v^2 along one axis: v = v0 / (1 + k v0 t), x = ln(1 + k v0 t) / k
    k, speed = 0.5, 8.0
    sc = with_drag(k, gravity=np.zeros(3))
    times = np.linspace(0.0, 2.0, 21)
    pos, vel = world.simulate_flight([0.0, 0.0, 1.0], [speed, 0.0, 0.0], times, sc)
    exact = np.log1p(k * speed * times) / k
    np.testing.assert_allclose(pos[:, 0], exact, atol=1e-8)
    np.testing.assert_allclose(vel[:, 0], speed / (1 + k * speed * times), rtol=1e-8)
    np.testing.assert_allclose(pos[:, 1:], [[0.0, 1.0]] * 21, atol=1e-15)
    # fourth order: half the step, a sixteenth of the error
    half, _ = world.simulate_flight(
        [0.0, 0.0, 1.0], [speed, 0.0, 0.0], times, dataclasses.replace(sc, physics_hz=480)
    )
    ratio = np.max(np.abs(pos[:, 0] - exact)) / np.max(np.abs(half[:, 0] - exact))
    assert 12 < ratio < 20


def test_drag_flight_against_a_fine_step_reference_and_long_steps_subdivide():
    sc = with_drag(0.05)
    p0, v0 = random_throws(10, seed=2)
    fine = dataclasses.replace(sc, physics_hz=sc.physics_hz * 16)
    ref, ref_v = world.simulate_flight(p0, v0, [1.0], fine)
    got, got_v = world.flight_step(p0, v0, 1.0, sc)  # one call, sub-stepped at physics_hz
    np.testing.assert_allclose(got, ref[:, 0], atol=1e-9)
    np.testing.assert_allclose(got_v, ref_v[:, 0], atol=1e-9)
    # per-element dt
    dts = np.linspace(0.0, 1.0, 10)
    p, _ = world.flight_step(p0, v0, dts, sc)
    np.testing.assert_allclose(p[-1], ref[-1, 0], atol=1e-9)
    np.testing.assert_allclose(p[0], p0[0])


def test_energy_is_conserved_without_drag_and_lost_with_it():
    p0, v0 = random_throws(20, seed=3)
    times = np.linspace(0.0, 1.2, 61)

    def energy(pos, vel):  # per unit mass
        return 0.5 * np.sum(vel * vel, -1) - pos @ S.gravity

    pos, vel = world.simulate_flight(p0, v0, times, S)
    e = energy(pos, vel)
    np.testing.assert_allclose(e, e[:, :1].repeat(61, 1), rtol=1e-12)
    k = 0.02
    times = np.linspace(0.0, 1.2, 481)
    pos, vel = world.simulate_flight(p0, v0, times, with_drag(k))
    e = energy(pos, vel)
    assert np.all(np.diff(e, axis=1) < 0)
    # the loss is the work of the drag force: dE/dt = -k |v|^3
    power = k * np.linalg.norm(vel, axis=-1) ** 3
    work = np.sum(0.5 * (power[:, 1:] + power[:, :-1]) * np.diff(times), axis=1)
    np.testing.assert_allclose(e[:, 0] - e[:, -1], work, rtol=1e-4)


def test_landing_time_puts_the_ball_on_the_floor():
    p0, v0 = random_throws(30, seed=4)
    for sc in (S, with_drag(0.03)):
        t = world.landing_time(p0, v0, sc)
        assert np.all((t > 0) & (t < sc.max_flight_time))
        p, v = world.flight_step(p0, v0, t, sc)
        np.testing.assert_allclose(p[:, 2], sc.floor_z + sc.ball_radius, atol=1e-9)
        assert np.all(v[:, 2] < 0)
    # no gravity, moving up: never lands
    up = dataclasses.replace(S, gravity=np.zeros(3))
    assert world.landing_time(S.start, [0.0, 0.0, 1.0], up) == S.max_flight_time
    assert math.isclose(
        world.landing_time(S.start, [0.0, 0.0, -1.0], up), S.start[2] - S.ball_radius
    )


# --------------------------------------------------------------------------- workspace and throws
def test_torus_prefilter_never_drops_a_reachable_point():
    rng = np.random.default_rng(5)
    points = rng.uniform([-1.4, -1.4, -0.8], [1.4, 1.4, 1.6], (3000, 3))
    outside = ~kinematics.reachable_torus(
        points, tool_length=kinematics.TCP_OFFSET + world._TORUS_MARGIN
    )
    assert outside.sum() > 1000
    assert not np.any(kinematics.reachable(points[outside]))


@pytest.mark.parametrize("first_pass", [1, 2, 10_000])
def test_first_reachable_time_agrees_with_a_direct_check(monkeypatch, first_pass: int):
    monkeypatch.setattr(world, "_FIRST_PASS", first_pass)
    wide = dataclasses.replace(S, velocity_min=[-5.0, -1.5, 1.5], velocity_max=[-2.5, 1.5, 5.0])
    p0, v0 = random_throws(16, seed=6, scenario=wide)
    # two throws that cannot reach: straight up from the start, and away from the robot
    v0[0], v0[1] = [0.0, 0.0, 3.0], [3.0, 0.0, 3.0]
    t_first = world.first_reachable_time(p0, v0, S)
    assert np.isnan(t_first[0]) and np.isnan(t_first[1])
    enters = world.trajectory_enters_workspace(p0, v0, S)
    np.testing.assert_array_equal(enters, ~np.isnan(t_first))
    assert 5 <= enters.sum() < 16
    t_land = world.landing_time(p0, v0, S)
    late_entries = 0  # throws whose first reachable sample is not their first one in the torus
    for i in range(16):
        times = np.arange(0.0, t_land[i] + 1e-12, S.workspace_step)
        pts = world.ballistic_position(p0[i], v0[i], times, S.gravity)
        ok = kinematics.reachable(pts)
        expected = times[np.argmax(ok)] if ok.any() else np.nan
        np.testing.assert_equal(t_first[i], expected)
        in_torus = kinematics.reachable_torus(
            pts, tool_length=kinematics.TCP_OFFSET + world._TORUS_MARGIN
        )
        late_entries += ok.any() and np.argmax(ok) > np.argmax(in_torus)
    assert late_entries >= 1  # the second pass is exercised


def test_most_default_throws_cross_the_workspace_at_a_catchable_time():
    """The reason for the default scenario (docs/scenario.md)."""
    p0, v0 = random_throws(150, seed=7)
    t_first = world.first_reachable_time(p0, v0, S)
    assert np.mean(~np.isnan(t_first)) > 0.7
    assert 0.5 < np.nanmedian(t_first) < 1.2
    t_land = world.landing_time(p0, v0, S)
    assert 0.6 < np.median(t_land) < 1.3


def test_sample_throws_is_reproducible_unique_in_the_box_and_reachable():
    a = world.sample_throws(np.random.default_rng(11), 12, S)
    b = world.sample_throws(np.random.default_rng(11), 12, S)
    assert len(a) == 12
    np.testing.assert_array_equal(a.velocity, b.velocity)
    np.testing.assert_array_equal(a.seeds, b.seeds)
    np.testing.assert_array_equal(a.start, np.broadcast_to(S.start, (12, 3)))
    assert np.all((a.velocity >= S.velocity_min) & (a.velocity <= S.velocity_max))
    assert len(np.unique(a.velocity, axis=0)) == 12
    assert np.all(world.trajectory_enters_workspace(a.start, a.velocity, S))
    # each throw comes back from its own seed
    np.testing.assert_array_equal(world.velocities_from_seeds(a.seeds, S), a.velocity)
    # a longer draw from the same seed starts with the same throws
    c = world.sample_throws(np.random.default_rng(11), 20, S)
    np.testing.assert_array_equal(c.velocity[:12], a.velocity)
    with pytest.raises(ValueError):
        a.velocity[0, 0] = 0.0


def test_sample_throws_c3_filter_rejects_what_the_unfiltered_draw_keeps():
    free = world.sample_throws(np.random.default_rng(12), 60, S, require_reachable=False)
    enters = world.trajectory_enters_workspace(free.start, free.velocity, S)
    assert not enters.all()  # some unfiltered throws miss the workspace ...
    kept = world.sample_throws(np.random.default_rng(12), int(enters.sum()), S)
    # ... and the filtered draw is exactly the unfiltered stream with those removed
    np.testing.assert_array_equal(kept.velocity, free.velocity[enters])


def test_sample_throws_never_repeats_an_excluded_velocity():
    first = world.sample_throws(np.random.default_rng(13), 10, S, require_reachable=False)
    # the same generator state would draw the same vectors: all are excluded
    again = world.sample_throws(
        np.random.default_rng(13), 10, S, require_reachable=False, exclude=first.velocity
    )
    assert not (set(map(tuple, again.velocity)) & set(map(tuple, first.velocity)))
    # a box with a single point allows a single throw
    point = dataclasses.replace(S, velocity_min=S.velocity_max)
    one = world.sample_throws(np.random.default_rng(0), 1, point, require_reachable=False)
    assert len(one) == 1
    with pytest.raises(ValueError, match="only 1 of 2 unique throws"):
        world.sample_throws(
            np.random.default_rng(0), 2, point, require_reachable=False, max_candidates=50
        )


# --------------------------------------------------------------------------- grasp
def _brute_force_first_inside(b0, b1, c0, c1, r, samples=20001):
    s = np.linspace(0.0, 1.0, samples)
    rel = (b0 - c0)[None] + s[:, None] * ((b1 - b0) - (c1 - c0))[None]
    inside = np.linalg.norm(rel, axis=1) <= r
    return (s[np.argmax(inside)] if inside.any() else None), s[1] - s[0]


coordinate = st.floats(-0.5, 0.5, allow_nan=False, allow_infinity=False)
point = st.tuples(coordinate, coordinate, coordinate).map(np.array)


@settings(max_examples=300, deadline=None)
@given(point, point, point, point, st.floats(0.01, 0.3))
def test_swept_hit_agrees_with_dense_sampling(b0, b1, c0, c1, r):
    hit, frac = world.swept_sphere_hit(b0, b1, c0, c1, r)
    first, ds = _brute_force_first_inside(b0, b1, c0, c1, r)
    deep, _ = _brute_force_first_inside(b0, b1, c0, c1, r * (1 - 1e-9))
    rel0, drel = b0 - c0, (b1 - b0) - (c1 - c0)
    # a path that only touches the sphere (distance r to rounding, e.g. exactly r at the step's
    # end) may go either way; one inside it by more than rounding must be a hit
    if deep is not None:
        assert hit
    if first is not None and hit:
        assert first - ds - 1e-9 <= frac <= first + 1e-9
    if hit:
        assert 0.0 <= frac <= 1.0
        assert np.linalg.norm(rel0 + frac * drel) <= r * (1 + 1e-9) + 1e-12
        if frac > 1e-6:  # earliest: just before it, the centre is outside
            assert np.linalg.norm(rel0 + (frac - 1e-6) * drel) > r * (1 - 1e-9)
    else:
        assert np.isnan(frac)


def test_swept_hit_is_batched():
    rng = np.random.default_rng(14)
    b0, b1, c0, c1 = rng.uniform(-0.3, 0.3, (4, 500, 3))
    hit, frac = world.swept_sphere_hit(b0, b1, c0, c1, 0.1)
    assert hit.shape == frac.shape == (500,)
    assert 0 < hit.sum() < 500
    for i in range(0, 500, 50):
        h, f = world.swept_sphere_hit(b0[i], b1[i], c0[i], c1[i], 0.1)
        assert h == hit[i]
        np.testing.assert_equal(f, frac[i])


def test_fast_ball_between_frames_is_caught_only_by_the_swept_test():
    r = S.detection_radius
    dt = S.physics_dt
    speed = 30.0  # a fast ball: 12.5 cm per step, more than the sphere's 10 cm diameter
    tcp = np.zeros(3)
    b0 = np.array([-0.06, 0.0, 0.0])
    b1 = b0 + np.array([speed * dt, 0.0, 0.0])
    assert np.linalg.norm(b0) > r and np.linalg.norm(b1) > r  # per-frame sampling misses it
    caught, frac = world.grasp_test(b0, b1, tcp, tcp, True, r)
    assert caught
    assert math.isclose(frac, (0.06 - r) / (speed * dt))
    # the gripper open: no catch, whatever the geometry
    caught, frac = world.grasp_test(b0, b1, tcp, tcp, False, r)
    assert not caught and np.isnan(frac)


def test_grazing_default_throw_is_caught_between_frames():
    """At the default speed and rate a ball crossing the sphere near its edge is inside for less
    than one step: per-frame sampling misses it, the swept test does not."""
    r, dt = S.detection_radius, S.physics_dt
    p0 = np.array([0.8, 0.0, 1.0])
    v0 = np.array([-6.0, 0.0, 0.0])  # a default throw's speed near the robot: 2.5 cm per step
    # the tcp 4.9 cm off the flight line (a 2 cm chord), passed half-way between two frames
    tcp = np.array([0.8 - 6.0 * 10.5 * dt, 0.049, 1.0])
    times = np.arange(0.0, 0.25, dt)
    balls = world.ballistic_position(p0, v0, times, np.zeros(3))
    per_frame = np.linalg.norm(balls - tcp, axis=1) <= r
    assert not per_frame.any()
    caught, frac = world.grasp_test(
        balls[:-1], balls[1:], tcp, tcp, np.ones(len(times) - 1, bool), r
    )
    assert caught.sum() == 1
    step = int(np.flatnonzero(caught)[0])
    at_catch = world.lerp(balls[step], balls[step + 1], frac[step])
    assert np.linalg.norm(at_catch - tcp) == pytest.approx(r)


def test_moving_tcp_and_starting_inside():
    # the tcp moves onto a resting ball
    hit, frac = world.swept_sphere_hit(
        [0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.2, 0.0, 1.0], [0.0, 0.0, 1.0], 0.05
    )
    assert hit and math.isclose(frac, 0.75)
    # ball and tcp start inside each other's sphere: fraction 0
    hit, frac = world.swept_sphere_hit([0.01, 0, 0], [1.0, 0, 0], [0, 0, 0], [0, 0, 0], 0.05)
    assert hit and frac == 0.0
    # moving apart from outside: no hit
    hit, frac = world.swept_sphere_hit([0.1, 0, 0], [0.3, 0, 0], [0, 0, 0], [0, 0, 0], 0.05)
    assert not hit and np.isnan(frac)
    with pytest.raises(ValueError, match="radius"):
        world.swept_sphere_hit([0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], 0.0)
    with pytest.raises(ValueError, match="closed"):
        world.grasp_test([0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0], 1, 0.05)


# --------------------------------------------------------------------------- where the gripper goes
def _shoulder_and_stretch() -> tuple[np.ndarray, float]:
    m = S.kinematic_model
    stretch = np.hypot(m.forearm + m.wrist_to_flange + kinematics.TCP_OFFSET, m.elbow_offset)
    return np.array([m.shoulder_offset, 0.0, m.base_height]), float(stretch + m.upper_arm)


def test_a_target_inside_stays_where_it_is():
    inside = np.array([[0.6, 0.1, 0.7], [0.5, -0.2, 0.8]])
    out, kept = world.gripper_target(inside, S)
    np.testing.assert_array_equal(out, inside)
    assert kept.all()


def test_a_target_3cm_beyond_the_reach_goes_to_the_boundary_toward_the_shoulder():
    centre, reach = _shoulder_and_stretch()
    u = np.array([0.8, 0.0, 0.6])  # in front, upwards: the joint limits do not bite there
    target = centre + (reach + 0.03) * u
    out, kept = world.gripper_target(target, S)
    assert not kept
    # on the line to the shoulder centre, at the boundary: within 2 mm of the full stretch
    # (the wrist's orientation policy costs a little of it), and 0.1 mm farther is outside
    along = np.dot(out - centre, u)
    np.testing.assert_allclose(out, centre + along * u, atol=1e-9)
    assert world.PROJECTION_FRACTION * reach - 0.002 <= along <= world.PROJECTION_FRACTION * reach
    assert world.in_workspace(out, S)
    assert not world.in_workspace(centre + (along + 1e-4) * u, S)
    assert np.isfinite(kinematics.ik_position(out, kinematics.HOME_Q)).all()
    # the torus (joint limits ignored) gives the radial projection itself
    np.testing.assert_allclose(
        world.gripper_target(target, S, "torus")[0],
        centre + world.PROJECTION_FRACTION * reach * u,
        atol=1e-12,
    )


def test_where_the_joint_limits_bite_the_point_is_searched_toward_the_shoulder():
    _, reach = _shoulder_and_stretch()
    m = S.kinematic_model
    rng = np.random.default_rng(1)
    far = rng.uniform([-2.0, -2.0, -1.0], [2.0, 2.0, 2.5], (400, 3))
    out, kept = world.gripper_target(far, S)
    radial = np.hypot(far[:, 0], far[:, 1])
    centres = np.stack(
        [m.shoulder_offset * far[:, 0] / radial, m.shoulder_offset * far[:, 1] / radial,
         np.full(len(far), m.base_height)], axis=-1,
    )  # fmt: skip
    first = (
        centres
        + (far - centres)
        * np.minimum(
            1.0, world.PROJECTION_FRACTION * reach / np.linalg.norm(far - centres, axis=1)
        )[:, None]
    )
    searched = ~kept & ~world.in_workspace(first, S)
    assert searched.sum() > 20  # the case is exercised
    found = searched & np.isfinite(out[:, 0])
    assert found.sum() > 10
    # every point returned is reachable, on the segment from the radial projection to the
    # shoulder centre, and the outermost such point to 0.1 mm
    assert world.in_workspace(out[~np.isnan(out[:, 0])], S).all()
    seg = centres[found] - first[found]
    s = np.einsum("ij,ij->i", out[found] - first[found], seg) / np.einsum("ij,ij->i", seg, seg)
    np.testing.assert_allclose(out[found], first[found] + s[:, None] * seg, atol=1e-9)
    step = 1e-4 / np.linalg.norm(seg, axis=1)
    assert not world.in_workspace(first[found] + (s - step)[:, None] * seg, S).any()
    # one at a time gives the same points as the batch
    for i in np.flatnonzero(searched)[:5]:
        np.testing.assert_array_equal(world.gripper_target(far[i], S)[0], out[i])


def test_gripper_target_nan_in_nan_out_and_bad_input_named():
    out, kept = world.gripper_target(np.array([[np.nan, 0.0, 0.5], [0.0, 0.0, -0.6]]), S)
    assert np.isnan(out).all() and not kept.any()  # NaN, and on the A1 axis: no direction
    out, kept = world.gripper_target(np.array([3.0, 0.5, 1.0]), S, "torus")
    assert world.in_workspace(out, S, "torus") and out.shape == (3,)
    with pytest.raises(ValueError, match="workspace: one of"):
        world.gripper_target(np.zeros(3), S, "sphere")
    with pytest.raises(ValueError, match=r"points must have shape \(\.\.\., 3\)"):
        world.gripper_target(np.zeros(2), S)


def test_packaged_scenarios_load_by_name_and_the_kr6_2_one_is_designed_like_the_default():
    assert world.load_scenario("default") == world.DEFAULT_SCENARIO
    kr6_2 = world.load_scenario("kr6_2")
    assert kr6_2.model == "kr6_2"
    # designed the way the packaged one is (docs/scenario.md): 93-94 % of random throws cross
    # the workspace, the start in front of the arm and outside its reach
    for s in (world.DEFAULT_SCENARIO, kr6_2):
        v = np.random.default_rng(2024).uniform(s.velocity_min, s.velocity_max, (2000, 3))
        p = np.broadcast_to(s.start, v.shape)
        crossing = np.mean(~np.isnan(world.first_reachable_time(p, v, s)))
        assert 0.93 <= crossing <= 0.94, (s.model, crossing)
        assert s.start[0] > 0 and not world.in_workspace(s.start, s)
    with pytest.raises((ValueError, OSError)):
        world.load_scenario("no_such_scenario")


def _straight_ball(n_t: int, x0: float, speed: float, z: float) -> np.ndarray:
    """A ball (1, T, 3) moving along x at ``speed`` m/s and height ``z`` on the tick grid."""
    t = DEFAULT_SCENARIO.physics_dt * np.arange(n_t)
    return np.stack([x0 + speed * t, np.zeros(n_t), np.full(n_t, z)], axis=-1)[None]


def test_first_catch_is_the_first_closed_step_that_meets_the_sphere() -> None:
    sc = DEFAULT_SCENARIO
    dt, r = sc.physics_dt, sc.detection_radius
    n_t = 200
    ball = _straight_ball(n_t, -1.0, 2.0, 1.0)  # reaches x = 0 (the tcp) at t = 0.5 s
    tcp = np.array([[[0.0, 0.0, 1.0]]])
    closed = np.ones((1, n_t - 1), dtype=bool)
    caught, k, fraction = world.first_catch(ball, tcp, tcp, closed, sc)
    t_entry = (1.0 - r) / 2.0  # the centre crosses the sphere's surface
    assert caught[0] and k[0] == math.floor(t_entry / dt)
    assert (k[0] + fraction[0]) * dt == pytest.approx(t_entry, abs=1e-12)
    # the grip opens for the entry step: caught one step later, already inside the sphere
    later = closed.copy()
    later[0, k[0]] = False
    caught2, k2, fraction2 = world.first_catch(ball, tcp, tcp, later, sc)
    assert caught2[0] and k2[0] == k[0] + 1 and fraction2[0] == 0.0
    # an open grip never catches; the throw ends at its last step, fraction NaN
    caught3, k3, fraction3 = world.first_catch(ball, tcp, tcp, ~closed, sc)
    assert not caught3[0] and k3[0] == n_t - 2 and np.isnan(fraction3[0])


def test_first_catch_ends_the_throw_on_the_floor() -> None:
    sc = DEFAULT_SCENARIO
    n_t = 200
    ball = _straight_ball(n_t, -1.0, 2.0, 1.0)
    ball[0, 100:, 2] = sc.floor_z  # on the floor from tick 100, before it reaches the tcp
    tcp = np.array([[[0.0, 0.0, 1.0]]])
    closed = np.ones((1, n_t - 1), dtype=bool)
    grounded = ball.copy()
    grounded[0, 100:, 2] = 1.0  # the same ball, kept in the air ...
    caught, k, _ = world.first_catch(ball, tcp, tcp, closed, sc)
    assert not caught[0] and k[0] == 99  # the step that ends on the floor
    assert world.first_catch(grounded, tcp, tcp, closed, sc)[0][0]  # ... caught in the air
    with pytest.raises(ValueError, match=r"ball must be \(N, T >= 2, 3\)"):  # numpy's argmax
        world.first_catch(ball[:, :1], tcp, tcp, closed[:, :0], sc)


def test_a_catch_in_the_landing_step_counts_only_before_the_landing() -> None:
    """The ball falls 8.3 mm a step; the sphere under the landing point is entered in the step
    the ball lands in.  Entered after the landing instant (the ball under the floor) it is no
    catch; entered before it, it is."""
    sc = DEFAULT_SCENARIO
    dt, r = sc.physics_dt, sc.detection_radius
    landed = sc.floor_z + sc.ball_radius  # the ball's centre when it lands
    n_t = 12
    step = n_t - 2  # from 1 mm above the landing to 7.3 mm under it
    z = landed + 0.001 + 2.0 * dt * (step - np.arange(n_t))
    ball = np.stack([np.zeros(n_t), np.zeros(n_t), z], axis=-1)[None]
    f_land = world.landing_fraction(ball[:, step], ball[:, step + 1], sc)[0]
    assert f_land == pytest.approx(0.001 / (2.0 * dt), rel=1e-9)
    closed = np.ones((1, n_t - 1), dtype=bool)
    for entry, expected in ((0.5 * f_land, True), (0.5 * (1.0 + f_land), False)):
        top = z[step] - entry * 2.0 * dt  # the sphere's top, where the ball enters it
        tcp = np.array([[[0.0, 0.0, top - r]]])
        hit, fraction = world.grasp_test(
            ball[:, step], ball[:, step + 1], tcp[:, 0], tcp[:, 0], np.True_, r
        )
        assert hit[0] and fraction[0] == pytest.approx(entry, rel=1e-6)  # the sphere is met
        caught, k, at = world.first_catch(ball, tcp, tcp, closed, sc)
        assert caught[0] == expected and k[0] == step
        assert at[0] == pytest.approx(entry, rel=1e-6) if expected else np.isnan(at[0])
    # every step before is above the floor; one that starts on it lands at once, and one that
    # starts below it has no moment before the landing
    assert (world.landing_fraction(ball[0, :step], ball[0, 1 : step + 1], sc) == np.inf).all()
    on_floor = np.array([0.0, 0.0, landed])
    assert world.landing_fraction(on_floor, on_floor - [0.0, 0.0, 0.01], sc) == 0.0
    assert world.landing_fraction(on_floor, on_floor, sc) == 0.0
    assert world.landing_fraction(ball[0, -1], ball[0, -1], sc) == -np.inf


def test_a_relative_motion_so_slow_its_entry_root_overflows_is_no_hit_and_warns_nothing():
    """The entry root c / (-b + sqrt(disc)) of a gripper that comes towards a ball by a
    subnormal distance in a step overflows to inf: after the step, so no hit, and no
    RuntimeWarning."""
    ball = np.array([0.1, 0.0, 0.0])
    tcp1 = np.array([1e-311, 0.0, 0.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        hit, frac = world.swept_sphere_hit(ball, ball, np.zeros(3), tcp1, 0.05)
    assert not hit
    assert np.isnan(frac)
