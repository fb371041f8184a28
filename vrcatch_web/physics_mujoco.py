"""MuJoCo physics beside the paper's detection sphere: the KR6, its gripper and a real ball.

The paper's world (:mod:`vrcatch_web.world`) puts the gripper wherever the IK sends it and calls
a throw caught when the closed gripper's detection sphere contains the ball's centre.  This
module runs the same throws through MuJoCo (the ``physics`` extra, ``mujoco>=3``):

* **Model** (:func:`build_mjcf`, :func:`build_model`) -- built from the project's own URDF
  (``urdf/kr6/``, :func:`vrcatch_web.robot_model.urdf_path`): the same joint tree, origins, axes
  and limits; collision geometry is the URDF's own primitive boxes (the visual meshes are not
  needed for contact and are left out); link masses are documented values
  (:data:`LINK_MASSES`, inertia from the boxes); the arm's bodies are gravity-compensated (as
  the KUKA controller does).  The fingers carry rubber pads where the URDF draws them, and a
  touch sensor covers each finger's inner face; the pads, fingers and palm are foam-lined.
  The ball is a free sphere (:class:`PhysicsParams`: a tennis ball, 67 mm, 57 g; contact stiffness and damping from its ITF deformation and rebound, docs/physics.md).
  Gravity is the scenario's; its drag ``a = -k |v| v`` is MuJoCo's quadratic fluid drag on the
  ball with the air density chosen to give exactly ``k``.
* **Driven arm** -- each joint has a position actuator; the target it tracks is the synchronised
  trapezoidal move of :func:`vrcatch_web.timing.synchronised_profile` from the arm's pose to the
  IK solution (KR6 speed limits, :mod:`vrcatch_web.timing`'s acceleration model), and the finger
  target closes at :data:`~vrcatch_web.robot_model.GRIPPER_SPEED` with a limited grip force.
* **Catch rule** (:func:`physical_verdicts`) -- a physical catch is the ball touching both
  fingers' inner faces without interruption for ``hold_time`` seconds after the fingers began
  to close, its centre over both faces all that time (:func:`ball_over_faces`: past an edge
  the ball turns out of the grip), and never on the floor since the launch.  The paper's rule
  (:func:`vrcatch_web.world.first_catch`) is evaluated on the same run (the MuJoCo ball against
  the MuJoCo tcp, the gripper counted closed from the moment it is told to close), so every
  throw gets both verdicts (:class:`PhysicsRun`).
* **Tick by tick** -- :class:`LoopWorld` is one MuJoCo world the control loop steps once per
  tick (``serve``, ``demo`` with ``physics = "mujoco"``): the arm's target is the IK of the
  operator's hand, followed within the speed and acceleration limits
  (:func:`vrcatch_web.timing.track_target`), the fingers follow the grip at the gripper's speed.
* **Batched** -- :func:`simulate_catches` rolls many independent throws out at once with
  ``mujoco.rollout`` (C, no Python per step, no sleeping), in chunks to bound memory.

The ball's first step is a half-step (leapfrog) start, ``v0 - g h / 2``: MuJoCo's semi-implicit
Euler then reproduces the closed-form parabola at every step without drag.

Pure: numpy and MuJoCo; reads only the URDF; no threads of its own (a :class:`LoopWorld` is
stepped by the thread that owns it) (``mujoco.rollout`` may use a
pool when asked for ``threads > 1``).
"""

from __future__ import annotations

import hashlib
import math
import xml.etree.ElementTree as ET
from dataclasses import asdict, dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, Any

import numpy as np

from vrcatch_web import kinematics, oracle, robot_model, timing, world
from vrcatch_web.defaults import PHYSICS_MODES
from vrcatch_web.validation import finite_array, finite_number, whole_number
from vrcatch_web.world import Scenario

if TYPE_CHECKING:
    import mujoco

__all__ = [
    "LINK_MASSES",
    "PHYSICS_MODES",
    "LoopWorld",
    "PhysicsParams",
    "PhysicsRun",
    "arrival_times",
    "autonomous_physics",
    "ball_over_faces",
    "build_mjcf",
    "build_model",
    "catch_plan",
    "closing_lead",
    "finger_faces",
    "finger_reference",
    "oracle_physics",
    "physical_verdicts",
    "physics_report",
    "simulate_catches",
    "verdict_table",
]


#: documented link masses, kg: KR 6 R900 sixx 52 kg in all (KUKA data sheet), split over the links
#: roughly by their volume; the two-finger gripper 1 kg (an electric parallel gripper of this size)
LINK_MASSES: dict[str, float] = {
    "base_link": 14.0,
    "link_1": 12.0,
    "link_2": 10.0,
    "link_3": 8.0,
    "link_4": 4.5,
    "link_5": 2.5,
    "link_6": 1.0,
    "gripper_base": 0.8,
    "gripper_finger_left_link": 0.1,
    "gripper_finger_right_link": 0.1,
}

_ARM_GROUP = 2  # contype of the robot's and the floor's geoms: they collide only with the ball
_BALL_GROUP = 1


