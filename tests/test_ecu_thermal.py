"""The clutch thermal model: sustained slip derates before the cut-off, and recovers."""

from __future__ import annotations

from itertools import pairwise

import pytest

from awd_ecu.control.frame import SensorFrame
from awd_ecu.control.hang_on import HangOnStrategy
from awd_ecu.control.strategy import ActuatorRange
from awd_ecu.control.thermal import ClutchThermal, ThermalParams
from conftest import ROOT

ACTS = {"haldex": ActuatorRange("haldex", "pressure", 0.0, 3e6)}


def test_first_order_heating_and_cooling():
    p = ThermalParams(capacity=1000.0, resistance=0.1, ambient=20.0, derate=150.0,
                      cutoff=200.0, recover=100.0)
    th = ClutchThermal(p)
    for _ in range(10_000):  # one time constant R·C = 100 s at 1 kW
        th.update(1000.0, 1e-2)
    assert th.temperature == pytest.approx(20.0 + 100.0 * (1 - 2.718281828 ** -1), abs=0.5)
    for _ in range(90_000):  # ten: the steady state 20 + 1000·0.1 = 120 °C
        th.update(1000.0, 1e-2)
    assert th.temperature == pytest.approx(120.0, abs=0.01)
    assert th.factor() == 1.0


def test_sustained_slip_is_governed_by_the_derating_then_recovers():
    """The front axle slipping 40 rad/s ahead for 10 min at full demand: the derating starts
    at 150 °C and governs the slip power, so the pack settles inside the derating band, below
    the cut-off (the heat balance P = T·f(θ)·Δω = (θ − θ_amb)/R); rolling again, it cools
    and the full capacity returns."""
    strategy = HangOnStrategy.from_file(ACTS, ROOT / "config" / "ecu" / "haldex.yaml")
    slipping = SensorFrame(stamp=0.0, throttle=1.0, wheel_speed=(60.0, 60.0, 20.0, 20.0))
    seen_derating, hottest = None, 0.0
    for k in range(60_000):  # 10 min at 100 Hz
        strategy.step(slipping.replace(stamp=0.01 * (k + 1)))
        factor, temp = strategy.thermal.factor(), strategy.thermal.temperature
        hottest = max(hottest, temp)
        if seen_derating is None and 0.0 < factor < 1.0:
            seen_derating = temp
    p = strategy.thermal.params
    assert seen_derating is not None and seen_derating == pytest.approx(p.derate, abs=0.5)
    assert p.derate < strategy.thermal.temperature < hottest + 1e-9 < p.cutoff
    assert not strategy.thermal.cut_off
    rolling = SensorFrame(stamp=0.0, throttle=0.0, wheel_speed=(20.0, 20.0, 20.0, 20.0))
    for k in range(100_000):
        strategy.step(rolling.replace(stamp=600.0 + 0.01 * (k + 1)))
        if strategy.thermal.temperature <= p.derate - 1.0:
            break
    assert strategy.thermal.factor() == 1.0


def test_the_derating_protects_the_pack_before_the_plants_friction_falls_to_its_floor():
    """Issue 12: the same slip power (8 kW) into the haldex ECU's pack model and the plant's
    pack (awd_plant clutch_thermal.py, with its μ(T)): the estimate stays within 15 °C of the
    plant's pack all the way up; the ECU derates from 150 °C, where the plant's pack has lost
    16.5 % of its friction (μ factor 0.835), and cuts off at 200 °C (0.76), well before the
    plant's μ floor (0.6, at 307 °C); the torque the hot pack then delivers for a constant
    demand (demand × derating × μ factor) only falls — never a surge as it heats."""
    from awd_plant.physics.clutch_thermal import ClutchThermalParams, PackTemperatures  # noqa: PLC0415

    strategy = HangOnStrategy.from_file(ACTS, ROOT / "config" / "ecu" / "haldex.yaml")
    ecu = strategy.thermal
    params = ClutchThermalParams()
    plant = PackTemperatures(params, 1)
    delivered, worst = [], 0.0
    while not ecu.cut_off:
        derating = ecu.update(8000.0, 0.01)
        (factor,) = plant.update([8000.0 * 0.01], 0.01)
        worst = max(worst, abs(ecu.temperature - plant.temperature[0]))
        delivered.append(derating * factor)
        if derating < 1.0 and ecu.temperature < 150.5:
            assert params.friction_factor(plant.temperature[0]) == pytest.approx(0.835, abs=0.002)
    assert worst <= 15.0
    assert ecu.temperature == pytest.approx(200.0, abs=0.1)
    assert params.friction_factor(plant.temperature[0]) == pytest.approx(0.76, abs=0.002)
    assert params.friction_factor(plant.temperature[0]) > params.factor_min
    assert all(b <= a + 1e-12 for a, b in pairwise(delivered))
    assert delivered[-1] == 0.0
    # cut off, the strategy opens the pack whatever the demand
    cut = strategy.step(SensorFrame(stamp=0.01, throttle=1.0, engine_request=300.0, gear=1,
                                    wheel_speed=(60.0, 60.0, 20.0, 20.0)))
    assert cut["haldex"] == 0.0
