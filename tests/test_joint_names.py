"""Every sensor_msgs/JointState consumer maps the joints by name and refuses a malformed message
(issue 14: "the ECU reads the wheel states by position ...").

The reader (awd_ecu.control.joints) on its own; the ECU core on the message path
(:meth:`EcuCore.answer_values`, what the node and ``awd regress`` call): a malformed message on
a sensor topic is E114, the topic's last valid message is held and ages into its stale code and
the safe state, never read as zeros, never OK while the messages stay malformed; nothing before
the first complete valid frame is OK. Shuffled joints change nothing: the same commands, bit for
bit, over a whole run through the core, and through the EcuNode in a lockstep run (the plant's
rclpy publishers on the run's reserved domain); the same KPIs and regression from a bag whose
joints are shuffled; a bag with a joint missing is one line naming the bag, topic and joint."""

from __future__ import annotations

import dataclasses
import math
import random
import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from awd_ecu.control.core import EcuCore
from awd_ecu.control.frame import BUS_JOINTS, JOINTS, TOPICS, WHEELS, frame_from_messages
from awd_ecu.control.joints import JointSpec, JointStateError
from awd_tools.bags.analysis import analyze
from awd_tools.bags.info import read_info
from awd_tools.bags.regress import regress
from awd_tools.cli import main
from conftest import ROOT, record

TS = get_typestore(Stores.ROS2_JAZZY)
PERIOD = 0.01  # s: the control period of the frames
TIMEOUT = 0.05  # s: the stale-input timeout the README states
RAMP = 0.1  # s: from full command to the safe state
OMEGA = 10.0 / 0.3  # rad/s: 10 m/s
HALDEX = {"haldex": ("pressure", 0.0, 3e6)}
ECU_TOPICS = {key: name for key, (name, _) in TOPICS.items()}
SHUFFLED_TOPICS = ("/sensors/wheel_speeds", "/sensors/bus", "/driver/inputs",
                   "/vehicle/wheel_states", "/vehicle/wheel_slip", "/vehicle/driveline",
                   "/vehicle/brakes", "/ecu/estimate")


def _core() -> EcuCore:
    return EcuCore("haldex", HALDEX, None, str(ROOT / "config" / "ecu" / "haldex.yaml"))


def _time(t: float) -> SimpleNamespace:
    sec = math.floor(t)
    return SimpleNamespace(sec=sec, nanosec=round((t - sec) * 1e9))


def _joint_state(t: float, names, position=(), velocity=(), effort=()) -> SimpleNamespace:
    return SimpleNamespace(header=SimpleNamespace(stamp=_time(t)), name=list(names),
                           position=list(position), velocity=list(velocity),
                           effort=list(effort))


def _messages(t: float) -> dict:
    """One tick of a launch on ice, as the plant publishes it (every joint, every array the
    plant fills): the front axle 30 % ahead, full throttle, so the coupling engages."""
    bus = {"steering": (0.0, 0.0, 0.0), "engine": (0.0, 300.0, 200.0),
           "engine_request": (0.0, 0.0, 200.0), "gear": (1.0, 0.0, 0.0),
           "abs": (0.0, 0.0, 0.0)}
    assert tuple(bus) == BUS_JOINTS
    return {
        "wheel_speed_sensors": _joint_state(t, WHEELS, [0.0] * 4,
                                            [1.3 * OMEGA, 1.3 * OMEGA, OMEGA, OMEGA], [0.0] * 4),
        "imu_sensor": SimpleNamespace(header=SimpleNamespace(stamp=_time(t)),
                                      angular_velocity=SimpleNamespace(z=0.0),
                                      linear_acceleration=SimpleNamespace(x=3.0, y=0.0)),
        "bus": _joint_state(t, bus, *zip(*bus.values(), strict=True)),
        "driver": _joint_state(t, ("throttle", "brake", "steering"), [1.0, 0.0, 0.0],
                               [0.0] * 3, [0.0] * 3),
    }