@dataclass(frozen=True)
class PhysicsParams:
    """The MuJoCo world's own parameters (the scenario keeps gravity, drag, rates and floor).

    Ball: ``ball_radius`` 0.0335 m and ``ball_mass`` 0.057 kg (ITF tennis ball: 65.4-68.6 mm,
    56.0-59.4 g); ``ball_stiffness`` N/m (ITF forward deformation 5.6-7.4 mm under 80.1 N:
    80.1 / 6.5 mm = 12.3 kN/m) and ``ball_restitution`` (ITF rebound 135-147 cm from 254 cm:
    sqrt(141 / 254) = 0.745), turned into MuJoCo's contact spring-damper; ``ball_friction``
    (felt).  Pads: ``pad_friction`` (rubber).  The pads, fingers and palm are foam-lined:
    ``lining_stiffness`` N/m and ``lining_damping_ratio`` (1: a ball that hits them does not
    rebound; an assumption, docs/physics.md).  Gripper: ``grip_force`` N per finger (the
    actuator's force limit, within an electric parallel gripper's 20-235 N) and ``finger_kp``.
    Arm: ``arm_kp`` N m / rad and ``arm_damping_ratio`` of the joint position actuators,
    ``armature`` kg m^2 reflected motor inertia.  ``substeps`` MuJoCo steps per scenario
    physics step.  Catch rule: ``hold_time`` seconds the ball must stay between both fingers.
    The autonomous catcher's timing: the pads are told to meet the ball's surface
    ``close_advance`` seconds before its centre passes the tcp (0: as it passes;
    docs/physics.md has the scan of this timing).
    """

    ball_radius: float = 0.0335
    ball_mass: float = 0.057
    ball_stiffness: float = 12_300.0
    ball_restitution: float = 0.745
    ball_friction: float = 0.6
    pad_friction: float = 1.0
    lining_stiffness: float = 2_000.0
    lining_damping_ratio: float = 1.0
    grip_force: float = 100.0
    finger_kp: float = 5_000.0
    arm_kp: float = 4_000.0
    arm_damping_ratio: float = 1.0
    armature: float = 0.2
    substeps: int = 2
    hold_time: float = 0.5
    close_advance: float = 0.0

    def __post_init__(self) -> None:
        # every field a real number (not text, not a bool), finite; ValueError names the field
        for name in (
            "ball_radius",
            "ball_mass",
            "ball_stiffness",
            "ball_restitution",
            "ball_friction",
            "pad_friction",
            "lining_stiffness",
            "lining_damping_ratio",
            "grip_force",
            "finger_kp",
            "arm_kp",
            "arm_damping_ratio",
            "armature",
            "hold_time",
            "close_advance",
        ):
            finite_number(getattr(self, name), f"PhysicsParams.{name}")
        for name in (
            "ball_radius",
            "ball_mass",
            "ball_stiffness",
            "grip_force",
            "lining_stiffness",
            "lining_damping_ratio",
            "finger_kp",
            "arm_kp",
            "armature",
            "hold_time",
        ):
            value = getattr(self, name)
            if not value > 0:
                raise ValueError(f"PhysicsParams.{name} must be a positive number, got {value!r}")
        # friction 0 (frictionless) and damping 0 (undamped) are models; below 0 nothing is
        for name in ("ball_friction", "pad_friction", "arm_damping_ratio"):
            value = getattr(self, name)
            if not value >= 0:
                raise ValueError(f"PhysicsParams.{name} must be >= 0, got {value!r}")
        # a hold longer than the longest flight a scenario allows is no catch rule: the batch
        # would allocate its ticks (1e9 s: arrays of 2.4e11 ticks per throw)
        longest = world._UPPER_BOUNDS["max_flight_time"]
        if not self.hold_time <= longest:
            raise ValueError(
                f"PhysicsParams.hold_time must be <= {longest:g} s (the longest flight a "
                f"scenario allows), got {self.hold_time!r}"
            )
        if not self.close_advance >= 0:
            raise ValueError(
                f"PhysicsParams.close_advance must be >= 0 seconds, got {self.close_advance!r}"
            )
        if not 0 < self.ball_restitution < 1:
            raise ValueError(
                f"PhysicsParams.ball_restitution must be in (0, 1), got {self.ball_restitution!r}"
            )
        # the ball must pass between the open fingers (each GRIPPER_OPEN from the tcp)
        if not self.ball_radius < robot_model.GRIPPER_OPEN:
            raise ValueError(
                f"PhysicsParams.ball_radius must be < {robot_model.GRIPPER_OPEN:g} m (the ball "
                f"fits between the open fingers), got {self.ball_radius!r}"
            )
        whole_number(self.substeps, "PhysicsParams.substeps", minimum=1)

    @property
    def contact_solref(self) -> tuple[float, float]:
        """MuJoCo's direct (negative) ``solref`` of the ball's contacts: minus the stiffness and
        minus the damping per unit mass of the spring-damper with the ball's stiffness and mass
        whose rebound is ``ball_restitution`` (damping ratio zeta = -ln e / sqrt(pi^2 + ln^2 e),
        damping 2 zeta omega).  Measured: a drop on the floor rebounds with e = 0.73."""
        log_e = math.log(self.ball_restitution)
        zeta = -log_e / math.sqrt(math.pi**2 + log_e**2)
        omega2 = self.ball_stiffness / self.ball_mass
        return -omega2, -2.0 * zeta * math.sqrt(omega2)

    @property
    def lining_solref(self) -> tuple[float, float]:
        """The direct ``solref`` of the foam lining against the ball (per unit ball mass)."""
        omega2 = self.lining_stiffness / self.ball_mass
        return -omega2, -2.0 * self.lining_damping_ratio * math.sqrt(omega2)


# --------------------------------------------------------------------------- model
def _quat_from_rpy(rpy: np.ndarray) -> np.ndarray:
    """URDF roll-pitch-yaw (fixed axes x, y, z) as a MuJoCo quaternion (w, x, y, z)."""
    r, p, y = rpy / 2.0
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ]
    )


def _fmt(values: object) -> str:
    return " ".join(f"{float(v):.10g}" for v in np.ravel(values))


def _origin(element: ET.Element | None) -> tuple[np.ndarray, np.ndarray]:
    origin = None if element is None else element.find("origin")
    if origin is None:
        return np.zeros(3), np.zeros(3)
    xyz = np.array([float(v) for v in origin.get("xyz", "0 0 0").split()])
    rpy = np.array([float(v) for v in origin.get("rpy", "0 0 0").split()])
    return xyz, rpy


