"""The ECU's "ready" announcement (config/contract.yaml `ready`): DDS matches each pair of
endpoints at both ends, at different moments, and a message sent before its reader matched its
writer is lost (volatile durability); the plant sees only its own ends, so it sends no frame
before the ECU has announced that its ends are matched too. Without it, a loaded machine lost
the first frame now and then ("the ECU did not answer the frame at t = 0.010 s")."""

from __future__ import annotations

import time

from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import Header

from awd_ecu.ros import node as ecu_node
from awd_ecu.ros.node import EcuNode
from awd_plant.ros import node as plant_node
from awd_plant.ros.authentication import tag
from awd_plant.ros.contract import load_contract
from awd_plant.ros.node import PlantNode
from awd_plant.ros.topics import QOS
from awd_plant.runner.paths import config_dir


def _spin(executor, seconds: float, done=lambda: False) -> None:
    deadline = time.monotonic() + seconds
    while not done() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.01)


NAMESPACE = "/ready_test"


def _plant(ctx, key: str | None = None, namespace: str | None = None) -> PlantNode:
    return PlantNode(context=ctx, session_key=key, namespace=namespace, parameter_overrides=[
        Parameter("scenario", value="coast_down"), Parameter("layout", value="haldex")])


def test_the_ecus_constants_are_the_contracts():
    ready = load_contract()["ready"]
    assert (ready["word"], ready["period"]) == (ecu_node.READY, ecu_node.ANNOUNCE_PERIOD)


def test_the_ecu_announces_what_it_has_matched_and_is_silent_while_frames_come(ctx):
    # a namespace of its own: what earlier tests left on the domain is not this car's
    ecu = EcuNode(context=ctx, namespace=NAMESPACE, parameter_overrides=[
        Parameter("strategy", value="haldex"),
        Parameter("calibration", value=str(config_dir() / "ecu" / "haldex.yaml")),
        Parameter("actuator_names", value=["haldex"]),
        Parameter("actuator_kinds", value=["pressure"]),
        Parameter("actuator_min", value=[0.0]), Parameter("actuator_max", value=[2.0e6])])
    heard: list[str] = []
    listener = Node("listener", context=ctx, namespace=NAMESPACE)
    listener.create_subscription(Header, "ecu/ack", lambda m: heard.append(m.frame_id), QOS)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(ecu)
    executor.add_node(listener)
    _spin(executor, 5.0, lambda: len(heard) >= 2)
    # alone: no sensor publisher, and only the listener on the ack (not on the command)
    assert heard[-1] == "ready:0:0", heard
    plant = _plant(ctx, namespace=NAMESPACE)
    executor.add_node(plant)
    _spin(executor, 10.0, lambda: plant.ecu_ready)
    assert plant.ecu_ready and min(plant.ecu_sees) >= 1 and plant.foreign == 0
    # the timer's calls by hand: a sensor message just came (the plant is running), then
    # none for a period
    ecu._announcer.cancel()
    _spin(executor, 0.2)
    before = len(heard)
    ecu._last_input = time.monotonic()
    ecu._announce()
    _spin(executor, 0.2, lambda: len(heard) > before)
    assert len(heard) == before
    ecu._last_input -= ecu_node.ANNOUNCE_PERIOD
    ecu._announce()
    _spin(executor, 5.0, lambda: len(heard) > before)
    assert heard[before:] == ["ready:1:1"]
    for node in (plant, listener, ecu):
        node.destroy_node()


def test_the_ecu_announces_at_once_when_its_ends_are_matched(ctx):
    """Before the first frame, the moment all the ECU's ends are matched is announced at once
    (its 5 ms watch), not at the next of its announcements every ANNOUNCE_PERIOD: those
    cancelled here, the plant hears it all the same, and only once."""
    namespace = f"{NAMESPACE}_at_once"
    ecu = EcuNode(context=ctx, namespace=namespace, parameter_overrides=[
        Parameter("strategy", value="passive"), Parameter("actuator_names", value=["haldex"]),
        Parameter("actuator_kinds", value=["pressure"]),
        Parameter("actuator_min", value=[0.0]), Parameter("actuator_max", value=[2.0e6])])
    ecu._announcer.cancel()
    told: list[tuple[int, int]] = []
    tell = ecu._tell
    ecu._tell = lambda inputs, outputs: (told.append((inputs, outputs)), tell(inputs, outputs))
    plant = _plant(ctx, namespace=namespace)
    executor = SingleThreadedExecutor(context=ctx)
    for node in (ecu, plant):
        executor.add_node(node)
    _spin(executor, 10.0, lambda: plant.ecu_ready)
    _spin(executor, 0.2)
    assert plant.ecu_ready and plant.ecu_sees == (1, 1) and plant.foreign == 0
    assert told == [(1, 1)]
    for node in (plant, ecu):
        node.destroy_node()


def test_the_plant_sends_no_frame_before_the_ecu_has_announced_its_ends(ctx, monkeypatch,
                                                                          capsys):
    """A stand-in ECU matches every one of the plant's ends (it subscribes to each input and
    publishes each command and the ack) but announces nothing: the plant waits its grace
    period and starts warned (an ECU of your own, written before the announcement). An
    untagged announcement is foreign and does not count; the ECU's, tagged with the run's
    key, makes the plant start at once."""
    monkeypatch.setattr(plant_node, "READY_GRACE", 0.5)
    key = "ab" * 16
    plant = _plant(ctx, key=key)
    stand_in = Node("stand_in", context=ctx)
    for k in plant.contract["ecu_inputs"]:
        pub = plant.pub[k]
        stand_in.create_subscription(pub.msg_type, pub.topic_name, lambda m: None, QOS)
    for sub in plant.command_subscriptions.values():
        stand_in.create_publisher(sub.msg_type, sub.topic_name, QOS)
    ack_topic = plant.ack_subscription.topic_name
    ack = stand_in.create_publisher(Header, ack_topic, QOS)
    executor = SingleThreadedExecutor(context=ctx)
    executor.add_node(plant)
    executor.add_node(stand_in)
    start = time.monotonic()
    plant_node.wait_for_ecu(executor, plant, 10.0)
    assert time.monotonic() - start >= 0.5 and plant.tick_count == 0
    assert "has not announced that its subscriptions and publishers are matched" in \
        capsys.readouterr().err
    ack.publish(Header(frame_id="ready:1:1"))  # no tag: not the run's ECU
    _spin(executor, 5.0, lambda: plant.foreign > 0)
    assert plant.foreign == 1 and not plant.ecu_ready
    payload = "ready:1:1"
    ack.publish(Header(frame_id=f"{payload}:{tag(key.encode(), ack_topic, 0, 0, payload)}"))
    plant_node.wait_for_ecu(executor, plant, 10.0)
    assert plant.ecu_sees == (1, 1) and plant.foreign == 1
    assert "has not announced" not in capsys.readouterr().err
    for node in (plant, stand_in):
        node.destroy_node()
