"""The ECU without transport: answers each sensor frame with command messages.

The ROS node and the direct transport both call :meth:`EcuCore.answer`, so both compute the
same commands from the same messages. Registered as the ``awd.ecu`` plugin ``default``.
"""

from __future__ import annotations

from typing import Any

from .frame import SensorFrame
from .messages import command_message, sensor_frame
from .strategy import ActuatorRange, Strategy, make_strategy


class EcuCore:
    """Strategy + message conversion. ``actuators``: {name: (kind, min, max)}."""

    def __init__(self, strategy: str, actuators: dict[str, tuple[str, float, float]],
                 commands: dict[str, float] | None = None,
                 calibration: str | None = None) -> None:
        self.ranges = {name: ActuatorRange(name, kind, lo, hi)
                       for name, (kind, lo, hi) in actuators.items()}
        self.strategy: Strategy = make_strategy(strategy, self.ranges, commands, calibration)
        self.last: dict[str, float] = {}

    @property
    def status(self) -> dict[str, float]:
        """The strategy's key estimates (temperatures, derating ...), for /diagnostics."""
        return dict(getattr(self.strategy, "status", {}))

    def decide(self, frame: SensorFrame) -> dict[str, float]:
        """{actuator: command} for one frame, clamped to each actuator's range."""
        commands = self.strategy.step(frame)
        self.last = {name: self.ranges[name].clamp(v) for name, v in commands.items()}
        return dict(self.last)

    def answer(self, msgs: dict[str, Any]) -> dict[str, Any]:
        """{actuator: command message stamped with the frame's stamp} for one frame of
        messages (the ROS path)."""
        commands = self.decide(sensor_frame(msgs))
        stamp = msgs["wheel_states"].header.stamp
        return {name: command_message(self.ranges[name].kind, stamp, value)
                for name, value in commands.items()}

    def answer_direct(self, frame: Any) -> dict[str, float]:
        """{actuator: command} for the plant's own frame object (the direct transport): the
        same fields as the messages carry, without building them."""
        return self.decide(SensorFrame(
            stamp=frame.stamp, wheel_speed=tuple(frame.wheel_speed),
            hub_torque=tuple(frame.hub_torque), slip_ratio=tuple(frame.slip_ratio),
            slip_angle=tuple(frame.slip_angle), vx=frame.vx, vy=frame.vy,
            yaw_rate=frame.yaw_rate, ax=frame.ax, ay=frame.ay, throttle=frame.throttle,
            brake=frame.brake, steering=frame.steering,
            driveline=dict(zip(frame.driveline_names,
                               zip(frame.driveline_speed, frame.driveline_torque, strict=True),
                               strict=True))))
