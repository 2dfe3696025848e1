"""The recorder of the ROS transports: a node with raw (serialized) subscriptions on the
other nodes' topics, writing them as they arrive to a rosbag2 MCAP directory
(recorder.open_bag), as ``ros2 bag record`` would with the log time taken from each message's
stamp. Each topic is recorded with the profile its publishers offer (recorder.CONTRACT_QOS, the
same profile as the :data:`.topics.QOS` this node subscribes with) and its type hash.

The plant's frame messages (``/clock``, ``/vehicle/*``, ``/sensors/*``, ``/driver/inputs``:
the plant encodes them itself, cdr.py, and publishes the bytes as they are) are handed over by
the plant in its process (:meth:`RecorderNode.push_raw`), not subscribed: a subscription
would take the very same bytes back out of DDS, at a cost of a DDS delivery, an executor event
and a callback per message — half the messages of a lockstep tick. They are still published
for every other subscriber. The ECU's topics and ``/diagnostics`` (the ECU's and the plant's)
are subscribed; the ECU's commands are handed over too, once the plant has accepted them.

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
from collections.abc import Collection, Iterable
from pathlib import Path
from typing import Any

from rclpy.node import Node
from rclpy.serialization import serialize_message
from rclpy.subscription import Subscription
from rosbags.typesys import Stores, get_typestore

from .recorder import MessageSink, add_topic, open_bag
from .topics import MESSAGE_TYPES, QOS, relative


class RecorderNode(Node):
    """Every topic given, written to a new rosbag2 MCAP directory (in the order given) with the
    log time taken from each message's stamp (the first field of every contract message:
    header.stamp, or the Clock's clock). ``topics``: the contract's names (as at the root
    namespace; subscribed relative to the node's). Of them, the ``subscribed`` ones (None: all)
    come through raw (serialized) subscriptions; the others are handed over by the plant: its
    own frame messages as it publishes them (:meth:`push_raw`), and the commands it accepted as
    its ECU's (:meth:`push`), so a foreign publisher's commands never enter the bag."""

    def __init__(self, path: Path, topics: dict[str, str], metadata: dict[str, str],
                 subscribed: Collection[str] | None = None, sinks: Iterable[MessageSink] = (),
                 **kwargs: Any) -> None:
        super().__init__("recorder", **kwargs)
        ts = get_typestore(Stores.ROS2_JAZZY)
        self.writer = open_bag(path, metadata, sinks)  # sinks: copies of what it records
        self.counts: dict[str, int] = dict.fromkeys(topics, 0)
        self.subscribed = frozenset(topics if subscribed is None else subscribed)
        self._conn = {}
        self.subscriptions_by_topic: dict[str, Subscription] = {}
        for topic, type_name in topics.items():
            self._conn[topic] = add_topic(self.writer, topic, type_name, ts)
            if topic in self.subscribed:
                self.subscriptions_by_topic[topic] = self.create_subscription(
                    MESSAGE_TYPES[type_name], relative(topic),
                    lambda raw, t=topic: self._on(t, raw), QOS, raw=True)
        self._closed = False

    def push(self, topic: str, msg: Any) -> None:
        """Record a message the plant received and accepted as its ECU's."""
        if not self._closed:
            self._on(topic, serialize_message(msg))

    def push_raw(self, messages: list[tuple[str, bytes]]) -> None:
        """Record the messages a tick of the plant published, as the CDR bytes it published
        (topic, bytes), in one call: the bag writer packs them in one loop
        (recorder._CrcWriter.write_many)."""
        if not self._closed:
            conn = self._conn
            self.writer.write_many([(conn[topic], _stamp_ns(raw), raw)
                                    for topic, raw in messages])
            counts = self.counts
            for topic, _ in messages:
                counts[topic] += 1

    def _on(self, topic: str, raw: bytes) -> None:
        self.writer.write(self._conn[topic], _stamp_ns(raw), raw)
        self.counts[topic] += 1

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self.writer.close()


_STAMP = struct.Struct("<iI")


def _stamp_ns(raw: bytes) -> int:
    """The stamp of a contract message (its first field, after the 4-byte CDR header), ns."""
    sec, nanosec = _STAMP.unpack_from(raw, 4)
    return sec * 1_000_000_000 + nanosec
