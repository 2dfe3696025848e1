"""The ECU strategy interface and the two baselines (no ROS here).

A strategy is a pure object: ``step(frame)`` maps the sensor frame of tick k to the actuator
commands (Pa or N·m, by actuator name) that apply from tick k + 1. ``reset()`` returns it to
its initial state. Every command is finite and within the actuator's range [min, max], which
the strategy is given at construction. Each strategy class is built by the registry
(registry.py) through its ``create(name, actuators, commands, calibration)``.

A calibrated strategy may offer its calibration for changes at run time (core.py
``EcuCore.retune``): its ``calibration`` (a dataclass read by calibration.py) and ``ranges``
(that file's ranges), ``fixed_fields`` (the numbers that describe the hardware: never changed
while it runs), ``check(calibration)`` (raise ValueError unless the fields agree with each
other) and ``recalibrate(calibration)`` (use it from the next step; default: assigned).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

from .frame import SensorFrame

# the wheel brakes every vehicle offers besides its layout's actuators (brake_fl … brake_rr)
BRAKE_PREFIX = "brake_"


@dataclass(frozen=True)
class ActuatorRange:
    name: str
    kind: str  # "pressure" | "torque"
    minimum: float
    maximum: float

    def clamp(self, value: float) -> float:
        """The nearest value in range; a non-finite value becomes the safe minimum-magnitude
        value (0 when 0 is in range)."""
        if not math.isfinite(value):
            return min(max(0.0, self.minimum), self.maximum)
        # min(max(value, lo), hi) as two tests, the same value (every command, every frame:
        # the builtins cost more than the rest of the step's arithmetic in CPython 3.11)
        lo, hi = self.minimum, self.maximum
        value = lo if lo > value else value
        return hi if hi < value else value


def single_actuator(actuators: dict[str, ActuatorRange], kind: str, strategy: str
                    ) -> ActuatorRange:
    """The one actuator of ``kind`` a strategy drives, among the layout's (the wheel brakes
    are not a coupling); a layout with none or several is a configuration error named after
    the strategy."""
    found = [a for a in actuators.values()
             if a.kind == kind and not a.name.startswith(BRAKE_PREFIX)]
    if len(found) != 1:
        raise ValueError(f"the {strategy} strategy needs exactly one {kind} actuator, "
                         f"got {', '.join(actuators) or 'none'}")
    return found[0]


def require_calibration(strategy: str, calibration: str | None) -> str:
    """The calibration file a strategy cannot run without."""
    if not calibration:
        raise ValueError(f"the {strategy} strategy needs a calibration file")
    return calibration


class Strategy(Protocol):
    name: str

    def reset(self) -> None: ...

    def step(self, frame: SensorFrame) -> dict[str, float]: ...


class PassiveStrategy:
    """Commands nothing: every actuator stays at rest (its layout default)."""

    name = "passive"

    def __init__(self, actuators: dict[str, ActuatorRange]) -> None:
        self.actuators = actuators

    @classmethod
    def create(cls, name: str, actuators: dict[str, ActuatorRange],
               commands: dict[str, float], calibration: str | None) -> PassiveStrategy:
        return cls(actuators)

    def reset(self) -> None:
        pass

    def step(self, frame: SensorFrame) -> dict[str, float]:
        return {}


class FixedStrategy:
    """Constant commands, clamped to each actuator's range."""

    name = "fixed"

    def __init__(self, actuators: dict[str, ActuatorRange], commands: dict[str, float]) -> None:
        unknown = sorted(set(commands) - set(actuators))
        if unknown:
            raise ValueError(f"fixed strategy: unknown actuator {unknown[0]!r}: expected one "
                             f"of {', '.join(actuators) or '(none)'}")
        self.actuators = actuators
        self.set_commands(commands)

    def set_commands(self, commands: dict[str, float]) -> None:
        """Command these values from the next step on (an actuator left out: none)."""
        self.commands = {name: self.actuators[name].clamp(float(v))
                         for name, v in commands.items()}

    @classmethod
    def create(cls, name: str, actuators: dict[str, ActuatorRange],
               commands: dict[str, float], calibration: str | None) -> FixedStrategy:
        return cls(actuators, commands)

    def reset(self) -> None:
        pass

    def step(self, frame: SensorFrame) -> dict[str, float]:
        return dict(self.commands)
