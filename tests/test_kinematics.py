"""Tests of the KR6 kinematics: reference values, IK round trips, limits, workspace, DH model.

The FK-against-yourdfpy comparison with the URDF lives in tests/test_urdf.py.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vrcatch_web import kinematics as k
from vrcatch_web import world

M = k.DEFAULT_MODEL
TWO_PI = 2.0 * np.pi


def random_configs(rng: np.random.Generator, n: int, model: k.KinematicParams = M) -> np.ndarray:
    lim = model.limits
    return rng.uniform(lim[:, 0], lim[:, 1], (n, 6))


def angle_diff(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a - b| modulo 2 pi, in [0, pi]."""
    return np.abs((a - b + np.pi) % TWO_PI - np.pi)


def roundtrip_error(solutions: np.ndarray, poses: np.ndarray, model=M) -> np.ndarray:
    """Per solution row: max |fk(solution) - pose| (0 for NaN rows)."""
    ok = ~np.isnan(solutions[..., 0])
    back = k.fk(np.where(ok[..., None], solutions, 0.0), model)
    err = np.abs(back - poses[..., None, :, :]).max(axis=(-1, -2))
    return np.where(ok, err, 0.0)


def inside_limits(q: np.ndarray, model=M) -> np.ndarray:
    lim = model.limits
    return np.all((q >= lim[:, 0] - 1e-12) & (q <= lim[:, 1] + 1e-12), axis=-1)


