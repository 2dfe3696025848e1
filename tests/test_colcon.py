"""`colcon build` of ros_ws (colcon from PyPI): the built executables exchange messages, and the
colcon build installs exactly the console scripts, ``awd.*`` entry points, strategies and
``awd`` commands of the pip install (both read pyproject.toml: ros_ws/src/awd_setup.py)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from importlib.metadata import distribution
from pathlib import Path

import pytest

from conftest import ROOT

BIN = Path(sys.executable).parent
PACKAGES = ("awd_plant", "awd_ecu", "awd_tools")
EXECUTABLES = {"awd_plant": "plant", "awd_ecu": "ecu", "awd_tools": "awd"}


def colcon_build(workspace: Path, *base_paths: Path) -> subprocess.CompletedProcess:
    """`colcon build` run in ``workspace`` (its build/, install/ and log/ there), over
    ``base_paths`` or, as a user would type it, the workspace itself."""
    paths = ["--base-paths", *map(str, base_paths)] if base_paths else []
    return subprocess.run([str(BIN / "colcon"), "build", *paths], cwd=workspace,
                          capture_output=True, text=True, timeout=600, check=False)


@pytest.fixture(scope="module")
def colcon(tmp_path_factory) -> Path:
    """The install base of a colcon build of ros_ws."""
    base = tmp_path_factory.mktemp("colcon")
    build = colcon_build(base, ROOT / "ros_ws" / "src")
    assert build.returncode == 0, build.stdout + build.stderr
    return base / "install"


def checkout_files() -> list[str]:
    """The repository's files as a clone has them (tracked, or new and not ignored)."""
    return subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"],
                          cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()


