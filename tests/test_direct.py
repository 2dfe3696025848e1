"""Headless runs (direct transport): bags, KPIs, robustness, bad scenario and vehicle files."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from awd_plant.physics.road import Road
from awd_plant.ros.recorder import BagRecorder
from awd_plant.runner.config import ConfigError, load_scenario, load_vehicle, scenario_names
from awd_plant.runner.direct import run_direct
from awd_plant.runner.paths import layout_names
from awd_tools.cli import main
from conftest import ROOT

TOPICS = {"/clock", "/vehicle/wheel_states", "/vehicle/wheel_slip", "/vehicle/odometry",
          "/vehicle/imu", "/vehicle/driveline", "/driver/inputs", "/vehicle/brakes",
          "/vehicle/powertrain", "/diagnostics", "/sensors/wheel_speeds", "/sensors/imu",
          "/sensors/bus"}


def test_run_records_a_bag_every_reader_opens(tmp_path):
    out = tmp_path / "run"
    kpis = run_direct(load_scenario("mu_transition_spin"), layout="haldex", duration=2.0,
                      recorder=BagRecorder(out), ecu="fixed", commands={"haldex": 2e5})
    assert kpis["finite"] and kpis["sim_time"] == pytest.approx(2.0)
    ts = get_typestore(Stores.ROS2_JAZZY)
    counts: dict[str, int] = {}
    stamps = []
    powertrain: dict[int, dict] = {}
    engine: dict[int, tuple[float, float]] = {}
    with AnyReader([out], default_typestore=ts) as reader:
        for conn, t, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            counts[conn.topic] = counts.get(conn.topic, 0) + 1
            if conn.topic == "/vehicle/powertrain":
                powertrain[t] = dict(zip(msg.name, zip(msg.position, msg.velocity, msg.effort,
                                                       strict=True), strict=True))
            if conn.topic == "/vehicle/driveline":
                k = list(msg.name).index("engine")
                engine[t] = (msg.velocity[k], msg.effort[k])
            if conn.topic == "/vehicle/wheel_states":
                stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
                assert t == round(stamp * 1e9)  # log time = sim stamp
                stamps.append(stamp)
                assert list(msg.name) == ["wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr"]
    assert TOPICS | {"/ecu/haldex/pressure", "/vehicle/clutch/coupling/temperature"} == set(
        counts)
    assert counts["/vehicle/clutch/coupling/temperature"] == 20  # 10 Hz
    # the powertrain's bus signals: the engine as on /vehicle/driveline, the one fixed gear
    assert set(powertrain) == set(engine) and len(engine) == 200
    for t, signals in powertrain.items():
        assert signals["engine"][1:] == pytest.approx(engine[t])
        assert signals["gear"][0] == 1.0 and signals["tcs"][0] == 0.0  # this run has no TCS
    assert max(s["engine"][1] for s in powertrain.values()) > 200.0  # rad/s: it revs
    assert counts["/vehicle/wheel_states"] == 200  # 100 Hz for 2 s
    assert stamps[0] == pytest.approx(0.01) and stamps[-1] == pytest.approx(2.0)
    with (next(out.glob("*.mcap"))).open("rb") as f:
        decoded = sum(1 for _ in make_reader(f, decoder_factories=[DecoderFactory()])
                      .iter_decoded_messages())
    assert decoded == sum(counts.values())
    meta = yaml.safe_load((out / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["custom_data"]["awd.scenario"] == "mu_transition_spin"
    assert meta["custom_data"]["awd.layout"] == "haldex"
    assert len(meta["custom_data"]["awd.config_hash"]) == 16


def test_run_refuses_to_overwrite(tmp_path, capsys):
    out = tmp_path / "exists"
    out.mkdir()
    assert main(["run", "coast_down", "--duration", "0.1", "--out", str(out)]) == 2
    assert "refusing to overwrite" in capsys.readouterr().err


def test_run_json_and_scenarios_listing(tmp_path, capsys):
    assert main(["scenarios"]) == 0
    listed = [line.split()[0] for line in capsys.readouterr().out.splitlines()]
    assert listed == scenario_names()
    assert {"mu_transition", "split_mu_launch", "mu_jump", "steady_state_circle", "step_steer",
            "double_lane_change", "tight_turn", "coast_down"} <= set(listed)
    assert main(["run", "step_steer", "--layout", "torsen", "--duration", "0.5", "--no-bag",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["layout"] == "torsen" and out["finite"] is True


@pytest.mark.parametrize(("text", "field", "words"), [
    ("mass: -1000", "mass", "expected a value in [100, 50000] kg"),
    ("colour: red", "colour", "unknown key"),
    ("mass: heavy", "mass", "expected a mass"),
    ("layout: hyperdrive", "layout", "unknown layout"),
])
def test_bad_vehicle_files_name_file_and_field(tmp_path, text, field, words):
    base = (ROOT / "config" / "vehicles" / "thesis.yaml").read_text()
    key = text.split(":")[0]
    lines = [line for line in base.splitlines() if not line.startswith(f"{key}:")]
    path = tmp_path / "car.yaml"
    path.write_text("\n".join([*lines, text]) + "\n")
    with pytest.raises(ConfigError) as info:
        load_vehicle(path)
    assert str(path) in str(info.value) and info.value.field == field
    assert words in str(info.value)


def test_missing_vehicle_field(tmp_path):
    base = (ROOT / "config" / "vehicles" / "thesis.yaml").read_text()
    path = tmp_path / "car.yaml"
    path.write_text("\n".join(line for line in base.splitlines()
                              if not line.startswith("cg_height")) + "\n")
    with pytest.raises(ConfigError, match=r"field 'cg_height': missing"):
        load_vehicle(path)


@pytest.mark.parametrize(("change", "field", "words"), [
    ({"road": {"default": "lava"}}, "default", "unknown surface 'lava'"),
    ({"duration": -1}, "duration", "expected a value in [0.01, 3600] s"),
    ({"layout": "nope"}, "layout", "unknown layout"),
    ({"colour": "red"}, "colour", "unknown key"),
    ({"driver": {"throttle": 2.0}}, "throttle", "expected values in [0, 1]"),
    ({"driver": {"traction_control": {"kd": 1.0}}}, "kd", "unknown key"),
    ({"driver": {"traction_control": {"target_slip": 1.5}}}, "target_slip",
     "expected a value in [0"),
    ({"driver": {"edl": {"kp": -1.0}}}, "kp", "expected a value in [0, inf] Pa/(m/s)"),
    ({"driver": {"edl": {"bogus": 1}}}, "bogus", "unknown key in the brake traction control"),
    ({"driver": {"abs": "maybe"}}, "abs", "expected true or false"),
])
def test_bad_scenario_files_fail_before_the_run(tmp_path, change, field, words):
    data = yaml.safe_load((ROOT / "config" / "scenarios" / "mu_transition.yaml").read_text())
    data.update(change)
    path = tmp_path / "scenario.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError) as info:
        load_scenario(path)
    assert str(path) in str(info.value) and info.value.field == field
    assert words in str(info.value)
    assert main(["run", str(path), "--no-bag"]) == 2


def _robust(scenario, layout: str, duration: float, surface: str | None = None) -> None:
    sc = scenario if surface is None else replace(scenario, road=Road(surface))
    kpis = run_direct(sc, layout=layout, duration=duration)
    assert kpis["finite"], (sc.name, layout, surface)
    # no runaway: the engine's 6500 rpm through 2.66 and the 1.33 final drive, doubled by an
    # open axle differential whose other wheel stands still
    bound = 2.0 * (6500 * math.pi / 30) / 2.66 / 1.33
    assert kpis["max_wheel_speed_rps"] < 1.02 * bound, (sc.name, layout, surface, kpis)


@pytest.mark.parametrize("layout", layout_names())
def test_every_layout_runs_the_hardest_launch(layout):
    _robust(load_scenario("mu_transition"), layout, 3.0)


@pytest.mark.parametrize("scenario", scenario_names())
def test_every_scenario_runs(scenario):
    _robust(load_scenario(scenario), "haldex", 3.0)


@pytest.mark.slow
@pytest.mark.parametrize("layout", layout_names())
def test_every_layout_scenario_and_surface_for_20_s(layout):
    """The full sweep (slow: `pytest -m slow`); the two tests above cover it in the default
    run with every layout and every scenario."""
    for scenario in scenario_names():
        for surface in ("ice", "snow", "wet", "dry", "dry_common"):
            _robust(load_scenario(scenario), layout, 20.0, surface)


def test_kpis_are_finite_numbers():
    kpis = run_direct(load_scenario("split_mu_launch"), layout="open_ideal", duration=1.0)
    for key in ("distance_m", "final_speed_mps", "peak_front_slip", "peak_rear_slip"):
        assert math.isfinite(kpis[key])
    assert Path(ROOT / "bags").is_dir()