def _permuted(msg, order):
    """``msg`` with its joints in ``order`` (indices), name and every non-empty array alike."""
    def take(values):
        values = list(values)
        return [values[i] for i in order] if values else values
    fields = {f: take(getattr(msg, f)) for f in ("name", "position", "velocity", "effort")}
    if dataclasses.is_dataclass(msg):  # a rosbags message: arrays stay numpy arrays
        return dataclasses.replace(msg, name=fields["name"], **{
            f: np.array(v, dtype=np.float64) for f, v in fields.items() if f != "name"})
    return SimpleNamespace(header=msg.header, **fields)


def _reversed(msg):
    return _permuted(msg, list(range(len(msg.name)))[::-1])


# --- the reader -----------------------------------------------------------------------------

SPEC = JointSpec(("a", "b", "c"), allowed=("d",), need=("velocity",))


def test_the_reader_maps_by_name_whatever_the_order():
    msg = _joint_state(0.0, "abc", [1.0, 2.0, 3.0], [10.0, 20.0, 30.0], [])
    for order in ([2, 0, 1], [1, 2, 0], [2, 1, 0]):
        joints = SPEC.read(_permuted(msg, order))
        assert joints.position == {"a": 1.0, "b": 2.0, "c": 3.0}
        assert joints.velocity == {"a": 10.0, "b": 20.0, "c": 30.0}
        assert joints.effort == {}  # unused: ROS allows it empty
    # an allowed extra joint is read too; NaN is a value (the plausibility checks judge it)
    joints = SPEC.read(_joint_state(0.0, "dcba", [], [4.0, math.nan, 2.0, 1.0]))
    assert joints.velocity["d"] == 4.0 and math.isnan(joints.velocity["c"])


@pytest.mark.parametrize(("names", "arrays", "why"), [
    ("ab", {"velocity": [1.0, 2.0]}, r"missing joints \['c'\]"),
    ("abcx", {"velocity": [1.0] * 4}, r"unknown joints \['x'\] \(expected a, b, c; optional d\)"),
    ("abca", {"velocity": [1.0] * 4}, r"repeated joints \['a'\]"),
    ("abc", {"velocity": [1.0, 2.0]}, "velocity has 2 values for 3 joints"),
    ("abc", {"velocity": [1.0] * 3, "position": [0.0] * 4}, "position has 4 values for 3"),
    ("abc", {"position": [1.0] * 3}, "velocity is empty: expected 3 values"),
    ("", {}, r"missing joints \['a', 'b', 'c'\]"),
], ids=["missing", "unknown", "repeated", "short", "long unused", "needed empty", "empty"])
def test_a_malformed_message_is_refused_saying_why(names, arrays, why):
    with pytest.raises(JointStateError, match=why):
        SPEC.read(_joint_state(0.0, names, **arrays))


def test_the_ecu_frame_reads_every_topic_by_name():
    """Each topic's joints reversed: the very same frame (before: a reversed wheel message
    would swap front and rear if it were read by position)."""
    msgs = _messages(0.01)
    shuffled = {k: _reversed(m) if k in JOINTS else m for k, m in msgs.items()}
    assert frame_from_messages(shuffled) == frame_from_messages(msgs)
    assert frame_from_messages(shuffled).wheel_speed == (1.3 * OMEGA, 1.3 * OMEGA, OMEGA, OMEGA)


# --- the ECU core: a malformed message is refused ------------------------------------------

def _three_wheels(msg):
    return _joint_state(0, WHEELS[:3], msg.position[:3], msg.velocity[:3], msg.effort[:3])


