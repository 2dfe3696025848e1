"""Issue 12: the production sensors (awd_plant/physics/sensors.py) against their closed forms,
the ECU's inputs (only the sensors' bus and the pedals), and its estimates against the plant's
truth with the production sensors on."""

from __future__ import annotations

import math
from dataclasses import replace
from itertools import pairwise

import numpy as np
import pytest

from awd_ecu.control.frame import TOPICS
from awd_plant.physics import sensors
from awd_plant.physics.sensors import BusSample, SensorParams, SensorSuite, Truth
from awd_plant.ros.contract import load_contract
from awd_plant.ros.recorder import BagRecorder
from awd_plant.runner.config import ConfigError, load_scenario, load_vehicle
from awd_plant.runner.direct import run_direct
from awd_tools.bags.analysis import analyze

H = 0.01  # s, the bus period
QUIET = SensorParams(pitch_error=0.0, edge_jitter=0.0, accel_noise=0.0, accel_bias=(0.0, 0.0),
                     gyro_noise=0.0, gyro_bias=0.0, latency=0.0)


def _truth(t: float, angle: float, speed: float, **kw) -> Truth:
    base = dict(t=t, wheel_angle=(angle,) * 4, wheel_speed=(speed,) * 4, ax=0.0, ay=0.0,
                yaw_rate=0.0, roll=0.0, pitch=0.0, steering=0.0, engine_speed=100.0,
                engine_torque=50.0, engine_request=60.0, gear=3, abs_active=False)
    return Truth(**{**base, **kw})


def _wheel_readings(params: SensorParams, speeds: list[float]) -> list[float]:
    """The wheel-speed readings of a wheel turning at each speed in turn for 0.5 s."""
    suite, angle, t, out = SensorSuite(params, H), 0.3, 0.0, []
    for w in speeds:
        for _ in range(50):
            t += H
            angle += w * H
            out.append(suite.sample(_truth(t, angle, w)).wheel_speed[0])
    return out


def test_a_steady_wheel_reads_its_speed_and_the_pitch_error_makes_noise_of_its_size():
    """Without pitch error, the edge-period reading of a steady wheel is exact; with σ_ε = 0.3 %
    of a pitch each reading is off by the two edges' errors over the teeth between them, so
    the noise is ≈ √2·σ_ε/n of ω, n the teeth passing a period."""
    exact = _wheel_readings(QUIET, [50.0])
    assert exact[5:] == pytest.approx([50.0] * 45, rel=1e-9)
    noisy = np.array(_wheel_readings(replace(QUIET, pitch_error=0.003), [50.0])[5:])
    teeth = 50.0 * H / (2 * math.pi / 48)  # 3.8 teeth per period
    expected = math.sqrt(2) * 0.003 / teeth * 50.0
    assert np.std(noisy) == pytest.approx(expected, rel=0.5)
    assert np.mean(noisy) == pytest.approx(50.0, abs=0.05)


def test_quantisation_grows_as_the_wheel_slows_and_it_reads_zero_after_the_timeout():
    """At 1 rad/s an edge comes every 0.13 s: between edges the reading is bounded by
    p/(t − τ_last) and after 0.2 s without an edge the wheel reads 0; a reversing wheel reads
    negative (direction-sensing sensor)."""
    slow = _wheel_readings(QUIET, [1.0])
    pitch = 2 * math.pi / 48
    assert max(slow) <= 1.0 + 1e-9 and min(slow[30:]) > 0.5  # edge-timed: never above
    stop = _wheel_readings(QUIET, [20.0, 0.0])[50:]  # the wheel stops dead
    assert all(b <= a for a, b in pairwise(stop))  # decays, bounded
    assert stop[5] == pytest.approx(pitch / 0.06, rel=0.2)  # p/(t − τ_last)
    assert stop[21:] == [0.0] * 29  # 0.2 s after the last edge
    assert pitch / 0.2 == pytest.approx(0.654, abs=1e-3)
    assert _wheel_readings(QUIET, [-20.0])[-1] == pytest.approx(-20.0, rel=1e-9)


