"""`awd replay`: every recorded message republished, with /clock equal to the stamps, at
rate 1 and 10; a synthetic /clock when /clock is not among the replayed topics."""

from __future__ import annotations

import threading
import time

import pytest
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from awd_plant.ros.topics import QOS
from awd_tools.bags.info import read_info
from awd_tools.bags.replay import message_class, replay
from awd_tools.cli import main
from conftest import record


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    return record(tmp_path_factory.mktemp("replay") / "bag")


def _replay_and_count(bag, rate, topics=None):
    info = read_info(bag)
    types = {t.name: t.type for t in info.topics}
    listen = [*(topics or types), "/clock"]
    ctx = Context()
    rclpy.init(context=ctx, args=[])
    received: dict[str, list] = {name: [] for name in listen}
    try:
        sink = Node("sink", context=ctx)
        for name in set(listen):
            sink.create_subscription(message_class(types.get(name, "rosgraph_msgs/msg/Clock")),
                                     name, lambda m, n=name: received[n].append(m), QOS)
        executor = SingleThreadedExecutor(context=ctx)
        executor.add_node(sink)
        stop = threading.Event()
        spinner = threading.Thread(target=lambda: [executor.spin_once(timeout_sec=0.01)
                                                   for _ in iter(stop.is_set, True)])
        spinner.start()

        def wait_for_subscribers(node):
            deadline = time.monotonic() + 10
            pubs = node.publishers
            while any(p.get_subscription_count() == 0 for p in pubs):
                assert time.monotonic() < deadline, "the sink was not discovered"
                time.sleep(0.01)

        wall = time.monotonic()
        sent = replay(bag, rate=rate, topics=topics, context=ctx, ready=wait_for_subscribers)
        wall = time.monotonic() - wall
        deadline = time.monotonic() + 10
        while (any(len(received[n]) < c for n, c in sent.items())
               and time.monotonic() < deadline):
            time.sleep(0.01)
        stop.set()
        spinner.join()
    finally:
        rclpy.shutdown(context=ctx)
    return info, sent, received, wall


@pytest.mark.parametrize("rate", [1.0, 10.0])
def test_every_message_is_republished_with_a_consistent_clock(bag, rate):
    info, sent, received, wall = _replay_and_count(bag, rate)
    counts = {t.name: t.count for t in info.topics}
    assert sent == counts
    assert {n: len(m) for n, m in received.items()} == counts
    stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
              for m in received["/vehicle/wheel_states"]]
    clock = [m.clock.sec + m.clock.nanosec * 1e-9 for m in received["/clock"]]
    assert clock == pytest.approx(stamps, abs=1e-12)
    assert wall >= 0.99 * info.duration / rate  # paced, never ahead of the schedule


def test_a_synthetic_clock_when_clock_is_not_replayed(bag):
    _, sent, received, _ = _replay_and_count(bag, 10.0, topics=["/vehicle/wheel_states"])
    assert sent == {"/vehicle/wheel_states": 100, "/clock": 100}
    stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
              for m in received["/vehicle/wheel_states"]]
    clock = [m.clock.sec + m.clock.nanosec * 1e-9 for m in received["/clock"]]
    assert clock == pytest.approx(stamps, abs=1e-12)


def test_replay_errors(bag, capsys):
    assert main(["replay", str(bag), "--topics", "/nope"]) == 2
    assert "no topic /nope" in capsys.readouterr().err
    assert main(["replay", str(bag), "--rate", "0"]) == 2
    assert "--rate" in capsys.readouterr().err
