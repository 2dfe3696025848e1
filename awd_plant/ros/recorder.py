"""Recording runs as rosbag2 directories with one zstd-chunked MCAP file (DESIGN.md §5).

rosbags ``Writer(version=9, storage_plugin=MCAP)`` with ``CompressionMode.STORAGE`` and the
Jazzy typestore gives a bag that ``ros2 bag``, Foxglove, PlotJuggler, rosbags and the mcap
readers open. Every message is stamped with the sim time of the tick it describes, and the
log time is that stamp. The run's scenario, layout, ECU and config hash go in the bag's
custom metadata. Every chunk carries the CRC-32 of its uncompressed records (rosbags alone
writes 0, "not computed"), so a reader can tell a damaged chunk (awd_tools.bags.reading).
An existing output directory is never overwritten: the directory is claimed by its creation,
so of two runs into one ``--out`` the second is refused (:class:`BagExistsError`);
:func:`claim_bag` picks the first free name ``NAME``, ``NAME-2``, ``NAME-3`` ... the same way.
``close()`` (also on an exception or Ctrl-C, through the context manager) finishes the bag with
its metadata.yaml.

The bag says what ``ros2 bag record`` on Jazzy would say (rosbag2 metadata version 9,
rosbag2_storage_mcap): ``ros_distro: jazzy``; per topic the ``offered_qos_profiles`` (a YAML list
in metadata.yaml, its YAML text in the MCAP channel's ``offered_qos_profiles``, policy names
spelled as rmw spells them: ``keep_last``, ``reliable``, ``volatile``, ``automatic``) and the
``type_description_hash`` (``RIHS01_`` + 64 hex, rosbags' typestore hash; in the channel's
``topic_type_hash``). rosbags writes the QoS and the hash in metadata.yaml; the channel's hash and
the distro are added here (rosbags 0.11.9 writes ``ros_distro: rosbags`` and no
``topic_type_hash``). rosbag2_storage_mcap puts no hash in the MCAP schema, nor does this.

:class:`BagRecorder` records the direct transport (awd_plant.runner.direct.FrameRecorder);
the lockstep transport's recorder node (lockstep.py) opens its bag with :func:`open_bag` too.
No rclpy here.
"""

from __future__ import annotations

import math
import os
import struct
import zlib
from collections.abc import Iterable, Sequence
from functools import lru_cache
from io import BytesIO
from pathlib import Path
from typing import Any, ClassVar, Protocol