@pytest.fixture(autouse=True)
def _no_warnings():
    """Numerical warnings (invalid value, divide by zero) are failures: NaN is the answer."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield


# --------------------------------------------------------------------------- reference values
@pytest.mark.parametrize(
    ("q", "position", "rotation"),
    [
        ([0, 0, 0, 0, 0, 0], [0.980, 0, 0.435], [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]),
        (
            [0, -np.pi / 2, np.pi / 2, 0, 0, 0],
            [0.525, 0, 0.890],
            [[0, 0, 1], [0, 1, 0], [-1, 0, 0]],
        ),
        ([0, -np.pi / 2, 0, 0, 0, 0], [-0.010, 0, 1.355], np.eye(3)),
    ],
)
def test_fk_reference_check_values(q, position, rotation):
    for pose in (k.fk(q), k.fk(np.array([q, q]))[1]):  # the float path and the batched path
        np.testing.assert_allclose(pose[:3, 3], position, atol=1e-12)
        np.testing.assert_allclose(pose[:3, :3], rotation, atol=1e-12)
        np.testing.assert_array_equal(pose[3], [0, 0, 0, 1])


def test_reach_and_limits_from_the_reference():
    assert M.reach == pytest.approx(0.9015, abs=5e-5)
    np.testing.assert_allclose(
        np.degrees(k.JOINT_LIMITS),
        [[-170, 170], [-190, 45], [-120, 156], [-185, 185], [-120, 120], [-350, 350]],
    )
    np.testing.assert_allclose(np.degrees(k.VELOCITY_LIMITS), [360, 300, 360, 381, 388, 615])
    assert k.JOINT_LIMITS.shape == (6, 2)


def test_fk_tcp_is_tool0_moved_along_its_z():
    q = random_configs(np.random.default_rng(3), 50)
    tool0, tcp = k.fk(q), k.fk_tcp(q)
    np.testing.assert_allclose(tcp[:, :3, :3], tool0[:, :3, :3])
    np.testing.assert_allclose(tcp[:, :3, 3], tool0[:, :3, 3] + k.TCP_OFFSET * tool0[:, :3, 2])


def test_fk_single_pose_path_equals_batched_path_and_keeps_leading_shape():
    q = random_configs(np.random.default_rng(4), 24)
    batched = k.fk(q.reshape(2, 3, 4, 6))
    assert batched.shape == (2, 3, 4, 4, 4)
    single = np.array([k.fk(row) for row in q])
    np.testing.assert_allclose(batched.reshape(-1, 4, 4), single, atol=1e-15)


# --------------------------------------------------------------------------- IK round trip
def test_ik_round_trip_10000_configurations():
    rng = np.random.default_rng(12345)
    q = random_configs(rng, 10_000)
    poses = k.fk(q)
    solutions = k.ik(poses)
    assert solutions.shape == (10_000, 8, 6)
    # every solution that exists maps back to the pose
    assert roundtrip_error(solutions, poses).max() < 1e-9
    # and the original configuration is one of them (modulo 2 pi)
    closest = np.nanmin(angle_diff(solutions, q[:, None, :]).max(axis=-1), axis=1)
    assert closest.max() < 1e-8
    # angles come back wrapped
    assert np.nanmax(np.abs(solutions)) <= np.pi + 1e-12
    # a pose has either all joints of a row or none
    assert np.array_equal(np.isnan(solutions).any(-1), np.isnan(solutions).all(-1))


def test_ik_single_pose_path_equals_batched_path():
    q = random_configs(np.random.default_rng(5), 40)
    poses = k.fk(q)
    batched = k.ik(poses)
    single = np.array([k.ik(p) for p in poses])
    np.testing.assert_allclose(single, batched, atol=1e-12)
    assert np.array_equal(np.isnan(single), np.isnan(batched))
    assert k.ik(poses.reshape(4, 10, 4, 4)).shape == (4, 10, 8, 6)
    assert k.ik(np.empty((0, 4, 4))).shape == (0, 8, 6)


@pytest.mark.parametrize("name", sorted(k.MODELS))
def test_variants_round_trip(name):
    model = k.MODELS[name]
    q = random_configs(np.random.default_rng(6), 3000, model)
    poses = k.fk(q, model)
    solutions = k.ik(poses, model)
    assert roundtrip_error(solutions, poses, model).max() < 1e-9
    closest = np.nanmin(angle_diff(solutions, q[:, None, :]).max(axis=-1), axis=1)
    assert closest.max() < 1e-8
    nearest = k.ik_nearest(poses, q, model)
    np.testing.assert_allclose(nearest, q, atol=1e-8)


def test_ik_solution_count_reflects_the_geometry():
    # an ordinary pose in front of the robot: all 8 closed-form solutions exist
    pose = k.fk(np.array([0.2, -1.0, 0.8, 0.3, 0.9, -0.4]))
    assert np.all(~np.isnan(k.ik(pose)))
    # the reference's "up" pose (upper arm vertical, forearm horizontal)
    pose = k.fk([0, -np.pi / 2, np.pi / 2, 0, np.pi / 2, 0])
    assert (~np.isnan(k.ik(pose)[:, 0])).sum() >= 4


@pytest.mark.parametrize("q5", [0.0, np.pi, -np.pi, 1e-14, 1e-9, -1e-6])
def test_wrist_singularity_round_trips(q5):
    """At A5 = 0 (or pi) only A4 + A6 is defined; the solver still returns exact solutions."""
    q = np.array([0.3, -1.1, 0.7, 0.8, q5, -0.5])
    pose = k.fk(q)
    for solutions in (k.ik(pose)[None], k.ik(np.stack([pose] * 8))):
        assert roundtrip_error(solutions, np.stack([pose] * len(solutions))).max() < 1e-9
        assert (~np.isnan(solutions[..., 0])).sum() >= len(solutions) * 4


def test_shoulder_singularity_wrist_on_the_a1_axis():
    """Wrist centre straight above the base: A1 is free, the solver picks one and stays exact."""
    fore = np.hypot(M.forearm, M.elbow_offset)
    psi = np.arctan2(M.elbow_offset, M.forearm)
    q2 = -np.pi / 2  # upper arm up; the forearm leans back until the wrist is over the axis
    q3 = psi + np.arccos(-M.shoulder_offset / fore) - q2
    q = np.array([0.4, q2, q3, 0.3, 0.8, -0.2])
    pose = k.fk(q)
    wrist = pose[:3, 3] - M.wrist_to_flange * pose[:3, 2]
    assert np.hypot(wrist[0], wrist[1]) < 1e-12
    for solutions in (k.ik(pose)[None], k.ik(np.stack([pose] * 7))):
        assert roundtrip_error(solutions, np.stack([pose] * len(solutions))).max() < 1e-9
        assert np.all(np.isfinite(solutions[:, :4]))


# --------------------------------------------------------------------------- ik_nearest and limits
def test_ik_nearest_returns_the_reference_configuration():
    rng = np.random.default_rng(7)
    q = random_configs(rng, 10_000)
    nearest = k.ik_nearest(k.fk(q), q)
    np.testing.assert_allclose(nearest, q, atol=1e-8)
    # the single-pose path agrees
    for i in range(20):
        np.testing.assert_allclose(k.ik_nearest(k.fk(q[i]), q[i]), q[i], atol=1e-8)


def test_ik_nearest_uses_2pi_shifts_for_a6_and_a2():
    # A6 = 300 deg (inside +-350): ik wraps it to -60 deg; ik_nearest restores it from q_ref
    q = np.array([0.1, -1.0, 0.9, 0.2, 0.7, np.radians(300)])
    pose = k.fk(q)
    assert np.nanmin(angle_diff(k.ik(pose)[:, 5], q[5])) < 1e-9
    assert np.nanmax(k.ik(pose)[:, 5]) <= np.pi
    np.testing.assert_allclose(k.ik_nearest(pose, q), q, atol=1e-9)
    # from q_ref = 0 the nearest A6 is -60 deg, also inside the limits
    away = k.ik_nearest(pose, np.array([0.1, -1.0, 0.9, 0.2, 0.7, 0.0]))
    assert away[5] == pytest.approx(np.radians(-60), abs=1e-9)
    # A2 = -185 deg: only the shifted value is inside [-190, 45]; ik gives +175 deg
    q = np.array([0.1, np.radians(-185), 1.2, 0.2, 0.7, 0.3])
    pose = k.fk(q)
    assert np.nanmin(np.abs(k.ik(pose)[:, 1] - np.radians(175))) < 1e-9
    np.testing.assert_allclose(k.ik_nearest(pose, q), q, atol=1e-9)
    ref = q.copy()
    ref[3] += 0.1  # a nearby reference: still the shifted A2
    np.testing.assert_allclose(k.ik_nearest(pose, ref), q, atol=1e-9)


def test_ik_nearest_never_leaves_the_limits():
    rng = np.random.default_rng(8)
    q = rng.uniform(-np.pi, np.pi, (5000, 6))  # many outside the limits
    poses = k.fk(q)
    refs = random_configs(rng, 5000)
    nearest = k.ik_nearest(poses, refs)
    found = ~np.isnan(nearest[:, 0])
    assert found.mean() > 0.5
    assert np.all(inside_limits(nearest[found]))
    assert np.abs(k.fk(nearest[found]) - poses[found]).max() < 1e-9
    # a pose whose every solution needs A1 = 175 deg (outside +-170) has no answer
    pose = k.fk(np.array([np.radians(175), -1.2, 0.9, 0.0, 0.8, 0.0]))
    solutions = k.ik(pose)
    ok = ~np.isnan(solutions[:, 0])
    if not np.any(inside_limits(solutions[ok])):
        assert np.all(np.isnan(k.ik_nearest(pose, np.zeros(6))))


def test_ik_nearest_prefers_the_closest_solution():
    q = np.array([0.4, -1.3, 1.1, 0.5, 0.9, 0.2])
    pose = k.fk(q)
    solutions = k.ik(pose)
    ref = q + 0.05
    best = k.ik_nearest(pose, ref)
    cost = np.sum((best - ref) ** 2)
    lim = M.limits
    for s in solutions[~np.isnan(solutions[:, 0])]:
        for shift in (-TWO_PI, 0.0, TWO_PI):
            for j in range(6):
                cand = s.copy()
                cand[j] += shift
                if inside_limits(cand) and np.all(inside_limits(cand)):
                    assert cost <= np.sum((cand - ref) ** 2) + 1e-12
    assert np.all((best >= lim[:, 0]) & (best <= lim[:, 1]))


def test_ik_nearest_weights_and_broadcasting():
    q = random_configs(np.random.default_rng(9), 6)
    poses = k.fk(q)
    w = np.array([1.0, 1.0, 1.0, 0.1, 0.1, 0.1])
    np.testing.assert_allclose(k.ik_nearest(poses, q, weights=w), q, atol=1e-8)
    # one q_ref for many poses, one pose for many q_ref
    assert k.ik_nearest(poses, k.HOME_Q).shape == (6, 6)
    assert k.ik_nearest(poses[0], q).shape == (6, 6)
    np.testing.assert_allclose(k.ik_nearest(poses[0], q)[0], q[0], atol=1e-8)


# --------------------------------------------------------------------------- unreachable -> NaN
def test_unreachable_poses_give_nan_not_exceptions():
    far = np.eye(4)
    far[:3, 3] = [3.0, 0.0, 0.4]
    assert np.all(np.isnan(k.ik(far)))
    assert np.all(np.isnan(k.ik(np.stack([far] * 10))))
    assert np.all(np.isnan(k.ik_nearest(far, k.HOME_Q)))
    assert np.all(np.isnan(k.ik_position([3.0, 0.0, 0.4], k.HOME_Q)))
    assert not k.reachable([3.0, 0.0, 0.4])
    points = np.array([[3.0, 0, 0.4], [0.0, 0.0, -2.0], [0.6, 0.1, 0.5]])
    np.testing.assert_array_equal(k.reachable(points), [False, False, True])
    q = k.ik_position(points, k.HOME_Q)
    assert np.all(np.isnan(q[:2])) and np.all(np.isfinite(q[2]))


# --------------------------------------------------------------------------- position-only IK
def test_ik_position_puts_the_tcp_on_the_point_inside_the_limits():
    rng = np.random.default_rng(10)
    points = k.fk_tcp(random_configs(rng, 3000))[:, :3, 3]
    q = k.ik_position(points, k.HOME_Q)
    found = ~np.isnan(q[:, 0])
    assert found.mean() > 0.9
    assert np.all(inside_limits(q[found]))
    np.testing.assert_allclose(k.fk_tcp(q[found])[:, :3, 3], points[found], atol=1e-9)
    # away from the wrist singularity wherever the policy could manage it
    assert np.mean(np.abs(np.sin(q[found, 4])) >= np.sin(k.WRIST_MARGIN)) > 0.99
    # the single-point path gives the same answer as the batch
    for i in range(10):
        np.testing.assert_allclose(k.ik_position(points[i], k.HOME_Q), q[i], atol=1e-12)


def test_ik_position_default_orientation_faces_outward_tilted_down():
    p = np.array([0.6, 0.2, 0.4])
    q = k.ik_position(p, k.HOME_Q)
    tcp = k.fk_tcp(q)
    np.testing.assert_allclose(tcp[:3, 3], p, atol=1e-9)
    np.testing.assert_allclose(tcp[:3, 2], k.default_approach(p), atol=1e-9)
    radial = np.array([0.6, 0.2, 0.0]) / np.hypot(0.6, 0.2)
    assert np.dot(tcp[:3, 2], radial) == pytest.approx(np.cos(np.radians(30)))
    assert tcp[2, 2] == pytest.approx(-0.5)
    # the gripper's opening axis (x) points as far down as the approach allows
    assert tcp[2, 0] < -0.8


def test_ik_position_follows_the_approach_and_the_hand_orientation():
    p = np.array([0.6, -0.2, 0.7])
    approach = np.array([1.0, 0.3, -0.2])
    q = k.ik_position(p, k.HOME_Q, approach=approach)
    tcp = k.fk_tcp(q)
    np.testing.assert_allclose(tcp[:3, 3], p, atol=1e-9)
    np.testing.assert_allclose(tcp[:3, 2], approach / np.linalg.norm(approach), atol=1e-9)
    # a reachable hand orientation is taken as it is
    hand = k.fk_tcp(np.array([0.3, -1.2, 1.0, 0.4, 1.0, 0.6]))
    q = k.ik_position(hand[:3, 3], k.HOME_Q, orientation=hand[:3, :3])
    np.testing.assert_allclose(k.fk_tcp(q), hand, atol=1e-9)
    # a tracker's rounded direction cosines are accepted and made exact, keeping the z axis
    rounded = np.round(hand[:3, :3], 3)
    q = k.ik_position(hand[:3, 3], k.HOME_Q, orientation=rounded)
    tcp = k.fk_tcp(q)
    np.testing.assert_allclose(tcp[:3, 3], hand[:3, 3], atol=1e-9)
    np.testing.assert_allclose(
        tcp[:3, 2], rounded[:, 2] / np.linalg.norm(rounded[:, 2]), atol=1e-12
    )
    np.testing.assert_allclose(tcp[:3, :3], hand[:3, :3], atol=2e-3)


def test_ik_position_falls_back_to_the_cone_nearest_first():
    """When the preferred approach is outside the limits, the answer lies on the nearest cone."""
    rng = np.random.default_rng(11)
    points = k.fk_tcp(random_configs(rng, 400))[:, :3, 3]
    q = k.ik_position(points, k.HOME_Q)
    found = ~np.isnan(q[:, 0])
    z = k.fk_tcp(q[found])[:, :3, 2]
    preferred = k.default_approach(points[found])
    cross = np.linalg.norm(np.cross(z, preferred), axis=-1)
    angle = np.degrees(np.arctan2(cross, np.sum(z * preferred, -1)))
    on_a_tier = np.min(np.abs(angle[:, None] - np.array([0.0, *k.APPROACH_CONE_DEG])), axis=1)
    assert on_a_tier.max() < 1e-6
    assert np.mean(angle < 1e-6) > 0.5  # the preferred direction itself works most of the time
    assert np.any(angle > 1.0)  # and the cones are used


def _general_single_point(position, q_ref):
    """ik_position's general (tiered, array) path for one point, without the compiled kernel."""
    _lead, pos, ref, _, _, m, offset = k._position_request(
        position, q_ref, None, None, M, k.TCP_OFFSET
    )
    return k._solve_points(pos, ref, None, None, m, offset)[0]