MALFORMED = {  # (topic key, how the message is broken, what E114 says)
    "3 wheel joints": ("wheel_speed_sensors", _three_wheels, r"missing joints \['wheel_rr'\]"),
    "unknown wheel names": ("wheel_speed_sensors", lambda m: SimpleNamespace(
        **{**vars(m), "name": ["fl", "fr", "rl", "rr"]}), "missing joints"),
    "an extra unknown joint": ("wheel_speed_sensors", lambda m: SimpleNamespace(**{
        **vars(m), "name": [*m.name, "spare"], "position": [*m.position, 0.0],
        "velocity": [*m.velocity, 0.0], "effort": [*m.effort, 0.0]}),
        r"unknown joints \['spare'\]"),
    "3 velocities for 4 wheels": ("wheel_speed_sensors",
                                  lambda m: SimpleNamespace(**{**vars(m),
                                                               "velocity": m.velocity[:3]}),
                                  "velocity has 3 values for 4 joints"),
    "empty arrays": ("wheel_speed_sensors",
                     lambda m: SimpleNamespace(header=m.header, name=[], position=[],
                                               velocity=[], effort=[]), "missing joints"),
    "bus without gear": ("bus", lambda m: _permuted(m, [0, 1, 2, 4]), r"missing joints \['gear'\]"),
    "bus gear NaN": ("bus", lambda m: SimpleNamespace(**{
        **vars(m), "position": [0.0, 0.0, 0.0, math.nan, 0.0]}), "gear = nan"),
    "driver without brake": ("driver", lambda m: _permuted(m, [0, 2]),
                             r"missing joints \['brake'\]"),
}


def _run(broken, start: int = 30, stop: int = 60, frames: int = 100):
    """The launch on ice through the core's message path, frames ``start`` ≤ k < ``stop``
    altered by ``broken(k, msgs)``; [(pressure, level, faults)] per frame."""
    core = _core()
    out = []
    for k in range(frames):
        t = PERIOD * (k + 1)
        msgs = _messages(t)
        if start <= k < stop:
            broken(msgs)
        pressure = core.answer_values(msgs, t)["haldex"]
        out.append((pressure, core.monitor.level, dict(core.monitor.faults), core.mode))
    return out


@pytest.mark.parametrize("case", list(MALFORMED))
def test_a_malformed_sensor_message_is_refused_held_and_ages_to_the_safe_state(case):
    """Frames 30–59 carry the malformed message: from the first, E114 names the topic and the
    fault, and the commands are exactly those of the same run with that topic gone silent
    (its last valid message held, stale after 50 ms: E101/E105/E106, the ramp to 0) — so
    nothing of the malformed message is read, not as 0.0 either; the status is never OK while
    the messages stay malformed, and returns to OK after they are valid again."""
    key, breaks, why = MALFORMED[case]
    topic, stale = ECU_TOPICS[key], {"wheel_speed_sensors": "E101", "bus": "E105",
                                     "driver": "E106"}[key]

    def malformed(msgs):
        msgs[key] = breaks(msgs[key])

    def silent(msgs):
        del msgs[key]

    refused, gone = _run(malformed), _run(silent)
    assert [p for p, *_ in refused] == [p for p, *_ in gone]
    assert refused[29][1] == 0 and refused[29][0] > 1e6  # engaged on ice before
    for k in range(30, 60):
        pressure, level, faults, mode = refused[k]
        assert level >= 1 and mode != "normal", k
        assert faults["E114"].startswith(f"malformed {topic}: ")
        assert re.search(why, faults["E114"]), faults["E114"]
        if k - 29 < round(TIMEOUT / PERIOD):  # younger than the timeout: the last valid held
            assert level == 1 and mode == "degraded" and pressure == refused[29][0]
        if k >= 30 + round((TIMEOUT + RAMP) / PERIOD) + 1:
            assert level == 2 and stale in faults and pressure == 0.0, k
    assert "E114" not in refused[60][2]
    assert refused[-1][1] == 0 and refused[-1][3] == "normal" and refused[-1][0] > 1e6


