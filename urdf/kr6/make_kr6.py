"""Write the KR6 URDFs and their meshes from the kinematic parameters.

    python urdf/kr6/make_kr6.py            # every model, into this folder
    python urdf/kr6/make_kr6.py --out DIR  # somewhere else (the tests regenerate into a tmp dir)

The chain (joint origins, axes, position and velocity limits) comes from
``vrcatch_web.kinematics.MODELS``; the gripper's joint names, stroke and grasp centre from
``vrcatch_web.robot_model`` and ``kinematics.TCP_OFFSET``.  So the URDF cannot drift from the
kinematics: change a number there and re-run this script.

The link visuals are made here from the same dimensions: convex hulls of discs and boxes give the
cast-housing look of a KR AGILUS -- a round foot and base, the rotating column carrying the
shoulder and the A2 motor, the side-mounted upper arm, the elbow housing with the wrist motors
behind it, the forearm ending in the wrist fork, the A5 wrist body and the flange -- plus a
two-finger parallel gripper.  Each link gets one binary STL per colour (KUKA orange, dark grey,
aluminium); the URDF gives each visual its colour by material, which is how yourdfpy colours
meshes and viser then shows them.  Output is deterministic: same inputs, same bytes.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import trimesh

from vrcatch_web import robot_model as rm
from vrcatch_web.kinematics import MODELS, TCP_OFFSET, KinematicParams

HERE = Path(__file__).resolve().parent
SECTIONS = 64  # facets around every round part

#: material name -> RGBA
COLOURS: dict[str, tuple[float, float, float, float]] = {
    "kuka_orange": (1.0, 0.4, 0.0, 1.0),  # #FF6600
    "kuka_dark_grey": (0.2, 0.2, 0.21, 1.0),
    "aluminium": (0.72, 0.73, 0.75, 1.0),
}
_SHORT = {"kuka_orange": "orange", "kuka_dark_grey": "grey", "aluminium": "alu"}

# gripper dimensions (tool0 frame, metres); the pads are centred on the tcp
GRIPPER_BODY_TOP = 0.068  # finger joints sit here, on the body's top face
FINGER_TIP = TCP_OFFSET + rm.FINGER_PAD_LENGTH / 2


# --------------------------------------------------------------------------- shape helpers
_AXES = {"x": (0, 1, 2), "y": (1, 0, 2), "z": (2, 0, 1)}


def _ring(axis: str, centre: Sequence[float], a: float, r: float) -> np.ndarray:
    """SECTIONS points on a circle of radius ``r`` around ``axis`` through ``centre``, at axial
    offset ``a``."""
    k, i, j = _AXES[axis]
    t = np.linspace(0.0, 2.0 * np.pi, SECTIONS, endpoint=False)
    pts = np.tile(np.asarray(centre, dtype=float), (SECTIONS, 1))
    pts[:, k] += a
    pts[:, i] += r * np.cos(t)
    pts[:, j] += r * np.sin(t)
    return pts


def disc(
    axis: str,
    centre: Sequence[float],
    a0: float,
    a1: float,
    r: float,
    chamfer: float = 0.0,
) -> np.ndarray:
    """Points of a cylinder around ``axis`` from axial offset ``a0`` to ``a1``, edges chamfered."""
    lo, hi = min(a0, a1), max(a0, a1)
    c = min(chamfer, (hi - lo) / 2.5, r / 2.5)
    rings = [_ring(axis, centre, lo, r - c), _ring(axis, centre, hi, r - c)]
    if c > 0:
        rings += [_ring(axis, centre, lo + c, r), _ring(axis, centre, hi - c, r)]
    return np.vstack(rings)


def box(x: Sequence[float], y: Sequence[float], z: Sequence[float], chamfer: float = 0.0):
    """Points of an axis-aligned box [x0, x1] x [y0, y1] x [z0, z1], edges chamfered."""
    (x0, x1), (y0, y1), (z0, z1) = (sorted(v) for v in (x, y, z))
    c = min(chamfer, (x1 - x0) / 3, (y1 - y0) / 3, (z1 - z0) / 3)
    pts = []
    for dx, dy, dz in ((c, c, 0.0), (c, 0.0, c), (0.0, c, c)):
        for xv in (x0 + dx, x1 - dx):
            for yv in (y0 + dy, y1 - dy):
                for zv in (z0 + dz, z1 - dz):
                    pts.append((xv, yv, zv))
    return np.array(pts, dtype=float)


def hull(*point_sets: np.ndarray) -> trimesh.Trimesh:
    """Convex hull of the union of ``point_sets``: one smooth cast part."""
    points = np.round(np.vstack(point_sets), 9)
    return trimesh.convex.convex_hull(points)


# --------------------------------------------------------------------------- the robot's links
@dataclass
class Link:
    """One URDF link: visual meshes by material, a collision box (centre, size) or none."""

    name: str
    parts: dict[str, list[trimesh.Trimesh]] = field(default_factory=dict)

    def add(self, material: str, mesh: trimesh.Trimesh) -> None:
        self.parts.setdefault(material, []).append(mesh)

    def meshes(self) -> dict[str, trimesh.Trimesh]:
        """One mesh per material, in a fixed material order."""
        out = {}
        for material in COLOURS:
            if material in self.parts:
                out[material] = trimesh.util.concatenate(self.parts[material])
        return out

    def collision_box(self) -> tuple[np.ndarray, np.ndarray] | None:
        meshes = list(self.meshes().values())
        if not meshes:
            return None
        bounds = trimesh.util.concatenate(meshes).bounds
        return (bounds[0] + bounds[1]) / 2, bounds[1] - bounds[0]


ORANGE, GREY, ALU = "kuka_orange", "kuka_dark_grey", "aluminium"


def arm_links(m: KinematicParams) -> list[Link]:
    """Visuals of base_link, link_1 .. link_6 in their own frames, from the model's dimensions."""
    s = m.base_height / 0.4  # housing size relative to the KR AGILUS sixx
    h, a1, l2, d3, l4, l6 = (
        m.base_height,
        m.shoulder_offset,
        m.upper_arm,
        m.elbow_offset,
        m.forearm,
        m.wrist_to_flange,
    )
    zb = h - 0.2 * s  # top of the fixed base = bottom of the rotating column
    o = (0.0, 0.0, 0.0)

    base = Link("base_link")
    base.add(GREY, hull(disc("z", o, 0.0, 0.022 * s, 0.125 * s, 0.004 * s)))
    base.add(
        ORANGE,
        hull(
            disc("z", o, 0.022 * s, 0.06 * s, 0.108 * s, 0.012 * s),
            disc("z", o, 0.06 * s, zb - 0.012 * s, 0.092 * s),
        ),
    )
    base.add(
        GREY,
        hull(
            box((-0.128 * s, -0.07 * s), (-0.045 * s, 0.045 * s), (0.035 * s, 0.12 * s), 0.006 * s)
        ),
    )
    base.add(GREY, hull(disc("z", o, zb - 0.012 * s, zb, 0.088 * s)))

    column = Link("link_1")
    shoulder = (a1, 0.0, 0.0)
    column.add(
        ORANGE,
        hull(
            disc("z", o, -0.2 * s, -0.15 * s, 0.09 * s, 0.008 * s),
            disc("y", shoulder, -0.078 * s, 0.045 * s, 0.084 * s, 0.012 * s),
        ),
    )
    column.add(GREY, hull(disc("y", shoulder, -0.128 * s, -0.078 * s, 0.06 * s, 0.006 * s)))
    column.add(GREY, hull(disc("y", shoulder, -0.14 * s, -0.128 * s, 0.046 * s, 0.004 * s)))
    column.add(
        GREY, hull(disc("z", (-0.09 * s, 0.0, 0.0), -0.185 * s, -0.07 * s, 0.04 * s, 0.006 * s))
    )

    upper = Link("link_2")
    upper.add(
        ORANGE,
        hull(
            disc("y", o, 0.047 * s, 0.127 * s, 0.078 * s, 0.014 * s),
            disc("y", (l2, 0.0, 0.0), 0.047 * s, 0.117 * s, 0.062 * s, 0.012 * s),
        ),
    )
    upper.add(GREY, hull(disc("y", o, 0.127 * s, 0.135 * s, 0.05 * s, 0.002 * s)))
    upper.add(GREY, hull(disc("y", (l2, 0.0, 0.0), 0.117 * s, 0.124 * s, 0.038 * s, 0.002 * s)))

    elbow = Link("link_3")
    a4 = (0.0, 0.0, d3)
    elbow.add(
        ORANGE,
        hull(
            disc("y", o, -0.068 * s, 0.045 * s, 0.068 * s, 0.012 * s),
            disc("x", a4, -0.075 * s, 0.1 * s, 0.062 * s, 0.01 * s),
        ),
    )
    elbow.add(GREY, hull(disc("x", a4, -0.16 * s, -0.075 * s, 0.05 * s, 0.008 * s)))

    forearm = Link("link_4")
    fork_start = l4 - 0.1 * s
    forearm.add(GREY, hull(disc("x", o, 0.098 * s, 0.112 * s, 0.055 * s)))
    forearm.add(
        ORANGE,
        hull(
            disc("x", o, 0.112 * s, 0.13 * s, 0.054 * s, 0.006 * s),
            disc("x", o, fork_start - 0.03 * s, fork_start - 0.02 * s, 0.045 * s),
            box(
                (fork_start, fork_start + 0.015 * s),
                (-0.056 * s, 0.056 * s),
                (-0.042 * s, 0.042 * s),
                0.008 * s,
            ),
        ),
    )
    wrist_axis = (l4, 0.0, 0.0)
    for side in (1.0, -1.0):
        inner, outer = side * 0.034 * s, side * 0.056 * s
        forearm.add(
            ORANGE,
            hull(
                box(
                    (fork_start, fork_start + 0.02 * s),
                    (inner, outer),
                    (-0.042 * s, 0.042 * s),
                    0.006 * s,
                ),
                disc("y", wrist_axis, inner, outer, 0.043 * s, 0.006 * s),
            ),
        )
        forearm.add(GREY, hull(disc("y", wrist_axis, outer, side * 0.06 * s, 0.03 * s, 0.0015 * s)))

    wrist = Link("link_5")
    wrist.add(
        ORANGE,
        hull(
            disc("y", o, -0.032 * s, 0.032 * s, 0.038 * s, 0.006 * s),
            disc("x", o, 0.02 * s, l6 - 0.014 * s, 0.033 * s, 0.004 * s),
        ),
    )

    flange = Link("link_6")
    flange.add(GREY, hull(disc("x", o, -0.014 * s, 0.0, 0.032 * s, 0.002 * s)))
    flange.add(ALU, hull(disc("x", o, -0.0005, 0.0, 0.012 * s)))
    return [base, column, upper, elbow, forearm, wrist, flange]


