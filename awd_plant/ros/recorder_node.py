"""The recorder of the ROS transports: a node with raw (serialized) subscriptions on the
run's topics, writing them as they arrive to a rosbag2 MCAP directory (recorder.open_bag), as
``ros2 bag record`` would with the log time taken from each message's stamp.
"""

from __future__ import annotations

import struct
from pathlib import Path
from typing import Any

from rclpy.node import Node
from rosbags.typesys import Stores, get_typestore

from .recorder import open_bag
from .topics import MESSAGE_TYPES, QOS


class RecorderNode(Node):
    """Raw (serialized) subscriptions on every topic given, written to a new rosbag2 MCAP
    directory with the log time taken from each message's stamp (the first field of every
    contract message: header.stamp, or the Clock's clock)."""

    def __init__(self, path: Path, topics: dict[str, str], metadata: dict[str, str],
                 **kwargs: Any) -> None:
        super().__init__("recorder", **kwargs)
        ts = get_typestore(Stores.ROS2_JAZZY)
        self.writer = open_bag(path, metadata)
        self.counts: dict[str, int] = dict.fromkeys(topics, 0)
        self._conn = {}
        for topic, type_name in topics.items():
            self._conn[topic] = self.writer.add_connection(topic, type_name, typestore=ts)
            self.create_subscription(MESSAGE_TYPES[type_name], topic,
                                     lambda raw, t=topic: self._on(t, raw), QOS, raw=True)
        self._closed = False

    def _on(self, topic: str, raw: bytes) -> None:
        sec, nanosec = struct.unpack_from("<iI", raw, 4)  # after the 4-byte CDR header
        self.writer.write(self._conn[topic], sec * 10**9 + nanosec, raw)
        self.counts[topic] += 1

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self.writer.close()
