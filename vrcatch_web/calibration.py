"""Workspace correlation: the map from a tracker's frame into the robot's base frame.

The paper (section 2.3) has to reconcile three workspaces: the operator's reach, the tracker's
field and the robot's.  A :class:`WorkspaceMap` is a similarity transform
``p_robot = scale * R @ p_tracker + t``: a rotation from the tracker's axes to the robot's, a
translation, and one scale so the operator's comfortable reach covers the arm's workspace.

* :func:`default_workspace_map` is a sensible map for a PATRIOT used the way the docs describe
  (source on the table, the operator's hand about half a metre in front of it), usable without
  calibrating.
* :func:`solve_calibration` fits a map to corresponding points (the operator holds the hand at
  marked targets; :data:`CALIBRATION_TARGETS`), Umeyama's closed form, and reports the residual.

Pure numpy, no I/O except :meth:`WorkspaceMap.save` / :meth:`WorkspaceMap.load`.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vrcatch_web import files
from vrcatch_web.validation import finite_array

__all__ = [
    "CALIBRATION_TARGETS",
    "DEFAULT_REACH_CENTRE",
    "DEFAULT_REACH_HALF_WIDTH",
    "DEFAULT_ROBOT_CENTRE",
    "DEFAULT_SCALE",
    "TRACKER_TO_ROBOT_ROTATION",
    "CalibrationResult",
    "WorkspaceMap",
    "default_workspace_map",
    "placement_map",
    "solve_calibration",
]

#: Tracker axes (x forward, y right, z down) to robot axes (x forward, y left, z up): a half turn
#: about x.  The operator faces the same way as the robot (standing behind it, like a puppeteer).
TRACKER_TO_ROBOT_ROTATION: np.ndarray = np.diag([1.0, -1.0, -1.0])

#: The centre of the operator's comfortable reach in the tracker frame, metres: 45 cm in front of
#: the source at its height, inside the default +X hemisphere.
DEFAULT_REACH_CENTRE: np.ndarray = np.array([0.45, 0.0, 0.0])
#: Half the side of the cube the hand comfortably sweeps around that centre, metres.
DEFAULT_REACH_HALF_WIDTH: float = 0.4
#: Where the reach centre lands in the robot frame: in front of the KR6 at about shoulder height,
#: the middle of the region the thrown balls cross.
DEFAULT_ROBOT_CENTRE: np.ndarray = np.array([0.55, 0.0, 0.65])
#: Hand metres to robot metres: +-0.4 m of reach becomes +-0.5 m around the robot centre, which
#: spans the KR6 R900's useful catching region (0.05..1.05 m forward, 0.15..1.15 m high).
DEFAULT_SCALE: float = 1.25

#: Target points (robot frame, metres) the guided calibration asks the operator to touch: the
#: centre and four corners of a tilted square, not coplanar, all reachable by the KR6 R900.
CALIBRATION_TARGETS: np.ndarray = np.array(
    [
        [0.55, 0.00, 0.65],
        [0.40, 0.35, 0.45],
        [0.40, -0.35, 0.45],
        [0.70, 0.30, 0.90],
        [0.70, -0.30, 0.90],
    ]
)

_MAX_SCALE = 100.0
_MIN_SCALE = 0.01


def _check_vector(value: Any, name: str, shape: tuple[int, ...]) -> np.ndarray:
    return finite_array(value, name, shape, ndim=len(shape))


@dataclass(frozen=True)
class WorkspaceMap:
    """``p_robot = scale * rotation @ p_tracker + translation`` (metres)."""

    rotation: np.ndarray
    translation: np.ndarray
    scale: float = 1.0

    def __post_init__(self) -> None:
        rotation = _check_vector(self.rotation, "rotation", (3, 3))
        translation = _check_vector(self.translation, "translation", (3,))
        if (
            not np.allclose(rotation @ rotation.T, np.eye(3), atol=1e-6)
            or np.linalg.det(rotation) < 0.0
        ):
            raise ValueError(f"rotation must be a proper rotation matrix, got {rotation.tolist()}")
        scale = float(self.scale)
        if not (math.isfinite(scale) and _MIN_SCALE <= scale <= _MAX_SCALE):
            raise ValueError(f"scale must be in [{_MIN_SCALE}, {_MAX_SCALE}], got {self.scale!r}")
        rotation = rotation.copy()
        translation = translation.copy()
        rotation.flags.writeable = False
        translation.flags.writeable = False
        object.__setattr__(self, "rotation", rotation)
        object.__setattr__(self, "translation", translation)
        object.__setattr__(self, "scale", scale)

    @classmethod
    def identity(cls) -> WorkspaceMap:
        """The map that changes nothing (devices already in the robot frame)."""
        return cls(np.eye(3), np.zeros(3), 1.0)

    def apply(self, points: object) -> np.ndarray:
        """Map tracker-frame points (..., 3) to the robot frame."""
        p = np.asarray(points, dtype=float)
        if p.shape[-1:] != (3,):
            raise ValueError(f"points must have shape (..., 3), got {p.shape}")
        return self.scale * p @ self.rotation.T + self.translation

    def apply_rotation(self, rotation: object) -> np.ndarray:
        """Map tracker-frame orientations (..., 3, 3) to the robot frame (the scale drops out)."""
        r = np.asarray(rotation, dtype=float)
        if r.shape[-2:] != (3, 3):
            raise ValueError(f"rotation must have shape (..., 3, 3), got {r.shape}")
        return self.rotation @ r

    def inverse_apply(self, points: object) -> np.ndarray:
        """Robot-frame points (..., 3) back to the tracker frame."""
        p = np.asarray(points, dtype=float)
        if p.shape[-1:] != (3,):
            raise ValueError(f"points must have shape (..., 3), got {p.shape}")
        return (p - self.translation) @ self.rotation / self.scale

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (lists of floats)."""
        return {
            "rotation": self.rotation.tolist(),
            "translation": self.translation.tolist(),
            "scale": self.scale,
        }

    @classmethod
    def from_dict(cls, data: object) -> WorkspaceMap:
        """Inverse of :meth:`to_dict`; ``ValueError`` naming the field that is wrong."""
        if not isinstance(data, dict):
            raise ValueError(f"workspace map must be a JSON object, got {type(data).__name__}")
        missing = {"rotation", "translation", "scale"} - set(data)
        if missing:
            raise ValueError(f"workspace map is missing field(s): {', '.join(sorted(missing))}")
        scale = data["scale"]
        if isinstance(scale, bool) or not isinstance(scale, int | float):
            raise ValueError(f"scale must be a number, got {scale!r}")
        return cls(data["rotation"], data["translation"], float(scale))

    def save(self, path: str | Path, **extra: Any) -> Path:
        """Write the map (plus any JSON-able ``extra`` fields) to ``path`` atomically."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        return files.write_json_atomic(path, {**extra, **self.to_dict()}, allow_nan=True)

    @classmethod
    def load(cls, path: str | Path) -> WorkspaceMap:
        """Read a map written by :meth:`save`; ``ValueError`` naming the file when malformed."""
        path = Path(path)
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise ValueError(f"{path}: not a readable JSON workspace map ({exc})") from exc
        except RecursionError:
            raise ValueError(f"{path}: not a workspace map (JSON nested too deeply)") from None
        try:
            return cls.from_dict(data)
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from exc


def default_workspace_map() -> WorkspaceMap:
    """The uncalibrated map: tracker axes to robot axes, reach centre to robot centre, x1.25."""
    rotation = TRACKER_TO_ROBOT_ROTATION
    translation = DEFAULT_ROBOT_CENTRE - DEFAULT_SCALE * rotation @ DEFAULT_REACH_CENTRE
    return WorkspaceMap(rotation, translation, DEFAULT_SCALE)


def placement_map(
    hand: object,
    forward: object,
    up: object = (0.0, 1.0, 0.0),
    robot_point: object = DEFAULT_ROBOT_CENTRE,
) -> WorkspaceMap:
    """ "Put the robot in front of me": the true-scale map (scale 1) that takes the operator's
    ``hand`` (tracker frame, metres) to ``robot_point`` and turns the tracker so the operator's
    ``forward`` direction (flattened onto the floor) becomes the robot's +x and ``up`` its +z.

    The operator then faces the way the robot faces, behind it, as with the PATRIOT
    (:data:`TRACKER_TO_ROBOT_ROTATION`): the launch point is ahead of them.  ``up`` defaults to
    WebXR's (+y).  ``ValueError`` when ``forward`` is (nearly) vertical or a vector is not finite.
    """
    hand_v = _check_vector(hand, "hand", (3,))
    forward_v = _check_vector(forward, "forward", (3,))
    up_v = _check_vector(up, "up", (3,))
    target = _check_vector(robot_point, "robot_point", (3,))
    up_norm = float(np.linalg.norm(up_v))
    if up_norm < 1e-9:
        raise ValueError(f"up must not be zero, got {up_v.tolist()}")
    z_axis = up_v / up_norm
    level = forward_v - (forward_v @ z_axis) * z_axis
    level_norm = float(np.linalg.norm(level))
    if level_norm < 1e-3 * max(float(np.linalg.norm(forward_v)), 1e-12):
        raise ValueError(f"forward must not be vertical (along up), got {forward_v.tolist()}")
    x_axis = level / level_norm
    y_axis = np.cross(z_axis, x_axis)
    rotation = np.stack(
        [x_axis, y_axis, z_axis]
    )  # rows: the tracker's directions that become x, y, z
    return WorkspaceMap(rotation, target - rotation @ hand_v, 1.0)


@dataclass(frozen=True)
class CalibrationResult:
    """A solved map and how well it fits: per-point residuals (N,) in robot metres."""

    workspace_map: WorkspaceMap
    residuals: np.ndarray
    rms: float
    max: float


def _check_points(value: object, name: str) -> np.ndarray:
    return finite_array(value, name, (3,), ndim=2)


def _spread(points: np.ndarray) -> np.ndarray:
    """Singular values of the centred points, largest first."""
    return np.linalg.svd(points - points.mean(axis=0), compute_uv=False)


def solve_calibration(
    tracker_points: object, robot_points: object, with_scale: bool = True
) -> CalibrationResult:
    """Fit ``robot ~ scale * R @ tracker + t`` to N >= 3 corresponding, non-collinear points.

    Umeyama's least-squares similarity transform (``with_scale=False``: rigid, scale 1).
    Raises ``ValueError`` for mismatched shapes, fewer than 3 points, or collinear points.
    """
    src = _check_points(tracker_points, "tracker_points")
    dst = _check_points(robot_points, "robot_points")
    if src.shape != dst.shape:
        raise ValueError(
            f"tracker_points and robot_points must have the same shape, got {src.shape} and {dst.shape}"
        )
    n = src.shape[0]
    if n < 3:
        raise ValueError(f"calibration needs at least 3 points, got {n}")
    for name, pts in (("tracker_points", src), ("robot_points", dst)):
        s = _spread(pts)
        if s[0] < 1e-6 or s[1] < 1e-3 * s[0]:
            raise ValueError(f"{name} are collinear (or coincide): spread {s.round(6).tolist()}")
    mean_src, mean_dst = src.mean(axis=0), dst.mean(axis=0)
    xc, yc = src - mean_src, dst - mean_dst
    covariance = yc.T @ xc / n
    u, d, vt = np.linalg.svd(covariance)
    sign = np.eye(3)
    if np.linalg.det(u) * np.linalg.det(vt) < 0:
        sign[2, 2] = -1.0
    rotation = u @ sign @ vt
    if with_scale:
        variance = float(np.mean(np.sum(xc**2, axis=1)))
        scale = float(np.trace(np.diag(d) @ sign) / variance)
    else:
        scale = 1.0
    translation = mean_dst - scale * rotation @ mean_src
    workspace_map = WorkspaceMap(rotation, translation, scale)
    residuals = np.linalg.norm(workspace_map.apply(src) - dst, axis=1)
    return CalibrationResult(
        workspace_map, residuals, float(np.sqrt(np.mean(residuals**2))), float(residuals.max())
    )
