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

Implementation: each closed form (:func:`_fk_core`, :func:`_ik_core`, the gripper frame of an
approach direction) is written once in numpy over component arrays for a batch (in cache-sized
chunks), the reference.  One pose (the control loop's and users' calls) goes to their compiled
twins in :mod:`vrcatch_web.kinematics_kernels` (numba, imported on the first such call): a few
microseconds per call, the same answers to 1e-12.  docs/kinematics.md has the derivation, the
orientation policy and the measured figures.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vrcatch_web.validation import finite_array as _as_array

__all__ = [
    "APPROACH_AZIMUTHS",
    "APPROACH_CONE_DEG",
    "DEFAULT_MODEL",
    "DH_BASE",
    "DH_TOOL",
    "HOME_Q",
    "JOINT_LIMITS",
    "MODELS",
    "ORIENTATION_TOLERANCE",
    "ROTATION_TOLERANCE",
    "TCP_OFFSET",
    "VELOCITY_LIMITS",
    "WRIST_MARGIN",
    "KinematicParams",
    "default_approach",
    "dh_fk",
    "dh_table",
    "dh_to_urdf",
    "fk",
    "fk_tcp",
    "ik",
    "ik_nearest",
    "ik_position",
    "reachable",
    "reachable_torus",
    "tcp_positions",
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


# --------------------------------------------------------------------------- validation helpers
def _check_model(model: object) -> KinematicParams:
    if not isinstance(model, KinematicParams):
        raise ValueError(
            f"model must be a KinematicParams (see MODELS), got {type(model).__name__}"
        )
    return model


def _check_offset(value: object, name: str) -> float:
    try:
        out = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a number, got {type(value).__name__}") from exc
    if not math.isfinite(out):
        raise ValueError(f"{name} must be finite, got {out}")
    return out


#: how far a rotation may be from orthonormal (entries of R^T R - I, det - 1) and still be accepted
ROTATION_TOLERANCE = 1e-6


#: how far a hand orientation given to :func:`ik_position` may be from a rotation (a tracker's
#: rounded direction cosines); it is made exactly orthonormal before use
ORIENTATION_TOLERANCE = 0.05


def _check_rotation(cols: Sequence, name: str, tolerance: float = ROTATION_TOLERANCE) -> None:
    """ValueError naming ``name`` unless the columns x, y, z (9 components) form a rotation."""
    x0, x1, x2, y0, y1, y2, z0, z1, z2 = cols[:9]
    dev = abs(x0 * x0 + x1 * x1 + x2 * x2 - 1.0)
    for err in (
        y0 * y0 + y1 * y1 + y2 * y2 - 1.0,
        z0 * z0 + z1 * z1 + z2 * z2 - 1.0,
        x0 * y0 + x1 * y1 + x2 * y2,
        x0 * z0 + x1 * z1 + x2 * z2,
        y0 * z0 + y1 * z1 + y2 * z2,
        # z must be x cross y (right-handed, det = +1)
        (x1 * y2 - x2 * y1) - z0,
        (x2 * y0 - x0 * y2) - z1,
        (x0 * y1 - x1 * y0) - z2,
    ):
        dev = np.maximum(dev, abs(err))
    if np.any(dev > tolerance):
        raise ValueError(
            f"{name}: the rotation part is not a rotation matrix (orthonormal, det +1) "
            f"to within {tolerance}"
        )


def _orthonormalized(rotation: np.ndarray) -> np.ndarray:
    """Nearly-rotations (n, 3, 3) made exact, keeping the z axis (the gripper's approach):
    z normalised, x made orthogonal to it, y = z cross x."""
    z = rotation[:, :, 2] / np.linalg.norm(rotation[:, :, 2], axis=-1, keepdims=True)
    x = rotation[:, :, 0] - np.sum(rotation[:, :, 0] * z, -1, keepdims=True) * z
    x /= np.linalg.norm(x, axis=-1, keepdims=True)
    return np.stack([x, np.cross(z, x), z], -1)


def _check_bottom_row(pose: np.ndarray, name: str) -> None:
    if np.any(np.abs(pose[..., 3, :] - (0.0, 0.0, 0.0, 1.0)) > 1e-9):
        raise ValueError(f"{name}: the last row of a homogeneous transform must be [0, 0, 0, 1]")


# --------------------------------------------------------------------------- closed forms
# The closed forms below are written once, over equal-shaped numpy arrays (a batch, processed
# in cache-sized chunks).  One pose goes to their compiled twins in
# vrcatch_web/kinematics_kernels.py (numba), which follow them operation for operation.
_PI = math.pi
#: rounding allowance on the elbow's cosine: |cos| up to 1 + this is the stretched arm
_ELBOW_SLACK = 1e-12
_TWO_PI = 2.0 * math.pi
_NAN = math.nan
#: poses per chunk on the batched path (keeps the temporaries in the L2 cache)
_CHUNK = 4096
#: up to this many poses the compiled per-pose kernels beat numpy's per-call overhead
_SCALAR_MAX = 6
#: a pose's 12 components, in the order the cores take them: tool x, y, z axes, then origin
_POSE_INDEX = (
    (0, 0), (1, 0), (2, 0), (0, 1), (1, 1), (2, 1), (0, 2), (1, 2), (2, 2), (0, 3), (1, 3), (2, 3)
)  # fmt: skip


def _opposite(a):
    """``a`` in [-pi, pi] turned by half a revolution, staying in [-pi, pi]."""
    return a - np.copysign(_PI, a)


# --------------------------------------------------------------------------- the compiled one-pose path
_F64 = np.dtype(np.float64)
_KERNELS = None
#: (id(model), tcp offset) -> (model, its packed constants for the kernels)
_KERNEL_CONSTANTS: dict[tuple[int, float], tuple[KinematicParams, np.ndarray]] = {}
#: the last (model, tcp offset, constants) asked for: a call's usual answer, no hashing
_LAST_CONSTANTS: list = [None, None, None]


def _kernels():  # type: ignore[no-untyped-def]
    """vrcatch_web.kinematics_kernels, imported (numba, the compiled kernels) on first use."""
    global _KERNELS
    if _KERNELS is None:
        from vrcatch_web import kinematics_kernels

        _KERNELS = kinematics_kernels
    return _KERNELS


def _plain(value: object, size: int) -> bool:
    """``value`` is a float64 array of shape (size,): the kernels take it (:func:`_c`).  By
    ``==``, not ``is``: an unpickled array (from another process) has its own float64 dtype
    object."""
    return type(value) is np.ndarray and value.shape == (size,) and value.dtype == _F64


def _c(value: np.ndarray) -> np.ndarray:
    """A float64 vector (n,) or pose (4, 4) as the kernels take it: C-contiguous (a strided
    one copied: numba's TypeError and :func:`_run`'s retry would cost a hundred times more;
    a read-only one, rare, is left to :func:`_run`)."""
    if value.strides == ((8,) if value.ndim == 1 else (32, 8)):
        return value
    return np.ascontiguousarray(value)


def _run(kernel, *args) -> bool:  # type: ignore[no-untyped-def]
    """``kernel(*args)`` with every read-only or strided array argument copied (the kernels take
    C-contiguous, writeable ones): the retry after numba's TypeError (slow: callers make
    strided ones contiguous first, :func:`_c`)."""
    return kernel(*(_contiguous(a) if type(a) is np.ndarray else a for a in args))


def _contiguous(a: np.ndarray) -> np.ndarray:
    """``a`` if it is C-contiguous and writeable (the kernels' outputs are), else a copy."""
    return a if a.flags.c_contiguous and a.flags.writeable else np.array(a, order="C")


def _kernel_constants(m: KinematicParams, tcp_offset: float = TCP_OFFSET) -> np.ndarray:
    """The constants of ``m`` and ``tcp_offset`` packed for the kernels (their ``C_*`` layout),
    computed with the same Python floats the numpy code uses."""
    last = _LAST_CONSTANTS
    if m is last[0] and tcp_offset == last[1]:
        return last[2]
    hit = _KERNEL_CONSTANTS.get((id(m), tcp_offset))
    if hit is not None and hit[0] is m:
        last[:] = m, tcp_offset, hit[1]
        return hit[1]
    m = _check_model(m)
    offset = _check_offset(tcp_offset, "tcp_offset")
    kk = _kernels()
    fore = math.hypot(m.forearm, m.elbow_offset)
    stretch = m.upper_arm + fore
    stretch += abs(m.wrist_to_flange + offset) + 1e-9  # as _within_reach
    lo_turns, hi_turns, _ = _turn_bounds(m)
    c = np.zeros(kk.C_SIZE)
    c[: kk.C_LO] = (
        m.base_height,
        m.shoulder_offset,
        m.upper_arm,
        fore,
        math.atan2(m.elbow_offset, m.forearm),
        m.wrist_to_flange,
        m.upper_arm * m.upper_arm + fore * fore,
        1.0 / (2.0 * m.upper_arm * fore),
        m.forearm,
        m.elbow_offset,
        stretch,
        offset,
        math.cos(_TILT),
        -math.sin(_TILT),
        math.sin(WRIST_MARGIN),
    )
    c[kk.C_LO : kk.C_HI] = lo_turns[:, 0]
    c[kk.C_HI : kk.C_CONES] = hi_turns[:, 0]
    c[kk.C_CONES :] = np.array(_cone_candidates()).ravel()
    if len(_KERNEL_CONSTANTS) > 64:
        _KERNEL_CONSTANTS.clear()
    _KERNEL_CONSTANTS[(id(m), tcp_offset)] = (m, c)
    return c


# --------------------------------------------------------------------------- forward kinematics
def _fk_core(q: Sequence, m: KinematicParams) -> tuple:
    """tool0's axes x, y, z and origin (12 components) for joint angles q1..q6."""
    q1, q2, q3, q4, q5, q6 = q
    c1, s1 = np.cos(q1), np.sin(q1)
    s23 = q2 + q3
    cs, ss = np.cos(s23), np.sin(s23)
    c4, s4 = np.cos(q4), np.sin(q4)
    c5, s5 = np.cos(q5), np.sin(q5)
    c6, s6 = np.cos(q6), np.sin(q6)
    # wrist centre in the arm plane, then turned by A1 (about -z)
    radial = m.shoulder_offset + m.upper_arm * np.cos(q2) + m.forearm * cs + m.elbow_offset * ss
    height = m.base_height - m.upper_arm * np.sin(q2) - m.forearm * ss + m.elbow_offset * cs
    # R03 = Rz(-q1) Ry(q2 + q3): rows (c1 cs, s1, c1 ss), (-s1 cs, c1, -s1 ss), (-ss, 0, cs)
    a00, a02, a10, a12 = c1 * cs, c1 * ss, -s1 * cs, -s1 * ss
    # R36 = Rx(-q4) Ry(q5) Rx(-q6), by columns
    c5s6, c5c6 = c5 * s6, c5 * c6
    b00, b10, b20 = c5, -s4 * s5, -c4 * s5
    b01, b11, b21 = -s5 * s6, c4 * c6 - s4 * c5s6, -s4 * c6 - c4 * c5s6
    b02, b12, b22 = s5 * c6, c4 * s6 + s4 * c5c6, c4 * c5c6 - s4 * s6
    # R06 = R03 R36; tool0 = R06 Ry(pi/2): tool x = -R06[:, 2], y = R06[:, 1], z = R06[:, 0]
    z0 = a00 * b00 + s1 * b10 + a02 * b20
    z1 = a10 * b00 + c1 * b10 + a12 * b20
    z2 = cs * b20 - ss * b00
    y0 = a00 * b01 + s1 * b11 + a02 * b21
    y1 = a10 * b01 + c1 * b11 + a12 * b21
    y2 = cs * b21 - ss * b01
    x0 = -(a00 * b02 + s1 * b12 + a02 * b22)
    x1 = -(a10 * b02 + c1 * b12 + a12 * b22)
    x2 = ss * b02 - cs * b22
    d6 = m.wrist_to_flange
    return (
        x0, x1, x2, y0, y1, y2, z0, z1, z2,
        radial * c1 + d6 * z0, -radial * s1 + d6 * z1, height + d6 * z2,
    )  # fmt: skip


def fk(q: object, model: KinematicParams = DEFAULT_MODEL) -> np.ndarray:
    """tool0 pose (..., 4, 4) in base_link for joint angles ``q`` (..., 6), URDF convention."""
    return _fk(q, model, 0.0)


def _fk(q: object, model: KinematicParams, tcp_offset: float) -> np.ndarray:
    """:func:`fk` with the origin moved ``tcp_offset`` along tool z (:func:`fk_tcp`)."""
    if _plain(q, 6) and type(model) is KinematicParams:
        pose = np.empty((4, 4))
        try:
            ok = _kernels().fk_one(_c(q), _kernel_constants(model), tcp_offset, pose)
        except TypeError:  # a read-only array: copied
            ok = _run(_kernels().fk_one, _c(q), _kernel_constants(model), tcp_offset, pose)
        if ok:
            return pose
    q = _as_array(q, "q", (6,))
    m = _check_model(model)
    if q.ndim == 1:
        pose = np.empty((4, 4))
        _kernels().fk_one(_contiguous(q), _kernel_constants(m), tcp_offset, pose)
        return pose
    flat = q.reshape(-1, 6)
    out = np.zeros((len(flat), 4, 4))
    out[:, 3, 3] = 1.0
    for lo in range(0, len(flat), _CHUNK):
        block = flat[lo : lo + _CHUNK]
        comps = _fk_core([block[:, j] for j in range(6)], m)
        target = out[lo : lo + _CHUNK]
        for (i, j), value in zip(_POSE_INDEX, comps, strict=True):
            target[:, i, j] = value
        if tcp_offset != 0.0:
            target[:, :3, 3] += tcp_offset * target[:, :3, 2]
    return out.reshape(*q.shape[:-1], 4, 4)


def fk_tcp(
    q: object, model: KinematicParams = DEFAULT_MODEL, tcp_offset: float = TCP_OFFSET
) -> np.ndarray:
    """Grasp-centre (tcp) pose (..., 4, 4): tool0 moved ``tcp_offset`` along its z axis."""
    return _fk(q, model, _check_offset(tcp_offset, "tcp_offset"))


def tcp_positions(q: object, model: KinematicParams = DEFAULT_MODEL) -> np.ndarray:
    """The tcp positions (..., 3) of joint vectors ``q`` (..., 6), NaN where a vector is not
    finite: a recorded series' joints that were not computed (``demo --fast-demos``)."""
    q = np.asarray(q, dtype=float)
    if q.ndim == 0 or q.shape[-1] != 6:
        raise ValueError(f"q must be (..., 6) joint angles, got shape {q.shape}")
    out = np.full((*q.shape[:-1], 3), np.nan)
    known = np.isfinite(q).all(axis=-1)
    if known.any():
        out[known] = fk_tcp(q[known], model)[..., :3, 3]
    return out


# --------------------------------------------------------------------------- inverse kinematics
def _arm_plane(c: Sequence, m: KinematicParams) -> tuple:
    """Wrist centre (x, y), its distance from the A1 axis and its depth below the shoulder, for
    a tool0 frame ``c`` (12 components): back from the flange along the A6 axis (tool z)."""
    d6 = m.wrist_to_flange
    wx, wy = c[9] - d6 * c[6], c[10] - d6 * c[7]
    below = m.base_height - (c[11] - d6 * c[8])
    return wx, wy, np.sqrt(wx * wx + wy * wy), below


def _elbow_cosine(radial, below, m: KinematicParams):
    """cos of the elbow angle g for the wrist centre at (radial, -below) from the shoulder;
    |cos g| > 1: out of reach."""
    upper, fore = m.upper_arm, math.hypot(m.forearm, m.elbow_offset)
    return (radial * radial + below * below - (upper * upper + fore * fore)) * (
        1.0 / (2.0 * upper * fore)
    )


def _ik_core(c: Sequence, m: KinematicParams) -> list[tuple]:
    """The 8 closed-form solutions (rows of q1..q6) for one tool0 frame, NaN rows where none.

    ``c``: the frame's 12 components (:data:`_POSE_INDEX` order).  Rows: shoulder (front, back)
    x elbow (+g, -g) x wrist (no flip, flip), angles in [-pi, pi].
    """
    x0, x1, x2, y0, y1, y2, z0, z1, z2 = c[:9]
    upper = m.upper_arm
    fore = math.hypot(m.forearm, m.elbow_offset)  # elbow-to-wrist link, bent by psi
    psi = math.atan2(m.elbow_offset, m.forearm)
    wx, wy, rho, below = _arm_plane(c, m)
    q1_front = -np.arctan2(wy, wx)
    c1, s1 = np.cos(q1_front), np.sin(q1_front)
    # rows 0 and 1 of Rz(q1) R6 for the front shoulder; R6 (link_6 axes) = columns (z, y, -x).
    # The back shoulder (q1 + pi) flips their signs.
    f00, f01, f02 = c1 * z0 - s1 * z1, c1 * y0 - s1 * y1, s1 * x1 - c1 * x0
    f10, f11, f12 = s1 * z0 + c1 * z1, s1 * y0 + c1 * y1, -(s1 * x0 + c1 * x1)
    nf00, nf10 = -f00, -f10
    f10_sq = f10 * f10
    rows = []
    for front in (True, False):
        if front:
            q1, radial = q1_front, rho - m.shoulder_offset
            m00, nm00, m01, m02, nm10, m11, m12 = f00, nf00, f01, f02, nf10, f11, f12
        else:  # turned away: A1 + pi, reaching over the top
            q1, radial = _opposite(q1_front), -rho - m.shoulder_offset
            m00, nm00, m01, m02, nm10, m11, m12 = nf00, f00, -f01, -f02, f10, -f11, -f12
        # A2, A3: the planar two-link problem in the arm plane
        cos_g = _elbow_cosine(radial, below, m)
        # NaN: out of reach for this shoulder.  A fully stretched elbow rounds to a hair beyond
        # +-1: within _ELBOW_SLACK it is the stretched arm, clamped, not out of reach.
        inside = abs(cos_g) <= 1.0 + _ELBOW_SLACK
        cos_g = np.where(cos_g > 1.0, 1.0, np.where(cos_g < -1.0, -1.0, cos_g))
        cos_g = np.where(inside, cos_g, _NAN)
        g = np.arccos(cos_g)
        q1 = q1 + 0.0 * g  # the whole row is NaN when the arm cannot reach
        phi = np.arctan2(below, radial)
        delta = np.arctan2(fore * np.sin(g), upper + fore * cos_g)  # in [0, pi]
        for elbow_up in (True, False):
            if elbow_up:
                q2, q3 = phi - delta, g + psi
                q2_wrapped = q2 + _TWO_PI * (q2 < -_PI)
            else:
                q2, q3 = phi + delta, psi - g
                q2_wrapped = q2 - _TWO_PI * (q2 > _PI)
            s23 = q2 + q3
            cs, ss = np.cos(s23), np.sin(s23)
            # the wrist's rotation R36 = Ry(-s23) Rz(q1) R6 = Rx(-q4) Ry(q5) Rx(-q6).  Column 0
            # gives A4 and A5; A6 comes from row 1 of Rx(q4) R36 = Ry(q5) Rx(-q6), which is
            # (0, cos q6, sin q6): exact even where A4 is ill-defined near A5 = 0.
            r00 = cs * m00 - ss * z2
            nr20 = ss * nm00 - cs * z2  # -r20; r10 = -nm10
            r21 = ss * m01 + cs * y2
            r22 = ss * m02 - cs * x2
            s5 = np.sqrt(f10_sq + nr20 * nr20)
            q4 = np.arctan2(nm10, nr20)
            q5 = np.arctan2(s5, r00)
            # (cos q4, sin q4) = (-r20, -r10) / s5; the common factor drops out of atan2
            q6 = np.arctan2(nr20 * m12 - nm10 * r22, nr20 * m11 - nm10 * r21)
            singular = s5 < 1e-12
            if np.any(singular):  # only A4 + A6 (or A4 - A6) is defined: put it all on A6
                q4 = np.where(singular, 0.0, q4)
                q6 = np.where(singular, np.arctan2(m12, m11), q6)
            # q3 = g + psi may pass pi, psi - g may pass -pi (for a negative psi)
            q3 = q3 - _TWO_PI * (q3 > _PI) if elbow_up else q3 + _TWO_PI * (q3 < -_PI)
            rows.append((q1, q2_wrapped, q3, q4, q5, q6))
            rows.append((q1, q2_wrapped, q3, _opposite(q4), -q5, _opposite(q6)))
    return rows


def _ik_rows(comps: Sequence[np.ndarray], m: KinematicParams) -> np.ndarray:
    """Every solution (8, 6, n) of n poses given as 12 component arrays (n,)."""
    n = len(comps[0])
    if n <= _SCALAR_MAX:  # compiled, per pose: cheaper than numpy's per-call overhead
        return _kernels().ik_frames(np.array(comps).T.copy(), _kernel_constants(m))
    if n <= _CHUNK:
        return np.array(_ik_core(comps, m))
    out = np.empty((8, 6, n))
    for lo in range(0, n, _CHUNK):
        out[:, :, lo : lo + _CHUNK] = _ik_core([c[lo : lo + _CHUNK] for c in comps], m)
    return out


def _pose_components(pose: np.ndarray) -> list[np.ndarray]:
    """The 12 component arrays (n,) of flat poses (n, 4, 4)."""
    return [pose[:, i, j] for i, j in _POSE_INDEX]


def _check_pose(pose: object, name: str) -> np.ndarray:
    """``pose`` as a float array (..., 4, 4) of rigid transforms; ValueError naming ``name``."""
    arr = _as_array(pose, name, (4, 4))
    flat = arr.reshape(-1, 4, 4)
    _check_bottom_row(flat, name)
    for lo in range(0, len(flat), _CHUNK):
        _check_rotation(_pose_components(flat[lo : lo + _CHUNK]), name)
    return arr


def _plain_pose(value: object) -> bool:
    """``value`` is a float64 array (4, 4): the kernels take it (:func:`_c`)."""
    return type(value) is np.ndarray and value.shape == (4, 4) and value.dtype == _F64


def _pose_batch(value: object) -> bool:
    """``value`` is a float64 array (..., 4, 4) of more than one dimension before the pose:
    the batched kernels take it as (n, 4, 4) (and validate it)."""
    return (
        type(value) is np.ndarray
        and value.ndim > 2
        and value.shape[-2:] == (4, 4)
        and value.dtype == _F64
    )


def _flat_poses(pose: np.ndarray) -> np.ndarray:
    """Poses (..., 4, 4) as the batched kernels take them: (n, 4, 4), C-contiguous, writeable."""
    return _contiguous(pose.reshape(-1, 4, 4))


def _refused(pose: np.ndarray) -> None:
    """After a batched kernel refused ``pose``: the general check, which names it."""
    _check_pose(pose, "pose")
    raise AssertionError("a compiled kernel refused poses the general check accepts")


def ik(pose: object, model: KinematicParams = DEFAULT_MODEL) -> np.ndarray:
    """Every closed-form solution (..., 8, 6) for tool0 poses (..., 4, 4); NaN rows where none.

    Rows: for shoulder in (front, back), elbow in (up, down), wrist in (no flip, flip); angles
    in [-pi, pi].  Joint limits are not applied here (see :func:`ik_nearest`).  The rotation
    part must be a rotation matrix to within :data:`ROTATION_TOLERANCE`.
    """
    if type(pose) is np.ndarray and type(model) is KinematicParams:
        # rows of 4 float64s one after the other: straight to the kernel, whose dispatch and
        # checks do the rest (most of this call is its fixed overhead; it returns False for
        # anything but a valid (4, 4) pose); a strided float64 pose copied first (numba's
        # TypeError costs a hundred times more), any other array to the general path
        kernel_pose = pose if pose.strides == (32, 8) else _c(pose) if _plain_pose(pose) else None
        if kernel_pose is not None:
            rows = np.empty((8, 6))
            try:
                if _kernels().ik_one(kernel_pose, _kernel_constants(model), rows):
                    return rows
            except TypeError:  # another dtype of those strides, or read-only: below
                pass
    m = _check_model(model)
    arr = pose if _pose_batch(pose) else _check_pose(pose, "pose")
    if arr.ndim == 2:  # not a plain array, or refused by the kernel: the general path validated
        rows = np.empty((8, 6))
        _kernels().ik_one(_contiguous(arr), _kernel_constants(m), rows)
        return rows
    # batched: the compiled kernel (vectorised; the same answers as _ik_reference to 1e-12)
    out = np.empty((*arr.shape[:-2], 8, 6))
    if not _kernels().ik_batch(_flat_poses(arr), _kernel_constants(m), out.reshape(-1, 8, 6)):
        _refused(arr)
    return out


def _ik_reference(pose: np.ndarray, m: KinematicParams = DEFAULT_MODEL) -> np.ndarray:
    """:func:`ik` of valid poses (..., 4, 4) by the numpy closed form (:func:`_ik_core`): the
    reference the compiled batched kernel is held to (tests, benchmarks)."""
    flat = pose.reshape(-1, 4, 4)
    out = np.empty((len(flat), 8, 6))
    for lo in range(0, len(flat), _CHUNK):
        block = np.array(_ik_core(_pose_components(flat[lo : lo + _CHUNK]), m))
        out[lo : lo + _CHUNK] = block.transpose(2, 0, 1)
    return out.reshape(*pose.shape[:-2], 8, 6)


#: joint-limit slack: a solution this far outside a limit (rounding) still counts as inside
_LIMIT_SLACK = 1e-12


@functools.lru_cache(maxsize=16)
def _turn_bounds(m: KinematicParams) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """The joint limits in turns, widened by the slack, shaped (6, 1); and the joints whose
    range is shorter than a turn (the only ones that can rule a solution out)."""
    limits = m.limits / _TWO_PI
    slack = _LIMIT_SLACK / _TWO_PI
    partial = [j for j in range(6) if limits[j, 1] - limits[j, 0] < 1.0]
    return (limits[:, :1] - slack), (limits[:, 1:] + slack), partial


#: solutions per block of the joint-limit selection (keeps its temporaries in the L2 cache)
_SELECT_CHUNK = 1024


def _nearest_in_limits(
    rows: np.ndarray, q_ref: np.ndarray, m: KinematicParams, weights: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The solution inside the joint limits nearest ``q_ref``, per point.

    ``rows`` (8, 6, n) solutions in [-pi, pi], ``q_ref`` (6, n).  Per joint, the whole turns k
    with lo <= q + 2 pi k <= hi form an interval; the one nearest ``q_ref`` is the unconstrained
    nearest clipped into it.  Returns the best solution (n, 6), NaN where none, and its
    (weighted) squared distance (n,), inf where none.
    """
    n = rows.shape[-1]
    if n > _SELECT_CHUNK:
        q = np.empty((n, 6))
        cost = np.empty(n)
        for lo in range(0, n, _SELECT_CHUNK):
            part = slice(lo, lo + _SELECT_CHUNK)
            q[part], cost[part] = _nearest_in_limits(rows[..., part], q_ref[:, part], m, weights)
        return q, cost
    lo_turns, hi_turns, _ = _turn_bounds(m)
    turns_q = rows * (1.0 / _TWO_PI)
    lo = np.ceil(lo_turns - turns_q)
    hi = np.floor(hi_turns - turns_q)
    turns = np.rint(q_ref * (1.0 / _TWO_PI) - turns_q)
    np.maximum(turns, lo, out=turns)
    np.minimum(turns, hi, out=turns)
    outside = (lo > hi).any(axis=1)  # (8, n): no whole turn puts some joint inside its limits
    shifted = turns
    shifted *= _TWO_PI
    shifted += rows
    diff = shifted - q_ref
    diff *= diff
    if weights is not None:
        diff *= weights[:, None]
    cost = diff.sum(axis=1)  # (8, n)
    cost[outside | np.isnan(cost)] = np.inf
    best = np.argmin(cost, axis=0)
    cols = np.arange(n)
    best_cost = cost[best, cols]
    q = shifted[best, :, cols]
    q[best_cost == np.inf] = np.nan
    return q, best_cost


def _any_in_limits(rows: np.ndarray, m: KinematicParams) -> np.ndarray:
    """(n,) True where some solution of ``rows`` (8, 6, n) fits the joint limits (2 pi shifts
    allowed)."""
    lo_turns, hi_turns, partial = _turn_bounds(m)
    turns_q = rows[:, partial] * (1.0 / _TWO_PI)
    fits = np.ceil(lo_turns[partial] - turns_q) <= np.floor(hi_turns[partial] - turns_q)
    return fits.all(axis=1).any(axis=0)


_ONES6 = np.ones(6)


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
    if (
        weights is None
        and _plain_pose(pose)
        and _plain(q_ref, 6)
        and type(model) is KinematicParams
    ):
        q = np.empty(6)
        c = _kernel_constants(model)
        try:
            ok = _kernels().ik_nearest_one(_c(pose), _c(q_ref), _ONES6, c, q)
        except TypeError:  # a read-only array: copied
            ok = _run(_kernels().ik_nearest_one, _c(pose), _c(q_ref), _ONES6, c, q)
        if ok:
            return q
    m = _check_model(model)
    q_ref = _as_array(q_ref, "q_ref", (6,))
    w = _ONES6
    if weights is not None:
        w = _as_array(weights, "weights", (6,))
        if w.ndim != 1 or np.any(w < 0):
            raise ValueError("weights must be 6 non-negative numbers")
    arr = pose if _pose_batch(pose) else _check_pose(pose, "pose")
    lead = _broadcast_lead(("pose", arr.shape[:-2]), ("q_ref", q_ref.shape[:-1]))
    if arr.shape[:-2] != lead:
        arr = np.broadcast_to(arr, (*lead, 4, 4))
    ref = q_ref if q_ref.shape[:-1] == lead else np.broadcast_to(q_ref, (*lead, 6))
    # the compiled kernel (the same answers as _ik_nearest_reference to 1e-12)
    out = np.empty((*lead, 6))
    c = _kernel_constants(m)
    refs = _contiguous(ref.reshape(-1, 6))
    if not _kernels().ik_nearest_batch(
        _flat_poses(arr), refs, _contiguous(w), c, out.reshape(-1, 6)
    ):
        _refused(arr)
    return out


def _ik_nearest_reference(
    pose: np.ndarray, q_ref: np.ndarray, m: KinematicParams = DEFAULT_MODEL, weights=None
) -> np.ndarray:
    """:func:`ik_nearest` of valid poses (n, 4, 4) and references (n, 6) by the numpy code
    (:func:`_ik_reference`, :func:`_nearest_in_limits`): the reference the compiled batched
    kernel is held to (tests, benchmarks)."""
    rows = _ik_reference(pose, m).transpose(1, 2, 0)
    return _nearest_in_limits(rows, q_ref.T, m, weights)[0]


def _broadcast_lead(*named: tuple[str, tuple[int, ...]]) -> tuple[int, ...]:
    """The broadcast of the leading shapes; ValueError naming the arguments if they clash."""
    try:
        return np.broadcast_shapes(*(shape for _, shape in named))
    except ValueError:
        listing = ", ".join(f"{name} {shape}" for name, shape in named)
        raise ValueError(f"leading dimensions do not broadcast: {listing}") from None


# --------------------------------------------------------------------------- position-only IK
#: default cone of approach candidates around the preferred direction, degrees
APPROACH_CONE_DEG: tuple[float, ...] = (20.0, 40.0, 60.0)
#: candidate directions per cone
APPROACH_AZIMUTHS = 6
#: wrist-singularity margin: |A5| below this is avoided when an alternative exists
WRIST_MARGIN = 10.0 * _DEG
#: points per chunk of the position-only solver
_POINT_CHUNK = 2048


def _approach_frame(d0, d1, d2) -> list:
    """Axes x, y, z (9 components) of the gripper frame whose z axis is the direction d.

    x is as close to world -z as possible (the gripper's opening stays horizontal), world x
    where d is vertical; y = z cross x.
    """
    inv = 1.0 / np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    z0, z1, z2 = d0 * inv, d1 * inv, d2 * inv
    # world -z with its z component removed: (z2 z0, z2 z1, z2^2 - 1), of length sqrt(1 - z2^2)
    x0, x1, x2 = z2 * z0, z2 * z1, z2 * z2 - 1.0
    vertical = x0 * x0 + x1 * x1 + x2 * x2 <= 1e-12
    if np.any(vertical):  # world x with its z component removed
        x0 = np.where(vertical, 1.0 - z0 * z0, x0)
        x1 = np.where(vertical, -z0 * z1, x1)
        x2 = np.where(vertical, -z0 * z2, x2)
    inv = 1.0 / np.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
    x0, x1, x2 = x0 * inv, x1 * inv, x2 * inv
    return [
        x0, x1, x2,
        z1 * x2 - z2 * x1, z2 * x0 - z0 * x2, z0 * x1 - z1 * x0,
        z0, z1, z2,
    ]  # fmt: skip


_TILT = 30.0 * _DEG


def _default_direction(x, y) -> tuple:
    """:func:`default_approach` for the horizontal position components x, y."""
    norm = np.sqrt(x * x + y * y)
    on_axis = norm <= 1e-9
    safe = np.where(on_axis, 1.0, norm)
    horizontal = math.cos(_TILT)
    return (
        np.where(on_axis, horizontal, x * (horizontal / safe)),
        np.where(on_axis, 0.0, y * (horizontal / safe)),
        -math.sin(_TILT) + 0.0 * x,
    )


def default_approach(position: object, model: KinematicParams = DEFAULT_MODEL) -> np.ndarray:
    """The default approach direction: radially outward from the A1 axis, tilted 30 degrees down.

    Used when neither the hand nor the caller gives an orientation: the gripper faces outward,
    toward balls arriving from outside the workspace, and the downward tilt keeps the wrist bent
    (away from the A5 = 0 singularity) for the common stretched-out reach.  On the A1 axis
    itself the radial direction is taken as +x.
    """
    p = _as_array(position, "position", (3,))
    return np.stack(_default_direction(p[..., 0], p[..., 1]), -1)


def tool_pose_from_tcp(
    position: object, rotation: object, tcp_offset: float = TCP_OFFSET
) -> np.ndarray:
    """tool0 pose (..., 4, 4) that puts the tcp at ``position`` with orientation ``rotation``."""
    position = _as_array(position, "position", (3,))
    rotation = _as_array(rotation, "rotation", (3, 3))
    offset = _check_offset(tcp_offset, "tcp_offset")
    return _pose(rotation, position - offset * rotation[..., :, 2])


@functools.lru_cache(maxsize=1)
def _cone_offsets() -> list[list[tuple[float, float, float] | None]]:
    """Per cone of :data:`APPROACH_CONE_DEG`, its directions in the approach frame."""
    tiers = []
    for angle in APPROACH_CONE_DEG:
        a = angle * _DEG
        tiers.append(
            [
                (
                    math.sin(a) * math.cos(_TWO_PI * j / APPROACH_AZIMUTHS),
                    math.sin(a) * math.sin(_TWO_PI * j / APPROACH_AZIMUTHS),
                    math.cos(a),
                )
                for j in range(APPROACH_AZIMUTHS)
            ]
        )
    return tiers


@functools.lru_cache(maxsize=1)
def _cone_candidates() -> tuple[tuple[float, float, float], ...]:
    """The directions of :func:`_cone_offsets`, every cone in order, as one tuple."""
    return tuple(offset for tier in _cone_offsets() for offset in tier)


def _tier_solutions(
    offsets: Sequence,
    frame: list,
    hand: list | None,
    point: list,
    m: KinematicParams,
    tcp_offset: float,
) -> tuple[np.ndarray, np.ndarray | None]:
    """IK solutions of k candidates at n points (candidate-major, k * n in all).

    ``frame`` (9), ``hand`` (9, the hand's frame, for the offset None) and ``point`` (3):
    component arrays (n,) of the approach frame and the tcp.  Returns the solutions (8, 6, s)
    and the indices (s,) of the candidates they belong to (None: all of them, in order);
    candidates whose wrist centre neither shoulder can reach are left out.
    """
    k = len(offsets)
    # all candidates at once: the hand's frame (first, if present), then the directions
    parts = []
    if offsets[0] is None:
        parts.append(list(hand))
        offsets = offsets[1:]
    if offsets:
        abc = np.asarray(offsets)[:, :, None]  # (k, 3, 1)
        direction = [
            (abc[:, 0] * frame[i] + abc[:, 1] * frame[3 + i] + abc[:, 2] * frame[6 + i]).ravel()
            for i in range(3)
        ]
        parts.append(_approach_frame(*direction))
    axes = parts[0] if len(parts) == 1 else [np.concatenate(c) for c in zip(*parts, strict=True)]
    comps = [*axes, *(np.tile(point[i], k) - tcp_offset * axes[6 + i] for i in range(3))]
    if len(comps[0]) <= _SCALAR_MAX:  # a few: every candidate through the compiled closed form
        return _ik_rows(comps, m), None
    # the same test the closed form makes, with its rounding allowance (the stretched arm):
    # skip the candidates no shoulder reaches
    _, _, rho, below = _arm_plane(comps, m)
    limit = 1.0 + _ELBOW_SLACK
    reach = (np.abs(_elbow_cosine(rho - m.shoulder_offset, below, m)) <= limit) | (
        np.abs(_elbow_cosine(-rho - m.shoulder_offset, below, m)) <= limit
    )
    if reach.all():
        return _ik_rows(comps, m), None
    index = np.flatnonzero(reach)
    return _ik_rows([c[index] for c in comps], m), index


def _candidates_in_limits(
    rows: np.ndarray, index: np.ndarray | None, total: int, q_ref: np.ndarray, m: KinematicParams
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_nearest_in_limits` for the ``total`` candidates of which ``rows`` (8, 6, s) holds
    those listed in ``index`` (None: all); ``q_ref`` (6, total).  The selection runs only on
    candidates with some solution inside the limits."""
    fits = _any_in_limits(rows, m)
    chosen = np.flatnonzero(fits) if index is None else index[fits]
    q = np.full((total, 6), np.nan)
    cost = np.full(total, np.inf)
    if len(chosen):
        q[chosen], cost[chosen] = _nearest_in_limits(rows[..., fits], q_ref[:, chosen], m)
    return q, cost


def _within_reach(x, y, z, m: KinematicParams, tcp_offset: float):
    """False where the tcp (x, y, z) is beyond the arm's full stretch.

    The wrist centre lies within upper arm + forearm of the shoulder, and the tcp within
    wrist-to-flange + tcp offset of the wrist centre, whatever the orientation.
    """
    radial = np.sqrt(x * x + y * y) - m.shoulder_offset
    height = z - m.base_height
    stretch = m.upper_arm + math.hypot(m.forearm, m.elbow_offset)
    stretch += abs(m.wrist_to_flange + tcp_offset) + 1e-9
    return radial * radial + height * height <= stretch * stretch


def _frames_and_points(
    position: np.ndarray, approach: np.ndarray | None, m: KinematicParams, tcp_offset: float
) -> tuple[list, list, np.ndarray]:
    """Component arrays (n,) of the approach frames (9) and the tcp points (3), and (n,) True
    where the point is within the arm's stretch."""
    point = [position[:, i] for i in range(3)]
    if approach is None:
        direction = _default_direction(point[0], point[1])
    else:
        direction = [approach[:, i] for i in range(3)]
    within = _within_reach(*point, m, tcp_offset)
    return _approach_frame(*direction), point, within


#: at most this many (open point, candidate) pairs: evaluate all remaining tiers in one batch
_EAGER_CANDIDATES = 64


def _solve_points(
    position: np.ndarray,
    q_ref: np.ndarray,
    approach: np.ndarray | None,
    orientation: np.ndarray | None,
    m: KinematicParams,
    tcp_offset: float,
) -> np.ndarray:
    """The orientation policy of :func:`ik_position` for n points (n, 3) -> (n, 6).

    Candidates come in tiers (the hand's orientation, the approach direction, then each cone);
    a tier only counts at the points no earlier tier resolved.  Within a tier the candidate
    nearest ``q_ref`` wins.  A point is resolved by a solution inside the limits with
    |A5| >= WRIST_MARGIN; points never resolved take the solution of the first tier that had
    one inside the limits, if any.  Tiers are evaluated one by one for the open points, or,
    once few pairs of open point and candidate remain, all together in one batch.
    """
    n = len(position)
    base, point, within = _frames_and_points(position, approach, m, tcp_offset)
    hand = None
    tiers: list[list] = [[(0.0, 0.0, 1.0)], *_cone_offsets()]
    if orientation is not None:
        tiers.insert(0, [None])
        hand = [orientation[:, i, j] for j in range(3) for i in range(3)]
    result = np.full((n, 6), np.nan)
    fallback = np.full((n, 6), np.nan)
    todo = np.arange(n) if within.all() else np.flatnonzero(within)
    sin_margin = math.sin(WRIST_MARGIN)
    first = True
    while tiers and len(todo):
        count = len(todo)
        remaining = sum(map(len, tiers))
        group = tiers if not first and count * remaining <= _EAGER_CANDIDATES else tiers[:1]
        tiers = tiers[len(group) :]
        first = False
        offsets = [offset for tier in group for offset in tier]
        if count == n:
            frame_t, hand_t, point_t, ref = base, hand, point, q_ref
        else:
            frame_t = [c[todo] for c in base]
            hand_t = None if hand is None else [c[todo] for c in hand]
            point_t = [c[todo] for c in point]
            ref = q_ref[todo]
        k = len(offsets)
        rows, index = _tier_solutions(offsets, frame_t, hand_t, point_t, m, tcp_offset)
        ref_t = np.tile(ref.T, k) if k > 1 else ref.T
        if index is None and rows.shape[-1] <= _SCALAR_MAX:
            q, cost = _nearest_in_limits(rows, ref_t, m)
        else:
            q, cost = _candidates_in_limits(rows, index, k * count, ref_t, m)
        q = q.reshape(k, count, 6)
        cost = cost.reshape(k, count)
        valid = cost < np.inf
        good = valid & (np.abs(np.sin(q[..., 4])) >= sin_margin)
        cols = np.arange(count)
        open_ = np.ones(count, dtype=bool)
        start = 0
        for tier in group:
            part = slice(start, start + len(tier))
            start += len(tier)
            if len(tier) == 1:
                best = np.full(count, part.start)
            else:
                best = part.start + np.argmin(np.where(good[part], cost[part], np.inf), axis=0)
            done = open_ & good[best, cols]
            result[todo[done]] = q[best[done], cols[done]]
            # the first tier with any solution inside the limits is the fallback
            first_valid = open_ & ~done & valid[part].any(axis=0) & np.isnan(fallback[todo, 0])
            if first_valid.any():
                pick = part.start + np.argmin(cost[part], axis=0)[first_valid]
                fallback[todo[first_valid]] = q[pick, cols[first_valid]]
            open_ &= ~done
        todo = todo[open_]
    result[todo] = fallback[todo]
    return result


def _resolved_by_approach(position: object, q_ref: object) -> bool:
    """The default approach itself resolves the point for ``ik_position`` (a solution inside
    the limits away from the wrist singularity): no cone is tried.  For tests and benchmarks
    that pick the one-point path's cases."""
    _, pos, ref, _, _, m, offset = _position_request(
        position, q_ref, None, None, DEFAULT_MODEL, TCP_OFFSET
    )
    base, point, within = _frames_and_points(pos, None, m, offset)
    if not within[0]:
        return False
    rows, _ = _tier_solutions([(0.0, 0.0, 1.0)], base, None, point, m, offset)
    q, cost = _nearest_in_limits(rows, ref.T, m)
    return bool(cost[0] < np.inf and abs(math.sin(q[0, 4])) >= math.sin(WRIST_MARGIN))


@functools.lru_cache(maxsize=1)
def _reach_order() -> list[list]:
    """The candidates in the order :func:`reachable` tries them: the approach direction, then
    the widest cone first (it holds most of the alternatives that succeed)."""
    return [[(0.0, 0.0, 1.0)], *reversed(_cone_offsets())]


def _reachable_points(
    position: np.ndarray, approach: np.ndarray | None, m: KinematicParams, tcp_offset: float
) -> np.ndarray:
    """(n,) True where some candidate of the :func:`ik_position` policy has a solution inside
    the joint limits; each point stops at its first success."""
    base, point, within = _frames_and_points(position, approach, m, tcp_offset)
    found = np.zeros(len(position), dtype=bool)
    todo = np.flatnonzero(within)
    for tier in _reach_order():
        if len(todo) == 0:
            break
        rows, index = _tier_solutions(
            tier, [c[todo] for c in base], None, [c[todo] for c in point], m, tcp_offset
        )
        fits = _any_in_limits(rows, m)
        if index is not None:
            fits = np.bincount(index[fits], minlength=len(tier) * len(todo)) > 0
        ok = fits.reshape(len(tier), len(todo)).any(axis=0)
        found[todo[ok]] = True
        todo = todo[~ok]
    return found


def _position_request(
    position: object,
    q_ref: object,
    approach: object | None,
    orientation: object | None,
    model: object,
    tcp_offset: object,
) -> tuple:
    """Validate the arguments of :func:`ik_position` / :func:`reachable`; flatten to (n, ...)."""
    m = _check_model(model)
    offset = _check_offset(tcp_offset, "tcp_offset")
    position = _as_array(position, "position", (3,))
    q_ref = _as_array(q_ref, "q_ref", (6,))
    named = [("position", position.shape[:-1]), ("q_ref", q_ref.shape[:-1])]
    if approach is not None:
        approach = _as_array(approach, "approach", (3,))
        if np.any(np.sum(approach * approach, axis=-1) < 1e-18):
            raise ValueError("approach must be a non-zero direction")
        named.append(("approach", approach.shape[:-1]))
    if orientation is not None:
        orientation = _as_array(orientation, "orientation", (3, 3))
        flat = orientation.reshape(-1, 3, 3)
        cols = [flat[:, i, j] for j in range(3) for i in range(3)]
        _check_rotation(cols, "orientation", ORIENTATION_TOLERANCE)
        named.append(("orientation", orientation.shape[:-2]))
        orientation = _orthonormalized(flat).reshape(orientation.shape)
    lead = _broadcast_lead(*named)
    n = math.prod(lead)

    def flat(arr: np.ndarray | None, tail: tuple[int, ...]) -> np.ndarray | None:
        if arr is None:
            return None
        if arr.shape != (*lead, *tail):
            arr = np.broadcast_to(arr, (*lead, *tail))
        return arr.reshape(n, *tail)

    return (
        lead,
        flat(position, (3,)),
        flat(q_ref, (6,)),
        flat(approach, (3,)),
        flat(orientation, (3, 3)),
        m,
        offset,
    )


def _by_chunks(solve, n: int, *arrays: np.ndarray | None) -> np.ndarray:
    """``solve(*arrays)`` over chunks of :data:`_POINT_CHUNK` points, concatenated."""
    if n <= _POINT_CHUNK:
        return solve(*arrays)
    parts = [
        solve(*(None if a is None else a[lo : lo + _POINT_CHUNK] for a in arrays))
        for lo in range(0, n, _POINT_CHUNK)
    ]
    return np.concatenate(parts)


_ZERO3 = np.zeros(3)


def ik_position(
    position: object,
    q_ref: object,
    approach: object | None = None,
    orientation: object | None = None,
    model: KinematicParams = DEFAULT_MODEL,
    tcp_offset: float = TCP_OFFSET,
) -> np.ndarray:
    """Joint angles (..., 6) placing the tcp at ``position`` (..., 3); NaN where unreachable.

    Orientation policy: if ``orientation`` (..., 3, 3) is given (the tracked hand's; within
    :data:`ORIENTATION_TOLERANCE` of a rotation, made exact keeping its z axis), it is tried
    first.  Otherwise the gripper's z axis should point along ``approach`` (..., 3) -- for
    catching, toward the incoming ball -- or :func:`default_approach` when ``approach`` is None.
    If that orientation is outside the joint limits or too close to the wrist singularity
    (|A5| < :data:`WRIST_MARGIN`), directions on cones of 20, 40 and 60 degrees around it
    (:data:`APPROACH_CONE_DEG`, :data:`APPROACH_AZIMUTHS` each) are tried, nearest cone first,
    and within a cone the candidate closest to ``q_ref``.  If every candidate inside the limits
    is near the singularity, the one of the first tier that has any is returned.  The gripper's
    x axis (its opening direction) is kept as close to world -z as the approach allows.
    """
    if (
        orientation is None
        and _plain(position, 3)
        and _plain(q_ref, 6)
        and (approach is None or _plain(approach, 3))
        and type(model) is KinematicParams
        and type(tcp_offset) is float
    ):  # one point: the compiled path
        q = np.empty(6)
        direction = _ZERO3 if approach is None else _c(approach)
        c = _kernel_constants(model, tcp_offset)
        p, ref = _c(position), _c(q_ref)
        try:
            ok = _kernels().ik_position_one(p, ref, direction, approach is None, c, q)
        except TypeError:  # a read-only array: copied
            ok = _run(_kernels().ik_position_one, p, ref, direction, approach is None, c, q)
        if ok:
            return q
    lead, position, q_ref, approach, orientation, m, offset = _position_request(
        position, q_ref, approach, orientation, model, tcp_offset
    )
    solve = functools.partial(_solve_points, m=m, tcp_offset=offset)
    out = _by_chunks(solve, len(position), position, q_ref, approach, orientation)
    return out.reshape(*lead, 6)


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
    m = _check_model(model)
    r3 = m.wrist_to_flange + _check_offset(tool_length, "tool_length")
    big_r = math.hypot(m.forearm + r3, m.elbow_offset) + m.upper_arm
    x, y, z = p[..., 0], p[..., 1], p[..., 2] - m.base_height
    radial = np.sqrt(x * x + y * y) - m.shoulder_offset
    return radial * radial + z * z <= big_r * big_r


def reachable(
    position: object,
    approach: object | None = None,
    model: KinematicParams = DEFAULT_MODEL,
    tcp_offset: float = TCP_OFFSET,
) -> np.ndarray:
    """True where the tcp can be put at ``position`` (..., 3) inside the joint limits.

    Exactly ``~isnan(ik_position(position, HOME_Q, approach))[..., 0]`` (the same candidates),
    but each point stops at its first candidate with a solution inside the limits.
    """
    lead, position, _, approach, _, m, offset = _position_request(
        position, HOME_Q, approach, None, model, tcp_offset
    )
    solve = functools.partial(_reachable_points, m=m, tcp_offset=offset)
    return _by_chunks(solve, len(position), position, approach).reshape(lead)


# --------------------------------------------------------------------------- rotation helpers (DH model)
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
