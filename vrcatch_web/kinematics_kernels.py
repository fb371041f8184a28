"""Compiled (numba) kinematics: the one-pose calls of the control loop and users, batched ik.

:mod:`vrcatch_web.kinematics` keeps the batched numpy code (the reference, and the path of the
batched ``ik_position`` and ``reachable``); for one pose it calls these kernels instead, which
follow the same closed forms operation for operation on doubles, in the same order, with libm's
``sin``/``cos``/``atan2``/``acos`` (the batched code's numpy may use its own SIMD
``arctan2``/``arccos``, which differ from libm's in the last bit: the two agree to 1e-12,
tests/test_kinematics.py).  The public batched ``ik`` and ``ik_nearest`` come here too.

* :func:`fk_one`: tool0 pose (4, 4) of joint angles (6,), the tcp moved ``tcp`` along tool z.
* :func:`ik_one`: the 8 closed-form solutions (8, 6) of a tool0 pose (4, 4); :func:`ik_frames`
  the same for a few frames (the batched code's small batches).
* :func:`ik_nearest_one`: the solution inside the joint limits nearest a reference (6,),
  chosen without solving the wrists of the shoulders and elbows that cannot win
  (:func:`_nearest_solution`: the same answer, bit for bit, as solving all 8 first).
* :func:`ik_position_one`: the orientation policy of ``kinematics.ik_position`` for one point
  (the approach direction given or the default one): the approach candidate, then the cones,
  tier by tier, the wrist-margin and fallback rules of the batched ``_solve_points``.
* :func:`ik_batch` and :func:`ik_nearest_batch`: the public batched ``ik`` and ``ik_nearest``
  (n poses in one pass, in blocks whose loops the compiler vectorises, with their own SIMD
  atan2 and sin/cos; "the batched kernels" below).

Every kernel validates what the general path would refuse (NaN or inf, a pose that is
not a rigid transform) and then returns False: the caller then runs the general path, which
raises the error naming the argument.  Model constants come packed in one array
(:func:`vrcatch_web.kinematics._kernel_constants`, layout ``C_*`` below).  The signatures are
explicit, so the kernels are compiled (or loaded from numba's on-disk cache, next to this file
in ``__pycache__``) once, when this module is first imported; :mod:`vrcatch_web.kinematics`
imports it on the first single-pose call, so commands that never make one do not load numba.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types

__all__ = [
    "C_CONES",
    "C_SIZE",
    "fk_one",
    "ik_batch",
    "ik_frames",
    "ik_nearest_batch",
    "ik_nearest_one",
    "ik_one",
    "ik_position_one",
]

# layout of the constants array
C_BASE = 0  #: base height
C_SHOULDER = 1  #: shoulder offset
C_UPPER = 2  #: upper arm
C_FORE = 3  #: elbow-to-wrist link, hypot(forearm, elbow offset)
C_PSI = 4  #: its bend, atan2(elbow offset, forearm)
C_D6 = 5  #: wrist to flange
C_ELBOW_SQ = 6  #: upper^2 + fore^2
C_ELBOW_INV = 7  #: 1 / (2 upper fore)
C_FOREARM = 8  #: forearm (forward kinematics)
C_ELBOW_OFFSET = 9  #: elbow offset (forward kinematics)
C_STRETCH = 10  #: full stretch of the tcp from the shoulder (the reach pre-test)
C_TCP = 11  #: tcp offset along tool z
C_HORIZONTAL = 12  #: cos of the default approach's tilt
C_DOWN = 13  #: -sin of the default approach's tilt
C_SIN_MARGIN = 14  #: sin of the wrist margin
C_LO = 15  #: 6 lower joint limits in turns, widened by the slack
C_HI = 21  #: 6 upper joint limits in turns, widened by the slack
C_CONES = 27  #: the cone candidates' directions in the approach frame, (tiers * azimuths, 3)
C_AZIMUTHS = 6  #: candidates per cone
C_SIZE = C_CONES + 3 * 3 * C_AZIMUTHS

_PI = math.pi
_TWO_PI = 2.0 * math.pi
_INV_TWO_PI = 1.0 / _TWO_PI
_ELBOW_LIMIT = 1.0 + 1e-12  # the closed form's rounding allowance on the elbow's cosine
_ROTATION_TOLERANCE = 1e-6  # kinematics.ROTATION_TOLERANCE

# C-contiguous, writeable arrays only: the dispatcher's exact match is its fastest (a read-only
# or strided argument raises TypeError; the caller then passes a copy).  The one-pose kernels
# write into ``out`` (allocated by the caller: cheaper than returning a new array) and return
# False for arguments the general path must refuse.
_V1 = types.Array(types.float64, 1, "C")
_V2 = types.Array(types.float64, 2, "C")
_V3 = types.Array(types.float64, 3, "C")
_FK_SIGNATURE = types.boolean(_V1, _V1, types.float64, _V2)
_IK_SIGNATURE = types.boolean(_V2, _V1, _V2)
_FRAMES_SIGNATURE = _V3(_V2, _V1)
_NEAREST_SIGNATURE = types.boolean(_V2, _V1, _V1, _V1, _V1)
_POSITION_SIGNATURE = types.boolean(_V1, _V1, _V1, types.boolean, _V1, _V1)


@njit(inline="always")
def _opposite(a):  # type: ignore[no-untyped-def]
    """``a`` in [-pi, pi] turned by half a revolution (kinematics._opposite)."""
    return a - math.copysign(_PI, a)


@njit(cache=True)
def _fk(q, c, tcp, out):  # type: ignore[no-untyped-def]
    """kinematics._fk_core for one q into ``out`` (4, 4), the origin moved ``tcp`` along z."""
    q1, q2, q3, q4, q5, q6 = q[0], q[1], q[2], q[3], q[4], q[5]
    c1, s1 = math.cos(q1), math.sin(q1)
    s23 = q2 + q3
    cs, ss = math.cos(s23), math.sin(s23)
    c4, s4 = math.cos(q4), math.sin(q4)
    c5, s5 = math.cos(q5), math.sin(q5)
    c6, s6 = math.cos(q6), math.sin(q6)
    radial = c[C_SHOULDER] + c[C_UPPER] * math.cos(q2) + c[C_FOREARM] * cs
    radial = radial + c[C_ELBOW_OFFSET] * ss
    height = c[C_BASE] - c[C_UPPER] * math.sin(q2) - c[C_FOREARM] * ss
    height = height + c[C_ELBOW_OFFSET] * cs
    a00, a02, a10, a12 = c1 * cs, c1 * ss, -s1 * cs, -s1 * ss
    c5s6, c5c6 = c5 * s6, c5 * c6
    b00, b10, b20 = c5, -s4 * s5, -c4 * s5
    b01, b11, b21 = -s5 * s6, c4 * c6 - s4 * c5s6, -s4 * c6 - c4 * c5s6
    b02, b12, b22 = s5 * c6, c4 * s6 + s4 * c5c6, c4 * c5c6 - s4 * s6
    z0 = a00 * b00 + s1 * b10 + a02 * b20
    z1 = a10 * b00 + c1 * b10 + a12 * b20
    z2 = cs * b20 - ss * b00
    out[0, 1] = a00 * b01 + s1 * b11 + a02 * b21
    out[1, 1] = a10 * b01 + c1 * b11 + a12 * b21
    out[2, 1] = cs * b21 - ss * b01
    out[0, 0] = -(a00 * b02 + s1 * b12 + a02 * b22)
    out[1, 0] = -(a10 * b02 + c1 * b12 + a12 * b22)
    out[2, 0] = ss * b02 - cs * b22
    out[0, 2], out[1, 2], out[2, 2] = z0, z1, z2
    d6 = c[C_D6]
    px, py, pz = radial * c1 + d6 * z0, -radial * s1 + d6 * z1, height + d6 * z2
    if tcp != 0.0:  # kinematics.fk_tcp: pose[:3, 3] += offset * pose[:3, 2]
        px, py, pz = px + tcp * z0, py + tcp * z1, pz + tcp * z2
    out[0, 3], out[1, 3], out[2, 3] = px, py, pz
    out[3, 0], out[3, 1], out[3, 2], out[3, 3] = 0.0, 0.0, 0.0, 1.0


@njit(_FK_SIGNATURE, cache=True)
def fk_one(q, c, tcp, out):  # type: ignore[no-untyped-def]
    """tool0 pose of ``q`` (6,), moved ``tcp`` along tool z, into ``out`` (4, 4); False if q is
    not finite."""
    for j in range(6):
        if not math.isfinite(q[j]):
            return False
    _fk(q, c, tcp, out)
    return True


@njit(inline="always")
def _wrist(s23, m00, nm00, m01, m02, nm10, m11, m12, x2, y2, z2, f10_sq):  # type: ignore[no-untyped-def]
    """A4, A5, A6 (no flip) of one shoulder and elbow, A2 + A3 = ``s23`` (_ik8's elbow loop; the
    m's are the rows of Rz(A1) R6 with this shoulder's signs)."""
    cs, ss = math.cos(s23), math.sin(s23)
    r00 = cs * m00 - ss * z2
    nr20 = ss * nm00 - cs * z2
    r21 = ss * m01 + cs * y2
    r22 = ss * m02 - cs * x2
    s5 = math.sqrt(f10_sq + nr20 * nr20)
    q4 = math.atan2(nm10, nr20)
    q5 = math.atan2(s5, r00)
    q6 = math.atan2(nr20 * m12 - nm10 * r22, nr20 * m11 - nm10 * r21)
    if s5 < 1e-12:
        q4 = 0.0
        q6 = math.atan2(m12, m11)
    return q4, q5, q6


@njit(cache=True)
def _ik8(f, c, rows):  # type: ignore[no-untyped-def]
    """kinematics._ik_core for one tool0 frame ``f`` (12 components, _POSE_INDEX order) into
    ``rows`` (8, 6): shoulder (front, back) x elbow (up, down) x wrist (no flip, flip)."""
    x0, x1, x2, y0, y1, y2, z0, z1, z2 = f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7], f[8]
    upper, fore, psi = c[C_UPPER], c[C_FORE], c[C_PSI]
    d6 = c[C_D6]
    wx, wy = f[9] - d6 * f[6], f[10] - d6 * f[7]
    below = c[C_BASE] - (f[11] - d6 * f[8])
    rho = math.sqrt(wx * wx + wy * wy)
    q1_front = -math.atan2(wy, wx)
    c1, s1 = math.cos(q1_front), math.sin(q1_front)
    f00, f01, f02 = c1 * z0 - s1 * z1, c1 * y0 - s1 * y1, s1 * x1 - c1 * x0
    f10, f11, f12 = s1 * z0 + c1 * z1, s1 * y0 + c1 * y1, -(s1 * x0 + c1 * x1)
    nf00, nf10 = -f00, -f10
    f10_sq = f10 * f10
    r = 0
    for shoulder in range(2):
        if shoulder == 0:
            q1, radial = q1_front, rho - c[C_SHOULDER]
            m00, nm00, m01, m02, nm10, m11, m12 = f00, nf00, f01, f02, nf10, f11, f12
        else:
            q1, radial = _opposite(q1_front), -rho - c[C_SHOULDER]
            m00, nm00, m01, m02, nm10, m11, m12 = nf00, f00, -f01, -f02, f10, -f11, -f12
        cos_g = (radial * radial + below * below - c[C_ELBOW_SQ]) * c[C_ELBOW_INV]
        inside = abs(cos_g) <= _ELBOW_LIMIT
        cos_g = 1.0 if cos_g > 1.0 else (-1.0 if cos_g < -1.0 else cos_g)
        if not inside:
            cos_g = math.nan
        g = math.acos(cos_g)
        q1 = q1 + 0.0 * g
        phi = math.atan2(below, radial)
        delta = math.atan2(fore * math.sin(g), upper + fore * cos_g)
        for elbow in range(2):
            if elbow == 0:
                q2, q3 = phi - delta, g + psi
                q2_wrapped = q2 + (_TWO_PI if q2 < -_PI else 0.0)
            else:
                q2, q3 = phi + delta, psi - g
                q2_wrapped = q2 - (_TWO_PI if q2 > _PI else 0.0)
            q4, q5, q6 = _wrist(q2 + q3, m00, nm00, m01, m02, nm10, m11, m12, x2, y2, z2, f10_sq)
            if elbow == 0:
                q3 = q3 - (_TWO_PI if q3 > _PI else 0.0)
            else:
                q3 = q3 + (_TWO_PI if q3 < -_PI else 0.0)
            rows[r, 0], rows[r, 1], rows[r, 2] = q1, q2_wrapped, q3
            rows[r, 3], rows[r, 4], rows[r, 5] = q4, q5, q6
            rows[r + 1, 0], rows[r + 1, 1], rows[r + 1, 2] = q1, q2_wrapped, q3
            rows[r + 1, 3], rows[r + 1, 4], rows[r + 1, 5] = _opposite(q4), -q5, _opposite(q6)
            r += 2


@njit(cache=True)
def _read_frame(pose, f):  # type: ignore[no-untyped-def]
    """The 12 components of a pose (4, 4) into ``f`` (12,); False unless it is a (4, 4) finite
    rigid transform as the general path accepts it (kinematics._check_pose)."""
    if pose.shape[0] != 4 or pose.shape[1] != 4:
        return False
    for j in range(4):
        for i in range(3):
            v = pose[i, j]
            if not math.isfinite(v):
                return False
            f[3 * j + i] = v
    for j in range(4):
        v = pose[3, j]
        if not math.isfinite(v) or abs(v - (1.0 if j == 3 else 0.0)) > 1e-9:
            return False
    x0, x1, x2, y0, y1, y2, z0, z1, z2 = f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7], f[8]
    dev = abs(x0 * x0 + x1 * x1 + x2 * x2 - 1.0)
    dev = max(dev, abs(y0 * y0 + y1 * y1 + y2 * y2 - 1.0))
    dev = max(dev, abs(z0 * z0 + z1 * z1 + z2 * z2 - 1.0))
    dev = max(dev, abs(x0 * y0 + x1 * y1 + x2 * y2))
    dev = max(dev, abs(x0 * z0 + x1 * z1 + x2 * z2))
    dev = max(dev, abs(y0 * z0 + y1 * z1 + y2 * z2))
    dev = max(dev, abs((x1 * y2 - x2 * y1) - z0))
    dev = max(dev, abs((x2 * y0 - x0 * y2) - z1))
    dev = max(dev, abs((x0 * y1 - x1 * y0) - z2))
    return dev <= _ROTATION_TOLERANCE


@njit(_IK_SIGNATURE, cache=True)
def ik_one(pose, c, out):  # type: ignore[no-untyped-def]
    """The 8 solutions of a tool0 pose (4, 4) into ``out`` (8, 6); False if the pose is not
    valid."""
    f = np.empty(12)
    if not _read_frame(pose, f):
        return False
    _ik8(f, c, out)
    return True


@njit(_FRAMES_SIGNATURE, cache=True)
def ik_frames(frames, c):  # type: ignore[no-untyped-def]
    """The 8 solutions (8, 6, n) of n tool0 frames (n, 12) (kinematics._ik_rows' layout),
    not validated (the caller has)."""
    n = frames.shape[0]
    out = np.empty((8, 6, n))
    rows = np.empty((8, 6))
    for i in range(n):
        _ik8(frames[i], c, rows)
        out[:, :, i] = rows
    return out


@njit(inline="always")
def _in_limits(value, j, ref, w, c):  # type: ignore[no-untyped-def]
    """Joint ``j``'s angle ``value`` turned by the whole turns (inside its limits) nearest
    ``ref[j]``, and its weighted squared distance from it; NaN and inf if no whole turn puts it
    inside (_nearest's per-joint step, the same operations)."""
    turns_q = value * _INV_TWO_PI
    lo = math.ceil(c[C_LO + j] - turns_q)
    hi = math.floor(c[C_HI + j] - turns_q)
    if lo > hi:
        return math.nan, math.inf
    turns = np.rint(ref[j] * _INV_TWO_PI - turns_q)
    turns = max(turns, lo)
    turns = min(turns, hi)
    value = turns * _TWO_PI + value
    diff = value - ref[j]
    return value, diff * diff * w[j]


@njit(cache=True)
def _nearest(rows, ref, w, c, best, shifted):  # type: ignore[no-untyped-def]
    """kinematics._nearest_in_limits for one point: the solution of ``rows`` (8, 6) inside the
    limits nearest ``ref`` (weights ``w``) into ``best`` (6,); returns its cost, inf if none
    (ties to the first row; a row stops once its partial cost reaches the best one).
    ``shifted`` (6,): scratch."""
    best_cost = math.inf
    for r in range(8):
        if rows[r, 0] != rows[r, 0]:  # a NaN row: the arm cannot reach with this shoulder
            continue
        cost = 0.0
        ok = True
        for j in range(6):
            value = rows[r, j]
            if value != value:
                ok = False
                break
            value, term = _in_limits(value, j, ref, w, c)  # term inf: no turn fits the limits
            cost += term
            if cost >= best_cost:  # cannot win any more (a tie goes to the earlier row)
                ok = False
                break
            shifted[j] = value
        if ok:
            best_cost = cost
            best[:] = shifted
    return best_cost


@njit(cache=True)
def _nearest_solution(f, c, ref, w, limit, best):  # type: ignore[no-untyped-def]
    """_ik8 then _nearest, fused, for one tool0 frame ``f`` (12): the solution inside the limits
    nearest ``ref`` (weights ``w``) whose cost is below ``limit``, into ``best`` (6,); returns
    its cost, inf if none.

    The same answer, bit for bit, as ``_nearest`` of ``_ik8``'s rows when that cost is below
    ``limit`` (rows in the same order, ties to the first, every value by the same operations),
    but lazily: a shoulder or an elbow whose arm joints leave the limits, or whose arm joints
    alone already cost ``limit`` or the best row so far, is dropped before its wrist is solved
    (the wrist's cos, sin, sqrt and three atan2 are most of _ik8's work).  A row's partial cost
    only grows with each joint, so dropping it early drops only rows _nearest rejects.
    """
    x0, x1, x2, y0, y1, y2, z0, z1, z2 = f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7], f[8]
    upper, fore, psi = c[C_UPPER], c[C_FORE], c[C_PSI]
    d6 = c[C_D6]
    wx, wy = f[9] - d6 * f[6], f[10] - d6 * f[7]
    below = c[C_BASE] - (f[11] - d6 * f[8])
    rho = math.sqrt(wx * wx + wy * wy)
    q1_front = -math.atan2(wy, wx)
    best_cost = limit
    found = framed = False
    f00 = f01 = f02 = f10 = f11 = f12 = f10_sq = 0.0
    for shoulder in range(2):
        if shoulder == 0:
            q1, radial = q1_front, rho - c[C_SHOULDER]
        else:
            q1, radial = _opposite(q1_front), -rho - c[C_SHOULDER]
        cos_g = (radial * radial + below * below - c[C_ELBOW_SQ]) * c[C_ELBOW_INV]
        if not abs(cos_g) <= _ELBOW_LIMIT:  # this shoulder does not reach: NaN rows
            continue
        v1, cost1 = _in_limits(q1 + 0.0, 0, ref, w, c)  # as _ik8's q1 + 0.0 * acos(cos_g)
        if not cost1 < best_cost:
            continue
        if not framed:  # the wrist's frame in the arm plane, once for both shoulders
            framed = True
            c1, s1 = math.cos(q1_front), math.sin(q1_front)
            f00, f01, f02 = c1 * z0 - s1 * z1, c1 * y0 - s1 * y1, s1 * x1 - c1 * x0
            f10, f11, f12 = s1 * z0 + c1 * z1, s1 * y0 + c1 * y1, -(s1 * x0 + c1 * x1)
            f10_sq = f10 * f10
        if shoulder == 0:
            m00, nm00, m01, m02, nm10, m11, m12 = f00, -f00, f01, f02, -f10, f11, f12
        else:
            m00, nm00, m01, m02, nm10, m11, m12 = -f00, f00, -f01, -f02, f10, -f11, -f12
        cos_g = 1.0 if cos_g > 1.0 else (-1.0 if cos_g < -1.0 else cos_g)
        g = math.acos(cos_g)
        phi = math.atan2(below, radial)
        delta = math.atan2(fore * math.sin(g), upper + fore * cos_g)
        for elbow in range(2):
            if elbow == 0:
                q2, q3 = phi - delta, g + psi
                q2_wrapped = q2 + (_TWO_PI if q2 < -_PI else 0.0)
                q3_wrapped = q3 - (_TWO_PI if q3 > _PI else 0.0)
            else:
                q2, q3 = phi + delta, psi - g
                q2_wrapped = q2 - (_TWO_PI if q2 > _PI else 0.0)
                q3_wrapped = q3 + (_TWO_PI if q3 < -_PI else 0.0)
            v2, cost2 = _in_limits(q2_wrapped, 1, ref, w, c)
            cost2 += cost1
            if not cost2 < best_cost:
                continue
            v3, cost3 = _in_limits(q3_wrapped, 2, ref, w, c)
            cost3 += cost2
            if not cost3 < best_cost:
                continue
            q4, q5, q6 = _wrist(q2 + q3, m00, nm00, m01, m02, nm10, m11, m12, x2, y2, z2, f10_sq)
            for wrist in range(2):
                if wrist == 1:
                    q4, q5, q6 = _opposite(q4), -q5, _opposite(q6)
                v4, cost = _in_limits(q4, 3, ref, w, c)
                cost += cost3
                if not cost < best_cost:
                    continue
                v5, term = _in_limits(q5, 4, ref, w, c)
                cost += term
                if not cost < best_cost:
                    continue
                v6, term = _in_limits(q6, 5, ref, w, c)
                cost += term
                if not cost < best_cost:
                    continue
                best_cost = cost
                found = True
                best[0], best[1], best[2] = v1, v2, v3
                best[3], best[4], best[5] = v4, v5, v6
    return best_cost if found else math.inf


@njit(_NEAREST_SIGNATURE, cache=True)
def ik_nearest_one(pose, ref, w, c, out):  # type: ignore[no-untyped-def]
    """The solution inside the limits nearest ``ref`` (NaN if none) for a tool0 pose (4, 4),
    weights ``w`` (6,), into ``out`` (6,); False if the pose or ``ref`` is not valid."""
    f = np.empty(12)
    if not _read_frame(pose, f):
        return False
    for j in range(6):
        if not math.isfinite(ref[j]):
            return False
    if _nearest_solution(f, c, ref, w, math.inf, out) == math.inf:
        out[:] = math.nan
    return True


@njit(inline="always")
def _approach_frame(d0, d1, d2, f):  # type: ignore[no-untyped-def]
    """kinematics._approach_frame into f[0:9]: z along d, x as close to world -z as possible."""
    inv = 1.0 / math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    z0, z1, z2 = d0 * inv, d1 * inv, d2 * inv
    x0, x1, x2 = z2 * z0, z2 * z1, z2 * z2 - 1.0
    if x0 * x0 + x1 * x1 + x2 * x2 <= 1e-12:  # vertical: world x with its z component removed
        x0, x1, x2 = 1.0 - z0 * z0, -z0 * z1, -z0 * z2
    inv = 1.0 / math.sqrt(x0 * x0 + x1 * x1 + x2 * x2)
    x0, x1, x2 = x0 * inv, x1 * inv, x2 * inv
    f[0], f[1], f[2] = x0, x1, x2
    f[3], f[4], f[5] = z1 * x2 - z2 * x1, z2 * x0 - z0 * x2, z0 * x1 - z1 * x0
    f[6], f[7], f[8] = z0, z1, z2


@njit(inline="always")
def _candidate(a, b, cc, base, p, tcp, f):  # type: ignore[no-untyped-def]
    """kinematics._candidate: the tool0 frame (12) of the direction (a, b, cc) in the approach
    frame ``base`` with the tcp at ``p``."""
    _approach_frame(
        a * base[0] + b * base[3] + cc * base[6],
        a * base[1] + b * base[4] + cc * base[7],
        a * base[2] + b * base[5] + cc * base[8],
        f,
    )
    f[9] = p[0] - tcp * f[6]
    f[10] = p[1] - tcp * f[7]
    f[11] = p[2] - tcp * f[8]


@njit(inline="always")
def _reaches(f, c):  # type: ignore[no-untyped-def]
    """The batched tier's pre-test (kinematics._tier_solutions): some shoulder reaches the
    wrist centre of the frame ``f`` (with the closed form's rounding allowance: a batch and
    one point agree at the stretched arm)."""
    d6 = c[C_D6]
    wx, wy = f[9] - d6 * f[6], f[10] - d6 * f[7]
    below = c[C_BASE] - (f[11] - d6 * f[8])
    rho = math.sqrt(wx * wx + wy * wy)
    front = rho - c[C_SHOULDER]
    back = -rho - c[C_SHOULDER]
    front_cos = (front * front + below * below - c[C_ELBOW_SQ]) * c[C_ELBOW_INV]
    back_cos = (back * back + below * below - c[C_ELBOW_SQ]) * c[C_ELBOW_INV]
    return abs(front_cos) <= _ELBOW_LIMIT or abs(back_cos) <= _ELBOW_LIMIT


@njit(_POSITION_SIGNATURE, cache=True)
def ik_position_one(p, ref, direction, default, c, out):  # type: ignore[no-untyped-def]
    """kinematics.ik_position for one tcp point ``p`` (3,) nearest ``ref`` (6,) into ``out``
    (6,), NaN where unreachable; False if ``p``, ``ref`` or ``direction`` is not finite (or the
    direction is zero).

    ``default``: the default approach (``direction`` ignored), else along ``direction`` (3,).
    Tiers as the batched _solve_points: the approach direction itself, then each cone (the
    nearest resolving candidate, ties to the first); resolved by a solution inside the limits
    with |sin A5| >= sin(WRIST_MARGIN); unresolved points take the nearest solution of the first
    tier that has one inside the limits.  The cones' candidates whose wrist centre no shoulder
    reaches are left out, as the batched tiers leave them out; within a cone, a candidate's
    solutions are chosen only below the cone's best cost so far (the rest cannot change the
    answer), which spares most of the wrists' closed forms on the cone and worst paths.
    """
    for j in range(3):
        if not math.isfinite(p[j]) or not math.isfinite(direction[j]):
            return False
    for j in range(6):
        if not math.isfinite(ref[j]):
            return False
    x, y, z = p[0], p[1], p[2]
    radial = math.sqrt(x * x + y * y) - c[C_SHOULDER]
    height = z - c[C_BASE]
    stretch = c[C_STRETCH]
    if not radial * radial + height * height <= stretch * stretch:
        out[:] = math.nan
        return True
    if default:  # kinematics._default_direction
        norm = math.sqrt(x * x + y * y)
        if norm <= 1e-9:
            d0, d1 = c[C_HORIZONTAL], 0.0
        else:
            d0, d1 = x * (c[C_HORIZONTAL] / norm), y * (c[C_HORIZONTAL] / norm)
        d2 = c[C_DOWN] + 0.0 * x
    else:
        d0, d1, d2 = direction[0], direction[1], direction[2]
        if d0 * d0 + d1 * d1 + d2 * d2 < 1e-18:  # the general path refuses a zero direction
            return False
    # scratch in one allocation (an allocation costs more than a candidate's closed form)
    scratch = np.empty(39)
    base, ones, f = scratch[:9], scratch[9:15], scratch[15:27]
    q, best = scratch[27:33], scratch[33:39]
    ones[:] = 1.0
    _approach_frame(d0, d1, d2, base)
    tcp = c[C_TCP]
    margin = c[C_SIN_MARGIN]
    # the first tier: the approach direction itself
    _candidate(0.0, 0.0, 1.0, base, p, tcp, f)
    has_fallback = _nearest_solution(f, c, ref, ones, math.inf, out) < math.inf
    if has_fallback and abs(math.sin(out[4])) >= margin:
        return True
    # the cones, nearest first; within a cone the nearest resolving candidate
    n_cand = (c.shape[0] - C_CONES) // 3
    for tier in range(n_cand // C_AZIMUTHS):
        best_cost = math.inf
        any_cost = math.inf
        for k in range(tier * C_AZIMUTHS, (tier + 1) * C_AZIMUTHS):
            o = C_CONES + 3 * k
            _candidate(c[o], c[o + 1], c[o + 2], base, p, tcp, f)
            if not _reaches(f, c):
                continue
            # only a candidate nearer than the tier's best so far can change the answer (when
            # no tier had a fallback, any_cost <= best_cost: the same bound serves both)
            cost = _nearest_solution(f, c, ref, ones, best_cost, q)
            if cost == math.inf:
                continue
            if abs(math.sin(q[4])) >= margin and cost < best_cost:
                best_cost = cost
                best[:] = q
            if not has_fallback and cost < any_cost:
                any_cost = cost
                out[:] = q
        if best_cost < math.inf:
            out[:] = best
            return True
        if any_cost < math.inf:
            has_fallback = True
    if not has_fallback:
        out[:] = math.nan
    return True


# --------------------------------------------------------------------------- the batched kernels
# A batch goes through in blocks of _BLOCK poses.  A scalar loop validates each pose and stores
# its 12 components into one scratch buffer ``w``; three loops then run the closed form of
# _ik8 over the block, and a scalar loop copies the solutions out.  The three loops vectorise
# (SIMD lanes of poses): they make no call and no branch the compiler cannot turn into a
# select, every access is w[constant + i] (so the compiler sees that no store overlaps another
# row's loads and needs no run-time alias checks; with several arrays, rows chosen at run time
# or a helper function it gives up), and one body serves every shoulder and elbow, whose lanes
# lie side by side.  libm's scalar atan2 and acos alone (17 and 2 per pose) would cost more
# than numpy's SIMD ones, so the loops have their own atan2 and sin/cos (Cephes' polynomials,
# within an ulp of libm's and numpy's: the batched numpy code's answers to 1e-12).
_BLOCK = 32
_MOREBITS = 6.123233995736765886130e-17  #: pi/2 - float(pi/2)
_PIO2 = _PI / 2.0
_PIO4 = _PI / 4.0
_SINGULAR = 1e-12  #: |sin A5| below which only A4 + A6 is defined (kinematics._ik_core)

# The scratch buffer, as the offsets of its rows.  A row holds _BLOCK lanes (one per pose), 2
# _BLOCK (per shoulder: front, then back) or 4 _BLOCK (per shoulder and elbow: front up, back
# up, front down, back down; lane k _BLOCK + i is pose i's row 4 (k % 2) + 2 (k // 2) of _ik8).
_W_FRAME = 0  #: the frames, 12 rows (_POSE_INDEX order)
_W_A1 = 12 * _BLOCK  #: A1 facing the wrist, its sine and cosine (libm's, see _block_solutions)
_W_SQ1 = _W_A1 + 3 * _BLOCK  #: per shoulder: A1 (the front one faces the wrist)
_W_RADIAL = _W_SQ1 + 2 * _BLOCK  #: the wrist's distance from the shoulder in the arm plane
_W_BELOW = _W_RADIAL + 2 * _BLOCK  #: the wrist's depth below the shoulder
_W_M = _W_BELOW + 2 * _BLOCK  #: per shoulder and elbow: m00, m01, m02, -m10, m11, m12 of _ik8
_W_XYZ2 = _W_M + 24 * _BLOCK  #: per shoulder and elbow: x2, y2, z2 of the frame and f10
_W_Q1 = _W_XYZ2 + 16 * _BLOCK  #: per shoulder: A1, NaN where it does not reach
_W_Q = _W_Q1 + 2 * _BLOCK  #: per shoulder and elbow: A2 + A3, A2, A3 (wrapped), A4, A5, A6
_W_S5 = _W_Q + 24 * _BLOCK  #: per shoulder and elbow: |sin A5|
_W_SIZE = _W_S5 + 4 * _BLOCK


@njit(error_model="numpy")
def _atan2(y, x):  # type: ignore[no-untyped-def]
    """atan2 within an ulp, branch-free: Cephes' atan on [0, 1] (reduced by pi/4 above 0.66),
    the octant from |y| > |x| and the signs (signed zeros as IEEE's atan2, NaN in -> NaN)."""
    ax, ay = abs(x), abs(y)
    swap = ay > ax
    small = ax if swap else ay
    big = ay if swap else ax
    hi = small > 0.66 * big
    num = small - big if hi else small
    den = small + big if hi else big
    u = num / den if big != 0.0 else 0.0
    z = u * u
    p = -8.750608600031904122785e-01 * z - 1.615753718733365076637e01
    p = (p * z - 7.500855792314704667340e01) * z - 1.228866684490136173410e02
    p = p * z - 6.485021904942025371773e01
    q = ((z + 2.485846490142306297962e01) * z + 1.650270098316988542046e02) * z
    q = ((q + 4.328810604912902668951e02) * z + 4.853903996359136964868e02) * z
    q = q + 1.945506571482613964425e02
    w = u + u * (z * p / q)
    r = _PIO4 + (w + 0.5 * _MOREBITS) if hi else w
    r = _PIO2 + (_MOREBITS - r) if swap else r
    r = _PI + (2.0 * _MOREBITS - r) if math.copysign(1.0, x) < 0.0 else r
    return math.copysign(r, y)


@njit(error_model="numpy")
def _sincos(x):  # type: ignore[no-untyped-def]
    """(sin x, cos x) within an ulp for |x| up to a few turns, branch-free: Cephes' reduction
    by pi/4 in three parts and its polynomials on the octant."""
    a = abs(x)
    j = np.int64(a * (4.0 / _PI))
    j += j & 1
    y = np.float64(j)
    z = ((a - y * 7.85398125648498535156e-1) - y * 3.77489470793079817668e-8) - y * (
        2.69515142907905952645e-15
    )
    zz = z * z
    s = (1.58962301576546568060e-10 * zz - 2.50507477628578072866e-8) * zz
    s = ((s + 2.75573136213857245213e-6) * zz - 1.98412698295895385996e-4) * zz
    s = z + z * zz * ((s + 8.33333333332211858878e-3) * zz - 1.66666666666666307295e-1)
    k = (-1.13585365213876817300e-11 * zz + 2.08757008419747316778e-9) * zz
    k = ((k - 2.75573141792967388112e-7) * zz + 2.48015872888517045348e-5) * zz
    k = (
        1.0
        - 0.5 * zz
        + zz * zz * ((k - 1.38888888888730564116e-3) * zz + 4.16666666666665929218e-2)
    )
    octant = j & 7  # 0: (s, c), 2: (c, -s), 4: (-s, -c), 6: (-c, s)
    quarter = (octant & 2) != 0
    sv = k if quarter else s
    cv = s if quarter else k
    sv = -sv if octant >= 4 else sv
    cv = -cv if (octant == 2 or octant == 4) else cv
    return (-sv if x < 0.0 else sv), cv


@njit(inline="always")
def _least(a, b):  # type: ignore[no-untyped-def]
    """The smaller of a and b, a NaN ignored (NaN only if both are)."""
    return b if (b < a or a != a) else a


@njit(error_model="numpy", cache=True)
def _stage_arm(w, c):  # type: ignore[no-untyped-def]
    """A1 and the rows of Rz(A1) R6 of a block of frames (_ik8's first lines), spread over the
    shoulders' and elbows' lanes."""
    d6, base, shoulder, b = c[C_D6], c[C_BASE], c[C_SHOULDER], _BLOCK
    for i in range(b):
        x0, x1, x2 = w[i], w[b + i], w[2 * b + i]
        y0, y1, y2 = w[3 * b + i], w[4 * b + i], w[5 * b + i]
        z0, z1, z2 = w[6 * b + i], w[7 * b + i], w[8 * b + i]
        wx, wy = w[9 * b + i] - d6 * z0, w[10 * b + i] - d6 * z1
        below = base - (w[11 * b + i] - d6 * z2)
        rho = math.sqrt(wx * wx + wy * wy)
        q1, s1, c1 = w[_W_A1 + i], w[_W_A1 + b + i], w[_W_A1 + 2 * b + i]
        f00, f01, f02 = c1 * z0 - s1 * z1, c1 * y0 - s1 * y1, s1 * x1 - c1 * x0
        f10, f11, f12 = s1 * z0 + c1 * z1, s1 * y0 + c1 * y1, -(s1 * x0 + c1 * x1)
        w[_W_SQ1 + i], w[_W_SQ1 + b + i] = q1, q1 - math.copysign(_PI, q1)
        w[_W_RADIAL + i], w[_W_RADIAL + b + i] = rho - shoulder, -rho - shoulder
        w[_W_BELOW + i], w[_W_BELOW + b + i] = below, below
        for k in range(4):  # the back shoulder (odd k) flips the signs
            lane, sign = k * b + i, -1.0 if k % 2 else 1.0
            w[_W_M + lane] = sign * f00
            w[_W_M + 4 * b + lane] = sign * f01
            w[_W_M + 8 * b + lane] = sign * f02
            w[_W_M + 12 * b + lane] = -(sign * f10)
            w[_W_M + 16 * b + lane] = sign * f11
            w[_W_M + 20 * b + lane] = sign * f12
            w[_W_XYZ2 + lane] = x2
            w[_W_XYZ2 + 4 * b + lane] = y2
            w[_W_XYZ2 + 8 * b + lane] = z2
            w[_W_XYZ2 + 12 * b + lane] = f10


@njit(error_model="numpy", cache=True)
def _stage_shoulders(w, c):  # type: ignore[no-untyped-def]
    """A1 .. A3 of both shoulders (_ik8's shoulder loop), one lane per pose and shoulder."""
    upper, fore, psi = c[C_UPPER], c[C_FORE], c[C_PSI]
    elbow_sq, elbow_inv, b = c[C_ELBOW_SQ], c[C_ELBOW_INV], _BLOCK
    for i in range(2 * b):
        radial, below = w[_W_RADIAL + i], w[_W_BELOW + i]
        cos_g = (radial * radial + below * below - elbow_sq) * elbow_inv
        inside = abs(cos_g) <= _ELBOW_LIMIT
        cos_g = 1.0 if cos_g > 1.0 else (-1.0 if cos_g < -1.0 else cos_g)
        cos_g = cos_g if inside else math.nan
        # abs: the compiler then knows the argument is not negative (it is not: |cos_g| <= 1)
        # and uses the SIMD sqrt, not libm's (which may set errno)
        sin_g = math.sqrt(abs((1.0 - cos_g) * (1.0 + cos_g)))
        g = _atan2(sin_g, cos_g)  # acos
        phi = _atan2(below, radial)
        delta = _atan2(fore * sin_g, upper + fore * cos_g)
        up2, up3 = phi - delta, g + psi
        down2, down3 = phi + delta, psi - g
        w[_W_Q1 + i] = w[_W_SQ1 + i] + 0.0 * g
        up, down = _W_Q + i, _W_Q + 2 * b + i  # this shoulder's elbow-up and elbow-down lanes
        w[up], w[down] = up2 + up3, down2 + down3
        w[up + 4 * b] = up2 + (_TWO_PI if up2 < -_PI else 0.0)
        w[up + 8 * b] = up3 - (_TWO_PI if up3 > _PI else 0.0)
        w[down + 4 * b] = down2 - (_TWO_PI if down2 > _PI else 0.0)
        w[down + 8 * b] = down3 + (_TWO_PI if down3 < -_PI else 0.0)


@njit(error_model="numpy", cache=True)
def _stage_wrists(w):  # type: ignore[no-untyped-def]
    """A4 .. A6 and |sin A5| (_ik8's elbow loop), one lane per pose, shoulder and elbow."""
    b = 4 * _BLOCK
    for i in range(b):
        m00, m01, m02 = w[_W_M + i], w[_W_M + b + i], w[_W_M + 2 * b + i]
        nm10, m11, m12 = w[_W_M + 3 * b + i], w[_W_M + 4 * b + i], w[_W_M + 5 * b + i]
        x2, y2, z2 = w[_W_XYZ2 + i], w[_W_XYZ2 + b + i], w[_W_XYZ2 + 2 * b + i]
        f10 = w[_W_XYZ2 + 3 * b + i]
        ss, cs = _sincos(w[_W_Q + i])
        r00 = cs * m00 - ss * z2
        nr20 = ss * -m00 - cs * z2
        r21 = ss * m01 + cs * y2
        r22 = ss * m02 - cs * x2
        s5 = math.sqrt(f10 * f10 + nr20 * nr20)
        w[_W_Q + 3 * b + i] = _atan2(nm10, nr20)
        w[_W_Q + 4 * b + i] = _atan2(s5, r00)
        w[_W_Q + 5 * b + i] = _atan2(nr20 * m12 - nm10 * r22, nr20 * m11 - nm10 * r21)
        w[_W_S5 + i] = s5


@njit(cache=True)
def _block_solutions(poses, c, lo, count, w, f):  # type: ignore[no-untyped-def]
    """The closed form of poses[lo : lo + count] into ``w`` (the lanes from ``count`` on hold
    the previous block's frames: computed, not used); False if a pose is not valid.  ``f``
    (12,): scratch."""
    b, d6 = _BLOCK, c[C_D6]
    for i in range(count):
        if not _read_frame(poses[lo + i], f):
            return False
        for k in range(12):
            w[k * b + i] = f[k]
        # A1 and its sine and cosine by libm, as _ik8: where the tool's z axis lies in the arm
        # plane (the default approach's poses) A4 and A6 come out at +-pi, their sign the sign
        # of a rounding residue of these; libm's agree with numpy's (and _ik8's) far more often
        # than the block's own functions do (1 in 600 joints differ by 2 pi, against 1 in 70)
        q1 = -math.atan2(f[10] - d6 * f[7], f[9] - d6 * f[6])
        w[_W_A1 + i], w[_W_A1 + b + i], w[_W_A1 + 2 * b + i] = q1, math.sin(q1), math.cos(q1)
    _stage_arm(w, c)
    _stage_shoulders(w, c)
    _stage_wrists(w)
    return True


@njit(cache=True)
def _copy_solutions(w, c, i, f, rows):  # type: ignore[no-untyped-def]
    """The 8 solutions of pose i of the block into ``rows`` (8, 6): from ``w``, or, within
    _SINGULAR of the wrist singularity, from the scalar _ik8 (A4 := 0 there, as _ik_core)."""
    b, lanes = _BLOCK, 4 * _BLOCK
    s5 = _least(
        _least(w[_W_S5 + i], w[_W_S5 + b + i]), _least(w[_W_S5 + 2 * b + i], w[_W_S5 + 3 * b + i])
    )
    if s5 < _SINGULAR:
        for k in range(12):
            f[k] = w[k * b + i]
        _ik8(f, c, rows)
        return
    for k in range(4):  # rows r (as _ik8) and r + 1 (the wrist flipped)
        r = 4 * (k % 2) + 2 * (k // 2)
        lane = _W_Q + k * b + i
        q1 = w[_W_Q1 + (k % 2) * b + i]
        q2, q3 = w[lane + lanes], w[lane + 2 * lanes]
        q4, q5, q6 = w[lane + 3 * lanes], w[lane + 4 * lanes], w[lane + 5 * lanes]
        rows[r, 0], rows[r, 1], rows[r, 2] = q1, q2, q3
        rows[r, 3], rows[r, 4], rows[r, 5] = q4, q5, q6
        rows[r + 1, 0], rows[r + 1, 1], rows[r + 1, 2] = q1, q2, q3
        rows[r + 1, 3], rows[r + 1, 4], rows[r + 1, 5] = _opposite(q4), -q5, _opposite(q6)


_BATCH_SIGNATURE = types.boolean(_V3, _V1, _V3)
_NEAREST_BATCH_SIGNATURE = types.boolean(_V3, _V2, _V1, _V1, _V2)


@njit(_BATCH_SIGNATURE, cache=True)
def ik_batch(poses, c, out):  # type: ignore[no-untyped-def]
    """The 8 solutions (n, 8, 6) of n tool0 poses (n, 4, 4) into ``out``; False (``out``
    partly written) if a pose is not valid (the caller's general path names it)."""
    n = poses.shape[0]
    w, f = np.zeros(_W_SIZE), np.empty(12)
    for lo in range(0, n, _BLOCK):
        count = min(_BLOCK, n - lo)
        if not _block_solutions(poses, c, lo, count, w, f):
            return False
        for i in range(count):
            _copy_solutions(w, c, i, f, out[lo + i])
    return True


@njit(_NEAREST_BATCH_SIGNATURE, cache=True)
def ik_nearest_batch(poses, refs, weights, c, out):  # type: ignore[no-untyped-def]
    """The solution inside the limits nearest refs[i] (``weights`` (6,)), NaN if none, of each
    of n tool0 poses (n, 4, 4) into ``out`` (n, 6); False if a pose or a reference is not
    valid."""
    n = poses.shape[0]
    w, f = np.zeros(_W_SIZE), np.empty(12)
    rows, shifted = np.empty((8, 6)), np.empty(6)
    for lo in range(0, n, _BLOCK):
        count = min(_BLOCK, n - lo)
        for i in range(lo, lo + count):
            for j in range(6):
                if not math.isfinite(refs[i, j]):
                    return False
        if not _block_solutions(poses, c, lo, count, w, f):
            return False
        for i in range(count):
            _copy_solutions(w, c, i, f, rows)
            target = out[lo + i]
            if _nearest(rows, refs[lo + i], weights, c, target, shifted) == math.inf:
                target[:] = math.nan
    return True
