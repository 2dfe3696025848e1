"""`colcon build` of ros_ws (colcon from PyPI) and the built executables exchanging messages."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from conftest import ROOT

BIN = Path(sys.executable).parent


def test_colcon_build_and_ros2_run_layout(tmp_path):
    build = subprocess.run(
        [str(BIN / "colcon"), "--log-base", str(tmp_path / "log"), "build",
         "--base-paths", str(ROOT / "ros_ws" / "src"), "--build-base", str(tmp_path / "build"),
         "--install-base", str(tmp_path / "install")],
        cwd=tmp_path, capture_output=True, text=True, timeout=600, check=False)
    assert build.returncode == 0, build.stdout + build.stderr
    plant = tmp_path / "install" / "awd_plant" / "lib" / "awd_plant" / "plant"
    ecu = tmp_path / "install" / "awd_ecu" / "lib" / "awd_ecu" / "ecu"
    assert plant.is_file() and ecu.is_file()  # where `ros2 run PKG EXE` looks
    share = tmp_path / "install" / "awd_plant" / "share" / "awd_plant"
    assert (share / "package.xml").is_file() and (share / "config" / "plant.yaml").is_file()
    site = [str(tmp_path / "install" / p / "lib" / f"python{sys.version_info.major}."
                f"{sys.version_info.minor}" / "site-packages") for p in ("awd_plant", "awd_ecu")]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(site),
           "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
           "ROS_DOMAIN_ID": str(100 + os.getpid() % 50)}
    ecu_proc = subprocess.Popen([str(ecu), "--ros-args", "--params-file",
                                 str(ROOT / "config" / "ecu.yaml")], env=env, cwd=tmp_path,
                                stderr=subprocess.PIPE, text=True)
    try:
        run = subprocess.run([str(plant), "--ros-args", "--params-file",
                              str(share / "config" / "plant.yaml"), "-p", "duration:=0.3"],
                             env=env, cwd=tmp_path, capture_output=True, text=True,
                             timeout=120, check=False)
    finally:
        ecu_proc.terminate()
        ecu_proc.communicate(timeout=30)
    assert run.returncode == 0, run.stderr
    assert "plant: 30 frames" in run.stderr
    # the installed copy, not the source tree, ran
    check = subprocess.run([sys.executable, "-c", "import awd_plant.runner.paths as p; "
                            "print(p.__file__); print(p.config_dir())"], env=env,
                           capture_output=True, text=True, check=True, cwd=tmp_path)
    assert str(tmp_path / "install") in check.stdout.splitlines()[0]
    assert check.stdout.splitlines()[1].endswith("share/awd_plant/config")


def test_pip_install_ships_the_ros2_run_layout(tmp_path):
    """A (non-editable) pip install into a prefix puts lib/<pkg>/<exe> wrappers and the ament
    package markers there, beside bin/<exe>."""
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
    for pkg, exe in (("awd_plant", "plant"), ("awd_ecu", "ecu")):
        wrapper = prefix / "lib" / pkg / exe
        assert wrapper.is_file() and os.access(wrapper, os.X_OK)
        assert (prefix / "bin" / exe).is_file()
        assert (prefix / "share" / "ament_index" / "resource_index" / "packages" / pkg).is_file()
        assert (prefix / "share" / pkg / "package.xml").is_file()
