"""Bags as rosbag2 (Jazzy, metadata version 9, rosbag2_storage_mcap) writes them, on every
transport: metadata.yaml with rosbag2's field names and value spellings, ``ros_distro: jazzy``,
per topic the offered QoS profiles and the RIHS01 type hash, message counts equal to what the
MCAP holds, and the MCAP channels carrying the same QoS and hash. The expected QoS and hashes
come from live rclpy publishers created with the profiles the plant and the ECU publish with
(the DDS graph's own report), not from the recorder."""

from __future__ import annotations

import random
import re
from collections import Counter

import pytest
import rclpy
import yaml
from mcap.reader import make_reader
from rclpy.context import Context
from rclpy.node import Node
from rosbags.highlevel import AnyReader
from rosbags.interfaces import QosReliability
from rosbags.typesys import Stores, get_typestore

from awd_ecu.ros.node import QOS as ECU_QOS
from awd_plant.ros.domain import reserved_domain
from awd_plant.ros.lockstep import run_lockstep
from awd_plant.ros.recorder import BagRecorder
from awd_plant.ros.topics import MESSAGE_TYPES, QOS
from awd_plant.runner.config import load_scenario
from awd_plant.runner.direct import run_direct

TS = get_typestore(Stores.ROS2_JAZZY)
RUN = {"layout": "haldex", "ecu": "haldex", "duration": 0.2}
# rosbag2_storage yaml.hpp / qos.cpp (version 9): the fields it writes, nothing else
TOPIC_FIELDS = {"name", "type", "serialization_format", "offered_qos_profiles",
                "type_description_hash"}
QOS_FIELDS = {"history", "depth", "reliability", "durability", "deadline", "lifespan",
              "liveliness", "liveliness_lease_duration", "avoid_ros_namespace_conventions"}
RIHS01 = re.compile(r"RIHS01_[0-9a-f]{64}")


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    """A bag of each transport ({transport: path}): lockstep and realtime over DDS (the
    recorder node), direct in-process (BagRecorder)."""
    base = tmp_path_factory.mktemp("meta")
    for transport in ("lockstep", "realtime"):
        run_lockstep("split_mu_launch", out=base / transport, transport=transport, **RUN)
    run_direct(load_scenario("split_mu_launch"), recorder=BagRecorder(base / "direct"), **RUN)
    return {t: base / t for t in ("lockstep", "realtime", "direct")}


def _rosbag2_form(profile, history_of) -> dict:
    """An rclpy QoS profile in rosbag2 v9's spelling (rmw's policy names, rmw_time_t {sec,
    nsec}); history and depth from ``history_of`` (the DDS graph does not carry them: it
    reports "unknown", 0)."""
    def time(duration):
        sec, nsec = divmod(duration.nanoseconds, 10**9)
        return {"sec": sec, "nsec": nsec}
    return {"history": history_of.history.name.lower(), "depth": history_of.depth,
            "reliability": profile.reliability.name.lower(),
            "durability": profile.durability.name.lower(),
            "deadline": time(profile.deadline), "lifespan": time(profile.lifespan),
            "liveliness": profile.liveliness.name.lower(),
            "liveliness_lease_duration": time(profile.liveliness_lease_duration),
            "avoid_ros_namespace_conventions": profile.avoid_ros_namespace_conventions}


@pytest.fixture(scope="module")
def offered():
    """What the graph reports for a publisher of every contract type, with the plant's and
    the ECU's QoS: ({profile in rosbag2 form}, {type: RIHS01 hash from rclpy's type support})."""
    profiles, hashes = [], {}
    with reserved_domain() as domain:
        ctx = Context()
        rclpy.init(context=ctx, args=[], domain_id=domain)
        try:
            node = Node("offer_probe", context=ctx)
            wanted = {}
            for k, (name, cls) in enumerate(MESSAGE_TYPES.items()):
                for who, qos in (("plant", QOS), ("ecu", ECU_QOS)):
                    node.create_publisher(cls, f"/probe/{who}{k}", qos)
                    wanted[f"/probe/{who}{k}"] = (name, qos)
            for topic, (name, qos) in wanted.items():
                infos = []
                for _ in range(200):  # own endpoints: in the graph at once, or nearly
                    infos = node.get_publishers_info_by_topic(topic)
                    if infos:
                        break
                    rclpy.spin_once(node, timeout_sec=0.01)
                (info,) = infos
                profiles.append(_rosbag2_form(info.qos_profile, qos))
                hashes[name] = str(info.topic_type_hash)
            node.destroy_node()
        finally:
            rclpy.shutdown(context=ctx)
    return profiles, hashes


def _metadata(bag) -> dict:
    return yaml.safe_load((bag / "metadata.yaml").read_text("utf-8"))["rosbag2_bagfile_information"]