@pytest.mark.parametrize("case", ["3 wheel joints", "empty arrays", "unknown wheel names"])
def test_malformed_from_the_start_is_the_safe_state_never_zeros_read_as_ok(case):
    """Malformed wheel messages from the first frame: never a wheel read as 0 rad/s under an
    OK status: ERROR (no valid wheel_speed_sensors yet), E114, the pressure 0, every frame."""
    key, breaks, _ = MALFORMED[case]
    for pressure, level, faults, mode in _run(lambda m: m.update({key: breaks(m[key])}),
                                              start=0, stop=50, frames=50):
        assert pressure == 0.0 and level == 2 and mode == "safe"
        assert faults["E101"] == "no valid wheel_speed_sensors message yet" and "E114" in faults


def test_a_lone_nan_message_before_any_complete_frame_is_not_ok():
    """Only a wheel-speed message of NaN, before any complete frame: the safe state and an
    ERROR status saying which topics have not come (before: OK, "normal")."""
    core = _core()
    msg = _messages(0.01)["wheel_speed_sensors"]
    msg.velocity = [math.nan] * 4
    assert core.answer_values({"wheel_speed_sensors": msg}, 0.01) == {"haldex": 0.0}
    status = core.diagnostic(0.01)
    assert status.level == 2 and status.values["mode"] == "safe"
    assert status.message == ("E104 no valid imu_sensor message yet; E105 no valid bus message "
                              "yet; E106 no valid driver message yet")


@pytest.mark.parametrize("field", ["throttle", "brake", "wheels"])
def test_a_first_complete_frame_with_nan_is_the_safe_state(field):
    """The first complete frame has NaN for an input: there is no last valid value to hold,
    so it is ERROR at once (E110 / E108) and the command is 0 — never a made-up 0.0 under a
    WARN, or full authority at the first frame."""
    core = _core()
    msgs = _messages(0.01)
    if field == "wheels":
        msgs["wheel_speed_sensors"].velocity = [math.nan] * 4
    else:
        msgs["driver"].position[("throttle", "brake").index(field)] = math.nan
    assert core.answer_values(msgs, 0.01) == {"haldex": 0.0}
    status = core.diagnostic(0.01)
    code = "E108" if field == "wheels" else "E110"
    assert status.level == 2 and status.values["mode"] == "safe" and code in status.message
    if field != "wheels":
        assert f"invalid {field} = nan and no valid value yet" in status.message


# --- shuffled joints: the same run, bit for bit ---------------------------------------------

@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    """A direct haldex run of tight_turn (the coupling follows the turn and the slip), and the
    same bag with every JointState message's joints shuffled (a different order each
    message)."""
    root = tmp_path_factory.mktemp("joints")
    plain = record(root / "plain", "tight_turn", duration=3.0)
    return {"plain": plain, "shuffled": _rewritten(plain, root / "shuffled", _shuffle_all)}


def _shuffle_all(topic, msg, rng):
    if topic not in SHUFFLED_TOPICS:
        return msg
    order = list(range(len(msg.name)))
    while len(order) > 1 and order == sorted(order):
        rng.shuffle(order)
    return _permuted(msg, order)


def _rewritten(bag: Path, out: Path, change) -> Path:
    """``bag`` copied to ``out`` message by message, each decoded one passed through
    ``change(topic, msg, rng)`` (the run's metadata kept)."""
    from awd_plant.ros.recorder import open_bag  # noqa: PLC0415

    rng = random.Random(14)
    writer = open_bag(out, read_info(bag).metadata)
    conns = {}
    with AnyReader([bag], default_typestore=TS) as reader:
        for conn, t, raw in reader.messages():
            if conn.topic not in conns:
                conns[conn.topic] = writer.add_connection(conn.topic, conn.msgtype, typestore=TS)
            msg = change(conn.topic, reader.deserialize(raw, conn.msgtype), rng)
            writer.write(conns[conn.topic], t, TS.serialize_cdr(msg, conn.msgtype))
    writer.close()
    return out


