"""Launch-free ROS 2 integration: plant, ECU and recorder nodes in-process (a Context per run),
lockstep over real DDS, against the direct transport."""

from __future__ import annotations

import dataclasses
import gc
import itertools
import os

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from awd_plant.ros.lockstep import run_lockstep
from awd_plant.ros.recorder import BagRecorder
from awd_plant.runner.config import load_scenario
from awd_plant.runner.direct import run_direct
from conftest import ROOT

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "OFF"  # in-process: no network discovery
TS = get_typestore(Stores.ROS2_JAZZY)


def _decoded(bag) -> dict[str, list[tuple]]:
    """{topic: [(stamp ns, values...)]} for the sensor and command topics."""
    out: dict[str, list[tuple]] = {}
    with AnyReader([bag], default_typestore=TS) as reader:
        for conn, t, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.msgtype == "sensor_msgs/msg/JointState":
                row = (t, *msg.position.tolist(), *msg.velocity.tolist(), *msg.effort.tolist())
            elif conn.msgtype == "sensor_msgs/msg/FluidPressure":
                row = (t, msg.fluid_pressure)
            elif conn.msgtype == "nav_msgs/msg/Odometry":
                row = (t, msg.pose.pose.position.x, msg.pose.pose.position.y,
                       msg.twist.twist.linear.x, msg.twist.twist.angular.z)
            elif conn.msgtype == "rosgraph_msgs/msg/Clock":
                row = (t, msg.clock.sec, msg.clock.nanosec)
            else:
                continue
            out.setdefault(conn.topic, []).append(row)
    return out


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    base = tmp_path_factory.mktemp("bags")
    args = {"layout": "haldex", "ecu": "fixed", "commands": {"haldex": 2e5}, "duration": 0.6}
    lock1 = run_lockstep("split_mu_launch", out=base / "lock1", **args)
    lock2 = run_lockstep("split_mu_launch", out=base / "lock2", **args)
    direct = run_direct(load_scenario("split_mu_launch"), recorder=BagRecorder(base / "direct"),
                        **args)
    return base, lock1, lock2, direct


def test_every_contract_topic_is_published_stamped_with_sim_time(runs):
    base, lock1, _, _ = runs
    data = _decoded(base / "lock1")
    for topic in ("/vehicle/wheel_states", "/vehicle/wheel_slip", "/vehicle/driveline",
                  "/driver/inputs", "/vehicle/odometry", "/clock", "/ecu/haldex/pressure"):
        assert len(data[topic]) == 60, topic
    clock = [sec + ns * 1e-9 for _, sec, ns in data["/clock"]]
    steps = [b - a for a, b in itertools.pairwise(clock)]
    assert clock[0] == pytest.approx(0.01)
    assert all(s == pytest.approx(0.01, abs=1e-9) for s in steps)  # one control period
    assert lock1["recorded"]["/vehicle/wheel_states"] == lock1["published"]["wheel_states"]


def test_lockstep_is_deterministic_and_equals_direct(runs):
    base, _, _, _ = runs
    lock1, lock2, direct = (_decoded(base / n) for n in ("lock1", "lock2", "direct"))
    for topic in ("/vehicle/wheel_states", "/vehicle/wheel_slip", "/vehicle/odometry",
                  "/ecu/haldex/pressure", "/driver/inputs"):
        assert lock1[topic] == lock2[topic], topic
        assert lock1[topic] == direct[topic], topic


def _fields(value):
    """A decoded message as nested tuples of its fields (arrays as tuples), to compare exactly;
    empty arrays left out (the direct recorder writes the estimate's unused fields as zeros,
    the ECU node leaves them empty: the same message to a reader)."""
    if dataclasses.is_dataclass(value):
        return tuple(f for f in (_fields(getattr(value, n.name))
                                 for n in dataclasses.fields(value)) if f != ())
    if isinstance(value, np.ndarray | list | tuple):
        return tuple(_fields(v) for v in value)
    return value


