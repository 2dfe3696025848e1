"""Every run KPI against a value computed independently: from the recorded bag read with
rosbags (not the analysis's mcap reader), from the per-tick series by another formula, or from
the plant's own energy ledger — on short direct runs (a launch, a slipping coupling, a step
steer). A KPI scaled by any factor (a mutation check halves and doubles each) fails here.

The ISO metrics (step steer, understeer and roll gradients) and the tight-turn scrub are held
by known-answer series in test_kpis.py."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from awd_plant.ros.recorder import BagRecorder
from awd_plant.runner import direct
from awd_plant.runner.config import load_scenario
from awd_plant.runner.series import RunSeries
from awd_tools.bags.analysis import analyze

TS = get_typestore(Stores.ROS2_JAZZY)
WHEELS = ("fl", "fr", "rl", "rr")


class Run:
    """A direct run recorded to a bag: its KPIs, its series, the plant it ran on, the bag's
    analysis and the bag's topics decoded with rosbags ({topic: [message]})."""

    def __init__(self, out: Path, monkeypatch: pytest.MonkeyPatch, scenario: str, layout: str,
                 ecu: str, duration: float, commands: dict[str, float] | None = None) -> None:
        built = []
        original = direct.build_vehicle

        def build(*args, **kwargs):
            built.append(original(*args, **kwargs))
            return built[-1]

        monkeypatch.setattr(direct, "build_vehicle", build)
        self.series = RunSeries()
        self.kpis = direct.run_direct(load_scenario(scenario), layout=layout, ecu=ecu,
                                      duration=duration, commands=commands,
                                      recorder=BagRecorder(out), series=self.series)
        monkeypatch.undo()
        self.car = built[0]
        self.bag = analyze(out).kpis
        self.topics: dict[str, list] = {}
        with AnyReader([out], default_typestore=TS) as reader:
            for conn, _, raw in reader.messages():
                self.topics.setdefault(conn.topic, []).append(
                    reader.deserialize(raw, conn.msgtype))

    def array(self, topic: str, field: str) -> np.ndarray:
        """A JointState field over the frames, one row per message (wheels fl, fr, rl, rr)."""
        return np.array([list(getattr(m, field)) for m in self.topics[topic]], dtype=float)


@pytest.fixture(scope="module")
def monkeymodule():
    with pytest.MonkeyPatch.context() as mp:
        yield mp


@pytest.fixture(scope="module")
def launch(tmp_path_factory, monkeymodule):
    """5 s of the haldex launch: from standstill past 50 km/h, the coupling engaged."""
    return Run(tmp_path_factory.mktemp("launch") / "bag", monkeymodule, "launch", "haldex",
               "haldex", 5.0)


@pytest.fixture(scope="module")
def slipping(tmp_path_factory, monkeymodule):
    """3 s of the thesis μ-transition with the coupling at a fixed low pressure: it slips."""
    return Run(tmp_path_factory.mktemp("slip") / "bag", monkeymodule, "mu_transition_spin",
               "haldex", "fixed", 3.0, {"haldex": 2.0e5})


@pytest.fixture(scope="module")
def steer(tmp_path_factory, monkeymodule):
    """3 s of the step steer with torque vectoring: yaw, side slip, overshoot."""
    return Run(tmp_path_factory.mktemp("steer") / "bag", monkeymodule, "step_steer", "tv_rear",
               "torque_vectoring", 3.0)


def _close(kpi: object, expected: float, digits: int, rel: float = 0.0) -> None:
    """``kpi`` (rounded to ``digits``) equals ``expected`` to its rounding, or to ``rel``."""
    assert isinstance(kpi, float | int)
    assert kpi == pytest.approx(expected, abs=0.6 * 10.0**-digits, rel=rel)


def test_distance_is_the_integral_of_the_speed(launch):
    """Σ|Δp| of the positions against ∫|v|dt by the trapezoid rule from the start at rest."""
    s = launch.series
    t = np.array([0.0, *s.t])
    v = np.array([0.0, *s.v])
    travelled = float(np.sum(0.5 * (v[1:] + v[:-1]) * np.diff(t)))
    assert travelled > 50.0  # m: a real launch
    assert launch.kpis["distance_m"] == pytest.approx(travelled, rel=5e-3)
    odom = [(m.pose.pose.position.x, m.pose.pose.position.y)
            for m in launch.topics["/vehicle/odometry"]]
    steps = [math.dist(a, b) for a, b in zip([(0.0, 0.0), *odom], odom, strict=False)]
    _close(launch.bag["distance_m"], math.fsum(steps), 3)


