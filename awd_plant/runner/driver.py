"""The driver: open-loop profiles, a speed controller and a path follower.

* Profiles are piecewise-linear tables of (t [s], value) for throttle [0, 1], brake [0, 1] and
  the mean road-wheel angle δ [rad], held at their last value.
* Speed controller (when the scenario gives a speed target): PI on e = v_ref − v,
  u = k_p·e + k_i·∫e (anti-windup: the integral is frozen while u saturates); u > 0 is
  throttle, u < 0 brake.
* Path follower (pure pursuit): δ = atan(2·L·sin η / L_d), η the bearing of the point L_d ahead
  on the path in the body frame, L_d = max(4 m, 0.6 s · v); |δ| ≤ 0.6 rad.
Paths: ``straight`` (y = offset), ``circle`` (radius R about (0, R), anticlockwise) and
``lane_change`` (ISO 3888-1 style: 15 m entry lane, 30 m offset to 3.5 m, 25 m lane, 25 m back).
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field

from awd_plant.physics.vehicle import BodyState, DriverInput

from .config import PathSpec, Scenario, Table

MAX_STEER = 0.6


def sample(table: Table, t: float, times: list[float] | None = None) -> float:
    """The table's value at ``t``; ``times``: its first column, when the caller keeps it."""
    if times is None:
        times = [p[0] for p in table]
    if t <= times[0]:
        return table[0][1]
    if t >= times[-1]:
        return table[-1][1]
    k = bisect.bisect_right(times, t) - 1
    (t0, v0), (t1, v1) = table[k], table[k + 1]
    return v0 + (v1 - v0) * (t - t0) / (t1 - t0)


def lane_change_y(x: float, start: float = 50.0, offset: float = 3.5) -> float:
    s = x - start - 15.0
    if s <= 0.0:
        return 0.0
    if s < 30.0:
        return offset * 0.5 * (1.0 - math.cos(math.pi * s / 30.0))
    if s < 55.0:
        return offset
    if s < 80.0:
        return offset * 0.5 * (1.0 + math.cos(math.pi * (s - 55.0) / 25.0))
    return 0.0


@dataclass
class Driver:
    scenario: Scenario
    wheelbase: float
    kp: float = 0.5
    ki: float = 0.2
    _integral: float = 0.0
    # each profile's times, read once (the driver samples its profiles every tick)
    _times: dict[str, list[float]] = field(default_factory=dict)

    def _sample(self, name: str, t: float) -> float:
        table = getattr(self.scenario, name)
        times = self._times.get(name)
        if times is None:
            times = self._times[name] = [p[0] for p in table]
        return sample(table, t, times)

    def __call__(self, t: float, body: BodyState, dt: float) -> DriverInput:
        sc = self.scenario
        if sc.speed_target is not None:
            throttle, brake = self._speed(self._sample("speed_target", t), body.vx, dt)
        else:
            throttle, brake = self._sample("throttle", t), self._sample("brake", t)
        steer = (self._pursuit(sc.path, body) if sc.path.kind != "none"
                 else self._sample("steer", t))
        return DriverInput(throttle=throttle, brake=brake, steer=steer)

    def _speed(self, target: float, speed: float, dt: float) -> tuple[float, float]:
        error = target - speed
        u = self.kp * error + self.ki * self._integral
        if -1.0 < u < 1.0:
            self._integral += error * dt
        return (min(u, 1.0), 0.0) if u >= 0.0 else (0.0, min(-u, 1.0))

    def _pursuit(self, path: PathSpec, body: BodyState) -> float:
        lookahead = max(4.0, 0.6 * abs(body.vx))
        if path.kind == "circle":
            # project onto the circle about (0, R), then go L_d further along it
            phase = math.atan2(body.y - path.radius, body.x) + lookahead / path.radius
            tx, ty = path.radius * math.cos(phase), path.radius + path.radius * math.sin(phase)
        elif path.kind == "lane_change":
            tx = body.x + lookahead
            ty = lane_change_y(tx, path.start) + path.offset
        else:
            tx, ty = body.x + lookahead, path.offset
        dx, dy = tx - body.x, ty - body.y
        eta = math.atan2(dy, dx) - body.yaw
        eta = math.atan2(math.sin(eta), math.cos(eta))
        dist = math.hypot(dx, dy)
        delta = math.atan2(2.0 * self.wheelbase * math.sin(eta), dist)
        return max(-MAX_STEER, min(MAX_STEER, delta))
