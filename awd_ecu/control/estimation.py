"""State estimation shared by the strategies (pure; SI units, REP-103).

From one sensor frame per control period h:

* vehicle speed v̂ — a complementary filter: predicted with the measured longitudinal
  acceleration, v̂⁻ = v̂ + h·a_x, then pulled towards the slowest wheel's ground speed ω·r while
  driving (the least-slipping wheel) and the fastest while braking, with gain k_v per step;
* wheel slips κ_i = (ω_i·r − v̂)/max(v̂, v_min);
* the front-over-rear axle speed difference compensated for cornering: on a slip-free turn the
  front axle centre runs on a larger radius than the rear one by 1/cos δ (Ackermann about the
  rear axle), so Δω_c = ω̄_front·cos δ − ω̄_rear is zero without slip (seed 000 eq. 16);
* a friction estimate μ̂ = max(μ_min, used friction √(a_x² + a_y²)/g), decaying slowly
  towards μ_min when the car uses less;
* dynamic axle loads F_z,f = m·g·l_r/L − m·a_x·h/L, F_z,r = m·g − F_z,f (N).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .frame import SensorFrame

G = 9.81


@dataclass(frozen=True)
class VehicleModel:
    """What the ECU knows of the car (its calibration): SI units."""

    mass: float = 1000.0
    cg_to_front: float = 1.4
    cg_to_rear: float = 1.6
    cg_height: float = 0.5
    wheel_radius: float = 0.3

    @property
    def wheelbase(self) -> float:
        return self.cg_to_front + self.cg_to_rear


@dataclass
class Estimate:
    speed: float = 0.0  # m/s
    slip: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    axle_difference: float = 0.0  # compensated ω̄_front·cos δ − ω̄_rear, rad/s
    mu: float = 0.1
    load_front: float = 0.0  # N
    load_rear: float = 0.0


@dataclass
class Estimator:
    car: VehicleModel
    period: float = 0.01
    speed_gain: float = 0.05  # k_v per control period
    v_min: float = 1.0  # m/s, slip reference at low speed
    mu_min: float = 0.1
    mu_decay: float = 0.002  # per control period
    state: Estimate | None = None

    def reset(self) -> None:
        self.state = None

    def update(self, f: SensorFrame) -> Estimate:
        r, car = self.car.wheel_radius, self.car
        ground = [w * r for w in f.wheel_speed]
        prev = self.state
        if prev is None:
            speed = max(0.0, min(ground))
            mu = self.mu_min
        else:
            predicted = prev.speed + self.period * f.ax
            reference = max(ground) if f.brake > 0.05 else min(ground)
            speed = max(0.0, predicted + self.speed_gain * (reference - predicted))
            used = math.hypot(f.ax, f.ay) / G
            mu = max(self.mu_min, used, prev.mu - self.mu_decay)
        den = max(speed, self.v_min)
        slip = tuple((g - speed) / den for g in ground)
        front = 0.5 * (f.wheel_speed[0] + f.wheel_speed[1])
        rear = 0.5 * (f.wheel_speed[2] + f.wheel_speed[3])
        load_front = (car.mass * G * car.cg_to_rear / car.wheelbase
                      - car.mass * f.ax * car.cg_height / car.wheelbase)
        load_front = min(max(load_front, 0.0), car.mass * G)
        self.state = Estimate(speed=speed, slip=slip,  # type: ignore[arg-type]
                              axle_difference=front * math.cos(f.steering) - rear, mu=mu,
                              load_front=load_front, load_rear=car.mass * G - load_front)
        return self.state
