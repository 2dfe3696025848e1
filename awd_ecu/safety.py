"""The safety monitor around every strategy (pure).

Each sensor topic's age is the frame's stamp minus the stamp at which the topic last arrived
fresh. A topic older than ``timeout`` is a fault (its code below); while any fault is active the
command factor ramps linearly to 0 — the safe state: coupling open, zero actuator torque —
over ``ramp`` seconds of sim time, and back to 1 over the same time once every input is fresh.
"""

from __future__ import annotations

from dataclasses import dataclass, field

CODES = {"wheel_states": "E101", "wheel_slip": "E102", "odometry": "E103", "imu": "E104",
         "driveline": "E105", "driver": "E106"}


@dataclass
class SafetyMonitor:
    timeout: float = 0.05  # s of sim time
    ramp: float = 0.1  # s of sim time from full command to the safe state
    factor: float = 1.0
    last_fresh: dict[str, float] = field(default_factory=dict)
    faults: dict[str, str] = field(default_factory=dict)  # code → description
    _last_stamp: float | None = None

    def update(self, stamp: float, fresh: set[str]) -> float:
        """Record which topics arrived for the frame at ``stamp``; return the factor [0, 1]."""
        for topic in fresh:
            self.last_fresh[topic] = stamp
        h = 0.0 if self._last_stamp is None else max(stamp - self._last_stamp, 0.0)
        self._last_stamp = stamp
        self.faults = {}
        for topic, code in CODES.items():
            seen = self.last_fresh.get(topic)
            if seen is not None and stamp - seen > self.timeout:
                self.faults[code] = f"stale {topic}: {stamp - seen:.3f} s old"
        step = h / self.ramp if self.ramp > 0.0 else 1.0
        self.factor = (max(0.0, self.factor - step) if self.faults
                       else min(1.0, self.factor + step))
        return self.factor
