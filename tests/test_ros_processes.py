"""The installed `plant` and `ecu` executables as separate processes over DDS on localhost."""

from __future__ import annotations

import contextlib
import os
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from awd_plant.ros.domain import reserved_domain
from conftest import ROOT

BIN = Path(sys.executable).parent


@pytest.fixture
def env():
    """The environment of processes on a domain reserved for the test (domain.py)."""
    with reserved_domain() as domain:
        yield {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
               "ROS_DOMAIN_ID": str(domain)}


@contextlib.contextmanager
def plant_and_ecu(env: dict[str, str], plant_args: list[str],
                  ecu_args: tuple[str, ...] = ()) -> Iterator[tuple[subprocess.Popen,
                                                                    subprocess.Popen]]:
    """The ``plant`` and ``ecu`` processes with the shipped params files and these ROS
    arguments, their stderr piped (text); whichever still runs at the end is killed."""
    ecu = subprocess.Popen([str(BIN / "ecu"), "--ros-args", "--params-file",
                            str(ROOT / "config" / "ecu.yaml"), *ecu_args], env=env,
                           stderr=subprocess.PIPE, text=True)
    plant = subprocess.Popen([str(BIN / "plant"), "--ros-args", "--params-file",
                              str(ROOT / "config" / "plant.yaml"), *plant_args], env=env,
                             stderr=subprocess.PIPE, text=True)
    try:
        yield plant, ecu
    finally:
        for proc in (ecu, plant):
            if proc.poll() is None:
                proc.kill()


def test_plant_and_ecu_processes_close_the_loop(env):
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
    assert "has not announced" not in plant.stderr  # the ECU process announced its ends
    assert ecu.returncode == 0, ecu_err
    assert "Traceback" not in ecu_err


def test_invalid_parameters_stop_the_nodes_with_a_message(env):
    plant = subprocess.run([str(BIN / "plant"), "--ros-args", "-p", "control_period:=5.0"],
                           env=env, capture_output=True, text=True, timeout=60, check=False)
    assert plant.returncode == 2
    assert "parameter 'control_period': expected a number in [0.001, 1]" in plant.stderr
    ecu = subprocess.run([str(BIN / "ecu"), "--ros-args", "-p", "strategy:=magic"], env=env,
                         capture_output=True, text=True, timeout=60, check=False)
    assert ecu.returncode == 2
    assert ("parameter 'strategy': unknown ECU strategy 'magic': expected one of "
            "active_torque_bias, brake_yaw, fixed, haldex, passive, torque_vectoring") in ecu.stderr


def test_plant_times_out_when_the_ecu_dies_mid_run(env):
    """Lockstep: the ECU process is killed mid-run; the plant reports on /diagnostics and
    ends with a non-zero exit and a clear message instead of hanging."""
    with plant_and_ecu(env, ["-p", "duration:=600.0", "-p", "lockstep_timeout:=1.0"]) as (
            plant, ecu):
        first = plant.stderr.readline()
        assert first.startswith("plant: ECU found, running 60000 frames"), first
        time.sleep(0.5)  # into the run
        ecu.kill()
        _, err = plant.communicate(timeout=60)
    assert plant.returncode == 1
    assert "the ECU did not answer the frame at t =" in err
    assert "within 1 s" in err


