"""The ECU without transport: answers each sensor frame with command messages.

The ROS node and the direct transport both call :meth:`EcuCore.answer`, so both compute the
same commands from the same messages. Registered as the ``awd.ecu`` plugin ``default``.
"""

from __future__ import annotations

from typing import Any

from .frame import SensorFrame
from .messages import REQUIRED, command_message, seconds, sensor_frame
from .safety import SafetyMonitor
from .strategy import ActuatorRange, Strategy, make_strategy


class EcuCore:
    """Strategy + message conversion. ``actuators``: {name: (kind, min, max)}."""

    def __init__(self, strategy: str, actuators: dict[str, tuple[str, float, float]],
                 commands: dict[str, float] | None = None,
                 calibration: str | None = None) -> None:
        self.ranges = {name: ActuatorRange(name, kind, lo, hi)
                       for name, (kind, lo, hi) in actuators.items()}
        self.strategy: Strategy = make_strategy(strategy, self.ranges, commands, calibration)
        self.monitor = SafetyMonitor()
        self.last: dict[str, float] = {}
        self._last_msgs: dict[str, Any] = {}

    @property
    def status(self) -> dict[str, float]:
        """The strategy's key estimates (temperatures, derating ...), for /diagnostics."""
        return {**getattr(self.strategy, "status", {}), "safety_factor": self.monitor.factor}

    def decide(self, frame: SensorFrame) -> dict[str, float]:
        """{actuator: command} for one frame, clamped to each actuator's range."""
        commands = self.strategy.step(frame)
        self.last = {name: self.ranges[name].clamp(v) for name, v in commands.items()}
        return dict(self.last)

    def answer(self, msgs: dict[str, Any], stamp: Any) -> dict[str, Any]:
        """{actuator: command message stamped ``stamp``} for one frame of messages (the ROS
        path). A topic missing from ``msgs`` is taken from its last message and ages: the
        safety monitor ramps the commands to the safe state while any input is stale."""
        fresh = set(msgs)
        self._last_msgs.update(msgs)
        factor = self.monitor.update(seconds(stamp), fresh)
        if not all(k in self._last_msgs for k in REQUIRED):
            commands = {n: r.clamp(0.0) for n, r in self.ranges.items()}  # never seen: safe
        else:
            commands = self.decide(sensor_frame(self._last_msgs))
        if factor < 1.0:
            commands = {n: self.ranges[n].clamp(v * factor) for n, v in commands.items()}
            self.last = dict(commands)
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