import yaml
from rosbags.interfaces import (
    Connection,
    ConnectionExtRosbag2,
    MessageDefinition,
    MessageDefinitionFormat,
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer, WriterError
from rosbags.rosbag2.metadata import dump_qos_v9
from rosbags.rosbag2.storage_mcap import Channel, McapWriter, write_channel, write_string
from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.store import Typestore

from awd_plant.runner.frame import Frame

from . import cdr
from .contract import load_contract, topic


class BagExistsError(FileExistsError):
    """The bag's directory exists (or another run created it first): nothing is overwritten."""

    def __init__(self, path: Path) -> None:
        super().__init__(f"{path} exists: refusing to overwrite a recording (choose another "
                         "--out)")


ROS_DISTRO = "jazzy"  # the distro whose rclpy, messages and rosbag2 format the bags are of
# rmw's RMW_DURATION_INFINITE (INT64_MAX ns) as rmw_time_t {sec, nsec}: what the DDS graph
# reports, and rosbag2 records, for a deadline, lifespan or lease the publisher left unset
INFINITE = QosTime(9223372036, 854775807)
# The profile every publisher of the contract offers (the plant's awd_plant.ros.topics.QOS and
# the ECU's awd_ecu.ros.node.QOS: reliable, keep-last 1000, volatile; the rest rmw's defaults as
# the graph reports them). The direct transport has no DDS: its bags carry the profile the ROS
# transports' publishers offer, so that ``ros2 bag play`` offers the same contract either way.
# History and depth are the publishers' own: ``ros2 bag record`` writes "unknown", 0 for them
# (DDS discovery does not carry them); ``ros2 bag play`` replaces them by its default anyway.
# tests/test_bag_metadata.py checks the rest against the graph's report of live publishers.
CONTRACT_QOS = Qos(QosHistory.KEEP_LAST, 1000, QosReliability.RELIABLE, QosDurability.VOLATILE,
                   INFINITE, INFINITE, QosLiveliness.AUTOMATIC, INFINITE, False)


def add_topic(writer: Writer, name: str, msgtype: str, typestore: Typestore) -> Connection:
    """A topic of the bag, offered with :data:`CONTRACT_QOS`, its RIHS01 hash from the
    typestore. One profile where ``ros2 bag record`` lists one per publisher found (two on
    /diagnostics): every publisher of the contract offers this one, and ``ros2 bag play``
    offers a topic's recorded profile when all of them agree."""
    return writer.add_connection(name, msgtype, typestore=typestore,
                                 offered_qos_profiles=[CONTRACT_QOS])


# rosbag2's key order (rosbag2_storage yaml.hpp, qos.cpp), which rosbags' sorted dump loses:
# the same mappings, laid out as a Jazzy bag's are, for a reader comparing the two by eye
_ORDER = {"info": ("version", "storage_identifier", "duration", "starting_time", "message_count",
                   "topics_with_message_count", "compression_format", "compression_mode",
                   "relative_file_paths", "files", "custom_data", "ros_distro"),
          "topic": ("topic_metadata", "message_count"),
          "meta": ("name", "type", "serialization_format", "offered_qos_profiles",
                   "type_description_hash"),
          "qos": ("history", "depth", "reliability", "durability", "deadline", "lifespan",
                  "liveliness", "liveliness_lease_duration", "avoid_ros_namespace_conventions"),
          "time": ("sec", "nsec")}


def _ordered(mapping: dict[str, Any], kind: str) -> dict[str, Any]:
    keys = _ORDER[kind]  # rosbag2's keys first, in its order; any other after them
    return ({k: mapping[k] for k in keys if k in mapping}
            | {k: v for k, v in mapping.items() if k not in keys})


def _qos_list(profiles: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [_ordered({k: _ordered(v, "time") if isinstance(v, dict) else v
                      for k, v in p.items()}, "qos") for p in profiles]


# libyaml's safe loader and dumper when PyYAML has them (the same documents and the same text
# as the pure-Python ones on the metadata a bag has, tested; six times faster: a recorded run
# parses and writes its metadata three times)
_LOADER: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_DUMPER: Any = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def _load(text: str, loader: Any = None) -> Any:
    return yaml.load(text, Loader=loader or _LOADER)  # a safe loader, whichever


def _dump(data: Any, dumper: Any = None) -> str:
    return yaml.dump(data, Dumper=dumper or _DUMPER, default_flow_style=False,
                     sort_keys=False, allow_unicode=True)


def _with_distro(text: str, inner: bool, loader: Any = None, dumper: Any = None) -> str:
    """The metadata YAML ``text`` with ``ros_distro`` set to :data:`ROS_DISTRO`, in rosbag2's
    key order (``inner``: the ``rosbag2_bagfile_information`` mapping itself, as the MCAP's
    metadata record has it); ``loader``/``dumper``: PyYAML's safe ones to use (None: libyaml's
    when there)."""
    data = _load(text, loader)
    return _info_text(_as_jazzy(data if inner else data["rosbag2_bagfile_information"]),
                      inner, dumper)


def _sorted(value: Any) -> Any:
    """Every mapping in ``value`` with its keys sorted, as rosbags' YAML dump orders them (the
    keys _as_jazzy leaves in place keep that order: the files', the custom data's)."""
    if isinstance(value, dict):
        return {k: _sorted(value[k]) for k in sorted(value)}
    return [_sorted(v) for v in value] if isinstance(value, list) else value


def _as_jazzy(info: dict[str, Any]) -> dict[str, Any]:
    """rosbag2's ``rosbag2_bagfile_information`` mapping with ``ros_distro`` set to
    :data:`ROS_DISTRO`, in rosbag2's key order."""
    info = _ordered({**info, "ros_distro": ROS_DISTRO}, "info")
    topics = []
    for entry in info["topics_with_message_count"]:
        meta = entry["topic_metadata"]
        meta = _ordered({**meta, "offered_qos_profiles": _qos_list(meta["offered_qos_profiles"])},
                        "meta")
        topics.append(_ordered({**entry, "topic_metadata": meta}, "topic"))
    info["topics_with_message_count"] = topics
    return info


def _info_text(info: dict[str, Any], inner: bool, dumper: Any = None) -> str:
    """The YAML of the mapping (``inner``: as the MCAP's metadata record holds it; else as
    metadata.yaml, under ``rosbag2_bagfile_information``)."""
    return (_dump(info, dumper).strip() if inner
            else _dump({"rosbag2_bagfile_information": info}, dumper))


@lru_cache(maxsize=16)
def _channel_qos(profiles: tuple[Qos, ...]) -> str:
    """The YAML text of an MCAP channel's ``offered_qos_profiles`` (made once per profile
    list: every topic of a bag offers the same one)."""
    return _dump(_qos_list(dump_qos_v9(list(profiles)))).strip()


_CRC_OFFSET = 1 + 8 + 8 + 8 + 8  # a chunk record: opcode, length, start, end, size, then CRC
# an MCAP message record as rosbags writes it: opcode, record length, then channel id,
# sequence, log time, publish time (then the data); rosbags closes a chunk past 1 MiB
_MESSAGE = struct.Struct("<BQHIQQ")
_MESSAGE_OP, _MESSAGE_FIELDS = 0x05, 2 + 4 + 8 + 8
_CHUNK_SIZE = 2**20


class _CrcMcapWriter(McapWriter):
    """rosbags' MCAP storage, with each chunk's CRC-32 written into its header, each channel's
    type hash in its metadata and the distro in the bag's metadata record."""

    def add_connection(self, connection: Connection, offered_qos_profiles: str) -> None:
        """rosbags' own, plus rosbag2_storage_mcap's second channel key, topic_type_hash.
        ``offered_qos_profiles``: the channel's text (_channel_qos), as _CrcWriter gives it."""
        metadata = BytesIO()
        for key, value in (("offered_qos_profiles", offered_qos_profiles),
                           ("topic_type_hash", connection.digest)):
            write_string(metadata, key)
            write_string(metadata, value)
        self.channels.append(Channel(connection.id, connection.msgtype, connection.topic,
                                     connection.ext.serialization_format, metadata.getvalue()))
        self.channel_stats[connection.id] = 0
        write_channel(self.chunk.bio, self.channels[-1], self.schemas)

    def write(self, connection: Connection, timestamp: int, data: bytes | memoryview) -> None:
        self.write_many(((connection, timestamp, data),))

    def write_many(self, records: Iterable[tuple[Connection, int, bytes | memoryview]]
                   ) -> None:
        """rosbags' message record for each (McapWriter.write: channel id, sequence 0, log and
        publish time, the data), packed in one call rather than a buffer and five small
        writes, in one loop for a tick's messages (tests/test_bag_metadata.py checks the
        bytes are rosbags' own)."""
        stats, pack = self.channel_stats, _MESSAGE.pack
        chunk = self.chunk
        for connection, timestamp, data in records:
            cid = connection.id
            self.message_start_time = min(timestamp, self.message_start_time)
            self.message_end_time = max(timestamp, self.message_end_time)
            stats[cid] += 1
            chunk.message_start_time = min(timestamp, chunk.message_start_time)
            chunk.message_end_time = max(timestamp, chunk.message_end_time)
            bio = chunk.bio
            chunk.msgs[cid].append((timestamp, bio.tell()))
            bio.write(pack(_MESSAGE_OP, _MESSAGE_FIELDS + len(data), cid, 0, timestamp,
                           timestamp))
            bio.write(data)
            if bio.tell() > _CHUNK_SIZE:
                self.close_chunk()
                chunk = self.chunk  # a new one

    def close_chunk(self) -> None:
        crc = zlib.crc32(self.chunk.bio.getvalue())
        start = self.bio.tell()
        super().close_chunk()
        end = self.bio.tell()
        self.bio.seek(start + _CRC_OFFSET)
        self.bio.write(crc.to_bytes(4, "little"))
        self.bio.seek(end)


class MessageSink(Protocol):
    """A copy of a recording as the bag takes it (awd_tools.live: the Foxglove view): each
    topic as the bag adds it (its ROS 2 type and the ``.msg`` definition the MCAP's schema
    holds), then each message as written (CDR bytes, log time = the stamp, ns)."""

    def add_topic(self, topic: str, msgtype: str, msgdef: str) -> None: ...

    def write(self, topic: str, data: bytes, log_time: int) -> None: ...


class _CrcWriter(Writer):
    STORAGE_PLUGINS: ClassVar = {**Writer.STORAGE_PLUGINS, StoragePlugin.MCAP: _CrcMcapWriter}
    # every transport's recorder writes through here: its sinks see exactly the bag's messages
    sinks: tuple[MessageSink, ...] = ()

    def add_connection(self, topic: str, msgtype: str, *, typestore: Typestore,
                       offered_qos_profiles: Sequence[Qos] = ()) -> Connection:
        """rosbags' Writer.add_connection (a connection of a type the typestore knows,
        serialized as CDR) but for the YAML of its QoS profiles: rosbags dumps them with a
        new ruamel YAML object per topic, to be parsed again for the MCAP channel (1-2 ms a
        topic, most of a bag's set-up); here the channel's text is made once for them all
        (_channel_qos). tests/test_bag_metadata.py checks the bag against rosbags' own."""
        if self.storage is None:
            raise WriterError("Bag was not opened.")
        msgdef, _ = typestore.generate_msgdef(msgtype, ros_version=2)
        idl = msgdef.startswith("=" * 80 + "\nIDL: ")  # rosbags' test of the format
        conn = Connection(
            id=len(self.connections) + 1, topic=topic, msgtype=msgtype,
            msgdef=MessageDefinition(MessageDefinitionFormat.IDL if idl
                                     else MessageDefinitionFormat.MSG, msgdef),
            digest=typestore.hash_rihs01(msgtype), msgcount=0,
            ext=ConnectionExtRosbag2(serialization_format="cdr",
                                     offered_qos_profiles=list(offered_qos_profiles)),
            owner=self)
        if any(c.topic == topic and c.msgtype == msgtype and c.ext == conn.ext
               for c in self.connections):
            raise WriterError(f"Connection can only be added once: {conn!r}.")
        if msgtype not in self.added_types:
            self.storage.add_msgtype(conn)
            self.added_types.add(msgtype)
        self.storage.add_connection(conn, _channel_qos(tuple(offered_qos_profiles)))
        self.connections.append(conn)
        self.counts[conn.id] = 0
        for sink in self.sinks:
            sink.add_topic(conn.topic, conn.msgtype, conn.msgdef.data)
        return conn

    def write(self, connection: Any, timestamp: int, data: bytes | memoryview) -> None:
        self.write_many(((connection, timestamp, data),))

    def write_many(self, records: Sequence[tuple[Connection, int, bytes | memoryview]]
                   ) -> None:
        """rosbags' Writer.write of each (connection, log time, data), but for its check
        that the connection is one of the writer's (a scan of the list comparing
        dataclasses, field by field: most of a write's cost): every caller writes to a
        connection it added to this writer. (rosbags' per-message compression is not used:
        open_bag compresses the chunks.)"""
        if self.storage is None:
            raise WriterError("Bag was not opened.")
        if self.compression_mode == CompressionMode.MESSAGE:
            for record in records:
                super().write(*record)
        else:
            self.storage.write_many(records)
            counts = self.counts
            for connection, timestamp, _ in records:
                counts[connection.id] += 1
                self.min_timestamp = min(timestamp, self.min_timestamp)
                self.max_timestamp = max(timestamp, self.max_timestamp)
        if self.sinks:
            for connection, timestamp, data in records:
                for sink in self.sinks:
                    sink.write(connection.topic, bytes(data), timestamp)

    def set_compression(self, mode: CompressionMode, fmt: CompressionFormat) -> None:
        if mode == CompressionMode.FILE:  # close writes no compressed copy of the file
            raise WriterError("the bag writer compresses chunks or messages, not the file")
        super().set_compression(mode, fmt)

    def close(self) -> None:
        """rosbags' Writer.close: the storage closed with the bag's metadata in its metadata
        record, then metadata.yaml written as a new file renamed over any old one (a reader
        sees one whole metadata.yaml or none); but the metadata is the Jazzy bag's
        (``ros_distro`` :data:`ROS_DISTRO` where rosbags writes "rosbags", rosbag2's key
        order: _as_jazzy) and dumped once each by libyaml, where rosbags dumps it twice with
        ruamel, to be parsed and dumped again (tens of milliseconds per bag)."""
        if self.storage is None:
            raise WriterError("Bag was not opened.")
        name = self.storage.path.name
        start = self.min_timestamp
        duration, count = max(0, self.max_timestamp - start), sum(self.counts.values())
        per_message = self.compression_mode == CompressionMode.MESSAGE
        info = _as_jazzy(_sorted({
            "version": self.version,
            "storage_identifier": self.storage_plugin.name.lower(),
            "relative_file_paths": [name],
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": count,
            "topics_with_message_count": [
                {"topic_metadata": {
                    "name": c.topic, "type": c.msgtype,
                    "serialization_format": c.ext.serialization_format,
                    "offered_qos_profiles": dump_qos_v9(c.ext.offered_qos_profiles),
                    "type_description_hash": c.digest},
                 "message_count": self.counts[c.id]}
                for c in self.connections if isinstance(c.ext, ConnectionExtRosbag2)],
            "compression_format": self.compression_format if per_message else "",
            "compression_mode": self.compression_mode.name.lower() if per_message else "",
            "files": [{"path": name, "starting_time": {"nanoseconds_since_epoch": start},
                       "duration": {"nanoseconds": duration}, "message_count": count}],
            "custom_data": self.custom_data or None}))
        self.storage.close(self.version, _info_text(info, inner=True))
        self.storage = None
        tmp = self.metapath.with_suffix(".yaml.tmp")
        tmp.write_text(_info_text(info, inner=False), "utf-8")
        os.replace(tmp, self.metapath)


class _ClaimedWriter(_CrcWriter):
    """A writer into a directory :func:`claim_bag` created (empty: rosbags would refuse it)."""

    def __init__(self, path: Path) -> None:
        super().__init__(path / "_", version=9, storage_plugin=StoragePlugin.MCAP)
        self.path, self.metapath = path, path / "metadata.yaml"

    def open(self) -> None:
        self.storage = self.STORAGE_PLUGINS[self.storage_plugin](self.path, self.compression_mode)


CLAIM = ".awd-claim"  # in a directory claimed for a bag, until its writer takes it


def claim_bag(base: Path, unique: bool = False, limit: int = 1000) -> Path:
    """Create the bag directory ``base`` now (parents as needed), empty but for a claim mark,
    so that of two runs asking for one name only one gets it (mkdir is atomic). ``unique``:
    take the first free name of ``base``, ``base-2``, ``base-3`` ...; else
    :class:`BagExistsError` if ``base`` exists. OSError (permission, a file in the way)
    propagates: the caller says so before the run."""
    base.parent.mkdir(parents=True, exist_ok=True)
    for k in range(1, (limit if unique else 1) + 1):
        path = base if k == 1 else base.with_name(f"{base.name}-{k}")
        try:
            path.mkdir()
        except FileExistsError:
            continue
        (path / CLAIM).touch(exist_ok=False)
        return path
    raise BagExistsError(base)


def release_claim(path: Path) -> None:
    """Remove a claimed bag directory nothing was written into (a run that failed first)."""
    try:
        (path / CLAIM).unlink()
        path.rmdir()
    except OSError:
        pass


def _take_claim(path: Path) -> bool:
    """True if ``path`` is a claimed directory and this process took it (unlinking the mark
    is atomic: one taker only)."""
    try:
        (path / CLAIM).unlink()
    except (FileNotFoundError, NotADirectoryError):
        return False
    return True


def open_bag(path: Path, metadata: dict[str, str],
             sinks: Iterable[MessageSink] = ()) -> Writer:
    """A new rosbag2 MCAP directory at ``path`` — created now, or claimed before by
    :func:`claim_bag` — with the run's metadata as ``awd.*`` custom data;
    :class:`BagExistsError` if it exists otherwise, even if another process created it a moment
    before this one. ``sinks`` get every topic and message the bag gets, after the bag."""
    path = Path(path)
    try:
        if _take_claim(path):
            writer: _CrcWriter = _ClaimedWriter(path)
        else:
            writer = _CrcWriter(path, version=9, storage_plugin=StoragePlugin.MCAP)
        writer.sinks = tuple(sinks)
        writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        writer.open()  # mkdir (unclaimed): atomic
    except WriterError:
        raise BagExistsError(path) from None
    for key, value in metadata.items():
        writer.set_custom_data(f"awd.{key}", str(value))
    return writer


class BagRecorder:
    """Writes frames and commands to ``path`` (a new rosbag2 directory, or one claimed by
    :func:`claim_bag`; refused at once if it exists otherwise; created by :meth:`open`, or at
    construction when the metadata is given)."""

    def __init__(self, path: str | Path, metadata: dict[str, str] | None = None,
                 actuators: dict[str, str] | None = None,
                 sinks: Iterable[MessageSink] = (), extra: dict[str, str] | None = None
                 ) -> None:
        self.path = Path(path)
        self.sinks = tuple(sinks)  # copies of the recording (open_bag)
        # what the caller knows of the run beyond the runner's metadata (a study's overrides)
        self.extra = dict(extra or {})
        if self.path.exists() and not (self.path / CLAIM).exists():
            raise BagExistsError(self.path)
        self.contract = load_contract()
        self.ts = get_typestore(Stores.ROS2_JAZZY)
        self.counts: dict[str, int] = {}
        self._last_diag = -math.inf
        self._closed = False
        self.writer: Writer | None = None
        if metadata is not None:
            self.open(metadata, actuators or {})

    def open(self, metadata: dict[str, str], actuators: dict[str, str]) -> None:
        """Create the bag with the run's metadata and one command topic per actuator
        ({name: "pressure" | "torque"})."""
        self.writer = open_bag(self.path, {**metadata, **self.extra}, self.sinks)
        self.conn = {}
        for key, spec in self.contract["topics"].items():
            self.conn[key] = add_topic(self.writer, spec["name"], spec["type"], self.ts)
        self.actuators = actuators
        for act, kind in actuators.items():
            spec = self.contract["commands"][kind]
            self.conn[f"cmd:{act}"] = add_topic(self.writer, spec["name"].format(actuator=act),
                                                spec["type"], self.ts)

    # --- messages -----------------------------------------------------------------------

    def _t(self, name: str) -> Any:
        return self.ts.types[name]

    def _stamp(self, t: float) -> Any:
        sec, nanosec = divmod(round(t * 1e9), 10**9)
        return self._t("builtin_interfaces/msg/Time")(sec=sec, nanosec=nanosec)

    def _header(self, t: float, frame: str = "") -> Any:
        return self._t("std_msgs/msg/Header")(stamp=self._stamp(t), frame_id=frame)

    def _write(self, key: str, msg: Any, msgtype: str, t: float) -> None:
        self._write_raw(key, self.ts.serialize_cdr(msg, msgtype), t)

    def _write_raw(self, key: str, data: bytes, t: float) -> None:
        if key not in self.conn:  # a per-clutch topic, on the first frame
            name, msgtype = topic(self.contract, key)
            self.conn[key] = add_topic(self.writer, name, msgtype, self.ts)
        self.writer.write(self.conn[key], round(t * 1e9), data)
        self.counts[key] = self.counts.get(key, 0) + 1

    def write_frame(self, f: Frame) -> None:
        """The frame's sensor messages, encoded as the plant node publishes them (cdr.py)."""
        t = f.stamp
        for key, data in cdr.frame_messages(f, self.contract).items():
            self._write_raw(key, data, t)
        if t - self._last_diag >= 1.0 - 1e-9:
            self._last_diag = t
            self.write_diagnostics(t, "awd_plant", 0, "running")

    def write_commands(self, t: float, commands: dict[str, float]) -> None:
        """The ECU commands in effect for the frame stamped t."""
        for act, value in commands.items():
            kind = self.actuators.get(act)
            if kind is None:
                continue
            data = (cdr.wrench_torque_z(t, value) if kind == "torque"
                    else cdr.fluid_pressure(t, value))
            self._write_raw(f"cmd:{act}", data, t)

    def write_estimate(self, t: float, values: dict[str, float]) -> None:
        """The ECU's state estimate for the frame stamped t (/ecu/estimate: one joint per
        signal, the value in position)."""
        names = list(values)
        self._write_raw("estimate", cdr.joint_state(t, names, [values[n] for n in names],
                                                    [0.0] * len(names), [0.0] * len(names)), t)

    def write_diagnostics(self, t: float, name: str, level: int, message: str,
                          values: dict[str, str] | None = None) -> None:
        """One /diagnostics status (the plant's own, or the ECU's on the direct transport)."""
        kv = self._t("diagnostic_msgs/msg/KeyValue")
        status = self._t("diagnostic_msgs/msg/DiagnosticStatus")(
            level=level, name=name, message=message, hardware_id=name,
            values=[kv(key=k, value=v) for k, v in (values or {}).items()])
        msg = self._t("diagnostic_msgs/msg/DiagnosticArray")(header=self._header(t),
                                                             status=[status])
        self._write("diagnostics", msg, "diagnostic_msgs/msg/DiagnosticArray", t)

    def close(self) -> None:
        if not self._closed and self.writer is not None:
            self._closed = True
            self.writer.close()

    def __enter__(self) -> BagRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