def _frames(bag) -> dict[str, list[tuple]]:
    """{topic: [(log time ns, every field)]} for every topic of the bag."""
    out: dict[str, list[tuple]] = {}
    with AnyReader([bag], default_typestore=TS) as reader:
        for conn, t, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.topic == "/diagnostics":  # the ECU's statuses; the plant's carry its
                # transport's own keys (refused commands on the ROS path)
                msg.status = [s for s in msg.status if s.hardware_id == "awd_ecu"]
            elif conn.topic == "/ecu/estimate":
                msg.velocity = msg.effort = np.array([])
            out.setdefault(conn.topic, []).append((t, _fields(msg)))
    return out


def _commands(bag, topic: str) -> list[float]:
    """The values (Pa or N·m) of the command messages on ``topic``, in order."""
    with AnyReader([bag], default_typestore=TS) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        msgs = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages(conns)]
    return [m.fluid_pressure if hasattr(m, "fluid_pressure") else m.wrench.torque.z
            for m in msgs]


@pytest.mark.parametrize(("scenario", "layout", "ecu", "command"), [
    # the coupling follows the turn and the slip; the actuator torque the yaw rate
    ("tight_turn", "haldex", "haldex", "/ecu/haldex/pressure"),
    ("step_steer", "tv_tc", "torque_vectoring", "/ecu/tv/torque"),
])
def test_lockstep_equals_direct_with_commands_that_depend_on_the_frames(
        scenario, layout, ecu, command, tmp_path):
    """Every message of every topic, decoded, is the same over lockstep and direct: sensors,
    the ECU's commands and estimate, its statuses. A command lost, late or altered on the ROS
    path changes the frames after it."""
    lock = run_lockstep(scenario, layout=layout, ecu=ecu, duration=1.0, out=tmp_path / "lock")
    live = run_direct(load_scenario(scenario), layout=layout, ecu=ecu, duration=1.0,
                      recorder=BagRecorder(tmp_path / "direct"))
    lockstep, direct = _frames(tmp_path / "lock"), _frames(tmp_path / "direct")
    assert set(lockstep) == set(direct)
    values = _commands(tmp_path / "lock", command)
    assert len(values) == 100 and len(set(values)) > 20  # commands that follow the frames
    assert values[0] != 0.0  # the very first command matters too
    for topic in sorted(lockstep):
        assert lockstep[topic] == direct[topic], topic
    for key in ("distance_m", "peak_coupling_torque_Nm", "peak_yaw_rate_rps", "mean_abs_slip"):
        assert lock[key] == live[key], key


def test_ecu_that_stops_answering_times_out_with_a_clear_error(monkeypatch, tmp_path):
    from awd_ecu.ros.node import EcuNode  # noqa: PLC0415 - the test silences the real ECU

    monkeypatch.setattr(EcuNode, "_answer", lambda self, frame: None)
    from awd_plant.ros.executor import LockstepTimeoutError  # noqa: PLC0415

    with pytest.raises(LockstepTimeoutError, match=r"did not answer the frame at t = 0\.010 s"):
        run_lockstep("coast_down", duration=0.1, timeout=0.3, out=tmp_path / "bag")
    # the plant said so on /diagnostics, at ERROR level, and the bag is readable
    with AnyReader([tmp_path / "bag"], default_typestore=TS) as reader:
        statuses = [s for c, _, raw in reader.messages() if c.topic == "/diagnostics"
                    for s in reader.deserialize(raw, c.msgtype).status]
    assert any(s.level == 2 and "lockstep timeout" in s.message for s in statuses)


def test_ecu_in_its_own_process_gives_the_same_lockstep_run(runs, tmp_path):
    base, _, _, _ = runs
    run_lockstep("split_mu_launch", layout="haldex", ecu="fixed", commands={"haldex": 2e5},
                 duration=0.6, out=tmp_path / "proc", processes=True)
    proc, lock = _decoded(tmp_path / "proc"), _decoded(base / "lock1")
    for topic in ("/vehicle/wheel_states", "/vehicle/odometry", "/ecu/haldex/pressure"):
        assert proc[topic] == lock[topic], topic


def test_realtime_transport_runs_on_the_wall_clock():
    import time  # noqa: PLC0415

    t0 = time.monotonic()
    kpis = run_lockstep("step_steer", layout="tv_tc", ecu="fixed", commands={"tv": 50.0},
                        duration=0.5, transport="realtime")
    wall = time.monotonic() - t0
    assert kpis["frames"] == 50 and kpis["finite"]
    assert 0.45 <= kpis["wall_time"] <= 1.5 and wall >= 0.45  # paced by the wall clock
    assert kpis["real_time_factor"] == pytest.approx(1.0, abs=0.2)


