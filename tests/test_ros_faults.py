"""Faults on the ROS path: SIGTERM mid-run, a refused command."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import FluidPressure, JointState
from std_msgs.msg import Header

from awd_plant.ros.node import PlantNode
from awd_plant.ros.topics import QOS
from conftest import ROOT

BIN = Path(sys.executable).parent


def test_sigterm_mid_run_leaves_a_complete_readable_bag(tmp_path):
    out = tmp_path / "bag"
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF"}
    # long enough (120 s of sim time, > 10 s of wall time) that SIGTERM lands mid-run
    proc = subprocess.Popen([str(BIN / "awd"), "run", "mu_transition", "--layout", "haldex",
                             "--duration", "120", "--out", str(out)], env=env, cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not (out / "metadata.yaml").exists() and not list(out.glob("*.mcap")):
        assert time.monotonic() < deadline, "the run did not start"
        time.sleep(0.05)
    time.sleep(1.5)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    assert (out / "metadata.yaml").is_file()
    with AnyReader([out], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        n = sum(1 for _ in reader.messages())
        assert n > 100
        for conn, _, raw in reader.messages():
            reader.deserialize(raw, conn.msgtype)


@pytest.fixture
def plant_and_sender():
    """A haldex plant node of ``scenario`` and a node publishing FluidPressure on ``topic``,
    matched, on one executor: ``make(scenario, topic) -> (plant, publisher, executor)``."""
    ctx = Context()
    rclpy.init(context=ctx, args=[])

    def make(scenario: str, topic: str):
        plant = PlantNode(context=ctx, parameter_overrides=[
            Parameter("scenario", value=scenario), Parameter("layout", value="haldex")])
        sender = Node("sender", context=ctx)
        pub = sender.create_publisher(FluidPressure, topic, QOS)
        executor = SingleThreadedExecutor(context=ctx)
        executor.add_node(plant)
        executor.add_node(sender)
        while pub.get_subscription_count() == 0:
            executor.spin_once(timeout_sec=0.01)
        return plant, pub, executor

    yield make
    rclpy.shutdown(context=ctx)


def _spin_until(executor, done) -> None:
    deadline = time.monotonic() + 10
    while not done() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.01)


def _answer_each_frame(plant, pub, executor, values) -> None:
    """Publish each value as the answer to a new frame (stamped with it), as an ECU does."""
    for value in values:
        plant.tick()
        seen = plant.commands_received.copy()
        pub.publish(FluidPressure(header=Header(stamp=_stamp(plant.car.time)),
                                  fluid_pressure=value))
        _spin_until(executor, lambda s=seen: plant.commands_received != s)


def _stamp(t: float):
    from awd_plant.ros.messages import stamp  # noqa: PLC0415

    return stamp(t)


def test_nan_and_out_of_range_commands_are_refused(plant_and_sender):
    plant, pub, executor = plant_and_sender("coast_down", "/ecu/haldex/pressure")
    applied = _applied_commands(plant)
    diagnostics = plant.published.get("diagnostics", 0)
    _answer_each_frame(plant, pub, executor, (2e5, math.nan, 9e9, -1.0))
    plant.tick()
    assert plant.refused == 3 and plant.foreign == 0
    assert applied == [("haldex", 2e5)]  # the refused ones never reach the car: 2e5 stays
    # one per refused command, and the 1 Hz "running" status of the first frame
    assert plant.published["diagnostics"] - diagnostics == 3 + 1


def test_wheel_brake_commands_reach_the_brakes_and_are_range_checked(plant_and_sender):
    """/ecu/brake_<wheel>/pressure: an in-range command applies at the next tick through the
    hydraulics; NaN and a pressure above the wheel's p_max are refused with a diagnostic."""
    plant, pub, executor = plant_and_sender("tight_turn", "/ecu/brake_rl/pressure")
    p_max = plant.car.brake_actuators["brake_rl"].maximum
    diagnostics = plant.published.get("diagnostics", 0)
    _answer_each_frame(plant, pub, executor, (math.nan, 1.01 * p_max, 1.5e6))
    assert plant.refused == 2 and plant.pending == {"brake_rl": 1.5e6}
    assert plant.published["diagnostics"] - diagnostics == 2 + 1  # + the first "running"
    for _ in range(30):  # 0.3 s: the line pressure settles (τ = 20 ms)
        plant.tick()
    assert plant.car.brake_pressures[2] == pytest.approx(1.5e6, rel=1e-3)
    assert plant.car.brake_pressures[3] == 0.0