def test_the_imu_reads_the_specific_force_with_its_bias_and_the_bus_is_one_period_late():
    """a_x,m = a_x − g·sin θ + b_x, a_y,m = a_y + g·sin φ·cos θ + b_y, r_m = r + b_r; the bus
    hands the ECU at tick k what was sampled at tick k − 1 (latency 10 ms)."""
    params = replace(QUIET, accel_bias=(0.05, -0.04), gyro_bias=0.003, latency=0.01)
    suite = SensorSuite(params, H)
    first = suite.sample(_truth(H, 0.0, 0.0, ax=2.0, ay=3.0, yaw_rate=0.2, roll=0.02,
                                pitch=-0.01, gear=2))
    second = suite.sample(_truth(2 * H, 0.0, 0.0, ax=9.0, gear=3, abs_active=True))
    assert first == second  # the second tick delivers the first sample
    assert second.ax == pytest.approx(2.0 + 9.81 * math.sin(0.01) + 0.05, abs=1e-12)
    assert second.ay == pytest.approx(3.0 + 9.81 * math.sin(0.02) * math.cos(0.01) - 0.04,
                                      abs=1e-12)
    assert second.yaw_rate == pytest.approx(0.203, abs=1e-12)
    assert second.gear == 2 and not second.abs_active
    third = suite.sample(_truth(3 * H, 0.0, 0.0))
    assert third.gear == 3 and third.abs_active and third.ax == pytest.approx(9.05)


def test_ideal_sensors_are_exact_and_undelayed():
    """The true wheel speeds and the exact specific force, no bias, noise or delay."""
    suite = SensorSuite(replace(SensorParams(), mode="ideal"), H)
    x = _truth(H, 1.0, 33.0, ax=1.5, ay=-2.0, yaw_rate=0.1, roll=0.05, pitch=0.02,
               steering=0.0123456)
    ax, ay = 1.5 - 9.81 * math.sin(0.02), -2.0 + 9.81 * math.sin(0.05) * math.cos(0.02)
    assert suite.sample(x) == BusSample((33.0,) * 4, ax, ay, 0.1, 0.0123456, 100.0, 50.0,
                                        60.0, 3, False)


def test_bad_sensor_settings_are_refused_naming_the_field(tmp_path):
    with pytest.raises(ValueError, match=r"sensors\.latency: expected a whole number"):
        SensorSuite(replace(SensorParams(), latency=0.015), H)
    base = load_vehicle("thesis").file
    for body, words in (("mode: perfect", "mode"), ("accel_bias: [1, 2, 3]", "accel_bias"),
                        ("teeth: 2", "teeth")):
        path = tmp_path / "car.yaml"
        path.write_text(f"base: {base}\nsensors: {{{body}}}\n")
        with pytest.raises(ConfigError, match=words):
            load_vehicle(path)
    # a latency the control period does not divide: found when the run is built, and named
    path.write_text(f"base: {base}\nsensors: {{latency: 0.015}}\n")
    with pytest.raises(ConfigError) as info:
        run_direct(load_scenario("step_steer"), vehicle=str(path), duration=0.1)
    assert str(info.value).startswith(f"{path}: element 'sensors': field 'latency': expected "
                                      "a whole number of control periods (0.01 s)")


def test_the_ecu_subscribes_to_the_sensor_bus_and_the_pedals_only():
    """The ECU node's subscriptions are the contract's ecu_inputs: /sensors/* and
    /driver/inputs, none of the plant's true state (odometry, slips, side slip)."""
    import rclpy  # noqa: PLC0415
    from rclpy.context import Context  # noqa: PLC0415

    from awd_ecu.ros.node import EcuNode  # noqa: PLC0415

    contract = load_contract()
    assert list(TOPICS) == contract["ecu_inputs"]
    assert {k: v[0] for k, v in TOPICS.items()} == {
        k: contract["topics"][k]["name"] for k in contract["ecu_inputs"]}
    ctx = Context()
    rclpy.init(context=ctx)
    try:
        node = EcuNode(context=ctx)
        subscribed = {s.topic_name for s in node.subscriptions}
        node.destroy_node()
    finally:
        rclpy.shutdown(context=ctx)
    assert subscribed == {"/sensors/wheel_speeds", "/sensors/imu", "/sensors/bus",
                          "/driver/inputs"}
    assert not subscribed & {"/vehicle/odometry", "/vehicle/wheel_slip", "/vehicle/imu",
                             "/vehicle/wheel_states", "/vehicle/driveline"}