def test_a_20_s_run_loses_nothing_and_every_reader_decodes_it(tmp_path):
    """No loss: each topic's count in the bag equals what was published, the types are the
    contract's, and rosbags and mcap + mcap-ros2-support decode every message."""
    import yaml  # noqa: PLC0415
    from mcap.reader import make_reader  # noqa: PLC0415
    from mcap_ros2.decoder import DecoderFactory  # noqa: PLC0415

    out = tmp_path / "long"
    kpis = run_lockstep("mu_transition", layout="haldex", ecu="fixed",
                        commands={"haldex": 3e5}, duration=20.0, out=out)
    contract = yaml.safe_load((ROOT / "config" / "contract.yaml").read_text())
    types = {spec["name"]: spec["type"] for spec in [*contract["topics"].values(),
                                                     *contract["ecu_outputs"].values()]}
    types["/ecu/haldex/pressure"] = "sensor_msgs/msg/FluidPressure"
    types["/vehicle/clutch/coupling/temperature"] = "sensor_msgs/msg/Temperature"
    for wheel in ("fl", "fr", "rl", "rr"):  # the brakes an ECU may command (this one does not)
        types[f"/ecu/brake_{wheel}/pressure"] = "sensor_msgs/msg/FluidPressure"
    counts: dict[str, int] = {}
    with AnyReader([out], default_typestore=TS) as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == types
        for conn, _, raw in reader.messages():
            reader.deserialize(raw, conn.msgtype)
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
    names = {**{k: spec["name"] for k, spec in contract["topics"].items()},
             "clutch_temperature:coupling": "/vehicle/clutch/coupling/temperature"}
    assert set(kpis["published"]) == set(names)
    for key, n in kpis["published"].items():
        if key != "diagnostics":  # 100 Hz, the pack temperature 10 Hz
            assert counts[names[key]] == n == (200 if key.startswith("clutch") else 2000), key
    assert counts["/ecu/haldex/pressure"] == 2000
    assert counts["/diagnostics"] == kpis["recorded"]["/diagnostics"] >= 40  # plant + ECU, 1 Hz
    with next(out.glob("*.mcap")).open("rb") as f:
        decoded = sum(1 for _ in make_reader(f, decoder_factories=[DecoderFactory()])
                      .iter_decoded_messages())
    assert decoded == sum(counts.values())


class _Plant:
    """A TickedPlant of ``ticks`` frames, answered from frame ``answered_from`` on, that
    notes how many objects the collector had frozen at each tick."""

    duration, control_period = 0.03, 0.01

    def __init__(self, ticks: int, answered_from: int = 1) -> None:
        self.ticks, self.answered_from, self.frozen = ticks, answered_from, []

    def tick(self) -> float:
        self.frozen.append(gc.get_freeze_count())
        return 0.01 * len(self.frozen)

    def answered(self, tick: int) -> bool:
        return tick >= self.answered_from

    def report_timeout(self, stamp: float) -> None:
        pass


class _Executor:
    def spin_once(self, timeout_sec: float | None = None) -> None:
        pass


@pytest.mark.parametrize("drive", ["lockstep", "realtime"])
def test_the_tick_loops_run_with_the_heap_frozen_and_unfreeze_it_after(drive):
    """executor.frozen_heap: every tick runs with what existed before the loop frozen (a full
    collection then skips it), and the loop leaves nothing frozen, also when it fails."""
    from awd_plant.ros import executor  # noqa: PLC0415

    assert gc.get_freeze_count() == 0
    plant = _Plant(3)
    if drive == "lockstep":
        executor.drive_lockstep(_Executor(), plant, timeout=1.0)
    else:
        executor.drive_realtime(_Executor(), plant)
    assert len(plant.frozen) == 3 and min(plant.frozen) > 1000
    assert gc.get_freeze_count() == 0
    if drive == "lockstep":  # a timeout raised from inside the loop
        with pytest.raises(executor.LockstepTimeoutError):
            executor.drive_lockstep(_Executor(), _Plant(3, answered_from=2), timeout=0.0)
        assert gc.get_freeze_count() == 0