def build_mjcf(
    scenario: Scenario = world.DEFAULT_SCENARIO, params: PhysicsParams | None = None
) -> str:
    """The MJCF text of the scenario's arm (its URDF), gripper pads, floor and ball."""
    params = PhysicsParams() if params is None else params
    root = ET.parse(robot_model.urdf_path(scenario.model)).getroot()
    links = {link.get("name"): link for link in root.findall("link")}
    children: dict[str, list[ET.Element]] = {}
    for joint in root.findall("joint"):
        children.setdefault(joint.find("parent").get("link"), []).append(joint)
    dt = scenario.physics_dt / params.substeps
    stiffness, damping = params.contact_solref
    solref = f'solref="{stiffness:.6g} {damping:.6g}"'
    lk, lb = params.lining_solref
    # the lining's parameters win over the ball's (a higher geom priority)
    lining = f'solref="{lk:.6g} {lb:.6g}" priority="1"'
    pad_half = (0.011, 0.00225, robot_model.FINGER_PAD_LENGTH / 2)
    pad_z = kinematics.TCP_OFFSET - _GRIPPER_BODY_TOP  # pad centre in the finger's frame

    def geoms(name: str, indent: str) -> list[str]:
        out = []
        mass = LINK_MASSES.get(name, 0.0)
        boxes = links[name].findall("collision")
        for i, col in enumerate(boxes):
            box = col.find("geometry/box")
            if box is None:
                raise ValueError(f"URDF link {name!r}: only box collision geometry is supported")
            size = np.array([float(v) for v in box.get("size").split()]) / 2
            xyz, rpy = _origin(col)
            out.append(
                f'{indent}<geom name="{name}_box{i}" type="box" size="{_fmt(size)}" '
                f'pos="{_fmt(xyz)}" quat="{_fmt(_quat_from_rpy(rpy))}" '
                f'mass="{mass / len(boxes):.6g}" contype="{_ARM_GROUP}" '
                f'conaffinity="{_BALL_GROUP}" rgba="1 0.4 0 0.3"'
                + (f" {lining}/>" if name in _LINED else "/>")
            )
        if name in (_LEFT, _RIGHT):
            side = 1.0 if name == _LEFT else -1.0
            centre = (0.0, side * pad_half[1], pad_z)
            tag = "left" if name == _LEFT else "right"
            out.append(
                f'{indent}<geom name="pad_{tag}" type="box" size="{_fmt(pad_half)}" '
                f'pos="{_fmt(centre)}" mass="0.001" friction="{params.pad_friction} 0.005 0.0001" '
                f'contype="{_ARM_GROUP}" conaffinity="{_BALL_GROUP}" {lining} '
                'rgba="0.2 0.2 0.2 1"/>'
            )
            # the touch sensor's volume: the finger's whole inner face (pad and all, the width
            # and length of its URDF box), reaching 3 mm into the gap
            col = boxes[0].find("geometry/box").get("size").split()
            face_half = (float(col[0]) / 2, 0.00375, float(col[2]) / 2)
            face_centre = (0.0, side * 0.00075, float(col[2]) / 2)
            out.append(
                f'{indent}<site name="pad_{tag}" type="box" size="{_fmt(face_half)}" '
                f'pos="{_fmt(face_centre)}" rgba="0 1 0 0.2"/>'
            )
        if not boxes and name not in LINK_MASSES:
            out.append(f'{indent}<site name="{name}" size="0.005"/>')
        return out

    def body(joint: ET.Element, indent: str) -> list[str]:
        name = joint.find("child").get("link")
        xyz, rpy = _origin(joint)
        lines = [
            f'{indent}<body name="{name}" pos="{_fmt(xyz)}" quat="{_fmt(_quat_from_rpy(rpy))}"'
            + (' gravcomp="1">' if name in LINK_MASSES else ">")
        ]
        kind = joint.get("type")
        inner = indent + "  "
        if kind in ("revolute", "prismatic"):
            axis = joint.find("axis").get("xyz")
            limit = joint.find("limit")
            lo, hi = float(limit.get("lower")), float(limit.get("upper"))
            jtype = "hinge" if kind == "revolute" else "slide"
            lines.append(
                f'{inner}<joint name="{joint.get("name")}" type="{jtype}" axis="{axis}" '
                f'range="{lo:.10g} {hi:.10g}" limited="true" armature="{params.armature:.6g}"/>'
            )
        elif kind != "fixed":
            raise ValueError(f"URDF joint {joint.get('name')!r}: type {kind!r} not supported")
        lines += geoms(name, inner)
        for child in children.get(name, []):
            lines += body(child, inner)
        lines.append(f"{indent}</body>")
        return lines

    arm_kv = [
        2.0 * params.arm_damping_ratio * math.sqrt(params.arm_kp * (params.armature + inertia))
        for inertia in _JOINT_INERTIA
    ]
    # critically damped on the finger's own mass (its armature left out: a light, stiff finger)
    finger_kv = 2.0 * math.sqrt(params.finger_kp * LINK_MASSES[_LEFT])
    actuators = [
        f'    <position name="{j}" joint="{j}" kp="{params.arm_kp:.6g}" kv="{kv:.6g}"/>'
        for j, kv in zip(robot_model.ARM_JOINTS, arm_kv, strict=True)
    ] + [
        f'    <position name="{j}" joint="{j}" kp="{params.finger_kp:.6g}" kv="{finger_kv:.6g}" '
        f'forcelimited="true" forcerange="{-params.grip_force:.6g} {params.grip_force:.6g}"/>'
        for j in (robot_model.GRIPPER_JOINT, robot_model.GRIPPER_MIMIC_JOINT)
    ]
    # MuJoCo's quadratic drag on a sphere: F = -rho C_blunt pi r^2 |v| v; C_blunt = 0.5 here,
    # so a = -k |v| v when rho = k m / (0.5 pi r^2)
    density = scenario.drag * params.ball_mass / (0.5 * math.pi * params.ball_radius**2)
    base = ['  <body name="base_link">', *geoms("base_link", "    ")]
    for joint in children.get("base_link", []):
        base += body(joint, "    ")
    base.append("  </body>")
    r = params.ball_radius
    ball_inertia = 2.0 / 3.0 * params.ball_mass * r * r  # a thin-walled hollow sphere
    return "\n".join(
        [
            f'<mujoco model="{root.get("name")}_catch">',
            '  <compiler angle="radian" inertiafromgeom="auto"/>',
            f'  <option timestep="{dt!r}" gravity="{_fmt(scenario.gravity)}" '
            f'density="{density:.10g}" viscosity="0" integrator="implicitfast" cone="elliptic"/>',
            '  <default><geom condim="3" solimp="0.95 0.99 0.001"/></default>',
            "  <worldbody>",
            f'    <geom name="floor" type="plane" size="5 5 0.1" pos="0 0 {scenario.floor_z:.10g}" '
            f'contype="{_ARM_GROUP}" conaffinity="{_BALL_GROUP}" rgba="0.5 0.5 0.5 1"/>',
            *["  " + line for line in base],
            f'    <body name="ball" pos="{_fmt(scenario.start)}">',
            '      <freejoint name="ball"/>',
            f'      <geom name="ball" type="sphere" size="{r:.6g}" '
            f'contype="{_BALL_GROUP}" conaffinity="{_BALL_GROUP | _ARM_GROUP}" '
            f'friction="{params.ball_friction} 0.005 0.0001" {solref} '
            'fluidshape="ellipsoid" fluidcoef="0.5 0 0 0 0" rgba="0.8 1 0.2 1"/>',
            f'      <inertial pos="0 0 0" mass="{params.ball_mass:.6g}" '
            f'diaginertia="{ball_inertia:.6g} {ball_inertia:.6g} {ball_inertia:.6g}"/>',
            "    </body>",
            "  </worldbody>",
            "  <actuator>",
            *actuators,
            "  </actuator>",
            "  <sensor>",
            '    <touch name="pad_left" site="pad_left"/>',
            '    <touch name="pad_right" site="pad_right"/>',
            f'    <framepos name="tcp" objtype="site" objname="{robot_model.TCP_LINK}"/>',
            '    <framepos name="ball" objtype="body" objname="ball"/>',
            *[f'    <jointpos name="{j}" joint="{j}"/>' for j in robot_model.ARM_JOINTS],
            "  </sensor>",
            "</mujoco>",
        ]
    )


_LEFT = "gripper_finger_left_link"
_RIGHT = "gripper_finger_right_link"
#: the links whose geoms are foam-lined: the palm and the fingers
_LINED = ("gripper_base", _LEFT, _RIGHT)
#: the finger joints sit on the gripper body's top face, this far along tool0's z (make_kr6.py)
_GRIPPER_BODY_TOP = 0.068
#: rough inertia each joint's actuator moves (kg m^2), for the critically damped gains
_JOINT_INERTIA = (3.0, 3.0, 1.0, 0.05, 0.05, 0.01)


@lru_cache(maxsize=8)
def _cached_model(scenario: Scenario, params: PhysicsParams) -> mujoco.MjModel:
    import mujoco

    return mujoco.MjModel.from_xml_string(build_mjcf(scenario, params))


def build_model(
    scenario: Scenario = world.DEFAULT_SCENARIO, params: PhysicsParams | None = None
) -> mujoco.MjModel:
    """The compiled MuJoCo model of :func:`build_mjcf` (cached per scenario and parameters: do
    not modify it)."""
    return _cached_model(scenario, PhysicsParams() if params is None else params)


