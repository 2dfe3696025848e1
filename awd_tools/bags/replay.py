"""Replay a bag to ROS 2 topics, as ``ros2 bag play --clock`` would.

Every recorded message of the selected topics is republished as recorded (the serialized CDR,
no decode), in log-time order, paced so that log time t goes out at wall time
t_wall = t_wall,0 + (t − t_0)/rate. ``/clock`` carries sim time: the recorded ``/clock``
messages when the bag has them and they are selected, otherwise one Clock per distinct log
time, sent just before that time's messages — either way a consumer's ``use_sim_time`` clock
equals the stamps of what it receives. QoS: reliable, keep-last 1000 (the contract's).
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from builtin_interfaces.msg import Time
from rclpy.context import Context
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from awd_plant.ros.executor import check_interrupted
from awd_plant.ros.topics import QOS

from .info import BagError, read_info

CLOCK = "/clock"


def message_class(type_name: str) -> Any:
    """``sensor_msgs/msg/JointState`` → the rclpy message class."""
    package, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


def replay(bag: str | Path, *, rate: float = 1.0, topics: list[str] | None = None,
           context: Context | None = None,
           progress: Callable[[float, float], None] | None = None,
           ready: Callable[[Node], None] | None = None) -> dict[str, int]:
    """Republish ``bag``; return {topic: messages sent}. ``ready(node)`` is called once the
    publishers exist (a test waits there for its subscribers)."""
    from rosbags.highlevel import AnyReader  # noqa: PLC0415

    if not rate > 0.0:
        raise ValueError(f"--rate: expected a number > 0, got {rate:g}")
    info = read_info(bag)
    if info.warning:
        raise BagError(f"{bag}: {info.warning}: replay needs a complete recording")
    recorded = {t.name: t.type for t in info.topics}
    chosen = topics or list(recorded)
    unknown = [t for t in chosen if t not in recorded]
    if unknown:
        raise BagError(f"{bag}: no topic {', '.join(unknown)}: expected one of "
                       f"{', '.join(recorded)}")
    synthetic_clock = CLOCK not in chosen
    node = Node("awd_replay", context=context)
    try:
        pubs = {name: node.create_publisher(message_class(recorded[name]), name, QOS)
                for name in chosen}
        clock = node.create_publisher(Clock, CLOCK, QOS) if synthetic_clock else None
        if ready is not None:
            ready(node)
        sent = dict.fromkeys(chosen, 0)
        if synthetic_clock:
            sent[CLOCK] = 0
        t0 = info.start
        wall0 = time.monotonic()
        last_clock = None
        with AnyReader([Path(bag)]) as reader:
            wanted = [c for c in reader.connections if c.topic in pubs]
            for conn, log_time, raw in reader.messages(connections=wanted):
                check_interrupted()
                delay = wall0 + (log_time * 1e-9 - t0) / rate - time.monotonic()
                if delay > 0.0:
                    time.sleep(delay)
                if clock is not None and log_time != last_clock:
                    clock.publish(Clock(clock=Time(sec=log_time // 10**9,
                                                   nanosec=log_time % 10**9)))
                    sent[CLOCK] += 1
                    last_clock = log_time
                pubs[conn.topic].publish(bytes(raw))
                sent[conn.topic] += 1
                if progress is not None and sum(sent.values()) % 1000 == 0:
                    progress(log_time * 1e-9, info.end)
        return sent
    finally:
        node.destroy_node()