def _mcap(bag):
    (file,) = bag.glob("*.mcap")
    return file


TRANSPORTS = ("lockstep", "realtime", "direct")


@pytest.mark.parametrize("transport", TRANSPORTS)
def test_metadata_yaml_has_rosbag2_jazzy_fields_and_values(bags, offered, transport):
    profiles, hashes = offered
    info = _metadata(bags[transport])
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["ros_distro"] == "jazzy"
    assert info["custom_data"]["awd.transport"] == transport
    topics = info["topics_with_message_count"]
    names = {t["topic_metadata"]["name"] for t in topics}
    assert {"/clock", "/vehicle/wheel_states", "/vehicle/odometry", "/ecu/haldex/pressure",
            "/diagnostics"} <= names
    for entry in topics:
        meta = entry["topic_metadata"]
        assert set(meta) == TOPIC_FIELDS, meta["name"]
        assert meta["serialization_format"] == "cdr"
        # version 9: a YAML sequence of mappings (version ≤ 8: one YAML string)
        assert isinstance(meta["offered_qos_profiles"], list) and meta["offered_qos_profiles"]
        for profile in meta["offered_qos_profiles"]:
            assert set(profile) == QOS_FIELDS
            assert profile == profiles[0], meta["name"]  # what the publishers offer
        assert RIHS01.fullmatch(meta["type_description_hash"])
        assert meta["type_description_hash"] == hashes[meta["type"]], meta["type"]


def test_plant_and_ecu_offer_one_profile_and_the_recorder_subscribes_with_it(offered):
    profiles, _ = offered
    assert all(p == profiles[0] for p in profiles)
    assert profiles[0]["reliability"] == "reliable" and profiles[0]["durability"] == "volatile"
    assert (profiles[0]["history"], profiles[0]["depth"]) == ("keep_last", QOS.depth)


def test_rosbags_hash_is_the_type_supports_hash(offered):
    """rosbags' RIHS01 (what the recorder writes) against rclpy's generated type support, for
    every contract type (JointState, Odometry, ...)."""
    _, hashes = offered
    assert {"sensor_msgs/msg/JointState", "nav_msgs/msg/Odometry"} <= set(hashes)
    for name, rihs in hashes.items():
        assert TS.hash_rihs01(name) == rihs, name


@pytest.mark.parametrize("transport", TRANSPORTS)
def test_message_counts_are_the_mcaps(bags, transport):
    info = _metadata(bags[transport])
    with _mcap(bags[transport]).open("rb") as f:
        counts = Counter(channel.topic for _, channel, _ in make_reader(f).iter_messages())
    stated = {t["topic_metadata"]["name"]: t["message_count"]
              for t in info["topics_with_message_count"]}
    assert counts["/vehicle/wheel_states"] >= 10  # a run, not an empty bag
    assert {t: n for t, n in stated.items() if n} == dict(counts)
    assert info["message_count"] == sum(counts.values())
    assert info["files"][0]["message_count"] == sum(counts.values())


@pytest.mark.parametrize("transport", TRANSPORTS)
def test_mcap_channels_carry_the_same_qos_and_hash(bags, transport):
    info = _metadata(bags[transport])
    topics = {t["topic_metadata"]["name"]: t["topic_metadata"]
              for t in info["topics_with_message_count"]}
    with _mcap(bags[transport]).open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        records = {m.name: m.metadata for m in reader.iter_metadata()}
    assert {c.topic for c in summary.channels.values()} == set(topics)
    for channel in summary.channels.values():
        meta = topics[channel.topic]
        # rosbag2_storage_mcap's two channel keys; the QoS as the YAML text of the list
        assert set(channel.metadata) == {"offered_qos_profiles", "topic_type_hash"}
        assert isinstance(channel.metadata["offered_qos_profiles"], str)
        assert yaml.safe_load(channel.metadata["offered_qos_profiles"]) == \
            meta["offered_qos_profiles"]
        assert channel.metadata["topic_type_hash"] == meta["type_description_hash"]
        assert channel.message_encoding == "cdr"
        assert summary.schemas[channel.schema_id].name == meta["type"]
    copy = yaml.safe_load(records["rosbag2"]["serialized_metadata"])
    assert copy["ros_distro"] == "jazzy" and copy["version"] == 9


def test_rosbags_reads_the_qos_and_distro(bags):
    with AnyReader([bags["lockstep"]], default_typestore=TS) as reader:
        assert reader.readers[0].ros_distro == "jazzy"
        for conn in reader.connections:
            (qos,) = conn.ext.offered_qos_profiles
            assert qos.reliability == QosReliability.RELIABLE and qos.depth == QOS.depth