@lru_cache(maxsize=8)
def _finger_faces(urdf: str) -> tuple[float, float, float]:
    root = ET.parse(urdf).getroot()
    joints = {j.find("child").get("link"): j for j in root.findall("joint")}
    links = {link.get("name"): link for link in root.findall("link")}
    faces = []
    for name in (_LEFT, _RIGHT):
        # the finger's frame in tool0's: its joint's origin on the gripper body's, which sits
        # on tool0 (both unrotated in the project's URDF; a rotation would need the full chain)
        offset = np.zeros(3)
        link = name
        while link in joints and link != "tool0":
            xyz, rpy = _origin(joints[link])
            if np.any(rpy != 0):
                raise ValueError(f"URDF joint to {link!r}: a rotated gripper is not supported")
            offset += xyz
            link = joints[link].find("parent").get("link")
        col = links[name].find("collision")
        size = np.array([float(v) for v in col.find("geometry/box").get("size").split()])
        xyz, _ = _origin(col)
        centre = offset + xyz - (0.0, 0.0, kinematics.TCP_OFFSET)
        faces.append(
            (abs(centre[0]) + size[0] / 2, centre[2] - size[2] / 2, centre[2] + size[2] / 2)
        )
    # the extent both faces share (the fingers are mirror images)
    return (
        float(min(f[0] for f in faces)),
        float(max(f[1] for f in faces)),
        float(min(f[2] for f in faces)),
    )


def finger_faces(scenario: Scenario = world.DEFAULT_SCENARIO) -> tuple[float, float, float]:
    """The extent both fingers' inner faces share, in the tcp frame, m: ``(x_half, z_low,
    z_high)`` -- across their width |x| <= x_half, along their length z_low..z_high (palm to
    fingertip), read from the URDF's finger collision boxes (the box each touch sensor covers):
    (0.02, -0.082, 0.025) for the project's gripper.  The fingers move along y only."""
    return _finger_faces(str(robot_model.urdf_path(scenario.model)))


def ball_over_faces(
    ball: object, tcp_pose: object, scenario: Scenario = world.DEFAULT_SCENARIO
) -> np.ndarray:
    """Whether the ball's centre ``ball`` (..., 3) lies over both fingers' inner faces
    (:func:`finger_faces`) of the gripper whose tcp frame is ``tcp_pose`` (..., 4, 4).  A flat
    face touches a sphere at the foot of the perpendicular from its centre: over both faces the
    line through the two contacts passes through the centre, and friction holds the ball; past
    an edge the ball touches the edges, the line misses the centre, and the ball can turn about
    it out of the grip with no sliding for friction to resist (docs/physics.md, "Physical
    catch")."""
    ball = np.asarray(ball, dtype=float)
    pose = np.asarray(tcp_pose, dtype=float)
    rel = np.einsum("...ji,...j->...i", pose[..., :3, :3], ball - pose[..., :3, 3])
    x_half, z_low, z_high = finger_faces(scenario)
    return (np.abs(rel[..., 0]) <= x_half) & (rel[..., 2] >= z_low) & (rel[..., 2] <= z_high)


# --------------------------------------------------------------------------- plans
def closing_lead(params: PhysicsParams | None = None) -> float:
    """Seconds from the close command until the pads reach the ball's surface (open gap to the
    ball's diameter at :data:`~vrcatch_web.robot_model.GRIPPER_SPEED`)."""
    params = PhysicsParams() if params is None else params
    gap = max(robot_model.GRIPPER_OPEN - params.ball_radius, 0.0)
    return gap / robot_model.GRIPPER_SPEED


def finger_reference(close_time: object, t: object) -> np.ndarray:
    """Finger joint targets (N, T): open until ``close_time`` (N,) (NaN or inf: never), then
    closing at :data:`~vrcatch_web.robot_model.GRIPPER_SPEED` to
    :data:`~vrcatch_web.robot_model.GRIPPER_CLOSED`."""
    close = np.asarray(close_time, dtype=float).reshape(-1, 1)
    t = np.asarray(t, dtype=float)[None, :]
    since = np.where(np.isnan(close), -np.inf, t - close)
    travel = robot_model.GRIPPER_SPEED * np.clip(since, 0.0, None)
    return np.maximum(robot_model.GRIPPER_OPEN - travel, robot_model.GRIPPER_CLOSED)


def arrival_times(
    start: np.ndarray, velocity: np.ndarray, target: np.ndarray, scenario: Scenario
) -> tuple[np.ndarray, np.ndarray]:
    """When each ball's flight (paper model, no floor before landing) comes closest to
    ``target`` (N, 3), on the physics tick grid, and its velocity then.  NaN targets give NaN."""
    dt = scenario.physics_dt
    t_land = world.landing_time(start, velocity, scenario)
    n_t = int(np.ceil(float(np.max(t_land, initial=dt)) / dt)) + 1
    times = dt * np.arange(n_t)
    pos, vel = world.simulate_flight(start, velocity, times, scenario)
    dist = np.linalg.norm(pos - np.nan_to_num(target)[:, None, :], axis=-1)
    dist = np.where(times[None, :] <= t_land[:, None] + 1e-12, dist, np.inf)
    k = np.argmin(dist, axis=1)
    rows = np.arange(len(start))
    bad = np.isnan(target[:, 0])
    return np.where(bad, np.nan, times[k]), np.where(bad[:, None], np.nan, vel[rows, k])


def catch_plan(
    start: object,
    velocity: object,
    target: object,
    scenario: Scenario = world.DEFAULT_SCENARIO,
    params: PhysicsParams | None = None,
    *,
    home_q: object = kinematics.HOME_Q,
) -> tuple[np.ndarray, np.ndarray]:
    """The autonomous catcher's plan for a gripper waiting at ``target`` (N, 3) (NaN rows: out of
    play): the joint target (N, 6) -- ``ik_position`` with the gripper facing the incoming ball
    (approach = minus its velocity at the closest point), from ``home_q`` -- and the time to
    start closing (N,) so that the pads reach the ball's surface ``close_advance`` before its
    centre passes the tcp (:func:`closing_lead` plus that before the closest approach; not
    before the launch).  Unsolvable or
    out-of-play rows get NaN (the arm stays at ``home_q``, the fingers open)."""
    start, velocity = _throws(start, velocity)
    target = np.asarray(target, dtype=float).reshape(-1, 3)
    if len(target) != len(start):
        raise ValueError(f"target must be (N, 3) for {len(start)} throws, got {target.shape}")
    t_arrive, v_arrive = arrival_times(start, velocity, target, scenario)
    ok = ~np.isnan(t_arrive)
    q = np.full((len(start), 6), np.nan)
    if np.any(ok):
        q[ok] = kinematics.ik_position(
            target[ok], home_q, approach=-v_arrive[ok], model=scenario.kinematic_model
        )
    params = PhysicsParams() if params is None else params
    close = np.maximum(t_arrive - closing_lead(params) - params.close_advance, 0.0)
    return q, np.where(np.isnan(q[:, 0]), np.nan, close)


def _throws(start: object, velocity: object) -> tuple[np.ndarray, np.ndarray]:
    """``start`` and ``velocity`` ((3,) or (N, 3), finite) as (N, 3) arrays, broadcast."""
    v = np.atleast_2d(finite_array(velocity, "velocity", (3,), ndim=(1, 2)))
    p = np.atleast_2d(finite_array(start, "start", (3,), ndim=(1, 2)))
    p, v = np.broadcast_arrays(p, v)
    return np.array(p, dtype=float), np.array(v, dtype=float)