def gripper_links() -> list[Link]:
    """Visuals of the two-finger gripper: its body in tool0's frame, the fingers in theirs.

    A finger's frame sits on the body's top face; at joint position 0 its pad's inner face lies
    on the grasp plane y = 0, and the joint moves it out along +y (left) or -y (right).
    """
    o = (0.0, 0.0, 0.0)
    body = Link("gripper_base")
    body.add(GREY, hull(disc("z", o, 0.0, 0.012, 0.032, 0.001)))
    body.add(GREY, hull(box((-0.03, 0.03), (-0.07, 0.07), (0.012, GRIPPER_BODY_TOP), 0.005)))
    body.add(ALU, hull(box((-0.022, 0.022), (-0.072, 0.072), (0.03, 0.05), 0.002)))  # guide rail
    pad_lo = TCP_OFFSET - rm.FINGER_PAD_LENGTH / 2 - GRIPPER_BODY_TOP
    tip = FINGER_TIP - GRIPPER_BODY_TOP
    fingers = []
    for name, side in (("gripper_finger_left_link", 1.0), ("gripper_finger_right_link", -1.0)):
        finger = Link(name)
        ys = lambda a, b, side=side: (side * a, side * b)  # noqa: E731
        finger.add(ALU, hull(box((-0.02, 0.02), ys(0.0, 0.03), (0.0, 0.016), 0.002)))
        finger.add(
            ALU,
            hull(
                box((-0.012, 0.012), ys(0.004, 0.018), (0.012, 0.03), 0.002),
                box((-0.011, 0.011), ys(0.004, 0.014), (tip - 0.006, tip), 0.002),
            ),
        )
        finger.add(GREY, hull(box((-0.011, 0.011), ys(0.0, 0.0045), (pad_lo, tip - 0.001), 0.001)))
        fingers.append(finger)
    return [body, *fingers]