def _assert_same_answers(got: np.ndarray, expected: np.ndarray, turn_ties: bool = True) -> None:
    """Equal to 1e-12, NaN exactly where NaN (A4 and A6 of a wrist within 1e-3 rad of the
    singularity: their sum).

    ``turn_ties``: a joint at +-pi is -pi or pi on a last-bit difference (libm against numpy's
    SIMD arctan2): ``ik``'s wrapping, or a tie between q and q - 2 pi from a q_ref at 0 in the
    nearest selection; such joints (rare: under 1 %) are compared modulo 2 pi."""
    np.testing.assert_array_equal(np.isnan(got), np.isnan(expected))
    diff = np.abs(got - expected)
    # near the wrist singularity (A5 -> 0) A4 and A6 alone are ill-conditioned (a last-bit
    # change moves them by ~1e-16 / |sin A5|); only A4 + A6 is defined there: compared to 1e-12
    s5 = np.abs(np.sin(expected[..., 4]))
    with np.errstate(divide="ignore", invalid="ignore"):
        loose = 1e-15 / s5 > 1e-12
    if np.any(loose):
        both = got[..., 3] + got[..., 5] - expected[..., 3] - expected[..., 5]
        assert np.nanmax(np.where(loose, angle_diff(both, 0.0), 0.0)) <= 1e-12
        for j in (3, 5):
            diff[..., j] = np.where(loose, np.minimum(diff[..., j], 1e-12), diff[..., j])
    if turn_ties:
        tie = (np.abs(np.abs(got) - np.pi) < 1e-12) & (np.abs(np.abs(expected) - np.pi) < 1e-12)
        tie &= diff > 1e-12
        assert tie.mean() < 0.01
        diff = np.where(tie, angle_diff(got, expected), diff)
    assert np.nanmax(diff, initial=0.0) <= 1e-12


def test_ik_position_one_point_is_the_general_path():
    # the control loop's call: one point, the current joints as the reference, answered by the
    # compiled kernel.  It must give what the general tiered path gives for that point: bit for
    # bit where the default approach resolves it (both run the closed form on libm), to 1e-12
    # where the cones are needed (the general path's numpy arctan2/arccos on them may differ
    # from libm's in the last bit), NaN exactly where NaN.
    rng = np.random.default_rng(21)
    q = random_configs(rng, 1500)
    around = k.fk_tcp(q)[:, :3, 3] + rng.normal(0.0, 0.02, (1500, 3))
    points = np.concatenate([around, rng.uniform([-1.2, -1.2, -0.3], [1.2, 1.2, 1.6], (1500, 3))])
    refs = np.concatenate([q, random_configs(rng, 1000), np.tile(k.HOME_Q, (500, 1))])
    got = np.array([k.ik_position(p, r) for p, r in zip(points, refs, strict=True)])
    expected = np.array([_general_single_point(p, r) for p, r in zip(points, refs, strict=True)])
    _assert_same_answers(got, expected)
    first = np.array([k._resolved_by_approach(p, r) for p, r in zip(points, refs, strict=True)])
    assert 0.2 * len(points) < first.sum() < 0.9 * len(points)  # both kinds are covered
    np.testing.assert_array_equal(got[first], expected[first])  # bit for bit
    assert np.all(np.isfinite(got[first]))


