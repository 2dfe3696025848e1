"""The live view (``awd run --foxglove``): a Foxglove WebSocket server carrying exactly the
messages the bag records, on every transport, and the Foxglove layout of config/foxglove."""

from __future__ import annotations

import asyncio
import dataclasses
import json
import os
import re
import signal
import socket
import struct
import subprocess
import sys
from pathlib import Path

import pytest
import websockets
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from awd_plant.physics.driveline.elements import Clutch
from awd_plant.ros.contract import load_contract
from awd_plant.ros.lockstep import run_lockstep
from awd_plant.ros.recorder import BagRecorder
from awd_plant.runner.config import load_scenario
from awd_plant.runner.direct import run_direct
from awd_plant.runner.paths import config_dir, find_layout
from awd_tools.cli import main

ROOT = Path(__file__).resolve().parents[1]
LAYOUT = ROOT / "config" / "foxglove" / "awd_layout.json"
TS = get_typestore(Stores.ROS2_JAZZY)
# foxglove-sdk's name of the Foxglove WebSocket protocol (foxglove.websocket.v1, renamed;
# the same messages); the Foxglove app and Lichtblick speak it
SUBPROTOCOL = "foxglove.sdk.v1"
MESSAGE_DATA = 0x01  # the binary opcode of a message (Foxglove WebSocket protocol)


class Copy:
    """A recorder sink keeping what it is given."""

    def __init__(self) -> None:
        self.types: dict[str, tuple[str, str]] = {}
        self.messages: dict[str, list[tuple[int, bytes]]] = {}

    def add_topic(self, topic: str, msgtype: str, msgdef: str) -> None:
        self.types[topic] = (msgtype, msgdef)

    def write(self, topic: str, data: bytes, log_time: int) -> None:
        assert topic in self.types  # told of the topic first
        self.messages.setdefault(topic, []).append((log_time, data))


def bag_messages(path: Path) -> tuple[dict[str, list[tuple[int, bytes]]], dict[str, str]]:
    """{topic: [(log time, CDR bytes)]} in the bag's order, and {topic: its schema text}."""
    out: dict[str, list[tuple[int, bytes]]] = {}
    with AnyReader([path]) as reader:
        schemas = {c.topic: c.msgdef.data for c in reader.connections}
        for conn, t, raw in reader.messages():
            out.setdefault(conn.topic, []).append((t, bytes(raw)))
    return out, schemas


@pytest.mark.parametrize("transport", ["direct", "lockstep"])
def test_a_sink_gets_exactly_what_the_bag_gets(tmp_path, transport):
    """Every topic with the bag's schema, every message with its bytes and log time, per
    topic in order: the live view shows what the bag holds, on either transport."""
    copy, out = Copy(), tmp_path / "bag"
    args = dict(layout="haldex", ecu="haldex", duration=0.3)
    if transport == "direct":
        run_direct(load_scenario("mu_transition"), recorder=BagRecorder(out, sinks=[copy]),
                   **args)
    else:
        run_lockstep("mu_transition", out=out, sinks=[copy], **args)
    recorded, schemas = bag_messages(out)
    assert {t: d for t, (_, d) in copy.types.items()} == schemas
    assert copy.messages == recorded
    # the run's topics, the commands and the clutch's temperature among them
    assert {"/vehicle/wheel_states", "/ecu/haldex/pressure",
            "/vehicle/clutch/coupling/temperature", "/diagnostics"} <= set(copy.messages)
    assert len(copy.messages["/vehicle/wheel_states"]) == 30


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


async def connect(port: int, process: subprocess.Popen) -> websockets.ClientConnection:
    """The client, once the server is up (the command starts it after its imports)."""
    for _ in range(600):
        assert process.poll() is None, process.communicate()
        try:
            return await websockets.connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL],
                                            max_size=None)
        except OSError:
            await asyncio.sleep(0.1)
    raise AssertionError("the Foxglove server did not start")