# --------------------------------------------------------------------------- URDF text
def _num(x: float) -> str:
    """Exact decimal text of a float (round-trips), with -0 written as 0."""
    x = float(x)
    return "0" if x == 0.0 else repr(x)


def _geo(x: float) -> str:
    """Geometry size text, micrometre resolution."""
    return _num(round(float(x), 6))


def _xyz(v: Sequence[float], fmt=_num) -> str:
    return " ".join(fmt(c) for c in v)


def _visuals(link: Link, mesh_dir: str) -> list[str]:
    lines = []
    for material in link.meshes():
        name = f"{link.name}_{_SHORT[material]}"
        lines += [
            f'    <visual name="{name}">',
            '      <origin xyz="0 0 0" rpy="0 0 0"/>',
            f'      <geometry><mesh filename="{mesh_dir}/{name}.stl"/></geometry>',
            f'      <material name="{material}"/>',
            "    </visual>",
        ]
    box_ = link.collision_box()
    if box_ is not None:
        centre, size = box_
        lines += [
            "    <collision>",
            f'      <origin xyz="{_xyz(centre, _geo)}" rpy="0 0 0"/>',
            f'      <geometry><box size="{_xyz(size, _geo)}"/></geometry>',
            "    </collision>",
        ]
    return lines


def _joint(
    name: str,
    kind: str,
    parent: str,
    child: str,
    xyz: Sequence[float] = (0.0, 0.0, 0.0),
    rpy: Sequence[float] = (0.0, 0.0, 0.0),
    axis: Sequence[float] | None = None,
    limit: tuple[float, float, float] | None = None,
    mimic: str | None = None,
) -> list[str]:
    lines = [
        f'  <joint name="{name}" type="{kind}">',
        f'    <parent link="{parent}"/>',
        f'    <child link="{child}"/>',
        f'    <origin xyz="{_xyz(xyz)}" rpy="{_xyz(rpy)}"/>',
    ]
    if axis is not None:
        lines.append(f'    <axis xyz="{_xyz(axis)}"/>')
    if limit is not None:
        lo, hi, vel = limit
        # effort is required by the format; joint torques are not modelled here
        lines.append(
            f'    <limit lower="{_num(lo)}" upper="{_num(hi)}" effort="0" velocity="{_num(vel)}"/>'
        )
    if mimic is not None:
        lines.append(f'    <mimic joint="{mimic}" multiplier="1" offset="0"/>')
    lines.append("  </joint>")
    return lines


