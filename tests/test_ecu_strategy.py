"""The ECU's strategy interface and baselines (pure, no ROS)."""

from __future__ import annotations

import math

import pytest

from awd_ecu.control.frame import SensorFrame
from awd_ecu.control.registry import make_strategy
from awd_ecu.control.strategy import ActuatorRange

HALDEX = {"haldex": ActuatorRange("haldex", "pressure", 0.0, 3e6)}


def test_passive_commands_nothing():
    s = make_strategy("passive", HALDEX)
    assert s.step(SensorFrame(stamp=0.01)) == {}


def test_fixed_commands_are_clamped_and_finite():
    s = make_strategy("fixed", HALDEX, {"haldex": 5e6})
    assert s.step(SensorFrame(stamp=0.01)) == {"haldex": 3e6}
    s = make_strategy("fixed", HALDEX, {"haldex": math.nan})
    assert s.step(SensorFrame(stamp=0.01)) == {"haldex": 0.0}
    with pytest.raises(ValueError, match="unknown actuator 'clutch'"):
        make_strategy("fixed", HALDEX, {"clutch": 1.0})
    with pytest.raises(ValueError, match="unknown ECU strategy"):
        make_strategy("magic", HALDEX)