@pytest.mark.parametrize(("node", "text", "expected"), [
    ("plant", "plant:\n  ros__parameters:\n    durtion: 3.0\n",
     "parameter 'durtion' is not a parameter of the plant: ignored; expected one of "),
    ("ecu", "ecu:\n  ros__parameters:\n    strategy: fixed\n    calibration.kp: 5.0\n",
     "parameter 'calibration.kp' is not a parameter of this ECU (strategy fixed): ignored"),
])
def test_a_parameter_the_node_does_not_have_is_warned_of(env, tmp_path, node, text, expected):
    """rclpy ignores an override of an undeclared parameter; the nodes say so (a typo, or a
    gain of another strategy), and start: a `/**:` section shared by both nodes is fine."""
    params = tmp_path / "params.yaml"
    params.write_text(text)
    proc = subprocess.Popen([str(BIN / node), "--ros-args", "--params-file", str(params)],
                            env=env, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stderr.readline()
        while line and expected not in line:
            line = proc.stderr.readline()
        assert expected in line and "[WARN]" in line
        assert proc.poll() is None  # it runs on
    finally:
        proc.terminate()
        proc.communicate(timeout=30)


@pytest.mark.parametrize(("node", "text", "expected"), [
    ("plant", "plant: [\n", "plant: the ROS arguments or parameter file: "),
    ("ecu", "ecu: [\n", "ecu: the ROS arguments or parameter file: "),
    ("plant", "plant:\n  ros__parameters:\n    duration: abc\n",
     "plant: parameter 'duration': expected a number in [0, 3600]"),
    ("plant", "plant:\n  ros__parameters:\n    scenario: 5\n",
     "plant: parameter 'scenario': expected a string"),
    ("ecu", "ecu:\n  ros__parameters:\n    period: -1.0\n",
     "ecu: parameter 'period': expected a number in [0, 1], got -1.0"),
    ("ecu", "ecu:\n  ros__parameters:\n    stale_wait: .nan\n",
     "ecu: parameter 'stale_wait': expected a number in [0.001, 1], got nan"),
    ("ecu", "ecu:\n  ros__parameters:\n    strategy: fixed\n    actuator_names: [haldex]\n"
            "    actuator_kinds: [pressure]\n    actuator_min: [0.0]\n"
            "    actuator_max: [4.0e+6]\n    fixed_values: [1.0e+12]\n",
     "ecu: parameter 'fixed_values': haldex = 1000000000000.0: expected NaN (none) or a value "
     "in [0, 4e+06]"),
    ("ecu", "ecu:\n  ros__parameters:\n    strategy: fixed\n    fixed_values: [1.0e+12]\n",
     "ecu: parameter 'fixed_values': expected one entry per actuator_names entry (NaN: none), "
     "got 1 for 0"),
    ("ecu", "ecu:\n  ros__parameters:\n    strategy: haldex\n    calibration: /nonexist.yaml\n",
     "ecu: parameter 'calibration': /nonexist.yaml: cannot read"),
    # a calibration made for another layout: its pack is commanded by 'haldex' there
    ("ecu", f"ecu:\n  ros__parameters:\n    strategy: haldex\n    calibration: "
            f"{ROOT / 'config' / 'ecu' / 'haldex.yaml'}\n    actuator_names: [CL]\n"
            f"    actuator_kinds: [pressure]\n    actuator_min: [0.0]\n"
            f"    actuator_max: [2.0e+6]\n",
     f"ecu: parameter 'calibration': {ROOT / 'config' / 'ecu' / 'haldex.yaml'}: field 'pack': "
     f"{ROOT / 'config' / 'ecu' / '..' / 'drivelines' / 'haldex.yaml'}#coupling is commanded "
     f"by actuator 'haldex' in its layout, but this ECU commands 'CL'"),
    ("plant", "plant:\n  ros__parameters:\n    sensors: bogus\n",
     "plant: parameter 'sensors': expected one of '', production, ideal"),
])
def test_a_bad_parameter_file_stops_the_node_with_one_line(env, tmp_path, node, text,
                                                          expected):
    params = tmp_path / "params.yaml"
    params.write_text(text)
    proc = subprocess.run([str(BIN / node), "--ros-args", "--params-file", str(params)],
                          env=env, capture_output=True, text=True, timeout=60, check=False)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    ours = [line for line in proc.stderr.splitlines() if line.startswith(f"{node}:")]
    assert len(ours) == 1 and ours[0].startswith(expected), proc.stderr


def test_the_ecu_process_dies_with_a_killed_awd_run(tmp_path):
    """SIGKILL of ``awd run --processes`` (no handler runs): its ECU child gets SIGTERM from
    the kernel (PR_SET_PDEATHSIG) and is gone within 1 s."""
    run = subprocess.Popen([str(BIN / "awd"), "run", "mu_transition", "--processes",
                            "--duration", "600", "--no-bag"], cwd=ROOT,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        children = Path(f"/proc/{run.pid}/task/{run.pid}/children")
        deadline = time.monotonic() + 60
        while not children.read_text().split():
            assert time.monotonic() < deadline, "no ECU process was started"
            time.sleep(0.05)
        ecu = int(children.read_text().split()[0])
        time.sleep(2.0)  # the run is under way
        run.kill()
        run.wait(timeout=10)
        killed = time.monotonic()
        while Path(f"/proc/{ecu}").exists() and _state(ecu) != "Z":
            assert time.monotonic() - killed < 1.0, "the ECU outlived its parent"
            time.sleep(0.01)
    finally:
        if run.poll() is None:
            run.kill()


def _state(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, IndexError):
        return "gone"


def test_an_ecu_of_your_own_that_does_not_announce_runs_after_a_warning(env, monkeypatch):
    """An ECU that answers every frame but never announces `ready` (written before the
    announcement existed): the standalone plant warns after its grace period and runs."""
    import threading  # noqa: PLC0415

    import rclpy  # noqa: PLC0415
    from rclpy.context import Context  # noqa: PLC0415
    from rclpy.executors import SingleThreadedExecutor  # noqa: PLC0415
    from rclpy.node import Node  # noqa: PLC0415
    from sensor_msgs.msg import FluidPressure, Imu, JointState  # noqa: PLC0415
    from std_msgs.msg import Header  # noqa: PLC0415

    from awd_plant.ros.topics import QOS  # noqa: PLC0415

    # this process's DDS must reach the plant's (the suite keeps it off: conftest.py)
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    ctx = Context()
    rclpy.init(context=ctx, args=[], domain_id=int(env["ROS_DOMAIN_ID"]))
    own = Node("own_ecu", context=ctx)
    command = own.create_publisher(FluidPressure, "ecu/haldex/pressure", QOS)
    ack = own.create_publisher(Header, "ecu/ack", QOS)

    def answer(msg: JointState) -> None:
        command.publish(FluidPressure(header=Header(stamp=msg.header.stamp),
                                      fluid_pressure=1e5))
        ack.publish(Header(stamp=msg.header.stamp, frame_id="own:1"))

    own.create_subscription(JointState, "sensors/wheel_speeds", answer, QOS)
    for topic, kind in (("sensors/imu", Imu), ("sensors/bus", JointState),
                        ("driver/inputs", JointState)):
        own.create_subscription(kind, topic, lambda m: None, QOS)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(own)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    try:
        plant = subprocess.run(
            [str(BIN / "plant"), "--ros-args", "--params-file", str(ROOT / "config" / "plant.yaml"),
             "-p", "duration:=0.2"], env={k: v for k, v in env.items()
                                          if k != "AWD_SESSION_KEY"},
            capture_output=True, text=True, timeout=120, check=False)
    finally:
        executor.shutdown()
        own.destroy_node()
        rclpy.shutdown(context=ctx)
        spinner.join(timeout=10)
    assert plant.returncode == 0, plant.stderr
    assert "has not announced that its subscriptions and publishers are matched" in plant.stderr
    assert "plant: 20 frames, 0.20 s of sim time, 20 commands received" in plant.stderr