def _estimated(tmp_path, scenario: str, sensors: str = "production"):
    out = tmp_path / f"{scenario}-{sensors}"
    run_direct(load_scenario(scenario), layout="haldex", ecu="haldex", sensors=sensors,
               recorder=BagRecorder(out))
    return analyze(out)


def _rms(e: np.ndarray) -> float:
    return float(np.sqrt(np.mean(e * e)))


def test_the_speed_estimate_is_within_0_3_m_s_rms_on_the_mu_transition(tmp_path):
    """Haldex with TCS from ice to dry, the coupling locked so all four wheels slip 10 % on
    ice: the estimate against the plant's v_x, recomputed from the bag's columns and equal to
    the analysis's KPI."""
    a = _estimated(tmp_path, "mu_transition")
    c = a.columns
    rms = _rms(c["est_speed"] - c["vx"])
    lateral = a.kpis["estimation_lateral_speed_rms"]
    print(f"mu_transition: speed RMS {rms:.3f} m/s, lateral {lateral} m/s")
    assert a.kpis["estimation_speed_rms"] == pytest.approx(rms, abs=1e-4)
    assert rms <= 0.3
    assert a.kpis["estimation_lateral_speed_rms"] <= 0.1


def test_the_speed_estimate_holds_through_four_wheel_spin_on_ice_and_an_abs_stop(tmp_path):
    """No traction control on ice (all four wheels spin up to the redline): ≤ 1.0 m/s RMS
    over the frames where all four spin (κ > 0.1); a full ABS stop from 100 km/h: ≤ 0.5 m/s
    RMS over the frames with the ABS acting."""
    c = _estimated(tmp_path, "mu_transition_spin").columns
    slips = np.stack([c[f"slip_{w}"] for w in ("fl", "fr", "rl", "rr")])
    spin = np.all(slips > 0.1, axis=0) & (c["x"] < 20.0)  # the ice section
    assert spin.sum() > 300
    spin_rms = _rms((c["est_speed"] - c["vx"])[spin])
    c = _estimated(tmp_path, "abs_stop").columns
    acting = np.any(np.stack([c[f"abs_{w}"] for w in ("fl", "fr", "rl", "rr")]) > 0.5, axis=0)
    assert acting.sum() > 100
    abs_rms = _rms((c["est_speed"] - c["vx"])[acting])
    print(f"four-wheel spin {spin_rms:.3f} m/s over {spin.sum()} frames; ABS {abs_rms:.3f} "
          f"m/s over {acting.sum()} frames")
    assert spin_rms <= 1.0 and abs_rms <= 0.5


@pytest.mark.parametrize("scenario, layout, ecu, limit", [
    ("circle_40m", "haldex", "haldex", 0.05),  # a steady turn: the track's r·B/2 taken out
    ("step_steer", "tv_rear", "torque_vectoring", 0.1),  # a wheel braked by the TV unit
    ("double_lane_change", "tv_rear", "brake_yaw", 0.1),  # a wheel braked by the ECU
    ("parking", "haldex", "haldex", 0.15),  # creeping at 1 m/s, full lock
])
def test_the_speed_estimate_holds_in_turns_with_braked_wheels_and_creeping(
        tmp_path, scenario, layout, ecu, limit):
    """Regressions: the yaw-rate correction of each wheel's ground speed had the wrong sign
    (0.53 m/s off on the 40 m circle), one wheel braked by a controller pulled the slowest-
    wheel reference down for good (0.8 m/s off in the step steer), and a creeping car's
    estimate stuck below its wheels. Speed RMS over the run, production sensors."""
    out = tmp_path / "bag"
    run_direct(load_scenario(scenario), layout=layout, ecu=ecu, recorder=BagRecorder(out))
    c = analyze(out).columns
    rms = _rms(c["est_speed"] - c["vx"])
    print(f"{scenario} {ecu}: speed RMS {rms:.4f} m/s")
    assert rms <= limit


