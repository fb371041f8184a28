"""A wheel (``pip install .``, not editable) carries the robot: urdf/kr6's URDFs and meshes.

urdf/kr6/ lies outside the package; pyproject's data-files put it under the environment's
``share/vrcatch_web/``, and :func:`vrcatch_web.robot_model.find_urdf_dir` looks there when no
checkout holds it.  The wheel is built from a copy of the sources (a build writes ``build/``
and ``*.egg-info`` beside them), its data folder unpacked as an install prefix would hold it,
and every URDF loaded from there with all its meshes.  The wheel also carries every file the
WebXR page is served (the page, its scripts, the vendored modules and models).
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from vrcatch_web import robot_model

ROOT = Path(__file__).resolve().parent.parent


def test_find_urdf_dir_prefers_the_checkout_then_an_install_prefix(tmp_path: Path) -> None:
    checkout = tmp_path / "checkout" / "urdf" / "kr6"
    prefix = tmp_path / "prefix"
    installed = prefix.joinpath(*robot_model.INSTALLED_URDF_SUBDIR)
    # nothing anywhere: the checkout, so that urdf_path's error names its generator
    assert robot_model.find_urdf_dir(checkout, [prefix]) == checkout
    installed.mkdir(parents=True)
    (installed / "kr6.urdf").write_text("<robot/>")
    assert robot_model.find_urdf_dir(checkout, [tmp_path / "other", prefix]) == installed
    checkout.mkdir(parents=True)
    (checkout / "kr6.urdf").write_text("<robot/>")
    assert robot_model.find_urdf_dir(checkout, [prefix]) == checkout


def test_the_checkout_is_where_this_suite_finds_the_robot() -> None:
    assert robot_model.URDF_DIR == ROOT / "urdf" / "kr6"


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A wheel built (no build isolation: this environment's setuptools) from a copy of the
    sources the build reads."""
    src = tmp_path_factory.mktemp("src")
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, src / name)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    shutil.copytree(ROOT / "vrcatch_web", src / "vrcatch_web", ignore=ignore)
    shutil.copytree(ROOT / "urdf", src / "urdf", ignore=ignore)
    out = tmp_path_factory.mktemp("wheel")
    build = ["wheel", "--no-deps", "--no-build-isolation", "-q", "--wheel-dir", str(out)]
    done = subprocess.run(
        [sys.executable, "-m", "pip", *build, str(src)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    (built,) = out.glob("vrcatch_web-*.whl")
    return built


def test_the_wheel_installs_every_urdf_with_its_meshes(wheel: Path, tmp_path: Path) -> None:
    prefix = tmp_path / "prefix"
    with zipfile.ZipFile(wheel) as archive:
        data = [n for n in archive.namelist() if re.match(r"vrcatch_web-[^/]+\.data/data/", n)]
        assert data, "the wheel has no data folder"
        for name in data:  # as pip installs the data scheme: into the prefix itself
            target = prefix / name.split("/", 2)[2]
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(archive.read(name))
    folder = robot_model.find_urdf_dir(tmp_path / "no-checkout", [prefix])
    assert folder == prefix.joinpath(*robot_model.INSTALLED_URDF_SUBDIR)
    for file in robot_model.URDF_FILES.values():
        text = (folder / file).read_text()
        meshes = re.findall(r'filename="([^"]+)"', text)
        assert meshes and all((folder / m).is_file() for m in meshes), file
        urdf = robot_model.load_urdf(folder / file)  # refuses a missing mesh by name
        assert len(urdf.scene.geometry) == len(meshes), file  # every visual mesh drawn


def test_the_wheel_carries_every_file_the_webxr_page_is_served(wheel: Path) -> None:
    """An installed app serves its /xr page from the package: the page, its scripts and every
    vendored file it may load (modules, the input profiles' lists and models) are in it."""
    from vrcatch_web.app import xr_server

    package = ROOT / "vrcatch_web"
    page = xr_server.static_file("/xr")
    assert page is not None
    served = [page] + [
        path
        for path in xr_server.PAGE_DIR.rglob("*")
        if path.is_file() and xr_server.static_file(f"/xr/{path.relative_to(xr_server.PAGE_DIR)}")
    ]
    assert {".html", ".js", ".json", ".glb"} <= {p.suffix for p in served}
    with zipfile.ZipFile(wheel) as archive:
        names = set(archive.namelist())
    missing = [
        str(p.relative_to(ROOT))
        for p in served
        if p.relative_to(package.parent).as_posix() not in names
    ]
    assert not missing, missing
