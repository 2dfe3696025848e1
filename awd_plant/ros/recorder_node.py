"""The recorder of the ROS transports: a node with raw (serialized) subscriptions on the
run's topics, writing them as they arrive to a rosbag2 MCAP directory (recorder.open_bag), as
``ros2 bag record`` would with the log time taken from each message's stamp. Each topic is
recorded with the profile its publishers offer (recorder.CONTRACT_QOS, the same profile as the
:data:`.topics.QOS` this node subscribes with) and its type hash.

Under a namespace (``awd run --namespace car1``) the recorder lives in the run's namespace,
subscribes to the contract's names relative to it (``/car1/vehicle/imu``) and records them
under the names they have at the root (``/vehicle/imu``): the names relative to the run's
namespace, with the namespace itself in the bag's metadata (``awd.namespace``, written by
lockstep.py). Why not the resolved names: a bag is the record of one car, and every reader
(analysis, regress, info, replay, the tests' comparisons) then works on it unchanged; a bag
of /car1 equals the same run's bag at the root message for message, and ``awd replay``
republishes it in whatever namespace the player runs in.
"""

from __future__ import annotations

import struct
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from rclpy.node import Node
from rclpy.serialization import serialize_message
from rosbags.typesys import Stores, get_typestore

from .recorder import MessageSink, add_topic, open_bag
from .topics import MESSAGE_TYPES, QOS, relative


class RecorderNode(Node):
    """Raw (serialized) subscriptions on every topic given, written to a new rosbag2 MCAP
    directory with the log time taken from each message's stamp (the first field of every
    contract message: header.stamp, or the Clock's clock). ``topics``: the contract's names
    (as at the root namespace; subscribed relative to the node's). The ``pushed`` topics are not
    subscribed: the plant hands over what it accepted on them (:meth:`push`), so a foreign
    publisher's commands never enter the bag."""

    def __init__(self, path: Path, topics: dict[str, str], metadata: dict[str, str],
                 pushed: dict[str, str] | None = None, sinks: Iterable[MessageSink] = (),
                 **kwargs: Any) -> None:
        super().__init__("recorder", **kwargs)
        ts = get_typestore(Stores.ROS2_JAZZY)
        self.writer = open_bag(path, metadata, sinks)  # sinks: copies of what it records
        self.counts: dict[str, int] = dict.fromkeys([*topics, *(pushed or {})], 0)
        self._conn = {}
        for topic, type_name in topics.items():
            self._conn[topic] = add_topic(self.writer, topic, type_name, ts)
            self.create_subscription(MESSAGE_TYPES[type_name], relative(topic),
                                     lambda raw, t=topic: self._on(t, raw), QOS, raw=True)
        for topic, type_name in (pushed or {}).items():
            self._conn[topic] = add_topic(self.writer, topic, type_name, ts)
        self._closed = False

    def push(self, topic: str, msg: Any) -> None:
        """Record a message the plant received and accepted as its ECU's."""
        if not self._closed:
            self._on(topic, serialize_message(msg))

    def _on(self, topic: str, raw: bytes) -> None:
        sec, nanosec = struct.unpack_from("<iI", raw, 4)  # after the 4-byte CDR header
        self.writer.write(self._conn[topic], sec * 10**9 + nanosec, raw)
        self.counts[topic] += 1

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self.writer.close()