def test_speed_acceleration_and_launch_times(launch):
    vx = [m.twist.twist.linear.x for m in launch.topics["/vehicle/odometry"]]
    t = launch.series.t
    _close(launch.kpis["final_speed_mps"], vx[-1], 3)
    assert vx[-1] > 20.0
    # the mean acceleration is the speed gained over the run: ∫a dt of the IMU's reading
    # (which carries the small tilt and the driveline's oscillation) averages near it
    _close(launch.kpis["mean_accel_mps2"], (vx[-1] - vx[0]) / t[-1], 4)
    imu_ax = [m.linear_acceleration.x for m in launch.topics["/vehicle/imu"]]
    _close(launch.kpis["peak_accel_mps2"], max(imu_ax), 4)
    target = 50 / 3.6
    first = next(k for k, v in enumerate(vx) if v >= target)
    rest = [k for k in range(first) if abs(vx[k]) < 0.01]
    start = t[rest[-1]] if rest else 0.0
    _close(launch.kpis["time_0_50_kmh_s"], t[first] - start, 3)
    assert launch.kpis["time_0_100_kmh_s"] is None and max(vx) < 100 / 3.6
    beta = [abs(math.atan2(m.twist.twist.linear.y, m.twist.twist.linear.x))
            for m in launch.topics["/vehicle/odometry"] if m.twist.twist.linear.x > 1.0]
    assert launch.kpis["spun"] is False and launch.kpis["spin_time_s"] is None
    assert max(beta) < 0.5


def test_slip_kpis_from_the_recorded_wheel_slips(launch):
    """Peak front, rear and axle-difference slips, the mean |κ|, and the bag's per-wheel peak
    and RMS, recomputed with numpy from /vehicle/wheel_slip."""
    slip = launch.array("/vehicle/wheel_slip", "position")
    assert slip.shape == (500, 4)
    _close(launch.kpis["peak_front_slip"], np.abs(slip[:, :2]).max(), 4)
    _close(launch.kpis["peak_rear_slip"], np.abs(slip[:, 2:]).max(), 4)
    axle = slip[:, :2].mean(axis=1) - slip[:, 2:].mean(axis=1)
    _close(launch.kpis["peak_slip_difference"], np.abs(axle).max(), 4)
    _close(launch.kpis["mean_abs_slip"], np.abs(slip).mean(), 5)
    assert launch.kpis["peak_front_slip"] > launch.kpis["mean_abs_slip"] > 0.01
    for i, w in enumerate(WHEELS):
        _close(launch.bag[f"peak_slip_{w}"], np.abs(slip[:, i]).max(), 4)
        _close(launch.bag[f"rms_slip_{w}"], math.sqrt(float(np.mean(slip[:, i] ** 2))), 4)
        assert launch.bag[f"rms_slip_{w}"] > 0.0


def test_coupling_torque_wheel_speed_and_front_share_from_the_recorded_plant(launch):
    """The peak coupling torque from /vehicle/driveline (every entry but the engine), the
    fastest wheel from /vehicle/wheel_states, the front share of the hub drive torque."""
    peak = max(abs(e) for m in launch.topics["/vehicle/driveline"]
               for n, e in zip(m.name, m.effort, strict=True) if n != "engine")
    assert peak > 500.0  # N·m: the coupling carries the launch
    _close(launch.kpis["peak_coupling_torque_Nm"], peak, 3)
    omega = launch.array("/vehicle/wheel_states", "velocity")
    _close(launch.kpis["max_wheel_speed_rps"], np.abs(omega).max(), 3)
    hub = launch.array("/vehicle/wheel_states", "effort")
    front, total = hub[:, 0] + hub[:, 1], hub.sum(axis=1)
    shares = [f / a for f, a in zip(front, total, strict=True) if a > 1.0]
    assert 0.3 < float(np.mean(shares)) < 0.99  # front-driven, the coupling feeding the rear
    _close(launch.bag["front_torque_share_mean"], float(np.mean(shares)), 4)
    _close(launch.bag["front_torque_share_min"], min(shares), 4)
    _close(launch.bag["front_torque_share_max"], max(shares), 4)