# --------------------------------------------------------------------------- runs
@dataclass(frozen=True)
class PhysicsRun:
    """N throws through MuJoCo, on the scenario's tick grid (T ticks, tick 0 = launch).

    ``ball`` (N, T, 3) and ``tcp`` (N, T, 3) positions, ``q`` (N, T, 6) the arm's joints;
    ``touch`` (N, T, 2) the left and right fingers' inner faces touched during tick k (from tick
    k-1 to k: the touch sensors at the start of each of its MuJoCo steps);
    ``closing`` (N, T) the fingers had been told to close;
    ``sphere`` (N,) the paper's rule on this run (:func:`world.first_catch`) and
    ``sphere_time`` (N,); ``physical`` (N,) the physical rule (:func:`physical_verdicts`) and
    ``hold_start`` (N,) seconds after launch when the hold began (NaN: no catch)."""

    times: np.ndarray
    ball: np.ndarray
    tcp: np.ndarray
    q: np.ndarray
    touch: np.ndarray
    closing: np.ndarray
    sphere: np.ndarray
    sphere_time: np.ndarray
    physical: np.ndarray
    hold_start: np.ndarray

    def __len__(self) -> int:
        return len(self.sphere)


def physical_verdicts(
    touch: np.ndarray,
    closing: np.ndarray,
    ball: np.ndarray,
    q: np.ndarray,
    times: np.ndarray,
    scenario: Scenario,
    params: PhysicsParams,
) -> tuple[np.ndarray, np.ndarray]:
    """The physical catch rule (docs/physics.md, "Physical catch"): ``hold_time`` of
    consecutive held ticks.  Tick k (the interval from tick k-1 to tick k) is held when the
    fingers had been told to close by its start (``closing`` (N, T) at tick k-1), both fingers
    were touched during it (``touch`` (N, T, 2)), the ball's centre ``ball`` (N, T, 3) lies over
    both fingers' faces at its end (:func:`ball_over_faces`, the tcp frame of the arm's joints
    ``q`` (N, T, 6)), and the ball has not been down on the floor (within 5 mm of
    ``floor_z + ball_radius``) at any tick up to k (a NaN ball counts as down).  Returns
    ``caught`` (N,) and the window's start (its first tick's start, the loop's ``hold_start``
    too), seconds (NaN: no catch)."""
    dt = times[1] - times[0] if len(times) > 1 else scenario.physics_dt
    need = max(1, math.ceil(params.hold_time / dt - 1e-9))
    z = np.nan_to_num(ball[..., 2], nan=-np.inf)
    reached = np.logical_or.accumulate(z <= scenario.floor_z + params.ball_radius + 0.005, axis=1)
    closed = np.zeros(closing.shape, dtype=bool)
    closed[:, 1:] = closing[:, :-1]  # told to close by the tick's start (the loop's grip)
    good = touch[..., 0] & touch[..., 1] & closed & ~reached
    rows, ticks = np.nonzero(good)
    if rows.size:
        pose = kinematics.fk_tcp(q[rows, ticks], model=scenario.kinematic_model)
        good[rows, ticks] = ball_over_faces(ball[rows, ticks], pose, scenario)
    # run lengths of consecutive good ticks, ending at each tick
    run = np.zeros(good.shape, dtype=np.int64)
    count = np.zeros(len(good), dtype=np.int64)
    for k in range(good.shape[1]):
        count = np.where(good[:, k], count + 1, 0)
        run[:, k] = count
    held = run >= need
    caught = held.any(axis=1)
    end = np.argmax(held, axis=1)
    # the window's first tick is end - need + 1; its interval starts at tick end - need
    start = np.where(caught, times[np.maximum(end - need, 0)], np.nan)
    return caught, start


def simulate_catches(
    start: object,
    velocity: object,
    q_target: object,
    close_time: object,
    scenario: Scenario = world.DEFAULT_SCENARIO,
    params: PhysicsParams | None = None,
    *,
    q0: object = kinematics.HOME_Q,
    duration: float | None = None,
    ramp_time: float = timing.DEFAULT_RAMP_TIME,
    chunk: int = 64,
    threads: int = 1,
) -> PhysicsRun:
    """Throws (``start``, ``velocity`` (N, 3)) through MuJoCo with an autonomous catcher.

    The arm starts at rest at ``q0`` ((6,) or (N, 6)) and from the launch tracks the synchronised
    move to ``q_target`` (N, 6) (NaN rows: it stays); the fingers start open and close from
    ``close_time`` (N,) (NaN: never).  Each throw is simulated until ``duration`` seconds
    (default: its paper-model landing time, at most ``max_flight_time``, plus 50 ms) and, if both
    fingers touch the ball then, ``hold_time`` longer; after a throw's end its ball and tcp repeat
    their last values and no pad is touched.  The paper's rule is tested up to the first end.  Throws of similar length go ``chunk`` at a time through one
    ``mujoco.rollout`` call on ``threads`` threads.
    """
    params = PhysicsParams() if params is None else params
    start, velocity = _throws(start, velocity)
    n = len(start)
    q_target = np.asarray(q_target, dtype=float)
    if q_target.shape not in ((n, 6), (6,)):
        raise ValueError(f"q_target must be (N, 6) for {n} throws, got shape {q_target.shape}")
    q_target = np.broadcast_to(q_target, (n, 6))
    close_time = np.asarray(close_time, dtype=float)
    if close_time.shape not in ((n,), ()):
        raise ValueError(f"close_time must be (N,) for {n} throws, got shape {close_time.shape}")
    close_time = np.broadcast_to(close_time, (n,))
    q0 = np.broadcast_to(finite_array(q0, "q0", (6,), ndim=(1, 2)), (n, 6))
    if chunk < 1 or threads < 1:
        raise ValueError(f"chunk and threads must be >= 1, got {chunk}, {threads}")
    if duration is None:
        ends = np.minimum(world.landing_time(start, velocity, scenario), scenario.max_flight_time)
        ends = ends + 0.05
    else:
        if not (math.isfinite(duration) and duration > 0):
            raise ValueError(f"duration must be a positive number of seconds, got {duration!r}")
        ends = np.full(n, float(duration))
    dt = scenario.physics_dt
    ticks = np.ceil(ends / dt - 1e-9).astype(int)
    hold_ticks = math.ceil(params.hold_time / dt - 1e-9)
    n_t = int(ticks.max(initial=1)) + hold_ticks + 1
    times = dt * np.arange(n_t)
    ball = np.full((n, n_t, 3), np.nan)
    tcp = np.full((n, n_t, 3), np.nan)
    q = np.full((n, n_t, 6), np.nan)
    touch = np.zeros((n, n_t, 2), dtype=bool)
    closing = times[None, :] >= np.where(np.isnan(close_time), np.inf, close_time)[:, None]
    sphere = np.zeros(n, dtype=bool)
    sphere_time = np.full(n, np.nan)
    sim = _Rollout(scenario, params, threads)
    order = np.argsort(ticks, kind="stable")
    for lo in range(0, n, chunk):
        rows = order[lo : lo + chunk]
        k_end = int(ticks[rows].max())
        target = np.where(np.isnan(q_target[rows]), q0[rows], q_target[rows])
        state = sim.initial(start[rows], velocity[rows], q0[rows])
        state, out = sim.run(state, 0, k_end, q0[rows], target, close_time[rows], ramp_time)
        ball[rows, : k_end + 1], tcp[rows, : k_end + 1], touch[rows, 1 : k_end + 1] = out[:3]
        q[rows, : k_end + 1] = out[3]
        closed = closing[rows, :k_end]
        hit, k, fraction = world.first_catch(
            out[0], out[1][:, :-1], out[1][:, 1:], closed, scenario
        )
        sphere[rows] = hit
        sphere_time[rows] = np.where(hit, times[k] + dt * np.nan_to_num(fraction), np.nan)
        holding = touch[rows, k_end].all(axis=-1)
        if np.any(holding):
            more = rows[holding]
            _, out = sim.run(
                state[holding],
                k_end,
                k_end + hold_ticks,
                q0[more],
                target[holding],
                close_time[more],
                ramp_time,
            )
            end = k_end + hold_ticks + 1
            ball[more, k_end:end], tcp[more, k_end:end], touch[more, k_end + 1 : end] = out[:3]
            q[more, k_end:end] = out[3]
    _fill_forward(ball)
    _fill_forward(tcp)
    _fill_forward(q)
    physical, hold_start = physical_verdicts(touch, closing, ball, q, times, scenario, params)
    return PhysicsRun(
        times=times,
        ball=ball,
        tcp=tcp,
        q=q,
        touch=touch,
        closing=closing,
        sphere=sphere,
        sphere_time=sphere_time,
        physical=physical,
        hold_start=hold_start,
    )