def test_ideal_sensors_give_the_truth_to_the_estimator(tmp_path):
    """With ideal sensors only the estimator's own error is left: smaller than with the
    production ones (a mutation of the sensor model that made it exact would show here)."""
    ideal = _estimated(tmp_path, "abs_stop", "ideal").kpis["estimation_speed_rms"]
    production = _estimated(tmp_path, "abs_stop").kpis["estimation_speed_rms"]
    print(f"abs_stop speed RMS: ideal {ideal}, production {production}")
    assert ideal < production


@pytest.mark.parametrize("scenario, layout, ecu, baseline, kpi, sign", [
    ("mu_transition", "haldex", "haldex", "fwd", "mean_accel_mps2", 1.0),
    ("split_mu_launch", "active_torque_bias", "active_torque_bias", "open_ideal",
     "mean_accel_mps2", 1.0),
    ("step_steer", "tv_rear", "torque_vectoring", "tv_rear", "yaw_rate_rms_error_rps", -1.0),
    ("double_lane_change", "tv_rear", "torque_vectoring", "tv_rear", "yaw_rate_rms_error_rps",
     -1.0),
    ("double_lane_change", "tv_rear", "brake_yaw", "tv_rear",
     "yaw_rate_rms_error_understeer_rps", -1.0),
])
def test_every_strategy_keeps_80_percent_of_its_advantage_on_production_sensors(
        scenario, layout, ecu, baseline, kpi, sign):
    """The strategy's KPI advantage over its passive baseline with the production sensors is
    at least 80 % of the one with ideal sensors (the baseline commands nothing, so its run
    does not depend on the sensors)."""
    s = load_scenario(scenario)
    base = run_direct(s, layout=baseline, ecu="passive")[kpi]
    ideal, production = (run_direct(s, layout=layout, ecu=ecu, sensors=m)[kpi]
                         for m in ("ideal", "production"))
    kept = (production - base) / (ideal - base)
    print(f"{scenario} {ecu}: {kpi} baseline {base}, ideal {ideal}, production {production}: "
          f"{100 * kept:.0f} % of the advantage kept")
    assert sign * (ideal - base) > 0.0  # an advantage to keep
    assert kept >= 0.8