def _cone_path_points(rng: np.random.Generator) -> list[tuple[np.ndarray, np.ndarray]]:
    """(point, q_ref) pairs the default approach does not resolve: the benchmark's sweeping hand
    (the loop's q_ref: the previous answer), points near the edge of the reach with random or
    home q_ref, random configurations' tcp moved a little, and points that need the cones in
    vain (NaN)."""
    pairs = []
    ref = k.HOME_Q
    for i in range(1, 1300):  # benchmarks/control_loop.py SweepingHand, and a wider circle
        a = i * 0.01
        if i < 700:
            p = np.array([0.6 + 0.15 * np.cos(a), 0.25 * np.sin(a), 0.7 + 0.1 * np.sin(2 * a)])
        else:
            p = np.array([0.45 + 0.35 * np.cos(a), 0.45 * np.sin(a), 0.5 + 0.3 * np.sin(2 * a)])
        pairs.append((p, ref))
        q = k.ik_position(p, ref)
        ref = ref if np.isnan(q[0]) else q
    shoulder = np.array([M.shoulder_offset, 0.0, M.base_height])
    reach = M.upper_arm + np.hypot(M.forearm, M.elbow_offset) + M.wrist_to_flange + k.TCP_OFFSET
    d = rng.normal(size=(4000, 3))
    edge = shoulder + d / np.linalg.norm(d, axis=1, keepdims=True) * rng.uniform(
        0.75 * reach, reach, (4000, 1)
    )
    refs = random_configs(rng, 4000)
    refs[::4] = k.HOME_Q
    pairs += list(zip(edge, refs, strict=True))
    q = random_configs(rng, 2000)
    pairs += list(zip(k.fk_tcp(q)[:, :3, 3] + rng.normal(0.0, 0.03, (2000, 3)), q, strict=True))
    return [(p, r) for p, r in pairs if not k._resolved_by_approach(p, r)]


def test_ik_position_one_point_cone_path_is_the_tiered_path():
    # Where the default approach does not resolve the point, the kernel goes on to the 18 cone
    # candidates, tier by tier; it must give the tiered path's answer (_solve_points), NaN
    # included, and the batched path's (many points at once).
    pairs = _cone_path_points(np.random.default_rng(22))
    points = np.array([p for p, _ in pairs])
    refs = np.array([r for _, r in pairs])
    got = np.array([k.ik_position(p, r) for p, r in pairs])
    expected = np.array([_general_single_point(p, r) for p, r in pairs])
    assert len(pairs) > 2500
    _assert_same_answers(got, expected)
    unreachable = np.isnan(got[:, 0])
    assert 0.05 < unreachable.mean() < 0.5  # both kinds are covered
    # the cones were used: the answers lie off the default approach
    z = k.fk_tcp(got[~unreachable])[:, :3, 2]
    off = np.einsum("ij,ij->i", z, k.default_approach(points[~unreachable])) < np.cos(0.1)
    assert off.mean() > 0.5
    _assert_same_answers(k.ik_position(points, refs), got)


def test_lazy_nearest_kernel_is_the_nearest_of_all_eight_solutions():
    # The one-pose kernels pick the nearest solution without solving every wrist
    # (_nearest_solution: a shoulder or an elbow whose arm joints leave the limits or already
    # cost too much is dropped).  Its answer must be, bit for bit, the one of solving all 8
    # rows and then choosing (_ik8, _nearest), below a given bound and with weights, on poses
    # the arm reaches, poses near the edge of the reach and poses it cannot reach.
    kk = k._kernels()
    c = k._kernel_constants(M, k.TCP_OFFSET)
    rng = np.random.default_rng(23)
    q = random_configs(rng, 3000)
    poses = k.fk(q)
    poses[1000:2000, :3, 3] *= rng.uniform(0.9, 1.4, (1000, 1))  # some beyond the reach
    refs = np.concatenate([q[:1000] + rng.normal(0.0, 0.3, (1000, 6)), random_configs(rng, 2000)])
    rows, frame = np.empty((8, 6)), np.empty(12)
    full, lazy, scratch = np.empty(6), np.empty(6), np.empty(6)
    bounded = found = 0
    for i, (pose, ref) in enumerate(zip(poses, refs, strict=True)):
        weights = np.ones(6) if i % 3 else rng.uniform(0.0, 2.0, 6)
        assert kk._read_frame(pose, frame)
        kk._ik8(frame, c, rows)
        full[:], lazy[:] = np.nan, np.nan
        cost = kk._nearest(rows, ref, weights, c, full, scratch)
        assert kk._nearest_solution(frame, c, ref, weights, math.inf, lazy) == cost
        np.testing.assert_array_equal(lazy, full)
        found += cost < math.inf
        if cost < math.inf:  # a bound above the cost changes nothing; at or below it, no answer
            limit = cost * rng.choice([0.5, 1.0, 1.5])
            lazy[:] = np.nan
            got = kk._nearest_solution(frame, c, ref, weights, limit, lazy)
            if cost < limit:
                assert got == cost
                np.testing.assert_array_equal(lazy, full)
            else:
                assert got == math.inf and np.all(np.isnan(lazy))
                bounded += 1
    assert 1500 < found < 2900 and bounded > 300  # every kind is covered


SWEEP = Path(__file__).with_name("data") / "ik_sweep.npz"


def test_single_pose_kernels_on_the_saved_sweep_points():
    # 20,000 saved one-point requests (tests/data/make_ik_sweep.py: the sweeping hand with q_ref
    # carried, edge, near-configuration and box points) and the answers of the Python float
    # path the kernels replaced (rev be5fdaa): the compiled one-point path gives the batched
    # numpy code's answers and the saved ones to 1e-12, NaN exactly where NaN; bit for bit
    # where the old path did not go through numpy (the default approach resolved the point).
    saved = np.load(SWEEP)
    points, refs, answers = saved["points"], saved["refs"], saved["answers"]
    assert points.shape == (20_000, 3) and str(saved["rev"]) == "be5fdaa"
    got = np.array([k.ik_position(p, r) for p, r in zip(points, refs, strict=True)])
    _assert_same_answers(got, k.ik_position(points, refs))
    _assert_same_answers(got, answers)
    same = np.all((got == answers) | np.isnan(answers), axis=1)
    first = np.array([k._resolved_by_approach(p, r) for p, r in zip(points, refs, strict=True)])
    assert np.all(same[first]) and first.mean() > 0.4
    assert 0.05 < np.isnan(answers[:, 0]).mean() < 0.3
    # ik and ik_nearest of the poses the answers reach, one at a time against the batch
    found = ~np.isnan(got[:, 0])
    poses = k.fk(got[found][:5000])
    _assert_same_answers(np.array([k.ik(p) for p in poses]), k.ik(poses))
    refs_found = refs[found][:5000]
    single = np.array([k.ik_nearest(p, r) for p, r in zip(poses, refs_found, strict=True)])
    _assert_same_answers(single, k.ik_nearest(poses, refs_found))


def _benchmark_points(n: int = 3000) -> tuple[np.ndarray, np.ndarray]:
    """The single-call points of benchmarks/kinematics.py: configurations uniform in the limits
    (its seed 0, its first draws), and their poses."""
    q = np.random.default_rng(0).uniform(k.JOINT_LIMITS[:, 0], k.JOINT_LIMITS[:, 1], (n, 6))
    return q, k.fk(q)


