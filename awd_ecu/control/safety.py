"""The safety monitor around every strategy (pure).

Each sensor topic's age is the frame's stamp minus the stamp at which the topic last arrived
fresh. A topic older than ``timeout`` is a fault (its code below, severity ERROR). The input
conditioner (:mod:`awd_ecu.control.plausibility`) adds its own faults: WARN (degraded, a substitute
value is in use) or ERROR. While any ERROR is active the command factor ramps linearly to 0 —
the safe state: coupling open, zero actuator torque — over ``ramp`` seconds of sim time, and
back to 1 over the same time once no ERROR remains.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .plausibility import ERROR, WARN

CODES = {"wheel_speed_sensors": "E101", "imu_sensor": "E104", "bus": "E105", "driver": "E106"}
MODES = {0: "normal", WARN: "degraded", ERROR: "safe"}


@dataclass
class SafetyMonitor:
    timeout: float = 0.05  # s of sim time
    ramp: float = 0.1  # s of sim time from full command to the safe state
    factor: float = 1.0
    last_fresh: dict[str, float] = field(default_factory=dict)
    faults: dict[str, str] = field(default_factory=dict)  # code → description
    level: int = 0  # the highest active severity: 0 OK, 1 WARN, 2 ERROR
    _last_stamp: float | None = None

    @property
    def mode(self) -> str:
        return MODES[self.level]

    def update(self, stamp: float, fresh: set[str],
               checks: dict[str, tuple[int, str]] | None = None) -> float:
        """Record which topics arrived for the frame at ``stamp`` and the conditioner's
        faults for it; return the command factor [0, 1]."""
        for topic in fresh:
            self.last_fresh[topic] = stamp
        h = 0.0 if self._last_stamp is None else max(stamp - self._last_stamp, 0.0)
        self._last_stamp = stamp
        found = dict(checks or {})
        for topic, code in CODES.items():
            seen = self.last_fresh.get(topic)
            if seen is not None and stamp - seen > self.timeout:
                found[code] = (ERROR, f"stale {topic}: {stamp - seen:.3f} s old")
        self.faults = {code: why for code, (_, why) in sorted(found.items())}
        self.level = max((severity for severity, _ in found.values()), default=0)
        # the small excess makes a ramp of n equal periods land on exactly 0 (or 1) despite
        # rounding in the stamps: the safe state is a command of exactly zero
        step = h / self.ramp * (1.0 + 1e-9) if self.ramp > 0.0 else 1.0
        self.factor = (max(0.0, self.factor - step) if self.level >= ERROR
                       else min(1.0, self.factor + step))
        return self.factor