def urdf_text(model: KinematicParams, links: dict[str, Link], mesh_dir: str) -> str:
    """The URDF of ``model`` with the given link visuals (meshes under ``mesh_dir``)."""
    m = model
    lim, vel = m.limits, m.velocities
    out = [
        '<?xml version="1.0"?>',
        f"<!-- Generated by urdf/kr6/make_kr6.py from vrcatch_web.kinematics.MODELS[{m.name!r}].",
        "     Do not edit by hand: change the parameters and re-run the script. -->",
        f'<robot name="{m.name}">',
    ]
    for material, rgba in COLOURS.items():
        out.append(f'  <material name="{material}"><color rgba="{_xyz(rgba)}"/></material>')
    order = [
        "base_link",
        "link_1",
        "link_2",
        "link_3",
        "link_4",
        "link_5",
        "link_6",
        "flange",
        "tool0",
        "gripper_base",
        "gripper_finger_left_link",
        "gripper_finger_right_link",
        "tcp",
    ]
    for name in order:
        body = _visuals(links[name], mesh_dir) if name in links else []
        if body:
            out += [f'  <link name="{name}">', *body, "  </link>"]
        else:
            out.append(f'  <link name="{name}"/>')
    chain = [
        ((0.0, 0.0, m.base_height), (0.0, 0.0, -1.0)),
        ((m.shoulder_offset, 0.0, 0.0), (0.0, 1.0, 0.0)),
        ((m.upper_arm, 0.0, 0.0), (0.0, 1.0, 0.0)),
        ((0.0, 0.0, m.elbow_offset), (-1.0, 0.0, 0.0)),
        ((m.forearm, 0.0, 0.0), (0.0, 1.0, 0.0)),
        ((m.wrist_to_flange, 0.0, 0.0), (-1.0, 0.0, 0.0)),
    ]
    parents = ["base_link", "link_1", "link_2", "link_3", "link_4", "link_5", "link_6"]
    for i, (xyz, axis) in enumerate(chain):
        out += _joint(
            rm.ARM_JOINTS[i],
            "revolute",
            parents[i],
            parents[i + 1],
            xyz=xyz,
            axis=axis,
            limit=(lim[i, 0], lim[i, 1], vel[i]),
        )
    out += _joint("joint_a6-flange", "fixed", "link_6", "flange")
    out += _joint("flange-tool0", "fixed", "flange", "tool0", rpy=(0.0, np.pi / 2, 0.0))
    out += _joint("tool0-gripper_base", "fixed", "tool0", "gripper_base")
    finger_limit = (rm.GRIPPER_CLOSED, rm.GRIPPER_OPEN, rm.GRIPPER_SPEED)
    out += _joint(
        rm.GRIPPER_JOINT,
        "prismatic",
        "gripper_base",
        "gripper_finger_left_link",
        xyz=(0.0, 0.0, GRIPPER_BODY_TOP),
        axis=(0.0, 1.0, 0.0),
        limit=finger_limit,
    )
    out += _joint(
        rm.GRIPPER_MIMIC_JOINT,
        "prismatic",
        "gripper_base",
        "gripper_finger_right_link",
        xyz=(0.0, 0.0, GRIPPER_BODY_TOP),
        axis=(0.0, -1.0, 0.0),
        limit=finger_limit,
        mimic=rm.GRIPPER_JOINT,
    )
    out += _joint("tool0-tcp", "fixed", "tool0", rm.TCP_LINK, xyz=(0.0, 0.0, TCP_OFFSET))
    out.append("</robot>")
    return "\n".join(out) + "\n"


