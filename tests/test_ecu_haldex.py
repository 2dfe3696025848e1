"""The haldex strategy: calibration checks, safe outputs for any input, and the thesis run."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from awd_ecu.control.calibration import CalibrationError
from awd_ecu.control.frame import SensorFrame
from awd_ecu.control.hang_on import HangOnStrategy as HaldexStrategy
from awd_ecu.control.strategy import ActuatorRange
from awd_plant.runner.config import load_scenario, load_vehicle
from awd_plant.runner.direct import run_direct
from awd_plant.runner.series import RunSeries
from conftest import ROOT, calibration_data

CAL = ROOT / "config" / "ecu" / "haldex.yaml"
ACTS = {"haldex": ActuatorRange("haldex", "pressure", 0.0, 3e6)}


def _with(tmp_path, change: dict, drop: str | None = None):
    data = calibration_data(CAL)
    data.update(change)
    if drop:
        data.pop(drop)
    path = tmp_path / "cal.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize(("change", "drop", "field", "words"), [
    ({"kq": 1.0}, None, "kq", "unknown key"),
    ({}, "kp", "kp", "missing"),
    ({"deadband": -1.0}, None, "deadband", "expected a value in [0, 50]"),
    ({"ki": "lots"}, None, "ki", "expected a finite number"),
])
def test_bad_calibration_fails_naming_file_and_field(tmp_path, change, drop, field, words):
    path = _with(tmp_path, change, drop)
    with pytest.raises(CalibrationError) as info:
        HaldexStrategy.from_file(ACTS, path)
    assert info.value.field == field and str(path) in str(info.value) and words in str(info.value)


@pytest.mark.parametrize("axle", [0.5, 0.49])
def test_the_primary_axle_is_one_of_the_two(tmp_path, axle):
    """primary_front is 1 or 0: a fraction would silently pick an axle (>= 0.5 is front)."""
    path = _with(tmp_path, {"primary_front": axle})
    with pytest.raises(ValueError, match=rf"^{path}: primary_front: expected 1 .* or 0 "):
        HaldexStrategy.from_file(ACTS, path)
    for ok in (0, 1):
        HaldexStrategy.from_file(ACTS, _with(tmp_path, {"primary_front": ok}))


finite = st.floats(-1e3, 1e3, allow_nan=False)
anything = st.floats(allow_nan=True, allow_infinity=True)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(st.one_of(finite, anything), st.one_of(finite, anything),
                          st.one_of(finite, anything), st.one_of(finite, anything)),
                min_size=1, max_size=8))
def test_commands_are_always_finite_and_in_range(frames):
    strategy = HaldexStrategy.from_file(ACTS, CAL)
    for k, (w, th, steer, ax) in enumerate(frames):
        frame = SensorFrame(stamp=0.01 * (k + 1), wheel_speed=(w, w * 1.1, w * 0.9, w),
                            throttle=th, steering=steer, ax=ax, brake=0.0)
        for value in strategy.step(frame).values():
            assert math.isfinite(value) and 0.0 <= value <= 3e6


def test_tight_turn_suppression_and_launch_pre_engagement():
    """At parking speed with a large steer the coupling torque is what the same throttle asks
    for straight ahead (past the rate limit's ramp) × the calibration's turn map at that
    steering angle and speed — a few per cent; a launch pre-engages."""
    def settle(frame):
        strategy = HaldexStrategy.from_file(ACTS, CAL)
        for k in range(30):
            frame = frame.replace(stamp=0.01 * (k + 1))
            pressure = strategy.step(frame)["haldex"]
        return strategy, pressure

    wheels = (3.0, 3.3, 2.9, 3.1)  # about 0.9 m/s
    straight, p_straight = settle(SensorFrame(stamp=0.0, throttle=1.0, wheel_speed=wheels))
    turning, _ = settle(SensorFrame(stamp=0.0, throttle=1.0, steering=0.5, wheel_speed=wheels))
    assert straight.torque >= 300.0  # at least the launch pre-engagement
    assert p_straight > 1e5  # beyond the kiss point
    factor = turning.calibration.turn_factor(0.5, turning.estimator.state.speed)
    assert factor < 0.1
    assert turning.torque == pytest.approx(factor * straight.torque, rel=1e-6)


def test_mu_transition_haldex_beats_fwd():
    """Issues 5 and 12: lower peak front slip, higher mean acceleration and an earlier
    100 km/h than FWD (traction control and gearbox on, production sensors)."""
    scenario = load_scenario("mu_transition")
    haldex = run_direct(scenario, layout="haldex", ecu="haldex")
    fwd = run_direct(scenario, layout="fwd", ecu="passive")
    print(f"peak front slip {haldex['peak_front_slip']:.2f} vs {fwd['peak_front_slip']:.2f}; "
          f"mean acceleration {haldex['mean_accel_mps2']:.3f} vs {fwd['mean_accel_mps2']:.3f}")
    assert haldex["peak_front_slip"] < fwd["peak_front_slip"]
    assert haldex["mean_accel_mps2"] > fwd["mean_accel_mps2"]
    # 100 km/h within the run; the FWD car does not get there in its 20 s
    assert haldex["time_0_100_kmh_s"] is not None and (
        fwd["time_0_100_kmh_s"] is None or haldex["time_0_100_kmh_s"] < fwd["time_0_100_kmh_s"])
    assert haldex["refused_commands"] == 0


def test_active_torque_bias_beats_an_open_centre_and_rear_drive_on_split_mu():
    """Split-μ launch with the engine's traction control holding the ice wheels near their
    adhesion limit. Each open axle transmits 2·T_min ∝ its ice wheel's load (seed 000 §3.1):
    an open 50:50 centre is held to twice the lighter (rear) axle's limit, the ATB's
    load-proportional split uses both, so it gains (F_zF + F_zR)/(2·F_zR) − 1 in traction."""
    scenario = load_scenario("split_mu_launch")
    atb = run_direct(scenario, layout="active_torque_bias", ecu="active_torque_bias")
    rear_only = run_direct(scenario, layout="active_torque_bias", ecu="passive")
    open_centre = run_direct(scenario, layout="open_ideal", ecu="passive")
    a_atb, a_open = atb["mean_accel_mps2"], open_centre["mean_accel_mps2"]
    print(f"mean acceleration: ATB {a_atb:.4f}, passive (RWD) "
          f"{rear_only['mean_accel_mps2']:.4f}, open centre {a_open:.4f} m/s²")
    assert a_atb > 1.5 * rear_only["mean_accel_mps2"]
    assert a_atb > 1.02 * a_open
    # the traction gain against the axle-load theory (thesis vehicle, load transfer at a_atb)
    car = load_vehicle("thesis").params
    m, g, length = car.mass, 9.81, car.wheelbase
    transfer = m * a_atb * car.cg_height / length
    f_front = m * g * car.cg_to_rear / length - transfer
    f_rear = m * g * car.cg_to_front / length + transfer
    theory = (f_front + f_rear) / (2.0 * min(f_front, f_rear)) - 1.0
    resist = car.rolling_resistance * g  # m/s²: what the tyres' force also overcomes
    measured = (a_atb + resist) / (a_open + resist) - 1.0
    print(f"traction gain: measured {measured:.4f}, axle-load theory {theory:.4f}")
    assert measured == pytest.approx(theory, rel=0.3)


def test_without_traction_control_the_centre_cannot_help_on_split_mu():
    """The same launch with the TCS off: the ice wheels spin up to the engine's limit, each
    axle passes only what its spinning ice wheel reacts, and the ATB equals an open centre."""
    scenario = load_scenario("split_mu_spin")
    atb = run_direct(scenario, layout="active_torque_bias", ecu="active_torque_bias")
    open_centre = run_direct(scenario, layout="open_ideal", ecu="passive")
    # spinning: slip ratios beyond 2 (the TCS holds them at 0.1), up to the redline in first
    assert max(atb["peak_front_slip"], atb["peak_rear_slip"]) > 2.0
    assert atb["mean_accel_mps2"] == pytest.approx(open_centre["mean_accel_mps2"], rel=0.02)


@pytest.mark.parametrize("name", ["tight_turn", "parking"])
def test_tight_turns_and_parking_do_not_bind_the_driveline(name):
    """Full-lock turns at 2 m/s and a parking manoeuvre at 1 m/s: against the coupling held
    fully engaged (a locked centre), the haldex strategy keeps the coupling torque small and
    the tyre scrub (mean |κ| in the tight-turn frames at steady speed, recomputed here from
    the series) at least 70 % below the locked centre's."""
    scenario = load_scenario(name)
    runs = {}
    for key, kw in (("haldex", {"ecu": "haldex"}),
                    ("locked", {"ecu": "fixed", "commands": {"haldex": 3e6}})):
        series = RunSeries()
        kpis = run_direct(scenario, layout="haldex", series=series, **kw)
        v, steered = np.array(series.v), np.abs(series.steer) >= 0.2
        turning = steered & (np.abs(v / np.median(v[steered]) - 1.0) <= 0.1)
        scrub = float(np.mean(np.abs(np.array(series.slip)[turning])))
        assert kpis["turn_scrub"] == pytest.approx(scrub, abs=1e-5)
        assert turning.sum() > 500
        runs[key] = kpis
    haldex, locked = runs["haldex"], runs["locked"]
    print(f"{name}: coupling torque peak {haldex['peak_coupling_torque_Nm']:.0f} vs "
          f"{locked['peak_coupling_torque_Nm']:.0f} N·m; scrub {haldex['turn_scrub']:.5f} vs "
          f"{locked['turn_scrub']:.5f} "
          f"({100 * (1 - haldex['turn_scrub'] / locked['turn_scrub']):.0f} % below)")
    assert haldex["peak_coupling_torque_Nm"] < 0.2 * locked["peak_coupling_torque_Nm"]
    assert haldex["turn_scrub"] <= 0.3 * locked["turn_scrub"]


def test_at_160_kmh_the_coupling_holds_at_most_a_tenth_of_its_maximum():
    """Straight at 160 km/h on full throttle with the front axle slipping 2 rad/s ahead: the
    speed map (8 % at 44.4 m/s) keeps the coupling torque below 10 % of its maximum."""
    strategy = HaldexStrategy.from_file(ACTS, CAL)
    w = 44.4 / 0.3
    for k in range(300):
        strategy.step(SensorFrame(stamp=0.01 * (k + 1), throttle=1.0, engine_request=250.0,
                                  gear=6, wheel_speed=(w + 1.0, w + 1.0, w - 1.0, w - 1.0)))
    assert strategy.torque <= 0.1 * strategy.calibration.max_torque
    assert strategy.torque > 0.0  # reduced, not switched off


def test_the_coupling_opens_within_50_ms_of_the_abs_acting():
    """A full-pedal ABS stop from 100 km/h on dry with haldex and its ECU, the coupling
    engaged by a launch-like demand before, production sensors: at the first 10 ms frame whose
    bus says the ABS controls a wheel (one bus period late), the ECU commands the coupling
    open (0 Pa, past its rate limit), and the plant's coupling torque is below 20 N·m within
    50 ms of the ABS's first step (the bus's 10 ms, the actuator's 10 ms dead time, then its
    15 ms release lag)."""
    from awd_plant.physics.vehicle import DriverInput  # noqa: PLC0415
    from awd_plant.runner.build import (  # noqa: PLC0415
        build_sensors,
        build_vehicle,
        coupling_names,
        default_calibration,
    )
    from awd_plant.runner.direct import apply_commands  # noqa: PLC0415
    from awd_plant.runner.frame import sensor_frame  # noqa: PLC0415
    from awd_plant.runner.plugins import load_ecu_class  # noqa: PLC0415

    scenario = load_scenario("abs_stop")
    car = build_vehicle(scenario, "haldex")
    sensors = build_sensors(car, scenario, 0.01)  # production: the ABS flag 10 ms late
    acts = car.layout.actuators
    core = load_ecu_class()("haldex", {a.name: (a.kind, a.minimum, a.maximum)
                                       for a in acts.values()}, None,
                            default_calibration("haldex"))
    kiss = core.strategy.calibration.pack.kiss_torque
    names, first, opened, command = coupling_names(car), None, None, None
    while car.time < 4.0 and opened is None:
        t = car.time
        # left-foot braking: the throttle held, so the coupling is still asked for torque
        # (attenuated while braking) when the ABS begins
        inputs = DriverInput(throttle=0.6, brake=0.0 if t < 1.0 else 1.0)
        frame = sensor_frame(car, names, (inputs.throttle, inputs.brake, inputs.steer),
                             sensors)
        answer = core.answer_direct(frame)
        if frame.bus.abs_active and command is None:
            command = answer["haldex"]  # the first frame whose bus says the ABS acts
        elif first is None:
            assert answer["haldex"] > 0.0 or t < 0.5
        apply_commands(car, answer)
        for _ in range(10):
            car.step(1e-3, inputs)
            if first is None and any(car.abs_active):
                first = car.time
                assert abs(car.net.clutch("coupling").torque) >= kiss  # engaged before
            if first is not None and command is not None and \
                    abs(car.net.clutch("coupling").torque) < 20.0:
                opened = car.time
                break
    print(f"ABS from {first:.3f} s; ECU command {command} Pa at the frame that reports it; "
          f"coupling below 20 N·m {1e3 * (opened - first):.0f} ms after the ABS began")
    assert command == 0.0
    assert opened is not None and opened - first <= 0.050
    # pinned from the end of the period in which the ABS began: the bus's 10 ms, then the
    # actuator's 10 ms dead time and the pack's release below 20 N·m in 1 ms
    reported = math.ceil(first / 0.01 - 1e-9) * 0.01
    assert opened - reported == pytest.approx(0.021, abs=5e-4)


def test_no_wind_up_on_a_40_m_circle(tmp_path):
    """Haldex at a constant 14 m/s on a 40 m dry circle (0.5 g): after the first second (the
    run starts at speed with the coupling open) the front share of the hub drive torque,
    recomputed from the bag's hub torques, stays within [0.2, 0.8], so never changes sign."""
    from awd_plant.ros.recorder import BagRecorder  # noqa: PLC0415
    from awd_tools.bags.analysis import analyze  # noqa: PLC0415

    out = tmp_path / "circle"
    run_direct(load_scenario("circle_40m"), layout="haldex", ecu="haldex",
               recorder=BagRecorder(out))
    c = analyze(out).columns
    front = c["torque_fl"] + c["torque_fr"]
    share = (front / (front + c["torque_rl"] + c["torque_rr"]))[c["t"] >= 1.0]
    print(f"front share {share.min():.3f} … {share.max():.3f}; a_y {np.mean(c['ay']):.2f} m/s²")
    assert np.mean(c["ay"]) > 4.5
    assert share.min() >= 0.2 and share.max() <= 0.8


def _frames(strategy, n: int, front: float, rear: float, start: int = 0, **kw):
    for k in range(start, start + n):
        strategy.step(SensorFrame(stamp=0.01 * (k + 1), throttle=0.5, gear=3,
                                  wheel_speed=(front, front, rear, rear), **kw))


def test_the_slip_integral_winds_back_once_the_slip_is_gone():
    """Regression: the integral ran on max(error, 0) and so only grew, holding the coupling
    engaged long after a slip (155 N·m for the rest of a mu_jump run). Front axle slipping
    3 rad/s for 1 s, then none: the torque returns to the feedforward's alone."""
    strategy = HaldexStrategy.from_file(ACTS, CAL)
    w = 20.0 / 0.3
    _frames(strategy, 100, w, w, engine_request=0.0)
    base = strategy.torque  # no slip, no demand
    _frames(strategy, 100, w + 3.0, w, start=100, engine_request=0.0)
    assert strategy.integral > 0.0 and strategy.torque > base + 50.0
    _frames(strategy, 300, w, w, start=200, engine_request=0.0)
    assert strategy.integral == 0.0
    assert strategy.torque == pytest.approx(base, abs=1e-6)


def test_the_thermal_derating_scales_the_command_without_compounding():
    """Regression: the derating multiplied the rate limiter's state, so a factor f settled
    the torque at f·step/(1 − f) instead of f·T. With the pack held at the middle of the
    derating band (f = 0.5) and a steady demand at the maximum, the commanded torque is half
    the maximum."""
    strategy = HaldexStrategy.from_file(ACTS, CAL)
    th = strategy.thermal
    w = 20.0 / 0.3
    for k in range(200):
        th.temperature = 0.5 * (th.params.derate + th.params.cutoff)  # held: f = 0.5
        _frames(strategy, 1, w + 30.0, w, start=k, engine_request=300.0)
    c = strategy.calibration
    assert strategy.torque == pytest.approx(c.max_torque)
    assert strategy.status["coupling_torque_Nm"] == pytest.approx(0.5 * c.max_torque, rel=0.01)