def test_single_pose_kernels_on_the_benchmark_points():
    q, poses = _benchmark_points()
    np.testing.assert_allclose(np.array([k.fk(x) for x in q]), poses, rtol=0, atol=1e-12)
    tcp = k.fk_tcp(q)
    np.testing.assert_allclose(np.array([k.fk_tcp(x) for x in q]), tcp, rtol=0, atol=1e-12)
    _assert_same_answers(np.array([k.ik(p) for p in poses]), k.ik(poses))
    nearest = np.array([k.ik_nearest(p, r) for p, r in zip(poses, q, strict=True)])
    _assert_same_answers(nearest, k.ik_nearest(poses, q))
    np.testing.assert_allclose(nearest, q, atol=1e-9)  # the configuration itself comes back
    points = tcp[:, :3, 3]
    single = np.array([k.ik_position(p, k.HOME_Q) for p in points])
    _assert_same_answers(single, k.ik_position(points, k.HOME_Q))
    # the benchmark's worst case: right below the base, every cone is tried
    worst = np.array([0.05, 0.0, -0.3])
    _assert_same_answers(k.ik_position(worst, k.HOME_Q), _general_single_point(worst, k.HOME_Q))
    # the explicit approach takes the same compiled path
    approach = np.array([0.0, -1.0, 0.0])
    single = np.array([k.ik_position(p, k.HOME_Q, approach=approach) for p in points[:500]])
    _assert_same_answers(single, k.ik_position(points[:500], k.HOME_Q, approach=approach))


def _sweep_poses() -> tuple[np.ndarray, np.ndarray]:
    """The poses the saved sweep's answers reach (tests/data/ik_sweep.npz) and their q_ref:
    many with the tool's z axis in the arm plane (A4 and A6 at +-pi), edge and box points."""
    saved = np.load(SWEEP)
    answers, refs = saved["answers"], saved["refs"]
    found = ~np.isnan(answers[:, 0])
    return k.fk(answers[found]), refs[found]


def test_batched_kernels_on_the_benchmark_and_sweep_poses():
    # Batched ik and ik_nearest run the compiled block kernel (its own SIMD atan2 and sin/cos):
    # the numpy closed form's answers to 1e-12, NaN exactly where NaN, on the benchmark's whole
    # batch and on every pose of the 20,000 saved sweep requests
    rng = np.random.default_rng(0)
    q = rng.uniform(k.JOINT_LIMITS[:, 0], k.JOINT_LIMITS[:, 1], (100_000, 6))
    for poses, refs in ((k.fk(q), q), _sweep_poses()):
        _assert_same_answers(k.ik(poses), k._ik_reference(poses))
        nearest = k.ik_nearest(poses, refs)
        _assert_same_answers(nearest, k._ik_nearest_reference(poses, refs))
        w = np.array([1.0, 2.0, 1.0, 0.1, 0.1, 0.3])
        weighted = k.ik_nearest(poses[:3000], refs[:3000], weights=w)
        _assert_same_answers(weighted, k._ik_nearest_reference(poses[:3000], refs[:3000], M, w))
    assert len(poses) > 15_000 and np.isnan(nearest[:, 0]).mean() < 0.01
    assert np.isnan(k._ik_reference(poses)[..., 0]).mean() > 0.03  # rows that do not exist


def test_batched_kernels_take_any_batch_and_validate_like_the_general_path():
    q = random_configs(np.random.default_rng(23), 75)
    poses = k.fk(q)
    expected = k._ik_reference(poses)
    # batches shorter than a block, ending inside one, empty, with leading dimensions
    for n in (1, 7, 32, 33, 75):
        _assert_same_answers(k.ik(poses[:n]), expected[:n])
        _assert_same_answers(k.ik_nearest(poses[:n], q[:n]), q[:n], turn_ties=False)
    assert k.ik(poses[:0]).shape == (0, 8, 6) and k.ik_nearest(poses[:0], q[:0]).shape == (0, 6)
    assert k.ik(poses[:60].reshape(3, 4, 5, 4, 4)).shape == (3, 4, 5, 8, 6)
    assert k.ik_nearest(poses[:60].reshape(3, 20, 4, 4), q[:20]).shape == (3, 20, 6)
    # read-only, strided, transposed, float32, nested lists: the same answers
    readonly = poses.copy()
    readonly.flags.writeable = False
    strided = np.repeat(poses, 2, axis=0)[::2]
    fortran = np.asfortranarray(poses)
    for arg in (readonly, strided, fortran, poses.tolist()):
        np.testing.assert_array_equal(k.ik(arg), k.ik(poses))
        np.testing.assert_array_equal(k.ik_nearest(arg, q), k.ik_nearest(poses, q))
    _assert_same_answers(k.ik(poses.astype(np.float32)), k.ik(poses.astype(np.float32) * 1.0))
    np.testing.assert_array_equal(
        k.ik_nearest(poses, np.broadcast_to(k.HOME_Q, (75, 6))), k.ik_nearest(poses, k.HOME_Q)
    )
    # a wrist within 1e-12 of the singularity in a batch: the scalar closed form (A4 = 0)
    singular = k.fk(np.array([0.3, -1.1, 0.7, 0.8, 0.0, -0.5]))
    batch = k.ik(np.stack([poses[0], singular, poses[1]]))
    np.testing.assert_array_equal(batch[1], k.ik(singular))
    # one bad pose anywhere in the batch: the general path's error, naming the pose
    for bad in (np.nan, 2.0):
        broken = poses.copy()
        broken[70, 0, 0] = bad
        with pytest.raises(ValueError, match="pose"):
            k.ik(broken)
        with pytest.raises(ValueError, match="pose"):
            k.ik_nearest(broken, q)
    broken = poses.copy()
    broken[40, 3, 0] = 1e-3
    with pytest.raises(ValueError, match="pose"):
        k.ik(broken)


def test_single_pose_calls_copy_strided_arrays_without_numbas_retry(monkeypatch):
    # A strided vector or pose (a column of a batch, fk_tcp(q)[:, :3, 3][i]) is common, and
    # the kernels' TypeError and _run's retry cost about 200 us a call (benchmarks/
    # kinematics.py saw it): the one-pose paths make it C-contiguous before the kernel.
    def no_retry(*args):
        raise AssertionError("a strided argument went through numba's TypeError")

    monkeypatch.setattr(k, "_run", no_retry)
    q = random_configs(np.random.default_rng(24), 4)
    points = k.fk_tcp(q)[:, :3, 3]  # rows of a strided view
    pose = np.asfortranarray(k.fk(q[0]))
    refs = np.repeat(q, 2, axis=1)[:, ::2]
    assert not (points[0].flags.c_contiguous or pose.flags.c_contiguous)
    plain_point, plain_pose, ref = points[0].copy(), pose.copy(order="C"), q[0]
    np.testing.assert_array_equal(
        k.ik_position(points[0], refs[0]), k.ik_position(plain_point, ref)
    )
    np.testing.assert_array_equal(k.ik(pose), k.ik(plain_pose))
    np.testing.assert_array_equal(k.ik_nearest(pose, refs[0]), k.ik_nearest(plain_pose, ref))
    np.testing.assert_array_equal(k.fk(refs[0]), k.fk(ref))


