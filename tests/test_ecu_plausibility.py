"""Input plausibility: rejected and held inputs, implausible wheel speeds → degraded mode or the
safe state, no false alarms on the scenarios, and every strategy's commands stay finite and in
range for any input."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from awd_ecu.control.core import EcuCore
from awd_ecu.control.estimation import ESTIMATOR_INPUTS, WHEEL_SPEED_MAX, _plausible
from awd_ecu.control.frame import SensorFrame
from awd_ecu.control.plausibility import (
    ERROR,
    SCALAR_RANGES,
    WARN,
    InputConditioner,
    _all_in_range,
)
from awd_ecu.control.registry import make_strategy
from awd_ecu.control.strategy import ActuatorRange
from awd_plant.runner.config import load_scenario
from awd_plant.runner.direct import run_direct
from conftest import ROOT

V = 20.0  # m/s
OMEGA = V / 0.3  # rad/s


def _frame(k: int, wheels=(OMEGA,) * 4, **kw) -> SensorFrame:
    return SensorFrame(stamp=0.01 * (k + 1), wheel_speed=tuple(wheels), **kw)


def _core(strategy: str = "haldex") -> EcuCore:
    return EcuCore(strategy, {"haldex": ("pressure", 0.0, 3e6)}, None,
                   str(ROOT / "config" / "ecu" / f"{strategy}.yaml"))


def test_one_wheel_dropping_out_is_replaced_by_its_axle_partner():
    cond = InputConditioner()
    cond.condition(_frame(0))
    clean, faults = cond.condition(_frame(1, (OMEGA, OMEGA, 0.0, OMEGA * 1.01)))
    assert set(faults) == {"E107"} and faults["E107"][0] == WARN
    assert "wheel_rl" in faults["E107"][1] and "wheel_rr" in faults["E107"][1]
    assert clean.wheel_speed[2] == OMEGA * 1.01  # the partner's reading
    # the sensor is back at its last plausible reading: judged against that one (not the
    # implausible 0), it is plausible at once
    assert cond.condition(_frame(2))[1] == {}


def test_a_single_spike_is_flagged_and_does_not_latch():
    cond = InputConditioner()
    cond.condition(_frame(0))
    _, faults = cond.condition(_frame(1, (OMEGA + 60.0, OMEGA, OMEGA, OMEGA)))  # 6000 rad/s²
    assert "jump of +60.0 rad/s in 10 ms" in faults["E107"][1]
    # back: judged against the last plausible reading (not the spike), nothing to flag
    assert cond.condition(_frame(2))[1] == {}


@pytest.mark.parametrize("spinning", [(0,), (0, 1)], ids=["one wheel", "the front axle"])
def test_real_wheel_spin_is_not_implausible(spinning):
    """An open-differential wheel spinning at 3× the car's speed on split-μ, or both front
    wheels on ice, is physics: the undriven wheels are not "dropping out"."""
    cond = InputConditioner()
    for k in range(20):
        spin = OMEGA * (1.0 + 0.1 * k)  # 667 rad/s² of spin-up
        wheels = tuple(spin if i in spinning else OMEGA for i in range(4))
        _, faults = cond.condition(_frame(k, wheels, throttle=1.0))
        assert faults == {}


def test_two_implausible_wheels_ramp_the_command_to_the_safe_state_and_recover():
    core = _core()
    for k in range(50):
        core.decide(_frame(k, throttle=1.0, ax=3.0))
    assert core.mode == "normal"
    factors = []
    for k in range(50, 70):
        core.decide(_frame(k, (math.nan, OMEGA, math.inf, OMEGA), throttle=1.0, ax=3.0))
        factors.append(core.monitor.factor)
        assert core.monitor.faults.keys() == {"E108"} and core.mode == "safe"
    assert factors[-1] == 0.0 and core.last["haldex"] == 0.0
    assert factors[9] == 0.0  # ramp = 100 ms
    for k in range(70, 90):
        core.decide(_frame(k, throttle=1.0, ax=3.0))
    assert core.mode == "normal" and core.monitor.factor == 1.0


def test_invalid_scalars_are_held_then_become_an_error():
    cond = InputConditioner()
    cond.condition(_frame(0, yaw_rate=0.2))
    clean, faults = cond.condition(_frame(1, yaw_rate=math.nan))
    assert clean.yaw_rate == 0.2 and faults["E109"][0] == WARN
    assert "invalid yaw_rate = nan, expected [-10, 10]" in faults["E109"][1]
    clean, faults = cond.condition(_frame(2, throttle=1.7, yaw_rate=0.1))
    assert clean.throttle == 0.0 and clean.yaw_rate == 0.1 and "throttle" in faults["E109"][1]
    for k in range(3, 10):
        _, faults = cond.condition(_frame(k, throttle=1.7))
    assert faults["E110"][0] == ERROR and "throttle" in faults["E110"][1]


@pytest.mark.parametrize(("scenario", "layout", "ecu"), [
    ("split_mu_spin", "rwd", "passive"),  # an open-differential wheel at 373 rad/s
    ("split_mu_launch", "active_torque_bias", "active_torque_bias"),
    ("tight_turn", "haldex", "haldex"),
    ("mu_transition", "haldex", "haldex"),
])
def test_no_false_alarm_on_the_scenarios(scenario, layout, ecu):
    kpis = run_direct(load_scenario(scenario), layout=layout, ecu=ecu)
    assert kpis["ecu_fault_codes"] == []


finite = st.floats(-1e3, 1e3, allow_nan=False)
anything = st.floats(allow_nan=True, allow_infinity=True)
value = st.one_of(finite, anything)
BRAKES = {f"brake_{w}": ActuatorRange(f"brake_{w}", "pressure", 0.0, 9e6)
          for w in ("fl", "fr", "rl", "rr")}
LAYOUT_ACTUATORS = {
    # every ECU is given the wheel brakes besides the layout's actuators
    "haldex": {"haldex": ActuatorRange("haldex", "pressure", 0.0, 3e6), **BRAKES},
    "brake_yaw": {"tv": ActuatorRange("tv", "torque", -800.0, 800.0), **BRAKES},
    # CL: the actuator of the pack in its layout (a pack commanded by another one is refused)
    "active_torque_bias": {"CL": ActuatorRange("CL", "pressure", 0.0, 2e6)},
    "torque_vectoring": {"tv": ActuatorRange("tv", "torque", -800.0, 800.0)},
    "passive": {"haldex": ActuatorRange("haldex", "pressure", 0.0, 3e6)},
    "fixed": {"haldex": ActuatorRange("haldex", "pressure", 0.0, 3e6)},
}


@pytest.mark.parametrize("name", sorted(LAYOUT_ACTUATORS))
@pytest.mark.parametrize("through_core", [False, True])
def test_every_strategy_commands_finite_in_range_values_for_any_input(name, through_core):
    acts = LAYOUT_ACTUATORS[name]
    calibration = (str(ROOT / "config" / "ecu" / f"{name}.yaml")
                   if name not in ("passive", "fixed") else None)

    @settings(max_examples=150, deadline=None)
    @given(st.lists(st.tuples(value, value, value, value, value, value, value), min_size=1,
                    max_size=8))
    def check(frames):
        if through_core:
            core = EcuCore(name, {a.name: (a.kind, a.minimum, a.maximum) for a in acts.values()},
                           {n: 1e9 for n in acts}, calibration)
            step = core.decide
        else:
            step = make_strategy(name, acts, {n: 1e9 for n in acts}, calibration).step
        for k, (w, th, steer, ax, ay, r, torque) in enumerate(frames):
            frame = SensorFrame(stamp=0.01 * (k + 1), wheel_speed=(w, w * 1.1, w * 0.9, w),
                                throttle=th, steering=steer, ax=ax, ay=ay, yaw_rate=r,
                                engine_torque=torque, engine_request=torque, gear=k % 8 - 1)
            for actuator, command in step(frame).items():
                a = acts[actuator]
                assert math.isfinite(command) and a.minimum <= command <= a.maximum

    check()


def test_the_per_frame_range_checks_refuse_every_non_finite_value():
    """The checks run on every frame (the conditioner's and the estimator's) compare with the
    bounds alone, no isfinite: finite bounds make them refuse NaN and ±inf all the same."""
    assert all(math.isfinite(b) for bounds in SCALAR_RANGES.values() for b in bounds)
    assert math.isfinite(WHEEL_SPEED_MAX)
    good = _frame(0)
    assert _all_in_range(good) and _plausible(good)
    for bad in (math.nan, math.inf, -math.inf):
        for name in SCALAR_RANGES:
            frame = good.replace(**{name: bad})
            assert not _all_in_range(frame), (name, bad)
            assert _plausible(frame) == (name not in ESTIMATOR_INPUTS), (name, bad)
        for i in range(4):
            wheels = list(good.wheel_speed)
            wheels[i] = bad
            assert not _plausible(good.replace(wheel_speed=tuple(wheels))), (i, bad)