def _ecu_frames(bag: Path) -> list[tuple[float, dict]]:
    frames: dict[int, dict] = {}
    names = {name: key for key, name in ECU_TOPICS.items()}
    with AnyReader([bag], default_typestore=TS) as reader:
        conns = [c for c in reader.connections if c.topic in names]
        for conn, t, raw in reader.messages(connections=conns):
            frames.setdefault(t, {})[names[conn.topic]] = reader.deserialize(raw, conn.msgtype)
    return [(t * 1e-9, frames[t]) for t in sorted(frames)]


def test_shuffled_joints_give_bit_identical_commands_over_a_whole_run(bags):
    """The ECU core fed the run's frames as recorded and with every JointState topic's joints
    shuffled (each message differently, name and arrays alike): the same 300 commands, bit
    for bit, commands that follow the frames."""
    plain, shuffled = (_ecu_frames(bags[k]) for k in ("plain", "shuffled"))
    assert [t for t, _ in plain] == [t for t, _ in shuffled] and len(plain) == 300
    assert any(list(a["wheel_speed_sensors"].name) != list(b["wheel_speed_sensors"].name)
               for (_, a), (_, b) in zip(plain, shuffled, strict=True))
    answers = []
    for frames in (plain, shuffled):
        core = _core()
        answers.append([core.answer_values(msgs, t)["haldex"] for t, msgs in frames])
        assert core.monitor.faults == {}
    assert answers[0] == answers[1]
    assert len(set(answers[0])) > 20  # commands that depend on the frames


def test_a_bag_with_shuffled_joints_gives_the_same_kpis_and_regression(bags):
    plain, shuffled = analyze(bags["plain"]), analyze(bags["shuffled"])
    assert shuffled.kpis == plain.kpis
    assert set(shuffled.columns) == set(plain.columns)
    for name, values in plain.columns.items():
        np.testing.assert_array_equal(shuffled.columns[name], values, err_msg=name)
    assert plain.kpis["front_torque_share_mean"] != plain.kpis["front_torque_share_min"]
    result = regress(bags["shuffled"])
    (act,) = result.differences
    assert act.frames == 300 and act.max_abs == 0.0


@pytest.mark.parametrize(("tool", "topic"), [("analyze", "/vehicle/wheel_states"),
                                             ("analyze", "/vehicle/wheel_slip"),
                                             ("regress", "/sensors/wheel_speeds")])
