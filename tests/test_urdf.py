"""The generated KR6 URDF agrees with the kinematics, loads cleanly, regenerates identically and
renders in viser (a live server, and headless Chromium for the browser test)."""

from __future__ import annotations

import importlib.util
import logging
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yourdfpy
from helpers import BROWSER_WAIT

from vrcatch_web import kinematics as kin
from vrcatch_web import robot_model as rm
from vrcatch_web.app.browser import free_port

REPO = Path(__file__).resolve().parents[1]
GENERATOR = REPO / "urdf" / "kr6" / "make_kr6.py"


def _load_script(path: Path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[path.stem] = module
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def kinematic_urdf() -> yourdfpy.URDF:
    """The default URDF without meshes: fast FK."""
    return rm.load_urdf(load_meshes=False)


def _random_q(rng: np.random.Generator, n: int, model=kin.DEFAULT_MODEL) -> np.ndarray:
    lim = model.limits
    return rng.uniform(lim[:, 0], lim[:, 1], size=(n, 6))


def _frame(urdf: yourdfpy.URDF, q: np.ndarray, frame: str, gripper: float = rm.GRIPPER_OPEN):
    urdf.update_cfg(np.append(q, gripper))
    return urdf.get_transform(frame, "base_link")


# --------------------------------------------------------------------------- kinematics
def test_tool0_matches_fk_at_1000_random_configurations(kinematic_urdf):
    qs = _random_q(np.random.default_rng(1), 1000)
    ours = kin.fk(qs)
    theirs = np.stack([_frame(kinematic_urdf, q, rm.TOOL0_LINK) for q in qs])
    assert np.max(np.abs(theirs - ours)) < 1e-9


def test_tcp_frame_matches_fk_tcp(kinematic_urdf):
    qs = _random_q(np.random.default_rng(2), 300)
    ours = kin.fk_tcp(qs)
    theirs = np.stack([_frame(kinematic_urdf, q, rm.TCP_LINK) for q in qs])
    assert np.max(np.abs(theirs - ours)) < 1e-9
    # and the tcp sits TCP_OFFSET out of the flange along tool0's z
    tool0 = kinematic_urdf.get_transform(rm.TCP_LINK, rm.TOOL0_LINK)
    np.testing.assert_allclose(tool0[:3, 3], [0.0, 0.0, kin.TCP_OFFSET], atol=1e-15)


def test_reference_check_values(kinematic_urdf):
    """The reference's tool0 positions, straight from the URDF."""
    cases = [
        ((0, 0, 0, 0, 0, 0), (0.980, 0.0, 0.435)),
        ((0, -np.pi / 2, np.pi / 2, 0, 0, 0), (0.525, 0.0, 0.890)),
        ((0, -np.pi / 2, 0, 0, 0, 0), (-0.010, 0.0, 1.355)),
    ]
    for q, position in cases:
        pose = _frame(kinematic_urdf, np.array(q, dtype=float), rm.TOOL0_LINK)
        np.testing.assert_allclose(pose[:3, 3], position, atol=1e-12)


def test_limits_and_velocities_match_kinematics(kinematic_urdf):
    joints = kinematic_urdf.joint_map
    for i, name in enumerate(rm.ARM_JOINTS):
        joint = joints[name]
        assert joint.type == "revolute"
        assert joint.limit.lower == kin.JOINT_LIMITS[i, 0]
        assert joint.limit.upper == kin.JOINT_LIMITS[i, 1]
        assert joint.limit.velocity == kin.VELOCITY_LIMITS[i]
    axes = [joints[name].axis for name in rm.ARM_JOINTS]
    expected = [(0, 0, -1), (0, 1, 0), (0, 1, 0), (-1, 0, 0), (0, 1, 0), (-1, 0, 0)]
    np.testing.assert_array_equal(axes, expected)


def test_configuration_order_is_what_yourdfpy_expects(kinematic_urdf):
    assert tuple(kinematic_urdf.actuated_joint_names) == rm.CONFIG_JOINTS
    left = kinematic_urdf.joint_map[rm.GRIPPER_JOINT]
    right = kinematic_urdf.joint_map[rm.GRIPPER_MIMIC_JOINT]
    assert left.type == right.type == "prismatic"
    assert (left.limit.lower, left.limit.upper) == (rm.GRIPPER_CLOSED, rm.GRIPPER_OPEN)
    assert right.mimic.joint == rm.GRIPPER_JOINT and right.mimic.multiplier == 1.0


@pytest.mark.parametrize("finger", [rm.GRIPPER_CLOSED, 0.02, rm.GRIPPER_OPEN])
def test_fingers_open_symmetrically_about_the_tcp(kinematic_urdf, finger):
    """The pads' inner faces lie +-finger from the grasp centre along tool0's y."""
    kinematic_urdf.update_cfg(np.append(kin.HOME_Q, finger))
    left = kinematic_urdf.get_transform("gripper_finger_left_link", rm.TCP_LINK)[:3, 3]
    right = kinematic_urdf.get_transform("gripper_finger_right_link", rm.TCP_LINK)[:3, 3]
    np.testing.assert_allclose(left[:2], [0.0, finger], atol=1e-12)
    np.testing.assert_allclose(right[:2], [0.0, -finger], atol=1e-12)
    assert left[2] == pytest.approx(right[2])
    assert left[2] < 0.0  # finger roots are behind the tcp, on the gripper body


@pytest.mark.parametrize("name", sorted(rm.URDF_FILES))
def test_every_variant_matches_its_model(name):
    model = kin.MODELS[name]
    urdf = rm.load_urdf(rm.urdf_path(name))  # meshes too: every variant loads cleanly
    qs = _random_q(np.random.default_rng(3), 200, model)
    theirs = np.stack([_frame(urdf, q, rm.TOOL0_LINK) for q in qs])
    assert np.max(np.abs(theirs - kin.fk(qs, model))) < 1e-9


# --------------------------------------------------------------------------- loading and looks
@pytest.mark.parametrize("collision", [False, True])
def test_loads_with_no_warnings(caplog, collision):
    """yourdfpy's own loader (as ViserUrdf calls it for a path), visuals and collision boxes."""
    caplog.set_level(logging.DEBUG)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        urdf = yourdfpy.URDF.load(
            str(rm.URDF_PATH),
            build_scene_graph=True,
            load_meshes=True,
            build_collision_scene_graph=collision,
            load_collision_meshes=collision,
            force_collision_mesh=False,  # True goes through a deprecated trimesh call
        )
    bad = [r for r in caplog.records if r.levelno >= logging.WARNING]
    assert not bad, [r.getMessage() for r in bad]
    assert urdf.validate()
    assert len(urdf.scene.geometry) == sum(len(link.visuals) for link in urdf.robot.links)
    if collision:
        assert len(urdf.collision_scene.geometry) == sum(
            len(link.collisions) for link in urdf.robot.links
        )
    rm.load_urdf(load_collision=collision)  # and our loader, which refuses any warning


def test_visuals_are_coloured_meshes_not_boxes():
    urdf = rm.load_urdf()
    colours = {tuple(int(255 * c) for c in m.color.rgba) for m in urdf.robot.materials}
    orange = (255, 102, 0, 255)
    assert orange in colours
    seen = set()
    for name, mesh in urdf.scene.geometry.items():
        colour = tuple(int(c) for c in mesh.visual.face_colors[0])
        assert np.all(mesh.visual.face_colors == colour), name  # one colour per visual
        assert colour in colours, (name, colour)
        assert mesh.is_watertight and mesh.volume > 0, name
        seen.add(colour)
    assert seen == colours
    for link in ("base_link", "link_1", "link_2", "link_3", "link_4", "link_5"):
        orange_part = urdf.scene.geometry[f"{link}_orange"]
        assert len(orange_part.faces) > 100, link  # cast housings, not boxes


def test_load_urdf_refuses_a_missing_mesh(tmp_path):
    text = rm.URDF_PATH.read_text().replace("link_3_orange.stl", "no_such_part.stl")
    broken = tmp_path / "broken.urdf"
    broken.write_text(text)
    (tmp_path / "meshes").symlink_to(rm.URDF_DIR / "meshes")
    with pytest.raises(ValueError, match=r"no_such_part\.stl"):
        rm.load_urdf(broken)


def test_load_urdf_is_not_refused_for_another_objects_unclosed_socket(monkeypatch):
    """The garbage collector may close some other object's socket while the URDF loads (a
    ResourceWarning, seen in the suite): that is no fault of the URDF.  A warning from the load
    itself still refuses it."""
    import gc
    import socket

    real_load = yourdfpy.URDF.load

    def load_while_a_socket_is_collected(*args, **kwargs):
        socket.socket()  # dropped unclosed: a ResourceWarning once collected
        gc.collect()
        return real_load(*args, **kwargs)

    monkeypatch.setattr(yourdfpy.URDF, "load", staticmethod(load_while_a_socket_is_collected))
    assert rm.load_urdf(load_meshes=False).robot.name

    def load_with_a_warning(*args, **kwargs):
        warnings.warn("a mesh looks odd", UserWarning, stacklevel=1)
        return real_load(*args, **kwargs)

    monkeypatch.setattr(yourdfpy.URDF, "load", staticmethod(load_with_a_warning))
    with pytest.raises(ValueError, match="a mesh looks odd"):
        rm.load_urdf(load_meshes=False)


def test_urdf_path_names_the_problem():
    with pytest.raises(ValueError, match="model must be one of"):
        rm.urdf_path("kr5_arc")
    with pytest.raises(FileNotFoundError, match=r"nowhere\.urdf"):
        rm.load_urdf("/nonexistent/nowhere.urdf")


def test_configuration_vector():
    q = np.arange(6) * 0.1
    np.testing.assert_array_equal(rm.configuration(q, True), [*q, rm.GRIPPER_CLOSED])
    np.testing.assert_array_equal(rm.configuration(q), [*q, rm.GRIPPER_OPEN])
    assert rm.configuration(q, gap=0.06)[-1] == pytest.approx(0.03)
    assert rm.configuration(q, gap=1.0)[-1] == rm.GRIPPER_OPEN
    assert rm.configuration(np.zeros((4, 3, 6)), True).shape == (4, 3, 7)
    with pytest.raises(ValueError, match="q must have shape"):
        rm.configuration(np.zeros(5))
    with pytest.raises(ValueError, match="q contains NaN"):
        rm.configuration([0, 0, np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match="gap"):
        rm.configuration(q, gap=float("inf"))


# --------------------------------------------------------------------------- the generator
def _generate(out: Path) -> None:
    subprocess.run([sys.executable, str(GENERATOR), "--out", str(out)], check=True, cwd=REPO)


def test_generator_is_deterministic_and_reproduces_the_committed_files(tmp_path):
    first, second = tmp_path / "a", tmp_path / "b"
    _generate(first)
    _generate(second)
    files = sorted(p.relative_to(first) for p in first.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(second) for p in second.rglob("*") if p.is_file())
    for rel in files:
        assert (first / rel).read_bytes() == (second / rel).read_bytes(), rel
    committed = rm.URDF_DIR
    for name in rm.URDF_FILES.values():
        assert (first / name).read_text() == (committed / name).read_text(), name
    # committed meshes: the same solids (compared geometrically, so a different qhull build that
    # orders facets differently does not fail the check, but any change of shape does)
    stls = [rel for rel in files if rel.suffix == ".stl"]
    assert stls and sorted(stls) == sorted(
        p.relative_to(committed) for p in (committed / "meshes").rglob("*.stl")
    )
    for rel in stls:
        new, old = trimesh.load(first / rel), trimesh.load(committed / rel)
        np.testing.assert_allclose(new.bounds, old.bounds, atol=1e-6, err_msg=str(rel))
        assert new.volume == pytest.approx(old.volume, rel=1e-5), rel
        assert new.area == pytest.approx(old.area, rel=1e-5), rel


# --------------------------------------------------------------------------- viser
def test_viser_urdf_loads_into_a_live_server():
    import viser
    from viser.extras import ViserUrdf

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        urdf = rm.load_urdf()
        robot = ViserUrdf(server, urdf, root_node_name="/robot")
        assert robot.get_actuated_joint_names() == rm.CONFIG_JOINTS
        limits = robot.get_actuated_joint_limits()
        assert limits[rm.GRIPPER_JOINT] == (rm.GRIPPER_CLOSED, rm.GRIPPER_OPEN)
        q = np.array([0.3, -1.2, 1.4, 0.5, 0.8, -0.4])
        robot.update_cfg(rm.configuration(q, True))
        # ViserUrdf posed the yourdfpy model it draws from: its tcp is where the kinematics say
        tcp = urdf.get_transform(rm.TCP_LINK, "base_link")
        np.testing.assert_allclose(tcp, kin.fk_tcp(q), atol=1e-9)
    finally:
        server.stop()


@pytest.mark.browser
@pytest.mark.timeout(1200)
def test_robot_renders_orange_and_grey_in_chromium(tmp_path):
    preview = _load_script(REPO / "urdf" / "kr6" / "render_preview.py")
    import matplotlib.image

    # (a loaded machine's Chromium is slow: each action and the settling get BROWSER_WAIT)
    path = preview.render(
        tmp_path / "robot.png", kin.HOME_Q, grip_closed=False, timeout=BROWSER_WAIT
    )
    rgb = matplotlib.image.imread(path)[..., :3] * 255.0
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    orange = (r > 150) & (g > 40) & (g < 170) & (b < 70) & (r - g > 70)
    dark = (r < 90) & (g < 90) & (b < 95) & (np.abs(r - b) < 25)
    assert orange.mean() > 0.01, f"only {orange.mean():.4f} of the view is KUKA orange"
    assert dark.mean() > 0.001, f"only {dark.mean():.4f} of the view is dark grey"