async def watch(port: int, process: subprocess.Popen, topic: str, count: int
                ) -> tuple[dict, dict[str, dict], list[tuple[int, bytes]]]:
    """serverInfo, the channels advertised (by topic: all the run records, before the run
    starts — the ECU's commands and the clutch's temperature among them) and the first
    ``count`` messages of ``topic`` (log time, payload) after subscribing to it."""
    ws = await connect(port, process)
    async with ws:
        assert ws.subprotocol == SUBPROTOCOL
        info = json.loads(await asyncio.wait_for(ws.recv(), 30))
        channels: dict[str, dict] = {}
        before = {*(s["name"] for s in load_contract()["topics"].values()),
                  "/ecu/haldex/pressure", "/vehicle/clutch/coupling/temperature"}
        while not before <= set(channels):  # advertised before the run starts
            op = json.loads(await asyncio.wait_for(ws.recv(), 30))
            if op["op"] == "advertise":
                channels.update({c["topic"]: c for c in op["channels"]})
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": 7, "channelId": channels[topic]["id"]}]}))
        messages: list[tuple[int, bytes]] = []
        while len(messages) < count:
            frame = await asyncio.wait_for(ws.recv(), 60)
            if isinstance(frame, str):
                op = json.loads(frame)
                if op["op"] == "advertise":
                    channels.update({c["topic"]: c for c in op["channels"]})
            elif frame[0] == MESSAGE_DATA:
                sub, log_time = struct.unpack_from("<IQ", frame, 1)
                assert sub == 7
                messages.append((log_time, frame[13:]))
    return info, channels, messages


