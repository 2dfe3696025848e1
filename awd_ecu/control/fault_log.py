"""Which fault and mode changes the ECU writes to its log, rate-limited per code (pure).

A code's state is its severity (0 none or cleared, 1 WARN, 2 ERROR); its description may change
from frame to frame (a stale topic's age) without being a change. A change is logged at once,
at the new severity (a clearing at 0: info), unless that code had a line less than
``interval`` s of sim time ago; then it waits, and when the interval is over the code's state,
if it still differs from the last line's, is logged with the number of changes since that
line. So a flapping fault gives at most one line per code per interval, and the log always
ends on each code's true state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass
class FaultLog:
    interval: float = 1.0  # s of sim time between two lines of one code (chosen: the 1 Hz report)
    _logged: dict[str, int] = field(default_factory=dict)  # code → severity of its last line
    _at: dict[str, float] = field(default_factory=dict)  # code → sim time of its last line
    _seen: dict[str, int] = field(default_factory=dict)  # code → severity at the last update
    _changes: dict[str, int] = field(default_factory=dict)  # code → changes since its line

    def update(self, t: float, states: dict[str, tuple[int, str]]) -> list[tuple[int, str]]:
        """The lines due at sim time ``t`` (s) for ``states`` = {code: (severity, line)} of
        the active codes: [(severity, line)], severity 0 for a cleared code."""
        lines = []
        for code in sorted(set(states) | set(self._seen)):
            severity, text = states.get(code, (0, f"{code} cleared"))
            if severity != self._seen.get(code, 0):
                self._changes[code] = self._changes.get(code, 0) + 1
            self._seen[code] = severity
            if severity == self._logged.get(code, 0):
                continue
            if t - self._at.get(code, -math.inf) < self.interval - 1e-9:
                continue  # rate-limited: its state is logged when the interval is over
            changes = self._changes.get(code, 0)
            suffix = f" ({changes} changes since its last line)" if changes > 1 else ""
            lines.append((severity, f"{text}{suffix}"))
            self._logged[code], self._at[code], self._changes[code] = severity, t, 0
        return lines
