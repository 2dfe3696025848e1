"""Replay a bag to ROS 2 topics, as ``ros2 bag play --clock`` would.

Every recorded message of the selected topics is republished as recorded (the serialized CDR,
no decode), in log-time order, paced so that log time t goes out at wall time
t_wall = t_wall,0 + (t − t_0)/rate. ``/clock`` carries sim time: the recorded ``/clock``
messages when the bag has them and they are selected, otherwise one Clock per distinct log
time, sent just before that time's messages — either way a consumer's ``use_sim_time`` clock
equals the stamps of what it receives. QoS: reliable, keep-last 1000 (the contract's). The
recorded names (the contract's, as at the root: a bag of ``awd run --namespace car1`` has them
too) are published relative to the player's namespace (``awd replay --namespace car1``: on
``/car1/...``), as the run's nodes create them: at the root as recorded.

The bag is read by :mod:`.reading` (every chunk checked): a damaged or unfinished bag is
replayed up to its last good chunk, the caller printing the warning (``warning(text)``, before
the first message). Only CDR-encoded topics of message types installed here can be replayed.
The waits between messages are short slices, each checking for SIGINT/SIGTERM
(awd_plant.ros.executor.check_interrupted): a signal ends the replay within
:data:`SLICE` s at any rate.
"""

from __future__ import annotations

import importlib
import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from builtin_interfaces.msg import Time
from rclpy.context import Context
from rclpy.duration import Duration
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from awd_plant.ros.executor import check_interrupted
from awd_plant.ros.topics import QOS, relative

from .info import info_of
from .reading import BagError, messages, one_line, survey

CLOCK = "/clock"
SLICE = 0.05  # s: the longest sleep between two checks for a signal
SETTLE = 0.3  # s after the first subscriber is matched, for the others to match too
ACKED = 5.0  # s the last messages are given to be acknowledged before the node goes


def message_class(type_name: str) -> Any:
    """``sensor_msgs/msg/JointState`` → the rclpy message class."""
    package, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


def _publishable(type_name: str) -> Any | None:
    """The rclpy message class of a recorded type, None if it is not installed here."""
    parts = type_name.split("/")
    if len(parts) != 3 or parts[1] != "msg" or not all(p.isidentifier() for p in parts):
        return None
    try:
        return message_class(type_name)
    except (ImportError, AttributeError):
        return None


def _wait_for_subscribers(pubs: list[Any], wait: float) -> None:
    """Up to ``wait`` s for any publisher to match a subscriber, then :data:`SETTLE` s (within
    ``wait``) for the rest of a subscribing node's topics to match."""
    end = time.monotonic() + wait
    while time.monotonic() < end and not any(p.get_subscription_count() for p in pubs):
        sleep_interruptibly(min(SLICE, end - time.monotonic()))
    if any(p.get_subscription_count() for p in pubs):
        sleep_interruptibly(min(SETTLE, end - time.monotonic()))


def sleep_interruptibly(seconds: float) -> None:
    """Sleep ``seconds`` in slices of at most :data:`SLICE`, raising KeyboardInterrupt as soon
    as SIGINT or SIGTERM arrived (:func:`check_interrupted`)."""
    end = time.monotonic() + seconds
    while True:
        check_interrupted()
        left = end - time.monotonic()
        if left <= 0.0:
            return
        time.sleep(min(left, SLICE))


def replay(bag: str | Path, *, rate: float = 1.0, topics: list[str] | None = None,
           context: Context | None = None, namespace: str = "/", wait: float = 0.0,
           progress: Callable[[float, float], None] | None = None,
           ready: Callable[[Node], None] | None = None,
           warning: Callable[[str], None] | None = None) -> dict[str, int]:
    """Republish ``bag``; return {topic: messages sent}. ``ready(node)`` is called once the
    publishers exist (a test waits there for its subscribers); ``warning(text)`` with the
    bag's warning when it is damaged or unfinished. ``namespace``: the player's (a validated
    ROS namespace, awd_plant.ros.domain.ros_namespace), so a bag feeds one car of several.
    ``wait``: wall s to wait for a first subscriber before the first message (what is published
    before DDS discovery has matched a subscriber is lost to it, as with ``ros2 bag play``);
    the last messages are then given :data:`ACKED` s to be acknowledged (reliable QoS)."""
    if not (rate > 0.0 and math.isfinite(rate)):
        raise ValueError(f"--rate: expected a finite number > 0, got {rate:g}")
    found = survey(bag)
    info = info_of(found)
    cdr = {channel.topic for channel in found.channels.values()
           if channel.message_encoding == "cdr"}
    classes = {t.name: _publishable(t.type) for t in info.topics if t.name in cdr}
    recorded = {name: cls for name, cls in classes.items() if cls is not None}
    if not recorded:
        raise BagError(f"{one_line(bag)}: no topic this replay can publish (CDR-encoded, of a "
                       "message type installed here)")
    chosen = topics or list(recorded)
    unknown = [t for t in chosen if t not in recorded]
    if unknown:
        raise BagError(f"{one_line(bag)}: no topic {one_line(', '.join(unknown))}: expected "
                       f"one of {', '.join(recorded)}")
    if info.warning and warning is not None:
        warning(info.warning)
    synthetic_clock = CLOCK not in chosen
    node = Node("awd_replay", context=context, namespace=namespace)
    try:
        pubs = {name: node.create_publisher(recorded[name], relative(name), QOS)
                for name in chosen}
        clock = node.create_publisher(Clock, relative(CLOCK), QOS) if synthetic_clock else None
        if ready is not None:
            ready(node)
        _wait_for_subscribers([*pubs.values(), *([clock] if clock else [])], wait)
        sent = dict.fromkeys(chosen, 0)
        if synthetic_clock:
            sent[CLOCK] = 0
        t0 = info.start
        wall0 = time.monotonic()
        last_clock = None
        for _, channel, message in messages(found, set(pubs)):
            log_time = message.log_time
            sleep_interruptibly(wall0 + (log_time * 1e-9 - t0) / rate - time.monotonic())
            if clock is not None and log_time != last_clock:
                clock.publish(Clock(clock=Time(sec=log_time // 10**9,
                                               nanosec=log_time % 10**9)))
                sent[CLOCK] += 1
                last_clock = log_time
            pubs[channel.topic].publish(bytes(message.data))
            sent[channel.topic] += 1
            if progress is not None and sum(sent.values()) % 1000 == 0:
                progress(log_time * 1e-9, info.end)
        deadline = time.monotonic() + ACKED
        for pub in [*pubs.values(), *([clock] if clock else [])]:
            pub.wait_for_all_acked(Duration(seconds=max(0.0, deadline - time.monotonic())))
        return sent
    finally:
        node.destroy_node()
