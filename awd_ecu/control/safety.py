"""The safety monitor around every strategy (pure).

Each sensor topic's age is the frame's stamp minus the stamp at which the topic last arrived
fresh. A topic older than ``timeout`` is a fault (its code below, severity ERROR), and so is
a topic that has not yet arrived fresh at all (a frame before the first complete one). The input
conditioner (:mod:`awd_ecu.control.plausibility`) adds its own faults: WARN (degraded, a substitute
value is in use) or ERROR. While any ERROR is active the command factor ramps linearly to 0 —
the safe state: coupling open, zero actuator torque — over ``ramp`` seconds of sim time, and
back to 1 over the same time once no ERROR remains.

The frames' stamps are the monitor's only clock, so a frame whose stamp is not finite, not
later than the last accepted one (going backwards or repeated) or more than ``max_step`` ahead
of it (from the future) is out of order: :meth:`SafetyMonitor.accepts` says so and the ECU
uses nothing of it (core.py). :meth:`SafetyMonitor.reject` raises E111 (ERROR) for it and
ramps the factor by one nominal period (the last accepted step), as if the frame had come in
time; the clock, the topics' ages and the stale checks stay where the accepted frames left
them, so a stamp from the future cannot make every later frame look fresh and a stream of
out-of-order frames alone ramps to the safe state. A frame at exactly the last accepted stamp
(a late duplicate) is E111 at WARN only: nothing ramps, the last commands are repeated.
A stamp more than :data:`awd_ecu.control.core.RESTART_JUMP` before the last accepted one is
no late frame but a restarted plant: the core starts again from scratch (core.py).
"""

from __future__ import annotations

import math
from collections.abc import Set as AbstractSet
from dataclasses import dataclass, field

from .plausibility import ERROR, WARN, Faults

CODES = {"wheel_speed_sensors": "E101", "imu_sensor": "E104", "bus": "E105", "driver": "E106"}
OUT_OF_ORDER = "E111"
MODES = {0: "normal", WARN: "degraded", ERROR: "safe"}


@dataclass
class SafetyMonitor:
    timeout: float = 0.05  # s of sim time
    ramp: float = 0.1  # s of sim time from full command to the safe state
    max_step: float = 1.0  # s: a stamp further ahead of the last accepted one is out of order
    factor: float = 1.0
    last_fresh: dict[str, float] = field(default_factory=dict)
    faults: dict[str, str] = field(default_factory=dict)  # code → description
    level: int = 0  # the highest active severity: 0 OK, 1 WARN, 2 ERROR
    severities: dict[str, int] = field(default_factory=dict)  # code → its severity
    _last_stamp: float | None = None
    _nominal: float = 0.0  # the last accepted step between stamps, s
    _stale: Faults = field(default_factory=dict)  # the stale faults at the last accepted stamp

    @property
    def mode(self) -> str:
        return MODES[self.level]

    @property
    def last_stamp(self) -> float | None:
        """The stamp of the last accepted frame (s); None before the first."""
        return self._last_stamp

    def accepts(self, stamp: float) -> bool:
        """Whether a frame at ``stamp`` (s) is in order: finite, later than the last
        accepted stamp and at most ``max_step`` ahead of it (any finite first stamp)."""
        if not math.isfinite(stamp):
            return False
        last = self._last_stamp
        return last is None or last < stamp <= last + self.max_step

    def update(self, stamp: float, fresh: AbstractSet[str],
               checks: Faults | None = None) -> float:
        """Record which topics arrived for the frame at ``stamp`` (in order: see
        :meth:`accepts`) and the conditioner's and strategy's faults for it; return the
        command factor [0, 1]."""
        self.last_fresh.update(dict.fromkeys(fresh, stamp))
        first = self._last_stamp is None
        h = 0.0 if first else stamp - self._last_stamp
        h = 0.0 if h < 0.0 else h  # max(h, 0) as a test: the builtin costs more, every frame
        self._last_stamp = stamp
        self._nominal = h or self._nominal
        stale: Faults = {}
        self._stale = stale
        last_fresh, timeout = self.last_fresh, self.timeout
        for topic, code in CODES.items():
            seen = last_fresh.get(topic)
            if seen is None:  # nothing valid to act on yet: the safe state, and said so
                stale[code] = (ERROR, f"no valid {topic} message yet")
            elif stamp - seen > timeout:
                stale[code] = (ERROR, f"stale {topic}: {stamp - seen:.3f} s old")
        # an ERROR at the first frame is the safe state at once: there is no command to ramp
        # down from (an unbounded step; a first frame without faults keeps the factor at 1)
        found = {**(checks or {}), **stale} if stale else (checks or {})  # only read
        return self._settle(found, math.inf if first else h)

    def reject(self, stamp: float) -> float:
        """An out-of-order frame at ``stamp``: E111 with the stale faults still active; the
        factor ramps by one nominal period (a duplicate of the last stamp: WARN, no ramp).
        Returns the command factor [0, 1]."""
        last = self._last_stamp
        why = (f"input stamp out of order: {stamp!r} s after {last!r} s" if last is not None
               else f"input stamp out of order: {stamp!r} s")
        if stamp == last:
            return self._settle({**self._stale, OUT_OF_ORDER: (WARN, why)}, 0.0)
        return self._settle({**self._stale, OUT_OF_ORDER: (ERROR, why)}, self._nominal)

    def _settle(self, found: Faults, h: float) -> float:
        """Set the active faults and level, and ramp the factor over h seconds."""
        if found:
            self.faults = {code: why for code, (_, why) in sorted(found.items())}
            self.severities = {code: severity for code, (severity, _) in sorted(found.items())}
            self.level = max(severity for severity, _ in found.values())
        else:  # the common case, every frame of a healthy run: nothing to sort
            self.faults, self.severities, self.level = {}, {}, 0
        # the small excess makes a ramp of n equal periods land on exactly 0 (or 1) despite
        # rounding in the stamps: the safe state is a command of exactly zero
        step = h / self.ramp * (1.0 + 1e-9) if self.ramp > 0.0 else 1.0
        # max(0, f − step) and min(1, f + step), as tests (every frame)
        if self.level >= ERROR:
            factor = self.factor - step
            self.factor = factor if factor > 0.0 else 0.0
        else:
            factor = self.factor + step
            self.factor = factor if factor < 1.0 else 1.0
        return self.factor