def test_the_cli_switches_the_sensors_and_the_bag_says_which(tmp_path, capsys):
    """``awd run --sensors ideal`` on both transports: the direct run's KPIs and the lockstep
    bag's metadata name the sensors; a bad choice is a usage error."""
    import json  # noqa: PLC0415

    from awd_tools.bags.info import read_info  # noqa: PLC0415
    from awd_tools.cli import main  # noqa: PLC0415

    assert main(["run", "step_steer", "--transport", "direct", "--duration", "0.2",
                 "--sensors", "ideal", "--no-bag", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["sensors"] == "ideal"
    out = tmp_path / "bag"
    assert main(["run", "step_steer", "--duration", "0.2", "--sensors", "ideal", "--out",
                 str(out), "--json"]) == 0
    assert read_info(out).metadata["sensors"] == "ideal"
    assert main(["run", "step_steer", "--sensors", "perfect"]) == 2  # a usage error


class _ReferenceWheel:
    """The edge-period measurement of one wheel in plain Python, as the module docstring
    states it (the oracle of the compiled sample_wheels)."""

    def __init__(self, teeth: int, pitch_error: float, rng: np.random.Generator) -> None:
        self.pitch = 2.0 * math.pi / teeth
        self.errors = rng.normal(0.0, pitch_error, teeth).tolist() if pitch_error > 0 \
            else [0.0] * teeth
        self.rng, self.draws = rng, []
        self.angle, self.time, self.edge, self.edge_time, self.speed = None, 0.0, None, 0.0, 0.0

    def sample(self, t, angle, speed, period, jitter, timeout):
        p = self.pitch
        if self.angle is None:
            self.angle, self.time = angle - 2.0 * speed * period, t - 2.0 * period
            self.sample(t - period, angle - speed * period, speed, period, 0.0, timeout)
        a0, t0 = self.angle, self.time
        self.angle, self.time = angle, t
        k0, k1 = math.floor(a0 / p), math.floor(angle / p)
        last = k1 if k1 > k0 else (k1 + 1 if k1 < k0 else None)
        if last is None or angle == a0:
            if self.edge is None or t - self.edge_time > timeout:
                self.speed = 0.0
            else:
                bound = p / (t - self.edge_time)
                self.speed = math.copysign(min(abs(self.speed), bound), self.speed)
            return self.speed
        position = (last + self.errors[last % len(self.errors)]) * p
        tau = t0 + (position - a0) / (angle - a0) * (t - t0)
        if jitter > 0.0:
            if not self.draws:
                self.draws = self.rng.normal(0.0, 1.0, sensors.NOISE_BLOCK).tolist()
            tau += jitter * self.draws.pop()
        tau = min(max(tau, t0), t)
        if self.edge is not None and last != self.edge and tau > self.edge_time:
            self.speed = (last - self.edge) * p / (tau - self.edge_time)
        self.edge, self.edge_time = last, tau
        return self.speed


def _reference_samples(p: SensorParams, truths: list[Truth]) -> list[BusSample]:
    """The production sensors' bus samples, the wheels by _ReferenceWheel, the IMU's noise
    drawn from the same generator in blocks (no latency)."""
    rng = np.random.default_rng(p.seed)
    wheels = [_ReferenceWheel(p.teeth, p.pitch_error, rng) for _ in range(4)]
    noise, out = [], []
    for x in truths:
        speeds = tuple(w.sample(x.t, a, v, H, p.edge_jitter, p.edge_timeout)
                       for w, a, v in zip(wheels, x.wheel_angle, x.wheel_speed, strict=True))
        if not noise:
            noise = rng.normal(0.0, 1.0, (sensors.NOISE_BLOCK, 3)).tolist()
        n = noise.pop()
        ax = x.ax - sensors.G * math.sin(x.pitch) + (p.accel_bias[0] + p.accel_noise * n[0])
        ay = x.ay + sensors.G * math.sin(x.roll) * math.cos(x.pitch) \
            + (p.accel_bias[1] + p.accel_noise * n[1])
        r = x.yaw_rate + p.gyro_bias + p.gyro_noise * n[2]
        q = p.steering_resolution
        out.append(BusSample(speeds, ax, ay, r, round(x.steering / q) * q, x.engine_speed,
                             x.engine_torque, x.engine_request, x.gear, x.abs_active))
    return out


@pytest.mark.parametrize("block", [7, 1000])
def test_the_compiled_wheel_sensors_are_the_reference_model_to_the_bit(monkeypatch, block):
    """sample_wheels against _ReferenceWheel on four wheels driven apart — speeding up,
    stopping, reversing, creeping below an edge per period — the generator's blocks shared
    with the IMU in the same order (a block of 7 draws: many refills, the wheels' and the
    IMU's interleaved)."""
    monkeypatch.setattr(sensors, "NOISE_BLOCK", block)
    params = replace(SensorParams(), latency=0.0)
    rng = np.random.default_rng(5)
    t, angles, truths = 0.0, np.array([0.1, 2.0, -1.0, 4.0]), []
    for k in range(1500):
        t += H
        speeds = [40.0 * math.sin(0.004 * k * (w + 1)) + rng.normal(0.0, 0.5 * w)
                  for w in range(4)]
        speeds[3] = 0.0 if 300 < k < 500 else 0.3 * speeds[3]  # at rest, then a crawl
        angles = angles + np.array(speeds) * H
        truths.append(_truth(t, 0.0, 0.0, ax=0.1 * k % 3, roll=0.01, pitch=-0.02,
                             steering=0.001 * k, yaw_rate=0.2, wheel_angle=tuple(angles.tolist()),
                             wheel_speed=tuple(speeds)))
    suite = SensorSuite(params, H)
    fast = [suite.sample(x) for x in truths]
    assert repr(fast) == repr(_reference_samples(params, truths))  # -0.0 is not 0.0
    assert {s.wheel_speed[3] for s in fast[350:500]} == {0.0}  # the timeout at rest
    assert min(s.wheel_speed[0] for s in fast) < 0.0 < max(s.wheel_speed[0] for s in fast)
