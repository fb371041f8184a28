"""KUKA KR6 kinematics: parameters, forward kinematics, closed-form inverse kinematics, workspace.

Pure, batched numpy: every function takes leading ``...`` dimensions, so the same code serves the
real-time loop (a batch of one) and the experiments (thousands of throws).  No I/O, no threads.

Conventions
-----------
* Joint angles ``q`` are the URDF's (``urdf/kr6/kr6.urdf``), radians, A1..A6.
* Poses are (..., 4, 4) homogeneous transforms in ``base_link`` (z up).  :func:`fk` gives
  ``tool0`` (z axis out of the flange); the gripper's grasp centre, the URDF's ``tcp`` frame, lies
  :data:`TCP_OFFSET` metres further along tool0's z axis (:func:`fk_tcp`).
* The inverse kinematics is the closed form of an ortho-parallel arm with a spherical wrist:
  two shoulder solutions (A1 facing the wrist centre, or turned away and reaching over the top)
  x two elbow solutions x two wrist flips = 8 rows, NaN where a row does not exist.  Angles come
  back wrapped to [-pi, pi]; :func:`ik_nearest` adds the 2*pi shifts the joint ranges allow.
* Geometrically impossible requests give NaN; malformed arguments raise ``ValueError`` naming
  the argument.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "DEFAULT_MODEL",
    "HOME_Q",
    "JOINT_LIMITS",
    "MODELS",
    "TCP_OFFSET",
    "VELOCITY_LIMITS",
    "KinematicParams",
    "dh_fk",
    "dh_to_urdf",
    "fk",
    "fk_tcp",
    "ik",
    "ik_nearest",
    "ik_position",
    "reachable",
    "reachable_torus",
    "tool_pose_from_tcp",
    "urdf_to_dh",
]

_DEG = np.pi / 180.0


@dataclass(frozen=True)
class KinematicParams:
    """Link dimensions and limits of one KR6 variant (metres, radians, rad/s).

    The chain (every joint origin with rpy = 0): A1 at z = ``base_height`` about -z; A2 at
    x = ``shoulder_offset`` about y; A3 at x = ``upper_arm`` about y; A4 at z = ``elbow_offset``
    about -x; A5 at x = ``forearm`` about y; A6 at x = ``wrist_to_flange`` about -x; tool0 =
    flange rotated by pi/2 about y.
    """

    name: str
    base_height: float
    shoulder_offset: float
    upper_arm: float
    elbow_offset: float
    forearm: float
    wrist_to_flange: float
    joint_limits: tuple[tuple[float, float], ...]
    velocity_limits: tuple[float, ...]

    @property
    def limits(self) -> np.ndarray:
        """Joint position limits as a (6, 2) array of [lower, upper] radians."""
        return np.asarray(self.joint_limits, dtype=float)

    @property
    def velocities(self) -> np.ndarray:
        """Joint speed limits as a (6,) array, rad/s."""
        return np.asarray(self.velocity_limits, dtype=float)

    @property
    def reach(self) -> float:
        """Wrist-centre reach from the A1 axis (KUKA's quoted reach), metres."""
        return (
            self.shoulder_offset + self.upper_arm + float(np.hypot(self.forearm, self.elbow_offset))
        )


def _deg_limits(*pairs: tuple[float, float]) -> tuple[tuple[float, float], ...]:
    return tuple((lo * _DEG, hi * _DEG) for lo, hi in pairs)


_SIXX_LIMITS = _deg_limits(
    (-170, 170), (-190, 45), (-120, 156), (-185, 185), (-120, 120), (-350, 350)
)
_SIXX_SPEEDS = tuple(v * _DEG for v in (360, 300, 360, 381, 388, 615))

MODELS: dict[str, KinematicParams] = {
    "kr6_r900_sixx": KinematicParams(
        "kr6_r900_sixx", 0.400, 0.025, 0.455, 0.035, 0.420, 0.080, _SIXX_LIMITS, _SIXX_SPEEDS
    ),
    "kr6_r700_sixx": KinematicParams(
        "kr6_r700_sixx", 0.400, 0.025, 0.315, 0.035, 0.365, 0.080, _SIXX_LIMITS, _SIXX_SPEEDS
    ),
    # The older, larger KR 6/2 (the arm of the paper's era).  Speeds: KUKA's data sheet values.
    "kr6_2": KinematicParams(
        "kr6_2",
        0.675,
        0.260,
        0.680,
        0.035,
        0.670,
        0.115,
        _deg_limits((-185, 185), (-155, 35), (-130, 154), (-350, 350), (-130, 130), (-350, 350)),
        tuple(v * _DEG for v in (156, 156, 156, 335, 355, 647)),
    ),
}
DEFAULT_MODEL: KinematicParams = MODELS["kr6_r900_sixx"]

JOINT_LIMITS: np.ndarray = DEFAULT_MODEL.limits
"""(6, 2) joint position limits of the default model, radians."""
VELOCITY_LIMITS: np.ndarray = DEFAULT_MODEL.velocities
"""(6,) joint speed limits of the default model, rad/s."""

TCP_OFFSET: float = 0.15
"""Distance from tool0 (the flange) to the gripper's grasp centre along tool0's z, metres."""

HOME_Q: np.ndarray = np.array([0.0, -np.pi / 2, np.pi / 2, 0.0, np.pi / 2, 0.0])
"""A ready pose: upper arm up, forearm forward, gripper pointing down-forward."""

# tool0 relative to link_6: rotation by +pi/2 about y (tool z = link_6 x).
_R_LINK6_TOOL0 = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])


