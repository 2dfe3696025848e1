"""Brake yaw control: a stability controller that brakes individual wheels (pure; SI units,
REP-103: yaw rate r > 0 turning left, y left).

Per control period h, from the estimate (estimation.py) and the gyro's yaw rate r:

    r_ref = v̂·δ/(L + K_ref·v̂²),  |r_ref| ≤ max(μ̂ + Δμ, 0.3)·g/max(v̂, 1)   the reference: the
            car's own linear response (K_ref its understeer gradient), as a production ESC
            holds the car to it; capped by the friction the road gives
    e     = r_ref − r,   e_d = sign(e)·max(|e| − e_0, 0)         beyond a deadband e_0 only: a
            stability controller acts when the car departs from its reference, not to steer it
    M_z   = k_p·e_d + k_d·de_d/dt,  |M_z| ≤ M_max                 yaw moment demand (N·m)
    β̂ guard: past β_max the demand is at least k_β·(|β̂| − β_max) with β̂'s sign (dβ/dt ≈
            a_y/v − r: more yaw rate of β's sign shrinks the side slip)
    wheel: M_z > 0 brakes a left wheel, M_z < 0 a right one — the rear wheel when M_z turns the
            car further into its turn (understeer, M_z·r ≥ 0: the inner rear), the front one
            when it turns it out (oversteer: the outer front)
    F     = |M_z|/(B/2),  T_b = F·r_w,  p = T_b/T_max·p_max           that wheel's brake pressure
            (T_max its brake torque at the actuator's p_max), the others 0; |Δp| ≤ ρ·h

Below ``min_speed`` or with a non-finite input nothing is commanded (every brake 0 Pa). The
driver's pedal still acts: the plant applies the larger of pedal and ECU pressure.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

from .calibration import load_calibration
from .estimation import Estimator, G, VehicleModel
from .frame import SensorFrame
from .plausibility import Faults, guard_faults
from .strategy import BRAKE_PREFIX, ActuatorRange, require_calibration

WHEELS = ("fl", "fr", "rl", "rr")


@dataclass(frozen=True)
class BrakeYawCalibration:
    reference_understeer: float  # K_ref, rad·s²/m
    friction_headroom: float  # Δμ
    deadband: float  # e_0, rad/s
    kp: float  # N·m of yaw moment per rad/s
    kd: float  # N·m per rad/s²
    max_moment: float  # N·m
    beta_max: float  # rad
    beta_gain: float  # k_β, N·m per rad
    brake_torque_front: float  # T_max per front wheel at the actuator's maximum, N·m
    brake_torque_rear: float  # N·m
    rate_limit: float  # Pa/s
    min_speed: float  # m/s


RANGES = {
    "reference_understeer": (-0.01, 0.05), "friction_headroom": (0.0, 1.0),
    "deadband": (0.0, 1.0), "kp": (0.0, 1e6), "kd": (0.0, 1e5), "max_moment": (0.0, 2e4),
    "beta_max": (0.0, 0.5), "beta_gain": (0.0, 1e6), "brake_torque_front": (1.0, 1e4),
    "brake_torque_rear": (1.0, 1e4), "rate_limit": (1e3, 1e9), "min_speed": (0.0, 30.0),
}


@dataclass
class BrakeYawStrategy:
    actuators: dict[str, ActuatorRange]
    calibration: BrakeYawCalibration
    car: VehicleModel = field(default_factory=VehicleModel)
    period: float = 0.01
    name: str = "brake_yaw"
    ranges: ClassVar = RANGES

    def __post_init__(self) -> None:
        missing = [w for w in WHEELS if f"{BRAKE_PREFIX}{w}" not in self.actuators]
        if missing:
            raise ValueError(f"the {self.name} strategy needs the four wheel brakes, missing "
                             f"{', '.join(BRAKE_PREFIX + w for w in missing)}")
        self.brakes = [self.actuators[f"{BRAKE_PREFIX}{w}"] for w in WHEELS]
        self.estimator = Estimator(self.car, self.period)
        self.reset()

    @classmethod
    def create(cls, name: str, actuators: dict[str, ActuatorRange],
               commands: dict[str, float], calibration: str | None) -> BrakeYawStrategy:
        path = Path(require_calibration(name, calibration))
        return cls(actuators, load_calibration(BrakeYawCalibration, path, RANGES), name=name)

    def reset(self) -> None:
        self.estimator.reset()
        self.reference = 0.0
        self.error = 0.0
        self.moment = 0.0
        self.pressures = [0.0] * 4

    @property
    def status(self) -> dict[str, float]:
        return {"yaw_rate_reference": self.reference, "yaw_moment_Nm": self.moment}

    def _released(self) -> dict[str, float]:
        self.pressures = [0.0] * 4
        self.moment = 0.0
        return {b.name: b.clamp(0.0) for b in self.brakes}

    @property
    def faults(self) -> Faults:
        """What the estimator's guard found in the last step."""
        return guard_faults(self.estimator)

    def step(self, frame: SensorFrame) -> dict[str, float]:
        c, h = self.calibration, self.period
        values = (frame.yaw_rate, frame.steering, frame.ax, frame.ay, *frame.wheel_speed)
        if not all(math.isfinite(v) for v in values):
            self.reset()
            self.estimator.refuse("non-finite input")
            return self._released()
        est = self.estimator.update(frame)
        v = est.speed
        if v < c.min_speed:
            self.error = 0.0
            return self._released()
        reference = v * frame.steering / (self.car.wheelbase + c.reference_understeer * v * v)
        cap = max(est.mu + c.friction_headroom, 0.3) * G / max(v, 1.0)
        self.reference = max(-cap, min(cap, reference))
        e = self.reference - frame.yaw_rate
        error = math.copysign(max(abs(e) - c.deadband, 0.0), e)
        moment = c.kp * error + c.kd * (error - self.error) / h
        self.error = error
        beta = est.side_slip
        if abs(beta) > c.beta_max:  # sliding: at least this much to shrink it
            # dβ/dt ≈ a_y/v − r: a yaw moment of β's own sign raises r toward it and shrinks β
            guard = math.copysign(c.beta_gain * (abs(beta) - c.beta_max), beta)
            if guard * moment <= 0.0 or abs(guard) > abs(moment):
                moment = guard
        self.moment = max(-c.max_moment, min(c.max_moment, moment))
        target = [0.0] * 4
        if self.moment != 0.0:
            into_turn = self.moment * frame.yaw_rate >= 0.0
            left = self.moment > 0.0
            wheel = (2 if into_turn else 0) + (0 if left else 1)
            torque = abs(self.moment) / (0.5 * self.car.track) * self.car.wheel_radius
            rated = c.brake_torque_rear if wheel >= 2 else c.brake_torque_front
            target[wheel] = torque / rated * self.brakes[wheel].maximum
        step = c.rate_limit * h
        self.pressures = [min(max(t, p - step), p + step)
                          for t, p in zip(target, self.pressures, strict=True)]
        return {b.name: b.clamp(p) for b, p in zip(self.brakes, self.pressures, strict=True)}