def _fill_forward(x: np.ndarray) -> None:
    """Ticks after a throw's end (NaN) repeat its last simulated value, in place."""
    valid = ~np.isnan(x[..., 0])
    last = np.maximum.accumulate(np.where(valid, np.arange(x.shape[1])[None, :], 0), axis=1)
    x[:] = np.take_along_axis(x, last[..., None], axis=1)


class _Rollout:
    """One model's open-loop rollouts: initial states, and controls from the plans."""

    def __init__(self, scenario: Scenario, params: PhysicsParams, threads: int) -> None:
        import mujoco

        self.mujoco = mujoco
        self.scenario = scenario
        self.params = params
        self.model = build_model(scenario, params)
        self.spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self.size = mujoco.mj_stateSize(self.model, self.spec)
        self.data = mujoco.MjData(self.model)
        self.datas = [mujoco.MjData(self.model) for _ in range(threads)]
        m = self.model
        self.adr = {k: int(m.sensor(k).adr[0]) for k in ("pad_left", "pad_right", "tcp", "ball")}
        self.q_adr = [int(m.sensor(j).adr[0]) for j in robot_model.ARM_JOINTS]
        self.ball_qpos = int(m.joint("ball").qposadr[0])
        self.ball_qvel = int(m.joint("ball").dofadr[0])
        self.arm_qpos = [int(m.joint(j).qposadr[0]) for j in robot_model.ARM_JOINTS]
        self.fingers = [
            int(m.joint(j).qposadr[0])
            for j in (robot_model.GRIPPER_JOINT, robot_model.GRIPPER_MIMIC_JOINT)
        ]

    def initial(self, start: np.ndarray, velocity: np.ndarray, q0: np.ndarray) -> np.ndarray:
        """Full physics states (M, nstate) at the launch: arm at rest at ``q0``, fingers open,
        the ball at ``start`` with the half-step (leapfrog) velocity."""
        mj, model, data = self.mujoco, self.model, self.data
        h = model.opt.timestep
        half_step = velocity - 0.5 * h * np.asarray(self.scenario.gravity)
        out = np.empty((len(start), self.size))
        for i in range(len(start)):
            mj.mj_resetData(model, data)
            data.qpos[self.arm_qpos] = q0[i]
            data.qpos[self.fingers] = robot_model.GRIPPER_OPEN
            data.qpos[self.ball_qpos : self.ball_qpos + 3] = start[i]
            data.qpos[self.ball_qpos + 3 : self.ball_qpos + 7] = (1.0, 0.0, 0.0, 0.0)
            data.qvel[self.ball_qvel : self.ball_qvel + 3] = half_step[i]
            mj.mj_forward(model, data)
            mj.mj_getState(model, data, out[i], self.spec)
        return out

    def run(
        self,
        state: np.ndarray,
        k0: int,
        k1: int,
        q0: np.ndarray,
        target: np.ndarray,
        close_time: np.ndarray,
        ramp_time: float,
    ) -> tuple[np.ndarray, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
        """Roll ``state`` (M, nstate), at tick ``k0``, on to tick ``k1``.  Returns the final
        states and ball (M, k1-k0+1, 3), tcp (same) at the ticks k0..k1, the fingers touched
        (M, k1-k0, 2) during the ticks k0+1..k1 and the arm's joints (M, k1-k0+1, 6)."""
        from mujoco import rollout

        sub = self.params.substeps
        h = self.model.opt.timestep
        nstep = (k1 - k0) * sub + 1  # sensors are computed at the start of a step: one more
        t_step = h * (k0 * sub + np.arange(nstep))
        arm = timing.synchronised_profile(
            q0, target, t_step, model=self.scenario.kinematic_model, ramp_time=ramp_time
        )
        finger = finger_reference(close_time, t_step)[..., None]
        control = np.concatenate([arm, finger, finger], axis=-1)
        states, sensordata = rollout.rollout(
            self.model,
            self.datas if len(self.datas) > 1 else self.datas[0],
            state,
            control,
            nstep=nstep,
        )
        # sensordata[:, s] is computed at the start of step s (time s h): tick k is step k sub;
        # a pad counts as touched during tick k (from tick k - 1 to k) when it was at the start
        # of any of the tick's steps, as LoopWorld.step reads them (mj_step computes them there)
        at_ticks = sensordata[:, ::sub]
        a = self.adr
        pads = sensordata[:, :-1, [a["pad_left"], a["pad_right"]]] > 0
        touched = pads.reshape(len(state), k1 - k0, sub, 2).any(axis=2)
        # the state after step nstep - 2 is the state at tick k1 (the last step only read it)
        return states[:, -2], (
            at_ticks[..., a["ball"] : a["ball"] + 3],
            at_ticks[..., a["tcp"] : a["tcp"] + 3],
            touched,
            at_ticks[..., self.q_adr],
        )


#: where a ball out of play waits: at rest on the floor, 4 m to the robot's side (nothing there)
_PARKED = (0.0, -4.0)


class LoopWorld:
    """One MuJoCo world stepped a control tick at a time (the control loop's physics).

    The arm starts at rest at ``q0`` with the fingers open, the ball parked out of play.  Each
    :meth:`step` moves the arm's joint reference towards ``q_goal`` (the IK of the operator's
    hand) within the KR6's speed and acceleration limits (:func:`vrcatch_web.timing.track_target`;
    the position actuators track it), moves the fingers' reference towards closed or open at
    :data:`~vrcatch_web.robot_model.GRIPPER_SPEED` as ``grip_closed`` says, and runs
    ``params.substeps`` MuJoCo steps.  :meth:`launch` puts the ball at a launch point with its
    velocity (the half-step start of :func:`simulate_catches`); :meth:`park_ball` takes it out of
    play.  The world keeps its own model, since :meth:`set_time_scale` changes the step.

    After a step: :attr:`q` (6,) the arm's joints, :attr:`gap` the finger opening (m, both
    fingers), :attr:`ball` (3,) and :attr:`ball_velocity` (3,), :attr:`touch` (2,) whether each
    finger's inner face touched the ball during the tick (the touch sensors at the start of
    each substep), :meth:`tcp_pose` the tcp frame (4, 4) of :attr:`q`."""

    def __init__(
        self,
        scenario: Scenario = world.DEFAULT_SCENARIO,
        params: PhysicsParams | None = None,
        *,
        q0: object = kinematics.HOME_Q,
        ramp_time: float = timing.DEFAULT_RAMP_TIME,
    ) -> None:
        import mujoco

        self._mj = mujoco
        self.scenario = scenario
        self.params = PhysicsParams() if params is None else params
        self.ramp_time = float(ramp_time)
        self.model = mujoco.MjModel.from_xml_string(build_mjcf(scenario, self.params))
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._arm = np.array([int(m.joint(j).qposadr[0]) for j in robot_model.ARM_JOINTS])
        self._arm_dof = np.array([int(m.joint(j).dofadr[0]) for j in robot_model.ARM_JOINTS])
        self._fingers = [
            int(m.joint(j).qposadr[0])
            for j in (robot_model.GRIPPER_JOINT, robot_model.GRIPPER_MIMIC_JOINT)
        ]
        self._ball = int(m.joint("ball").qposadr[0])
        self._ball_dof = int(m.joint("ball").dofadr[0])
        self._pads = [int(m.sensor(k).adr[0]) for k in ("pad_left", "pad_right")]
        self._tick = scenario.physics_dt
        model = scenario.kinematic_model
        self._limits = (model.velocities, timing.acceleration_limits(model, self.ramp_time))
        q0 = finite_array(q0, "q0", (6,), ndim=1)
        self.q_ref = q0.copy()
        self.v_ref = np.zeros(6)
        self.finger_ref = robot_model.GRIPPER_OPEN
        self.data.qpos[self._arm] = q0
        self.data.qpos[self._fingers] = robot_model.GRIPPER_OPEN
        self.park_ball()
        self.touch = np.zeros(2, dtype=bool)

    @property
    def tick(self) -> float:
        """Seconds of world time one :meth:`step` advances (the physics step times the scale)."""
        return self._tick

    def set_time_scale(self, value: float) -> None:
        """Run the whole world ``value`` times slower than the loop (flight seconds per tick:
        ``value / physics_hz``), as the paper model slows its ball for a mouse user."""
        if not (math.isfinite(value) and 0 < value <= 1):
            raise ValueError(f"time scale must be in (0, 1], got {value!r}")
        self._tick = self.scenario.physics_dt * value
        self.model.opt.timestep = self._tick / self.params.substeps

    def park_ball(self) -> None:
        """Take the ball out of play: at rest on the floor, far from the arm."""
        x, y = _PARKED
        z = self.scenario.floor_z + self.params.ball_radius
        self._place_ball(np.array([x, y, z]), np.zeros(3))

    def launch(self, start: object, velocity: object) -> None:
        """Put the ball at ``start`` (3,) flying at ``velocity`` (3,), m/s (half-step start)."""
        start = finite_array(start, "start", (3,), ndim=1)
        velocity = finite_array(velocity, "velocity", (3,), ndim=1)
        h = self.model.opt.timestep
        self._place_ball(start, velocity - 0.5 * h * np.asarray(self.scenario.gravity))

    def _place_ball(self, position: np.ndarray, velocity: np.ndarray) -> None:
        b, d = self._ball, self._ball_dof
        self.data.qpos[b : b + 3] = position
        self.data.qpos[b + 3 : b + 7] = (1.0, 0.0, 0.0, 0.0)
        self.data.qvel[d : d + 3] = velocity
        self.data.qvel[d + 3 : d + 6] = 0.0

    def step(self, q_goal: object, grip_closed: bool) -> None:
        """One control tick (class docstring).  Each MuJoCo step is given the references'
        values at its start time, as :func:`simulate_catches` gives ``finger_reference`` and
        ``synchronised_profile`` at each step's start: the arm's :func:`timing.track_target`
        and the fingers' reference (from the tick whose ``grip_closed`` first says close, at
        :data:`~vrcatch_web.robot_model.GRIPPER_SPEED`) advance one MuJoCo step at a time,
        after it."""
        mj, model, data = self._mj, self.model, self.data
        h = model.opt.timestep
        end = robot_model.GRIPPER_CLOSED if grip_closed else robot_model.GRIPPER_OPEN
        travel = robot_model.GRIPPER_SPEED * h
        left = right = False
        for _ in range(self.params.substeps):
            data.ctrl[:6] = self.q_ref
            data.ctrl[6:8] = self.finger_ref
            mj.mj_step(model, data)
            # mj_step computed the sensors at the step's start (the batch reads them so too)
            left = left or data.sensordata[self._pads[0]] > 0
            right = right or data.sensordata[self._pads[1]] > 0
            self.q_ref, self.v_ref = timing.track_target(
                self.q_ref, self.v_ref, q_goal, h, *self._limits
            )
            self.finger_ref += min(max(end - self.finger_ref, -travel), travel)
        self.touch = np.array([left, right])

    @property
    def q(self) -> np.ndarray:
        """The arm's joints A1..A6 now, rad (a copy)."""
        return self.data.qpos[self._arm].copy()

    @property
    def gap(self) -> float:
        """The opening between the fingers now, m (both fingers' travel)."""
        return float(self.data.qpos[self._fingers[0]] + self.data.qpos[self._fingers[1]])

    @property
    def ball(self) -> np.ndarray:
        """The ball's centre now (3,), m (a copy)."""
        return self.data.qpos[self._ball : self._ball + 3].copy()

    @property
    def ball_velocity(self) -> np.ndarray:
        """The ball's velocity now (3,), m/s (a copy)."""
        return self.data.qvel[self._ball_dof : self._ball_dof + 3].copy()

    def on_floor(self) -> bool:
        """The ball is down on the floor (within 5 mm of resting on it: the catch rule's)."""
        floor = self.scenario.floor_z + self.params.ball_radius + 0.005
        return bool(self.data.qpos[self._ball + 2] <= floor)

    def ball_over_faces(self, tcp_pose: np.ndarray | None = None) -> bool:
        """The ball's centre lies over both fingers' inner faces now (:func:`ball_over_faces`;
        ``tcp_pose``: :meth:`tcp_pose`, when the caller has it already)."""
        pose = self.tcp_pose() if tcp_pose is None else tcp_pose
        return bool(ball_over_faces(self.ball, pose, self.scenario))

    def tcp_pose(self) -> np.ndarray:
        """The tcp frame (4, 4) of the arm's joints now (:func:`kinematics.fk_tcp`, which is
        MuJoCo's tcp site: tests/test_physics_mujoco.py)."""
        return kinematics.fk_tcp(self.data.qpos[self._arm], model=self.scenario.kinematic_model)


def verdict_table(sphere: object, physical: object) -> dict[str, Any]:
    """The 2x2 table of two verdicts (N,) bool: counts of ``both``, ``sphere_only`` (the sphere
    credits a catch the fingers drop), ``physical_only`` and ``neither``, and ``throws``."""
    s = np.asarray(sphere, dtype=bool)
    p = np.asarray(physical, dtype=bool)
    if s.shape != p.shape or s.ndim != 1:
        raise ValueError(f"sphere and physical must be (N,) alike, got {s.shape} and {p.shape}")
    return {
        "throws": int(s.size),
        "both": int((s & p).sum()),
        "sphere_only": int((s & ~p).sum()),
        "physical_only": int((~s & p).sum()),
        "neither": int((~s & ~p).sum()),
    }


def autonomous_physics(
    start: object,
    velocity: object,
    gripper: object,
    scenario: Scenario = world.DEFAULT_SCENARIO,
    params: PhysicsParams | None = None,
    *,
    home_q: object = kinematics.HOME_Q,
    threads: int = 1,
) -> PhysicsRun:
    """The autonomous mode through MuJoCo: for each throw the arm leaves ``home_q`` at the launch
    for the point ``gripper`` (N, 3) gives (an :class:`~vrcatch_web.experiments.AutonomousResult`'s
    ``gripper``; NaN: out of play) along :func:`catch_plan`, and closes on its timing.  Throws
    without a plan (out of play, no IK solution) are not simulated: the fingers never close, so
    neither rule can catch them (their rows are the launch state, repeated)."""
    start, velocity = _throws(start, velocity)
    q, close = catch_plan(start, velocity, gripper, scenario, params, home_q=home_q)
    return _run_planned(start, velocity, q, close, scenario, params, home_q, threads)


def oracle_physics(
    start: object,
    velocity: object,
    scenario: Scenario = world.DEFAULT_SCENARIO,
    params: PhysicsParams | None = None,
    *,
    home_q: object = kinematics.HOME_Q,
    threads: int = 1,
) -> tuple[oracle.OracleResult, PhysicsRun]:
    """The realistic oracle (:func:`vrcatch_web.oracle.oracle_catches`, the earliest flight point
    the arm reaches from ``home_q`` before the ball) as the gripper's point, through MuJoCo."""
    start, velocity = _throws(start, velocity)
    found = oracle.oracle_catches(start, velocity, scenario, mode="realistic", home_q=home_q)
    run = autonomous_physics(
        start, velocity, found.catch_point, scenario, params, home_q=home_q, threads=threads
    )
    return found, run


def _run_planned(
    start: np.ndarray,
    velocity: np.ndarray,
    q: np.ndarray,
    close: np.ndarray,
    scenario: Scenario,
    params: PhysicsParams | None,
    home_q: object,
    threads: int,
) -> PhysicsRun:
    planned = np.flatnonzero(~np.isnan(close))
    n = len(start)
    sub = (
        simulate_catches(
            start[planned],
            velocity[planned],
            q[planned],
            close[planned],
            scenario,
            params,
            q0=home_q,
            threads=threads,
        )
        if planned.size
        else None
    )
    n_t = 1 if sub is None else len(sub.times)
    times = scenario.physics_dt * np.arange(n_t)
    home_tcp = kinematics.fk_tcp(np.asarray(home_q, dtype=float), model=scenario.kinematic_model)
    full = {
        "ball": np.broadcast_to(start[:, None, :], (n, n_t, 3)).copy(),
        "tcp": np.broadcast_to(home_tcp[:3, 3], (n, n_t, 3)).copy(),
        "q": np.broadcast_to(np.asarray(home_q, dtype=float), (n, n_t, 6)).copy(),
        "touch": np.zeros((n, n_t, 2), dtype=bool),
        "closing": np.zeros((n, n_t), dtype=bool),
        "sphere": np.zeros(n, dtype=bool),
        "sphere_time": np.full(n, np.nan),
        "physical": np.zeros(n, dtype=bool),
        "hold_start": np.full(n, np.nan),
    }
    if sub is not None:
        for name, value in full.items():
            value[planned] = getattr(sub, name)
    return PhysicsRun(times=times, **full)


def _verdicts(paper: np.ndarray, run: PhysicsRun) -> dict[str, Any]:
    return {
        "sphere_vs_physical": verdict_table(run.sphere, run.physical),
        "paper_model_vs_physical": verdict_table(paper, run.physical),
        "paper_model_grasps": int(np.sum(paper)),
    }


def physics_report(
    rows: list[Any],
    exp2: Any,
    scenario: Scenario = world.DEFAULT_SCENARIO,
    params: PhysicsParams | None = None,
    *,
    home_q: object = kinematics.HOME_Q,
    threads: int = 1,
    oracle_cache: dict[str, dict[str, Any]] | None = None,
) -> dict[str, Any]:
    """The 2x2 tables (sphere catch on the MuJoCo run against physical catch; and the paper
    model's verdict against the physical one) for Experiment 1 (``rows``, every set together),
    Experiment 2 (``exp2``) and the realistic oracle on Experiment 2's throws, each with the
    catches the paper's model credits, plus the parameters.  The oracle's table depends on the
    throws only: pass the same ``oracle_cache`` dict to reports on the same throws (the studies
    of one reproduction) to compute it once."""
    params = PhysicsParams() if params is None else params
    out: dict[str, Any] = {"params": asdict(params), "hold_time": params.hold_time}
    results = [r.result for r in rows if r.result is not None]
    if results:
        fields = ("start", "velocity", "gripper", "caught")
        cat = {f: np.concatenate([getattr(r, f) for r in results]) for f in fields}
        run = autonomous_physics(
            cat["start"],
            cat["velocity"],
            cat["gripper"],
            scenario,
            params,
            home_q=home_q,
            threads=threads,
        )
        out["experiment1"] = _verdicts(cat["caught"], run)
    if exp2 is not None and exp2.result is not None:
        r = exp2.result
        run = autonomous_physics(
            r.start, r.velocity, r.gripper, scenario, params, home_q=home_q, threads=threads
        )
        out["experiment2"] = _verdicts(r.caught, run)
        key = hashlib.sha256(
            np.ascontiguousarray(r.start).tobytes()
            + np.ascontiguousarray(r.velocity).tobytes()
            + repr((scenario.to_dict(), asdict(params), np.asarray(home_q).tolist())).encode()
        ).hexdigest()
        cache = {} if oracle_cache is None else oracle_cache
        if key not in cache:
            found, orun = oracle_physics(
                r.start, r.velocity, scenario, params, home_q=home_q, threads=threads
            )
            cache[key] = _verdicts(found.caught, orun)
        out["oracle"] = cache[key]
    return out