def test_arrays_from_another_process_take_the_compiled_one_pose_path(monkeypatch):
    # The loop process and the study workers get their arrays unpickled, and an unpickled
    # float64 array has a dtype object of its own (equal to numpy's, not the same object): it
    # must still take the compiled path, whose answers are the loop's, not the general one.
    import pickle

    def general(*args, **kwargs):
        raise AssertionError("an unpickled array took the general path")

    pairs = _cone_path_points(np.random.default_rng(25))[:50]
    want = [k.ik_position(p, r) for p, r in pairs]
    monkeypatch.setattr(k, "_position_request", general)
    monkeypatch.setattr(k, "_check_pose", general)
    for (p, r), expected in zip(pickle.loads(pickle.dumps(pairs)), want, strict=True):
        assert p.dtype is not np.dtype(np.float64)  # what this test is about
        np.testing.assert_array_equal(k.ik_position(p, r), expected)
    pose = pickle.loads(pickle.dumps(k.fk(k.HOME_Q)))
    np.testing.assert_array_equal(k.ik(pose), k.ik(k.fk(k.HOME_Q)))
    np.testing.assert_array_equal(
        k.ik_nearest(pose, k.HOME_Q), k.ik_nearest(k.fk(k.HOME_Q), k.HOME_Q)
    )


def test_single_pose_calls_take_any_array_and_validate_like_the_general_path():
    point, ref = np.array([0.6, 0.1, 0.8]), k.HOME_Q.copy()
    expected = k.ik_position(point, ref)
    assert np.all(np.isfinite(expected))
    readonly = point.copy()
    readonly.flags.writeable = False
    strided = np.repeat(point, 2)[::2]
    for args in [
        (point.astype(np.float32), ref),
        (point.tolist(), ref),
        (readonly, ref),
        (strided, ref),
        (point, np.repeat(ref, 2)[::2]),
        (point, ref.astype(">f8")),
    ]:
        got = k.ik_position(*args)
        if isinstance(args[0], np.ndarray) and args[0].dtype == np.float32:
            _assert_same_answers(got, k.ik_position(point.astype(np.float32).astype(float), ref))
        else:
            np.testing.assert_array_equal(got, expected)
    np.testing.assert_array_equal(k.ik_position(point, ref, tcp_offset=0.15), expected)
    np.testing.assert_array_equal(k.ik_position(point, ref, model=M), expected)
    assert np.isnan(k.ik_position(np.array([3.0, 0.0, 0.8]), ref)).all()  # out of reach
    # what the kernels refuse, the general path refuses, naming the argument
    with pytest.raises(ValueError, match="position"):
        k.ik_position(np.array([np.nan, 0.0, 0.8]), ref)
    with pytest.raises(ValueError, match="q_ref"):
        k.ik_position(point, np.array([0.0, np.inf, 0.0, 0.0, 0.0, 0.0]))
    with pytest.raises(ValueError, match="approach"):
        k.ik_position(point, ref, approach=np.zeros(3))
    with pytest.raises(ValueError, match="tcp_offset"):
        k.ik_position(point, ref, tcp_offset=math.nan)
    with pytest.raises(ValueError, match="model"):
        k.ik_position(point, ref, model="KR6")
    pose = k.fk(ref)
    for bad in (np.where(np.eye(4, dtype=bool), np.nan, pose), pose * 1.01):
        with pytest.raises(ValueError, match="pose"):
            k.ik(bad)
        with pytest.raises(ValueError, match="pose"):
            k.ik_nearest(bad, ref)
    with pytest.raises(ValueError, match="q_ref"):
        k.ik_nearest(pose, np.full(6, np.nan))
    with pytest.raises(ValueError, match="q"):
        k.fk(np.array([0.0, np.nan, 0.0, 0.0, 0.0, 0.0]))
    transposed = np.asfortranarray(pose)
    np.testing.assert_array_equal(k.ik(transposed), k.ik(pose))
    np.testing.assert_array_equal(k.ik_nearest(transposed, ref), k.ik_nearest(pose, ref))


def test_reachable_agrees_with_ik_position():
    rng = np.random.default_rng(12)
    points = rng.uniform([-1.2, -1.2, -0.6], [1.2, 1.2, 1.5], (4000, 3))
    reach = k.reachable(points)
    q = k.ik_position(points, k.HOME_Q)
    np.testing.assert_array_equal(reach, ~np.isnan(q[:, 0]))
    assert 0.2 < reach.mean() < 0.9
    approach = np.array([0.0, -1.0, 0.0])
    np.testing.assert_array_equal(
        k.reachable(points[:500], approach=approach),
        ~np.isnan(k.ik_position(points[:500], k.HOME_Q, approach=approach)[:, 0]),
    )
    assert k.reachable(points.reshape(40, 100, 3)).shape == (40, 100)
    assert k.reachable(points[0]).shape == ()


# --------------------------------------------------------------------------- workspace torus
def torus_margin(model: k.KinematicParams, tool: float) -> float:
    """How far a bent wrist reaches beyond the paper's (straight-wrist) torus radius."""
    r3 = model.wrist_to_flange + tool
    paper = np.hypot(model.forearm + r3, model.elbow_offset) + model.upper_arm
    exact = model.upper_arm + np.hypot(model.forearm, model.elbow_offset) + r3
    return exact - paper


def test_torus_radius_from_the_reference():
    # R = 0.9562 m, M = 0.025 m, centred at z = 0.400: points at R from the circle on the boundary
    big_r = np.hypot(0.420 + 0.080, 0.035) + 0.455
    assert big_r == pytest.approx(0.9562, abs=1e-4)
    for direction in ([1, 0, 0], [0, -1, 0], [0.6, 0.8, 0]):
        d = np.array(direction, float)
        inside = (0.025 + big_r - 1e-6) * d + [0, 0, 0.4]
        outside = (0.025 + big_r + 1e-6) * d + [0, 0, 0.4]
        assert k.reachable_torus(inside) and not k.reachable_torus(outside)
    assert k.reachable_torus([0.025, 0, 0.4 + big_r - 1e-6])
    assert not k.reachable_torus([0.025, 0, 0.4 + big_r + 1e-6])


@pytest.mark.parametrize("tool", [0.0, k.TCP_OFFSET])
def test_torus_contains_sampled_reach(tool):
    rng = np.random.default_rng(13)
    q = rng.uniform(-np.pi, np.pi, (200_000, 6))  # joint limits ignored, as in the paper
    points = k.fk_tcp(q, tcp_offset=tool)[:, :3, 3]
    margin = torus_margin(M, tool)
    assert 0 < margin < 1e-3  # a bent wrist reaches a hair beyond the paper's radius
    within = k.reachable_torus(points, tool_length=tool)
    assert within.mean() > 0.999
    # every sample is inside the torus widened by that hair
    r3 = M.wrist_to_flange + tool
    big_r = np.hypot(M.forearm + r3, M.elbow_offset) + M.upper_arm + margin
    radial = np.hypot(points[:, 0], points[:, 1]) - M.shoulder_offset
    assert np.all(radial**2 + (points[:, 2] - M.base_height) ** 2 <= big_r**2 + 1e-12)
    # the samples fill the torus out to its boundary
    dist = np.sqrt(radial**2 + (points[:, 2] - M.base_height) ** 2)
    assert dist.max() > big_r - 0.02


