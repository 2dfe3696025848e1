"""The ECU strategy interface and the two baselines (no rclpy here).

A strategy is a pure object: ``step(frame)`` maps the sensor frame of tick k to the actuator
commands (Pa or N·m, by actuator name) that apply from tick k + 1. ``reset()`` returns it to
its initial state. Every command is finite and within the actuator's range [min, max], which
the strategy is given at construction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

from .frame import SensorFrame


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
        return min(max(value, self.minimum), self.maximum)


def single_actuator(actuators: dict[str, ActuatorRange], kind: str, strategy: str
                    ) -> ActuatorRange:
    """The one actuator of ``kind`` a strategy drives; a layout with none or several is a
    configuration error named after the strategy."""
    found = [a for a in actuators.values() if a.kind == kind]
    if len(found) != 1:
        raise ValueError(f"the {strategy} strategy needs exactly one {kind} actuator, "
                         f"got {', '.join(actuators) or 'none'}")
    return found[0]


class Strategy(Protocol):
    name: str

    def reset(self) -> None: ...

    def step(self, frame: SensorFrame) -> dict[str, float]: ...


class PassiveStrategy:
    """Commands nothing: every actuator stays at rest (its layout default)."""

    name = "passive"

    def __init__(self, actuators: dict[str, ActuatorRange]) -> None:
        self.actuators = actuators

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
        self.commands = {name: actuators[name].clamp(float(v)) for name, v in commands.items()}

    def reset(self) -> None:
        pass

    def step(self, frame: SensorFrame) -> dict[str, float]:
        return dict(self.commands)


STRATEGIES = ("passive", "fixed", "haldex", "active_torque_bias", "torque_vectoring")


def make_strategy(name: str, actuators: dict[str, ActuatorRange],
                  commands: dict[str, float] | None = None,
                  calibration: str | None = None) -> Strategy:
    """The strategy called ``name`` for these actuators (``calibration``: its YAML file)."""
    if name == "passive":
        return PassiveStrategy(actuators)
    if name == "fixed":
        return FixedStrategy(actuators, commands or {})
    if name in ("haldex", "active_torque_bias"):
        from .hang_on import HangOnStrategy  # noqa: PLC0415 - it imports this module

        if not calibration:
            raise ValueError(f"the {name} strategy needs a calibration file")
        return HangOnStrategy.from_file(actuators, calibration, name)
    if name == "torque_vectoring":
        from .torque_vectoring import TorqueVectoringStrategy  # noqa: PLC0415

        if not calibration:
            raise ValueError("the torque_vectoring strategy needs a calibration file")
        return TorqueVectoringStrategy.from_file(actuators, calibration)
    raise ValueError(f"unknown ECU strategy {name!r}: expected one of {', '.join(STRATEGIES)}")