def test_commands_that_answer_no_frame_of_this_plant_are_refused_as_foreign(plant_and_sender):
    """Stamp 0 (before any frame), an older frame in lockstep, a second answer to the same
    frame: each refused, counted as foreign, reported on /diagnostics; none reaches the car."""
    plant, pub, executor = plant_and_sender("coast_down", "/ecu/haldex/pressure")
    pub.publish(FluidPressure(header=Header(), fluid_pressure=3e6))  # stamp 0
    _spin_until(executor, lambda: plant.foreign >= 1)
    plant.tick()
    old = _stamp(plant.car.time)
    plant.tick()
    pub.publish(FluidPressure(header=Header(stamp=old), fluid_pressure=3e6))  # frame k - 1
    _spin_until(executor, lambda: plant.foreign >= 2)
    _answer_each_frame(plant, pub, executor, ())
    now = _stamp(plant.car.time)
    pub.publish(FluidPressure(header=Header(stamp=now), fluid_pressure=1e5))
    pub.publish(FluidPressure(header=Header(stamp=now), fluid_pressure=3e6))  # a second one
    _spin_until(executor, lambda: plant.foreign >= 3)
    applied = _applied_commands(plant)
    plant.tick()
    assert plant.foreign == 3 and plant.refused == 3
    assert applied == [("haldex", 1e5)]
    assert plant.commands_received == {"haldex": 1}


def _applied_commands(plant) -> list[tuple[str, float]]:
    """What reaches the car from now on: (actuator, value) in order."""
    applied = []
    command = plant.car.command

    def log(name, value):
        applied.append((name, value))
        command(name, value)

    plant.car.command = log
    return applied


def _haldex_run_with_wheel_states(tmp_path, monkeypatch, tamper):
    """A 1 s lockstep mu_transition haldex run whose /sensors/wheel_speeds messages (what the
    ECU reads of the wheels) pass
    through ``tamper(t, msg)`` (it returns the message to publish, or None to drop it);
    returns the pressure commands [(t, Pa)] and the ECU's statuses [(t, level, message,
    values)] from the bag."""
    from awd_plant.ros.lockstep import run_lockstep  # noqa: PLC0415

    original = PlantNode._publish

    def publish(self, key, msg):
        if key == "wheel_speed_sensors":  # the node publishes serialized frames: decode to tamper
            msg = tamper(self.car.time, deserialize_message(msg, JointState))
        if msg is not None:
            original(self, key, msg)

    monkeypatch.setattr(PlantNode, "_publish", publish)
    run_lockstep("mu_transition", layout="haldex", ecu="haldex", duration=1.0,
                 out=tmp_path / "bag")
    pressure, status = [], []
    with AnyReader([tmp_path / "bag"], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as r:
        for conn, t, raw in r.messages():
            msg = r.deserialize(raw, conn.msgtype)
            if conn.topic == "/ecu/haldex/pressure":
                pressure.append((t * 1e-9, msg.fluid_pressure))
            elif conn.topic == "/diagnostics":
                status += [(t * 1e-9, s.level, s.message, {v.key: v.value for v in s.values})
                           for s in msg.status if s.hardware_id == "awd_ecu"]
    return pressure, status


def test_stopped_wheel_states_ramp_the_command_to_safe_and_recover(tmp_path, monkeypatch):
    """/sensors/wheel_speeds stops from t = 0.3 s to 0.6 s: the pressure reaches 0 within
    200 ms of sim time, /diagnostics has an ERROR with code E101, and the command returns."""
    pressure, status = _haldex_run_with_wheel_states(
        tmp_path, monkeypatch, lambda t, msg: None if 0.3 < t < 0.6 else msg)
    errors = [(t, message) for t, level, message, _ in status if level == 2]
    before = [p for t, p in pressure if 0.2 <= t <= 0.3]
    assert min(before) > 1e5  # engaged on ice
    assert all(p == 0.0 for t, p in pressure if 0.5 <= t < 0.6)  # safe within 200 ms
    assert errors and errors[0][1].startswith("E101 stale wheel_speed_sensors")
    assert 0.3 < errors[0][0] < 0.4
    assert max(p for t, p in pressure if t >= 0.8) > 1e5  # recovered
    from awd_tools.bags.analysis import analyze  # noqa: PLC0415

    kpis = analyze(tmp_path / "bag").kpis
    assert kpis["error_statuses"] == len(errors) >= 1


def test_a_failed_wheel_speed_sensor_runs_degraded_on_its_axle_partner(tmp_path, monkeypatch):
    """wheel_fl reads 10 000 rad/s from t = 0.3 s to 0.6 s: /diagnostics reports WARN E107
    (degraded, never ERROR), the coupling stays engaged on ice, and the status returns to OK."""
    def failing(t, msg):
        if 0.3 < t < 0.6:
            msg.velocity = [1e4, *list(msg.velocity)[1:]]
        return msg

    pressure, status = _haldex_run_with_wheel_states(tmp_path, monkeypatch, failing)
    assert all(level != 2 for _, level, _, _ in status)
    warn = [(t, msg, values) for t, level, msg, values in status if level == 1]
    assert warn and 0.3 < warn[0][0] < 0.32
    assert warn[0][1].startswith("E107 implausible wheel_fl speed (10000.0 rad/s)")
    assert warn[0][2]["mode"] == "degraded"
    assert min(p for t, p in pressure if 0.35 <= t < 0.6) > 1e5  # still controlling
    last = status[-1]
    assert last[1] == 0 and last[3]["mode"] == "normal" and last[0] < 0.65
    from awd_tools.bags.analysis import analyze  # noqa: PLC0415

    kpis = analyze(tmp_path / "bag").kpis
    assert kpis["warn_statuses"] == len(warn) and kpis["error_statuses"] == 0