def test_bent_wrist_reaches_beyond_the_paper_torus():
    """The exact maximum reach (wrist bent to line the flange up with the shoulder) is
    0.95646 m for the flange, slightly beyond R = 0.9562 (the reference's remark)."""
    psi = np.arctan2(M.elbow_offset, M.forearm)
    q = np.array(
        [0.0, 0.0, psi, 0.0, -psi, 0.0]
    )  # forearm-to-wrist line horizontal, flange along it
    flange = k.fk(q)[:3, 3]
    reach = np.hypot(flange[0] - M.shoulder_offset, flange[2] - M.base_height)
    assert reach == pytest.approx(0.95646, abs=1e-5)
    assert not k.reachable_torus(flange)


def test_reachable_is_inside_the_torus():
    rng = np.random.default_rng(14)
    points = rng.uniform([-1.3, -1.3, -0.8], [1.3, 1.3, 1.6], (4000, 3))
    reach = k.reachable(points)
    wide = M.upper_arm + np.hypot(M.forearm, M.elbow_offset) + M.wrist_to_flange + k.TCP_OFFSET
    radial = np.hypot(points[:, 0], points[:, 1]) - M.shoulder_offset
    assert np.all(radial[reach] ** 2 + (points[reach, 2] - 0.4) ** 2 <= wide**2)
    torus = k.reachable_torus(points, tool_length=k.TCP_OFFSET)
    assert np.mean(torus[reach]) > 0.999
    assert reach.sum() < torus.sum()  # the joint limits make the true set smaller


# --------------------------------------------------------------------------- the paper's DH model
def test_dh_model_matches_fk():
    q = random_configs(np.random.default_rng(15), 2000)
    via_dh = k.DH_BASE @ k.dh_fk(k.urdf_to_dh(q)) @ k.DH_TOOL
    np.testing.assert_allclose(via_dh, k.fk(q), atol=1e-12)
    np.testing.assert_allclose(k.dh_to_urdf(k.urdf_to_dh(q)), q, atol=1e-15)


@pytest.mark.parametrize("name", sorted(k.MODELS))
def test_dh_model_matches_fk_for_every_variant(name):
    model = k.MODELS[name]
    q = random_configs(np.random.default_rng(16), 200, model)
    np.testing.assert_allclose(
        k.DH_BASE @ k.dh_fk(k.urdf_to_dh(q), model) @ k.DH_TOOL, k.fk(q, model), atol=1e-12
    )


def test_dh_table_is_the_papers_table_1():
    table = k.dh_table()
    np.testing.assert_allclose(np.degrees(table[:, 0]), [0, 90, 0, 90, -90, 90])
    np.testing.assert_allclose(table[:, 1], [0, 0.025, 0.455, 0.035, 0, 0])  # d
    np.testing.assert_allclose(table[:, 2], [0.400, 0, 0, 0.420, 0, 0.080])  # r


# --------------------------------------------------------------------------- property tests
finite_angle = st.floats(-np.pi, np.pi, allow_nan=False)
config = st.tuples(*[finite_angle] * 6)
#: A3 = psi stretches the elbow (forearm in line with the upper arm): the edge of the reach
ELBOW_STRAIGHT = float(np.arctan2(k.DEFAULT_MODEL.elbow_offset, k.DEFAULT_MODEL.forearm))
special = st.sampled_from([0.0, np.pi / 2, -np.pi / 2, np.pi, -np.pi, 1e-9, ELBOW_STRAIGHT])


def test_a_stretched_elbow_is_reachable_not_nan() -> None:
    rng = np.random.default_rng(5)
    q = rng.uniform(k.JOINT_LIMITS[:, 0], k.JOINT_LIMITS[:, 1], (2000, 6))
    q[:, 2] = ELBOW_STRAIGHT
    pose = k.fk(q)
    solutions = k.ik(pose)
    assert np.all(np.any(~np.isnan(solutions[..., 0]), axis=-1))
    back = k.fk(np.nan_to_num(solutions))
    valid = ~np.isnan(solutions[..., 0])
    assert np.max(np.abs(back - pose[:, None])[valid]) < 1e-9
    one = k.ik(pose[0])  # the single-pose float path too
    assert np.any(~np.isnan(one[:, 0]))


@settings(max_examples=300, deadline=None)
@given(config)
def test_property_ik_round_trip(q):
    q = np.array(q)
    pose = k.fk(q)
    solutions = k.ik(pose)
    assert roundtrip_error(solutions[None], pose[None]).max() < 1e-9
    if abs(np.sin(q[4])) > 1e-6:  # at the wrist singularity only A4 + A6 is determined
        assert np.nanmin(angle_diff(solutions, q).max(axis=-1)) < 1e-6


@settings(max_examples=150, deadline=None)
@given(st.tuples(*[st.one_of(special, finite_angle)] * 6))
def test_property_ik_round_trip_at_special_angles(q):
    q = np.array(q)
    pose = k.fk(q)
    solutions = k.ik(np.stack([pose, pose, pose, pose, pose, pose, pose]))
    assert roundtrip_error(solutions, np.stack([pose] * 7)).max() < 1e-9
    assert np.any(~np.isnan(solutions[0, :, 0]))


@settings(max_examples=200, deadline=None)
@given(st.tuples(*[st.floats(0.0, 1.0)] * 6))
def test_property_ik_nearest_recovers_configs_inside_limits(u):
    lim = M.limits
    q = lim[:, 0] + np.array(u) * (lim[:, 1] - lim[:, 0])
    pose = k.fk(q)
    nearest = k.ik_nearest(pose, q)
    np.testing.assert_allclose(k.fk(nearest), pose, atol=1e-9)
    assert inside_limits(nearest)
    if abs(np.sin(q[4])) > 1e-6:  # at the wrist singularity only A4 + A6 is determined
        np.testing.assert_allclose(nearest, q, atol=1e-7)


@settings(max_examples=200, deadline=None)
@given(st.tuples(st.floats(-1.3, 1.3), st.floats(-1.3, 1.3), st.floats(-0.8, 1.6)))
def test_property_ik_position_is_exact_where_it_answers(p):
    p = np.array(p)
    q = k.ik_position(p, k.HOME_Q)
    assert bool(k.reachable(p)) == bool(np.isfinite(q[0]))
    if np.isfinite(q[0]):
        assert inside_limits(q)
        np.testing.assert_allclose(k.fk_tcp(q)[:3, 3], p, atol=1e-9)


