"""The brake system (awd_plant/physics/brakes.py): hydraulics by their first-order law, ABS
stops against the friction limit v²/(2·μ_peak·g), ECU brake commands with their range, and
the brake traction control (EDL) on an open axle against seed 000's 2·T_min."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from awd_plant.physics.brakes import BrakeTractionControl, EdlParams
from awd_plant.physics.tyre import load_surfaces
from awd_plant.physics.vehicle import DriverInput
from awd_plant.ros.recorder import BagRecorder
from awd_plant.runner.build import build_vehicle
from awd_plant.runner.config import load_scenario
from awd_plant.runner.direct import apply_commands, run_direct
from awd_plant.runner.driver import Driver
from awd_tools.bags.analysis import analyze
from conftest import ROOT

SURFACES = load_surfaces(ROOT / "config" / "surfaces.yaml")
DT = 1e-3


def parked() -> object:
    return dataclasses.replace(load_scenario("abs_stop"), initial_speed=0.0)


def test_the_line_pressure_follows_the_pedal_through_a_first_order_lag():
    car = build_vehicle(parked(), "haldex")
    p_max = car.brake_actuators["brake_fl"].maximum
    tau = car.params.brake_system.time_constant
    for _ in range(20):  # 20 ms = τ, the car at rest: no ABS
        car.step(DT, DriverInput(brake=1.0))
    expected = p_max * (1.0 - (tau / (tau + DT)) ** 20)  # implicit Euler of the lag
    assert car.brake_pressures[0] == pytest.approx(expected, rel=1e-9)
    assert 0.6 * p_max < car.brake_pressures[0] < 0.66 * p_max  # ≈ 1 − 1/e
    # the full-pedal torque of the vehicle file
    car2 = build_vehicle(parked(), "haldex")
    for _ in range(1000):
        car2.step(DT, DriverInput(brake=1.0))
    assert car2.net.clutch("brake_fl").capacity_kinetic == pytest.approx(
        car2.params.brake_torque_front, rel=1e-6)


def stop(surface: str, abs_on: bool, layout: str = "haldex") -> dict[str, float]:
    """A full-pedal stop from 100 km/h: distance from the pedal, the initial speed, the
    longest time any wheel was locked (|ω|·r < 5 % of v_x) above 1 m/s, the time to rest."""
    scenario = load_scenario("abs_stop")
    scenario = dataclasses.replace(scenario, abs=abs_on,
                                   road=dataclasses.replace(scenario.road, default=surface))
    car = build_vehicle(scenario, layout)
    driver = Driver(scenario, car.params.wheelbase)
    x0 = v0 = t0 = None
    locked = longest = np.zeros(4)
    while car.time < 60.0:
        inputs = driver(car.time, car.body, 0.01)
        for _ in range(10):
            car.step(DT, inputs)
            if x0 is None and car.brake_pressures[0] > 0.0:
                x0, v0, t0 = car.body.x, car.body.vx, car.time
            if x0 is not None and car.body.vx > 1.0:
                omega = np.abs(car.net.omega[car.wheel_index]) * car.params.tyre.radius
                locked = np.where(omega < 0.05 * car.body.vx, locked + DT, 0.0)
                longest = np.maximum(longest, locked)
        if x0 is not None and car.body.vx < 0.01:
            break
    return {"distance": car.body.x - x0, "v0": v0, "locked": float(longest.max()),
            "time": car.time - t0}


# (surface, the acceptance bound, what this ABS achieves: measured 1.082 and 1.001 with the
# load-sensitive tyres and the pitching body, pinned so that a weaker control law fails)
@pytest.mark.parametrize(("surface", "factor", "achieved"), [("dry_common", 1.15, 1.10),
                                                             ("ice", 1.3, 1.02)])
def test_an_abs_stop_keeps_the_wheels_turning_within_the_friction_limit(surface, factor,
                                                                        achieved):
    result = stop(surface, abs_on=True)
    limit = result["v0"] ** 2 / (2.0 * SURFACES[surface].mu_peak * 9.81)
    print(f"{surface}: {result['distance']:.2f} m = {result['distance'] / limit:.3f} × "
          f"v²/(2μg) = {limit:.2f} m; longest lock {result['locked'] * 1e3:.0f} ms")
    assert result["locked"] <= 0.1
    assert result["distance"] <= min(factor, achieved) * limit


def test_without_abs_the_wheels_lock():
    result = stop("dry_common", abs_on=False)
    assert result["locked"] > 1.0  # s: they slide to the stop


def test_the_ecu_may_command_a_wheel_brake_within_its_range():
    car = build_vehicle(parked(), "haldex")
    maximum = {name: a.maximum for name, a in car.brake_actuators.items()}
    assert "brake_rl" in car.actuators and car.actuators["brake_rl"].kind == "pressure"
    assert maximum["brake_fl"] > maximum["brake_rl"]  # the front brakes are the stronger
    assert apply_commands(car, {"brake_rl": 2e6, "brake_fr": maximum["brake_fr"] * 1.01,
                                "brake_fl": math.nan, "brake_rr": -1.0}) == 3
    for _ in range(200):
        car.step(DT, DriverInput())
    assert car.brake_pressures == pytest.approx([0.0, 0.0, 2e6, 0.0], rel=1e-3)


def _held_split_mu(edl: bool) -> tuple[float, float, float]:
    """The rear-driven split-μ traction rig of tests/test_vehicle.py (open rear axle, left on
    ice), a constant 3·(2·T_min) on the propeller shaft with the body held: (the rear tyres'
    mean traction torque Σ F_x·r over the last 0.5 s of 3 s, the ice wheel's speed change in
    that time, 2·T_min)."""
    from test_vehicle import _split_mu_axle  # noqa: PLC0415

    car, t_min, _ = _split_mu_axle({})
    if edl:
        car.edl = BrakeTractionControl(EdlParams())
    car.net.set_input("test_drive", 6.0 * t_min)
    traction, ice = [], []
    for k in range(3000):
        car.step(DT, DriverInput(throttle=1.0))  # the engine is in neutral: the rig drives
        car.body.vx = car.body.vy = car.body.r = 0.0  # held
        if k >= 2500:
            traction.append(sum(car.wheels[w].fx for w in ("rl", "rr")) * 0.3)
            ice.append(float(car.net.omega[car.wheel_index[2]]))
    return float(np.mean(traction)), ice[-1] - ice[0], 2.0 * t_min


def test_the_brake_traction_control_lifts_an_open_axle_past_two_t_min():
    """Seed 000 §3.1: an open axle passes 2·T_min once a wheel spins; without EDL the ice
    wheel runs away under 3·(2·T_min); with it the rig settles (the ice wheel held at its
    slip speed) and the axle passes at least 1.5 × 2·T_min."""
    _, runaway, two_t_min = _held_split_mu(edl=False)
    traction, drift, _ = _held_split_mu(edl=True)
    print(f"EDL: traction {traction:.1f} N·m = {traction / two_t_min:.2f} × 2·T_min "
          f"({two_t_min:.1f} N·m); ice wheel drift {drift:.3f} rad/s over 0.5 s; without "
          f"EDL it gains {runaway:.1f} rad/s")
    assert runaway > 50.0
    assert abs(drift) < 1.0
    assert traction >= 1.5 * two_t_min


def test_the_brake_system_is_recorded_and_analysed(tmp_path):
    """/vehicle/brakes carries each wheel's line pressure, brake torque and the ABS and EDL
    flags; `awd analyze` gives how long ABS acted, here from the pedal to walking pace."""
    kpis = {}
    for abs_on in (True, False):
        scenario = dataclasses.replace(load_scenario("abs_stop"), abs=abs_on, duration=4.0)
        out = tmp_path / f"abs_{abs_on}"
        run_direct(scenario, layout="haldex", recorder=BagRecorder(out))
        result = analyze(out)
        kpis[abs_on] = result.kpis
        pressure = result.columns["brake_fl_pressure"]
        assert pressure[0] == 0.0 and np.nanmax(pressure) > 1e6
        assert np.nanmax(np.abs(result.columns["brake_fl_torque"])) > 500.0
    assert 2.0 < kpis[True]["abs_active_s"] < 3.5  # the stop from the pedal takes ~3 s
    assert kpis[False]["abs_active_s"] == 0.0 and kpis[True]["edl_active_s"] == 0.0


@pytest.mark.parametrize("layout", ["open_ideal", "haldex"])
def test_the_brake_traction_control_leaves_a_cornering_car_alone(layout):
    """tight_turn (full lock) entered at its 2 m/s: the outer wheels turn faster than the inner
    ones by the geometry alone, no wheel spins, so the EDL never brakes (it did on every tick
    when it compared the two wheel speeds instead of each wheel's slip speed)."""
    scenario = dataclasses.replace(load_scenario("tight_turn"), edl=EdlParams(), duration=5.0,
                                   initial_speed=2.0)
    car = build_vehicle(scenario, layout)
    driver = Driver(scenario, car.params.wheelbase)
    acted = 0
    while car.time < 5.0 - 1e-9:
        inputs = driver(car.time, car.body, 0.01)
        for _ in range(10):
            car.step(DT, inputs)
        acted += any(car.edl_active)
    assert acted == 0


@pytest.mark.parametrize("dt", [1e-3, 5e-3, 1e-2])
def test_the_standstill_damping_is_stable_at_every_physics_step(dt):
    """A car creeping at 0.05 m/s, no pedal: the contact patches' slip speed decays (the
    explicit damping is capped at ½·J/(r²·h)), no step-to-step chatter at 1, 5 or 10 ms."""
    car = build_vehicle(dataclasses.replace(parked(), initial_speed=0.05), "haldex")
    slips = []
    for _ in range(round(1.0 / dt)):
        car.step(dt, DriverInput())
        omega = car.net.omega[car.wheel_index]
        slips.append(np.abs(omega * car.params.tyre.radius - car.wheel_array[:, 5]).max())
    assert max(slips[len(slips) // 2:]) < 0.02  # m/s


def test_the_edl_assigned_is_the_one_that_runs_and_switching_it_off_releases_its_brake():
    """The rig of _held_split_mu: an EDL with no gains (k_p = k_i = 0) never brakes; the
    default one brakes the spinning ice wheel (rear left) and its rear PI's integral winds
    up; assigning None releases its pressure at once and for good."""
    from test_vehicle import _split_mu_axle  # noqa: PLC0415

    for params, brakes in ((EdlParams(kp=0.0, ki=0.0), False), (EdlParams(), True)):
        car, t_min, _ = _split_mu_axle({})
        car.edl = control = BrakeTractionControl(params)
        car.net.set_input("test_drive", 6.0 * t_min)
        for _ in range(500):
            car.step(DT, DriverInput(throttle=1.0))
            car.body.vx = car.body.vy = car.body.r = 0.0  # held
        assert car.edl_active == [False, False, brakes, False]
        assert control.active == [False, brakes] and (control.integral[1] > 0.0) is brakes
    car.edl = None
    for _ in range(100):
        car.step(DT, DriverInput(throttle=1.0))
        assert not any(car.edl_active)