def test_a_bag_with_a_missing_joint_is_one_line_naming_bag_topic_and_joint(
        bags, tmp_path, capsys, tool, topic):
    def drop_rr(name, msg, rng):
        if name != topic or (msg.header.stamp.sec, msg.header.stamp.nanosec) != (1, 5 * 10**8):
            return msg
        return _permuted(msg, [0, 1, 2])  # wheel_rr gone from the message at 1.5 s

    bag = _rewritten(bags["plain"], tmp_path / "missing", drop_rr)
    capsys.readouterr()
    assert main([tool, str(bag)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"error: {bag}: {topic}: the message at t = 1.500 s: missing joints "
                          "['wheel_rr']"), err


# --- through the EcuNode, with the plant's rclpy publishers ---------------------------------

def _lockstep(tmp_path, monkeypatch, name, tamper, scenario="mu_transition") -> Path:
    """A 1 s lockstep haldex run of ``scenario`` (on a domain reserved for it) whose
    JointState messages pass through ``tamper(key, t, msg)`` on their way out of the plant."""
    from rclpy.serialization import deserialize_message, serialize_message  # noqa: PLC0415
    from sensor_msgs.msg import JointState  # noqa: PLC0415

    from awd_plant.ros.lockstep import run_lockstep  # noqa: PLC0415
    from awd_plant.ros.node import PlantNode  # noqa: PLC0415

    original = PlantNode._publish
    joint_states = {k for k, v in TOPICS.items() if v[1].endswith("JointState")} | {
        "wheel_states", "wheel_slip", "driveline", "brakes", "powertrain"}

    def publish(self, key, msg):
        if key in joint_states and isinstance(msg, bytes):
            decoded = deserialize_message(msg, JointState)
            msg = serialize_message(tamper(key, self.car.time, decoded))
        original(self, key, msg)

    monkeypatch.setattr(PlantNode, "_publish", publish)
    run_lockstep(scenario, layout="haldex", ecu="haldex", duration=1.0, out=tmp_path / name)
    monkeypatch.setattr(PlantNode, "_publish", original)
    return tmp_path / name


def _rclpy_permuted(msg, order):
    msg.name = [msg.name[i] for i in order]
    for f in ("position", "velocity", "effort"):
        values = list(getattr(msg, f))
        if values:
            setattr(msg, f, [values[i] for i in order])
    return msg


def _commands_and_statuses(bag: Path):
    pressure, statuses = [], []
    with AnyReader([bag], default_typestore=TS) as reader:
        for conn, t, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.topic == "/ecu/haldex/pressure":
                pressure.append((t * 1e-9, msg.fluid_pressure))
            elif conn.topic == "/diagnostics":
                statuses += [(t * 1e-9, s.level, s.message, {v.key: v.value for v in s.values})
                             for s in msg.status if s.hardware_id == "awd_ecu"]
    return pressure, statuses


def test_the_ecu_node_gives_the_same_closed_loop_run_with_shuffled_joints(tmp_path,
                                                                          monkeypatch):
    """Lockstep through the EcuNode on tight_turn, every JointState the plant publishes
    reversed (name and arrays alike): the ECU's 100 commands (they follow the turn) are
    bit-identical to the plain run's, so is the whole closed loop, and the bags give the same
    KPIs."""
    plain = _lockstep(tmp_path, monkeypatch, "plain", lambda key, t, msg: msg, "tight_turn")
    shuffled = _lockstep(tmp_path, monkeypatch, "shuffled", lambda key, t, msg: _rclpy_permuted(
        msg, list(range(len(msg.name)))[::-1]), "tight_turn")
    (a, a_status), (b, b_status) = (_commands_and_statuses(bag) for bag in (plain, shuffled))
    assert len(a) == 100 and len({p for _, p in a}) > 20
    assert a == b and a_status == b_status
    assert all(level == 0 for _, level, _, _ in b_status)
    assert analyze(shuffled).kpis == analyze(plain).kpis


def test_the_ecu_node_refuses_three_wheel_joints_and_stays_out_of_ok(tmp_path, monkeypatch):
    """/sensors/wheel_speeds carries 3 joints from t = 0.3 s to 0.6 s: the node's statuses are
    WARN E114 at once, then ERROR with the stale E101; the pressure is 0 within 200 ms and no
    status is OK until the messages are whole again (before: one WARN, then OK while the
    pressure rose to the actuator maximum)."""
    def three(key, t, msg):
        if key == "wheel_speed_sensors" and 0.3 < t < 0.6:
            return _rclpy_permuted(msg, [0, 1, 2])
        return msg

    pressure, statuses = _commands_and_statuses(_lockstep(tmp_path, monkeypatch, "bag", three))
    during = [s for s in statuses if 0.295 < s[0] < 0.595]  # the stamps of 0.30 ... 0.59 s
    assert during and during[0][1] == 1 and during[0][3]["mode"] == "degraded"
    assert during[0][2].startswith("E114 malformed /sensors/wheel_speeds: missing joints "
                                   "['wheel_rr']")
    assert during[0][0] == pytest.approx(0.30)  # the first malformed frame's answer
    assert all(level > 0 and "E114" in message for _, level, message, _ in during)
    assert any(level == 2 and "E101 stale wheel_speed_sensors" in message
               for _, level, message, _ in during)
    assert max(p for t, p in pressure if 0.2 <= t <= 0.3) > 1e5
    assert all(p == 0.0 for t, p in pressure if 0.5 <= t < 0.6)
    assert statuses[-1][1] == 0 and statuses[-1][0] < 0.75  # whole again: OK
    assert max(p for t, p in pressure if t >= 0.8) > 1e5