# --------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: k.fk(np.zeros(5)), "q"),
        (lambda: k.fk(np.zeros((3, 7))), "q"),
        (lambda: k.fk([0, 0, np.nan, 0, 0, 0]), "q"),
        (lambda: k.fk([0, 0, np.inf, 0, 0, 0]), "q"),
        (lambda: k.fk("abc"), "q"),
        (lambda: k.fk_tcp(np.zeros(6), tcp_offset=np.nan), "tcp_offset"),
        (lambda: k.ik(np.eye(3)), "pose"),
        (lambda: k.ik(np.full((4, 4), np.nan)), "pose"),
        (lambda: k.ik(np.full((10, 4, 4), np.inf)), "pose"),
        (lambda: k.ik(np.eye(4) * 2.0), "pose"),  # not a rotation
        (lambda: k.ik(np.stack([np.eye(4) * 2.0] * 10)), "pose"),
        (lambda: k.ik(np.diag([1.0, 1.0, -1.0, 1.0])), "pose"),  # a reflection
        (
            lambda: k.ik(np.array([[1.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]])),
            "pose",
        ),
        (lambda: k.ik(np.eye(4), model="kr6_r900_sixx"), "model"),
        (lambda: k.ik_nearest(np.eye(4), np.zeros(5)), "q_ref"),
        (lambda: k.ik_nearest(np.eye(4), [0, 0, 0, 0, 0, np.nan]), "q_ref"),
        (lambda: k.ik_nearest(np.eye(4), np.zeros(6), weights=-np.ones(6)), "weights"),
        (lambda: k.ik_nearest(np.stack([np.eye(4)] * 3), np.zeros((4, 6))), "q_ref"),
        (lambda: k.ik_position([0.5, 0.0], k.HOME_Q), "position"),
        (lambda: k.ik_position([0.5, 0.0, np.nan], k.HOME_Q), "position"),
        (lambda: k.ik_position([0.5, 0.0, 0.5], k.HOME_Q[:5]), "q_ref"),
        (lambda: k.ik_position([0.5, 0.0, 0.5], k.HOME_Q, approach=[0, 0, 0]), "approach"),
        (lambda: k.ik_position([0.5, 0.0, 0.5], k.HOME_Q, approach=[0, np.inf, 0]), "approach"),
        (
            lambda: k.ik_position([0.5, 0.0, 0.5], k.HOME_Q, orientation=np.ones((3, 3))),
            "orientation",
        ),
        (lambda: k.ik_position(np.zeros((3, 3)), np.zeros((2, 6))), "position"),
        (lambda: k.ik_position([0.5, 0, 0.5], k.HOME_Q, tcp_offset=np.inf), "tcp_offset"),
        (lambda: k.reachable([[0.5, 0.0]]), "position"),
        (lambda: k.reachable_torus([0.5, np.nan, 0.0]), "position"),
        (lambda: k.reachable_torus([0.5, 0.0, 0.0], tool_length="long"), "tool_length"),
        (lambda: k.dh_fk(np.zeros(4)), "theta"),
        (lambda: k.urdf_to_dh(np.zeros(2)), "q"),
        (lambda: k.default_approach([1.0, np.nan, 0.0]), "position"),
        (lambda: k.tool_pose_from_tcp([0.5, 0.0, 0.5], np.eye(2)), "rotation"),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(call, name):
    with pytest.raises(ValueError, match=name):
        call()


def test_inputs_are_not_modified():
    q = random_configs(np.random.default_rng(17), 30)
    poses = k.fk(q)
    poses_copy, q_copy = poses.copy(), q.copy()
    k.ik(poses)
    k.ik_nearest(poses, q)
    points = poses[:, :3, 3].copy()
    k.ik_position(points, q)
    np.testing.assert_array_equal(poses, poses_copy)
    np.testing.assert_array_equal(q, q_copy)
    np.testing.assert_array_equal(points, poses_copy[:, :3, 3])


def test_home_pose_is_inside_the_limits_and_reachable():
    assert inside_limits(k.HOME_Q)
    tcp = k.fk_tcp(k.HOME_Q)[:3, 3]
    assert k.reachable(tcp)
    assert math.isclose(k.fk(k.HOME_Q)[2, 2], -1.0, abs_tol=1e-12)  # gripper pointing down


def test_ik_hands_the_kernel_only_what_it_takes_and_answers_the_rest_as_before():
    # ik passes any array of a (4, 4) float64's strides straight to the kernel, which reads the
    # shape itself: rows of 4 floats that are not 4 rows are refused as before, not read past
    pose = k.fk(random_configs(np.random.default_rng(31), 1)[0])
    for rows in (2, 3, 5):
        short = np.ascontiguousarray(np.resize(pose, (rows, 4)))
        assert short.strides == pose.strides
        with pytest.raises(ValueError, match=r"shape \(\.\.\., 4, 4\)"):
            k.ik(short)
    integral = np.eye(4, dtype=np.int64)  # the same strides, another dtype: the general path
    integral[:3, 3] = [1, 0, 1]
    np.testing.assert_array_equal(k.ik(integral), k.ik(integral.astype(float)))
    read_only = pose.copy()
    read_only.flags.writeable = False
    np.testing.assert_array_equal(k.ik(read_only), k.ik(pose))


def test_a_batch_and_one_point_agree_at_the_stretched_arm() -> None:
    """The closed form takes an elbow cosine within 1e-12 of +-1 (the stretched arm); the
    batched pre-test took exactly +-1, so 309 of 4000 such points were unreachable in a batch
    and solved one at a time (and in_workspace disagreed on them)."""
    m = k.DEFAULT_MODEL
    stretch = m.upper_arm + np.hypot(m.forearm, m.elbow_offset)
    approach = np.array([np.cos(np.radians(30)), 0.0, -np.sin(np.radians(30))])
    rng = np.random.default_rng(0)
    alpha = rng.uniform(-1.2, 1.2, 1000)
    scale = 1 + rng.integers(-3000, 3000, alpha.size) * 1e-16  # within 3e-13 of the stretch
    wrist = np.stack(
        [
            m.shoulder_offset + stretch * scale * np.cos(alpha),
            0 * alpha,
            m.base_height + stretch * scale * np.sin(alpha),
        ],
        axis=1,
    )
    points = wrist + (m.wrist_to_flange + k.TCP_OFFSET) * approach
    points = points[points[:, 0] > 0.05]
    batch = k.ik_position(points, k.HOME_Q)
    one = np.array([k.ik_position(p.copy(), k.HOME_Q) for p in points])
    np.testing.assert_array_equal(np.isnan(batch[:, 0]), np.isnan(one[:, 0]))
    assert np.isfinite(batch[:, 0]).sum() > len(points) // 2
    many = world.in_workspace(points)
    np.testing.assert_array_equal(many, [bool(world.in_workspace(p)) for p in points])


def test_tcp_positions_leave_the_joints_not_computed_as_nan() -> None:
    """A recorded series' q is NaN where no IK ran (``demo --fast-demos``): those rows have no
    tcp, the others are ``fk_tcp``'s."""
    q = np.array([k.HOME_Q, np.full(6, np.nan), k.HOME_Q + 0.1])
    got = k.tcp_positions(q)
    np.testing.assert_array_equal(got[[0, 2]], k.fk_tcp(q[[0, 2]])[:, :3, 3])
    assert np.isnan(got[1]).all() and got.shape == (3, 3)
    assert np.isnan(k.tcp_positions(np.full((2, 4, 6), np.nan))).all()
    with pytest.raises(ValueError, match=r"q must be \(\.\.\., 6\)"):
        k.tcp_positions(np.zeros((3, 5)))
