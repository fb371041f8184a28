"""The 3D scene: the KR6, the operator's virtual hand, the ball, its trail and the markers.

:class:`SceneView` builds the static scene once (floor grid, launch point, workspace torus,
robot from the project URDF through ``viser.extras.ViserUrdf``) and then draws
:class:`~vrcatch_web.control.FrameState` snapshots.  The control loop hands frames to
:meth:`SceneView.on_frame` at ``scenario.scene_hz``; drawing happens in the view's own thread
(a viser update costs milliseconds, which the physics tick must not pay), always the newest
frame, older ones are skipped.

The hand is drawn the way the paper's Figure 4 shows it: semi-transparent, merged with the
gripper (same position and orientation as the tcp) while it is inside the workspace, open or
closed with the grip.  Outside the workspace it is drawn where it really is, tinted red, while
the arm holds its pose.  With physics "mujoco" the frame is MuJoCo's state (the arm's joints,
the fingers' opening, the ball): the hand is drawn where it is, and the arm trails it.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from typing import Any

import numpy as np
import trimesh
import viser
import viser.transforms as vtf
from viser.extras import ViserUrdf

from vrcatch_web import kinematics, robot_model, world
from vrcatch_web.control import FrameState

SKIN = (222, 160, 120)
SKIN_FAR = (230, 90, 80)
BALL_COLOR = (214, 232, 40)
CAUGHT_COLOR = np.array([40, 200, 90], dtype=np.uint8)
MISSED_COLOR = np.array([225, 60, 50], dtype=np.uint8)
UNREACHABLE_COLOR = np.array([150, 150, 150], dtype=np.uint8)
#: the trail keeps the whole throw, one point per this distance the ball has moved (metres),
#: so its length does not depend on the time scale or the frame rate
TRAIL_STEP = 0.02
#: trail redraws per second (each one resends the whole line)
TRAIL_HZ = 20.0
HAND_OPACITY = 0.5
#: the hand drawn a little larger than life so it reads well around the gripper
HAND_SCALE = 1.4


# --------------------------------------------------------------------------- hand meshes
def _box(
    extents: tuple[float, float, float], centre: tuple[float, float, float]
) -> trimesh.Trimesh:
    mesh = trimesh.creation.box(extents=extents)
    mesh.apply_translation(centre)
    return mesh


def _finger(
    base: np.ndarray, direction: np.ndarray, length: float, radius: float
) -> trimesh.Trimesh:
    """A capsule from ``base`` along ``direction``."""
    mesh = trimesh.creation.capsule(height=length, radius=radius, count=[8, 8])
    mesh.apply_translation((0.0, 0.0, length / 2.0))  # trimesh centres it on the origin
    z = np.array([0.0, 0.0, 1.0])
    d = direction / np.linalg.norm(direction)
    axis = np.cross(z, d)
    if np.linalg.norm(axis) > 1e-9:
        angle = float(np.arccos(np.clip(z @ d, -1.0, 1.0)))
        mesh.apply_transform(trimesh.transformations.rotation_matrix(angle, axis))
    mesh.apply_translation(base)
    return mesh


def hand_meshes() -> tuple[trimesh.Trimesh, trimesh.Trimesh]:
    """(open, closed) hand meshes in the tcp frame: fingers point along +z (the approach
    direction) with the grasp centre between them, the palm behind, the palm normal along y
    (the gripper's closing direction)."""
    palm = _box((0.085, 0.028, 0.09), (0.0, 0.0, -0.085))
    finger_x = (-0.03, -0.01, 0.01, 0.03)
    lengths = (0.065, 0.078, 0.074, 0.06)
    open_parts = [palm]
    closed_parts = [palm]
    for x, length in zip(finger_x, lengths, strict=True):
        base = np.array([x, 0.0, -0.04])
        open_parts.append(_finger(base, np.array([x * 0.6, 0.012, 1.0]), length, 0.009))
        # closed: a short proximal segment forward, then curled across the grasp centre
        open_tip = base + np.array([0.0, 0.0, 0.035])
        closed_parts.append(_finger(base, np.array([0.0, 0.0, 1.0]), 0.035, 0.0095))
        closed_parts.append(_finger(open_tip, np.array([0.0, -1.0, 0.35]), 0.03, 0.0095))
    thumb_base = np.array([0.045, 0.0, -0.075])
    open_parts.append(_finger(thumb_base, np.array([0.6, -0.3, 1.0]), 0.055, 0.011))
    closed_parts.append(_finger(thumb_base, np.array([-0.4, -0.6, 1.0]), 0.05, 0.011))
    meshes = trimesh.util.concatenate(open_parts), trimesh.util.concatenate(closed_parts)
    for mesh in meshes:
        mesh.apply_scale(HAND_SCALE)
    return meshes


def hand_drawn_at(frame: FrameState) -> tuple[np.ndarray, bool] | None:
    """Where the hand is drawn (robot frame) and whether it is merged with the gripper, or
    None without a hand: on the tcp while it is in the workspace, where it really is outside
    it, and with physics "mujoco" always where it is (the arm trails it, and the view shows
    the lag).  Its orientation is the tcp's.  The desktop view and the WebXR page both draw
    it so."""
    if frame.hand is None:
        return None
    merged = frame.hand_reachable
    on_tcp = merged and frame.finger_gap is None
    return np.asarray(frame.tcp if on_tcp else frame.hand, dtype=float), merged


def torus_mesh(model: kinematics.KinematicParams, segments: int = 64) -> trimesh.Trimesh:
    """The paper's reachable-workspace torus for the tcp (z up, centred at shoulder height)."""
    r_big = float(
        np.hypot(model.forearm + model.wrist_to_flange + kinematics.TCP_OFFSET, model.elbow_offset)
        + model.upper_arm
    )
    m = model.shoulder_offset
    u = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    v = np.linspace(-np.pi / 2, np.pi / 2, segments // 2 + 1)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    ring = m + r_big * np.cos(vv)
    verts = np.stack(
        [ring * np.cos(uu), ring * np.sin(uu), model.base_height + r_big * np.sin(vv)], -1
    ).reshape(-1, 3)
    nv = v.size
    faces = []
    for i in range(segments):
        i2 = (i + 1) % segments
        for j in range(nv - 1):
            a, b, c, d = i * nv + j, i2 * nv + j, i2 * nv + j + 1, i * nv + j + 1
            faces.append((a, b, c))
            faces.append((a, c, d))
    return trimesh.Trimesh(verts, np.array(faces), process=False)


# --------------------------------------------------------------------------- robot posing
def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix about the unit ``axis`` by ``angle`` (Rodrigues)."""
    x, y, z = axis
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)


class RobotPoser:
    """Poses a :class:`viser.extras.ViserUrdf` faster than its ``update_cfg``.

    ``update_cfg`` recomputes the whole scene graph with yourdfpy and resends the pose of every
    joint frame, fixed ones included (two websocket messages each).  This sends only the frames
    of moving joints whose value changed, computing each joint's transform directly from the
    URDF (origin, then the joint's motion about / along its axis; mimic joints follow their
    master).  Falls back to ``update_cfg`` if the helper's internals are not as expected.
    """

    def __init__(self, viser_urdf: ViserUrdf) -> None:
        self._urdf = viser_urdf
        frames = getattr(viser_urdf, "_joint_frames", None)
        joints = getattr(viser_urdf, "_joint_map_values", None)
        urdf = getattr(viser_urdf, "_urdf", None)
        self._fast = frames is not None and joints is not None and len(frames) == len(joints)
        self._names = tuple(viser_urdf.get_actuated_joint_names())
        self._entries: list[tuple[Any, Any]] = []
        if self._fast and urdf is not None:
            self._entries = [
                (joint, frame)
                for joint, frame in zip(joints, frames, strict=True)
                if joint.type in ("revolute", "continuous", "prismatic")
            ]
            self._fast = all(
                j.mimic is None or j.mimic.joint in self._names for j, _ in self._entries
            )
            # ViserUrdf creates the joint frames at identity: fixed joints are posed once here
            for joint, frame in zip(joints, frames, strict=True):
                if self._fast and joint.type == "fixed":
                    _set_pose(frame, np.eye(4) if joint.origin is None else joint.origin)
        self._last: dict[str, float] = {}

    def update(self, cfg: np.ndarray) -> None:
        """Pose the robot for the configuration vector ``cfg`` (actuated joints in order)."""
        if not self._fast:
            self._urdf.update_cfg(cfg)
            return
        values = dict(zip(self._names, (float(v) for v in cfg), strict=True))
        for joint, frame in self._entries:
            if joint.mimic is not None:
                value = joint.mimic.multiplier * values[joint.mimic.joint] + joint.mimic.offset
            else:
                value = values[joint.name]
            if self._last.get(joint.name) == value:
                continue
            self._last[joint.name] = value
            origin = np.eye(4) if joint.origin is None else np.asarray(joint.origin, dtype=float)
            axis = np.asarray(joint.axis, dtype=float)
            axis = axis / np.linalg.norm(axis)
            motion = np.eye(4)
            if joint.type == "prismatic":
                motion[:3, 3] = axis * value
            else:
                motion[:3, :3] = _axis_angle(axis, value)
            _set_pose(frame, origin @ motion)


def _set_pose(frame: Any, transform: np.ndarray) -> None:
    transform = np.asarray(transform, dtype=float)
    frame.wxyz = vtf.SO3.from_matrix(transform[:3, :3]).wxyz
    frame.position = transform[:3, 3]


# --------------------------------------------------------------------------- the view
class SceneView:
    """The scene of one server; thread-safe :meth:`on_frame`, drawing in its own thread."""

    def __init__(self, server: viser.ViserServer, scenario: world.Scenario) -> None:
        self.server = server
        self.scenario = scenario
        self._latest: FrameState | None = None
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._lock = threading.Lock()
        self.frame_cost: deque[float] = deque(maxlen=4096)
        self.frames_drawn = 0
        self._cfg: np.ndarray | None = None
        self._finger = robot_model.GRIPPER_OPEN
        self._finger_t = time.monotonic()
        self._trail: list[np.ndarray] = []
        self._trail_throw: int | None = None
        self._trail_drawn = 0.0
        self._hand_state: tuple[bool, bool, bool] | None = None
        self._ball_visible: bool | None = None
        self._markers: dict[str, list[np.ndarray]] = {"caught": [], "missed": [], "unreachable": []}
        self._build()

    # ------------------------------------------------------------------ static scene
    def _build(self) -> None:
        server, sc = self.server, self.scenario
        scene = server.scene
        scene.set_up_direction("+z")
        # the operator's view (paper, Figure 5): behind the robot, looking toward the launch point
        server.initial_camera.position = (-1.5, -1.3, 1.9)
        server.initial_camera.look_at = (1.5, 0.3, 0.7)
        scene.add_grid(
            "/floor",
            width=8.0,
            height=6.0,
            plane="xy",
            cell_size=0.25,
            section_size=1.0,
            position=(1.5, 0.0, sc.floor_z),
        )
        # robot
        scene.add_frame("/robot", show_axes=False)
        self.urdf = ViserUrdf(server, robot_model.load_urdf(), root_node_name="/robot")
        self.poser = RobotPoser(self.urdf)
        # launch point
        start = tuple(float(x) for x in sc.start)
        scene.add_icosphere("/launch/point", radius=0.05, color=(230, 80, 40), position=start)
        scene.add_cylinder(
            "/launch/stand",
            radius=0.015,
            height=float(sc.start[2] - sc.floor_z),
            color=(120, 120, 120),
            position=(start[0], start[1], float(sc.floor_z + sc.start[2]) / 2.0),
        )
        scene.add_label("/launch/label", "launch", position=(start[0], start[1], start[2] + 0.12))
        # workspace torus (hidden until toggled)
        torus = torus_mesh(sc.kinematic_model)
        self.torus = scene.add_mesh_simple(
            "/workspace/torus",
            vertices=torus.vertices.astype(np.float32),
            faces=torus.faces.astype(np.uint32),
            color=(90, 140, 230),
            opacity=0.12,
            side="double",
            visible=False,
        )
        # ball and trail
        self.ball = scene.add_icosphere(
            "/ball",
            radius=float(sc.ball_radius),
            color=BALL_COLOR,
            position=start,
            visible=False,
        )
        self.trail = scene.add_line_segments(
            "/ball_trail",
            points=np.zeros((1, 2, 3), dtype=np.float32),
            colors=np.array(BALL_COLOR, dtype=np.uint8),
            thickness=3.0,
            thickness_units="screen",
            visible=False,
        )
        # hand
        open_mesh, closed_mesh = hand_meshes()
        self.hand = scene.add_frame("/hand", show_axes=False, visible=False)
        self.hand_open = scene.add_mesh_simple(
            "/hand/open",
            vertices=open_mesh.vertices.astype(np.float32),
            faces=open_mesh.faces.astype(np.uint32),
            color=SKIN,
            opacity=HAND_OPACITY,
        )
        self.hand_closed = scene.add_mesh_simple(
            "/hand/closed",
            vertices=closed_mesh.vertices.astype(np.float32),
            faces=closed_mesh.faces.astype(np.uint32),
            color=SKIN,
            opacity=HAND_OPACITY,
            visible=False,
        )
        # markers of past throws
        self.marker_nodes = {
            outcome: scene.add_point_cloud(
                f"/markers/{outcome}",
                points=np.zeros((0, 3), dtype=np.float32),
                colors=color,
                point_size=0.04,
                point_shape="circle",
            )
            for outcome, color in (
                ("caught", CAUGHT_COLOR),
                ("missed", MISSED_COLOR),
                ("unreachable", UNREACHABLE_COLOR),
            )
        }
        self._draw(
            FrameState(
                t=0.0,
                q=kinematics.HOME_Q.copy(),
                tcp=kinematics.fk_tcp(kinematics.HOME_Q)[:3, 3],
                grip_closed=False,
                hand=None,
                hand_reachable=True,
                ball=None,
                ball_caught=False,
                throw_id=None,
                counters={},
            )
        )

    @property
    def hand_nodes(self) -> tuple[Any, Any]:
        """The hand's mesh nodes (the mouse binds its drag to them)."""
        return self.hand_open, self.hand_closed

    def show_torus(self, visible: bool) -> None:
        """Show or hide the workspace torus."""
        self.torus.visible = bool(visible)

    # ------------------------------------------------------------------ markers
    def add_marker(self, outcome: str, position: np.ndarray) -> None:
        """Mark where a throw ended: caught (tcp at the catch) or missed (where the ball landed)."""
        if outcome not in self._markers or not np.all(np.isfinite(position)):
            return
        with self._lock:
            self._markers[outcome].append(np.asarray(position, dtype=np.float32))
            pts = np.array(self._markers[outcome], dtype=np.float32).reshape(-1, 3)
        self.marker_nodes[outcome].points = pts

    def on_throw_end(self, record: Any) -> None:
        """Marker for a finished :class:`~vrcatch_web.sessions.ThrowRecord`."""
        if record.outcome == "caught":
            self.add_marker("caught", np.asarray(record.catch_tcp))
        else:
            ball = np.asarray(record.series["ball"])
            if len(ball):
                self.add_marker(record.outcome, ball[-1])

    def clear_markers(self) -> None:
        """Remove every marker of past throws."""
        with self._lock:
            for outcome in self._markers:
                self._markers[outcome] = []
        for node in self.marker_nodes.values():
            node.points = np.zeros((0, 3), dtype=np.float32)

    # ------------------------------------------------------------------ frames
    def on_frame(self, frame: FrameState) -> None:
        """Hand over a frame (called by the control loop; returns at once)."""
        self._latest = frame
        self._wake.set()

    def start(self) -> None:
        """Start the drawing thread."""
        if self._thread is None:
            self._stop.clear()
            self._thread = threading.Thread(target=self._run, name="vrcatch-scene", daemon=True)
            self._thread.start()

    def stop(self) -> None:
        """Stop the drawing thread."""
        self._stop.set()
        self._wake.set()
        if self._thread is not None:
            self._thread.join(2.0)
            self._thread = None

    def _run(self) -> None:
        period = 1.0 / self.scenario.scene_hz
        next_slot = time.monotonic()
        while not self._stop.is_set():
            self._wake.wait(0.5)
            self._wake.clear()
            frame = self._latest
            if frame is None or self._stop.is_set():
                continue
            started = time.perf_counter()
            try:
                self._draw(frame)
            except Exception as exc:  # never let a drawing bug kill the view
                print(f"vrcatch-web: scene update failed: {exc!r}")
            self.frame_cost.append(time.perf_counter() - started)
            self.frames_drawn += 1
            # at most scene_hz frames per second, whatever wakes us
            next_slot = max(next_slot + period, time.monotonic())
            self._stop.wait(max(0.0, next_slot - time.monotonic()))

    def _draw(self, frame: FrameState) -> None:
        with self.server.atomic():
            self._draw_robot(frame)
            self._draw_hand(frame)
            self._draw_ball(frame)

    def _draw_robot(self, frame: FrameState) -> None:
        now = time.monotonic()
        dt = min(now - self._finger_t, 0.1)
        self._finger_t = now
        if frame.finger_gap is not None:  # MuJoCo's fingers, where they are
            target = float(np.clip(frame.finger_gap / 2.0, 0.0, robot_model.GRIPPER_OPEN))
            self._finger = target
        elif frame.ball_caught:
            target = float(np.clip(self.scenario.ball_radius, 0.0, robot_model.GRIPPER_OPEN))
        else:
            target = robot_model.GRIPPER_CLOSED if frame.grip_closed else robot_model.GRIPPER_OPEN
        step = robot_model.GRIPPER_SPEED * dt
        self._finger += float(np.clip(target - self._finger, -step, step))
        cfg = robot_model.configuration(frame.q, gap=2.0 * self._finger)
        if self._cfg is None or not np.allclose(cfg, self._cfg, atol=1e-6, rtol=0.0):
            self.poser.update(cfg)
            self._cfg = cfg
        if abs(target - self._finger) > 1e-9:
            self._wake.set()  # keep animating the fingers

    def _draw_hand(self, frame: FrameState) -> None:
        drawn = hand_drawn_at(frame)
        if drawn is None:
            state = (False, False, True)
            if self._hand_state != state:
                self.hand.visible = False
                self._hand_state = state
            return
        position, merged = drawn
        self.hand.position = tuple(float(x) for x in position)
        self.hand.wxyz = tuple(vtf.SO3.from_matrix(frame.tcp_rotation).wxyz)
        state = (True, frame.grip_closed, merged)
        if self._hand_state != state:
            self.hand.visible = True
            self.hand_open.visible = not frame.grip_closed
            self.hand_closed.visible = frame.grip_closed
            color = SKIN if merged else SKIN_FAR
            self.hand_open.color = color
            self.hand_closed.color = color
            self._hand_state = state

    def _draw_ball(self, frame: FrameState) -> None:
        visible = frame.ball is not None
        if visible:
            self.ball.position = tuple(float(x) for x in frame.ball)
        if visible != self._ball_visible:
            self.ball.visible = visible
            self._ball_visible = visible
        if frame.throw_id is not None and frame.mode in ("flight", "replay"):
            if frame.throw_id != self._trail_throw:
                self._trail.clear()
                self._trail_throw = frame.throw_id
            if frame.ball is not None:
                ball = np.asarray(frame.ball, dtype=np.float32)
                if not self._trail or np.linalg.norm(ball - self._trail[-1]) >= TRAIL_STEP:
                    self._trail.append(ball)
            now = time.monotonic()
            if len(self._trail) >= 2 and now - self._trail_drawn >= 1.0 / TRAIL_HZ:
                pts = np.array(self._trail, dtype=np.float32)
                self.trail.points = np.stack([pts[:-1], pts[1:]], axis=1)
                self.trail.visible = True
                self._trail_drawn = now
