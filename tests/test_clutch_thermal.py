"""Clutch pack temperature as plant state (awd_plant/physics/clutch_thermal.py): the lumped
model against its analytic solution and its own energy balance, μ(T) by its stated law, the
heat it takes in against the driveline's independent per-element loss report, and the
temperature on its topic and in `awd analyze`."""

from __future__ import annotations

import math

import numpy as np
import pytest

from awd_plant.physics.clutch_thermal import ClutchThermalParams, PackTemperatures
from awd_plant.ros.recorder import BagRecorder
from awd_plant.runner.build import build_vehicle
from awd_plant.runner.config import load_scenario
from awd_plant.runner.direct import run_direct
from awd_plant.runner.driver import Driver
from awd_plant.runner.frame import sensor_frame
from awd_tools.bags.analysis import analyze


def test_constant_power_heats_the_pack_as_the_analytic_first_order_response():
    """P = 2 kW from ambient: T(t) = T_amb + P/G·(1 − exp(−t·G/C)); the implicit update at
    10 ms is first-order accurate, h/τ = 5e-5 here."""
    p = ClutchThermalParams()
    packs = PackTemperatures(p, 1)
    power, h = 2000.0, 0.01
    for _ in range(60_000):  # 600 s = 3 time constants
        packs.update([power * h], h)
    t = 600.0
    exact = p.ambient + power / p.conductance * (1.0 - math.exp(-t * p.conductance /
                                                              p.heat_capacity))
    assert packs.temperature[0] == pytest.approx(exact, rel=1e-4)


def test_the_update_is_implicit_euler_even_for_a_stiff_pack():
    """G·h/C = 1 (a tiny pack, a long interval), where an explicit update would oscillate:
    T_n = T_amb + Q/(G·h)·(1 − a^n) with a = C/(C + G·h), the implicit closed form."""
    p = ClutchThermalParams(heat_capacity=10.0, conductance=100.0)
    packs = PackTemperatures(p, 1)
    q, h = 50.0, 0.1
    a = p.heat_capacity / (p.heat_capacity + p.conductance * h)
    for n in range(1, 9):
        packs.update([q], h)
        assert packs.temperature[0] == pytest.approx(
            p.ambient + q / (p.conductance * h) * (1.0 - a**n), rel=1e-12)


def test_the_pack_energy_balance_closes_for_any_heat_input():
    rng = np.random.default_rng(7)
    packs = PackTemperatures(ClutchThermalParams(), 3)
    for _ in range(5000):
        packs.update(list(rng.uniform(0.0, 50.0, 3) * rng.integers(0, 2, 3)), 0.01)
    np.testing.assert_allclose(np.add(packs.stored, packs.cooled), packs.heat_in, rtol=1e-12)
    assert min(packs.heat_in) > 0.0


def test_friction_follows_the_stated_linear_law_with_its_limits():
    p = ClutchThermalParams()
    assert p.friction_factor(p.reference) == pytest.approx(1.0)
    assert p.friction_factor(140.0) == pytest.approx(1.0 - 0.0015 * 100.0)
    assert p.friction_factor(1000.0) == pytest.approx(p.factor_min)
    assert p.friction_factor(-500.0) == pytest.approx(p.factor_max)