@pytest.mark.parametrize("topic", ["/vehicle/wheel_states", "/ecu/haldex/pressure"])
def test_awd_run_foxglove_serves_the_runs_topics_to_a_websocket_client(tmp_path, topic):
    """`awd run --foxglove PORT`: the server advertises every topic the run records (cdr,
    their ros2msg schemas as in the bag) before the run, which waits for the viewer's
    subscription — to any of them, the ECU's command too — and then sends every message of
    the topic, stamped with its log time; after the run it serves until Ctrl-C, exit 0."""
    port, out = free_port(), tmp_path / "bag"
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    process = subprocess.Popen(
        [sys.executable, "-m", "awd_tools.cli", "run", "mu_transition", "--layout", "haldex",
         "--ecu", "haldex", "--transport", "direct", "--duration", "0.5", "--rate", "5",
         "--foxglove", str(port), "--out", str(out), "--json"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=ROOT)
    try:
        info, channels, messages = asyncio.run(
            watch(port, process, topic, 50))
        lines = []
        while not lines or "foxglove: the run is over" not in lines[-1]:
            lines.append(process.stderr.readline())
            assert lines[-1], lines  # not the end of the output: the server stays up
    finally:
        process.send_signal(signal.SIGINT)
        stdout, stderr = process.communicate(timeout=60)
    assert process.returncode == 0, stderr
    assert lines[0].startswith(f"foxglove: ws://127.0.0.1:{port} (open it in Foxglove")
    assert json.loads(stdout)["bag"] == str(out)
    assert info["op"] == "serverInfo" and "time" in info["capabilities"]
    recorded, schemas = bag_messages(out)
    contract = load_contract()
    with AnyReader([out]) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
    assert set(channels) == set(types)  # every topic of the bag, and only those
    for name, channel in channels.items():
        assert (channel["encoding"], channel["schemaEncoding"]) == ("cdr", "ros2msg")
        assert channel["schemaName"] == types[name]
        assert channel["schema"] == schemas[name]
    # every message the bag holds on the topic, as the bag holds it, and none besides
    assert messages == recorded[topic]
    for log_time, payload in messages:
        msg = TS.deserialize_cdr(payload, types[topic])
        assert msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec == log_time
        if topic == "/vehicle/wheel_states":
            assert msg.name == contract["wheels"]
    assert "Callback failed" not in "".join(lines) + stderr  # a viewer leaving is no error


def test_ctrl_c_while_waiting_for_a_viewer_stops_before_any_bag(tmp_path):
    out = tmp_path / "bag"
    process = subprocess.Popen(
        [sys.executable, "-m", "awd_tools.cli", "run", "coast_down", "--transport", "direct",
         "--foxglove", str(free_port()), "--out", str(out)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"}, cwd=ROOT)
    try:
        assert "waiting for a viewer to subscribe" in process.stderr.readline()
    finally:
        process.send_signal(signal.SIGINT)
        _, stderr = process.communicate(timeout=60)
    assert (process.returncode, stderr) == (130, "interrupted\n")
    assert not out.exists()


def test_a_taken_port_is_refused_in_one_line_before_anything_runs(tmp_path, capsys):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        code = main(["run", "coast_down", "--transport", "direct", "--foxglove", str(port),
                     "--out", str(tmp_path / "bag")])
    assert code == 2
    assert capsys.readouterr().err == f"error: --foxglove: port {port} is in use\n"
    assert not (tmp_path / "bag").exists()


@pytest.mark.parametrize(("args", "message"), [
    (["--foxglove", "0"], "expected [HOST:]PORT, PORT in 1..65535, got '0'"),
    (["--foxglove", "65536"], "got '65536'"),
    (["--foxglove", "localhost:"], "got 'localhost:'"),
    (["--foxglove", ":8765"], "got ':8765'"),
    (["--foxglove", "mu_transition"], "(a scenario? put --foxglove after it, or give the port)"),
    (["--rate", "2"], "--rate paces the --foxglove live view: give --foxglove"),
    (["--foxglove", "--no-bag"], "--foxglove serves what the bag records: drop --no-bag"),
    (["--foxglove", "--rate", "2", "--transport", "realtime"],
     "--rate: the realtime transport runs at 1 × real time"),
])
def test_foxglove_options_are_checked(capsys, args, message):
    assert main(["run", "coast_down", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_the_other_commands_do_not_load_the_foxglove_sdk():
    code = ("import sys; from awd_tools.cli import main; main(['scenarios']); "
            "print('foxglove' in sys.modules, 'awd_tools.live' in sys.modules, file=sys.stderr)")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, check=True, cwd=ROOT)
    assert run.stderr.split() == ["False", "False"]


# --- the layout ----------------------------------------------------------------------------

def layout_paths(layout: dict) -> list[tuple[str, str]]:
    """(message path, label) of every Plot series, and the Diagnostics panel's topic."""
    out = []
    for panel, config in layout["configById"].items():
        if panel.startswith("Plot!"):
            out += [(p["value"], p["label"]) for p in config["paths"]]
        else:
            out.append((config["topicToRender"], ""))
    return out


def scripts(layout: dict) -> dict[str, tuple[list[str], str]]:
    """{output topic: (input topics, source)} of the layout's user scripts."""
    out = {}
    for script in layout["userNodes"].values():
        source = script["sourceCode"]
        inputs = json.loads(re.search(r"export const inputs = (\[.*?\]);", source).group(1))
        output = re.search(r'export const output = "(.*?)";', source).group(1)
        out[output] = (inputs, source)
    return out


def topic_types() -> dict[str, str]:
    """The haldex run's topics: the contract's and the haldex actuator's command."""
    contract = load_contract()
    topics = {s["name"]: s["type"] for s in contract["topics"].values()}
    command = contract["commands"]["pressure"]
    for name in find_layout("haldex").actuators:
        topics[command["name"].format(actuator=name)] = command["type"]
    return topics


def test_every_topic_field_and_joint_the_layout_reads_exists():
    """The layout cannot rot: each plotted topic is a contract topic (or a script's output),
    each field path is a field of its type, each indexed joint is the contract's joint at that
    index (its label), and the scripts read contract topics and joints of the haldex layout."""
    layout = json.loads(LAYOUT.read_text(encoding="utf-8"))
    topics, outputs = topic_types(), scripts(layout)
    contract = load_contract()
    clutches = [e.name for e in find_layout("haldex").elements if isinstance(e, Clutch)]
    seen = set()
    for path, label in layout_paths(layout):
        topic, _, field = path.partition(".")
        seen.add(topic)
        if topic in outputs:
            assert re.search(rf"type Output = {{[^}}]*\b{field}: number", outputs[topic][1])
            continue
        assert topic in topics, path
        if not field:  # a panel's whole topic (the diagnostics)
            continue
        # one field of the message deep (all this layout plots), indexed for a JointState
        name, index = re.fullmatch(r"(\w+)(?:\[(\d+)\])?", field).groups()
        assert name in {f.name for f in dataclasses.fields(TS.types[topics[topic]])}, path
        if index is not None:  # a JointState array: the joint at that index, by its label
            assert topics[topic] == "sensor_msgs/msg/JointState", path
            assert contract["wheels"][int(index)] == label, path
    assert seen >= {"/vehicle/wheel_states", "/vehicle/wheel_slip", "/ecu/haldex/pressure",
                    "/studio_script/coupling", "/studio_script/front_share", "/diagnostics"}
    for inputs, source in outputs.values():
        assert set(inputs) <= set(topics)
        for joint in re.findall(r'(?:torque\(|COUPLING = )"(\w+)"', source):
            assert joint in contract["wheels"] + clutches, joint


def test_the_layout_is_installed_with_the_config():
    """pyproject installs config/foxglove/*.json where an installed awd finds its config."""
    text = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    assert '"share/awd_plant/config/foxglove" = ["config/foxglove/*.json"]' in text
    assert (config_dir() / "foxglove" / "awd_layout.json").is_file()