def test_colcon_builds_the_repository_cloned_into_another_workspace(tmp_path):
    """The README's way to use ros_ws from another workspace: the repository cloned into its
    src/; colcon finds the three packages under ros_ws/src (the top-level pyproject.toml is no
    colcon package) and the relative symlinks resolve inside the clone."""
    clone = tmp_path / "ws" / "src" / "awd_ecu_repo"
    for name in checkout_files():
        source = ROOT / name
        if source.is_symlink() or source.is_file():  # a deleted but still tracked file is skipped
            (clone / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, clone / name, follow_symlinks=False)
    build = colcon_build(tmp_path / "ws")
    assert build.returncode == 0, build.stdout + build.stderr
    install = tmp_path / "ws" / "install"
    assert sorted(p.name for p in install.iterdir() if p.is_dir()) == sorted(PACKAGES)
    for pkg, exe in EXECUTABLES.items():
        assert (install / pkg / "lib" / pkg / exe).is_file()
    config = clone / "config"
    share = install / "awd_plant" / "share" / "awd_plant" / "config"
    assert sorted(p.relative_to(config) for p in config.rglob("*.yaml")) == sorted(
        p.relative_to(share) for p in share.rglob("*.yaml"))
    run = subprocess.run([str(install / "awd_tools" / "lib" / "awd_tools" / "awd"), "layouts"],
                         env=colcon_env(install, 180), capture_output=True, text=True,
                         timeout=120, check=False, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert [line.split()[0] for line in run.stdout.splitlines()] == sorted(
        p.stem for p in (config / "drivelines").glob("*.yaml"))


@pytest.mark.parametrize(("follow", "expected"), [
    (False, "{ws}/src/awd_ecu/awd_ecu: expected the repository's awd_ecu/ at {top}/awd_ecu, "
            "got a dangling symlink"),
    (True, "{ws}/src/awd_ecu/setup.py: expected the repository's pyproject.toml at "
           "{top}/pyproject.toml, got no such file"),
], ids=["symlinks-copied", "symlinks-followed"])
def test_ros_ws_copied_alone_fails_with_one_line_saying_what_to_do(tmp_path, follow, expected):
    ws = tmp_path / "ros_ws"
    shutil.copytree(ROOT / "ros_ws", ws, symlinks=not follow,
                    ignore=shutil.ignore_patterns("build", "install", "log", "__pycache__"))
    build = colcon_build(ws)
    assert build.returncode != 0
    line = next((ln for ln in build.stderr.splitlines() if ln.startswith("error: ")), "")
    assert line == ("error: " + expected.format(ws=ws, top=tmp_path) + "; ros_ws/ builds only "
                    "inside a checkout of the awd-ecu repository (its sources are symlinks into "
                    "it): clone the whole repository into your workspace's src/"), build.stderr


def site_packages(install: Path) -> list[str]:
    version = f"python{sys.version_info.major}.{sys.version_info.minor}"
    return [str(install / p / "lib" / version / "site-packages") for p in PACKAGES]


def colcon_env(install: Path, domain: int) -> dict[str, str]:
    # the installed packages ahead of this venv's editable install (whose finder comes last)
    return {**os.environ, "PYTHONPATH": os.pathsep.join(site_packages(install)),
            "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
            "ROS_DOMAIN_ID": str(domain + os.getpid() % 50)}


def test_colcon_build_and_ros2_run_layout(colcon, tmp_path):
    for pkg, exe in EXECUTABLES.items():
        assert (colcon / pkg / "lib" / pkg / exe).is_file()  # where `ros2 run PKG EXE` looks
        assert (colcon / pkg / "share" / pkg / "package.xml").is_file()
    share = colcon / "awd_plant" / "share" / "awd_plant"
    assert (share / "config" / "plant.yaml").is_file()
    env = colcon_env(colcon, 100)
    # the haldex strategy, which a colcon build registering only passive and fixed refused
    ecu_proc = subprocess.Popen(
        [str(colcon / "awd_ecu" / "lib" / "awd_ecu" / "ecu"), "--ros-args", "--params-file",
         str(share / "config" / "ecu.yaml"), "-p", "strategy:=haldex",
         "-p", f"calibration:={share / 'config' / 'ecu' / 'haldex.yaml'}"],
        env=env, cwd=tmp_path, stderr=subprocess.PIPE, text=True)
    try:
        run = subprocess.run([str(colcon / "awd_plant" / "lib" / "awd_plant" / "plant"),
                              "--ros-args", "--params-file", str(share / "config" / "plant.yaml"),
                              "-p", "duration:=0.3", "-p", "ecu:=haldex"],
                             env=env, cwd=tmp_path, capture_output=True, text=True,
                             timeout=120, check=False)
    finally:
        ecu_proc.terminate()
        _, ecu_err = ecu_proc.communicate(timeout=30)
    assert run.returncode == 0, run.stderr + ecu_err
    assert "plant: 30 frames" in run.stderr
    # the installed copy, not the source tree, ran
    check = subprocess.run([sys.executable, "-c", "import awd_plant.runner.paths as p; "
                            "print(p.__file__); print(p.config_dir())"], env=env,
                           capture_output=True, text=True, check=True, cwd=tmp_path)
    assert str(colcon) in check.stdout.splitlines()[0]
    assert check.stdout.splitlines()[1].endswith("share/awd_plant/config")


LIST_ENTRY_POINTS = """
import json, sys
from importlib.metadata import entry_points
groups = ("console_scripts", "awd.strategies", "awd.ecu", "awd.ecu_node")
print(json.dumps([[ep.group, ep.name, ep.value, str(ep.dist.locate_file(""))]
                  for group in groups for ep in entry_points(group=group)
                  if group != "console_scripts" or ep.value.split(".")[0] in sys.argv[1:]]))
"""


def test_colcon_build_offers_what_the_pip_install_offers(colcon, tmp_path):
    env = colcon_env(colcon, 150)
    pip_eps = {(ep.group, ep.name, ep.value) for ep in distribution("awd-ecu").entry_points}
    seen = json.loads(subprocess.run(
        [sys.executable, "-c", LIST_ENTRY_POINTS, *PACKAGES], env=env, capture_output=True,
        text=True, check=True, cwd=tmp_path).stdout)
    # every awd.* entry point and console script of ours comes from the colcon install ...
    assert all(path.startswith(str(colcon)) for *_, path in seen), seen
    # ... and they are exactly the pip install's
    assert {(g, n, v) for g, n, v, _ in seen} == pip_eps
    assert {n for g, n, _ in pip_eps if g == "awd.strategies"} == {
        "passive", "fixed", "haldex", "active_torque_bias", "torque_vectoring", "brake_yaw"}
    # the ECU node offers the same strategies, the awd command the same commands
    args = {"ecu": ["--ros-args", "-p", "strategy:=magic"], "awd": ["--help"]}
    out = {}
    for pkg, exe in (("awd_ecu", "ecu"), ("awd_tools", "awd")):
        built = subprocess.run([str(colcon / pkg / "lib" / pkg / exe), *args[exe]], env=env,
                               capture_output=True, text=True, timeout=60, check=False,
                               cwd=tmp_path)
        pip = subprocess.run([str(BIN / exe), *args[exe]], capture_output=True, text=True,
                             timeout=60, check=False, cwd=tmp_path,
                             env={**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF"})
        assert (built.returncode, built.stdout, built.stderr) == (
            pip.returncode, pip.stdout, pip.stderr), exe
        out[exe] = pip
    assert out["ecu"].returncode == 2 and ("expected one of active_torque_bias, brake_yaw, "
                                           "fixed, haldex, passive, torque_vectoring"
                                           ) in out["ecu"].stderr
    assert out["awd"].returncode == 0
    for command in ("run", "rig", "layouts", "scenarios", "info", "analyze", "compare",
                    "regress", "replay"):
        assert f"    {command}" in out["awd"].stdout, command

def test_pip_install_ships_the_ros2_run_layout(tmp_path):
    """A (non-editable) pip install into a prefix puts lib/<pkg>/<exe> wrappers, the ament
    package markers and every config file there, beside bin/<exe>; the installed ``awd`` finds
    its data."""
    wheel = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w",
                            str(tmp_path / "dist"), str(ROOT)], capture_output=True, text=True,
                           timeout=600, check=False)
    assert wheel.returncode == 0, wheel.stderr
    prefix = tmp_path / "prefix"
    inst = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps",
                           "--ignore-installed",  # never touch this environment's install
                           "--prefix", str(prefix), *map(str, (tmp_path / "dist").glob("*.whl"))],
                          capture_output=True, text=True, timeout=600, check=False)
    assert inst.returncode == 0, inst.stderr
    for pkg, exe in EXECUTABLES.items():
        wrapper = prefix / "lib" / pkg / exe
        assert wrapper.is_file() and os.access(wrapper, os.X_OK)
        assert (prefix / "bin" / exe).is_file()
        assert (prefix / "share" / "ament_index" / "resource_index" / "packages" / pkg).is_file()
        assert (prefix / "share" / pkg / "package.xml").is_file()
    config = ROOT / "config"
    share = prefix / "share" / "awd_plant" / "config"
    assert sorted(p.relative_to(config) for p in config.rglob("*.yaml")) == sorted(
        p.relative_to(share) for p in share.rglob("*.yaml"))
    site = prefix / "lib" / f"python{sys.version_info.major}.{sys.version_info.minor}" / \
        "site-packages"
    env = {**os.environ, "PYTHONPATH": str(site), "ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF"}
    for command, folder in (("layouts", "drivelines"), ("scenarios", "scenarios")):
        run = subprocess.run([sys.executable, "-m", "awd_tools.cli", command], env=env,
                             capture_output=True, text=True, timeout=120, check=False,
                             cwd=tmp_path)
        assert run.returncode == 0, run.stderr
        listed = [line.split()[0] for line in run.stdout.splitlines()]
        assert listed == sorted(p.stem for p in (config / folder).glob("*.yaml"))
    where = subprocess.run([sys.executable, "-c", "import awd_plant.runner.paths as p; "
                            "print(p.__file__); print(p.config_dir())"], env=env,
                           capture_output=True, text=True, check=True, cwd=tmp_path)
    assert where.stdout.split() == [str(site / "awd_plant" / "runner" / "paths.py"), str(share)]
