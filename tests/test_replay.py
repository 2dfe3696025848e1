"""`awd replay`: every recorded message republished, with /clock equal to the stamps, at
rate 1 and 10; a synthetic /clock when /clock is not among the replayed topics."""

from __future__ import annotations

import os
import signal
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

from awd_plant.ros.domain import reserved_domain
from awd_plant.ros.topics import QOS
from awd_tools.bags.info import read_info
from awd_tools.bags.replay import message_class, replay
from awd_tools.cli import main
from conftest import record

BIN = Path(sys.executable).parent


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    return record(tmp_path_factory.mktemp("replay") / "bag")


def _replay_and_count(bag, rate, topics=None, namespace="/"):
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
                                     namespace.rstrip("/") + name,
                                     lambda m, n=name: received[n].append(m), QOS)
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
        sent = replay(bag, rate=rate, topics=topics, context=ctx, ready=wait_for_subscribers,
                      namespace=namespace)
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


def test_a_namespaced_replay_publishes_under_the_namespace(bag):
    """`awd replay --namespace car1` feeds one car of several: /car1/<recorded name>."""
    topics = ["/sensors/wheel_speeds", "/clock"]
    info, sent, received, _ = _replay_and_count(bag, 10.0, topics, namespace="/car1")
    counts = {t.name: t.count for t in info.topics}
    assert sent == {name: counts[name] for name in topics}
    assert {n: len(received[n]) for n in topics} == sent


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


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_the_wait_between_messages_ends_at_a_signal(sig):
    """The replay's sleep (20 s here) ends within 0.1 s of SIGINT or SIGTERM."""
    from awd_plant.ros.executor import catch_signals  # noqa: PLC0415
    from awd_tools.bags.replay import sleep_interruptibly  # noqa: PLC0415

    previous = catch_signals()
    try:
        timer = threading.Timer(0.2, os.kill, (os.getpid(), sig))
        timer.start()
        start = time.monotonic()
        with pytest.raises(KeyboardInterrupt):
            sleep_interruptibly(20.0)
        assert time.monotonic() - start < 0.2 + 0.1
        timer.join()
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


def test_a_subscriber_started_before_awd_replay_receives_every_message(bag, monkeypatch):
    """The user's case: a node subscribed, then `awd replay` in its own process at rate 10.
    The player waits for the subscriber to be discovered before the first message and for the
    last ones to be acknowledged before it goes, so every message arrives."""
    topic = "/vehicle/wheel_states"
    count = {t.name: t.count for t in read_info(bag).topics}[topic]
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")  # the two processes meet
    with reserved_domain() as domain:
        ctx = Context()
        rclpy.init(context=ctx, args=[], domain_id=domain)
        received: list = []
        try:
            sink = Node("sink", context=ctx)
            sink.create_subscription(message_class("sensor_msgs/msg/JointState"), topic,
                                     received.append, QOS)
            executor = SingleThreadedExecutor(context=ctx)
            executor.add_node(sink)
            env = {**os.environ, "ROS_DOMAIN_ID": str(domain),
                   "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
            proc = subprocess.Popen([str(BIN / "awd"), "replay", str(bag), "--rate", "10",
                                     "--topics", topic], env=env, stdout=subprocess.PIPE,
                                    stderr=subprocess.PIPE, text=True)
            deadline = time.monotonic() + 60
            while proc.poll() is None and time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.01)
            for _ in range(100):  # what is still on its way
                executor.spin_once(timeout_sec=0.01)
            out, err = proc.communicate(timeout=10)
        finally:
            rclpy.shutdown(context=ctx)
    assert proc.returncode == 0, err
    assert len(received) == count, (len(received), count, out)


def test_replay_ends_within_a_second_of_ctrl_c_even_while_sleeping(bag):
    """At --rate 0.05 the 10 ms between frames are 0.2 s of sleep, and a second between
    /diagnostics 20 s: SIGINT ends the replay within 1 s (exit 130, one line), measured from
    the signal (SIGTERM takes the same path: the test above)."""
    sig = signal.SIGINT
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF"}
    proc = subprocess.Popen([str(BIN / "awd"), "replay", str(bag), "--rate", "0.05", "--wait", "0"],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(3.0)  # started and sleeping between messages
    assert proc.poll() is None
    sent = time.monotonic()
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=10)
    elapsed = time.monotonic() - sent
    assert proc.returncode == 130 and elapsed < 1.0, (elapsed, err)
    assert err.strip().splitlines() == ["interrupted: replay stopped"]


def test_replay_stays_on_this_machine_unless_told_otherwise(bag, monkeypatch, capsys):
    """`awd replay` confines DDS discovery to localhost by default (as `awd run`), and keeps
    the user's own choice."""
    monkeypatch.delenv("ROS_AUTOMATIC_DISCOVERY_RANGE", raising=False)
    monkeypatch.setenv("ROS_DOMAIN_ID", str(150 + os.getpid() % 50))  # nobody else's
    assert main(["replay", str(bag), "--rate", "1000", "--topics", "/clock", "--wait", "0"]) == 0
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "OFF")
    assert main(["replay", str(bag), "--rate", "1000", "--topics", "/clock", "--wait", "0"]) == 0
    assert os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "OFF"
    assert "/clock" in capsys.readouterr().out


def test_a_damaged_bag_is_replayed_up_to_its_last_good_chunk(tmp_path, capsys):
    """A bag with a chunk's bytes flipped: replayed up to the chunk before it, with the one
    warning line naming the chunk; nothing after it goes out."""
    bag = record(tmp_path / "bag", duration=4.5)  # three chunks
    (mcap,) = bag.glob("*.mcap")
    data = bytearray(mcap.read_bytes())
    data[len(data) // 2] ^= 0xFF  # in the second chunk's compressed data
    mcap.write_bytes(bytes(data))
    capsys.readouterr()
    assert main(["replay", str(bag), "--rate", "1000", "--topics", "/vehicle/wheel_states",
                 "--wait", "0"]) == 0
    captured = capsys.readouterr()
    (line,) = captured.err.splitlines()
    assert line.startswith(f"warning: {bag}: damaged after t = ") and "chunk 2 of 3" in line
    sent = dict(row.split() for row in captured.out.splitlines())
    assert 100 < int(sent["/vehicle/wheel_states"]) < 450