def test_the_live_and_the_bag_kpis_agree(launch):
    """The run's printed KPIs and the bag's analysis of the same run (two code paths: the
    frames as run, and the bag decoded) agree on every shared figure."""
    shared = [k for k, v in launch.kpis.items() if k in launch.bag and isinstance(v, float)]
    assert len(shared) >= 15
    for k in shared:
        assert launch.bag[k] == pytest.approx(launch.kpis[k], abs=1e-9), k


def test_slip_energy_against_the_plants_ledger(slipping):
    """The bag's ∫|T·Δω|dt over the 100 Hz frames against the heat the plant's network booked
    in its clutches at 1 kHz (its energy ledger, awd_plant driveline/network.py)."""
    heat = float(np.sum(slipping.car.net.clutch_heat))
    assert heat > 1000.0  # J: the pack really slipped
    assert slipping.bag["clutch_slip_energy_kJ"] == pytest.approx(heat * 1e-3, rel=0.03)
    assert slipping.kpis["clutch_slip_energy_kJ"] == pytest.approx(heat * 1e-3, rel=0.03)
    assert slipping.kpis["energy"]["driveline_losses_kJ"] >= 0.97 * heat * 1e-3


def test_peak_pack_temperature_is_the_plants_pack(slipping):
    """The run's peak pack temperature is the plant's thermal state (clutch_thermal.py), not an
    estimate: the coupling slips throughout, so the pack heats monotonically and its peak is
    its temperature at the run's end (the last frame is on the 10 Hz grid), at least the heat
    it took in, less what it gave off, over its capacity."""
    packs = slipping.car.packs
    assert slipping.kpis["peak_pack_temperature_C"] == pytest.approx(packs.temperature[0],
                                                                      abs=0.006)
    rise = (packs.heat_in[0] - packs.cooled[0]) / packs.params.heat_capacity
    assert slipping.kpis["peak_pack_temperature_C"] == pytest.approx(
        packs.params.ambient + rise, abs=0.006)
    assert rise > 0.25  # K: the pack really heated


def test_yaw_kpis_from_the_recorded_imu_and_odometry(steer):
    """Peak yaw rate from /vehicle/imu; peak side slip from /vehicle/odometry; the two RMS
    yaw-rate errors and the peak over the passive reference recomputed from the recorded
    speed and steering with the car's wheelbase and understeer gradient."""
    r = np.array([m.angular_velocity.z for m in steer.topics["/vehicle/imu"]])
    _close(steer.kpis["peak_yaw_rate_rps"], np.abs(r).max(), 4)
    assert steer.kpis["peak_yaw_rate_rps"] > 0.2
    vx = np.array([m.twist.twist.linear.x for m in steer.topics["/vehicle/odometry"]])
    vy = np.array([m.twist.twist.linear.y for m in steer.topics["/vehicle/odometry"]])
    v = np.hypot(vx, vy)
    _close(steer.kpis["peak_sideslip_rad"], np.abs(np.arctan2(vy, np.maximum(v, 0.1))).max(), 5)
    steering = np.array([dict(zip(m.name, m.position, strict=True))["steering"]
                         for m in steer.topics["/driver/inputs"]])
    wheelbase, k_us = steer.series.wheelbase, steer.series.understeer
    assert k_us > 0.0 and wheelbase == steer.car.params.wheelbase

    def reference(k: float) -> np.ndarray:
        cap = 9.81 / np.maximum(v, 1.0)
        return np.clip(v * steering / (wheelbase + k * v * v), -cap, cap)

    for key, k in (("yaw_rate_rms_error_rps", 0.0), ("yaw_rate_rms_error_understeer_rps", k_us)):
        error = math.sqrt(float(np.mean((reference(k) - r) ** 2)))
        assert error > 1e-3, key
        _close(steer.kpis[key], error, 5)
    overshoot = float(np.abs(r).max() / np.abs(reference(k_us)).max() - 1.0)
    _close(steer.kpis["yaw_peak_overshoot_understeer"], overshoot, 4)
    assert steer.kpis["yaw_peak_overshoot_understeer"] > 0.1
