"""Isolation and authentic commands: concurrent runs never see each other, and a foreign
publisher's commands are refused (counted, reported) and change nothing."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure
from std_msgs.msg import Header

from awd_plant.ros import lockstep
from awd_plant.ros.domain import reserved_domain
from awd_plant.ros.lockstep import run_lockstep
from awd_plant.ros.recorder import BagRecorder
from awd_plant.ros.topics import QOS
from awd_plant.runner.config import load_scenario
from awd_plant.runner.direct import run_direct
from conftest import ROOT

BIN = Path(sys.executable).parent
RUN = ["mu_transition", "--layout", "haldex", "--ecu", "haldex", "--duration", "1.5"]
FORGED = 3.9e6  # Pa: what the attacker commands (the haldex ECU never asks this much here)


def _messages(bag: Path) -> dict[str, list[tuple[int, bytes]]]:
    """Every topic's (log time, raw CDR) but the diagnostics (their text holds wall-clock
    facts such as the refusal counts)."""
    out: dict[str, list[tuple[int, bytes]]] = {}
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        for conn, t, raw in reader.messages():
            if conn.topic != "/diagnostics":
                out.setdefault(conn.topic, []).append((t, bytes(raw)))
    return out


def _diagnostics(bag: Path) -> list[str]:
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        conns = [c for c in reader.connections if c.topic == "/diagnostics"]
        return [s.message for c, _, raw in reader.messages(connections=conns)
                for s in reader.deserialize(raw, c.msgtype).status]


def test_four_concurrent_runs_give_the_solo_runs_bags_exactly(tmp_path):
    """Two lockstep and two direct runs of the same scenario started together (so two
    lockstep at once, two direct at once, and lockstep beside direct) on one machine, in the
    user's one ROS domain: each bag's every message equals that of the same run made alone."""
    solo_lock, solo_direct = tmp_path / "solo_lock", tmp_path / "solo_direct"
    run_lockstep("mu_transition", layout="haldex", ecu="haldex", duration=1.5, out=solo_lock)
    run_direct(load_scenario("mu_transition"), layout="haldex", ecu="haldex", duration=1.5,
               recorder=BagRecorder(solo_direct))
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    env.pop("ROS_DOMAIN_ID", None)
    runs = {f"{transport}{i}": transport for transport in ("lockstep", "direct")
            for i in (1, 2)}
    procs = {name: subprocess.Popen([str(BIN / "awd"), "run", *RUN, "--transport", transport,
                                     "--out", str(tmp_path / name), "--json"],
                                    env=env, cwd=ROOT, stdout=subprocess.PIPE,
                                    stderr=subprocess.PIPE, text=True)
             for name, transport in runs.items()}
    for name, proc in procs.items():
        _, err = proc.communicate(timeout=240)
        assert proc.returncode == 0, (name, err)
    lock, direct = _messages(solo_lock), _messages(solo_direct)
    assert len(lock["/vehicle/wheel_states"]) == 150
    for name, transport in runs.items():
        reference = lock if transport == "lockstep" else direct
        assert _messages(tmp_path / name) == reference, name


class _Attacker:
    """A foreign node on the run's domain: for every frame (it reads /clock) it sends a
    haldex pressure command stamped with that frame and a made-up tag, one stamped 0, and an
    ack that says "no commands" — in a thread of its own, as another process would."""

    def __init__(self, domain: int) -> None:
        self.ctx = Context()
        rclpy.init(context=self.ctx, args=[], domain_id=domain)
        self.node = Node("intruder", context=self.ctx)
        self.pressure = self.node.create_publisher(FluidPressure, "/ecu/haldex/pressure", QOS)
        self.ack = self.node.create_publisher(Header, "/ecu/ack", QOS)
        self.node.create_subscription(Clock, "/clock", self._on_clock, QOS)
        self.sent = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _on_clock(self, msg: Clock) -> None:
        stamp = msg.clock
        self.pressure.publish(FluidPressure(header=Header(stamp=stamp, frame_id="0" * 16),
                                            fluid_pressure=FORGED))
        self.pressure.publish(FluidPressure(header=Header(), fluid_pressure=FORGED))
        self.ack.publish(Header(stamp=stamp, frame_id="haldex:0:" + "0" * 16))
        self.sent += 3

    def _spin(self) -> None:
        executor = SingleThreadedExecutor(context=self.ctx)
        executor.add_node(self.node)
        while not self._stop.is_set():
            executor.spin_once(timeout_sec=0.01)

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)
        self.node.destroy_node()
        rclpy.shutdown(context=self.ctx)


@pytest.mark.parametrize("transport", ["lockstep", "realtime"])
def test_a_foreign_publishers_commands_are_refused_reported_and_change_nothing(
        tmp_path, monkeypatch, transport):
    """0 accepted: in lockstep the bag equals the run made without the attacker, message for
    message; in real time every command in the bag (what the plant accepted) is the ECU's.
    Each refusal is on /diagnostics and counted in the run summary."""
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")  # another participant
    with reserved_domain() as domain:
        pass  # a free domain, which the run reserves again (the intruder takes no lock)
    attacker = _Attacker(domain)
    wait_for_ecu = lockstep.wait_for_ecu

    def wait_for_the_attacker_too(executor, plant, timeout, **kwargs):
        """The run starts once the intruder (another participant, found later than the
        ECU) reads its /clock and sends on its ack: a lockstep run of 1.5 s can be over in
        less time than that discovery takes."""
        wait_for_ecu(executor, plant, timeout, **kwargs)
        deadline = time.monotonic() + 10.0
        while (plant.pub["clock"].get_subscription_count() < 1
               or plant.ack_subscription.get_publisher_count() < 2):
            assert time.monotonic() < deadline, "the intruder was never matched"
            executor.spin_once(timeout_sec=0.01)

    monkeypatch.setattr(lockstep, "wait_for_ecu", wait_for_the_attacker_too)
    try:
        kpis = run_lockstep("mu_transition", layout="haldex", ecu="haldex", duration=1.5,
                            out=tmp_path / "attacked", transport=transport, domain=domain)
    finally:
        attacker.close()
    assert attacker.sent > 0
    assert kpis["foreign_messages"] > 0
    assert kpis["refused_commands"] == kpis["foreign_messages"]  # the ECU's were all in range
    refusals = [m for m in _diagnostics(tmp_path / "attacked")
                if m.startswith("refused a foreign message")]
    assert len(refusals) == kpis["foreign_messages"]
    attacked = _messages(tmp_path / "attacked")
    commands = [raw for _, raw in attacked["/ecu/haldex/pressure"]]
    assert commands, "the ECU's commands are recorded"
    if transport == "lockstep":
        monkeypatch.setattr(lockstep, "wait_for_ecu", wait_for_ecu)
        run_lockstep("mu_transition", layout="haldex", ecu="haldex", duration=1.5,
                     out=tmp_path / "alone")
        assert attacked == _messages(tmp_path / "alone")
    else:
        with AnyReader([tmp_path / "attacked"],
                       default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
            conns = [c for c in reader.connections if c.topic == "/ecu/haldex/pressure"]
            values = [reader.deserialize(raw, c.msgtype).fluid_pressure
                      for c, _, raw in reader.messages(connections=conns)]
        assert all(math.isfinite(v) and v != FORGED for v in values)
        assert kpis["frames"] == 150


def test_a_sensor_message_late_for_an_answered_frame_is_dropped_by_the_ecu(monkeypatch):
    """The wheel speeds of the frame at 0.30 s arrive after the next frame's: that frame was
    answered without them (stale_wait), so the ECU drops the late message (counted) instead of
    answering the old stamp a second time — which the plant would refuse as foreign."""
    from rclpy.serialization import deserialize_message  # noqa: PLC0415
    from sensor_msgs.msg import JointState  # noqa: PLC0415

    from awd_ecu.ros.node import EcuNode  # noqa: PLC0415
    from awd_plant.ros.node import PlantNode  # noqa: PLC0415

    original, held, ecus = PlantNode._publish, [], []

    def publish(self, key, msg):
        if key == "wheel_speed_sensors":
            stamp = deserialize_message(msg, JointState).header.stamp
            if (stamp.sec, stamp.nanosec) == (0, 300_000_000):
                held.append(msg)
                return
            original(self, key, msg)
            while held:  # after the next frame's
                original(self, key, held.pop())
            return
        original(self, key, msg)

    init = EcuNode.__init__

    def keep(self, *args, **kwargs):
        init(self, *args, **kwargs)
        ecus.append(self)

    monkeypatch.setattr(PlantNode, "_publish", publish)
    monkeypatch.setattr(EcuNode, "__init__", keep)
    kpis = run_lockstep("mu_transition", layout="haldex", ecu="haldex", duration=0.5)
    assert ecus[0].late == 1
    assert kpis["foreign_messages"] == 0 and kpis["frames"] == 50


def test_a_domain_held_by_a_run_is_refused_to_a_second_one():
    """``--domain N`` on purpose: while one run holds N, another run asking for N is refused
    (before: both ran on it and the first's bag held the second's frames)."""
    with reserved_domain() as domain, pytest.raises(ValueError, match=(
            f"domain {domain}: another awd run holds it now")):
        run_lockstep("coast_down", duration=0.1, domain=domain)
    kpis = run_lockstep("coast_down", duration=0.1, domain=domain)  # released: free again
    assert kpis["domain"] == domain and kpis["frames"] == 10