def test_the_pack_takes_in_the_friction_work_the_driveline_reports_and_mu_follows():
    """A haldex car launching on mu_transition_spin with its pack slipping at 0.2 MPa for 4 s: the
    heat the pack took in equals Σ (its friction and drag power, from Network.losses)·dt over
    the 1 ms steps, within 1 %; C·ΔT + cooling closes it; the capacity is the layout's μ_k ×
    the pressure × μ(T)/μ_ref."""
    scenario = load_scenario("mu_transition_spin")
    car = build_vehicle(scenario, "haldex")
    car.command("haldex", 2e5)
    driver = Driver(scenario, car.params.wheelbase)
    reported = 0.0
    for _ in range(400):
        inputs = driver(car.time, car.body, 0.01)
        for _ in range(10):
            car.step(1e-3, inputs)
            reported += car.net.losses["coupling"] * 1e-3
    packs = car.packs
    assert packs.heat_in[0] > 20e3  # J: the test means something
    assert packs.heat_in[0] == pytest.approx(reported, rel=0.01)
    assert packs.stored[0] + packs.cooled[0] == pytest.approx(packs.heat_in[0], rel=1e-9)
    temperature = car.pack_temperatures[0]
    assert temperature > car.params.clutch_thermal.ambient + 4.0
    factor = car.params.clutch_thermal.friction_factor(temperature)
    car.step(1e-3, inputs)  # the capacities follow the new μ from the next step
    status = car.net.clutch("coupling")
    pack = next(e for e in car.net.layout.elements if e.name == "coupling")
    per_pascal = pack.friction.capacity_per_pascal()[0]  # the layout's μ_k, at T_ref
    assert status.pressure > 1e5
    assert status.capacity_kinetic == pytest.approx(per_pascal * status.pressure * factor,
                                                    rel=1e-9)
    assert factor < 0.995
    for _ in range(99):  # to the next 0.1 s: a frame carrying the temperature
        car.step(1e-3, inputs)
    frame = sensor_frame(car, ["coupling"], (0.0, 0.0, 0.0))
    assert frame.clutch_names == ["coupling"]
    assert frame.clutch_temperature == car.pack_temperatures


def test_the_temperature_topic_is_recorded_and_analysed(tmp_path):
    out = tmp_path / "bag"
    run_direct(load_scenario("mu_transition_spin"), layout="haldex", ecu="fixed",
               commands={"haldex": 2e5}, duration=3.0, recorder=BagRecorder(out))
    result = analyze(out)
    series = result.columns["clutch_coupling_temperature"]
    samples = series[np.isfinite(series)]
    assert series.size == 300 and samples.size == 30  # frames at 100 Hz, samples at 10 Hz
    assert np.all(np.diff(samples) >= -1e-9)  # heating, no cooling yet
    assert result.kpis["peak_pack_temperature_C"] == pytest.approx(float(samples.max()),
                                                                   abs=0.01)
    assert result.kpis["peak_pack_temperature_C"] > 41.0


def test_the_ecu_temperature_estimate_tracks_the_plant_pack(tmp_path):
    """Issue 12: the haldex ECU's lumped pack model against the plant's pack temperature over
    60 s of the thesis's full-throttle μ-transition (slipping at each surface change, cooling
    after): the analysis's RMS error, recomputed here from the bag's two topics (each
    estimate against the plant's latest sample before it), within 15 °C — and, as this
    model does, within 2 °C, with the pack heating by more than 4 K (the production law locks
    the coupling at pull-away, so it slips less than the demonstrator law's 5 K did)."""
    from rosbags.highlevel import AnyReader  # noqa: PLC0415
    from rosbags.typesys import Stores, get_typestore  # noqa: PLC0415

    out = tmp_path / "bag"
    run_direct(load_scenario("mu_transition_spin"), layout="haldex", ecu="haldex",
               duration=60.0, recorder=BagRecorder(out))
    kpis = analyze(out).kpis
    estimates, plant = [], []
    with AnyReader([out], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        for conn, _, raw in reader.messages():
            if conn.topic not in ("/diagnostics", "/vehicle/clutch/coupling/temperature"):
                continue
            msg = reader.deserialize(raw, conn.msgtype)
            t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
            if conn.topic == "/diagnostics":
                for status in msg.status:
                    estimates += [(t, float(kv.value)) for kv in status.values
                                  if kv.key == "clutch_temperature_C"]
            else:
                plant.append((t, msg.temperature))
    plant.sort()
    errors = [e - max((p for p in plant if p[0] <= t + 1e-9), default=(t, math.nan))[1]
              for t, e in estimates]
    errors = [e for e in errors if math.isfinite(e)]
    rms = math.sqrt(sum(e * e for e in errors) / len(errors))
    print(f"{len(errors)} estimates; RMS error {rms:.3f} °C (analysis "
          f"{kpis['clutch_temperature_error_rms_C']}); plant peak "
          f"{kpis['peak_pack_temperature_C']} °C")
    assert len(errors) >= 50
    assert kpis["clutch_temperature_error_rms_C"] == pytest.approx(rms, abs=1e-3)
    assert rms <= 15.0 and rms <= 2.0
    assert kpis["peak_pack_temperature_C"] > 44.0