def test_the_recorders_message_records_are_rosbags_own(tmp_path, monkeypatch):
    """The bag writer's packed message records and its write without rosbags' connection scan
    (recorder.py: the recorder's hot path, one message or a tick's at a time) give the very
    bytes rosbags' own writer gives: the same messages (sizes 0 to 5000 bytes, every topic,
    chunks closed past 1 MiB, also inside a write_many) into two bags, one through rosbags'
    McapWriter.write and Writer.write, byte for byte the same MCAP."""
    from rosbags.rosbag2 import Writer  # noqa: PLC0415
    from rosbags.rosbag2.storage_mcap import McapWriter  # noqa: PLC0415

    from awd_plant.ros import recorder  # noqa: PLC0415

    def write_bag(path):
        path.parent.mkdir()
        writer = recorder.open_bag(path, {"scenario": "records"})
        conns = [recorder.add_topic(writer, spec["name"], spec["type"], TS)
                 for spec in recorder.load_contract()["topics"].values()]
        records = [(conns[k % len(conns)], 10**7 * k + k % 7,
                    random.Random(k).randbytes(k % 5001))  # incompressible: many chunks
                   for k in range(3000)]
        for k in range(0, len(records), 14):  # one by one, and a tick's in one call
            if k % 28:
                writer.write_many(records[k:k + 14])
            else:
                for record in records[k:k + 14]:
                    writer.write(*record)
        writer.close()
        return (path / f"{path.name}.mcap").read_bytes()

    def rosbags_write_many(self, records):
        for record in records:
            Writer.write(self, *record)

    ours = write_bag(tmp_path / "ours" / "bag")  # one name: the metadata holds it
    with monkeypatch.context() as m:
        m.setattr(recorder._CrcMcapWriter, "write", McapWriter.write)
        m.setattr(recorder._CrcWriter, "write", Writer.write)
        m.setattr(recorder._CrcWriter, "write_many", rosbags_write_many)
        theirs = write_bag(tmp_path / "theirs" / "bag")
    assert len(ours) > 3 * 2**20  # several chunks
    assert ours == theirs


def test_the_bag_writers_metadata_is_what_rosbags_writes_made_jazzys(tmp_path, monkeypatch):
    """The bag writer's add_connection and close (recorder.py: the QoS text made once, the
    metadata dumped once by libyaml) give the bytes of rosbags' own Writer.add_connection and
    close, their YAML then made a Jazzy bag's as recorder.py did before (parsed, ros_distro
    set, rosbag2's key order, dumped again): the MCAP (channels, metadata record) and
    metadata.yaml byte for byte, over every contract topic and custom data given in no
    particular key order."""
    from rosbags.rosbag2 import Writer  # noqa: PLC0415

    from awd_plant.ros import recorder  # noqa: PLC0415

    custom = {"scenario": "records", "layout": "haldex", "ecu": "haldex", "processes": "False",
              "wheelbase": "3", "config_hash": "0123456789abcdef", "calibration": ""}

    def write_bag(path):
        path.parent.mkdir()
        writer = recorder.open_bag(path, custom)
        conns = [recorder.add_topic(writer, spec["name"], spec["type"], TS)
                 for spec in recorder.load_contract()["topics"].values()]
        for k in range(200):
            writer.write(conns[k % len(conns)], 10**7 * k, bytes(k % 50))
        writer.close()
        return (path / f"{path.name}.mcap").read_bytes(), (path / "metadata.yaml").read_text()

    def rosbags_add_connection(self, *args, **kwargs):
        storage = self.storage
        channel = type(storage).add_connection
        with monkeypatch.context() as m:  # the channel's QoS text from rosbags' YAML
            m.setattr(type(storage), "add_connection", lambda s, conn, text: channel(
                s, conn, recorder._dump(recorder._qos_list(recorder._load(text))).strip()))
            return Writer.add_connection(self, *args, **kwargs)

    def rosbags_close(self):
        storage = self.storage
        close = type(storage).close
        with monkeypatch.context() as m:
            m.setattr(type(storage), "close", lambda s, version, text: close(
                s, version, recorder._with_distro(text, inner=True)))
            Writer.close(self)
        self.metapath.write_text(recorder._with_distro(self.metapath.read_text(), inner=False))

    ours = write_bag(tmp_path / "ours" / "bag")  # one name: the metadata holds it
    with monkeypatch.context() as m:
        m.setattr(recorder._CrcWriter, "add_connection", rosbags_add_connection)
        m.setattr(recorder._CrcWriter, "close", rosbags_close)
        theirs = write_bag(tmp_path / "theirs" / "bag")
    assert "ros_distro: jazzy" in ours[1] and "awd.wheelbase: '3'" in ours[1]
    assert ours == theirs