# --------------------------------------------------------------------------- writing
def write_model(model_name: str, out_dir: Path) -> list[Path]:
    """Write ``out_dir/<urdf file>`` and ``out_dir/meshes/<model>/*.stl``; return the paths."""
    model = MODELS[model_name]
    links = {link.name: link for link in (*arm_links(model), *gripper_links())}
    mesh_rel = f"meshes/{model_name}"
    mesh_dir = out_dir / mesh_rel
    mesh_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for link in links.values():
        for material, mesh in link.meshes().items():
            path = mesh_dir / f"{link.name}_{_SHORT[material]}.stl"
            path.write_bytes(trimesh.exchange.stl.export_stl(mesh))
            written.append(path)
    urdf_path = out_dir / rm.URDF_FILES[model_name]
    urdf_path.write_text(urdf_text(model, links, mesh_rel), encoding="utf-8")
    written.append(urdf_path)
    return written


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=HERE, help="output folder (default: here)")
    parser.add_argument(
        "--model", choices=sorted(rm.URDF_FILES), action="append", help="default: every model"
    )
    args = parser.parse_args(argv)
    for name in args.model or list(rm.URDF_FILES):
        paths = write_model(name, args.out)
        print(f"{name}: wrote {len(paths)} files, {rm.URDF_FILES[name]} in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
