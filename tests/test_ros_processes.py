"""The installed `plant` and `ecu` executables as separate processes over DDS on localhost."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from conftest import ROOT

BIN = Path(sys.executable).parent


def _env(domain: int) -> dict[str, str]:
    return {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
            "ROS_DOMAIN_ID": str(domain)}


def test_plant_and_ecu_processes_close_the_loop():
    env = _env(40 + os.getpid() % 50)
    ecu = subprocess.Popen([str(BIN / "ecu"), "--ros-args", "--params-file",
                            str(ROOT / "config" / "ecu.yaml")], env=env,
                           stderr=subprocess.PIPE, text=True)
    try:
        plant = subprocess.run(
            [str(BIN / "plant"), "--ros-args", "--params-file", str(ROOT / "config" / "plant.yaml"),
             "-p", "duration:=0.5"], env=env, capture_output=True, text=True, timeout=120,
            check=False)
    finally:
        ecu.terminate()
        _, ecu_err = ecu.communicate(timeout=30)
    assert plant.returncode == 0, plant.stderr
    assert "plant: 50 frames, 0.50 s of sim time" in plant.stderr
    assert ecu.returncode == 0, ecu_err
    assert "Traceback" not in ecu_err


def test_invalid_parameters_stop_the_nodes_with_a_message():
    env = _env(91)
    plant = subprocess.run([str(BIN / "plant"), "--ros-args", "-p", "control_period:=5.0"],
                           env=env, capture_output=True, text=True, timeout=60, check=False)
    assert plant.returncode == 2
    assert "parameter 'control_period': expected a number in [0.001, 1]" in plant.stderr
    ecu = subprocess.run([str(BIN / "ecu"), "--ros-args", "-p", "strategy:=magic"], env=env,
                         capture_output=True, text=True, timeout=60, check=False)
    assert ecu.returncode == 2
    assert ("parameter 'strategy': unknown ECU strategy 'magic': expected one of "
            "active_torque_bias, brake_yaw, fixed, haldex, passive, torque_vectoring") in ecu.stderr


def test_plant_times_out_when_the_ecu_dies_mid_run():
    """Lockstep: the ECU process is killed mid-run; the plant reports on /diagnostics and
    ends with a non-zero exit and a clear message instead of hanging."""
    import time  # noqa: PLC0415

    env = _env(10 + os.getpid() % 20)
    ecu = subprocess.Popen([str(BIN / "ecu"), "--ros-args", "--params-file",
                            str(ROOT / "config" / "ecu.yaml")], env=env,
                           stderr=subprocess.DEVNULL)
    plant = subprocess.Popen([str(BIN / "plant"), "--ros-args", "--params-file",
                              str(ROOT / "config" / "plant.yaml"), "-p", "duration:=600.0",
                              "-p", "lockstep_timeout:=1.0"], env=env,
                             stderr=subprocess.PIPE, text=True)
    try:
        time.sleep(3.0)  # well into the run
        ecu.kill()
        _, err = plant.communicate(timeout=60)
    finally:
        for proc in (ecu, plant):
            if proc.poll() is None:
                proc.kill()
    assert plant.returncode == 1
    assert "the ECU did not answer the frame at t =" in err
    assert "within 1 s" in err