# --------------------------------------------------------------------------- validation helpers
def _as_array(value: object, name: str, last_shape: tuple[int, ...]) -> np.ndarray:
    """``value`` as a finite float array whose trailing dimensions are ``last_shape``."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be numeric, got {type(value).__name__}") from exc
    n = len(last_shape)
    if arr.ndim < n or arr.shape[arr.ndim - n :] != last_shape:
        want = "(..., " + ", ".join(map(str, last_shape)) + ")"
        raise ValueError(f"{name} must have shape {want}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or inf")
    return arr


def _rot_z(angle: np.ndarray) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    z, o = np.zeros_like(c), np.ones_like(c)
    return np.stack(
        [np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2
    )


def _rot_y(angle: np.ndarray) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    z, o = np.zeros_like(c), np.ones_like(c)
    return np.stack(
        [np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2
    )


def _rot_x(angle: np.ndarray) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    z, o = np.zeros_like(c), np.ones_like(c)
    return np.stack(
        [np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2
    )


def _pose(rotation: np.ndarray, position: np.ndarray) -> np.ndarray:
    out = np.zeros((*rotation.shape[:-2], 4, 4))
    out[..., :3, :3] = rotation
    out[..., :3, 3] = position
    out[..., 3, 3] = 1.0
    return out


# --------------------------------------------------------------------------- forward kinematics
def _arm(q: np.ndarray, m: KinematicParams) -> tuple[np.ndarray, np.ndarray]:
    """Wrist-centre position (..., 3) and rotation of link_3 (..., 3, 3) from A1..A3."""
    q1, q2, q3 = q[..., 0], q[..., 1], q[..., 2]
    s23 = q2 + q3
    radial = (
        m.shoulder_offset
        + m.upper_arm * np.cos(q2)
        + m.forearm * np.cos(s23)
        + m.elbow_offset * np.sin(s23)
    )
    height = (
        m.base_height
        - m.upper_arm * np.sin(q2)
        - m.forearm * np.sin(s23)
        + m.elbow_offset * np.cos(s23)
    )
    wrist = np.stack([radial * np.cos(q1), -radial * np.sin(q1), height], -1)
    return wrist, _rot_z(-q1) @ _rot_y(s23)


def fk(q: object, model: KinematicParams = DEFAULT_MODEL) -> np.ndarray:
    """tool0 pose (..., 4, 4) in base_link for joint angles ``q`` (..., 6), URDF convention."""
    q = _as_array(q, "q", (6,))
    wrist, r03 = _arm(q, model)
    r36 = _rot_x(-q[..., 3]) @ _rot_y(q[..., 4]) @ _rot_x(-q[..., 5])
    r06 = r03 @ r36
    flange = wrist + model.wrist_to_flange * r06[..., :, 0]
    return _pose(r06 @ _R_LINK6_TOOL0, flange)


def fk_tcp(
    q: object, model: KinematicParams = DEFAULT_MODEL, tcp_offset: float = TCP_OFFSET
) -> np.ndarray:
    """Grasp-centre (tcp) pose (..., 4, 4): tool0 moved ``tcp_offset`` along its z axis."""
    pose = fk(q, model)
    pose[..., :3, 3] += tcp_offset * pose[..., :3, 2]
    return pose


# --------------------------------------------------------------------------- inverse kinematics
def ik(pose: object, model: KinematicParams = DEFAULT_MODEL) -> np.ndarray:
    """Every closed-form solution (..., 8, 6) for tool0 poses (..., 4, 4); NaN rows where none.

    Rows: for shoulder in (front, back), elbow in (up, down), wrist in (no flip, flip).  Joint
    limits are not applied here (see :func:`ik_nearest`).
    """
    pose = _as_array(pose, "pose", (4, 4))
    m = model
    rot = pose[..., :3, :3]
    rot6 = rot @ _R_LINK6_TOOL0.T  # link_6 orientation; its x axis is the A6 axis
    wrist = pose[..., :3, 3] - m.wrist_to_flange * rot6[..., :, 0]
    wx, wy, wz = wrist[..., 0], wrist[..., 1], wrist[..., 2]

    # A1: face the wrist centre (radial > 0) or turn away and reach over (radial < 0).
    q1_front = -np.arctan2(wy, wx)
    q1 = np.stack([q1_front, q1_front + np.pi], -1)  # (..., 2)
    rho = np.hypot(wx, wy)[..., None] * np.array([1.0, -1.0])  # signed radial distance

    # A2, A3: planar two-link problem in the arm plane.  Forearm = (forearm, elbow_offset) link.
    k = float(np.hypot(m.forearm, m.elbow_offset))
    psi = float(np.arctan2(m.elbow_offset, m.forearm))
    px = rho - m.shoulder_offset  # (..., 2)
    py = (wz - m.base_height)[..., None] * np.ones(2)
    py = -py  # angles measured as (cos a, -sin a) in (radial, z): flip z
    d2 = px * px + py * py
    cos_g = (d2 - m.upper_arm**2 - k * k) / (2.0 * m.upper_arm * k)
    with np.errstate(invalid="ignore"):
        g = np.arccos(np.where(np.abs(cos_g) <= 1.0, cos_g, np.nan))  # (..., 2)
    gamma = np.stack([g, -g], -1)  # (..., 2 shoulder, 2 elbow)
    q3 = gamma + psi
    q2 = np.arctan2(py, px)[..., None] - np.arctan2(
        k * np.sin(gamma), m.upper_arm + k * np.cos(gamma)
    )
    q1_b = np.broadcast_to(q1[..., None], q2.shape)

    # Wrist: R36 = Rx(-q4) Ry(q5) Rx(-q6) = R03^T R06.
    r03 = _rot_z(-q1_b) @ _rot_y(q2 + q3)  # (..., 2, 2, 3, 3)
    r36 = np.swapaxes(r03, -1, -2) @ rot6[..., None, None, :, :]
    c5 = np.clip(r36[..., 0, 0], -1.0, 1.0)
    s5 = np.hypot(r36[..., 1, 0], r36[..., 2, 0])
    singular = s5 < 1e-12
    alpha = np.arctan2(r36[..., 1, 0], -r36[..., 2, 0])
    gam = np.arctan2(r36[..., 0, 1], r36[..., 0, 2])
    # At a wrist singularity only alpha + gamma (or alpha - gamma) is defined: put it all on A6.
    theta_plus = np.arctan2(r36[..., 2, 1], r36[..., 1, 1])
    theta_minus = np.arctan2(-r36[..., 2, 1], r36[..., 1, 1])
    alpha = np.where(singular, 0.0, alpha)
    gam = np.where(singular, np.where(c5 > 0, theta_plus, -theta_minus), gam)
    beta = np.arctan2(s5, c5)

    q4 = np.stack([-alpha, -(alpha + np.pi)], -1)
    q5 = np.stack([beta, -beta], -1)
    q6 = np.stack([-gam, -(gam + np.pi)], -1)
    shape = q4.shape
    sol = np.stack(
        [
            np.broadcast_to(q1_b[..., None], shape),
            np.broadcast_to(q2[..., None], shape),
            np.broadcast_to(q3[..., None], shape),
            q4,
            q5,
            q6,
        ],
        -1,
    )  # (..., 2, 2, 2, 6)
    sol = (sol + np.pi) % (2.0 * np.pi) - np.pi
    sol = np.where(np.isnan(sol).any(-1, keepdims=True), np.nan, sol)
    return sol.reshape(*pose.shape[:-2], 8, 6)


def _shift_into_limits(solutions: np.ndarray, q_ref: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """Per joint, the 2*pi shift of each solution inside the limits nearest ``q_ref``; NaN if none."""
    shifts = np.array([-2.0 * np.pi, 0.0, 2.0 * np.pi])
    cand = solutions[..., None] + shifts  # (..., 8, 6, 3)
    inside = (cand >= limits[:, 0, None] - 1e-12) & (cand <= limits[:, 1, None] + 1e-12)
    dist = np.where(inside, np.abs(cand - q_ref[..., None, :, None]), np.inf)
    best = np.argmin(dist, axis=-1)
    chosen = np.take_along_axis(cand, best[..., None], -1)[..., 0]
    ok = np.take_along_axis(inside, best[..., None], -1)[..., 0]
    return np.where(ok, chosen, np.nan)


def ik_nearest(
    pose: object,
    q_ref: object,
    model: KinematicParams = DEFAULT_MODEL,
    weights: object | None = None,
) -> np.ndarray:
    """The solution (..., 6) inside the joint limits closest to ``q_ref``; NaN where none.

    Distance is the weighted sum of squared joint differences (``weights`` (6,), default ones),
    after choosing, per joint, the 2*pi shift the limits allow that is nearest ``q_ref``.
    """
    solutions = ik(pose, model)
    q_ref = _as_array(q_ref, "q_ref", (6,))
    w = np.ones(6) if weights is None else _as_array(weights, "weights", (6,))
    return _select_nearest(solutions, q_ref, model, w)


def _select_nearest(
    solutions: np.ndarray, q_ref: np.ndarray, model: KinematicParams, w: np.ndarray
) -> np.ndarray:
    q_ref_b = np.broadcast_to(q_ref, (*solutions.shape[:-2], 6))
    shifted = _shift_into_limits(solutions, q_ref_b, model.limits)
    cost = np.sum(w * (shifted - q_ref_b[..., None, :]) ** 2, axis=-1)  # NaN where invalid
    cost = np.where(np.isnan(cost), np.inf, cost)
    best = np.argmin(cost, axis=-1)
    out = np.take_along_axis(shifted, best[..., None, None], -2)[..., 0, :]
    none = np.isinf(np.take_along_axis(cost, best[..., None], -1)[..., 0])
    return np.where(none[..., None], np.nan, out)


# --------------------------------------------------------------------------- position-only IK
def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _frame_from_approach(approach: np.ndarray) -> np.ndarray:
    """Rotation (..., 3, 3) whose z axis is ``approach`` and whose x axis is as close to world -z
    as possible (the gripper's opening stays horizontal); world x where approach is vertical."""
    z = _unit(approach)
    down = np.broadcast_to(np.array([0.0, 0.0, -1.0]), z.shape)
    x = down - np.sum(down * z, -1, keepdims=True) * z
    norm = np.linalg.norm(x, axis=-1, keepdims=True)
    alt = np.broadcast_to(np.array([1.0, 0.0, 0.0]), z.shape)
    x_alt = alt - np.sum(alt * z, -1, keepdims=True) * z
    x = np.where(norm > 1e-6, x, x_alt)
    x = _unit(x)
    y = np.cross(z, x)
    return np.stack([x, y, z], -1)


def _cone(approach: np.ndarray, angles_deg: tuple[float, ...], azimuths: int) -> np.ndarray:
    """Candidate approach directions (..., K, 3): ``approach`` first, then rings around it."""
    frame = _frame_from_approach(approach)
    dirs = [np.broadcast_to(np.array([0.0, 0.0, 1.0]), approach.shape)]
    for ang in angles_deg:
        a = ang * _DEG
        for j in range(azimuths):
            phi = 2.0 * np.pi * j / azimuths
            local = np.array([np.sin(a) * np.cos(phi), np.sin(a) * np.sin(phi), np.cos(a)])
            dirs.append(np.broadcast_to(local, approach.shape))
    local_dirs = np.stack(dirs, -2)  # (..., K, 3) in the approach frame
    return np.einsum("...ij,...kj->...ki", frame, local_dirs)


def tool_pose_from_tcp(
    position: np.ndarray, rotation: np.ndarray, tcp_offset: float = TCP_OFFSET
) -> np.ndarray:
    """tool0 pose (..., 4, 4) that puts the tcp at ``position`` with orientation ``rotation``."""
    return _pose(rotation, position - tcp_offset * rotation[..., :, 2])


#: default cone of approach candidates around the preferred direction, degrees
APPROACH_CONE_DEG: tuple[float, ...] = (20.0, 40.0, 60.0)
#: wrist-singularity margin: |A5| below this is avoided when an alternative exists
WRIST_MARGIN = 10.0 * _DEG


def default_approach(position: np.ndarray, model: KinematicParams = DEFAULT_MODEL) -> np.ndarray:
    """The default approach direction: radially outward from the A1 axis, tilted 30 degrees down.

    Used when neither the hand nor the caller gives an orientation: the gripper faces outward,
    toward balls arriving from outside the workspace, and the downward tilt keeps the wrist bent
    (away from the A5 = 0 singularity) for the common stretched-out reach.
    """
    p = np.asarray(position, dtype=float)
    radial = np.stack([p[..., 0], p[..., 1], np.zeros_like(p[..., 0])], -1)
    norm = np.linalg.norm(radial, axis=-1, keepdims=True)
    radial = np.where(norm > 1e-9, radial / np.maximum(norm, 1e-12), np.array([1.0, 0.0, 0.0]))
    tilt = 30.0 * _DEG
    return radial * np.cos(tilt) + np.array([0.0, 0.0, -np.sin(tilt)])


def ik_position(
    position: object,
    q_ref: object,
    approach: object | None = None,
    orientation: object | None = None,
    model: KinematicParams = DEFAULT_MODEL,
    tcp_offset: float = TCP_OFFSET,
) -> np.ndarray:
    """Joint angles (..., 6) placing the tcp at ``position`` (..., 3); NaN where unreachable.

    Orientation policy: if ``orientation`` (..., 3, 3) is given (the tracked hand's), it is tried
    first.  Otherwise the gripper's z axis should point along ``approach`` (..., 3) -- for
    catching, toward the incoming ball -- or :func:`default_approach` when ``approach`` is None.
    If that orientation is outside the joint limits or too close to the wrist singularity
    (|A5| < :data:`WRIST_MARGIN`), directions on cones of 20, 40 and 60 degrees around it are
    tried, nearest first, and among equally-near candidates the one closest to ``q_ref``.
    """
    position = _as_array(position, "position", (3,))
    q_ref = _as_array(q_ref, "q_ref", (6,))
    if approach is None:
        approach_arr = default_approach(position, model)
    else:
        approach_arr = np.broadcast_to(_as_array(approach, "approach", (3,)), position.shape)
        if np.any(np.linalg.norm(approach_arr, axis=-1) < 1e-9):
            raise ValueError("approach must be a non-zero direction")
    dirs = _cone(approach_arr, APPROACH_CONE_DEG, 6)  # (..., K, 3)
    rotations = _frame_from_approach(dirs)  # (..., K, 3, 3)
    if orientation is not None:
        orient = np.broadcast_to(
            _as_array(orientation, "orientation", (3, 3)), (*position.shape[:-1], 3, 3)
        )
        rotations = np.concatenate([orient[..., None, :, :], rotations], -3)
    poses = tool_pose_from_tcp(position[..., None, :], rotations, tcp_offset)
    q = _select_nearest(ik(poses, model), q_ref[..., None, :], model, np.ones(6))  # (..., K, 6)
    valid = ~np.isnan(q[..., 0])
    good = valid & (np.abs(np.sin(np.nan_to_num(q[..., 4]))) >= np.sin(WRIST_MARGIN))
    # first good candidate, else first valid one
    pick_good = np.argmax(good, axis=-1)
    pick_valid = np.argmax(valid, axis=-1)
    pick = np.where(np.any(good, -1), pick_good, pick_valid)
    out = np.take_along_axis(q, pick[..., None, None], -2)[..., 0, :]
    return np.where(np.any(valid, -1)[..., None], out, np.nan)


# --------------------------------------------------------------------------- workspace
def reachable_torus(
    position: object, model: KinematicParams = DEFAULT_MODEL, tool_length: float = 0.0
) -> np.ndarray:
    """The paper's torus test (z up): (sqrt(x^2 + y^2) - M)^2 + (z - h)^2 <= R^2.

    R = sqrt((r2 + r3)^2 + d3^2) + d2 and M = d1 with the paper's names (d1 shoulder offset,
    d2 upper arm, d3 elbow offset, r2 forearm, r3 wrist to flange), centred at shoulder height
    h.  ``tool_length = 0`` is the paper's formula for the flange; pass :data:`TCP_OFFSET` to
    extend r3 to the grasp centre.  Joint limits are ignored, as in the paper.
    """
    p = _as_array(position, "position", (3,))
    r3 = model.wrist_to_flange + tool_length
    big_r = np.hypot(model.forearm + r3, model.elbow_offset) + model.upper_arm
    radial = np.hypot(p[..., 0], p[..., 1])
    return (radial - model.shoulder_offset) ** 2 + (p[..., 2] - model.base_height) ** 2 <= big_r**2


def reachable(
    position: object,
    approach: object | None = None,
    model: KinematicParams = DEFAULT_MODEL,
    tcp_offset: float = TCP_OFFSET,
) -> np.ndarray:
    """True where the tcp can be put at ``position`` (..., 3) inside the joint limits.

    Uses the orientation policy of :func:`ik_position` (``approach`` as there).
    """
    q = ik_position(position, HOME_Q, approach=approach, model=model, tcp_offset=tcp_offset)
    return ~np.isnan(q[..., 0])


# --------------------------------------------------------------------------- the paper's DH model
#: The paper's Table 1 rows (alpha [rad], d, r) with its names for the R900 sixx dimensions.
def dh_table(model: KinematicParams = DEFAULT_MODEL) -> np.ndarray:
    """The paper's Table 1 as a (6, 3) array of (a_j [rad], d_j, r_j) for ``model``.

    Its convention (modified DH with y as the joint axis): T_j = Rx(a_j) Tx(d_j) Ry(q_j) Ty(r_j).
    """
    h = np.pi / 2
    return np.array(
        [
            [0.0, 0.0, model.base_height],
            [h, model.shoulder_offset, 0.0],
            [0.0, model.upper_arm, 0.0],
            [h, model.elbow_offset, model.forearm],
            [-h, 0.0, 0.0],
            [h, 0.0, model.wrist_to_flange],
        ]
    )


def dh_fk(theta: object, model: KinematicParams = DEFAULT_MODEL) -> np.ndarray:
    """Frame 6 (..., 4, 4) of the paper's DH model, in the paper's frame 0 (y up), as written."""
    theta = _as_array(theta, "theta", (6,))
    table = dh_table(model)
    out = np.broadcast_to(np.eye(4), (*theta.shape[:-1], 4, 4)).copy()
    for j in range(6):
        a, d, r = table[j]
        step = np.zeros((*theta.shape[:-1], 4, 4))
        rot = _rot_x(np.asarray(a)) @ _rot_y(theta[..., j])
        step[..., :3, :3] = rot
        step[..., :3, 3] = np.array([d, 0.0, 0.0]) + r * rot[..., :, 1]
        step[..., 3, 3] = 1.0
        out = out @ step
    return out


_DH_SIGN = np.array([-1.0, -1.0, -1.0, -1.0, 1.0, -1.0])
_DH_OFFSET = np.array([0.0, 0.0, np.pi / 2, np.pi, 0.0, 0.0])


def urdf_to_dh(q: object) -> np.ndarray:
    """The paper's DH angles for URDF joint angles: t1=-A1, t2=-A2, t3=pi/2-A3, t4=pi-A4, t5=A5, t6=-A6."""
    q = _as_array(q, "q", (6,))
    return _DH_OFFSET + _DH_SIGN * q


def dh_to_urdf(theta: object) -> np.ndarray:
    """Inverse of :func:`urdf_to_dh`."""
    theta = _as_array(theta, "theta", (6,))
    return _DH_SIGN * (theta - _DH_OFFSET)


#: base_link pose of the paper's frame 0 and tool0 pose in the paper's frame 6: fk = B @ dh_fk @ T
DH_BASE = np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])
DH_TOOL = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0], [0, -1.0, 0, 0], [0, 0, 0, 1.0]])
