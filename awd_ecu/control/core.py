"""The ECU without transport: input conditioning, the safety monitor and the strategy, from
one sensor frame to the actuator commands (no ROS here).

The ROS node (awd_ecu.ros.node) and the bag regression both call :meth:`EcuCore.answer_values`
with the messages of one tick, the direct transport :meth:`EcuCore.answer_direct` with the
plant's frame; both reach :meth:`EcuCore.decide`, so every transport computes the same
commands. Registered as the ``awd.ecu`` plugin ``default``.

A frame whose stamp is out of order (safety.py: backwards, repeated, from the future or not
finite) is used for nothing — not conditioned, not stepped, its messages not kept as the
topics' last ones — and answered with the last commands scaled by the monitor's ramping
factor (E111).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from .frame import REQUIRED, SensorFrame, frame_from_messages
from .plausibility import InputConditioner
from .registry import make_strategy
from .safety import CODES, SafetyMonitor
from .strategy import ActuatorRange, Strategy


@dataclass(frozen=True)
class Diagnostic:
    """One /diagnostics status of the ECU: level 0 OK, 1 WARN, 2 ERROR; values by key."""

    level: int
    message: str
    values: dict[str, str]


class EcuCore:
    """Strategy + message conversion. ``actuators``: {name: (kind, min, max)}."""

    def __init__(self, strategy: str, actuators: dict[str, tuple[str, float, float]],
                 commands: dict[str, float] | None = None,
                 calibration: str | None = None) -> None:
        self.ranges = {name: ActuatorRange(name, kind, lo, hi)
                       for name, (kind, lo, hi) in actuators.items()}
        self.strategy: Strategy = make_strategy(strategy, self.ranges, commands, calibration)
        self.monitor = SafetyMonitor()
        self.conditioner = InputConditioner()
        self.last: dict[str, float] = {}
        self._commands: dict[str, float] | None = None  # the strategy's last, unscaled
        self._last_msgs: dict[str, Any] = {}
        self._last_diagnostic = -math.inf
        self._diagnosed_faults: set[str] = set()

    @property
    def status(self) -> dict[str, float]:
        """The strategy's key estimates (temperatures, derating ...), for /diagnostics."""
        return {**getattr(self.strategy, "status", {}), "safety_factor": self.monitor.factor}

    @property
    def estimate(self) -> dict[str, float]:
        """The strategy's state estimate (estimation.py: speed, lateral speed, side slip, μ,
        slips) for /ecu/estimate; empty for a strategy that estimates nothing."""
        state = getattr(getattr(self.strategy, "estimator", None), "state", None)
        return state.as_dict() if state is not None else {}

    @property
    def mode(self) -> str:
        """normal, degraded (a substitute input in use) or safe (ramping to the safe state)."""
        return self.monitor.mode

    def diagnostic(self, t: float) -> Diagnostic | None:
        """The status due at t (s), after an answer: once a second, and at once when the set
        of faults changes (so a fault is never hidden between two periodic reports)."""
        faults = self.monitor.faults
        changed = set(faults) != self._diagnosed_faults
        self._diagnosed_faults = set(faults)
        if not changed and t - self._last_diagnostic < 1.0 - 1e-9:
            return None
        self._last_diagnostic = t
        message = ("; ".join(f"{c} {d}" for c, d in faults.items()) if faults
                   else f"strategy {self.strategy.name}")
        values = {"mode": self.mode, **{k: f"{v:g}" for k, v in {**self.last,
                                                                  **self.status}.items()}}
        return Diagnostic(self.monitor.level, message, values)

    def decide(self, frame: SensorFrame, fresh: set[str] | None = None,
               stamp: float | None = None) -> dict[str, float]:
        """{actuator: command} for one frame: the frame is conditioned (plausibility), the
        safety monitor told which topics in it are fresh (all when ``fresh`` is None), the
        strategy stepped, and its commands scaled by the monitor's factor and clamped to
        each actuator's range. ``stamp``: the time of the answer when it differs from the
        frame's own (that of its wheel-speed message, older while that topic is stale)."""
        t = frame.stamp if stamp is None else stamp
        if not self.monitor.accepts(t):
            return self._rejected(t)
        clean, checks = self.conditioner.condition(frame)
        self._commands = self.strategy.step(clean)
        # the strategy's own guards (estimator, thermal model), found in this step
        checks.update(getattr(self.strategy, "faults", {}))
        factor = self.monitor.update(t, set(CODES) if fresh is None else fresh, checks)
        return self._scaled(factor)

    def _scaled(self, factor: float) -> dict[str, float]:
        """The strategy's last commands scaled by ``factor`` and clamped (also ``last``)."""
        self.last = {name: self.ranges[name].clamp(self.ranges[name].clamp(v) * factor)
                     for name, v in (self._commands or {}).items()}
        return dict(self.last)

    def _rejected(self, stamp: float) -> dict[str, float]:
        """The answer to an out-of-order frame: nothing of it used (E111), the last
        commands at the ramping factor; the safe state before any command."""
        factor = self.monitor.reject(stamp)
        if self._commands is None:
            return {n: r.clamp(0.0) for n, r in self.ranges.items()}
        return self._scaled(factor)

    def answer_values(self, msgs: dict[str, Any], stamp: float) -> dict[str, float]:
        """{actuator: command} for one frame of messages at ``stamp`` (s). A topic missing
        from ``msgs`` is taken from its last message and ages: the safety monitor ramps the
        commands to the safe state while any input is stale. Any objects with the ROS
        messages' fields will do (rclpy messages, or rosbags' when replaying a bag)."""
        if not self.monitor.accepts(stamp):
            return self._rejected(stamp)
        self._last_msgs.update(msgs)
        if not all(k in self._last_msgs for k in REQUIRED):
            self.monitor.update(stamp, set(msgs))
            return {n: r.clamp(0.0) for n, r in self.ranges.items()}  # never seen: safe
        return self.decide(frame_from_messages(self._last_msgs), set(msgs), stamp)

    def answer_direct(self, frame: Any) -> dict[str, float]:
        """{actuator: command} for the plant's own frame object (the direct transport): its
        bus signals and pedals, the same fields as the messages carry, without building
        them."""
        bus = frame.bus
        return self.decide(SensorFrame(
            stamp=frame.stamp, wheel_speed=tuple(bus.wheel_speed), yaw_rate=bus.yaw_rate,
            ax=bus.ax, ay=bus.ay, throttle=frame.throttle, brake=frame.brake,
            steering=bus.steering, engine_speed=bus.engine_speed,
            engine_torque=bus.engine_torque, engine_request=bus.engine_request, gear=bus.gear,
            abs_active=bus.abs_active))
